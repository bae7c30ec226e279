"""Campaign throughput: ``trackslip sweep`` (the batched C driver on Dask) against JAX +
diffrax on the same runs, with the same metrics; the whole command on 10^5 runs; the
client's memory on 10^6.

The spec is issue 11's (`SPEC`: paper-linear, 80 s, DOPRI5 at rtol = atol = 1e-8; slip
level, plant mass, law and three speeds; ``--runs`` random samples times the 3 speeds, 10^4
runs by default). The sweep runs it on a LocalCluster with one worker per core
(`campaign.execute`; its runs/s is the campaign's own, from the first task submitted to the
last result, cluster start-up excluded; the whole call, with the results table, is timed
too). The diffrax side integrates the same scenarios (each loaded by `config.load` from the
same overrides, outside the timing) by ``diffrax.Dopri5`` with a ``PIDController`` at the
same tolerances, restarted at every slip switch, ``jax.pmap(jax.vmap(...))`` over one host
device per core in x64, twice: with the closed loop evaluated node by node from the same
optimised kernel the C driver compiles, and with the derived SymPy closed loop printed by
SymPy's JAX printer (`bench.jax_loop`, `MODELS`); the faster is the reference (issue 22's
goal: the sweep at least 5× its runs/s). Both sample the metrics' windows as the sweep
does (``SaveAt(ts, fn)`` at the 10 ms samples of each segment's last second); the peak
torque is theirs over those samples (the sweep's adds every accepted step, which diffrax
would keep only in a buffer of ``max_steps``), so diffrax does less work than the sweep.
Then: where a run's CPU time goes (`profile_runs`: C, Python; the rest of the sweep's CPU
per run is Dask's and the client's), the largest deviations of â, a and max|e| per segment
from the reference model, the distances of both from DOPRI5 at 1e-12 for the run where â
deviates most (whose the deviation is), the whole ``trackslip sweep`` command on
``--campaign-runs`` (goal ≤ 60 s end to end) and on ``--memory-runs`` short runs (the
client's peak RSS by its own accounting, goal < 1 GB). The machine may be shared: each side
also reports the CPU time it took per run (the workers' and the client's for the sweep, the
process's for diffrax) and the load average, so that a slow wall clock can be told from a
busy machine; the JSON names the commit and the machine.

The C driver clamps the projected estimates after each step (loop.Loop.clamp); diffrax
cannot, so under the corrected law its estimates may stand outside their bounds by up to
a step's error. Run: ``make bench-sweep`` (installs the ``bench`` extra: jax, diffrax);
prints a table and writes build/bench/sweep.json.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from pathlib import Path

import numpy as np

from trackslip_gen import contract, layout, outputs
from trackslip_gen.bench import provenance
from trackslip_gen.sim import config, profile
from trackslip_gen.sim.loop import CLOSED_LOOPS, Loop, initial_state
from trackslip_gen.sweep import campaign, metrics
from trackslip_gen.sweep.spec import Spec, read
from trackslip_gen.wiring import ports

SPEC = {
    "description": "issue 11: paper-linear under slip, mass mismatch, both laws, three speeds",
    "base": "paper-linear", "runs": 10000, "seed": 1,
    "set": {"sim.integrator": "dopri5", "sim.rtol": 1e-8, "sim.atol": 1e-8},
    "axes": {"slip.level": {"uniform": [0.0, 0.5]}, "plant.m": {"uniform": [0.64, 0.96]},
             "controller.law": {"choice": ["derived", "corrected"]},
             "reference.v_r": {"grid": [0.3, 0.5, 0.8]}},
}
GOAL_RATIO, GOAL_CAMPAIGN_S, GOAL_DEVIATION, GOAL_RSS_MB = 5.0, 60.0, 1e-6, 1024
MEMORY_T_END = 0.5  # s: the 10^6-run campaign measures the client's memory, not the runs
COMPARED = ("a_hat_seg", "a_true_seg", "max_e_seg")


def spec_of(runs: int) -> Spec:
    return read({**SPEC, "runs": runs})


def run_sweep(spec: Spec, workers: int) -> tuple:
    """The campaign in memory on a LocalCluster as `campaign.client` makes it: (results,
    summary, timing): the seconds of the call, the CPU seconds of the workers and of this
    process (client and scheduler) over it, the load average at its end (the machine is
    shared: CPU seconds tell the cost whatever else runs)."""
    dask_client, cluster = campaign.client(None, workers)
    try:
        dask_client.wait_for_workers(workers)
        before, own = dask_client.run(time.process_time), time.process_time()
        start = time.perf_counter()
        summary = campaign.execute(spec, scheduler=cluster.scheduler_address,
                                   batch=campaign.batch_size(spec, "c", workers))
        results = summary.pop("results")
        call_s = time.perf_counter() - start
        after, own = dask_client.run(time.process_time), time.process_time() - own
    finally:
        dask_client.close()
        cluster.close()
    workers_cpu = sum(after[w] - before[w] for w in after)
    return results, summary, {"call_s": call_s, "workers_cpu_s": workers_cpu, "client_cpu_s": own,
                              "cpu_ms_per_run": 1e3 * (workers_cpu + own) / len(results),
                              "load_average_1min": os.getloadavg()[0]}


# -- diffrax --------------------------------------------------------------------------------

def _group_key(s: config.Scenario) -> tuple:
    """Runs that one compiled solve can take: the same law, segments and sampling."""
    segs = profile.segments(s.slip, s.sim.t_end)
    return (s.controller.law, tuple((g.t0, g.t1) for g in segs), s.sim.dt, s.sim.output_dt,
            s.sim.rtol, s.sim.atol, s.sim.max_steps)


def _solver(loop, sizes, segs, times, windows, rtol, atol, max_steps):
    """One run's metrics from (z0, segment coefficients, constants): diffrax per segment,
    ``loop`` the closed loop (`jax_loop.evaluator` or `jax_loop.lambdified`), sampled at
    ``times`` (those of the metrics' windows, as the sweep's driver samples)."""
    import diffrax
    import jax.numpy as jnp

    from trackslip_gen.bench.jax_loop import slip

    cuts = np.cumsum(sizes)[:-1].tolist()

    def evaluate(t, z, coefficients, constants):
        i, di = slip(coefficients, t)
        return loop([z, i, di, jnp.zeros(2), *jnp.split(constants, cuts)])

    def field(t, z, args):
        return evaluate(t, z, *args)[0]

    def measure(t, z, args):
        _, e, tau = evaluate(t, z, *args)
        return jnp.stack([jnp.max(jnp.abs(tau)), jnp.max(jnp.abs(e))])

    def solve(z0, coefficients, constants):
        first = measure(0.0, z0, (coefficients[0], constants))
        peak, z, ok, out = first[0], z0, jnp.asarray(True), []
        for k, ((t0, _), ts) in enumerate(zip(segs, times, strict=True)):
            args = (coefficients[k], constants)
            save = diffrax.SaveAt(subs=[diffrax.SubSaveAt(ts=jnp.asarray(ts), fn=measure),
                                        diffrax.SubSaveAt(t1=True)])
            sol = diffrax.diffeqsolve(
                diffrax.ODETerm(field), diffrax.Dopri5(), t0=t0, t1=float(ts[-1]), dt0=None,
                y0=z, args=args, saveat=save, max_steps=max_steps, throw=False,
                stepsize_controller=diffrax.PIDController(rtol=rtol, atol=atol))
            measured, final = sol.ys
            z = final[0]
            window = ts >= windows[k]
            max_e = jnp.max(jnp.where(window, measured[:, 1], -jnp.inf))
            if k == 0 and windows[0] <= 0.0:  # the t = 0 row is in the first window
                max_e = jnp.maximum(max_e, first[1])
            i_end = slip(coefficients[k], float(ts[-1]))[0]
            peak = jnp.maximum(peak, jnp.max(measured[:, 0]))
            ok = ok & (sol.result == diffrax.RESULTS.successful)
            out.append(jnp.stack([z[8], 1.0 / (1.0 - i_end), max_e]))
        return ok, peak, jnp.stack(out)
    return solve


MODELS = ("kernel graph", "sympy")  # the two JAX closed loops of bench.jax_loop


def _loop(model: str, name: str):
    """The JAX closed loop ``name`` as `MODELS` says."""
    from trackslip_gen.bench.jax_loop import derived_closed_loop, evaluator, lambdified

    if model == "sympy":
        return lambdified(derived_closed_loop(name))
    from trackslip_gen.emit import kernels
    from trackslip_gen.functions import model_functions

    kernel, = kernels([model_functions()[name]])
    return evaluator(kernel)


def run_diffrax(spec: Spec, lanes: int, model: str) -> dict:
    """The spec's runs by diffrax with the closed loop ``model`` (`MODELS`): metrics by
    run, and the timings."""
    import jax

    start = time.perf_counter()
    points = spec.points()
    scenarios = [config.load(spec.base, spec.overrides(p)) for p in points]
    groups: dict[tuple, list[int]] = {}
    for n, s in enumerate(scenarios):
        groups.setdefault(_group_key(s), []).append(n)
    prepared = time.perf_counter() - start
    devices = jax.local_device_count()
    per_call = lanes * devices
    rows: dict[int, dict] = {}
    compile_s = solve_s = solve_cpu = 0.0
    for key, members in groups.items():
        law, s = key[0], scenarios[members[0]]
        kernel_name = CLOSED_LOOPS[law]
        sizes = [size for name, size in ports(kernel_name)[0] if name not in contract.DRIVEN]
        segs = profile.segments(s.slip, s.sim.t_end)
        windows = [g.t1 - metrics.LAST_SECOND for g in segs]
        times = [t[t >= w] for g, w in zip(segs, windows, strict=True)
                 for t in [profile.sample_times(g, s.sim.dt, s.sim.output_dt)]]
        solve = _solver(_loop(model, kernel_name), sizes, [(g.t0, g.t1) for g in segs], times, windows,
                        s.sim.rtol, s.sim.atol, s.sim.max_steps)
        z0 = np.array([initial_state(scenarios[n]) for n in members])
        coefficients = np.array([[g.coefficients() for g in profile.segments(scenarios[n].slip,
                                                                             scenarios[n].sim.t_end)]
                                 for n in members])
        constants = np.array([Loop.of(scenarios[n]).array() for n in members])
        mapped = jax.pmap(jax.vmap(solve)) if devices > 1 else jax.jit(jax.vmap(solve))

        def chunk(array, begin):
            part = array[begin:begin + per_call]
            part = np.concatenate([part, np.repeat(part[:1], per_call - len(part), axis=0)])
            return part.reshape(devices, lanes, *part.shape[1:]) if devices > 1 else part
        t0 = time.perf_counter()
        compiled = mapped.lower(chunk(z0, 0), chunk(coefficients, 0), chunk(constants, 0)).compile()
        compile_s += time.perf_counter() - t0
        t0, cpu0 = time.perf_counter(), time.process_time()
        for begin in range(0, len(members), per_call):
            ok, peak, per = (np.asarray(v).reshape(per_call, *np.shape(v)[2 if devices > 1 else 1:])
                             for v in compiled(chunk(z0, begin), chunk(coefficients, begin),
                                               chunk(constants, begin)))
            for j, n in enumerate(members[begin:begin + per_call]):
                row = {"diverged": not bool(ok[j]), "peak_abs_tau": float(peak[j])}
                for k, (a_hat, a_true, max_e) in enumerate(per[j]):
                    row.update({f"a_hat_seg{k}": float(a_hat), f"a_true_seg{k}": float(a_true),
                                f"max_e_seg{k}": float(max_e)})
                rows[n] = row
        solve_s += time.perf_counter() - t0
        solve_cpu += time.process_time() - cpu0
    return {"model": model, "rows": rows, "runs": len(points), "devices": devices, "lanes_per_device": lanes,
            "groups": len(groups), "prepare_s": prepared, "compile_s": compile_s,
            "solve_s": solve_s, "runs_per_s": len(points) / solve_s,
            "cpu_ms_per_run": 1e3 * solve_cpu / len(points), "load_average_1min": os.getloadavg()[0]}


def deviations(results, rows: dict[int, dict]) -> dict:
    """The largest |sweep − diffrax| of each compared metric over the runs both finished."""
    out: dict[str, float] = {}
    both = [r for r in results.to_dict("records")
            if not r["diverged"] and r["error"] == "" and not rows[r["run"]]["diverged"]]
    for column in [c for c in results.columns if c.startswith(COMPARED)] + ["peak_abs_tau"]:
        values = [abs(r[column] - rows[r["run"]][column]) for r in both
                  if not math.isnan(r[column])]
        out[column] = max(values) if values else math.nan
    out["runs_compared"] = len(both)
    return out


def reference_check(spec: Spec, results, rows: dict[int, dict], tolerance: float = 1e-12) -> dict:
    """For the run whose â deviates most between the two: each side's distance from the C
    driver's DOPRI5 at ``tolerance`` (which of the two the deviation is)."""
    from trackslip_gen.sim.run import simulate

    hat = [c for c in results.columns if c.startswith("a_hat_seg")]
    done = results[~results["diverged"] & (results["error"] == "")]
    done = done[[not rows[n]["diverged"] for n in done["run"]]]
    gap = done.apply(lambda r: max(abs(r[c] - rows[r["run"]][c]) for c in hat), axis=1)
    run = int(done.loc[gap.idxmax(), "run"])
    overrides = [*spec.overrides(spec.points()[run]), f"sim.rtol={tolerance!r}", f"sim.atol={tolerance!r}"]
    reference = metrics.of_result(simulate(config.load(spec.base, overrides), "c"))
    sweep_row = results.set_index("run").loc[run]
    columns = [c for c in results.columns if c.startswith(("a_hat_seg", "max_e_seg"))]
    return {"run": run, "tolerance": tolerance,
            "sweep": max(abs(sweep_row[c] - reference[c]) for c in columns),
            "diffrax": max(abs(rows[run][c] - reference[c]) for c in columns)}


