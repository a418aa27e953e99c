"""Rule-aware avoidance: COLREGs encounter classification (parts of the rule-aware mode)."""
