"""The command-line reference, read from the ``trackslip`` argparse parser itself.

Every command with its usage line (formatted at a fixed width, so the page does not depend
on the terminal), its positional arguments and options with their choices and help (the
``%(default)s`` of a help text expanded, as ``--help`` does), and the module docstring of
trackslip_gen.cli for the exit statuses.
"""

from __future__ import annotations

import argparse

from trackslip_gen import cli
from trackslip_gen.docs.markdown import docstring, page, table

WIDTH = 88  # the usage lines' width


def _formatter(parser: argparse.ArgumentParser) -> argparse.HelpFormatter:
    return argparse.HelpFormatter(parser.prog, width=WIDTH)


def _usage(parser: argparse.ArgumentParser) -> str:
    formatter = _formatter(parser)
    formatter.add_usage(parser.usage, parser._actions, parser._mutually_exclusive_groups)
    return "```text\n" + formatter.format_help().strip() + "\n```"


def _arguments(parser: argparse.ArgumentParser) -> str:
    formatter = _formatter(parser)
    rows = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction) or action.help == argparse.SUPPRESS:
            continue
        if action.option_strings:
            if action.nargs != 0:
                metavar = formatter._metavar_formatter(action, action.dest.upper())(1)[0]
                names = ", ".join(f"`{o} {metavar}`" for o in action.option_strings)
            else:
                names = ", ".join(f"`{o}`" for o in action.option_strings)
        else:
            names = f"`{action.metavar or action.dest}`"
        choices = ", ".join(f"`{c}`" for c in action.choices) if action.choices else ""
        rows.append((names, choices, formatter._expand_help(action) if action.help else ""))
    return table(("argument", "choices", "meaning"), rows)


def _commands(parser: argparse.ArgumentParser) -> list[tuple[str, str, argparse.ArgumentParser]]:
    """(name, help, parser) of every subcommand, in the parser's order."""
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    helps = {a.dest: a.help for a in sub._choices_actions}
    return [(name, helps.get(name, ""), child) for name, child in sub.choices.items()]


def render() -> str:
    """docs/reference/cli.md."""
    parser = cli._parser()
    commands = _commands(parser)
    blocks = [docstring(cli).replace("``", "`"),
              table(("command", "does"), [(f"[`{parser.prog} {name}`](#{parser.prog}-{name})", text)
                                          for name, text, _ in commands]),
              _usage(parser), _arguments(parser)]
    for name, text, child in commands:
        blocks += [f"## {parser.prog} {name}", f"{text[0].upper()}{text[1:]}.", _usage(child),
                   _arguments(child)]
    return page("Command line", "the argparse parser of trackslip_gen/cli.py", *blocks)
