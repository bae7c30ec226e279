"""Executable derivation of the paper, one module per section (see README)."""