# -- where a run's time goes, and the whole command ----------------------------------------

def profile_runs(spec: Spec, n: int = 200, repeats: int = 5) -> dict:
    """CPU ms per run of one worker's batch, split: the C driver's call, the rest of the
    batch's Python (binding, validating and packing the scenarios, the rows); medians of
    ``repeats`` batches of the spec's first ``n`` runs, in this process, on one core."""
    from trackslip_gen.sim import cdriver

    points, fixed = spec.points(0, n), spec.overrides({})
    campaign.run_batch(spec.base, fixed, 0, points[:2], "c")  # compile and load the driver
    library, spent = cdriver.library("c"), [0.0]
    call = library.trackslip_sim_batch

    def timed(*args):
        start = time.process_time()
        call(*args)
        spent[0] += time.process_time() - start

    library.trackslip_sim_batch = timed
    totals, c_parts = [], []
    try:
        for _ in range(repeats):
            spent[0], start = 0.0, time.process_time()
            campaign.run_batch(spec.base, fixed, 0, points, "c")
            totals.append(time.process_time() - start)
            c_parts.append(spent[0])
    finally:
        library.trackslip_sim_batch = call
    total, c = float(np.median(totals)) / len(points), float(np.median(c_parts)) / len(points)
    return {"runs": len(points), "total_ms": 1e3 * total, "c_ms": 1e3 * c, "python_ms": 1e3 * (total - c)}


