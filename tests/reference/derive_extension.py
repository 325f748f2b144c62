#!/usr/bin/env python3
"""Independent SymPy derivation of the dynamic-extension compensator of the mobile robot.

Yun & Yamamoto (1992), section 4.2, equations (30)-(45): the reduced model (30)
with the centre-point output y = (x1, x2).

Regenerate (from the repository root):

    python3 tests/reference/derive_extension.py

which (re)writes ``tests/reference/extension.json``.  The script is deterministic
(two runs give byte-identical output) and takes a few seconds.  It prints every
check it makes and aborts if a consistency check fails.  The comparisons with
the paper are recorded, not enforced: a disagreement is written to the JSON as
``false`` together with the correct form.

It reuses the evaluator and the operators of ``derive_core.py`` and
``derive_analysis.py`` (same directory) and follows their conventions:

* Lie derivative:   L_f h = (dh/dx) f,  L_f^0 h = h,  L_f^k h = L_f(L_f^{k-1} h).
* Mixed derivative: L_{g_j} L_f^k h_i = (d(L_f^k h_i)/dx) g_j.
* Decoupling matrix for relative degrees r: A[i][j] = L_{g_j} L_f^{r_i - 1} h_i,
  b[i] = L_f^{r_i} h_i, det A = A00 A11 - A01 A10.
* All arrays are 0-based; states are column vectors.

The system
----------
x = (x1, x2, theta1, theta2, eta1, eta2), phi = c (theta1 - theta2),
f = (cb cos(phi)(eta1 + eta2), cb sin(phi)(eta1 + eta2), eta1, eta2, 0, 0),
g1 = e5, g2 = e6 (inputs mu1, mu2), y = (x1, x2).
Exact parameters: b = 3/4, r = 3/20, c = r/(2b) = 1/10, cb = r/2 = 3/40.

Part A, the paper's compensator (``paper``)
-------------------------------------------
The paper's symbolic claims are checked with c and b kept symbolic (c, b > 0)
and cb = c*b (= r/2): the paper's "cb" is the product c b.  Expressions are
written with phi as a symbol (the true ones depend on theta1, theta2 only
through phi; the script checks this).  Each comparison is made symbolically
(``sympy.simplify`` of the difference) and cross-checked numerically at three
rational sample values at 60 digits; the two verdicts must agree.

* S1 (32) = [L_gj L_f h_i] and Sdot1 eta = (d S1/dt) eta, against the printed
  c^2 b (eta1^2 - eta2^2)(-sin phi, cos phi).
* The static feedback (36), mu = alpha2 + beta2 u: y'' under it against (37),
  and f + g alpha2, g beta2 against the printed f2, g2 of (39).
* Under (39), y2', y2'', y2''' as total time derivatives with u1 a time-varying
  parameter (d/dt u1 = u1dot, d/dt u2 = u2dot; u2dot does not appear), against
  the printed expressions; Q1..Q4 of (40) are read off the true y2''' as the
  coefficients of 1, u1, u1dot, u2 (after checking that y2''' is affine in them).
* The dynamic feedback (42)-(43) with xi = u1 (alpha4 = 0, beta4 = [1 0],
  alpha3, beta3 as printed, with the true Q): the closed loop on (x, xi) is
  differentiated with v1, v2 time-varying (v1dot, v2dot symbols); (44)-(45)
  hold if y1''' = v1 and y2''' = v2 identically.
* The singular set: the denominators of (36) and of Q1..Q4, and the zeros of Q4.

Part B, the generic algorithm's compensator (``generic``)
---------------------------------------------------------
With exact numeric parameters.  With r = (2, 2), A(x) = [L_gj L_f h_i],
b(x) = [L_f^2 h_i], pivot row I = {1}, pivot column J = {1}, K = {2}:

    mu1 = (w1 - b1(x) - A12(x) w2) / A11(x),   mu2 = w2,

then one integrator on w1: z = (x, xi), xi = w1, xi' = v1, w2 = v2.  The
extended system is z' = F(z) + G1(z) v1 + G2(z) v2 with
F = (f + g mu|_{w1 = xi, w2 = 0}, 0), G1 = e7, G2 = (g dmu/dw2, 0), y = (x1, x2).
The script computes its relative degrees (smallest k with a row of
L_Gj L_F^{k-1} y_i not identically zero), A_ext[i][j] = L_Gj L_F^{r_i-1} y_i,
b_ext[i] = L_F^{r_i} y_i, det A_ext and its factorisation, and checks the exact
correspondence with the paper (u1 = w1, u2 = -w2, A_ext = [[1, 0], [Q3, -Q4]],
b_ext = (0, Q1 + Q2 xi)).

Points: the three robot points of core.json (systems.robot_kin_look.points), as
the exact binary values of the doubles, with xi = 0.3, -0.45, 0.8 (exact
decimals).  Numbers: mpmath at 60 and at 100 digits, agreement to 45 digits,
rounded to the nearest double; exact zeros are 0.0.  Symbolic entries are
simplified before they are evaluated, so structural zeros are exact.

Independent check (made by the script): the whole generic step is redone in
plain mpmath at 200 digits without SymPy: A(x), b(x) by nested central
differences (phi(x + t v) - phi(x - t v)) / (2t), t = 1e-20, of the plain f, g,
h; then mu, F, G2; then L_Gj L_F^k y_i (k = 0..2) and L_F^3 y_i by further
nested differences of those.  F, G2, A_ext, b_ext and det A_ext must agree with
the symbolic values (evaluated at 200 digits) to 1e-30 relative, and
L_Gj L_F^k y_i (k = 0, 1) must vanish to 1e-30.

JSON layout
-----------
    generator, conventions, params{b, r, c, cb} (doubles), params_exact{...} (strings),
    paper: {
      note,
      S1, S1_printed, S1_agrees,
      S1dot_eta, S1dot_eta_printed, S1dot_eta_agrees,
      ydd_under_36, eq37_printed, eq37_agrees,
      f2, g2 (true, columns of g2 as lists), f2_printed, g2_printed, eq39_agrees,
      y2_dot, y2_ddot, y2_dddot (true, simplified),
      y2_dot_printed, y2_ddot_printed, y2_dddot_printed,
      y2_dot_agrees, y2_ddot_agrees, y2_dddot_agrees,
      y2_dot_correct, y2_ddot_correct, y2_dddot_correct (the true forms, also
        when they agree), y2_dddot_affine_in_u (bool),
      Q{Q1, Q2, Q3, Q4} (from the true y2'''), Q_printed{...} (read off the
        printed y2'''), Q_agrees{Q1..Q4},
      closed_loop_y3 [y1''', y2'''] (strings), eq44_45_hold,
      singular_set (string), singular_set_checks{...}
    },
    generic: {
      note, states[7], params_exact, points[pt][7],
      mu_symbolic[2] (in w1, w2), F_symbolic[7], G1_symbolic[7], G2_symbolic[7],
      F[pt][7], G1[pt][7], G2[pt][7],
      relative_degrees [3, 3],
      A_ext[pt][i][j], b_ext[pt][i], det_A_ext[pt],
      A_ext_symbolic, b_ext_symbolic, det_A_ext_symbolic,
      det_A_ext_factored, det_A_ext_symbolic_params (c, b symbolic, in phi),
      singular_note, correspondence_to_paper (string), correspondence_checks{...},
      fd_check_max_rel_error (string)
    }
Strings are SymPy's ``str``; ``phi`` stands for c (theta1 - theta2) where it
appears, and the Part B strings with numbers are in the states themselves
(phi = theta1/10 - theta2/10).
"""

