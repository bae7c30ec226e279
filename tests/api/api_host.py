"""The generated controller and estimator APIs compiled for the host and bound with ctypes
(test helper)."""

from __future__ import annotations

import ctypes
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from trackslip_gen import api_spec, layout, native

# The translation unit's files: the C folder's, and the estimator API's of its filter's folder
UNIT_FILES = (f"{layout.API_CONFIG_BASENAME}.h",
              *(f"{name}.{ext}" for ext in ("h", "c")
                for name in (layout.MODEL_BASENAME, layout.API_BASENAME, layout.ESTIMATOR_BASENAME)))
EST_FILES = (f"{layout.EST_CONFIG_BASENAME}.h",
             *(f"{name}.{ext}" for ext in ("h", "c")
               for name in (layout.EST_API_BASENAME, layout.EST_LATE_BASENAME)))
# Each filter's estimator API as typed here, independently of api_spec.FILTERS (a witness of
# its struct layout): its folder in the C folder, state size, whether its noise has
# sigma_xi, the slips its output gives, its kernels' prefix
ESTIMATORS = {"slip": ("", 5, False, 1, "trackslip_estimator"),
              "skid": ("skid_est", 7, True, 2, "trackslip_skid_estimator")}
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


def unit_source(folder: Path, estimator: str = "slip") -> str:
    """The API and its kernels as one translation unit (the cache key covers them all), with
    the estimator API of filter ``estimator``."""
    est = folder / ESTIMATORS[estimator][0]
    return "\n".join([*((folder / name).read_text() for name in UNIT_FILES),
                      *((est / name).read_text() for name in EST_FILES)])


class Api:
    """trackslip_ctl_init / _step, trackslip_ref_step, the laws' kernels and the estimator
    API of one filter (`ESTIMATORS`), in one precision."""

    def __init__(self, precision: str, build_dir: Path, folder: Path | None = None,
                 estimator: str = "slip") -> None:
        folder = folder or layout.C_TARGETS[precision].directory()
        est_folder, ns, speed_noise, self.n_slips, prefix = ESTIMATORS[estimator]
        unit = build_dir / f"api_{precision}_{estimator}.c"
        unit.write_text(unit_source(folder, estimator))
        self.library = native.build(unit, (f"-I{folder / est_folder}", f"-I{folder}"), precision,
                                    build_dir)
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
        speed = [("sigma_xi", real)] if speed_noise else []
        self.EstNoise = struct("EstNoise", [("q", real * ns), ("sigma_gyro", real),
                                            ("sigma_pose", real * 3), *speed])
        self.EstState = struct("EstState", [("s", real * ns), ("P", real * (ns * (ns + 1) // 2))])
        self.Est = struct("Est", [("state", self.EstState), ("p", real * 4),
                                  ("q", real * ns), ("sigma_gyro", real), ("sigma_pose", real * 3),
                                  *speed, ("stamp", ctypes.c_uint32), ("has_fix", ctypes.c_int32),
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
        self.estimator = {name: self.library.function(f"{prefix}_{name}")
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
                 sigma_pose: Sequence[float], s0: Sequence[float], P0: Sequence[float],
                 sigma_xi: float | None = None) -> tuple[int, ctypes.Structure]:
        """trackslip_est_init (``sigma_xi``: the skid filter's encoder speed deviation)."""
        est = self.Est()
        speed = () if sigma_xi is None else (sigma_xi,)
        noise = self.EstNoise(self.array(q), sigma_gyro, self.array(sigma_pose), *speed)
        rc = self.dll.trackslip_est_init(est, self.Params(*p), noise, self.array(s0),
                                         self.array(P0))
        return rc, est

    def est_output(self, est: ctypes.Structure, xi: Sequence[float]
                   ) -> tuple[int, np.ndarray, np.ndarray, float | np.ndarray]:
        """trackslip_est_output: (code, q, eta, a): a the one slip, or the skid filter's two."""
        q, eta = self.array([np.nan] * 3), self.array([np.nan] * 2)
        a = self.array([np.nan] * self.n_slips)
        rc = self.dll.trackslip_est_output(est, self.array(xi), q, eta, a)
        return rc, np.array(q[:]), np.array(eta[:]), a[0] if self.n_slips == 1 else np.array(a[:])

    def strerror(self, code: int) -> str:
        return self.dll.trackslip_strerror(code).decode()


def snapshot(struct: ctypes.Structure) -> bytes:
    """The bytes of a ctypes structure (to check that a call left it untouched)."""
    return ctypes.string_at(ctypes.addressof(struct), ctypes.sizeof(struct))
