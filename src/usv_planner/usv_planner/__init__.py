"""Layer 1 of the paper (Section 3.1): safety-distance constrained A* on a harbor map."""