def run_command(spec: Spec, workers: int, extra: tuple[str, ...] = ()) -> dict:
    """The whole ``trackslip sweep`` command on ``spec`` (written to a temporary folder, as
    its output): the seconds from its start to its exit, and its summary.json."""
    import subprocess
    import sys
    import tempfile

    with tempfile.TemporaryDirectory(prefix="trackslip-bench-") as folder:
        path = Path(folder) / "spec.toml"
        path.write_text(_toml(spec), encoding="utf-8")
        argv = [str(Path(sys.executable).parent / "trackslip"), "sweep", str(path), "--out",
                str(Path(folder) / "out"), "--workers", str(workers), "--quiet", "--no-figures", *extra]
        start = time.perf_counter()
        done = subprocess.run(argv, capture_output=True, text=True, check=False)
        seconds = time.perf_counter() - start
        if done.returncode != 0:
            raise RuntimeError(f"trackslip sweep failed: {done.stderr.strip()}")
        summary = json.loads((Path(folder) / "out" / "summary.json").read_text(encoding="utf-8"))
    return {"command_s": seconds, **{k: summary[k] for k in (
        "runs", "wall_time_s", "runs_per_s", "workers", *metrics.STATUSES, "tracked",
        "client_peak_rss_mb")}, "load_average_1min": os.getloadavg()[0]}


