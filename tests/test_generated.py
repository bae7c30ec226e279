"""The committed generated/ code: fresh, clean C, and equal to the derived model.

Differential envelope (the declared domain of the tests below): poses |X|, |Y| ≤ 5 m,
|ψ| ≤ π, ψ_r within ±π of ψ; wheel speeds |ω| ≤ 5 rad/s; |v|, |ω| ≤ 2; reference velocities
|v_r|, |ω_r| ≤ 1 and their rates ≤ 1; 1 ≤ â ≤ 3; gains in [0.5, 20]; b ∈ [0.2, 1.5] m,
r ∈ [0.05, 0.6] m, m ∈ [0.2, 50] kg, I ∈ [0.01, 5] kg·m²; slip 0 ≤ i ≤ 0.9; |τ| ≤ 10 N·m.
Each output entry is measured against the scale of its own computation: |got − exact| ≤
tol · max(1, |x|) over the entry's value and every input and intermediate value x it depends on
(through the function's steps) in the SymPy evaluation: cancellation cannot be judged relative to
a result near zero, and an entry is not judged by the magnitudes of the others. float32 may
also err by 32 units of its roundoff times the entry's magnitude (`_magnitude`: the expression
evaluated with absolute values, Higham's bound on the rounding error of evaluating it), where a
sum inside one formula cancels (ω̇_R at nearly opposite torques: terms of 0.075 leave 4e-5, so
float32 is 5e-4 off a value of 1.2 with every operation correctly rounded).
"""

import difflib
import math
import os
import subprocess
import sys

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st
from trackslip_gen.derive.model import derived_model

from trackslip_gen import committed, layout
from trackslip_gen.emit.c import ascii_text
from trackslip_gen.functions import ESTIMATOR_NAMES, PYTHON_NAMES, model_docs, model_functions
from trackslip_gen.generate import generate

GENERATED_DIRS = [*(t.folder for t in layout.CODE_TARGETS), layout.CMAKE, layout.ZEPHYR]


def _floats(lo, hi, n=None):
    one = st.floats(lo, hi, allow_nan=False, allow_infinity=False)
    return one if n is None else st.lists(one, min_size=n, max_size=n)


PARAMS = st.tuples(_floats(0.2, 1.5), _floats(0.05, 0.6), _floats(0.2, 50), _floats(0.01, 5)).map(list)
GAINS = _floats(0.5, 20, 5)


@st.composite
def controller_args(draw):
    q = [draw(_floats(-5, 5)), draw(_floats(-5, 5)), draw(_floats(-np.pi, np.pi))]
    qr = [draw(_floats(-5, 5)), draw(_floats(-5, 5)), q[2] + draw(_floats(-np.pi, np.pi))]
    return (q, draw(_floats(-5, 5, 2)), draw(_floats(-2, 2, 2)), qr, draw(_floats(-1, 1, 2)),
            draw(_floats(-1, 1, 2)), draw(_floats(1, 3)), draw(GAINS), draw(PARAMS))


@st.composite
def plant_args(draw):
    x = [draw(_floats(-5, 5)), draw(_floats(-5, 5)), draw(_floats(-np.pi, np.pi)),
         *draw(_floats(-5, 5, 2))]
    return (x, draw(_floats(-10, 10, 2)), draw(_floats(0, 0.9)), draw(PARAMS))


def _files(folder):
    """The files under ``folder``, its subfolders' (a filter's estimator API: skid_est/) too."""
    return sorted(path for path in folder.rglob("*") if path.is_file())


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    root = tmp_path_factory.mktemp("generated")
    generate(root)
    return root


def test_committed_generated_code_is_fresh(fresh):
    """A changed derivation or emitter without `make generate` fails here, with the diff."""
    stale = []
    for folder in GENERATED_DIRS:
        for new in _files(fresh / folder):
            old = layout.GENERATED / new.relative_to(fresh)
            old_text = old.read_text() if old.exists() else ""
            if old_text != new.read_text():
                diff = difflib.unified_diff(old_text.splitlines(), new.read_text().splitlines(),
                                            str(old), "fresh generation", lineterm="")
                stale.append("\n".join(list(diff)[:60]))
    assert not stale, "generated/ is stale; run `make generate`:\n" + "\n\n".join(stale)


