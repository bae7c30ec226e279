"""C calls of generated functions, wired from the generated layout (``KERNELS``).

A call site names, by input and output name, the C expression it passes or receives;
`call` renders the ``arg[k] = …;`` and ``res[k] = …;`` lines in the kernel's own order, so
that a change of a kernel's signature reaches every caller (the C driver, the SIL loop) at
the next rendering, or fails naming what is missing.
"""

from __future__ import annotations

from collections.abc import Mapping

from trackslip_gen import committed

Ports = tuple[tuple[str, int], ...]


def ports(kernel: str) -> tuple[Ports, Ports]:
    """The (inputs, outputs) of a generated function as (name, size), from the layout."""
    return committed.python_module().KERNELS[kernel][1:]


def call(kernel: str, arguments: Mapping[str, str], results: Mapping[str, str]) -> list[str]:
    """The argument and result lines of a call of the committed ``kernel``."""
    return lines(kernel, *ports(kernel), arguments, results)


def lines(kernel: str, inputs: Ports, outputs: Ports, arguments: Mapping[str, str],
          results: Mapping[str, str]) -> list[str]:
    """The argument and result lines of a call of ``kernel`` with these (name, size) ports."""
    for what, names, given in (("input", inputs, arguments), ("output", outputs, results)):
        missing = [name for name, _ in names if name not in given]
        if missing:
            raise ValueError(f"{kernel}: the call site has no place for the {what}s {missing}")
    return ([f"arg[{n}] = {arguments[name]};" for n, (name, _) in enumerate(inputs)]
            + [f"res[{n}] = {results[name]};" for n, (name, _) in enumerate(outputs)])


def work_sizes(kernels: list[str], prefix: str) -> list[tuple[str, str]]:
    """``#define``s of the work array sizes that fit every one of ``kernels``: the most of
    each _SZ_ macro, plus one (a size 0 still gets an element)."""
    def nested(items: list[str]) -> str:
        return items[0] if len(items) == 1 else f"{prefix}_MAX({items[0]}, {nested(items[1:])})"
    return [(f"{prefix}_{w}", f"(1 + {nested([f'{k}_{w}' for k in kernels])})")
            for w in ("SZ_ARG", "SZ_RES", "SZ_IW", "SZ_W")]
