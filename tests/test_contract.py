"""One source for the wiring: a new controller input needs the model and the contract table.

The test adds an input ``dummy`` to every controller of a copy of the derived model (it
enters τ_L, and the contract feeds it 0, so every result must stay the same), adds its row
to the contract table, regenerates the whole tree and then runs, from that tree alone:
the C driver and the Python backend (their closed loops take ``dummy`` now), the
controller API with the fuzzer and its kernel calls, and the MCU firmware's build.
"""

from __future__ import annotations

import dataclasses
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import sympy as sp
from trackslip_gen.derive.model import SymbolicFunction, assemble, derived_model

from trackslip_gen import api, contract, generate, layout, outputs
from trackslip_gen.functions import model_functions
from trackslip_gen.sim import config
from trackslip_gen.sim.loop import Loop

# its module fixtures are expensive: the module runs on one pytest-xdist worker
pytestmark = pytest.mark.xdist_group("contract")

DUMMY = sp.Symbol("dummy", real=True)
ROW = contract.Source("dummy", "a test input, always 0", api="ref->deta_r",
                      scenario=lambda s: (0.0,))
CONTROLLERS = ("controller", "controller_paper", "controller_corrected", "controller_skid")
FUZZER = Path(__file__).parent / "api" / "fuzz_api.c"
RUN = ["--scenario", "paper-linear", "--set", "sim.t_end=2", "--no-figures", "--quiet"]


def with_dummy(fn: SymbolicFunction) -> SymbolicFunction:
    """``fn`` with the input dummy before p, and τ_L + dummy."""
    inputs = (*fn.inputs[:-1], ("dummy", sp.Matrix([DUMMY])), fn.inputs[-1])
    out = tuple((name, value + sp.Matrix([DUMMY, 0]) if name == "tau" else value)
                for name, value in fn.outputs)
    return dataclasses.replace(fn, inputs=inputs, outputs=out)


@pytest.fixture(scope="module")
def changed():
    """The model with the dummy input, and the contract table with its row."""
    model = derived_model()
    parts = {f.name: getattr(model, f.name) for f in dataclasses.fields(model)
             if isinstance(getattr(model, f.name), SymbolicFunction)
             and not f.name.startswith("closed_loop")}
    parts.update({name: with_dummy(parts[name]) for name in CONTROLLERS})
    return assemble(parts, model.S, model.M_bar, model.B_bar)


@pytest.fixture(scope="module")
def tree(changed, tmp_path_factory):
    """The regenerated tree of the changed model (with the contract row in place)."""
    root = tmp_path_factory.mktemp("dummy") / "generated"
    with pytest.MonkeyPatch.context() as mp:
        mp.setitem(contract.SOURCES, "dummy", ROW)
        outputs.write_tree(root, generate.render_tree(changed))
    return root


def test_the_closed_loops_take_the_new_input(changed):
    for name in ("closed_loop", "closed_loop_paper", "closed_loop_corrected"):
        inputs = [port for port, _ in getattr(changed, name).inputs]
        assert "dummy" in inputs and inputs.index("dummy") == inputs.index("p") - 1


def _simulate(tmp_path: Path, backend: str, generated: Path | None, sets: tuple[str, ...]) -> str:
    out = tmp_path / f"{backend}-{'new' if generated else 'committed'}-{len(sets)}"
    env = {**os.environ, "TRACKSLIP_CACHE_DIR": str(tmp_path / "cache")}
    if generated:
        env["TRACKSLIP_GENERATED"] = str(generated)
    # the contract row is Python data, so the subprocess adds it before running the CLI
    program = ("import sys; from trackslip_gen import contract; "
               "contract.SOURCES['dummy'] = contract.Source('dummy', '', scenario=lambda s: (0.0,)); "
               "from trackslip_gen.cli import main; sys.exit(main(sys.argv[1:]))")
    done = subprocess.run([sys.executable, "-c", program, "simulate", *RUN, *sets,
                           "--backend", backend, "--out", str(out)],
                          capture_output=True, text=True, env=env, check=False)
    assert done.returncode == 0, done.stderr
    return (out / layout.TRAJECTORY_FILE).read_text()


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["c", "python"])
@pytest.mark.parametrize("sets", [(), ("--set", "controller.law=corrected")])
def test_drivers_run_the_changed_model_with_the_same_results(tree, tmp_path, backend, sets):
    assert _simulate(tmp_path, backend, tree, sets) == _simulate(tmp_path, backend, None, sets)