import hashlib
import json
import os
import sys
import time

import mpmath
import sympy as sp
from sympy import Rational as R

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from derive_core import _mp_eval, lie  # noqa: E402
from derive_analysis import evaluate, mp_point, robot_points  # noqa: E402

OUT = os.path.join(HERE, "extension.json")

CONVENTIONS = (
    "L_f h = (dh/dx) f, L_f^0 h = h, L_f^k h = L_f(L_f^{k-1} h); "
    "L_{g_j} L_f^k h_i = (d(L_f^k h_i)/dx) g_j; decoupling A[i][j] = "
    "L_{g_j} L_f^{r_i-1} h_i, b[i] = L_f^{r_i} h_i; 0-based arrays, column-vector "
    "states; F[pt][comp], A_ext[pt][i][j], b_ext[pt][i]"
)

P_b, P_r = R(3, 4), R(3, 20)
P_c, P_cb = P_r / (2 * P_b), P_r / 2
assert P_c == R(1, 10) and P_cb == R(3, 40) and P_cb == P_c * P_b

STATES = ["x1", "x2", "theta1", "theta2", "eta1", "eta2"]
XIS = [R("0.3"), R("-0.45"), R("0.8")]

PH = sp.Symbol("phi", real=True)


def sym(names):
    return list(sp.symbols(" ".join(names), real=True))


def fields(xs, c, cb):
    x1, x2, th1, th2, e1, e2 = xs
    phi = c * (th1 - th2)
    f = [cb * sp.cos(phi) * (e1 + e2), cb * sp.sin(phi) * (e1 + e2), e1, e2, 0, 0]
    g = [[0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]]
    h = [x1, x2]
    return ([sp.sympify(e) for e in f], [[sp.sympify(e) for e in gj] for gj in g],
            [sp.sympify(e) for e in h], phi)


def to_phi(e, xs, c):
    """Write e (which must depend on theta1, theta2 only through phi) with the symbol phi."""
    th1, th2 = xs[2], xs[3]
    out = sp.sympify(e).subs(th1, th2 + PH / c)
    if th1 in out.free_symbols or th2 in out.free_symbols:
        raise RuntimeError("expression does not depend on theta through phi only: %s" % e)
    return out


