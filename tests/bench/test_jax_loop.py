"""The diffrax benchmark's closed loops (trackslip_gen.bench.jax_loop): the emitters' kernels
evaluated with jax.numpy, and the derived SymPy functions printed by SymPy's JAX printer,
equal the generated Python module. Skipped without the optional
``bench`` extra (jax). JAX is imported by the tests that use it, not when the tests are
collected: its threads would then be in every test process that forks (pytest-xdist's
workers collect every module)."""

from __future__ import annotations

import types

import numpy as np
import pytest

from trackslip_gen import committed
from trackslip_gen.emit import kernels
from trackslip_gen.functions import model_functions
from trackslip_gen.sim.profile import Segment


@pytest.fixture(scope="module")
def jl() -> types.SimpleNamespace:
    """jax in x64 and trackslip_gen.bench.jax_loop."""
    jax = pytest.importorskip("jax")
    jax.config.update("jax_enable_x64", True)
    from trackslip_gen.bench import jax_loop

    return types.SimpleNamespace(jax=jax, loop=jax_loop)


@pytest.mark.parametrize("how", ["kernel graph", "sympy"])
@pytest.mark.parametrize("name", ["trackslip_closed_loop", "trackslip_closed_loop_paper",
                                  "trackslip_closed_loop_corrected"])
def test_a_closed_loop_in_jax_equals_the_generated_python(name, how, jl):
    module = committed.python_module()
    public, inputs, _ = module.KERNELS[name]
    if how == "sympy":
        call = jl.jax.jit(jl.loop.lambdified(jl.loop.derived_closed_loop(name)))
    else:
        kernel, = kernels([model_functions()[name]])
        call = jl.jax.jit(jl.loop.evaluator(kernel))
    rng = np.random.default_rng(3)
    for case in range(20):
        args = [rng.uniform(0.2, 1.5, size) if size > 1 else float(rng.uniform(0.2, 1.5))
                for _, size in inputs]
        args[[n for n, _ in inputs].index("odometry")] = float(case % 2)  # both branches
        args[[n for n, _ in inputs].index("tau_max")] = [0.0, 0.3][case % 2]
        want = getattr(module, public)(*args)
        got = call([np.atleast_1d(np.asarray(a, dtype=float)) for a in args])
        for w, g in zip(want, got, strict=True):
            np.testing.assert_allclose(np.asarray(g), w, rtol=1e-13, atol=1e-13)


def test_the_slip_of_a_segment_is_profile_s(jl):
    seg = Segment(2.0, 5.0, 0.1, 0.02, 0.05, 3.0, 0.4)
    i, di = jl.loop.slip(np.array(seg.coefficients()), 3.3)
    assert float(i) == pytest.approx(seg.slip(3.3), abs=1e-15)
    assert float(di) == pytest.approx(seg.slip_rate(3.3), abs=1e-15)
