"""Slip segments between switches, and RK4 grids that never straddle one."""

from __future__ import annotations

import itertools
import math

import pytest

from trackslip_gen.sim.errors import ConfigError
from trackslip_gen.sim.profile import Segment, Slip, recorded, segments, steps


def test_step_profile_of_the_paper():
    segs = segments(Slip("step", 0.0, 0.25, 30.0, 60.0), 80.0)
    assert [(s.t0, s.t1, s.c0) for s in segs] == [(0, 30, 0), (30, 60, 0.25), (60, 80, 0)]
    assert all(s.c1 == s.c2 == 0 for s in segs)


def test_windows_that_touch_the_ends_leave_no_empty_segments():
    assert [(s.t0, s.t1) for s in segments(Slip("step", 0.0, 0.1, 0.0, 10.0), 20.0)] == [(0, 10), (10, 20)]
    assert [(s.t0, s.t1) for s in segments(Slip("step", 0.0, 0.1, 5.0, 5.0), 20.0)] == [(0, 5), (5, 20)]
    assert [(s.t0, s.t1) for s in segments(Slip("step", 0.0, 0.1, 30.0, 60.0), 20.0)] == [(0, 20)]


def test_ramp_is_continuous_and_reaches_the_level():
    segs = segments(Slip("ramp", 0.05, 0.25, 30.0, 60.0, rise=5.0), 80.0)
    assert [s.t0 for s in segs] == [0, 30, 35, 60, 65]
    for a, b in itertools.pairwise(segs):
        assert a.slip(a.t1) == pytest.approx(b.slip(b.t0), abs=1e-15)
    assert segs[2].slip(40.0) == 0.25 and segs[4].slip(70.0) == 0.05


def test_sinusoid_inside_the_window():
    seg = segments(Slip("sinusoid", 0.0, 0.2, 10.0, 20.0, amplitude=0.1, period=4.0), 30.0)[1]
    assert seg.slip(11.0) == pytest.approx(0.3) and seg.slip(13.0) == pytest.approx(0.1)
    assert seg.bounds() == pytest.approx((0.1, 0.3))


@pytest.mark.parametrize(("interpolation", "at_5"), [("hold", 0.1), ("linear", 0.15)])
def test_piecewise_file(tmp_path, interpolation, at_5):
    path = tmp_path / "slip.csv"
    path.write_text("t,i\n0,0.1\n10,0.2\n20,0\n")
    segs = segments(Slip("piecewise", file=str(path), interpolation=interpolation), 25.0)
    assert [(s.t0, s.t1) for s in segs] == [(0, 10), (10, 20), (20, 25)]
    assert segs[0].slip(5.0) == pytest.approx(at_5) and segs[2].slip(22.0) == 0


@pytest.mark.parametrize(("text", "message"), [
    ("time,slip\n0,0\n", "header t,i"),
    ("t,i\n1,0.1\n", "first point must be at t = 0"),
    ("t,i\n0,0.1\n0,0.2\n", "line 3: t must increase"),
    ("t,i\n0,abc\n", "line 2 must be two numbers"),
    ("t,i\n0,inf\n", "line 2 must be finite"),
    ("t,i\n0,0.1\n5,1.2\n", "line 3 gives i = 1.2"),
])
def test_piecewise_file_errors(tmp_path, text, message):
    path = tmp_path / "slip.csv"
    path.write_text(text)
    with pytest.raises(ConfigError, match=message):
        segments(Slip("piecewise", file=str(path)), 10.0)


def test_steps_align_with_the_segment_and_keep_dt_when_it_divides():
    assert steps(Segment(30.0, 60.0, 0.25), 1e-3, 1e-2) == (30000, 1e-3, 10)
    n, h, every = steps(Segment(0.0, 0.1234, 0.0), 1e-3, 1e-2)
    assert n == 124 and h <= 1e-3 and math.isclose(n * h, 0.1234) and every == 10
    assert steps(Segment(0.0, 0.0004, 0.0), 1e-3, 1e-2) == (1, 0.0004, 25)


def test_recorded_samples_every_n_steps_and_the_last():
    assert recorded(30, 10) == [10, 20, 30]
    assert recorded(25, 10) == [10, 20, 25]
    assert recorded(3, 10) == [3]