def test_generation_is_deterministic(fresh, tmp_path):
    generate(tmp_path)
    for folder in GENERATED_DIRS:
        for path in _files(fresh / folder):
            assert (tmp_path / path.relative_to(fresh)).read_bytes() == path.read_bytes()


def test_float_code_has_no_double_anywhere():
    for ext in ("c", "h"):
        for basename in BASENAMES:
            text = (layout.C_FLOAT.directory() / f"{basename}.{ext}").read_text()
            assert "double" not in text, (basename, ext)


def test_every_function_documented_in_each_language():
    """Each model function's doc: its Python docstring, and in ASCII the comment above its
    C definition and declaration (the C files stay ASCII)."""
    for name, doc in model_docs().items():
        assert doc, name
        module = PY[_basename(name)]
        assert " ".join(doc.split()) in " ".join(getattr(module, PYTHON_NAMES[name]).__doc__.split())
        for target in layout.C_TARGETS.values():
            for ext in ("c", "h"):
                text = (target.directory() / f"{_basename(name)}.{ext}").read_text()
                assert text.isascii()
                comment = text[text.index(f"/* {name}: "):].split(" */\n", 1)[0]
                assert " ".join(ascii_text(doc).split()) in " ".join(comment.replace(" * ", " ").split())


BASENAMES = (layout.MODEL_BASENAME, layout.ESTIMATOR_BASENAME)
PY = {b: committed.python_module(b) for b in BASENAMES}
LIB = {(p, b): committed.c_library(p, basename=b) for p in ("double", "float") for b in BASENAMES}


def _basename(name: str) -> str:
    return layout.ESTIMATOR_BASENAME if name in ESTIMATOR_NAMES else layout.MODEL_BASENAME
CASADI = model_functions()
MODEL = derived_model()
SYMBOLIC = {fn.name: fn for fn in (MODEL.plant_ode, MODEL.plant_ode_slip_rate, MODEL.plant_ode_skid,
                                   MODEL.controller,
                                   MODEL.controller_paper, MODEL.controller_corrected,
                                   MODEL.controller_skid, MODEL.reference_ode, MODEL.body_velocity,
                                   MODEL.wheel_odometry,
                                   MODEL.tracking_error, MODEL.closed_loop,
                                   MODEL.closed_loop_paper, MODEL.closed_loop_corrected,
                                   MODEL.estimator_predict, MODEL.estimator_update_gyro,
                                   MODEL.estimator_update_pose, MODEL.estimator_output,
                                   MODEL.skid_estimator_predict, MODEL.skid_estimator_update_gyro,
                                   MODEL.skid_estimator_update_pose, MODEL.skid_estimator_output)}


def _dependencies(fn):
    """For each output entry in order, the input and step symbols it reads, directly or through
    the steps it reads."""
    steps = dict(fn.steps)
    result = []
    for _, out in fn.outputs:
        for entry in out:
            seen, todo = set(), list(entry.free_symbols)
            while todo:
                symbol = todo.pop()
                if symbol not in seen:
                    seen.add(symbol)
                    todo.extend(steps[symbol].free_symbols if symbol in steps else ())
            result.append(seen)
    return result


DEPENDENCIES = {name: _dependencies(fn) for name, fn in SYMBOLIC.items()}


def _flat(outputs):
    outputs = outputs if isinstance(outputs, tuple) else (outputs,)
    return np.concatenate([np.atleast_1d(np.asarray(o, dtype=float)).ravel() for o in outputs])


def _exact(name, args):
    """The outputs in 30 digits, each entry's scale (see the module docstring) and magnitude."""
    fn = SYMBOLIC[name]
    values = fn.evaluate_steps(*args)
    exact = np.concatenate([np.array(o, dtype=float) for o in fn.evaluate(*args)])
    scale = np.array([max([1.0, abs(x), *(abs(float(values[s])) for s in deps)])
                      for x, deps in zip(exact, DEPENDENCIES[name], strict=True)])
    memo: dict = {}
    magnitude = np.array([_magnitude(entry, dict(fn.steps), values, memo)
                          for _, out in fn.outputs for entry in out])
    return exact, scale, magnitude


