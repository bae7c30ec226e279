"""The C backends: the whole loop in C around the generated kernels (c, c_f32).

templates/sim/driver.c.j2 is rendered with the generated header and source pasted in
(one translation unit, so the compiled library's cache key covers the kernels too), the
call of each law's closed loop wired from the generated layout (`wiring.ports`, the
contract's `DRIVEN` inputs from the driver's locals, the others from the loop's constants),
the tableaux (`tableau.RK4`, `tableau.DOPRI5`) as C tables and the runtime C of
templates/sim/runtime/ pasted (`runtime_c`, in `sil.loop_context`: the integrators' stages,
DOPRI5's step control, its sink and the batch, the sampled loop on the host and its
records, sensors and noise); compiled once by
trackslip_gen.native and called through ctypes: RK4 per chunk of steps, DOPRI5 per segment,
or many DOPRI5 runs per call with only their measures returned (trackslip_gen.sim.batch,
whose record layouts the driver is rendered with).
"""

from __future__ import annotations

import ctypes
import dataclasses
import hashlib
import os
import time
from collections.abc import Callable
from fractions import Fraction
from functools import cache

import numpy as np

from trackslip_gen import contract, layout, native, wiring
from trackslip_gen.api_spec import FILTERS, Filter
from trackslip_gen.sim import engine, entry_points, profile, records, sil
from trackslip_gen.sim.config import Scenario, Sim
from trackslip_gen.sim.entry_points import doubles
from trackslip_gen.sim.errors import DivergenceError
from trackslip_gen.sim.loop import CLOSED_LOOPS, ESTIMATES, LAWS, NZ, ROW, STATE, Loop, initial_state
from trackslip_gen.sim.profile import Segment
from trackslip_gen.sim.rk4 import diverged
from trackslip_gen.tableau import DOPRI5, RK4, Tableau, over_common_denominator
from trackslip_gen.templating import render
from trackslip_gen.wiring import ports

_L = ctypes.POINTER(ctypes.c_long)


# trackslip_sim_dopri5's failures: its return code, the C name the driver is rendered with
# (SIM_E_*), and what each means
ADAPTIVE_FAILURES = {
    -1: ("SIM_E_MIN_STEP",
         "the DOPRI5 step size fell below sim.min_step = {min_step:g} s (or 10 ulp of t): the "
         "closed loop diverged, is too stiff for an explicit method, or sim.rtol = {rtol:g}, "
         "sim.atol = {atol:g} cannot be met"),
    -2: ("SIM_E_MAX_STEPS",
         "DOPRI5 took sim.max_steps = {max_steps} steps in one slip segment: loosen sim.rtol/"
         "sim.atol or raise sim.max_steps"),
    -3: ("SIM_E_DIVERGED",
         "the closed loop diverged (a state component is not finite or exceeds "
         "sim.state_bound = {state_bound:g})"),
}


# What the driver's sim_rhs passes for the driven inputs and where the outputs go (its
# locals; trackslip_gen.contract.DRIVEN).
DRIVEN_ARGUMENTS = {"z": "zc", "i": "&slip", "di": "&slip_rate", "noise": "noise_c"}
RESULTS = {"zdot": "dzc", "e": "e", "tau": "tau"}


def driver_source(backend: str, f: Filter = FILTERS[0]) -> str:
    """The rendered driver for ``backend`` (one of `layout.C_BACKENDS`), its sampled loop's
    estimator API that of filter ``f`` (in its folder of the backend's, `api_spec.FILTERS`)."""
    target = layout.C_BACKENDS[backend]
    folder, model = target.directory(), layout.MODEL_BASENAME
    est_folder = folder / f.folder
    laws = [law_context(n, law) for n, law in enumerate(LAWS)]
    kernels = [law["kernel"] for law in laws]
    fixed = fixed_context(RK4)
    return render("sim/driver.c.j2", precision=target.precision, rk=rk_context(DOPRI5),
                  **sil.loop_context(fixed, f), sil=sil.host_context(f),
                  api_header=(folder / f"{layout.API_BASENAME}.h").read_text(encoding="utf-8"),
                  api_source=(folder / f"{layout.API_BASENAME}.c").read_text(encoding="utf-8"),
                  estimator=[path.read_text(encoding="utf-8") for path in
                             (folder / f"{layout.ESTIMATOR_BASENAME}.c",
                              est_folder / f"{layout.EST_API_BASENAME}.c",
                              est_folder / f"{layout.EST_LATE_BASENAME}.c")],
                  laws=laws, state=STATE, driver_sizes=[
                      ("SIM_NZ", NZ), *row_defines(),
                      ("SIM_NNOISE", f"{_driven_size(kernels[0], 'noise')} /* noise values a step */"),
                      ("SIM_NC", f"{max(law['n_constants'] for law in laws)} /* the most constant "
                                 "inputs of a closed loop */")],
                  work=wiring.work_sizes(kernels, "SIM"),
                  entry_points=entry_points.declarations(), engine=engine_context(),
                  estimates=ESTIMATES, batch=records.context(),
                  failures=[(name, code) for code, (name, _) in ADAPTIVE_FAILURES.items()],
                  kernels=target.files(model),
                  header=(folder / f"{model}.h").read_text(encoding="utf-8"),
                  source=(folder / f"{model}.c").read_text(encoding="utf-8"))


