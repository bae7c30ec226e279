"""Human-readable outputs: the derivation report, figures, the browsable page."""
