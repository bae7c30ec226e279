"""Evidence for certifying the generated C: MISRA C:2012 compliance (`misra`)."""
