"""The MCU API's tables: its laws (those of trackslip_gen.laws it offers), the fields
trackslip_ctl_init validates, its error codes (shared by the controller and the slip
estimator, trackslip_est), the estimator's noise fields. Plain data (no CasADi), read by
the APIs' renderers (trackslip_gen.api), the sampled loop of the simulation
(trackslip_gen.sim.sil) and the firmware rigs.
"""

from __future__ import annotations

from dataclasses import dataclass

from trackslip_gen.laws import API_LAWS
from trackslip_gen.layout import SKID_EST_FOLDER

# The laws the API offers, in the order of their TRACKSLIP_LAW_ values (trackslip_gen.laws).
LAWS = API_LAWS
LAW_BY_NAME = {law.name: law for law in LAWS}

# The adapted estimates (the ctl fields of that name, with their rates ``<name>_dot``), in
# the order of the step's ``rate``, with the ctl fields of the bounds each entry is
# projected onto (None: not projected). Their sizes are the kernels' ports (an array when
# larger than 1).
ESTIMATES = {"a_hat": ("a_min", "a_max"), "theta_hat": ("theta_min", "theta_max"),
             "a_hat_lr": ("a_min", "a_max"), "p_hat": (None, None)}


@dataclass(frozen=True)
class Field:
    """A struct field validated by trackslip_ctl_init, with its error code."""

    name: str
    label: str
    meaning: str
    unit: str
    error: str
    law: str = ""  # validated (and used) only by this law; "" for every law
    zero: str = ""  # what 0 means when it is allowed (>= 0, not > 0); "" for > 0


PARAMS = (
    Field("b", "track separation", "distance between the track centre lines", "m", "TRACKSLIP_E_B"),
    Field("r", "sprocket radius", "radius of the driving sprockets (wheels)", "m", "TRACKSLIP_E_R"),
    Field("m", "mass", "mass of the robot", "kg", "TRACKSLIP_E_M"),
    Field("I", "yaw inertia", "moment of inertia about the vertical axis", "kg m^2", "TRACKSLIP_E_I"),
    Field("d", "tracked point", "offset ahead of the body origin of the point the skid law tracks "
          "(the ICR's longitudinal offset x_0 when known)", "m", "TRACKSLIP_E_D", "skid",
          zero="the body origin"),
)
GAINS = (
    Field("k1", "gain k1", "gain of the along-track error e1", "1/s", "TRACKSLIP_E_K1"),
    Field("k2", "gain k2", "gain of the lateral error e2", "1/m^2", "TRACKSLIP_E_K2"),
    Field("k3", "gain k3", "gain of the heading error e3", "1/s", "TRACKSLIP_E_K3"),
    Field("k4", "gain k4", "gain of the wheel-speed errors e4, e5", "1/s", "TRACKSLIP_E_K4"),
    Field("gamma", "adaptation gain", "adaptation gain of a_hat", "1/m^2", "TRACKSLIP_E_GAMMA",
          zero="no adaptation"),
    Field("gamma2", "adaptation gain", "adaptation gain of theta_hat (corrected law only)",
          "s", "TRACKSLIP_E_GAMMA2", "corrected", zero="no adaptation"),
    Field("gamma_p", "adaptation gain", "adaptation gain of the lumped parameters p_hat (skid law "
          "only)", "1", "TRACKSLIP_E_GAMMA_P", "skid", zero="no adaptation"),
    Field("kappa", "prediction-error weight", "weight of each track's slip prediction error "
          "a_hat_k s_k - r omega_k in the update of a_hat_lr (skid law only)", "s",
          "TRACKSLIP_E_KAPPA", "skid", zero="tracking errors alone"),
)


ROBOT = tuple(f for f in PARAMS if not f.law)  # the robot's own: every law's, the estimator's


def used(fields: tuple[Field, ...], law: str) -> tuple[Field, ...]:
    """The fields of ``fields`` that ``law`` reads, in table order: its kernel's layout of
    trackslip_params (p) or trackslip_gains (gains)."""
    return tuple(f for f in fields if f.law in ("", law))


@dataclass(frozen=True)
class Error:
    """A return value of the API: macro name, value and what it means."""

    name: str
    value: int
    meaning: str
    law: str = ""  # returned only by this law's init: its text is in builds with that law only


