"""The generated controller and estimator APIs compiled for the host and bound with ctypes
(test helper)."""

from __future__ import annotations

import ctypes
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from trackslip_gen import api_spec, layout, native

UNIT_FILES = (f"{layout.API_CONFIG_BASENAME}.h", f"{layout.EST_CONFIG_BASENAME}.h",
              *(f"{name}.{ext}" for ext in ("h", "c")
                for name in (layout.MODEL_BASENAME, layout.API_BASENAME,
                             layout.ESTIMATOR_BASENAME, layout.EST_API_BASENAME,
                             layout.EST_LATE_BASENAME)))
LATE_N = 128  # TRACKSLIP_EST_LATE_N's default
CODES = {name: -n for n, name in enumerate(
    ["OK", "E_NULL", "E_NOT_INIT", "E_LAW", "E_B", "E_R", "E_M", "E_I", "E_D", "E_K1", "E_K2",
     "E_K3", "E_K4", "E_GAMMA", "E_GAMMA2", "E_GAMMA_P", "E_KAPPA", "E_A_MIN", "E_A_MAX", "E_TAU_MAX",
     "E_A_HAT", "E_DT", "E_Q", "E_XI", "E_ETA", "E_REF", "E_OUTPUT", "E_EST_Q", "E_SIGMA",
     "E_EST_STATE", "E_EST_P", "E_GYRO", "E_FIX", "E_FIX_STAMP"])}
# the codes trackslip_ctl_init and _step return (the estimator's follow E_OUTPUT)
CONTROLLER_CODES = {v for v in CODES.values() if v >= CODES["E_OUTPUT"]}
LAWS = {law.name: law.value for law in api_spec.LAWS}  # TRACKSLIP_LAW_*
KERNELS = {law.name: law.kernel for law in api_spec.LAWS}  # each law's generated controller


def unit_source(folder: Path) -> str:
    """The API and its kernels as one translation unit (the cache key covers them all)."""
    return "\n".join((folder / name).read_text() for name in UNIT_FILES)


