"""The public CasADi Functions, translated from the derived model (derive/model.py).

Names, argument order and meaning are a contract shared by every backend: the plant (with
and without the slip-rate term), the three controllers of the paper's model, the skid
extension's plant, controller and filter, the reference, the two velocity measurements, the
slip EKF and the closed loop of each of the paper's controllers. Each function's meaning is its ``doc`` in
derive/model.py (carried into the generated code's comments and, with the
signatures, into docs/reference/functions.md); trackslip_gen/contract.py says what every
caller passes.
"""

from __future__ import annotations

from functools import cache

import casadi as ca

from trackslip_gen.bridge import to_casadi
from trackslip_gen.derive.model import DerivedModel, SymbolicFunction, derived_model

# Public Python names of the generated module, by CasADi name.
PYTHON_NAMES = {
    "trackslip_plant_ode": "plant_ode",
    "trackslip_plant_ode_slip_rate": "plant_ode_slip_rate",
    "trackslip_plant_ode_skid": "plant_ode_skid",
    "trackslip_controller": "controller",
    "trackslip_controller_paper": "controller_paper",
    "trackslip_controller_corrected": "controller_corrected",
    "trackslip_controller_skid": "controller_skid",
    "trackslip_reference_ode": "reference_ode",
    "trackslip_tracking_error": "tracking_error",
    "trackslip_body_velocity": "body_velocity",
    "trackslip_wheel_odometry": "wheel_odometry",
    "trackslip_closed_loop": "closed_loop",
    "trackslip_closed_loop_paper": "closed_loop_paper",
    "trackslip_closed_loop_corrected": "closed_loop_corrected",
    "trackslip_estimator_predict": "estimator_predict",
    "trackslip_estimator_update_gyro": "estimator_update_gyro",
    "trackslip_estimator_update_pose": "estimator_update_pose",
    "trackslip_estimator_output": "estimator_output",
    "trackslip_skid_estimator_predict": "skid_estimator_predict",
    "trackslip_skid_estimator_update_gyro": "skid_estimator_update_gyro",
    "trackslip_skid_estimator_update_pose": "skid_estimator_update_pose",
    "trackslip_skid_estimator_output": "skid_estimator_output",
}


def to_function(fn: SymbolicFunction) -> ca.Function:
    """One CasADi SX Function: dense column inputs, the steps evaluated in order."""
    mapping: dict = {}
    inputs = []
    for name, symbols in fn.inputs:
        sx = ca.SX.sym(name, len(symbols))
        mapping.update({s: sx[k] for k, s in enumerate(symbols)})
        inputs.append(sx)
    for symbol, expr in fn.steps:
        mapping[symbol] = to_casadi(expr, mapping)
    outputs = [to_casadi(expr, mapping) for _, expr in fn.outputs]
    return ca.Function(fn.name, inputs, outputs,
                       [name for name, _ in fn.inputs], [name for name, _ in fn.outputs])


def _parts(model: DerivedModel) -> tuple[SymbolicFunction, ...]:
    """The model's public functions, in a fixed order."""
    return (model.plant_ode, model.plant_ode_slip_rate, model.plant_ode_skid, model.controller,
            model.controller_paper, model.controller_corrected, model.controller_skid,
            model.reference_ode, model.tracking_error, model.body_velocity, model.wheel_odometry,
            model.closed_loop, model.closed_loop_paper, model.closed_loop_corrected,
            model.estimator_predict, model.estimator_update_gyro, model.estimator_update_pose,
            model.estimator_output, model.skid_estimator_predict,
            model.skid_estimator_update_gyro, model.skid_estimator_update_pose,
            model.skid_estimator_output)


# The estimators' functions, generated into their own files (layout.ESTIMATOR_BASENAME) so
# that the controller's kernels stay free of libm.
ESTIMATOR_NAMES = tuple(f"trackslip_{key}_{part}" for key in ("estimator", "skid_estimator")
                        for part in ("predict", "update_gyro", "update_pose", "output"))


def model_functions(model: DerivedModel | None = None) -> dict[str, ca.Function]:
    """The public Functions by name, in a fixed order."""
    if model is None:
        return dict(_default_functions())
    return {fn.name: to_function(fn) for fn in _parts(model)}


def model_docs(model: DerivedModel | None = None) -> dict[str, str]:
    """Each public Function's doc by name (a CasADi Function carries none), for the
    generated code's comments."""
    return {fn.name: fn.doc for fn in _parts(model or derived_model())}


@cache
def _default_functions() -> tuple[tuple[str, ca.Function], ...]:
    return tuple(model_functions(derived_model()).items())
