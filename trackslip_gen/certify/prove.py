"""`make prove`: Frama-C's Eva on harnesses of the public C API, both precisions.

Each harness (templates/certify/harness.c, ordinary C, over the harness.h that
templates/certify/harness.h.j2 renders for its entry) calls one entry point with every input an
interval of `ENVELOPE` (the robot and gains of the paper's Section 4, the estimates
anywhere in their bounds) and asserts what the API promises: a successful call's results
finite, |tau| <= tau_max, a_hat and a_hat_lr in [a_min, a_max], theta_hat in [1/a_max,
1/a_min], p_hat finite; a
non-finite result only with TRACKSLIP_E_OUTPUT.  Eva proves the absence of run-time
errors (overflow to infinity, NaN, division by zero, invalid memory access, reads of
uninitialised values) for every input of the envelope, on the C as written: one rounding
per operation, no contraction into fused multiply-adds.  Per entry point the JSON report
(and the page rendered from it) gives the alarms, the statuses of the assertions, the
coverage and the ranges Eva computed.  `IEEE_INTERMEDIATES` lists the harnesses whose
intermediates may be non-finite, with the reason.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from trackslip_gen import api_spec, layout, outputs
from trackslip_gen.emit.c import literal
from trackslip_gen.est_api import committed
from trackslip_gen.templating import render, written_out

MACHDEP = "x86_32"  # ILP32 with IEEE float and double, as the Cortex-M's EABI (no ARM machdep)
# trackslip_params and trackslip_gains by field name (rendered in the structs' order,
# api_spec): the README's robot, the skid law's tracked point d, the paper's gains
PARAMS = {"b": 0.65, "r": 0.35, "m": 0.80, "I": 0.0608, "d": 0.0}
GAINS = {"k1": 6.0, "k2": 8.0, "k3": 6.0, "k4": 10.0, "gamma": 10.0, "gamma2": 0.1, "gamma_p": 1.0,
         "kappa": 5.0}
LIMITS = {"a_min": 1.0, "a_max": 10.0, "tau_max": 5.0}
NOISE = {"q": (1e-6, 1e-6, 1e-6, 1e-4, 1e-8), "sigma_gyro": 0.005, "sigma_pose": (0.01,) * 3,
         "s0": (0.0, 0.0, 0.0, 1.0, 0.0),
         "P0": (1e-4, 0, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4, 0, 0, 0.04, 0, 1e-4)}
# The operating envelope: C lvalue, low, high (SI units; angles within a turn either way).
ENVELOPE = {
    "step": (("q[0]", -10.0, 10.0), ("q[1]", -10.0, 10.0), ("q[2]", -4.0, 4.0),
             ("xi[0]", -10.0, 10.0), ("xi[1]", -10.0, 10.0),
             ("eta[0]", -2.0, 2.0), ("eta[1]", -2.0, 2.0),
             ("ref.qr[0]", -10.0, 10.0), ("ref.qr[1]", -10.0, 10.0), ("ref.qr[2]", -4.0, 4.0),
             ("ref.eta_r[0]", -1.0, 1.0), ("ref.eta_r[1]", -1.0, 1.0),
             ("ref.deta_r[0]", -1.0, 1.0), ("ref.deta_r[1]", -1.0, 1.0),
             ("ref.qr_carry[0]", 0.0, 0.0), ("ref.qr_carry[1]", 0.0, 0.0),
             ("ref.qr_carry[2]", 0.0, 0.0), ("dt", 1e-4, 1e-2)),
    "estimator": (("est.state.s[0]", -100.0, 100.0), ("est.state.s[1]", -100.0, 100.0),
                  ("est.state.s[2]", -4.0, 4.0), ("est.state.s[3]", 0.1, 1.0),
                  ("est.state.s[4]", -0.1, 0.1), ("xi[0]", -10.0, 10.0),
                  ("xi[1]", -10.0, 10.0), ("dt", 1e-4, 1e-2)),
    "gyro": (("z_gyro", -12.0, 12.0),),
    "pose": (("z[0]", -100.0, 100.0), ("z[1]", -100.0, 100.0), ("z[2]", -4.0, 4.0)),
    "P": (-1.0, 1.0),  # every stored covariance entry
    "p_hat": (-10.0, 10.0),  # every lumped parameter's estimate of the skid law
}

BOXES = ("P", "p_hat")  # ENVELOPE's (low, high) of every entry of an array


@dataclass(frozen=True)
class Entry:
    name: str  # the harness
    kind: str  # "step", "predict", "output"
    header: str
    sources: tuple[str, ...]
    law: str = ""


HARNESS = "harness"  # templates/certify/: the harness (C) and what it analyses (its header)
_API = (f"{layout.API_BASENAME}.c", f"{layout.MODEL_BASENAME}.c")
_EST = (f"{layout.EST_API_BASENAME}.c", f"{layout.ESTIMATOR_BASENAME}.c")
ENTRIES = (
    Entry("trackslip_ctl_step_derived", "step", f"{layout.API_BASENAME}.h", _API,
          "TRACKSLIP_LAW_DERIVED"),
    Entry("trackslip_ctl_step_corrected", "step", f"{layout.API_BASENAME}.h", _API,
          "TRACKSLIP_LAW_CORRECTED"),
    Entry("trackslip_ctl_step_skid", "step", f"{layout.API_BASENAME}.h", _API, "TRACKSLIP_LAW_SKID"),
    Entry("trackslip_est_predict", "predict", f"{layout.EST_API_BASENAME}.h", _EST),
    Entry("trackslip_est_update_gyro", "gyro", f"{layout.EST_API_BASENAME}.h", _EST),
    Entry("trackslip_est_update_pose", "pose", f"{layout.EST_API_BASENAME}.h", _EST),
    Entry("trackslip_est_output", "output", f"{layout.EST_API_BASENAME}.h", _EST),
)
# (entry, precision) whose intermediates may be IEEE infinities or NaN (Eva's
# -warn-special-float none: not alarms), and why; its assertions still prove that every
# state the call takes is finite.
IEEE_INTERMEDIATES = {
    ("trackslip_est_update_pose", "float"): "three scalar updates in turn (psi, X, Y), each "
    "dividing by S >= sigma^2 (the floor): a box of independent entries of P holds matrices "
    "far from positive semi-definite, for which a gain reaches (that entry)/sigma^2, and the "
    "later updates multiply the first one's bounds by such gains again, so Eva's bounds of "
    "the intermediates leave float's range (alarms when a non-finite value is one, also with "
    "the variances in [0, 1] and every covariance within +-1e-4; -eva-subdivide-non-linear, "
    "the equality and octagon domains do not help).  A "
    "covariance's correlation bound |P_ij| <= sqrt(P_ii P_jj) keeps them finite, but "
    "intervals of the entries cannot express it.  So the intermediates may overflow, and the "
    "call takes the new state only when each entry equals itself (not NaN) and lies within "
    "the largest finite value (trackslip_est_commit_compared: comparisons, which Eva narrows "
    "by), else returns "
    "TRACKSLIP_E_OUTPUT: the assertions prove the state taken finite.  In double the "
    "intermediates stay finite (the default analysis).",
}
_ALARMS = re.compile(r"^\s*(\d+) alarms? generated by the analysis")
_NO_ALARM = re.compile(r"^\s*No alarm generated", re.MULTILINE)
_COVERAGE = re.compile(r"(\d+) statements reached \(out of (\d+)\)")
_SHOW = re.compile(r"Frama_C_show_each_(ok|rc):\s*(.*)$", re.MULTILINE)  # may wrap a line
# the report's status of each assertion of the harness: "-" is none (Eva could not decide)
_STATUS = r"^\[\s*([A-Za-z -]+?)\s*\] Assertion \(file [^,]*{}, line (\d+)\)"


class ProverError(RuntimeError):
    """Frama-C is missing or failed (the message says which)."""


def frama_c() -> str:
    found = shutil.which("frama-c")
    if found is None:
        raise ProverError("frama-c not found on PATH (Debian/Ubuntu: apt-get install frama-c-base)")
    return found


def harness(entry: Entry, precision: str) -> str:
    """The harness.h of ``entry`` in ``precision``: its header, kind and inputs' ranges."""
    def lit(x: float) -> str:
        return literal(x, precision)

    envelope = {key: [(n, lit(lo), lit(hi)) for n, lo, hi in value] for key, value in
                ENVELOPE.items() if key not in BOXES}
    return render(f"certify/{HARNESS}.h.j2", entry=entry, precision=precision,
                  params=[lit(PARAMS[f.name]) for f in api_spec.PARAMS],
                  gains=[lit(GAINS[f.name]) for f in api_spec.GAINS],
                  limits={k: lit(v) for k, v in LIMITS.items()},
                  noise={k: ([lit(x) for x in v] if isinstance(v, tuple) else lit(v))
                         for k, v in NOISE.items()},
                  envelope={**envelope, **{key: [lit(x) for x in ENVELOPE[key]] for key in BOXES}},
                  state_finite=" && ".join(f"\\is_finite(est.state.{path})"
                                           for path, _ in committed(api_spec.FILTERS[0])))


