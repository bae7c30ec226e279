"""What keeps a campaign's cost per run low without changing a result: a task's runs cross to
the worker as columns (`spec.Block`), the base's untouched tables are built once a batch
(`binder.build`'s memo), and batches are sized from the marginal cost of a run."""

from __future__ import annotations

import io
import pickle

import numpy as np
import pandas as pd
import pytest

from trackslip_gen.sim import binder, config
from trackslip_gen.sweep import campaign
from trackslip_gen.sweep import spec as sweep_spec

SPEC = {"base": "paper-linear", "runs": 40, "seed": 3, "set": {"sim.t_end": 2.0},
        "axes": {"slip.level": {"uniform": [0.0, 0.4]},
                 "initial.q": {"choice": [[0.0, -1.0, 0.3], [0.0, 1.0, 0.5]]},
                 "controller.law": {"choice": ["derived", "corrected"]},
                 "reference.v_r": {"grid": [0.3, 0.5]}}}


def test_a_task_gets_a_few_bytes_a_run_and_returns_the_table_run_batch_makes():
    s = sweep_spec.read(SPEC)
    block = s.block(10, 60)
    assert len(block) == 50 and block.points() == s.points(10, 60)
    # whatever the values (lists here), a run is an entry of each column, no Python object
    # of its own (Dask walks a task's arguments object by object: 10^5 point dicts took
    # more of the client's time than anything else)
    assert all(isinstance(c, np.ndarray) for c in block.columns)
    assert len(pickle.dumps(block)) < 40 * len(block)
    fixed = s.overrides({})
    frame = pd.read_parquet(io.BytesIO(campaign.run_block(s.base, fixed, block, "c")))
    expected = campaign.run_batch(s.base, fixed, 10, s.points(10, 60), "c", s.keys)
    pd.testing.assert_frame_equal(campaign.table(s.keys, frame), expected)


def test_a_block_of_a_spec_without_axes_has_its_runs():
    s = sweep_spec.read({"base": "paper-linear", "runs": 3})
    assert s.points() == [{}, {}, {}] and s.points(1, 2) == [{}] and s.points(5, 9) == []


OVERRIDES = [
    ["slip.level=0.3", "controller.law=corrected"],
    ["robot.m=0.9"],  # the plant's m defaults to the robot's: a new plant too
    ["slip.level=0.1"],
    ["reference.v_r=0.6", "initial.q=[0.0, 1.0, 0.5]"],
    [],
    ["robot.m=0.7", "plant.I=0.03"],
]


def test_scenarios_built_with_a_shared_memo_are_those_built_alone():
    """Each of a batch's scenarios, built with the batch's memo, equals its own build from
    scratch: a memo that served a table another override changed would give a run the
    previous run's values (robot.m, then the plant's default from it, above all)."""
    table = config.read_table("paper-linear")
    memo: dict = {}
    for overrides in OVERRIDES * 2:
        assert config.from_table(table, "paper-linear", overrides, memo) == \
            config.from_table(table, "paper-linear", overrides)
    assert memo  # it was used


def test_a_memo_hit_is_the_same_table_object_only(monkeypatch):
    """A new table whose id equals a dead one's is built again, not served from the memo."""
    table = {"m": 1.0, "I": 2.0, "b": 0.2, "r": 0.1}
    memo: dict = {}
    built = binder.build(config.Robot, table, "robot.", memo)
    assert binder.build(config.Robot, table, "robot.", memo) is built
    other = dict(table, m=3.0)
    memo[(config.Robot, "robot.", id(other))] = memo.pop((config.Robot, "robot.", id(table)))
    assert binder.build(config.Robot, other, "robot.", memo).m == 3.0


@pytest.mark.parametrize("fixed_s, per_run_s", [(8e-3, 1e-3), (0.0, 5e-4), (0.05, 2e-3)])
def test_the_calibration_measures_a_run_not_a_task(monkeypatch, fixed_s, per_run_s):
    """A task of n runs that takes fixed + n·per seconds calibrates to per, whatever the fixed
    part (the first measure of a task of four runs counted a quarter of it as each run's)."""
    clock = [0.0]
    monkeypatch.setattr(campaign.time, "perf_counter", lambda: clock[0])

    def run_batch(base, fixed, first, points, backend, axes=()):
        clock[0] += fixed_s + len(points) * per_run_s

    monkeypatch.setattr(campaign, "run_batch", run_batch)
    assert campaign.calibrate(sweep_spec.read(SPEC), "c") == pytest.approx(per_run_s)