class Api:
    """trackslip_ctl_init / _step, trackslip_ref_step, the laws' kernels, in one precision."""

    def __init__(self, precision: str, build_dir: Path, folder: Path | None = None) -> None:
        folder = folder or layout.C_TARGETS[precision].directory()
        unit = build_dir / f"api_{precision}.c"
        unit.write_text(unit_source(folder))
        self.library = native.build(unit, (f"-I{folder}",), precision, build_dir)
        real = ctypes.c_float if precision == "float" else ctypes.c_double
        self.real, self.dtype = real, np.float32 if precision == "float" else np.float64

        def struct(name: str, fields: Sequence[tuple[str, object]]) -> type:
            return type(name, (ctypes.Structure,), {"_fields_": list(fields)})

        self.Params = struct("Params", [(n, real) for n in ("b", "r", "m", "I", "d")])
        self.Gains = struct("Gains", [(n, real) for n in ("k1", "k2", "k3", "k4", "gamma", "gamma2",
                                                          "gamma_p", "kappa")])
        self.Limits = struct("Limits", [(n, real) for n in ("a_min", "a_max", "tau_max")])
        self.Reference = struct("Reference", [("qr", real * 3), ("eta_r", real * 2),
                                              ("deta_r", real * 2), ("qr_carry", real * 3)])
        self.Ctl = struct("Ctl", [("p", real * 5), ("gains", real * 8), ("a_min", real),
                                  ("a_max", real), ("tau_max", real), ("theta_min", real),
                                  ("theta_max", real), ("a_hat", real), ("a_hat_dot", real),
                                  ("theta_hat", real), ("theta_hat_dot", real),
                                  ("a_hat_lr", real * 2), ("a_hat_lr_dot", real * 2),
                                  ("p_hat", real * 12), ("p_hat_dot", real * 12),
                                  ("law", ctypes.c_int32), ("status", ctypes.c_int32),
                                  ("magic", ctypes.c_uint32)])
        dll = ctypes.CDLL(str(self.library.path))
        ptr = ctypes.POINTER
        dll.trackslip_ctl_init.argtypes = [ptr(self.Ctl), ctypes.c_int32, ptr(self.Params),
                                           ptr(self.Gains), ptr(self.Limits), real]
        dll.trackslip_ctl_step.argtypes = [ptr(self.Ctl), ptr(real), ptr(real), ptr(real),
                                           ptr(self.Reference), real, ptr(real), ptr(real)]
        dll.trackslip_ref_step.argtypes = [ptr(self.Reference), real]
        dll.trackslip_ctl_set_slip.argtypes = [ptr(self.Ctl), real]
        self.EstNoise = struct("EstNoise", [("q", real * 5), ("sigma_gyro", real),
                                            ("sigma_pose", real * 3)])
        self.EstState = struct("EstState", [("s", real * 5), ("P", real * 15)])
        self.Est = struct("Est", [("state", self.EstState), ("p", real * 4),
                                  ("q", real * 5), ("sigma_gyro", real), ("sigma_pose", real * 3),
                                  ("stamp", ctypes.c_uint32), ("has_fix", ctypes.c_int32),
                                  ("status", ctypes.c_int32), ("magic", ctypes.c_uint32)])
        dll.trackslip_est_init.argtypes = [ptr(self.Est), ptr(self.Params), ptr(self.EstNoise),
                                           ptr(real), ptr(real)]
        dll.trackslip_est_predict.argtypes = [ptr(self.Est), ptr(real), real]
        dll.trackslip_est_update_gyro.argtypes = [ptr(self.Est), ptr(real), real]
        dll.trackslip_est_update_pose.argtypes = [ptr(self.Est), ptr(real), ctypes.c_uint32]
        dll.trackslip_est_output.argtypes = [ptr(self.Est), ptr(real), ptr(real), ptr(real),
                                             ptr(real)]
        self.EstPeriod = struct("EstPeriod", [("state", self.EstState), ("xi_predict", real * 2),
                                              ("dt", real), ("xi", real * 2), ("z_gyro", real),
                                              ("stamp", ctypes.c_uint32)])
        self.EstLate = struct("EstLate", [("ring", self.EstPeriod * LATE_N), ("count", ctypes.c_uint32),
                                          ("newest", ctypes.c_uint32), ("xi_still", real)])
        dll.trackslip_est_late_init.argtypes = [ptr(self.EstLate), real]
        dll.trackslip_est_late_period.argtypes = [ptr(self.Est), ptr(self.EstLate), ptr(real), real,
                                                  ptr(real), real, ctypes.c_uint32]
        dll.trackslip_est_late_fix.argtypes = [ptr(self.Est), ptr(self.EstLate), ptr(real),
                                               ctypes.c_uint32]
        dll.trackslip_strerror.argtypes = [ctypes.c_int]
        dll.trackslip_strerror.restype = ctypes.c_char_p
        self.dll = dll
        self.kernels = {law: self.library.function(name) for law, name in KERNELS.items()}
        self.kernel = self.kernels["derived"]
        self.estimator = {name: self.library.function(f"{layout.ESTIMATOR_BASENAME}_{name}")
                          for name in ("predict", "update_gyro", "update_pose", "output")}

    def array(self, values: Sequence[float]) -> ctypes.Array:
        return (self.real * len(values))(*values)

    def init(self, p: Sequence[float], gains: Sequence[float], limits: Sequence[float],
             a_hat0: float, law: str | int = "derived") -> tuple[int, ctypes.Structure]:
        """trackslip_ctl_init; gains without gamma2 leave it 0."""
        ctl = self.Ctl()
        rc = self.dll.trackslip_ctl_init(ctl, LAWS.get(law, law), self.Params(*p),
                                         self.Gains(*gains), self.Limits(*limits), a_hat0)
        return rc, ctl

    def reference(self, qr: Sequence[float], eta_r: Sequence[float],
                  deta_r: Sequence[float] = (0.0, 0.0)) -> ctypes.Structure:
        return self.Reference(self.array(qr), self.array(eta_r), self.array(deta_r),
                              self.array([0.0, 0.0, 0.0]))

    def step(self, ctl: ctypes.Structure, q: Sequence[float], xi: Sequence[float],
             eta: Sequence[float], ref: ctypes.Structure, dt: float, want_e: bool = True
             ) -> tuple[int, np.ndarray, np.ndarray | None]:
        tau, e = self.array([np.nan, np.nan]), self.array([np.nan] * 5)
        rc = self.dll.trackslip_ctl_step(ctl, self.array(q), self.array(xi), self.array(eta), ref,
                                         dt, tau, e if want_e else None)
        return rc, np.array(tau[:]), np.array(e[:]) if want_e else None

    def ref_step(self, ref: ctypes.Structure, dt: float) -> int:
        return self.dll.trackslip_ref_step(ref, dt)

    def est_init(self, p: Sequence[float], q: Sequence[float], sigma_gyro: float,
                 sigma_pose: Sequence[float], s0: Sequence[float], P0: Sequence[float]
                 ) -> tuple[int, ctypes.Structure]:
        """trackslip_est_init."""
        est = self.Est()
        noise = self.EstNoise(self.array(q), sigma_gyro, self.array(sigma_pose))
        rc = self.dll.trackslip_est_init(est, self.Params(*p), noise, self.array(s0),
                                         self.array(P0))
        return rc, est

    def est_output(self, est: ctypes.Structure, xi: Sequence[float]
                   ) -> tuple[int, np.ndarray, np.ndarray, float]:
        q, eta, a = self.array([np.nan] * 3), self.array([np.nan] * 2), self.real(np.nan)
        rc = self.dll.trackslip_est_output(est, self.array(xi), q, eta, ctypes.byref(a))
        return rc, np.array(q[:]), np.array(eta[:]), a.value

    def strerror(self, code: int) -> str:
        return self.dll.trackslip_strerror(code).decode()


def snapshot(struct: ctypes.Structure) -> bytes:
    """The bytes of a ctypes structure (to check that a call left it untouched)."""
    return ctypes.string_at(ctypes.addressof(struct), ctypes.sizeof(struct))