def _magnitude(expr, steps, values, memo) -> float:
    """|expr| with every sum taken over its terms' magnitudes and every product over its
    factors' (a step by its definition's): float arithmetic errs by at most about (operations)
    · u times this (Higham, Accuracy and Stability of Numerical Algorithms, §3.1). A power or
    function of x: its value's size, grown by its sensitivity to x's error where that is larger."""
    if expr in memo:
        return memo[expr]

    def value(e) -> float:
        return abs(float(sp.N(e.xreplace(values), 30)))

    if expr.is_Symbol:
        result = _magnitude(steps[expr], steps, values, memo) if expr in steps else abs(float(values[expr]))
    elif expr.is_Number:
        result = abs(float(expr))
    elif expr.is_Add or expr.is_Mul:
        parts = [_magnitude(a, steps, values, memo) for a in expr.args]
        result = math.fsum(parts) if expr.is_Add else math.prod(parts)
    elif expr.is_Pow:  # 1/b, sqrt(b): b's relative error times the exponent's size
        relative = _magnitude(expr.base, steps, values, memo) / max(value(expr.base), 1e-300)
        result = value(expr) * max(1.0, abs(float(expr.exp)) * relative)
    else:  # sin, atan2, a branch: at most as sensitive as the identity (conditions left out)
        result = max([value(expr), *(_magnitude(a, steps, values, memo) for a in expr.args
                                     if isinstance(a, sp.Expr) and not a.is_Relational)])
    memo[expr] = result
    return result


def _backends(name, args):
    outputs = CASADI[name](*args)
    outputs = outputs if isinstance(outputs, tuple) else (outputs,)
    return {
        "casadi": _flat(tuple(np.asarray(o).ravel() for o in outputs)),
        "python": _flat(getattr(PY[_basename(name)], PYTHON_NAMES[name])(*args)),
        "c": _flat(LIB["double", _basename(name)].function(name)(*args)),
    }


def _assert_within(name, backend, got, exact, scale, tol):
    error = np.abs(got - exact) / scale
    worst = int(np.argmax(error))
    assert error[worst] <= tol, (f"{name} {backend}: output entry {worst} is off by "
                                 f"{error[worst]:.3g} of its scale {scale[worst]:.3g} (tolerance {tol:g})")


def _assert_backends_match(name, args):
    """CasADi, Python and C double within 1e-12, float32 C within 1e-4 (of the model at the
    inputs it sees, rounded to float32), of each entry's scale;
    Python and C double bit for bit (one IR printed twice, the same operations in the same
    order: a printer that reorders one of them breaks it, where rows of a whole run can round
    a last-bit difference away)."""
    exact, scale, magnitude = _exact(name, args)
    backends = _backends(name, args)
    for backend, got in backends.items():
        _assert_within(name, backend, got, exact, scale, 1e-12)
    python, c = backends["python"], backends["c"]
    differ = np.flatnonzero(python != c)
    assert differ.size == 0, (f"{name}: python and c differ in output entries {differ.tolist()}: "
                              f"{python[differ].tolist()} against {c[differ].tolist()}")
    # the float kernels see the inputs rounded to float32: the exact model is taken there
    # (a projection switches where an estimate meets its bound, and rounding can put it there)
    rounded = _float32(args)
    if rounded != args:
        exact, scale, magnitude = _exact(name, rounded)
    f32 = _flat(LIB["float", _basename(name)].function(name)(*args))
    _assert_within(name, "float32", f32, exact, np.maximum(scale, F32_ROUNDOFF / 1e-4 * magnitude), 1e-4)


def _float32(args):
    """``args`` (numbers and lists of them) with every number rounded to float32."""
    if isinstance(args, tuple | list):
        return type(args)(_float32(a) for a in args)
    return float(np.float32(args))


F32_ROUNDOFF = 32 * 2.0**-24  # float32 may err by this times an entry's magnitude

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@pytest.mark.parametrize("name", ["trackslip_controller", "trackslip_controller_paper"])
@SETTINGS
@given(args=controller_args())
def test_controller_backends_equal_the_symbolic_model(name, args):
    _assert_backends_match(name, args)