def simp(e):
    return sp.simplify(sp.sympify(e))


def affine(e, ins):
    """e, affine in the symbols ins, as tidy(e|ins=0) + sum tidy(de/d in) in."""
    e = sp.sympify(e)
    parts = [tidy(e.subs({a: 0 for a in ins}))]
    parts += [tidy(sp.diff(e, a)) * a for a in ins]
    return sp.Add(*parts)


def tidy(e):
    """A readable simplified form (factored where SymPy can)."""
    s = simp(e)
    fs = sp.factor(s)
    return fs if sp.count_ops(fs) <= sp.count_ops(s) else s


# --------------------------------------------------------------------------
# Zero tests: symbolic, cross-checked numerically
# --------------------------------------------------------------------------

_SAMPLES = [R(3, 7), R(-5, 11), R(2, 3), R(-7, 13), R(5, 17), R(11, 19), R(-13, 23),
            R(17, 29), R(-19, 31), R(23, 37), R(-29, 41), R(31, 43), R(-37, 47)]


def numeric_size(e):
    """max |e| at three deterministic rational assignments of its free symbols (60 digits)."""
    e = sp.sympify(e)
    syms = sorted(e.free_symbols, key=lambda s: s.name)
    worst = mpmath.mpf(0)
    with mpmath.workdps(60):
        for k in range(3):
            env = {}
            for i, s in enumerate(syms):
                v = _SAMPLES[(i + 4 * k) % len(_SAMPLES)]
                if s.is_positive:
                    v = abs(v) + 1
                env[s] = mpmath.mpf(v.p) / v.q
            worst = max(worst, abs(_mp_eval(e, env, {})))
    return worst


def is_zero(e, what):
    """Symbolic zero test of e, with a numeric cross-check that must agree."""
    z = simp(e) == 0
    n = numeric_size(e) < mpmath.mpf(10) ** -45
    if z != n:
        raise RuntimeError("symbolic and numeric zero tests disagree on %s: %s" % (what, e))
    return z


def all_zero(es, what):
    return all([is_zero(e, what) for e in es])


# --------------------------------------------------------------------------
# Part A: the paper's compensator, c and b symbolic, cb = c b
# --------------------------------------------------------------------------


