#!/usr/bin/env python3
"""Independent SymPy derivation of the robot's constrained Lagrangian dynamics.

Regenerate (from the repository root):

    python3 tests/reference/derive_mech.py

which (re)writes ``tests/reference/mech.json``.  Deterministic; a few seconds.

This script does not share code with lieflow-mech: it builds the kinetic energy
of Yun & Yamamoto's robot (Figure 1) from the positions of the parts as
functions of time, forms the Euler-Lagrange expressions d/dt dK/dqdot - dK/dq
symbolically, and reads M(q) and V(q, qdot) off them (M = coefficient of qddot,
V = the rest).  Then S(q), Sdot eta, S^T M S, f(x), g(x) of (28), the
computed torque (29) and the Lagrange multipliers of (5) follow by plain SymPy
linear algebra.

Parameters (exact): b=3/4, d=3/10, r=3/20, m_c=30, m_w=1, I_c=125/8,
I_w=1/200, I_m=1/400 (c = r/(2b) = 1/10, cb = r/2 = 3/40).

Points are doubles; they are converted to their exact binary values before
evaluation (so the reference has no decimal-to-binary offset).  Every value is
evaluated with mpmath at 60 and 100 digits, which must agree to 45 digits,
then rounded to the nearest double.

Conventions: x = (x1, x2, theta1, theta2, eta1, eta2) with eta = thetadot and
phi = c (theta1 - theta2) (the paper's (9)); q5 = (x1, x2, phi, theta1,
theta2).  Matrices are nested lists [row][col]; g[pt][j][comp] is column j.

Paper checks (parameters symbolic, c = r/(2b)): (15) as printed vs the
derived K; (21) M and V as printed; (17)-(20) as printed; (29).
"""

import json
import os
import sys

import mpmath
import sympy as sp

HERE = os.path.dirname(os.path.abspath(__file__))

# ---------------------------------------------------------------------------
# Exact evaluation
# ---------------------------------------------------------------------------


def to_double(expr, subs):
    """expr at the exact point `subs`, at 60 and 100 digits, rounded to a double."""
    values = []
    for digits in (60, 100):
        v = sp.N(expr.subs(subs), digits)
        values.append(sp.Float(v, digits))
    a, b = values
    if a == 0 and b == 0:
        return 0.0
    if abs(a - b) > abs(b) * sp.Float(10) ** -45:
        sys.exit(f"precision check failed: {a} vs {b}")
    if abs(b) < sp.Float(10) ** -40:
        # Structurally zero but not simplified: report it as an exact zero.
        if sp.simplify(expr.subs(subs)) == 0:
            return 0.0
        sys.exit(f"tiny nonzero value {b}")
    return float(mpmath.mpf(str(b)))


def exact(x):
    return sp.Rational(x)  # the exact binary value of the double


def tolist(m, subs):
    if isinstance(m, sp.MatrixBase):
        return [[to_double(m[i, j], subs) for j in range(m.cols)] for i in range(m.rows)]
    return to_double(m, subs)


def vec(m, subs):
    return [to_double(v, subs) for v in m]


# ---------------------------------------------------------------------------
# The robot, from the geometry of Figure 1
# ---------------------------------------------------------------------------

t = sp.Symbol("t")
b, d, r, m_c, m_w, I_c, I_w, I_m = sp.symbols("b d r m_c m_w I_c I_w I_m", positive=True)
PARAMS = {
    b: sp.Rational(3, 4), d: sp.Rational(3, 10), r: sp.Rational(3, 20),
    m_c: sp.Integer(30), m_w: sp.Integer(1), I_c: sp.Rational(125, 8),
    I_w: sp.Rational(1, 200), I_m: sp.Rational(1, 400),
}
c = r / (2 * b)


