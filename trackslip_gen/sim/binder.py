"""A TOML table bound to a tree of frozen dataclasses, and back; knows no particular schema.

`build` makes the dataclass from a parsed TOML table, field by field as its type hint says
(float, int, str, a ``Literal`` choice, a fixed-length tuple, a nested dataclass for a
table), with every unknown key, missing key and wrong type a `ConfigError` naming the
dotted key and the value given. `apply_overrides` sets dotted keys from ``--set
key=value`` text (`parse_override`), reading each text as its field's type (`parse_text`)
rather than guessing it. `dumps` writes a dataclass tree as TOML that `build` reads back.
Ranges and cross-field rules are the schema's (trackslip_gen.sim.config.validate).
"""

from __future__ import annotations

import dataclasses
import functools
import json
import typing
from typing import Literal

from trackslip_gen.sim.errors import ConfigError


@functools.cache
def _hints(cls: type) -> dict[str, object]:
    """The resolved type hints of a schema dataclass (cached: resolving the string annotations
    costs ≈ 0.2 ms a class, a few ms a scenario, which a campaign of short runs pays per run)."""
    return typing.get_type_hints(cls)


def parse_override(assignment: str) -> tuple[str, str]:
    """``key=value`` → (key, value text); the text is read by the schema in `apply_overrides`."""
    key, sep, text = assignment.partition("=")
    key, text = key.strip(), text.strip()
    if not sep or not key:
        raise ConfigError(f"--set expects key=value, got {assignment!r}")
    return key, text


def apply_overrides(root: type, table: dict, overrides: typing.Iterable[tuple[str, str]]) -> dict:
    """A copy of ``table`` with each dotted key set to its text read as the field's type
    (`parse_text`); the key must name a field of the dataclass ``root`` (or of its tables).
    Copied on write: the tables on an overridden key's path are new, the rest shared with
    ``table`` (which is never modified)."""
    result = dict(table)
    copied = {id(result)}  # the tables of this result, written to without another copy
    for key, text in overrides:
        parts = key.split(".")
        node, cls = result, root
        for n, part in enumerate(parts):
            names = _names(cls)
            part, index = _indexed(part, key)
            if part not in names:
                where = f"[{'.'.join(parts[:n])}]" if n else "the top level"
                raise ConfigError(f"unknown key {key!r}; {where} has {', '.join(names)}")
            hint, section = _hints(cls)[part], ".".join(parts[: n + 1])
            if index is not None:
                cls, node = _element(hint, node, part, index, key, copied)
                continue
            if n + 1 == len(parts):
                if dataclasses.is_dataclass(hint):
                    raise ConfigError(f"{key} is a table; set one of its keys, e.g. "
                                      f"{key}.{dataclasses.fields(hint)[0].name}=...")
                node[part] = parse_text(hint, text, key)
                continue
            if not dataclasses.is_dataclass(hint):
                raise ConfigError(f"unknown key {key!r}: {section} is not a table")
            child = node.get(part, {})
            if not isinstance(child, dict):
                raise ConfigError(f"{section} must be a table, got {child!r}")
            if id(child) not in copied:
                child = dict(child)
                copied.add(id(child))
            cls, node[part] = hint, child
            node = child
    return result


@functools.cache
def _names(cls: type) -> tuple[str, ...]:
    return tuple(f.name for f in dataclasses.fields(cls))


def _indexed(part: str, key: str) -> tuple[str, int | None]:
    """``name[n]`` → (name, n); a plain name → (name, None)."""
    name, bracket, rest = part.partition("[")
    if not bracket:
        return part, None
    if not (rest.endswith("]") and rest[:-1].isdigit()):
        raise ConfigError(f"unknown key {key!r}: {part!r} is neither a name nor name[n]")
    return name, int(rest[:-1])


def _element(hint: object, node: dict, name: str, index: int, key: str,
             copied: set[int]) -> tuple[type, dict]:
    """The table ``node[name][index]`` of a list of tables (`_table_list`) and its class;
    ``index`` one past the last adds a table (its keys then set one by one). The list and
    the table are copied on write, as `apply_overrides`'s tables (``copied``)."""
    element = _table_list(hint)
    items = node.get(name, []) if element is not None else None
    if element is None or not isinstance(items, list):
        raise ConfigError(f"unknown key {key!r}: {name} is not a list of tables")
    if id(items) not in copied:
        items = node[name] = list(items)
        copied.add(id(items))
    if index == len(items):
        items.append({})
    if not index < len(items) or not isinstance(items[index], dict):
        raise ConfigError(f"unknown key {key!r}: {name} has {len(items)} table(s), "
                          f"{name}[0] to {name}[{len(items) - 1}]" if items else
                          f"unknown key {key!r}: {name} has no tables")
    if id(items[index]) not in copied:
        items[index] = dict(items[index])
        copied.add(id(items[index]))
    return element, items[index]


def _table_list(hint: object) -> type | None:
    """The element class of ``tuple[Table, ...]`` (a TOML array of tables), else None."""
    args = typing.get_args(hint)
    if typing.get_origin(hint) is tuple and len(args) == 2 and args[1] is Ellipsis \
            and dataclasses.is_dataclass(args[0]):
        return args[0]
    return None