def paper_part():
    xs = sym(STATES)
    x1, x2, th1, th2, e1, e2 = xs
    c, b = sp.symbols("c b", positive=True)
    cb = c * b
    f, g, h, phi = fields(xs, c, cb)
    u1, u2, u1dot, u2dot = sp.symbols("u1 u2 u1dot u2dot", real=True)
    sph, cph, tph = sp.sin(PH), sp.cos(PH), sp.tan(PH)
    P = lambda e: to_phi(e, xs, c)  # noqa: E731
    out = {"note": "c, b symbolic (positive), cb = c*b = r/2; phi = c*(theta1 - theta2) is "
                   "written as the symbol phi; u1dot = d/dt u1"}
    print("Part A: the paper's compensator, c and b symbolic, cb = c b")

    # 1. Decoupling matrix S1 (32) and Sdot1 eta.
    Lfh = [lie(hi, f, xs) for hi in h]
    if not all_zero([lie(hi, gj, xs) for hi in h for gj in g], "L_g h"):
        raise RuntimeError("L_g h != 0")
    S1 = sp.Matrix([[lie(Lfh[i], gj, xs) for gj in g] for i in range(2)])
    S1_printed = sp.Matrix([[cb * cph, cb * cph], [cb * sph, cb * sph]])
    S1_ok = all_zero(list(S1.applyfunc(P) - S1_printed), "S1")
    eta = sp.Matrix([e1, e2])
    S1dot = S1.applyfunc(lambda e: lie(e, f, xs))  # S1 depends on theta only: mu drops out
    S1dot_eta = (S1dot * eta).applyfunc(P)
    S1dot_eta_printed = c**2 * b * (e1**2 - e2**2) * sp.Matrix([-sph, cph])
    S1dot_eta_ok = all_zero(list(S1dot_eta - S1dot_eta_printed), "S1dot eta")
    # y'' = S1 mu + Sdot1 eta must be L_f^2 h + S1 mu.
    if not all_zero([P(lie(Lfh[i], f, xs)) - S1dot_eta[i] for i in range(2)], "L_f^2 h"):
        raise RuntimeError("Sdot1 eta != L_f^2 h")
    print("  S1 (32) %s the paper; Sdot1 eta = %s: %s the paper"
          % ("AGREES with" if S1_ok else "DISAGREES with", [tidy(e) for e in S1dot_eta],
             "AGREES with" if S1dot_eta_ok else "DISAGREES with"))
    out.update({"S1": str(sp.Matrix(S1.applyfunc(P)).tolist()),
                "S1_printed": str(S1_printed.tolist()), "S1_agrees": bool(S1_ok),
                "S1dot_eta": str([tidy(e) for e in S1dot_eta]),
                "S1dot_eta_printed": str(list(S1dot_eta_printed)),
                "S1dot_eta_agrees": bool(S1dot_eta_ok)})

    # 2. The static feedback (36), (37) and (39).
    alpha2 = sp.Matrix([c * (e1**2 - e2**2) * sp.tan(phi), 0])
    beta2 = sp.Matrix([[1 / (cb * sp.cos(phi)), 1], [0, -1]])
    u = sp.Matrix([u1, u2])
    mu = alpha2 + beta2 * u
    ydd = [P(lie(Lfh[i], f, xs) + (S1.row(i) * mu)[0]) for i in range(2)]
    ydd_str = str([affine(e, [u1, u2]) for e in ydd])
    eq37_printed = (sp.Matrix([0, c**2 * b * (e1**2 - e2**2) / cph])
                    + sp.Matrix([[1, 0], [tph, 0]]) * u)
    eq37_ok = all_zero([ydd[i] - eq37_printed[i] for i in range(2)], "(37)")
    gm = sp.Matrix(g).T  # 6 x 2
    f2 = sp.Matrix(f) + gm * alpha2
    g2 = gm * beta2
    S_q = sp.Matrix([[cb * cph, cb * cph], [cb * sph, cb * sph], [1, 0], [0, 1]])
    f2_printed = sp.Matrix(list(S_q * eta) + [c * (e1**2 - e2**2) * tph, 0])
    g2_printed = sp.Matrix([[0, 0]] * 4 + [[1 / (cb * cph), 1], [0, -1]])
    eq39_ok = (all_zero(list(f2.applyfunc(P) - f2_printed), "(39) f2")
               and all_zero(list(g2.applyfunc(P) - g2_printed), "(39) g2"))
    print("  y'' under (36) = %s: %s (37); (39) %s"
          % (ydd_str, "AGREES with" if eq37_ok else "DISAGREES with",
             "AGREES" if eq39_ok else "DISAGREES"))
    out.update({"ydd_under_36": ydd_str,
                "eq37_printed": str(list(eq37_printed)), "eq37_agrees": bool(eq37_ok),
                "f2": str([tidy(P(e)) for e in f2]),
                "g2": str([[tidy(P(g2[k, j])) for k in range(6)] for j in range(2)]),
                "f2_printed": str(list(f2_printed)),
                "g2_printed": str([list(g2_printed.col(j)) for j in range(2)]),
                "eq39_agrees": bool(eq39_ok)})

    # 3. y2', y2'', y2''' under (39), u1 time-varying.
    xdot = list(f2 + g2 * u)

    def D(e):
        return (sp.Add(*[sp.diff(e, s) * v for s, v in zip(xs, xdot)])
                + sp.diff(e, u1) * u1dot + sp.diff(e, u2) * u2dot)

    y2 = [h[1]]
    for _ in range(3):
        y2.append(D(y2[-1]))
    y2 = [P(e) for e in y2]
    if u2dot in y2[3].free_symbols and not is_zero(sp.diff(y2[3], u2dot), "u2dot"):
        raise RuntimeError("u2dot appears in y2'''")
    y2 = [e.subs(u2dot, 0) for e in y2]
    printed = [
        cb * (e1 + e2) * sph,
        c**2 * b * (e1**2 - e2**2) / cph + tph * u1,
        (c**3 * b * (e1**2 - e2**2) * (e1 - e2) * sph / cph**2 + c * (e1 - e2) * u1 / cph**2
         + 2 * c**2 * b * e1 / cph * (c * (e1**2 - e2**2) * tph + u1 / (cb * cph))
         + tph * u1dot + 2 * c**2 * b * (e1 + e2) / cph * u2),
    ]
    names = ["y2_dot", "y2_ddot", "y2_dddot"]
    for k, name in enumerate(names):
        ok = is_zero(y2[k + 1] - printed[k], name)
        true = affine(y2[k + 1], [u1, u1dot, u2])
        out[name] = str(true)
        out[name + "_printed"] = str(printed[k])
        out[name + "_agrees"] = bool(ok)
        out[name + "_correct"] = str(true)
        print("  %-8s = %s: %s the paper" % (name, true, "AGREES with" if ok else "DISAGREES with"))

    # Q1..Q4 of (40): coefficients of 1, u1, u1dot, u2 in the true y2'''.
    ins = [u1, u1dot, u2]
    is_affine = all_zero([sp.diff(y2[3], a, bb) for a in ins for bb in ins], "affine")
    if not is_affine:
        raise RuntimeError("y2''' is not affine in (u1, u1dot, u2)")

    def read_Q(e):
        return {"Q1": e.subs({u1: 0, u1dot: 0, u2: 0}), "Q2": sp.diff(e, u1),
                "Q3": sp.diff(e, u1dot), "Q4": sp.diff(e, u2)}
    Q = {k: tidy(v) for k, v in read_Q(y2[3]).items()}
    Qp = {k: tidy(v) for k, v in read_Q(sp.expand(printed[2])).items()}
    Q_ok = {k: bool(is_zero(Q[k] - Qp[k], k)) for k in Q}
    print("  Q (40): %s; read off the printed y2''': %s" % (Q, Q_ok))
    out.update({"y2_dddot_affine_in_u": bool(is_affine),
                "Q": {k: str(v) for k, v in Q.items()},
                "Q_printed": {k: str(v) for k, v in Qp.items()},
                "Q_agrees": Q_ok})

    # 4. The dynamic feedback (42)-(43), xi = u1, with the true Q.
    xi, v1, v2, v1dot, v2dot = sp.symbols("xi v1 v2 v1dot v2dot", real=True)
    Qx = {k: v.subs(PH, phi) for k, v in Q.items()}
    alpha4, beta4 = sp.Integer(0), sp.Matrix([[1, 0]])
    alpha3 = sp.Matrix([xi, -(Qx["Q1"] + Qx["Q2"] * xi) / Qx["Q4"]])
    beta3 = sp.Matrix([[0, 0], [-Qx["Q3"] / Qx["Q4"], 1 / Qx["Q4"]]])
    v = sp.Matrix([v1, v2])
    u_cl = alpha3 + beta3 * v
    xi_dot = alpha4 + (beta4 * v)[0]
    mu_cl = alpha2 + beta2 * u_cl
    zs = xs + [xi]
    zdot = list(sp.Matrix(f) + gm * mu_cl) + [xi_dot]

    def Dcl(e):
        return (sp.Add(*[sp.diff(e, s) * w for s, w in zip(zs, zdot)])
                + sp.diff(e, v1) * v1dot + sp.diff(e, v2) * v2dot)

    y3 = []
    for hi in h:
        e = hi
        for _ in range(3):
            e = Dcl(e)
        y3.append(tidy(P(e)))
    hold = is_zero(y3[0] - v1, "(44)") and is_zero(y3[1] - v2, "(45)")
    print("  closed loop (42)-(43): y''' = %s; (44)-(45) %s" % (y3, "HOLD" if hold else "FAIL"))
    out.update({"closed_loop_y3": str(y3), "eq44_45_hold": bool(hold)})

    # 5. The singular set.
    dens = set()
    for e in list(alpha2) + list(beta2) + [Qx[k] for k in ("Q1", "Q2", "Q3", "Q4")]:
        e = P(e).replace(sp.tan, lambda a: sp.sin(a) / sp.cos(a))
        d = sp.fraction(sp.together(e))[1]
        dens.add(sp.factor(d))
    den_ok = all(sp.Poly(d, sp.cos(PH)).is_monomial and not (d.free_symbols - {PH, b, c})
                 for d in dens)
    q4_num, q4_den = sp.fraction(sp.factor(Q["Q4"]))
    q4_ok = is_zero(q4_num - 2 * c**2 * b * (e1 + e2), "Q4 numerator") and q4_den == cph
    if not (den_ok and q4_ok):
        raise RuntimeError("singular set: denominators %s, Q4 = %s" % (dens, Q["Q4"]))
    out["singular_set"] = (
        "{cos(phi) = 0} U {eta1 + eta2 = 0}, phi = c*(theta1 - theta2): alpha2, beta2 of (36) "
        "and Q1, Q2, Q3 of (40) have powers of cos(phi) as their only denominators, and "
        "Q4 = 2*b*c**2*(eta1 + eta2)/cos(phi) vanishes exactly on eta1 + eta2 = 0, where "
        "Q4^{-1} in (41)-(43) is undefined (there the forward speed cb*(eta1 + eta2) of the "
        "centre point is zero: the robot is at rest or turns on the spot)")
    out["singular_set_checks"] = {
        "denominators": str(sorted(str(d) for d in dens)),
        "denominators_are_powers_of_cos_phi": bool(den_ok),
        "Q4_numerator": str(q4_num), "Q4_denominator": str(q4_den),
        "Q4_zero_iff_eta1_plus_eta2_zero": bool(q4_ok),
    }
    print("  singular set: denominators %s; Q4 = %s" % (sorted(str(d) for d in dens), Q["Q4"]))
    return out, Q


