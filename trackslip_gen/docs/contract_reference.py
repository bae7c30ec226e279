"""docs/reference/contract.md: who passes each input of the generated controllers and closed
loops, read from the contract table (trackslip_gen/contract.py) and the kernels' own
inputs (``KERNELS`` of generated/python)."""

from __future__ import annotations

from trackslip_gen import committed, contract, laws, layout
from trackslip_gen.docs.markdown import page, table


def _takers() -> dict[str, str]:
    """{input name: which laws' controllers and closed loops take it}."""
    kernels = committed.python_module(layout.MODEL_BASENAME).KERNELS
    taken: dict[str, dict[str, list[str]]] = {}
    for law in laws.LAWS:
        for kind, kernel in (("controller", law.kernel), ("closed loop", law.closed_loop)):
            for name, _ in kernels[kernel][1] if kernel else ():
                taken.setdefault(name, {}).setdefault(kind, []).append(law.name)
    every = {"controller": len(laws.LAWS), "closed loop": len(laws.CONTINUOUS)}
    return {name: "; ".join(f"{kind}: {'every law' if len(names) == every[kind] else ', '.join(names)}"
                            for kind, names in kinds.items())
            for name, kinds in taken.items()}


def _closed_loop_gets(name: str, source: contract.Source | None) -> str:
    if name in contract.DRIVEN:
        return "the integrator, at each stage"
    if source is not None and source.scenario is not None:
        return "the scenario's values"
    return "— (computed inside, from z)"


def render() -> str:
    takers = _takers()
    meanings = {**contract.DRIVEN, **{s.name: s.meaning for s in contract.TABLE}}
    rows = [(f"`{name}`", meanings[name], takers.get(name, "—"),
             f"`{contract.SOURCES[name].api}`" if name in contract.SOURCES and contract.SOURCES[name].api
             else "—", _closed_loop_gets(name, contract.SOURCES.get(name)))
            for name in meanings]
    return page("Who passes what: the contract table", "trackslip_gen/contract.py and KERNELS",
                "The kernels fix their inputs, their order and their sizes (derive/model.py, "
                "derive/closed_loop.py); the contract table says, by input name, what each caller "
                "hands over: the pointer `trackslip_ctl_step` passes a controller, and what the "
                "simulation harness passes a closed loop. A kernel input without a row is an "
                "error naming it.",
                table(("input", "meaning", "taken by", "controller API passes", "closed loop gets"),
                      rows))
