"""A run's files: trajectory.csv and summary.json (written into a staged directory)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from trackslip_gen.sim.run import Result, summary

COLUMNS = ("t", "X", "Y", "psi", "omega_L", "omega_R", "X_r", "Y_r", "psi_r",
           "e1", "e2", "e3", "e4", "e5", "a_hat", "a_true", "i", "tau_L", "tau_R", "theta_hat")


def write_trajectory(result: Result, path: Path) -> Path:
    """trajectory.csv: one row per recorded sample, the `COLUMNS`, 17 significant digits."""
    table = np.column_stack([result.column(name) for name in COLUMNS])
    np.savetxt(path, table, fmt="%.17g", delimiter=",", header=",".join(COLUMNS), comments="")
    return path


def write_engine(result: Result, path: Path) -> Path:
    """engine.csv (plant.engine = mujoco): the engine's measures at the recorded samples,
    the columns of `physics.COLUMNS` (NaN where a measure is undefined: the ICR when not
    turning)."""
    from trackslip_gen.sim import physics

    np.savetxt(path, physics.table(result), fmt="%.17g", delimiter=",",
               header=",".join(physics.COLUMNS), comments="")
    return path


def write_estimates(result: Result, path: Path) -> Path:
    """estimates.csv (a law with array estimates in the sampled loop: the skid law's a_hat_lr
    and p_hat): t, then each entry at every recorded sample, before the step, as
    ``<estimate>_<k>``."""
    estimates = {name: result.estimate(name) for name in result.adapted_estimates()}
    header = ["t", *(f"{name}_{k}" for name, values in estimates.items() for k in range(values.shape[1]))]
    np.savetxt(path, np.column_stack([result.column("t"), *estimates.values()]), fmt="%.17g",
               delimiter=",", header=",".join(header), comments="")
    return path


def write_summary(result: Result, path: Path) -> Path:
    """summary.json: `run.summary` of the result."""
    path.write_text(json.dumps(summary(result), indent=2) + "\n", encoding="utf-8")
    return path
