"""The audit as a whole: coverage, schema, reproducibility, and mutations it must catch."""

import json
import subprocess
import sys

import pytest
import sympy as sp
from trackslip_gen.derive import dynamics, printed
from trackslip_gen.derive.model import derived_model
from trackslip_gen.derive.paper import all_claims, derive_all

from trackslip_gen import audit, layout
from trackslip_gen.claims import check
from trackslip_gen.cli import main

# its module fixtures are expensive: the module runs on one pytest-xdist worker
pytestmark = pytest.mark.xdist_group("audit")

VERDICTS = {"holds", "erratum", "conditional", "definition"}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("derivation")
    assert main(["derive", "--out", str(out)]) == 0
    return out


@pytest.mark.slow
def test_committed_audit_files_regenerate_byte_for_byte(run_dir):
    for name in (layout.AUDIT_FILE, layout.DERIVATION_REPORT_FILE):
        assert (run_dir / name).read_bytes() == (layout.DERIVATION_OUT / name).read_bytes(), name


@pytest.mark.slow
def test_audit_schema_and_equation_coverage(run_dir):
    claims = json.loads((run_dir / "audit.json").read_text())["claims"]
    for c in claims:
        assert {"id", "equation", "section", "statement", "verdict", "assumptions", "printed",
                "derived", "residual"} <= set(c)
        assert c["verdict"] in VERDICTS and isinstance(c["assumptions"], list)
    assert {str(n) for n in range(1, 26)} <= {c["equation"] for c in claims}


@pytest.mark.slow
def test_known_errata_are_found(run_dir):
    verdicts = {c["id"]: c["verdict"] for c in json.loads((run_dir / "audit.json").read_text())["claims"]}
    for claim in ("6-B", "8-Bbar", "20-ė3", "23", "24-printed-law", "3.2-V-ddot"):
        assert verdicts[claim] == "erratum", claim
    for claim in ("14", "3.1-V0-dot", "19"):
        assert verdicts[claim] == "holds", claim


@pytest.mark.slow
def test_an_altered_transcription_is_reported_as_erratum(derivation, monkeypatch):
    original = printed.eq14_ec_dot

    def flipped(v, omega):  # ė1 with +v instead of −v
        e_dot = original(v, omega)
        return sp.Matrix([e_dot[0] + 2 * v, *e_dot[1:]])

    monkeypatch.setattr(printed, "eq14_ec_dot", flipped)
    (claim,) = [c for c in all_claims(derivation) if c.id == "14"]
    result = check(claim)
    assert result.verdict == "erratum"
    assert result.residual[0] != 0 and result.residual[1:] == [0, 0]


@pytest.fixture
def fresh_derivation():
    """Let a test change the derivation; recompute it before and after."""
    derive_all.cache_clear()
    yield
    derive_all.cache_clear()
    derived_model.cache_clear()


@pytest.mark.slow
def test_a_broken_derivation_fails_make_derive_with_a_diff(tmp_path, monkeypatch, capsys,
                                                           fresh_derivation):
    from trackslip_gen.derive.kinematics import TRACK_OFFSET

    monkeypatch.setitem(TRACK_OFFSET, "left", TRACK_OFFSET["right"])  # tracks swapped
    monkeypatch.setitem(TRACK_OFFSET, "right", -TRACK_OFFSET["right"])
    assert main(["derive", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "differs from " in err and "derive/expected.json:\n" in err
    assert '"1": {' in err and '-    "verdict": "holds"' in err and '+    "verdict": "erratum"' in err


@pytest.mark.slow
def test_a_derivation_that_transcribes_B_fails_with_a_clear_message(tmp_path, monkeypatch, capsys,
                                                                   fresh_derivation):
    monkeypatch.setattr(dynamics, "input_matrix", lambda: printed.EQ6_B)
    assert main(["derive", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err.strip()
    # With the printed B, B̄ is singular: no torque law (9) exists.
    assert err == "error: the derivation failed: (9): the torque that gives ξ̇ = u: no unique " \
                  "solution for tau_L, tau_R"


@pytest.mark.slow
def test_expectation_diff_is_empty_for_the_committed_expectations(derivation):
    assert audit.expectation_diff(audit.run(all_claims(derivation)), layout.EXPECTED) == ""


@pytest.mark.parametrize("argv", [["bogus"], ["derive", "--no-such-option"], []])
def test_cli_usage_errors_are_one_line_with_exit_2(argv):
    proc = subprocess.run([sys.executable, "-m", "trackslip_gen.cli", *argv],
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_the_report_prints_functions_of_time_as_sympy_physics_vlatex_does():
    """report.derivation's LaTeX printer stands in for sympy.physics.vector's vlatex (not
    imported there: 0.15 s a worker); vlatex is the witness, on the shapes the report prints:
    functions of t, their powers, dotted derivatives up to fourth order, subscripted names,
    a derivative in another variable and a function of two arguments."""
    from sympy.physics.vector.printing import vlatex
    from trackslip_gen.derive.symbols import t

    from trackslip_gen.report.derivation import latex

    x, xi_l, i = (sp.Function(n)(t) for n in ("x", "xi_Ld", "i"))
    s = sp.Symbol("s")
    g = sp.Function("g")(t, s)
    for expr in (x, x ** 2, 1 / (1 - i) ** 2, x.diff(t), x.diff(t, 2) * xi_l, xi_l.diff(t),
                 xi_l.diff(t, 3) ** 2, x.diff(t, 4) + sp.sin(x), x.diff(t, 5), g, g.diff(s),
                 sp.Matrix([[x.diff(t), i ** 3]])):
        assert latex(expr) == vlatex(expr), expr