# --------------------------------------------------------------------------
# Part B: the generic dynamic-extension step, exact numeric parameters
# --------------------------------------------------------------------------


def relative_degrees(zs, F, G, y, kmax=6):
    r, L = [], []
    for yi in y:
        e = yi
        for k in range(1, kmax + 1):
            row = [lie(e, Gj, zs) for Gj in G]
            if not all_zero(row, "relative degree"):
                r.append(k)
                L.append(e)
                break
            e = lie(e, F, zs)
        else:
            raise RuntimeError("relative degree > %d" % kmax)
    return r, L


def generic_part(Q, pts):
    xs = sym(STATES)
    x1, x2, th1, th2, e1, e2 = xs
    f, g, h, phi = fields(xs, P_c, P_cb)
    n = len(xs)
    print("Part B: the generic dynamic-extension step, c = %s, cb = %s" % (P_c, P_cb))

    r, Lr = relative_degrees(xs, f, g, h)
    if r != [2, 2]:
        raise RuntimeError("relative degrees of (30) with y = (x1, x2): %s" % r)
    A = sp.Matrix([[simp(lie(Lr[i], gj, xs)) for gj in g] for i in range(2)])
    bv = [simp(lie(Lr[i], f, xs)) for i in range(2)]
    w1, w2 = sp.symbols("w1 w2", real=True)
    # Pivot row I = {1}, pivot column J = {1}, K = {2}.
    mu = [(w1 - bv[0] - A[0, 1] * w2) / A[0, 0], w2]
    mu = [simp(to_phi(e, xs, P_c)).subs(PH, phi) for e in mu]
    closed = [f[k] + g[0][k] * mu[0] + g[1][k] * mu[1] for k in range(n)]
    xi = sp.Symbol("xi", real=True)
    zs = xs + [xi]
    F = [simp(to_phi(e.subs({w1: xi, w2: 0}), xs, P_c)).subs(PH, phi) for e in closed] + [0]
    G1 = [sp.Integer(0)] * n + [sp.Integer(1)]
    G2 = [simp(sp.diff(e, w2)) for e in closed] + [sp.Integer(0)]
    if any(sp.diff(e, w, ww) != 0 for e in closed for w in (w1, w2) for ww in (w1, w2)):
        raise RuntimeError("the closed loop is not affine in w")
    F = [sp.sympify(e) for e in F]
    G = [G1, G2]
    y = list(h)

    r_ext, Lr_ext = relative_degrees(zs, F, G, y)
    A_ext = sp.Matrix([[simp(to_phi(lie(Lr_ext[i], Gj, zs), xs, P_c)) for Gj in G]
                       for i in range(2)])
    b_ext = [simp(to_phi(lie(Lr_ext[i], F, zs), xs, P_c)) for i in range(2)]
    det_ph = simp(A_ext.det())
    det_fac = sp.factor(det_ph)
    A_ext_x = A_ext.applyfunc(lambda e: e.subs(PH, phi))
    b_ext_x = [e.subs(PH, phi) for e in b_ext]
    det_x = det_ph.subs(PH, phi)
    print("  mu = %s; relative degrees of the extension %s" % (mu, r_ext))
    print("  A_ext = %s, b_ext = %s" % (A_ext.tolist(), b_ext))
    print("  det A_ext = %s = %s" % (det_ph, det_fac))

    # The same with c, b symbolic (cb = c b), for the det formula.
    cS, bS = sp.symbols("c b", positive=True)
    fS, gS, hS, _ = fields(xs, cS, cS * bS)
    _, LrS = relative_degrees(xs, fS, gS, hS)
    AS = sp.Matrix([[lie(LrS[i], gj, xs) for gj in gS] for i in range(2)])
    bS_v = [lie(LrS[i], fS, xs) for i in range(2)]
    muS = [(w1 - bS_v[0] - AS[0, 1] * w2) / AS[0, 0], w2]
    closedS = [fS[k] + gS[0][k] * muS[0] + gS[1][k] * muS[1] for k in range(n)]
    FS = [e.subs({w1: xi, w2: 0}) for e in closedS] + [0]
    G2S = [sp.diff(e, w2) for e in closedS] + [0]
    rS, LrSe = relative_degrees(zs, FS, [G1, G2S], hS)
    AS_ext = sp.Matrix([[simp(to_phi(lie(LrSe[i], Gj, zs), xs, cS)) for Gj in (G1, G2S)]
                        for i in range(2)])
    detS = sp.factor(simp(AS_ext.det()))
    if rS != r_ext or not is_zero(detS.subs({cS: P_c, bS: P_b}) - det_ph, "det with params"):
        raise RuntimeError("symbolic-parameter extension disagrees")
    print("  with c, b symbolic: det A_ext = %s" % detS)

    # Correspondence with the paper's (36), (40) and (42)-(43).
    u1, u2 = sp.symbols("u1 u2", real=True)
    alpha2 = [P_c * (e1**2 - e2**2) * sp.tan(phi), 0]
    mu_paper = [alpha2[0] + u1 / (P_cb * sp.cos(phi)) + u2, -u2]
    mu_ok = all_zero([to_phi(mu[k].subs({w1: u1, w2: -u2}) - mu_paper[k], xs, P_c)
                      for k in range(2)], "mu correspondence")
    Qn = {k: v.subs({cS: P_c, bS: P_b}) for k, v in Q.items()}  # in the symbol phi
    A_ok = all_zero(list(A_ext - sp.Matrix([[1, 0], [Qn["Q3"], -Qn["Q4"]]])), "A_ext vs Q")
    b_ok = all_zero([b_ext[0], b_ext[1] - (Qn["Q1"] + Qn["Q2"] * xi)], "b_ext vs Q")
    # Decoupling the extension, v = A_ext^{-1}(vr - b_ext), against (43): v2 = w2 = -u2.
    vr1, vr2 = sp.symbols("vr1 vr2", real=True)
    v_gen = A_ext.LUsolve(sp.Matrix([vr1, vr2]) - sp.Matrix(b_ext))
    u2_paper = (vr2 - Qn["Q1"] - Qn["Q2"] * xi - Qn["Q3"] * vr1) / Qn["Q4"]
    fb_ok = all_zero([v_gen[0] - vr1, v_gen[1] + u2_paper], "feedback correspondence")
    corr = {"mu_generic_equals_36_with_u1_w1_u2_minus_w2": bool(mu_ok),
            "A_ext_equals_1_0_Q3_minus_Q4": bool(A_ok),
            "b_ext_equals_0_Q1_plus_Q2_xi": bool(b_ok),
            "decoupling_of_extension_equals_42_43": bool(fb_ok)}
    print("  correspondence with the paper: %s" % corr)
    if not all(corr.values()):
        raise RuntimeError("correspondence with the paper fails")

    zpts = [list(pt) + [x] for pt, x in zip(pts, XIS)]
    out = {
        "note": "generic step: r = (2, 2), pivot row I = {1} (y1), pivot column J = {1} "
                "(mu1), K = {2}; mu1 = (w1 - b1 - A12 w2)/A11, mu2 = w2; integrator on w1: "
                "z = (x, xi), xi = w1, xi' = v1, w2 = v2; F = (f + g mu|_{w1=xi, w2=0}, 0), "
                "G1 = e7, G2 = (g dmu/dw2, 0); y = (x1, x2); c = 1/10, cb = 3/40",
        "states": STATES + ["xi"],
        "params_exact": {"b": str(P_b), "r": str(P_r), "c": str(P_c), "cb": str(P_cb)},
        "points": [[float(v) for v in pt] for pt in zpts],
        "mu_symbolic": str(mu),
        "F_symbolic": str(F), "G1_symbolic": str(G1), "G2_symbolic": str(G2),
        "F": [evaluate(F, zs, pt) for pt in zpts],
        "G1": [evaluate(G1, zs, pt) for pt in zpts],
        "G2": [evaluate(G2, zs, pt) for pt in zpts],
        "relative_degrees": list(r_ext),
        "A_ext": [evaluate(A_ext_x.tolist(), zs, pt) for pt in zpts],
        "b_ext": [evaluate(b_ext_x, zs, pt) for pt in zpts],
        "det_A_ext": [evaluate(det_x, zs, pt) for pt in zpts],
        "A_ext_symbolic": str(A_ext_x.tolist()),
        "b_ext_symbolic": str(b_ext_x),
        "det_A_ext_symbolic": str(det_x),
        "det_A_ext_factored": str(det_fac.subs(PH, phi)),
        "det_A_ext_symbolic_params": str(detS),
        "singular_note": "det A_ext = -2 c^2 b (eta1 + eta2)/cos(phi) vanishes exactly on "
                         "eta1 + eta2 = 0; the step itself needs A11 = cb cos(phi) != 0, and "
                         "F has 1/cos(phi), so the extension is undefined on cos(phi) = 0",
        "correspondence_to_paper": (
            "w1 = u1 and w2 = -u2: the generic mu equals (36) under this substitution; "
            "xi = u1 = w1 is the paper's xi of (42); G2 = -(g2 column 2 of (39)); "
            "A_ext = [[1, 0], [Q3, -Q4]] and b_ext = (0, Q1 + Q2 xi) with Q1..Q4 of (40) "
            "(the true ones, Q3 = tan(phi), Q4 = 2 c^2 b (eta1 + eta2)/cos(phi)), so "
            "det A_ext = -Q4; the extension's decoupling feedback v = A_ext^{-1}(v_ref - b_ext) "
            "gives v1 = v_ref1 and v2 = -u2 with u2 of (43) at v = v_ref"),
        "correspondence_checks": corr,
    }
    out["fd_check_max_rel_error"] = fd_check(zs, F, G2, A_ext_x.tolist(), b_ext_x, det_x, zpts)
    return out


