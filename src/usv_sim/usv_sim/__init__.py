"""The multi-USV simulator of Section 4 of the paper, its scenarios and its tools."""