def engine_context() -> dict:
    """An external plant's sample (`engine.SAMPLE`'s first `engine.MEASURED`): its size and
    where the slip is; it starts as a sample of the sampled loop (q, xi, eta), in its order."""
    loop_sample = (*STATE[:sil.sizes()["NQ"] + sil.sizes()["NXI"]], "v", "omega")
    if engine.SAMPLE[:len(loop_sample)] != loop_sample:
        raise ValueError(f"engine.SAMPLE starts {engine.SAMPLE[:len(loop_sample)]}, not the "
                         f"sampled loop's sample {loop_sample}")
    return {"size": engine.MEASURED, "i": engine.SAMPLE.index("i")}


def law_context(index: int, law: str) -> dict:
    """One law's closed-loop call: its kernel, ``arg``/``res`` lines, constants layout."""
    kernel = CLOSED_LOOPS[law]
    arguments, at, bounds_at = dict(DRIVEN_ARGUMENTS), 0, -1
    for name, size in ports(kernel)[0]:
        if name not in contract.DRIVEN:
            arguments[name], bounds_at = f"loop->c + {at}", at if name == "bounds" else bounds_at
            at += size
    return {"index": index, "name": law, "kernel": kernel,
            "wiring": wiring.call(kernel, arguments, RESULTS),
            "n_constants": at, "bounds_at": bounds_at}


def _driven_size(kernel: str, name: str) -> int:
    return dict(ports(kernel)[0])[name]


def row_defines() -> list[tuple[str, object]]:
    """The recorded row's layout (`loop.ROW`) as the driver's #defines for sim_row: its size
    (its fields named), the numbers of errors and torques, and where they, a_hat and i are."""
    e = [n for n in ROW if n.startswith("e")]
    tau = [n for n in ROW if n.startswith("tau_")]
    return [("SIM_ROW", f"{len(ROW)} /* {', '.join(ROW)} */"), ("SIM_NE", len(e)),
            ("SIM_NTAU", len(tau)), ("SIM_ROW_TAU", ROW.index(tau[0])), ("SIM_ROW_E", ROW.index(e[0])),
            ("SIM_ROW_A_HAT", ROW.index("a_hat")), ("SIM_ROW_I", ROW.index("i"))]


def fixed_context(tableau: Tableau) -> dict:
    """A fixed-step method as the C tables of templates/sim/sil.c.j2: each row of ``a`` (padded
    to the stages) and ``b`` as integer numerators over a denominator, each c as (numerator,
    denominator), all written as double literals."""
    n = tableau.stages

    def row(weights: tuple[Fraction, ...]) -> tuple[list[str], str]:
        numerators, denominator = over_common_denominator((*weights, *(Fraction(0),) * (n - len(weights))))
        return [f"{x}.0" for x in numerators], f"{denominator}.0"

    return {"name": tableau.name, "title": tableau.title, "stages": n,
            "a": [row(a) for a in tableau.a], "b": row(tableau.b),
            "c": [(f"{c.numerator}.0", f"{c.denominator}.0") for c in tableau.c]}


def rk_context(tableau: Tableau) -> dict:
    """An embedded pair as the C tables the driver renders (each entry a correctly rounded
    double: `_literal`): c, the rows of a padded to the stages, e, the dense output's p and
    the stages whose row of p is not all zero."""
    n = tableau.stages
    return {"name": tableau.name, "title": tableau.title, "stages": n,
            "error_order": tableau.error_order,
            "c": [_literal(c) for c in tableau.c],
            "a": [[_literal(a) for a in (*row, *(Fraction(0),) * (n - len(row)))] for row in tableau.a],
            "e": [_literal(e) for e in tableau.e],
            "p": [[_literal(p) for p in row] for row in tableau.p],
            "dense_rows": [s for s, row in enumerate(tableau.p) if any(row)]}


def _literal(value: Fraction) -> str:
    """A C double expression for ``value``: the correctly rounded quotient of two integers."""
    if value.denominator == 1:
        return f"{value.numerator}.0"
    return f"({value.numerator}.0 / {value.denominator}.0)"


@cache
def library(backend: str, f: Filter = FILTERS[0]) -> ctypes.CDLL:
    """The compiled driver (built on first use, then taken from the cache directory), its
    sampled loop's estimator that of filter ``f``."""
    source = driver_source(backend, f)
    # named by its content: processes simulating different generated trees
    # ($TRACKSLIP_GENERATED) never overwrite each other's source before it compiles
    digest = hashlib.sha256(source.encode()).hexdigest()[:16]
    path = layout.cache_dir() / "sim" / f"trackslip_sim_{backend}_{f.name}-{digest}.c"
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists():
        partial = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        partial.write_text(source, encoding="utf-8")
        os.replace(partial, path)
    target = layout.C_BACKENDS[backend]
    # the pasted API source includes its headers: they are found beside it (-I), the
    # filter's estimator API's first
    built = native.build(path, (f"-I{target.directory() / f.folder}", f"-I{target.directory()}"),
                         precision=target.precision)
    return entry_points.bind(ctypes.CDLL(str(built.path)))