def analyse(entry: Entry, folder: Path, precision: str) -> dict:
    """Eva on ``entry``'s harness over the C of ``folder``: alarms, assertion statuses,
    coverage and the ranges of the results."""
    with tempfile.TemporaryDirectory(prefix="trackslip-prove-") as scratch:
        source = Path(scratch) / f"{entry.name}.c"
        source.write_text(written_out(f"certify/{HARNESS}.c", [f"{entry.name} ({precision})"],
                                      (f'#include "{HARNESS}.h"',)))
        (Path(scratch) / f"{HARNESS}.h").write_text(harness(entry, precision))
        command = [frama_c(), "-machdep", MACHDEP, f"-cpp-extra-args=-I{folder}",
                   *(str(folder / s) for s in entry.sources), str(source), "-main", "main",
                   "-eva", "-eva-precision", "3",
                   *(("-warn-special-float", "none") if (entry.name, precision) in IEEE_INTERMEDIATES
                     else ()), "-then", "-report"]
        done = subprocess.run(command, capture_output=True, text=True, check=False, cwd=scratch)
    if done.returncode != 0:
        raise ProverError(f"{' '.join(command)} failed:\n{done.stdout[-2000:]}{done.stderr[-2000:]}")
    text = done.stdout
    alarms = next((int(m.group(1)) for line in text.splitlines() if (m := _ALARMS.match(line))),
                  0 if _NO_ALARM.search(text) else -1)
    reached, total = map(int, _COVERAGE.search(text).groups())
    statuses = ["unknown" if status == "-" else status.lower() for status, _ in
                re.findall(_STATUS.format(re.escape(source.name)), text, re.MULTILINE)]
    shown: dict[str, list[str]] = {}
    for match in _SHOW.finditer(text):
        values = match.group(2).strip() or text[match.end():].lstrip("\n").splitlines()[0].strip()
        shown.setdefault(match.group(1), []).append(values)
    return {"entry": entry.name, "precision": precision, "alarms": alarms,
            "assertions": {s: statuses.count(s) for s in sorted(set(statuses))},
            "statements_reached": reached, "statements": total,
            "returned": shown.get("rc", []), "on_success": shown.get("ok", [])}