def _errors() -> tuple[Error, ...]:
    listed = [
        ("TRACKSLIP_OK", "success"),
        ("TRACKSLIP_E_NULL", "a required pointer argument is NULL"),
        ("TRACKSLIP_E_NOT_INIT", "the controller or estimator was not initialised by a successful "
                                 "trackslip_ctl_init or trackslip_est_init"),
        ("TRACKSLIP_E_LAW", "law is not a TRACKSLIP_LAW_ value compiled into this build"),
        *((f.error, f"{struct}->{f.name} ({f.label}) must be finite and "
           + (f">= 0 (0: {f.zero})" if f.zero else "> 0")
           + (f" (law {f.law})" if f.law else ""))
          for struct, fields in (("p", PARAMS), ("gains", GAINS)) for f in fields),
        ("TRACKSLIP_E_A_MIN", "limits->a_min must be finite and >= 1"
         + "".join(f" (>= {law.a_min_floor:g} for law {law.name})" for law in LAWS if law.brakes)),
        ("TRACKSLIP_E_A_MAX", "limits->a_max must be finite and > a_min"),
        ("TRACKSLIP_E_TAU_MAX", "limits->tau_max must be finite and >= 0"),
        ("TRACKSLIP_E_A_HAT", "a_hat (initial or set) must be finite and in [a_min, a_max]"),
        ("TRACKSLIP_E_DT", "dt must be finite and > 0"),
        ("TRACKSLIP_E_Q", "the pose q has a NaN or an infinity"),
        ("TRACKSLIP_E_XI", "the wheel speeds xi have a NaN or an infinity"),
        ("TRACKSLIP_E_ETA", "the body velocity eta has a NaN or an infinity"),
        ("TRACKSLIP_E_REF", "the reference (qr, eta_r, deta_r, qr_carry) has a NaN or an infinity"),
        ("TRACKSLIP_E_OUTPUT", "the result is not finite (or a variance negative): inputs too "
                               "large for the precision"),
        ("TRACKSLIP_E_EST_Q", "noise->q (process noise) must be finite and >= 0"),
        ("TRACKSLIP_E_SIGMA", "noise->sigma_gyro and noise->sigma_pose must be finite and > 0"),
        ("TRACKSLIP_E_EST_STATE", "the estimator's initial state s0 must be finite, with theta > 0"),
        ("TRACKSLIP_E_EST_P", "the initial covariance P0 must be finite and positive definite"),
        ("TRACKSLIP_E_GYRO", "the gyro reading has a NaN or an infinity"),
        ("TRACKSLIP_E_FIX", "the pose fix has a NaN or an infinity"),
        ("TRACKSLIP_E_FIX_STAMP", "the pose fix is not newer than the last one accepted"),
    ]
    law_of = {f.error: f.law for f in (*PARAMS, *GAINS)}
    return tuple(Error(name, -n, meaning, law_of.get(name, ""))
                 for n, (name, meaning) in enumerate(listed))


ERRORS = _errors()


def error_meaning(code: int) -> str:
    """The text of the C API's return ``code`` (`ERRORS`)."""
    return next((e.meaning for e in ERRORS if e.value == code), "unknown error code")


@dataclass(frozen=True)
class Filter:
    """An EKF that the estimator API (trackslip_gen.est_api) is rendered around. A build holds
    one (the API's names trackslip_est_* are shared): the slip filter's in each C folder, the
    others in their own `folder` inside it, over the same kernels file."""

    name: str
    kernels: str  # the prefix of its generated kernels: <kernels>_predict, _update_gyro, ...
    state: tuple[str, ...]  # its state s (derive/estimator.py's or derive/skid_estimator.py's STATE)
    noise_units: tuple[str, ...]  # of each process noise density q
    positive: tuple[str, ...]  # entries of s that must be > 0 (the slip factors theta = 1/a)
    held: tuple[str, ...]  # entries held standing still, where pose fixes cannot tell them
    slips: str  # the output kernel's port of the slips a = 1/theta
    speed_noise: bool  # its gyro update takes the encoder speeds' deviation sigma_xi
    folder: str  # "" (the C folder itself) or its subfolder
    laws: tuple[str, ...]  # the laws whose estimated loop runs it (none: every other law)
    tuning: str  # the scenario's table of its q, sigma0 (trackslip_gen.sim.config)

    @property
    def upper(self) -> tuple[tuple[int, int], ...]:
        """P's stored entries: its upper triangle, row by row."""
        n = len(self.state)
        return tuple((r, c) for r in range(n) for c in range(r, n))

    @property
    def diagonal(self) -> tuple[int, ...]:
        """Where P's diagonal entries are among `upper`."""
        return tuple(k for k, (r, c) in enumerate(self.upper) if r == c)

    def index(self, names: tuple[str, ...]) -> tuple[int, ...]:
        return tuple(self.state.index(name) for name in names)


FILTERS = (
    Filter("slip", "trackslip_estimator", ("X", "Y", "psi", "theta", "b_g"),
           ("m^2/s", "m^2/s", "rad^2/s", "1/s", "rad^2/s^3"), ("theta",), ("theta",), "a_hat",
           False, "", (), "estimator"),
    Filter("skid", "trackslip_skid_estimator", ("X", "Y", "psi", "theta_L", "theta_R", "x_0", "b_g"),
           ("m^2/s", "m^2/s", "rad^2/s", "1/s", "1/s", "m^2/s", "rad^2/s^3"), ("theta_L", "theta_R"),
           ("theta_L", "theta_R", "x_0"), "a_hat_lr", True, SKID_EST_FOLDER, ("skid",),
           "skid_estimator"),
)
FILTER_BY_NAME = {f.name: f for f in FILTERS}


def filter_of(law: str) -> Filter:
    """The filter that the estimated loop (measurement.velocity = estimated) runs under ``law``."""
    return next((f for f in FILTERS if law in f.laws), FILTERS[0])


# The slip filter's state s and the storage of its covariance P (derive/estimator.py's STATE
# and UPPER, as plain data for the renderers; tests/derive/test_estimator.py checks them):
# P travels as its upper triangle, row by row.
EST_STATE = FILTERS[0].state
EST_UPPER = FILTERS[0].upper
EST_DIAGONAL = FILTERS[0].diagonal  # P's diagonal entries
