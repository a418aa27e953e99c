"""Layer 2 of the paper (Section 3.2): maneuvering-response-time weighted potential fields."""