@SETTINGS
@given(args=controller_args(), theta_hat=_floats(0.1, 3), gamma_2=_floats(0.5, 20))
def test_corrected_controller_backends_equal_the_symbolic_model(args, theta_hat, gamma_2):
    name = "trackslip_controller_corrected"
    args = (*args[:7], theta_hat, [*args[7], gamma_2], args[8])
    _assert_backends_match(name, args)


@SETTINGS
@given(args=controller_args(), a_hat=_floats(1, 3, 2), p_hat=_floats(-2, 2, 12),
       gamma_p=_floats(0.5, 20), kappa=_floats(0, 20), d=_floats(-0.5, 0.5))
def test_skid_controller_backends_equal_the_symbolic_model(args, a_hat, p_hat, gamma_p, kappa, d):
    name = "trackslip_controller_skid"
    args = (*args[:6], a_hat, p_hat, [*args[7], gamma_p, kappa], [*args[8], d])
    _assert_backends_match(name, args)


@SETTINGS
@given(args=plant_args(), rate=_floats(-2, 2))
# nearly opposite torques: ω̇_R's numerator cancels from 0.075 to 4e-5 (float32 5e-4 off 1.2)
@example(args=([0.0] * 5, [5.0, -3.1171875], 0.0, [0.2, 0.0625, 0.23181792601772705, 0.01]), rate=0.0)
def test_slip_rate_plant_backends_equal_the_symbolic_model(args, rate):
    name = "trackslip_plant_ode_slip_rate"
    args = (*args[:3], rate, args[3])
    _assert_backends_match(name, args)


@SETTINGS
@given(args=plant_args())
def test_plant_backends_equal_the_symbolic_model(args):
    _assert_backends_match("trackslip_plant_ode", args)


@SETTINGS
@given(args=plant_args(), slips=_floats(0, 0.9, 2), skid=st.tuples(_floats(-0.5, 0.5), _floats(0, 5)))
def test_skid_plant_backends_equal_the_symbolic_model(args, slips, skid):
    x, tau, _, p = args
    _assert_backends_match("trackslip_plant_ode_skid", (x, tau, slips, list(skid), p))


@SETTINGS
@given(args=plant_args())
def test_the_generated_skid_plant_is_the_papers_at_one_slip_without_skid_or_resistance(args):
    """The claims skid-reduces-to-paper-* on the generated code: C double, the two plants."""
    x, tau, slip, p = args
    skid = LIB["double", layout.MODEL_BASENAME].function("trackslip_plant_ode_skid")(x, tau, [slip, slip],
                                                                                     [0.0, 0.0], p)
    paper = LIB["double", layout.MODEL_BASENAME].function("trackslip_plant_ode")(x, tau, slip, p)
    np.testing.assert_allclose(skid, paper, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(paper).max()))


@st.composite
def small_function_args(draw):
    reference = ([draw(_floats(-5, 5)), draw(_floats(-5, 5)), draw(_floats(-np.pi, np.pi))],
                 draw(_floats(-1, 1, 2)))
    velocity = (draw(_floats(-5, 5, 2)), draw(_floats(0, 0.9)), draw(PARAMS))
    return reference, velocity


@SETTINGS
@given(args=small_function_args())
def test_reference_and_body_velocity_backends_equal_the_symbolic_model(args):
    for name, fargs in zip(("trackslip_reference_ode", "trackslip_body_velocity"), args, strict=True):
        _assert_backends_match(name, fargs)


@SETTINGS
@given(xi=_floats(-5, 5, 2), a_hat=_floats(1, 3), p=PARAMS)
def test_wheel_odometry_backends_equal_the_symbolic_model(xi, a_hat, p):
    _assert_backends_match("trackslip_wheel_odometry", (xi, a_hat, p))


@SETTINGS
@given(args=controller_args())
def test_tracking_error_backends_equal_the_symbolic_model(args):
    _assert_backends_match("trackslip_tracking_error", (args[0], args[3]))


