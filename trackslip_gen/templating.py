"""The one jinja2 environment every renderer uses (strict, whitespace-controlled)."""

from functools import cache

import jinja2

from trackslip_gen.layout import TEMPLATES


@cache
def environment() -> jinja2.Environment:
    """Templates from ``templates/``; an undefined variable is an error, not ''."""
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATES),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )


def render(name: str, **context: object) -> str:
    """Render the template ``name`` (a path under ``templates/``)."""
    return environment().get_template(name).render(**context)