def kinetic_energy(x1, x2, phi, th1, th2):
    """K of body and wheels from positions (functions of t)."""
    u = sp.Matrix([sp.cos(phi), sp.sin(phi)])
    w = sp.Matrix([sp.sin(phi), -sp.cos(phi)])  # towards the right wheel (theta1)
    p0 = sp.Matrix([x1, x2])
    G = p0 + d * u
    W1 = p0 + b * w
    W2 = p0 - b * w
    sq = lambda v: (v.diff(t).T * v.diff(t))[0, 0]
    phid = phi.diff(t)
    body = m_c / 2 * sq(G) + (I_c - m_c * d**2) / 2 * phid**2
    wheels = m_w / 2 * (sq(W1) + sq(W2)) + I_w / 2 * (th1.diff(t)**2 + th2.diff(t)**2) \
        + 2 * I_m / 2 * phid**2
    return sp.expand(body + wheels)


def lagrange_split(K, coords):
    """M and V of d/dt dK/dqdot - dK/dq = M qddot + V, with q, qdot, qddot as symbols."""
    n = len(coords)
    q = sp.symbols(f"q0:{n}")
    v = sp.symbols(f"v0:{n}")
    a = sp.symbols(f"a0:{n}")
    rep = {}
    for i, f in enumerate(coords):
        rep[f.diff(t, 2)] = a[i]
    for i, f in enumerate(coords):
        rep[f.diff(t)] = v[i]
    for i, f in enumerate(coords):
        rep[f] = q[i]
    el = []
    for f in coords:
        e = sp.diff(K.diff(f.diff(t)), t) - K.diff(f)
        el.append(sp.expand(e.subs(rep)))
    M = sp.Matrix(n, n, lambda i, j: sp.diff(el[i], a[j]))
    V = sp.Matrix([sp.simplify(el[i] - sum(M[i, j] * a[j] for j in range(n))) for i in range(n)])
    Ksym = K.subs(rep)
    return sp.simplify(M), V, Ksym, q, v


# Five coordinates, nothing eliminated.
F5 = [sp.Function(nm)(t) for nm in ("x1", "x2", "phi", "th1", "th2")]
K5 = kinetic_energy(*F5)
M5, V5, K5s, q5, v5 = lagrange_split(K5, F5)

# Four coordinates on the leaf phi = c (theta1 - theta2).
F4 = [sp.Function(nm)(t) for nm in ("x1", "x2", "th1", "th2")]
phi4 = c * (F4[2] - F4[3])
K4 = kinetic_energy(F4[0], F4[1], phi4, F4[2], F4[3])
M4, V4, K4s, q4, v4 = lagrange_split(K4, F4)

# The paper's (15), with m = m_c + 2 m_w and I = I_c + 2 m_w b^2 + 2 I_m.
mm = m_c + 2 * m_w
II = I_c + 2 * m_w * b**2 + 2 * I_m
ph = c * (q4[2] - q4[3])
K15_printed = mm / 2 * (v4[0]**2 + v4[1]**2) \
    + m_c * d * (v4[2] - v4[3]) * (v4[1] * sp.cos(ph) - v4[0] * sp.sin(ph)) \
    + I_w / 2 * (v4[2]**2 + v4[3]**2) + II * c**2 / 2 * (v4[2] - v4[3])**2
K15_with_c = K15_printed.subs(d, d * c)  # the cross term with m_c d c
checks = {}
checks["K15_as_printed_matches_geometry"] = sp.simplify(K15_printed - K4s) == 0
checks["K15_with_c_in_cross_term_matches_geometry"] = sp.simplify(
    mm / 2 * (v4[0]**2 + v4[1]**2)
    + m_c * d * c * (v4[2] - v4[3]) * (v4[1] * sp.cos(ph) - v4[0] * sp.sin(ph))
    + I_w / 2 * (v4[2]**2 + v4[3]**2) + II * c**2 / 2 * (v4[2] - v4[3])**2 - K4s) == 0