# --------------------------------------------------------------------------
# Finite differences in plain mpmath (independent of SymPy)
# --------------------------------------------------------------------------

FD_DPS = 200
FD_TOL = mpmath.mpf(10) ** -30


def fd_check(zs, F, G2, A_ext, b_ext, det, zpts):
    mp = mpmath
    with mp.workdps(FD_DPS):
        t = mp.mpf(10) ** -20
        c = mp.mpf(1) / 10
        cb = mp.mpf(3) / 40

        def lie_fd(phi_fn, field):
            def d(x):
                v = field(x)
                xp = [a + t * bb for a, bb in zip(x, v)]
                xm = [a - t * bb for a, bb in zip(x, v)]
                return [(a - bb) / (2 * t) for a, bb in zip(phi_fn(xp), phi_fn(xm))]
            return d

        # The plain system (30) on x (first six coordinates of whatever is passed).
        def f(x):
            ph = c * (x[2] - x[3])
            return [cb * mp.cos(ph) * (x[4] + x[5]), cb * mp.sin(ph) * (x[4] + x[5]),
                    x[4], x[5], 0, 0]
        g = [lambda x: [0, 0, 0, 0, 1, 0], lambda x: [0, 0, 0, 0, 0, 1]]

        def h(x):
            return [x[0], x[1]]

        Lf_h = lie_fd(h, f)
        Lf2_h = lie_fd(Lf_h, f)
        LgLf_h = [lie_fd(Lf_h, gj) for gj in g]

        def mu(x, w1, w2):
            A11, A12 = LgLf_h[0](x)[0], LgLf_h[1](x)[0]
            b1 = Lf2_h(x)[0]
            return [(w1 - b1 - A12 * w2) / A11, w2], A11, A12

        def Fz(z):
            x = z[:6]
            m, _, _ = mu(x, z[6], 0)
            fx = f(x)
            return [fx[k] + (m[0] if k == 4 else 0) + (m[1] if k == 5 else 0)
                    for k in range(6)] + [0]

        def G1z(z):
            return [0] * 6 + [1]

        def G2z(z):
            _, A11, A12 = mu(z[:6], 0, 0)
            return [0, 0, 0, 0, -A12 / A11, 1, 0]

        def y(z):
            return [z[0], z[1]]

        L = [y]
        for _ in range(3):
            L.append(lie_fd(L[-1], Fz))
        worst_rel, worst_zero = mp.mpf(0), mp.mpf(0)
        for pi, pt in enumerate(zpts):
            z0 = [mp.mpf(v.p) / v.q for v in pt]
            env = mp_point(zs, pt)
            ref = {"F": [_mp_eval(sp.sympify(e), env, {}) for e in F],
                   "G2": [_mp_eval(sp.sympify(e), env, {}) for e in G2],
                   "A_ext": [_mp_eval(A_ext[i][j], env, {}) for i in range(2) for j in range(2)],
                   "b_ext": [_mp_eval(e, env, {}) for e in b_ext]}
            ref["det"] = [_mp_eval(det, env, {})]
            A_fd = [lie_fd(L[2], G)(z0) for G in (G1z, G2z)]  # A_fd[j][i]
            A_fd = [A_fd[j][i] for i in range(2) for j in range(2)]
            fdv = {"F": Fz(z0), "G2": G2z(z0), "A_ext": A_fd, "b_ext": L[3](z0),
                   "det": [A_fd[0] * A_fd[3] - A_fd[1] * A_fd[2]]}
            for key in ("F", "G2", "A_ext", "b_ext", "det"):
                scale = max(abs(v) for v in ref[key])
                err = max(abs(a - bb) for a, bb in zip(fdv[key], ref[key])) / scale
                worst_rel = max(worst_rel, err)
                if err > FD_TOL:
                    raise RuntimeError("finite differences: %s at point %d: %s"
                                       % (key, pi, mp.nstr(err, 3)))
            # Relative degree 3: L_Gj L_F^k y_i = 0 for k = 0, 1.
            for k in (0, 1):
                for G in (G1z, G2z):
                    worst_zero = max(worst_zero, max(abs(v) for v in lie_fd(L[k], G)(z0)))
            if worst_zero > FD_TOL:
                raise RuntimeError("finite differences: L_G L_F^k y != 0 at point %d" % pi)
        print("  finite differences (plain mpmath, %d digits, t = 1e-20): F, G2, A_ext, b_ext, "
              "det at the 3 points, max rel. error %s; L_G L_F^k y (k = 0, 1) max |.| %s  ok"
              % (FD_DPS, mp.nstr(worst_rel, 3), mp.nstr(worst_zero, 3)))
        return "%s (relative, F, G2, A_ext, b_ext, det at the 3 points; tolerance 1e-30)" \
            % mp.nstr(worst_rel, 2)


def main():
    t0 = time.time()
    pts = robot_points()
    paper, Q = paper_part()
    generic = generic_part(Q, pts)
    doc = {
        "generator": "tests/reference/derive_extension.py (SymPy %s, 60/100-digit evaluation)"
                     % sp.__version__,
        "conventions": CONVENTIONS,
        "params": {"b": float(P_b), "r": float(P_r), "c": float(P_c), "cb": float(P_cb)},
        "params_exact": {"b": str(P_b), "r": str(P_r), "c": str(P_c), "cb": str(P_cb)},
        "paper": paper,
        "generic": generic,
    }
    text = json.dumps(doc, indent=1) + "\n"
    with open(OUT, "w") as fh:
        fh.write(text)
    print("wrote %s (sha256 %s) in %.1f s"
          % (os.path.relpath(OUT), hashlib.sha256(text.encode()).hexdigest()[:16],
             time.time() - t0))


if __name__ == "__main__":
    main()