def _toml(spec: Spec) -> str:
    """The spec as the TOML text `spec.read` reads back to it."""
    table = spec.as_dict()
    lines = [f"base = {json.dumps(table['base'])}", f"runs = {table['runs']}", f"seed = {table['seed']}",
             "[set]", *(f"{json.dumps(k)} = {json.dumps(v)}" for k, v in table["set"].items()), "[axes]"]
    lines += [f"{json.dumps(k)} = {{ {kind} = {json.dumps(values)} }}"
              for k, axis in table["axes"].items() for kind, values in axis.items()]
    return "\n".join(lines) + "\n"


# -- the report -----------------------------------------------------------------------------

def table(data: dict) -> str:
    s, dev, ref = data["sweep"], data["deviation"], data["diffrax"][data["reference_model"]]
    lines = ["| | runs | runs/s | CPU ms/run | load (1 min) | time |", "|---|---|---|---|---|---|",
             f"| sweep (batched C, {s['workers']} Dask workers) | {s['runs']} | {s['runs_per_s']:.0f} | "
             f"{s['cpu_ms_per_run']:.2f} | {s['load_average_1min']:.2f} | {s['wall_time_s']:.1f} s "
             f"campaign, {s['call_s']:.1f} s with the results table |"]
    for model, d in data["diffrax"].items():
        lines.append(f"| JAX + diffrax Dopri5, {model} ({d['devices']} devices × {d['lanes_per_device']} "
                     f"lanes) | {d['runs']} | {d['runs_per_s']:.0f} | {d['cpu_ms_per_run']:.2f} | "
                     f"{d['load_average_1min']:.2f} | {d['solve_s']:.1f} s solve, {d['compile_s']:.1f} s "
                     f"compile, {d['prepare_s']:.1f} s inputs |")
    ratio, goals = data["ratio"], data["goals"]
    lines += ["", f"sweep / the faster diffrax model ({data['reference_model']}, {ref['runs_per_s']:.0f} "
              f"runs/s): {ratio:.2f} (goal ≥ {goals['ratio']:g}: "
              f"{'met' if ratio >= goals['ratio'] else 'not met'})"]
    p = data["profile"]
    lines.append(f"CPU ms a run: C {p['c_ms']:.3f}, Python {p['python_ms']:.3f} (one batch of {p['runs']} "
                 f"in one process), Dask and the client {p['dask_ms']:.3f} "
                 f"(the sweep's {s['cpu_ms_per_run']:.3f} less the batch's)")
    worst = max(v for k, v in dev.items() if k.startswith(("a_hat", "max_e")) and not math.isnan(v))
    met = "met" if worst <= goals["deviation"] else "not met"
    lines.append(f"largest deviation of â and max|e| per segment from {data['reference_model']} over "
                 f"{dev['runs_compared']} runs: {worst:.2e} (goal ≤ {goals['deviation']:g}: {met})")
    lines += [f"  {k}: {v:.2e}" for k, v in dev.items() if k != "runs_compared"]
    r = data["reference"]
    lines.append(f"run {r['run']} (the largest â deviation) against DOPRI5 at {r['tolerance']:g}: "
                 f"sweep {r['sweep']:.2e}, diffrax {r['diffrax']:.2e} (â and max|e| per segment)")
    for name, goal in (("campaign", goals["campaign_s"]), ("memory", None)):
        if name in data:
            c = data[name]
            lines.append(f"{c['runs']}-run `trackslip sweep`: {c['command_s']:.1f} s end to end "
                         f"({c['wall_time_s']:.1f} s of runs, {c['runs_per_s']:.0f} runs/s), client peak RSS "
                         f"{c['client_peak_rss_mb']:.0f} MB, load {c['load_average_1min']:.2f}"
                         + (f"; goal ≤ {goal:g} s: {'met' if c['command_s'] <= goal else 'not met'}"
                            if goal else f"; goal < {goals['rss_mb']:g} MB: "
                            f"{'met' if c['client_peak_rss_mb'] < goals['rss_mb'] else 'not met'}"))
    return "\n".join(lines)