# (21) as printed.
sn, cs = sp.sin(ph), sp.cos(ph)
a = m_c * d
M21_printed = sp.Matrix([
    [mm, 0, -a * sn, a * sn],
    [0, mm, a * cs, -a * cs],
    [-a * sn, a * cs, II * c**2 + I_w, -II * c**2],
    [a * sn, -a * cs, -II * c**2, II * c**2 + I_w],
])
phid = c * (v4[2] - v4[3])
V21_printed = sp.Matrix([-m_c * d * phid**2 * cs, -m_c * d * phid**2 * sn, 0, 0])
checks["M21_as_printed_matches"] = sp.simplify(M21_printed - M4) == sp.zeros(4, 4)
checks["M21_with_c_matches"] = sp.simplify(M21_printed.subs(d, d * c) - M4) == sp.zeros(4, 4)
checks["V21_as_printed_matches"] = sp.simplify(V21_printed - V4) == sp.zeros(4, 1)

# S (22), Sdot eta, the state-space form (28), the torque (29).
e1, e2 = sp.symbols("eta1 eta2")
eta = sp.Matrix([e1, e2])
cb = r / 2
S4 = sp.Matrix([[cb * cs, cb * cs], [cb * sn, cb * sn], [1, 0], [0, 1]])
A14 = sp.Matrix([[-sn, cs, 0, 0], [-cs, -sn, cb, cb]])
checks["A14_S22_zero"] = sp.simplify(A14 * S4) == sp.zeros(2, 2)
qdot_eta = S4 * eta
on_state = {v4[i]: qdot_eta[i] for i in range(4)}
M4x = M4
V4x = V4.subs(on_state)
Sdot_eta = sum((S4.diff(q4[l]) * qdot_eta[l] for l in range(4)), sp.zeros(4, 2)) * eta
E4 = sp.Matrix([[0, 0], [0, 0], [1, 0], [0, 1]])
STMS = sp.simplify(S4.T * M4x * S4)
STMS_inv = sp.simplify(STMS.inv())
rb = sp.simplify(S4.T * M4x * Sdot_eta + S4.T * V4x)
STE = S4.T * E4
f28 = sp.Matrix.vstack(S4 * eta, -STMS_inv * rb)
g28 = sp.Matrix.vstack(sp.zeros(4, 2), STMS_inv * STE)
alpha29 = STE.inv() * rb
beta29 = STE.inv() * STMS
checks["STE_is_identity"] = sp.simplify(STE - sp.eye(2)) == sp.zeros(2, 2)
# (29) as printed: alpha = S^T M Sdot eta + S^T V, beta = (S^T M S) S^T E.
checks["alpha29_as_printed_matches"] = sp.simplify(
    S4.T * M4x * Sdot_eta + S4.T * V4x - alpha29) == sp.zeros(2, 1)
checks["beta29_as_printed_matches"] = sp.simplify(STMS * STE - beta29) == sp.zeros(2, 2)
# What the missing c of (15)/(21) changes downstream: S^T M S (the coupling
# entries meet only the lateral components of S, which vanish) and
# S^T M Sdot eta + S^T V, hence f of (28).
STMS_printed = sp.simplify(S4.T * M21_printed * S4)
rb_printed = sp.simplify(S4.T * M21_printed * Sdot_eta + S4.T * V4x)
checks["STMS_with_printed_M_matches"] = sp.simplify(STMS_printed - STMS) == sp.zeros(2, 2)
checks["reduced_bias_with_printed_M_matches"] = sp.simplify(rb_printed - rb) == sp.zeros(2, 1)
# K as printed agrees with the true K along admissible motions q' = S eta.
checks["K15_as_printed_matches_on_admissible_velocities"] = sp.simplify(
    (K15_printed - K4s).subs({v4[i]: qdot_eta[i] for i in range(4)})) == 0
# (28) as printed has S^T M S Sdot eta: a 2x2 matrix times a 4-vector.
checks["f28_as_printed_is_dimensionally_consistent"] = STMS.shape[1] == Sdot_eta.shape[0]

