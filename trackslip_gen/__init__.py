"""trackslip-gen: the paper's derivation, checked, and the code generated from it."""

__version__ = "0.1.0"
