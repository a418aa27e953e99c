"""The field's standard collision-avoidance methods beside the paper's (issue 27)."""