# (17)-(20) as printed, against the Lagrange equations with multipliers of (14):
# M qddot + V = E tau - A^T lambda.  Residual of each printed line, with
# qddot, lambda, tau symbols and phi = c (theta1 - theta2).
acc = sp.symbols("acc0:4")
l1, l2, t1, t2 = sp.symbols("lambda1 lambda2 tau1 tau2")
phidd = c * (acc[2] - acc[3])
true_eqs = M4 * sp.Matrix(acc) + V4 - E4 * sp.Matrix([t1, t2]) + A14.T * sp.Matrix([l1, l2])
printed = [
    mm * acc[0] - m_c * d * (phidd * sn + phid**2 * cs) - (l1 * sn + l2 * cs),
    mm * acc[1] + m_c * d * (phidd * cs - phid**2 * sn) - (-l1 * cs + l2 * sn),
    m_c * d * (acc[1] * cs - acc[0] * sn) + (II * c**2 + I_w) * acc[2] - II * c**2 * acc[3]
    - (t1 - cb * l2),
    -m_c * d * (acc[1] * cs - acc[0] * sn) - II * c**2 * acc[2] + (II * c**2 + I_w) * acc[3]
    - (t2 - cb * l2),
]
for i, p in enumerate(printed):
    checks[f"eq{17 + i}_as_printed_matches"] = sp.simplify(p - true_eqs[i]) == 0
for i in (2, 3):
    fixed = printed[i].subs(d, d * c)
    checks[f"eq{17 + i}_with_c_matches"] = sp.simplify(fixed - true_eqs[i]) == 0

# Multipliers of the three constraints (5), five coordinates.
phi5 = q5[2]
s5, c5 = sp.sin(phi5), sp.cos(phi5)
A5 = sp.Matrix([[-s5, c5, 0, 0, 0], [-c5, -s5, -b, r, 0], [-c5, -s5, b, 0, r]])
S5 = sp.Matrix([[cb * c5, cb * c5], [cb * s5, cb * s5], [c, -c], [1, 0], [0, 1]])
E5 = sp.Matrix([[0, 0], [0, 0], [0, 0], [1, 0], [0, 1]])
checks["A5_S6_zero"] = sp.simplify(A5 * S5) == sp.zeros(3, 2)
qd5 = S5 * eta
V5x = V5.subs({v5[i]: qd5[i] for i in range(5)})
Sdot5 = sum((S5.diff(q5[l]) * qd5[l] for l in range(5)), sp.zeros(5, 2)) * eta
etad = sp.symbols("etad0:2")
lam = sp.symbols("lam0:3")
tau = sp.Matrix([t1, t2])
eqs = M5 * (S5 * sp.Matrix(etad) + Sdot5) + V5x - E5 * tau + A5.T * sp.Matrix(lam)
unknowns = list(etad) + list(lam)
Amat, bvec = sp.linear_eq_to_matrix(list(eqs), unknowns)
solution = Amat.LUsolve(bvec)
sol = {u: solution[i] for i, u in enumerate(unknowns)}

for name, ok in checks.items():
    print(f"{name}: {ok}", flush=True)
for must in ("K15_with_c_in_cross_term_matches_geometry", "M21_with_c_matches",
             "V21_as_printed_matches", "A14_S22_zero", "A5_S6_zero", "STE_is_identity"):
    if not checks[must]:
        sys.exit(f"consistency check failed: {must}")

# ---------------------------------------------------------------------------
# Points and values
# ---------------------------------------------------------------------------

