"""Closed-loop simulation of Section 4: scenarios, backends, integrators, outputs."""