def test_python_rejects_wrong_shapes_naming_the_argument():
    good = ([0, 0, 0], [1, 1], [0.5, 0], [1, 0, 0], [0.5, 0], [0, 0], 1.0, [6, 8, 6, 10, 10],
            [0.65, 0.35, 0.8, 0.0608])
    PY[layout.MODEL_BASENAME].controller(*good)
    bad = list(good)
    bad[7] = [6, 8, 6, 10]
    with pytest.raises(ValueError, match="gains"):
        PY[layout.MODEL_BASENAME].controller(*bad)
    with pytest.raises(ValueError, match="'x'"):
        PY[layout.MODEL_BASENAME].plant_ode([0, 0, 0], [0, 0], 0.1, [1, 1, 1, 1])
    with pytest.raises(ValueError, match="a_hat"):
        PY[layout.MODEL_BASENAME].controller(*good[:6], "fast", *good[7:])


SANITIZED = """
import numpy as np
from trackslip_gen import committed
py = committed.python_module()
rng = np.random.default_rng(1)
flags = ("-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-g")
for precision in ("double", "float"):
    lib = committed.c_library(precision, flags)
    ctrl, plant = lib.function("trackslip_controller"), lib.function("trackslip_plant_ode")
    for _ in range(300):
        args = (rng.uniform(-3, 3, 3), rng.uniform(-5, 5, 2), rng.uniform(-2, 2, 2),
                rng.uniform(-3, 3, 3), rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2),
                float(rng.uniform(1, 3)), rng.uniform(0.5, 20, 5), [0.65, 0.35, 0.8, 0.0608])
        tau, a_dot, e = ctrl(*args)
        ref = py.controller(*args)
        tol = 1e-9 if precision == "double" else 1e-2
        assert np.allclose(tau, ref[0], rtol=tol, atol=tol), (precision, tau, ref[0])
        plant(rng.uniform(-3, 3, 5), rng.uniform(-5, 5, 2), float(rng.uniform(0, 0.9)),
              [0.65, 0.35, 0.8, 0.0608])
print("clean")
"""


@pytest.mark.slow
def test_generated_c_runs_clean_under_address_and_undefined_sanitizers():
    runtimes = [subprocess.run(["gcc", f"-print-file-name={name}"], capture_output=True,
                               text=True, check=True).stdout.strip()
                for name in ("libasan.so", "libubsan.so")]
    if not all(os.path.isabs(path) for path in runtimes):
        pytest.skip("gcc has no sanitizer runtimes")
    env = {**os.environ, "LD_PRELOAD": " ".join(runtimes), "ASAN_OPTIONS": "detect_leaks=0"}
    done = subprocess.run([sys.executable, "-c", SANITIZED],
                          capture_output=True, text=True, env=env, check=False)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip() == "clean" and "runtime error" not in done.stderr


@st.composite
def closed_loop_args(draw, corrected: bool):
    """(z, i, di, noise, odometry, η_r, η̇_r, gains, p, p_plant, tau_max[, bounds]) with
    the estimates inside, on and beyond their bounds, saturation on or off."""
    q, xi, _, qr, eta_r, deta_r, a_hat, gains, p = draw(controller_args())
    a_min, a_max = draw(_floats(1, 2)), draw(_floats(3, 10))
    a_hat = draw(st.sampled_from([a_min, a_max, a_hat]))
    theta_hat = draw(st.sampled_from([1 / a_max, 1 / a_min, draw(_floats(0.1, 1))]))
    z = [*q, *xi, *qr, a_hat, theta_hat]
    args = [z, draw(_floats(0, 0.9)), draw(_floats(-2, 2)), draw(_floats(-0.1, 0.1, 2)),
            float(draw(st.booleans())), eta_r, deta_r,
            [*gains, draw(_floats(0.5, 20))] if corrected else gains, p, draw(PARAMS),
            draw(st.sampled_from([0.0, draw(_floats(0.5, 10))]))]
    return (*args, [a_min, a_max, 1 / a_max, 1 / a_min]) if corrected else tuple(args)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["trackslip_closed_loop", "trackslip_closed_loop_paper"])
@SETTINGS
@given(data=st.data())
def test_closed_loop_backends_equal_the_symbolic_model(name, data):
    _assert_backends_match(name, data.draw(closed_loop_args(False)))


