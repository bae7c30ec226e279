"""The paper's symbols, declared once with the signs the paper gives them.

Time-dependent quantities used in differentiation are undefined SymPy functions of
``t`` (what ``sympy.physics.mechanics.dynamicsymbols`` makes, without importing
sympy.physics: about 0.4 s of every ``trackslip derive``); everything the controller
or plant sees as a value is a plain symbol.
"""

import sympy as sp

t = sp.Symbol("t")


def _of_time(names: str) -> tuple:
    return tuple(f(t) for f in sp.symbols(names, cls=sp.Function, seq=True))


# Physical parameters (§2, §4): track separation, wheel radius, mass, yaw inertia.
b, r, m = sp.symbols("b r m", positive=True)
Iz = sp.Symbol("I", positive=True)

# Longitudinal slip ratio i ∈ [0, 1) and its reparametrisation a = 1/(1-i) ≥ 1 (§3.2).
i = sp.Symbol("i", nonnegative=True)
i_hat = sp.Symbol("i_hat", nonnegative=True)  # slip the controller assumes (§3.2: 1 - 1/â)
a = sp.Symbol("a", positive=True)
a_hat = sp.Symbol("a_hat", positive=True)
a_tilde = sp.Symbol("a_tilde", real=True)
a_hat_dot = sp.Symbol("a_hat_dot", real=True)

# Gains (15), (18), (23).
k1, k2, k3, k4, gamma = sp.symbols("k1 k2 k3 k4 gamma", positive=True)

# Posture, wheel speeds, body velocity, torques.
X, Y, psi = sp.symbols("X Y psi", real=True)
omega_L, omega_R = sp.symbols("omega_L omega_R", real=True)
v, omega = sp.symbols("v omega", real=True)  # body velocity η of the robot
v_c, omega_c = sp.symbols("v_c omega_c", real=True)  # commanded velocity η_c of (15)
tau_L, tau_R = sp.symbols("tau_L tau_R", real=True)

# Reference (12) and its velocity derivative.
X_r, Y_r, psi_r = sp.symbols("X_r Y_r psi_r", real=True)
v_r, omega_r = sp.symbols("v_r omega_r", real=True)
dv_r, domega_r = sp.symbols("dv_r domega_r", real=True)

# Errors (13), (17) and the auxiliary input (9)-(11).
e1, e2, e3, e4, e5 = sp.symbols("e1 e2 e3 e4 e5", real=True)
u1, u2 = sp.symbols("u1 u2", real=True)
xi_d_dot_L, xi_d_dot_R = sp.symbols("xidot_Ld xidot_Rd", real=True)  # ξ̇_d, kept symbolic
e_dot = sp.Matrix(sp.symbols("edot1:6", real=True))  # ė, kept symbolic in (22) and V̈

# What the paper's substitutions drop, named so that an assumption can set it to 0:
# the velocity coupling T(i)e_d in the kinematics and the torque mismatch (a/â − 1)u.
Delta_v, Delta_omega, Delta_4, Delta_5 = sp.symbols("Delta_v Delta_omega Delta_4 Delta_5", real=True)
a_dot = sp.Symbol("a_dot", real=True)  # da/dt: zero only between slip changes

# Generalised coordinates as functions of time for the Lagrangian (§2.2).
Xt, Yt, psit = _of_time("X Y psi")
omega_Lt, omega_Rt = _of_time("omega_L omega_R")
(it,) = _of_time("i")
di = sp.Symbol("di", real=True)  # di/dt as a value (the plant with a time-varying slip)
lam = sp.Symbol("lambda", real=True)

# Sampling ranges for numeric evidence: the paper's domain, 0 ≤ i < 1, |e3| < π.
DOMAIN = {i: (0.0, 0.9), i_hat: (0.0, 0.9), a: (1.0, 10.0), a_hat: (1.0, 10.0),
          e3: (-3.1, 3.1), psi: (-3.1, 3.1), psi_r: (-3.1, 3.1)}

# How the report typesets the symbols whose names SymPy would not.
LATEX_NAMES = {
    a_hat: r"\hat{a}", a_tilde: r"\tilde{a}", a_hat_dot: r"\dot{\hat{a}}", a_dot: r"\dot{a}",
    i_hat: r"\hat{\imath}", dv_r: r"\dot{v}_r", domega_r: r"\dot{\omega}_r",
    sp.Symbol("v_c_dot", real=True): r"\dot{v}_c", sp.Symbol("omega_c_dot", real=True): r"\dot{\omega}_c",
    sp.Symbol("theta_hat", real=True): r"\hat{\theta}", sp.Symbol("y_theta", real=True): r"y_{\theta}",
    sp.Symbol("a_min", positive=True): r"a_{\min}", sp.Symbol("a_max", positive=True): r"a_{\max}",
}