def prove_tree(root: Path = layout.GENERATED) -> dict:
    """`analyse` of every entry point in both precisions of the generated tree ``root``."""
    results = [analyse(e, t.directory(root), t.precision)
               for t in (layout.C_FLOAT, layout.C_DOUBLE) for e in ENTRIES]
    version = subprocess.run([frama_c(), "-version"], capture_output=True, text=True,
                             check=True).stdout.strip()
    return {"prover": f"Frama-C {version}", "machdep": MACHDEP,
            "envelope": {k: list(v) for k, v in ENVELOPE.items()},
            "params": PARAMS, "gains": GAINS, "limits": LIMITS,
            "results": results,
            "ieee_intermediates": {f"{name} ({precision})": why
                                   for (name, precision), why in IEEE_INTERMEDIATES.items()},
            "proven": all(r["alarms"] == 0 and set(r["assertions"]) == {"valid"} for r in results)}


def write(report: dict, out: Path) -> None:
    with outputs.staged_directory(out) as staging:
        outputs.write_json(staging / layout.PROOF_JSON_FILE, report)
        (staging / layout.PROOF_PAGE_FILE).write_text(render("report/proof.md.j2", **report),
                                                     encoding="utf-8")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m trackslip_gen.certify.prove",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--generated", type=Path, default=layout.GENERATED)
    parser.add_argument("--out", type=Path, default=layout.PROOF_OUT)
    args = parser.parse_args(argv)
    try:
        report = prove_tree(args.generated)
        write(report, args.out)
    except (ProverError, outputs.OutputError) as error:
        print(f"prove: {error}", file=sys.stderr)
        return 2 if isinstance(error, outputs.OutputError) else 1
    for r in report["results"]:
        print(f"{r['entry']} ({r['precision']}): {r['alarms']} alarms, assertions {r['assertions']}, "
              f"{r['statements_reached']}/{r['statements']} statements; returns {r['returned']}")
    print(f"wrote {args.out}; proven: {report['proven']}")
    return 0 if report["proven"] else 1


if __name__ == "__main__":
    sys.exit(main())
