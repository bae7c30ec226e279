"""The corrected design (not in the paper): its V̇ is ≤ 0 with nothing dropped."""

import random

from trackslip_gen.derive.correction import claims

from trackslip_gen.claims import check


def test_corrected_lyapunov_derivative_holds_exactly(derivation):
    (claim,) = claims(derivation.correction)
    result = check(claim)
    assert result.verdict == "holds" and result.evidence == "symbolic"


def test_corrected_lyapunov_derivative_is_never_positive(derivation):
    V_dot = derivation.correction.V_dot_closed
    rng = random.Random(3)
    for _ in range(200):
        point = {s: rng.uniform(0.1, 3) if s.is_positive else rng.uniform(-3, 3)
                 for s in V_dot.free_symbols}
        assert float(V_dot.xreplace(point)) <= 1e-12