core = json.load(open(os.path.join(HERE, "core.json")))
points6 = core["systems"]["robot_kin_look"]["points"] + [
    [0.3, -0.2, 15.707963267948966, 0.0, 0.7, -0.4],  # phi = pi/2: cos phi ~ 0
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
]
taus = [[0.8, -0.3], [-1.2, 0.5], [0.05, 0.9], [0.4, 0.4], [-0.6, 1.1]]
points10 = [
    [0.4, -0.7, 1.1, 3.2, -2.5, 0.9, -0.3, 1.7, -1.2, 0.6],
    [-0.9, 0.2, -2.6, -7.1, 4.4, -1.5, 0.8, -0.4, 2.0, -1.1],
    [0.1, 0.5, 3.0, 0.5, 9.3, 0.2, 0.1, 0.9, 1.3, -0.7],
]
points7 = [
    [0.4, -0.7, 1.1, 3.2, -2.5, 0.9, -0.3],
    [-0.9, 0.2, -2.6, -7.1, 4.4, -1.5, 0.8],
    [0.1, 0.5, 3.0, 0.5, 9.3, 0.2, 0.1],
]

robot4 = {k: [] for k in ("M", "V", "S", "Sdot_eta", "STMS", "reduced_bias", "f", "g",
                          "alpha", "beta", "K")}
qd_sym = sp.Matrix(v4)
for x in points6:
    X = [exact(v) for v in x]
    subs = dict(PARAMS)
    subs.update({q4[i]: X[i] for i in range(4)})
    subs.update({e1: X[4], e2: X[5]})
    subs.update({v4[i]: qdot_eta[i].subs(subs) for i in range(4)})
    robot4["M"].append(tolist(M4, subs))
    robot4["V"].append(vec(V4x, subs))
    robot4["S"].append(tolist(S4, subs))
    robot4["Sdot_eta"].append(vec(Sdot_eta, subs))
    robot4["STMS"].append(tolist(STMS, subs))
    robot4["reduced_bias"].append(vec(rb, subs))
    robot4["f"].append(vec(f28, subs))
    robot4["g"].append([vec(g28[:, j], subs) for j in range(2)])
    robot4["alpha"].append(vec(alpha29, subs))
    robot4["beta"].append(tolist(beta29, subs))
    robot4["K"].append(to_double(K4s.subs({v4[i]: qdot_eta[i] for i in range(4)}), subs))

robot5 = {"points": points10, "M": [], "V": [], "K": []}
for x in points10:
    X = [exact(v) for v in x]
    subs = dict(PARAMS)
    subs.update({q5[i]: X[i] for i in range(5)})
    subs.update({v5[i]: X[5 + i] for i in range(5)})
    robot5["M"].append(tolist(M5, subs))
    robot5["V"].append(vec(V5, subs))
    robot5["K"].append(to_double(K5s, subs))

mult = {"points": points7, "tau": taus[:3], "eta_dot": [], "lambda": []}
for x, tt in zip(points7, taus):
    X = [exact(v) for v in x]
    subs = dict(PARAMS)
    subs.update({q5[i]: X[i] for i in range(5)})
    subs.update({e1: X[5], e2: X[6], t1: exact(tt[0]), t2: exact(tt[1])})
    mult["eta_dot"].append([to_double(sol[etad[i]], subs) for i in range(2)])
    mult["lambda"].append([to_double(sol[lam[i]], subs) for i in range(3)])

out = {
    "generator": "tests/reference/derive_mech.py",
    "params": {"b": 0.75, "d": 0.3, "r": 0.15, "m_c": 30.0, "m_w": 1.0, "I_c": 15.625,
               "I_w": 0.005, "I_m": 0.0025},
    "robot4": dict(points=points6, **robot4),
    "robot5": robot5,
    "multipliers5": mult,
    "paper": {
        "checks": checks,
        "M4_symbolic": str(sp.simplify(M4.subs(d, d))),
        "V4_symbolic": str(V4),
        "STMS_symbolic": str(STMS),
        "reduced_bias_symbolic": str(rb),
        "reduced_bias_with_printed_M_symbolic": str(rb_printed),
    },
}
with open(os.path.join(HERE, "mech.json"), "w") as fh:
    json.dump(out, fh, indent=1, sort_keys=True)
    fh.write("\n")
print("wrote tests/reference/mech.json")
