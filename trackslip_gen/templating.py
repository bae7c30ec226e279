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


def source(name: str) -> str:
    """The text of the ordinary source ``name`` (a path under ``templates/``, no jinja)."""
    text, _, _ = environment().loader.get_source(environment(), name)  # where templates are found
    return text


def written_out(name: str, header: list[str], includes: tuple[str, ...] = ()) -> str:
    """The ordinary source ``name`` (a path under ``templates/``, no jinja) under a comment
    of ``header`` lines; each of ``includes`` (an ``#include`` line of a file it needs by
    name) is checked, so that a renamed file fails here."""
    text = source(name)
    for include in includes:
        if include not in text:
            raise ValueError(f"templates/{name} does not {include}")
    return "/*\n" + "".join(f" * {line}\n" for line in header) + " */\n" + text