def _timing(results, summary: dict, timing: dict) -> dict:
    keys = ("runs", "wall_time_s", "runs_per_s", "workers", *metrics.STATUSES, "tracked")
    return {**{k: summary[k] for k in keys}, **timing}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3334, help="random samples (× 3 speeds)")
    parser.add_argument("--campaign-runs", type=int, default=100000,
                        help="runs of the timed `trackslip sweep` command (0: skip it)")
    parser.add_argument("--memory-runs", type=int, default=1000000,
                        help="runs of the short campaign whose client memory is measured (0: skip it)")
    parser.add_argument("--lanes", type=int, default=64, help="vmap lanes per device and call")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--out", type=Path, default=layout.BENCH_OUT / "sweep.json")
    args = parser.parse_args()
    try:
        outputs.json_target(args.out)  # refuse a bad --out before minutes of work
    except outputs.OutputError as error:
        parser.exit(2, f"error: {error}\n")
    # one host device per core for pmap; set before jax is imported
    os.environ.setdefault("XLA_FLAGS", f"--xla_force_host_platform_device_count={args.workers}")
    import jax

    jax.config.update("jax_enable_x64", True)
    measured_on = provenance.record()
    spec = spec_of(args.runs)
    print(f"sweep: {spec.total} runs on {args.workers} workers …", flush=True)
    results, summary, timing = run_sweep(spec, args.workers)
    diffrax = {}
    for model in MODELS:
        print(f"diffrax, {model}: the same {spec.total} runs …", flush=True)
        diffrax[model] = run_diffrax(spec, args.lanes, model)
    reference = max(diffrax, key=lambda m: diffrax[m]["runs_per_s"])
    rows = diffrax[reference]["rows"]
    data = {"provenance": measured_on, "jax": jax.__version__, "spec": spec.as_dict(),
            "goals": {"ratio": GOAL_RATIO, "campaign_s": GOAL_CAMPAIGN_S, "deviation": GOAL_DEVIATION,
                      "rss_mb": GOAL_RSS_MB},
            "sweep": _timing(results, summary, timing), "profile": profile_runs(spec),
            "diffrax": {m: {k: v for k, v in d.items() if k != "rows"} for m, d in diffrax.items()},
            "reference_model": reference,
            "diffrax_diverged": sum(r["diverged"] for r in rows.values()),
            "deviation": deviations(results, rows),
            "reference": reference_check(spec, results, rows)}
    data["ratio"] = data["sweep"]["runs_per_s"] / diffrax[reference]["runs_per_s"]
    # the sweep's CPU a run less one batch's in one process: Dask's and the client's share
    data["profile"]["dask_ms"] = data["sweep"]["cpu_ms_per_run"] - data["profile"]["total_ms"]
    grid = math.prod(len(a.values) for a in spec.axes if a.kind == "grid")
    if args.campaign_runs > 0:
        big = spec_of(math.ceil(args.campaign_runs / grid))
        print(f"`trackslip sweep` of {big.total} runs …", flush=True)
        data["campaign"] = run_command(big, args.workers)
    if args.memory_runs > 0:
        many = read({**SPEC, "runs": math.ceil(args.memory_runs / grid),
                     "set": {**SPEC["set"], "sim.t_end": MEMORY_T_END}})
        print(f"`trackslip sweep` of {many.total} runs of {MEMORY_T_END:g} s …", flush=True)
        data["memory"] = run_command(many, args.workers)
    print(table(data))
    print(f"wrote {outputs.write_json(args.out, data)}")


if __name__ == "__main__":
    main()