@pytest.mark.slow
@SETTINGS
@given(args=closed_loop_args(True))
@example(args=([0.0] * 8 + [1.0, 0.9999999999999999], 0.0, 0.0, [0.0, 0.0], 0.0, [0.0, 1.0],
               [0.0, 0.0], [1.0] * 6, [1.0, 0.5, 1.0, 1.0], [1.0, 0.5, 1.0, 1.0], 0.0,
               [1.0, 3.0, 1 / 3, 1.0]))  # θ̂ below θ_max = 1 in double, on it in float32
def test_corrected_closed_loop_backends_equal_the_symbolic_model(args):
    _assert_backends_match("trackslip_closed_loop_corrected", args)


@st.composite
def estimator_state(draw, skid=False):
    """s = (X, Y, ψ, θ, b_g), or the skid filter's (X, Y, ψ, θ_L, θ_R, x_0, b_g), and a
    covariance P (its upper entries): LLᵀ + 1e-4·I."""
    slips = [draw(_floats(0.5, 1.5)), draw(_floats(0.5, 1.5)), draw(_floats(-0.3, 0.3))] if skid \
        else [draw(_floats(0.5, 1))]
    state = [draw(_floats(-5, 5)), draw(_floats(-5, 5)), draw(_floats(-np.pi, np.pi)), *slips,
             draw(_floats(-0.05, 0.05))]
    n = len(state)
    lower = np.tril(np.reshape(draw(_floats(-0.3, 0.3, n * n)), (n, n)))
    cov = lower @ lower.T + 1e-4 * np.eye(n)
    return state, [cov[r, c] for r in range(n) for c in range(r, n)]


FILTERS = pytest.mark.parametrize("key", ["estimator", "skid_estimator"])


def _n_states(key: str) -> int:
    return 7 if key == "skid_estimator" else 5


@pytest.mark.slow
@FILTERS
@SETTINGS
@given(data=st.data(), xi=_floats(-5, 5, 2), dt=_floats(1e-3, 0.1), p=PARAMS)
def test_estimator_prediction_backends_equal_the_symbolic_model(key, data, xi, dt, p):
    sp = data.draw(estimator_state(key == "skid_estimator"))
    q = data.draw(_floats(0, 0.01, _n_states(key)))
    _assert_backends_match(f"trackslip_{key}_predict", (*sp, xi, dt, q, p))


@pytest.mark.slow
@FILTERS
@SETTINGS
@given(data=st.data(), xi=_floats(-5, 5, 2), z=_floats(-3, 3), sigma=_floats(1e-3, 0.1),
       p=PARAMS)
def test_estimator_gyro_update_backends_equal_the_symbolic_model(key, data, xi, z, sigma, p):
    sp = data.draw(estimator_state(key == "skid_estimator"))
    speed_sigma = [data.draw(_floats(0, 2))] if key == "skid_estimator" else []  # sigma_xi
    _assert_backends_match(f"trackslip_{key}_update_gyro", (*sp, xi, z, sigma, *speed_sigma, p))


@pytest.mark.slow
@FILTERS
@SETTINGS
@given(data=st.data(), z=_floats(-5, 5, 3), sigma=_floats(1e-3, 0.1, 3))
def test_estimator_pose_update_backends_equal_the_symbolic_model(key, data, z, sigma):
    sp = data.draw(estimator_state(key == "skid_estimator"))
    z[2] = z[2] * np.pi / 5  # a heading anywhere in [-π, π]
    # at a heading innovation of ±π the wrap is a branch cut: both sides are right, and a
    # float32 rounding of sin picks one (the update then differs by K·2π); keep clear of it
    d = z[2] - sp[0][2]
    assume(abs(abs(math.atan2(math.sin(d), math.cos(d))) - math.pi) > 1e-3)
    _assert_backends_match(f"trackslip_{key}_update_pose", (*sp, z, sigma))


@FILTERS
@SETTINGS
@given(data=st.data(), xi=_floats(-5, 5, 2), p=PARAMS)
def test_estimator_output_backends_equal_the_symbolic_model(key, data, xi, p):
    sp = data.draw(estimator_state(key == "skid_estimator"))
    _assert_backends_match(f"trackslip_{key}_output", (sp[0], xi, p))
