"""The jinja2 templates, shipped as the package data ``trackslip_gen.templates``."""