def parse_text(hint: object, text: str, key: str) -> object:
    """The ``--set`` text of ``key`` as its field type: a string (or a choice, checked by
    `_coerce`) as given, a number in any Python decimal form (``.5``, ``5.``, ``1e-3``), an
    integer, ``true``/``false``, or a list ``[a, b, c]`` of such; a number or integer that
    does not parse names the key, the type and the text."""
    element = _table_list(hint)
    if element is not None:
        first = dataclasses.fields(element)[0].name
        raise ConfigError(f"{key} is a list of tables: give them in a scenario file "
                          f"([[{key}]]), or set a key of one, e.g. {key}[0].{first}=...")
    if typing.get_origin(hint) is tuple:  # `_coerce` checks the length
        if not (text.startswith("[") and text.endswith("]")):
            return text
        inner, (element, *_) = text[1:-1].strip(), typing.get_args(hint)
        return [parse_text(element, item.strip(), f"{key}[{n}]")
                for n, item in enumerate(inner.split(",") if inner else [])]
    if hint is bool:
        if text not in ("true", "false"):
            raise ConfigError(f"{key} must be true or false, got {text!r}")
        return text == "true"
    if hint in (float, int):
        try:
            return float(text) if hint is float else int(text)
        except ValueError:
            kind = "a number" if hint is float else "an integer"
            raise ConfigError(f"{key} must be {kind}, got {text!r}") from None
    return text


def build(cls: type, table: object, prefix: str = "", memo: dict | None = None) -> typing.Any:
    """The dataclass ``cls`` from a TOML table; unknown keys and wrong types are errors.

    ``memo``: the tables built so far by the caller's earlier builds (the schema's
    dataclasses are frozen, and `apply_overrides` copies only the tables on an overridden
    key's path), so that many scenarios made from one base table build each table that no
    override touched once, as a campaign's batch does."""
    if memo is not None:
        hit = memo.get((cls, prefix, id(table)))
        if hit is not None and hit[0] is table:
            return hit[1]
    built = _build(cls, table, prefix, memo)
    if memo is not None:
        memo[(cls, prefix, id(table))] = (table, built)  # the table held: its id stays its own
    return built


def _build(cls: type, table: object, prefix: str, memo: dict | None) -> typing.Any:
    if not isinstance(table, dict):
        raise ConfigError(f"{prefix.rstrip('.')} must be a table, got {table!r}")
    fields = _fields(cls)
    if not table.keys() <= fields.keys():
        where = f"[{prefix.rstrip('.')}]" if prefix else "the top level"
        unknown = sorted(set(table) - set(fields))
        raise ConfigError(f"unknown key {prefix + unknown[0]!r}; {where} has {', '.join(fields)}")
    values = {}
    for name, (hint, required) in fields.items():
        if name not in table:
            if required:
                raise ConfigError(f"missing key {prefix + name!r}")
            continue
        values[name] = _coerce(hint, table[name], prefix + name, memo)
    return cls(**values)


@functools.cache
def _fields(cls: type) -> dict[str, tuple[object, bool]]:
    """name → (type hint, required) of the schema dataclass ``cls``, in order."""
    hints = _hints(cls)
    return {f.name: (hints[f.name], f.default is dataclasses.MISSING
                     and f.default_factory is dataclasses.MISSING)
            for f in dataclasses.fields(cls)}


def _coerce(hint: object, value: object, key: str, memo: dict | None = None) -> object:
    """``value`` as the field type ``hint`` (float, int, str, Literal, tuple, dataclass)."""
    if hint is float and type(value) is float:  # the common case first
        return value
    if _is_table(hint):
        return build(hint, value, key + ".", memo)
    origin, args = _origin(hint)
    if origin is Literal:
        if value not in args:
            raise ConfigError(f"{key} must be one of {', '.join(map(str, args))}, got {value!r}")
        return value
    element = _table_list(hint)
    if element is not None:
        if not isinstance(value, list):
            raise ConfigError(f"{key} must be a list of tables ([[{key}]]), got {value!r}")
        return tuple(build(element, v, f"{key}[{n}].", memo) for n, v in enumerate(value))
    if origin is tuple:
        if not isinstance(value, list) or len(value) != len(args):
            raise ConfigError(f"{key} must be a list of {len(args)} numbers like "
                              f"[{', '.join('0' for _ in args)}], got {value!r}")
        return tuple(_coerce(a, v, f"{key}[{n}]") for n, (a, v) in enumerate(zip(args, value, strict=True)))
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{key} must be a number, got {value!r}")
        return float(value)
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{key} must be an integer, got {value!r}")
        return value
    if not isinstance(value, str):
        raise ConfigError(f"{key} must be a string, got {value!r}")
    return value


@functools.cache
def _is_table(hint: object) -> bool:
    return dataclasses.is_dataclass(hint)


@functools.cache
def _origin(hint: object) -> tuple[object, tuple]:
    return typing.get_origin(hint), typing.get_args(hint)


def dumps(node: object) -> str:
    """The dataclass ``node`` as the TOML text that `build` reads back to it: its plain
    fields, then one table per dataclass field (what ``trackslip simulate --show`` prints)."""
    lines = []
    sections = []
    for f in dataclasses.fields(node):
        value = getattr(node, f.name)
        if dataclasses.is_dataclass(value):
            sections.append((f.name, value))
        else:
            lines.append(f"{f.name} = {_toml_value(value)}")
    for name, section in sections:
        lines += ["", f"[{name}]"]
        tables = []
        for f in dataclasses.fields(section):
            value = getattr(section, f.name)
            if _table_list(_hints(type(section))[f.name]) is not None:
                tables += [(f"{name}.{f.name}", item) for item in value]
            else:
                lines.append(f"{f.name} = {_toml_value(value)}")
        for header, item in tables:
            lines += ["", f"[[{header}]]"]
            lines += [f"{g.name} = {_toml_value(getattr(item, g.name))}" for g in dataclasses.fields(item)]
    return "\n".join(lines) + "\n"


def _toml_value(value: object) -> str:
    if isinstance(value, tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    return repr(value)