class CStepper:
    """The `PythonStepper` interface run by the compiled driver, and its DOPRI5."""

    def __init__(self, backend: str, s: Scenario) -> None:
        loop = Loop.of(s)
        self.dll = library(backend)
        self.constants = np.ascontiguousarray(loop.array())
        self.law = LAWS.index(loop.law)
        self.sim = s.sim
        self.limits = np.array([s.sim.min_step, float(s.sim.max_steps), s.sim.state_bound])

    def sample(self, seg: Segment, h: float, k: int, noise: np.ndarray | None,
               z: np.ndarray) -> np.ndarray:
        """The recorded row (t, z, i, e, τ) at the k-th grid point of the segment."""
        row = np.empty(len(ROW))
        coefficients = np.array(seg.coefficients())
        self.dll.trackslip_sim_sample(doubles(self.constants), self.law, doubles(coefficients), h, k,
                                      doubles(noise), doubles(z), doubles(row))
        return row

    def chunk(self, seg: Segment, h: float, n: int, every: int, k_begin: int, k_end: int,
              noise: np.ndarray | None, z: np.ndarray, rows: np.ndarray) -> int:
        """Steps k_begin..k_end−1 in C; see `PythonStepper.chunk`."""
        coefficients = np.array(seg.coefficients())
        t_fail = np.zeros(1)
        count = self.dll.trackslip_sim_chunk(
            doubles(self.constants), self.law, doubles(coefficients), h, n, every, k_begin, k_end,
            doubles(None if noise is None else np.ascontiguousarray(noise)), self.sim.state_bound,
            doubles(z), doubles(rows), doubles(t_fail))
        if count < 0:
            raise diverged(float(t_fail[0]), self.sim.state_bound)
        return count

    def dopri5(self, seg: Segment, times: np.ndarray, rtol: np.ndarray, atol: np.ndarray,
               z: np.ndarray, rows: np.ndarray) -> tuple[int, int]:
        """DOPRI5 from seg.t0 to times[-1], a row at each time (z advances in place);
        returns the (accepted, rejected) steps."""
        coefficients = np.array(seg.coefficients())
        steps, t_fail = np.zeros(2, dtype=ctypes.c_long), np.zeros(1)
        count = self.dll.trackslip_sim_dopri5(
            doubles(self.constants), self.law, doubles(coefficients), doubles(times), len(times),
            doubles(rtol), doubles(atol), doubles(self.limits), doubles(z), doubles(rows),
            steps.ctypes.data_as(_L), doubles(t_fail))
        if count < 0:
            raise failure(count, float(t_fail[0]), self.sim)
        return int(steps[0]), int(steps[1])


def failure(code: int, t_fail: float, sim: Sim) -> DivergenceError:
    """The error of trackslip_sim_dopri5's failure ``code`` at ``t_fail`` (ADAPTIVE_FAILURES)."""
    reason = ADAPTIVE_FAILURES[code][1].format(**dataclasses.asdict(sim))
    return DivergenceError(f"the run stopped at t = {t_fail:.6g} s: {reason}", t_fail)


def integrate(s: Scenario, backend: str, segments: list[Segment],
              progress: Callable[[int, int], None] | None
              ) -> tuple[np.ndarray, list[slice], int, int, float]:
    """(rows, rows of each segment, accepted and rejected steps, wall time) of DOPRI5 at
    ``sim.rtol``/``sim.atol``, restarted at every slip switch, sampled like RK4."""
    stepper = CStepper(backend, s)
    rtol, atol = np.full(NZ, s.sim.rtol), np.full(NZ, s.sim.atol)
    times = [profile.sample_times(seg, s.sim.dt, s.sim.output_dt) for seg in segments]
    rows = np.empty((1 + sum(map(len, times)), len(ROW)))
    z = initial_state(s)
    rows[0] = stepper.sample(segments[0], 0.0, 0, None, z)
    count, accepted, rejected, wall, segment_rows = 1, 0, 0, 0.0, []
    for n_seg, (seg, seg_times) in enumerate(zip(segments, times, strict=True)):
        start = time.perf_counter()
        steps = stepper.dopri5(seg, seg_times, rtol, atol, z, rows[count:])
        wall += time.perf_counter() - start
        accepted, rejected = accepted + steps[0], rejected + steps[1]
        segment_rows.append(slice(0 if n_seg == 0 else count, count + len(seg_times)))
        count += len(seg_times)
        if progress is not None:
            progress(n_seg + 1, len(segments))
    return rows, segment_rows, accepted, rejected, wall