@pytest.mark.slow
def test_the_api_passes_the_new_input_and_the_fuzzer_agrees(tree, tmp_path):
    folder = tree / layout.C_FLOAT.folder
    for name in (api.WIRING, api.KERNEL_CALLS):  # deta_r, and dummy from it
        assert (folder / name).read_text().count("= ref->deta_r;") == 2 * len(api.LAWS), name
    program = tmp_path / "fuzz"
    subprocess.run(["gcc", "-std=c99", "-O1", f"-I{folder}", str(FUZZER),
                    str(folder / "trackslip_controller.c"), str(folder / "trackslip_model.c"),
                    "-lm", "-o", str(program)], check=True)
    done = subprocess.run([str(program), "20000", "1"], capture_output=True, text=True, check=False)
    assert done.returncode == 0 and "mismatches=0" in done.stdout, done.stdout + done.stderr


def _firmware(tmp_path: Path, generated: Path | None) -> str:
    """The closed-loop firmware of the corrected law built (and, with QEMU, run) from a tree."""
    env = {**os.environ, "TRACKSLIP_GENERATED": str(generated or layout.GENERATED)}
    run = shutil.which("qemu-system-arm") is not None
    program = ("import sys; from pathlib import Path; "
               "from trackslip_gen.mcu import closed_loop, report; "
               "s = report.scenario('corrected'); "
               "elf = closed_loop.build('cortex-m4f', s, Path(sys.argv[1])); "
               f"print(closed_loop.run('cortex-m4f', elf, s.sim.dt) if {run} else elf)")
    done = subprocess.run([sys.executable, "-c", program,
                           str(tmp_path / ("new" if generated else "committed"))],
                          capture_output=True, text=True, env=env, check=False)
    assert done.returncode == 0, done.stderr
    return done.stdout


@pytest.mark.mcu
@pytest.mark.slow
@pytest.mark.skipif(shutil.which("arm-none-eabi-gcc") is None, reason="no ARM toolchain")
def test_the_firmware_builds_and_runs_the_same_from_the_changed_tree(tree, tmp_path):
    """Built from the tree it runs; before the kernel calls were part of the tree, the rig
    wired the committed kernels' arguments into the changed kernel and faulted."""
    new = _firmware(tmp_path, tree)
    if shutil.which("qemu-system-arm") is None:
        assert Path(new.strip()).is_file()
    else:
        assert new == _firmware(tmp_path, None)  # every sample, bit for bit


def test_an_input_missing_from_the_contract_is_named(monkeypatch):
    s = config.load("paper-linear")
    monkeypatch.delitem(contract.SOURCES, "gains")
    with pytest.raises(ValueError, match="input gains of trackslip_closed_loop has no scenario "
                                         "source in the contract table"):
        Loop.of(s)
    with pytest.raises(ValueError, match="input gains of trackslip_controller has no controller "
                                         "API source"):
        api.render_kernel_calls(model_functions())


def test_the_harness_state_layout_is_the_derived_one():
    """loop.STATE, loop.ESTIMATES and the contract's bounds are typed in the harness (it
    does not import SymPy); they must be the derived closed loop's z and bounds."""
    from trackslip_gen.derive import closed_loop

    from trackslip_gen.sim import loop

    assert tuple(s.name for s in closed_loop.STATE) == loop.STATE
    names = [s.name for s in closed_loop.BOUNDS]
    for index, at in loop.ESTIMATES:
        estimate = loop.STATE[index]
        lo, hi = names[at], names[at + 1]
        assert (lo, hi) == (("a_min", "a_max") if estimate == "a_hat" else ("theta_min", "theta_max"))
    s = config.load("paper-linear")
    c = s.controller
    assert contract.SOURCES["bounds"].scenario(s) == (c.a_min, c.a_max, 1 / c.a_max, 1 / c.a_min)
