#!/usr/bin/env python3
"""Independent SymPy reference values for lieflow's analyses and catalogue systems.

Regenerate (from the repository root):

    python3 tests/reference/derive_analysis.py

which (re)writes ``tests/reference/analysis.json``.  The script is deterministic
(two runs give byte-identical output) and takes well under a minute.

It reuses the evaluation machinery and the operators of ``derive_core.py``
(same directory) and follows its conventions exactly:

* Lie derivative:   L_f h = (dh/dx) f,  L_f^0 h = h,  L_f^k h = L_f(L_f^{k-1} h).
* Mixed derivative: L_{g_j} L_f^k h_i = (d(L_f^k h_i)/dx) g_j.
* Lie bracket:      [X, Y] = (dY/dx) X - (dX/dx) Y,
                    ad_f^0 g = g,  ad_f^k g = [f, ad_f^{k-1} g].
* Decoupling matrix for relative degrees r: A[i][j] = L_{g_j} L_f^{r_i - 1} h_i,
  b[i] = L_f^{r_i} h_i, det A = A00 A11 - A01 A10 (simplified symbolically
  before it is evaluated, so structural zeros are exact).
* All arrays are 0-based; states are column vectors.

Exactness
---------
* Parameters are exact rationals, substituted before differentiating.  The
  robot: b=3/4, d=3/10, r=3/20, m_c=30, m_w=1, I_c=125/8, I_w=1/200,
  I_m=1/400, L=1/2 (c = r/(2b) = 1/10, cb = r/2 = 3/40).  Ball and beam,
  flexible joint: the parameters of core.json.
* Robot points: the three points of core.json (systems.robot_kin_look.points),
  taken as the exact binary values of the doubles.  Other points are exact
  decimals (the JSON stores the nearest double; see README.md).
* Numbers: every expression is evaluated with mpmath at 60 and at 100 digits;
  the two must agree to 45 significant digits; the result is rounded to the
  nearest double.  Exact zeros are 0.0; a nonzero value below 1e-40 aborts.
* The paper's symbolic claims are checked with the parameters kept symbolic
  (c, b, L > 0 and cb = c b), so an agreement is not a numerical coincidence.

Checks the script performs (it aborts if one fails, and prints each)
--------------------------------------------------------------------
* robot_dyn: the literal matrix formulas (SymPy, unsimplified) and their
  simplified form agree at every point to 1e-45; M and V agree with a
  Lagrangian derived from first principles (positions of the mass centre and of
  the wheels); the closed form of shared/bench/WORKLOADS.md section 4 holds.
* Finite differences, independent of SymPy: the robot_dyn look-ahead decoupling
  matrix is recomputed from a plain-mpmath implementation of the literal matrix
  formulas by nested central differences L_v phi(x) ~ (phi(x + t v) - phi(x -
  t v)) / (2t) at 150 digits; so is the ball-and-beam L_g L_f^2 h and L_g L_f^3 h.
  They must agree with the symbolic values to 1e-30.
* If shared/bench/expected_values.json is present (../shared/bench from the
  repository root), its W3/dyn decoupling matrices are compared (printed only;
  the output does not depend on it).

JSON layout
-----------
``systems.<name>`` (unicycle, brockett, pvtol_eps_0, pvtol_eps_0.1,
non_minimum_phase, linear_controllable_chain, linear_uncontrollable,
robot_dyn_look, robot_dyn_center) has the layout of core.json:

    states, n, m, p, params, max_lie_order, max_mixed_order, max_ad_order,
    points[pt][comp], f[pt][comp], g[pt][j][comp], h[pt][i],
    lie[pt][k][i]      = L_f^k h_i             k = 0..max_lie_order
    mixed[pt][k][i][j] = L_{g_j} L_f^k h_i     k = 0..max_mixed_order
    ad[pt][k][j][comp] = (ad_f^k g_j)_comp     k = 0..max_ad_order

and, where it applies,

    decoupling: {relative_degrees, A[pt][i][j], b[pt][i], det[pt],
                 A_symbolic, det_symbolic}
    bracket_g1_g2: {symbolic, values[pt][comp]}      (unicycle, brockett)
    zero_dynamics: {...}                              (pvtol eps != 0, nmp)
    controllability_rank                              (linear_*)

``robot_kin`` (system (30)): points, and for ``center`` and ``look``:
    decoupling {relative_degrees, A[pt][i][j], b[pt][i], det[pt], det_symbolic,
    det_symbolic_params, A_symbolic}, paper_claim (string), paper_agrees (bool);
``robot_kin.internal_motion_backward`` (section 4.4, (z2, z4) = (-eps, 0)):
    wheel_rate_at_psi_0, zeta_dot, paper_zeta_dot, paper_zeta_dot_agrees,
    correct_zeta_dot, V_dot, paper_V_dot_agrees (strings/bools, symbolic params);
``robot_kin.normal_form`` (look-ahead output, paper (50)-(52)):
    T_symbolic[6], T[pt][6], dT[pt][6][6] (row = component of T), det_dT[pt],
    det_dT_symbolic, Phi_inv[pt][2][2], Phi_inv_symbolic, w[pt][2] = w(T(x))
    (equals (eta1, eta2)), eta_check (bool: Phi^{-1}(z2, z4) = (eta1, eta2)
    symbolically), paper_w_agrees (bool), paper_w_matrix, correct_w_matrix
    (strings, parameters symbolic).

``robot_dyn_structure``: SMS, SMS_inv, rhs (= S^T M Sdot eta + S^T V) and
eta_dot as strings, and the booleans of the checks above.

``ball_beam``: LgLfk_h_symbolic[k] (k = 0..3), LgLf2h[pt], LgLf3h[pt],
claim_LgLf3h_is_minus_2Bx1x4 (bool), relative_degree_note.

``flexible_joint``: ad_symbolic[k] (k = 0..3), dims_D[pt][j-1] = dim D_j
(j = 1..4, exact rank at the exact point), LgLfk_h_symbolic[k], LgLf3h[pt].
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
from derive_core import _mp_eval, bracket, grad, lie, to_float  # noqa: E402

OUT = os.path.join(HERE, "analysis.json")
CORE = os.path.join(HERE, "core.json")
BENCH = os.path.join(HERE, "..", "..", "..", "shared", "bench", "expected_values.json")

CONVENTIONS = (
    "L_f h = (dh/dx) f, L_f^0 h = h, L_f^k h = L_f(L_f^{k-1} h); "
    "mixed[k][i][j] = L_{g_j} L_f^k h_i; [X,Y] = (dY/dx) X - (dX/dx) Y, "
    "ad_f^0 g = g, ad_f^k g = [f, ad_f^{k-1} g]; decoupling A[i][j] = "
    "L_{g_j} L_f^{r_i-1} h_i, b[i] = L_f^{r_i} h_i; 0-based arrays, column-vector "
    "states; g[pt][j][comp], lie[pt][k][i], mixed[pt][k][i][j], ad[pt][k][j][comp]"
)

# Exact robot parameters (shared/bench/WORKLOADS.md section 2).
RB = dict(b=R(3, 4), d=R(3, 10), r=R(3, 20), m_c=R(30), m_w=R(1), I_c=R(125, 8),
          I_w=R(1, 200), I_m=R(1, 400), L=R(1, 2))
RB_c = RB["r"] / (2 * RB["b"])
RB_cb = RB["r"] / 2
ROBOT_STATES = ["x1", "x2", "theta1", "theta2", "eta1", "eta2"]


def sym(names):
    return list(sp.symbols(" ".join(names), real=True))


# --------------------------------------------------------------------------
# Evaluation helpers
# --------------------------------------------------------------------------


def mp_point(xs, pt):
    return {s: mpmath.mpf(v.p) / v.q for s, v in zip(xs, pt)}


def evaluate(tree, xs, pt):
    """A nested list of SymPy expressions at the exact point, as doubles (60/100 digits)."""
    def at(dps):
        with mpmath.workdps(dps):
            env, memo = mp_point(xs, pt), {}

            def walk(t):
                if isinstance(t, (list, tuple)):
                    return [walk(a) for a in t]
                return _mp_eval(sp.sympify(t), env, memo)
            return walk(tree)
    return to_float(at(60), at(100), "evaluate")


def mat_list(M):
    return [[M[i, j] for j in range(M.cols)] for i in range(M.rows)]


def tables(names, xs, params, f, g, h, pts, max_lie, max_mixed, max_ad):
    """The core.json tables (f, g, h, lie, mixed, ad) of one system at its points."""
    f = [sp.sympify(e) for e in f]
    g = [[sp.sympify(e) for e in gj] for gj in g]
    h = [sp.sympify(e) for e in h]
    n, m, p = len(xs), len(g), len(h)
    assert len(f) == n and all(len(gj) == n for gj in g)
    top = max(max_lie - 1, max_mixed)
    Lk = [list(h)]
    for _ in range(top):
        Lk.append([lie(e, f, xs) for e in Lk[-1]])
    G = [[grad(e, xs) for e in Lk[k]] for k in range(top + 1)]
    AD = [list(g)]
    for _ in range(max_ad):
        AD.append([bracket(f, a, xs) for a in AD[-1]])

    def numbers(pt, dps):
        with mpmath.workdps(dps):
            env, memo = mp_point(xs, pt), {}

            def ev(e):
                return _mp_eval(e, env, memo)
            fv = [ev(e) for e in f]
            gv = [[ev(e) for e in gj] for gj in g]
            hv = [ev(e) for e in h]
            Gv = [[[ev(e) for e in G[k][i]] for i in range(p)] for k in range(top + 1)]

            def dot(a, b):
                return mpmath.fsum(ai * bi for ai, bi in zip(a, b))
            lie_v = [hv] + [[dot(Gv[k - 1][i], fv) for i in range(p)]
                            for k in range(1, max_lie + 1)]
            mixed_v = [[[dot(Gv[k][i], gv[j]) for j in range(m)] for i in range(p)]
                       for k in range(max_mixed + 1)]
            ad_v = [[[ev(e) for e in AD[k][j]] for j in range(m)] for k in range(max_ad + 1)]
            return {"f": fv, "g": gv, "h": hv, "lie": lie_v, "mixed": mixed_v, "ad": ad_v}

    out = {
        "states": names, "n": n, "m": m, "p": p,
        "params": {k: float(v) for k, v in params.items()},
        "max_lie_order": max_lie, "max_mixed_order": max_mixed, "max_ad_order": max_ad,
        "points": [[float(v) for v in pt] for pt in pts],
        "f": [], "g": [], "h": [], "lie": [], "mixed": [], "ad": [],
    }
    for pt in pts:
        lo, hi = numbers(pt, 60), numbers(pt, 100)
        for key in ("f", "g", "h", "lie", "mixed", "ad"):
            out[key].append(to_float(lo[key], hi[key], key))
    return out, Lk, AD


def decoupling(xs, f, g, h, r, pts):
    """Decoupling matrix, b and det for relative degrees r (symbolic, then at the points)."""
    p, m = len(h), len(g)
    rows, bvec = [], []
    for i in range(p):
        e = h[i]
        for _ in range(r[i] - 1):
            e = lie(e, f, xs)
        rows.append([sp.simplify(lie(e, gj, xs)) for gj in g])
        bvec.append(sp.simplify(lie(e, f, xs)))
    A = sp.Matrix(rows)
    det = sp.simplify(A.det()) if p == m else None
    out = {
        "relative_degrees": list(r),
        "A_symbolic": str(rows),
        "A": [evaluate(rows, xs, pt) for pt in pts],
        "b": [evaluate(bvec, xs, pt) for pt in pts],
    }
    if det is not None:
        out["det_symbolic"] = str(det)
        out["det"] = [evaluate(det, xs, pt) for pt in pts]
    return out, A, bvec, det


def decimals(rows):
    return [[R(v) for v in row] for row in rows]


# --------------------------------------------------------------------------
# Finite differences in plain mpmath (independent of SymPy)
# --------------------------------------------------------------------------

FD_DPS = 150
FD_STEP = mpmath.mpf(10) ** -20


def fd_lie(phi, field):
    """x -> (phi(x + t v(x)) - phi(x - t v(x))) / (2t), v = field(x): L_v phi to O(t^2)."""
    def d(x):
        v = field(x)
        xp = [a + FD_STEP * b for a, b in zip(x, v)]
        xm = [a - FD_STEP * b for a, b in zip(x, v)]
        return [(a - b) / (2 * FD_STEP) for a, b in zip(phi(xp), phi(xm))]
    return d


def fd_check(what, fd_value, reference, tol=mpmath.mpf(10) ** -30):
    scale = max(abs(v) for v in reference) or 1
    err = max(abs(mpmath.mpf(a) - b) for a, b in zip(fd_value, reference)) / scale
    ok = err < tol
    print("  finite differences, %-44s rel. error %s  %s"
          % (what, mpmath.nstr(err, 3), "ok" if ok else "FAILED"))
    if not ok:
        raise RuntimeError("finite-difference check failed: " + what)


# --------------------------------------------------------------------------
# The robot: reduced system (30), symbolic claims and normal form (50)-(52)
# --------------------------------------------------------------------------


def robot_points():
    with open(CORE) as fh:
        core = json.load(fh)
    return [[R(v) for v in p] for p in core["systems"]["robot_kin_look"]["points"]]


def robot_kin_fields(xs, c, cb, L):
    x1, x2, th1, th2, e1, e2 = xs
    phi = c * (th1 - th2)
    f = [cb * sp.cos(phi) * (e1 + e2), cb * sp.sin(phi) * (e1 + e2), e1, e2, 0, 0]
    g = [[0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]]
    h_center = [x1, x2]
    h_look = [x1 + L * sp.cos(phi), x2 + L * sp.sin(phi)]
    return [sp.sympify(e) for e in f], [[sp.sympify(e) for e in gj] for gj in g], \
        h_center, h_look, phi


def robot_kin(pts):
    xs = sym(ROBOT_STATES)
    x1, x2, th1, th2, e1, e2 = xs

    # Symbolic parameters for the paper's claims: c, b, L > 0 and cb = c b (= r/2).
    cs, bs, Ls = sp.symbols("c b L", positive=True)
    fS, gS, hcS, hlS, phiS = robot_kin_fields(xs, cs, cs * bs, Ls)
    # Exact numbers.
    f, g, hc, hl, phi = robot_kin_fields(xs, RB_c, RB_cb, RB["L"])

    out = {"states": ROBOT_STATES,
           "params": {"c": float(RB_c), "cb": float(RB_cb), "b": float(RB["b"]),
                      "L": float(RB["L"])},
           "points": [[float(v) for v in pt] for pt in pts]}
    for name, h, hS, claim in (("center", hc, hcS, 0), ("look", hl, hlS, -2 * cs**2 * bs * Ls)):
        dec, _, _, _ = decoupling(xs, f, g, h, (2, 2), pts)
        _, AS, _, detS = decoupling(xs, fS, gS, hS, (2, 2), pts[:0])
        agrees = sp.simplify(detS - claim) == 0
        dec["det_symbolic_params"] = str(detS)
        out[name] = {"decoupling": dec, "paper_claim": "det A = %s" % claim,
                     "paper_agrees": bool(agrees)}
        print("robot_kin %-6s: det A = %s (symbolic params: %s); paper claims %s: %s"
              % (name, dec["det_symbolic"], detS, claim, "AGREES" if agrees else "DISAGREES"))
        if not agrees:
            raise RuntimeError("robot_kin %s: paper claim on det A fails" % name)

    # Normal form of the look-ahead output, (50).
    # Phi depends on theta only through phi: simplify with phi as a symbol, then put it back.
    ph = sp.Symbol("phi", real=True)

    def normal_form(f, g, h, phi):
        Lf = [lie(e, f, xs) for e in h]
        T = [h[0], Lf[0], h[1], Lf[1], th1, th2]
        dT = sp.Matrix([[sp.diff(Ti, x) for x in xs] for Ti in T])
        Phi = sp.Matrix([[sp.simplify(lie(Lf[i], gj, xs).subs(phi, ph)) for gj in g]
                         for i in range(2)])
        det = sp.simplify(Phi.det())
        Phi_inv_ph = (Phi.adjugate() / det).applyfunc(sp.simplify)
        # Phi^{-1}(z2, z4) with z2 = L_f h1, z4 = L_f h2 must give back (eta1, eta2).
        back = Phi_inv_ph * sp.Matrix([e.subs(phi, ph) for e in Lf]) - sp.Matrix([e1, e2])
        ok = all(sp.trigsimp(sp.expand(e)) == 0 for e in back)
        return Lf, T, dT, Phi_inv_ph, Phi_inv_ph.subs(ph, phi), ok

    _, _, dTS, Phi_invS_ph, Phi_invS, okS = normal_form(fS, gS, hlS, phiS)
    _, T, dT, _, Phi_inv, ok = normal_form(f, g, hl, phi)
    det_dT = sp.simplify(dT.det())
    det_dTS = sp.simplify(dTS.det())
    eta_check = okS and ok
    print("robot_kin normal form: det dT/dx = %s (symbolic params: %s)" % (det_dT, det_dTS))
    print("robot_kin normal form: Phi^-1 (z2, z4) == (eta1, eta2) symbolically: %s" % eta_check)
    if not eta_check:
        raise RuntimeError("Phi^-1 (z2, z4) != eta")

    # The internal dynamics (52): w(z) = Phi^{-1}(c (z5 - z6)) (z2, z4), evaluated at z = T(x).
    z = sp.symbols("z1:7", real=True)
    w_z = Phi_inv.subs({th1: z[4], th2: z[5]}, simultaneous=True) * sp.Matrix([z[1], z[3]])
    w_at_T = [e.subs(dict(zip(z, T)), simultaneous=True) for e in w_z]
    w_back = [sp.simplify(a - b) for a, b in zip(w_at_T, (e1, e2))]
    if any(e != 0 for e in w_back):
        raise RuntimeError("w(T(x)) != eta")

    # The paper's printed w(z) matrix (section 4.4), cb read as the product c b.
    cbS = cs * bs
    sphi, cphi = sp.sin(ph), sp.cos(ph)
    paper = -1 / (2 * cs**2 * bs * Ls) * sp.Matrix([
        [cbS * sphi - cs * Ls * cphi, -cbS * cphi - cs * Ls * sphi],
        [-cbS * sphi - cs * Ls * cphi, cbS * cphi - cs * Ls * sphi]])
    diff = (paper - Phi_invS_ph).applyfunc(sp.simplify)
    paper_agrees = all(e == 0 for e in diff)
    print("robot_kin normal form: the paper's w(z) matrix %s Phi^-1"
          % ("AGREES with" if paper_agrees else "DISAGREES with"))

    # Section 4.4, backward motion: (z2, z4) = (-eps, 0). At phi = 0 both wheels turn at
    # -eps/r, so z5* = z6* = -(1/r) int eps dt; zeta = (z5 - z5*, z6 - z6*), psi = c(zeta1 -
    # zeta2). The paper prints zeta' = eps/(2c^2bL) (... + 1/r) and V' = (eps/L) sin^2 psi.
    eps, psi = sp.symbols("epsilon psi", positive=True)
    w_back = (Phi_invS_ph * sp.Matrix([-eps, 0])).subs(ph, psi)
    wheel_rate = sp.simplify(w_back.subs(psi, 0))
    zeta_dot = w_back - wheel_rate
    k0 = eps / (2 * cs**2 * bs * Ls)
    paper_zeta = k0 * sp.Matrix([
        cs * bs * sp.sin(psi) - cs * Ls * sp.cos(psi) + 1 / (2 * cs * bs),
        -cs * bs * sp.sin(psi) - cs * Ls * sp.cos(psi) + 1 / (2 * cs * bs)])
    correct_zeta = k0 * sp.Matrix([
        cs * bs * sp.sin(psi) - cs * Ls * sp.cos(psi) + cs * Ls,
        -cs * bs * sp.sin(psi) - cs * Ls * sp.cos(psi) + cs * Ls])
    zeta_ok = all(sp.simplify(a - b) == 0 for a, b in zip(zeta_dot, correct_zeta))
    paper_zeta_ok = all(sp.simplify(a - b) == 0 for a, b in zip(zeta_dot, paper_zeta))
    v_dot = sp.simplify(cs * sp.sin(psi) * (zeta_dot[0] - zeta_dot[1]))
    v_dot_ok = sp.simplify(v_dot - eps / Ls * sp.sin(psi)**2) == 0
    print("robot_kin internal motion (backward): wheel rate %s (paper: -1/r = %s); zeta' = %s; "
          "paper's zeta' %s; V' = %s (paper: eps/L sin^2: %s)"
          % (wheel_rate.T, -1 / (2 * cs * bs), list(zeta_dot),
             "AGREES" if paper_zeta_ok else "DISAGREES", v_dot, v_dot_ok))
    if not (zeta_ok and v_dot_ok):
        raise RuntimeError("internal motion check failed")

    out["internal_motion_backward"] = {
        "note": "section 4.4 with (z2, z4) = (-epsilon, 0); psi = c (zeta1 - zeta2); r = 2 c b; "
                "c, b, L, epsilon symbolic",
        "wheel_rate_at_psi_0": str(list(wheel_rate)),
        "zeta_dot": str(list(zeta_dot)),
        "paper_zeta_dot": str(list(paper_zeta)),
        "paper_zeta_dot_agrees": bool(paper_zeta_ok),
        "correct_zeta_dot": str(list(correct_zeta)),
        "V_dot": str(v_dot),
        "paper_V_dot_agrees": bool(v_dot_ok),
        "paper_solution_note": "the paper's z5* = z6* = -t/r + c1 holds for epsilon = 1; in "
                               "general z5* = z6* = -(1/r) int epsilon dt + c1, and the "
                               "constant inside eps/(2c^2bL)[...] of zeta' is c L, not 1/r "
                               "(equivalently + eps/r outside the bracket)",
    }

    out["normal_form"] = {
        "note": "look-ahead output; z = T(x) = (h1, L_f h1, h2, L_f h2, theta1, theta2); "
                "w(z) = Phi^{-1}(phi) (z2, z4) with phi = c (z5 - z6); symbolic entries "
                "with numeric parameters unless named *_params (c, b, L symbolic, cb = c b)",
        "T_symbolic": [str(e) for e in T],
        "T": [evaluate(T, xs, pt) for pt in pts],
        "dT": [evaluate(mat_list(dT), xs, pt) for pt in pts],
        "det_dT_symbolic": str(det_dT),
        "det_dT_symbolic_params": str(det_dTS),
        "det_dT": [evaluate(det_dT, xs, pt) for pt in pts],
        "Phi_inv_symbolic": str(mat_list(Phi_inv)),
        "Phi_inv_symbolic_params": str(mat_list(Phi_invS)),
        "Phi_inv": [evaluate(mat_list(Phi_inv), xs, pt) for pt in pts],
        "w": [evaluate(w_at_T, xs, pt) for pt in pts],
        "eta_check": bool(eta_check),
        "paper_w_agrees": bool(paper_agrees),
        "paper_w_matrix": str(mat_list(paper)),
        "correct_w_matrix": str(mat_list(Phi_invS_ph)),
        "w_matrix_note": "matrices in phi = c (z5 - z6); paper_w_matrix transcribes the "
                         "printed w(z) of section 4.4 with cb read as the product c b",
    }
    return out


# --------------------------------------------------------------------------
# The robot: full dynamics (28), M with the c factor (WORKLOADS.md section 4)
# --------------------------------------------------------------------------


def robot_dyn_literal(xs, P, phi_dot_of=None):
    """S, M, Sdot, V of WORKLOADS.md section 4 as SymPy matrices (not simplified)."""
    x1, x2, th1, th2, e1, e2 = xs
    c, cb = P["r"] / (2 * P["b"]), P["r"] / 2
    m = P["m_c"] + 2 * P["m_w"]
    inertia = P["I_c"] + 2 * P["m_w"] * P["b"]**2 + 2 * P["I_m"]
    ic2 = inertia * c**2
    a = P["m_c"] * P["d"] * c
    phi = c * (th1 - th2)
    cp, s_p = sp.cos(phi), sp.sin(phi)
    phid = c * (e1 - e2) if phi_dot_of is None else phi_dot_of
    S = sp.Matrix([[cb * cp, cb * cp], [cb * s_p, cb * s_p], [1, 0], [0, 1]])
    M = sp.Matrix([[m, 0, -a * s_p, a * s_p],
                   [0, m, a * cp, -a * cp],
                   [-a * s_p, a * cp, ic2 + P["I_w"], -ic2],
                   [a * s_p, -a * cp, -ic2, ic2 + P["I_w"]]])
    Sdot = sp.Matrix([[-cb * s_p * phid, -cb * s_p * phid],
                      [cb * cp * phid, cb * cp * phid], [0, 0], [0, 0]])
    V = sp.Matrix([-P["m_c"] * P["d"] * phid**2 * cp, -P["m_c"] * P["d"] * phid**2 * s_p, 0, 0])
    return S, M, Sdot, V, phi


def robot_dyn_mp(x, P):
    """f, g and h_look of the literal formulas in plain mpmath (for finite differences)."""
    mp = mpmath
    x1, x2, th1, th2, e1, e2 = x
    q = {k: mp.mpf(v.p) / v.q for k, v in P.items()}
    c, cb = q["r"] / (2 * q["b"]), q["r"] / 2
    m = q["m_c"] + 2 * q["m_w"]
    ic2 = (q["I_c"] + 2 * q["m_w"] * q["b"]**2 + 2 * q["I_m"]) * c**2
    a = q["m_c"] * q["d"] * c
    phi = c * (th1 - th2)
    cp, s_p = mp.cos(phi), mp.sin(phi)
    phid = c * (e1 - e2)
    S = mp.matrix([[cb * cp, cb * cp], [cb * s_p, cb * s_p], [1, 0], [0, 1]])
    M = mp.matrix([[m, 0, -a * s_p, a * s_p], [0, m, a * cp, -a * cp],
                   [-a * s_p, a * cp, ic2 + q["I_w"], -ic2],
                   [a * s_p, -a * cp, -ic2, ic2 + q["I_w"]]])
    Sdot = mp.matrix([[-cb * s_p * phid, -cb * s_p * phid], [cb * cp * phid, cb * cp * phid],
                      [0, 0], [0, 0]])
    V = mp.matrix([-q["m_c"] * q["d"] * phid**2 * cp, -q["m_c"] * q["d"] * phid**2 * s_p, 0, 0])
    eta = mp.matrix([e1, e2])
    K = S.T * M * S
    Kinv = mp.inverse(K)
    rhs = S.T * M * (Sdot * eta) + S.T * V
    qd = S * eta
    ed = -(Kinv * rhs)
    f = [qd[0], qd[1], qd[2], qd[3], ed[0], ed[1]]
    g = [[0, 0, 0, 0, Kinv[0, j], Kinv[1, j]] for j in range(2)]
    h = [x1 + q["L"] * mp.cos(phi), x2 + q["L"] * mp.sin(phi)]
    return f, g, h


def lagrangian_check(P):
    """M and V of the model against a kinetic energy built from positions."""
    qn = sym(["x1", "x2", "theta1", "theta2"])
    vn = sym(["x1dot", "x2dot", "theta1dot", "theta2dot"])
    c = P["r"] / (2 * P["b"])
    phi = c * (qn[2] - qn[3])
    vel = lambda pos: [sum(sp.diff(pi, qj) * vj for qj, vj in zip(qn, vn)) for pi in pos]  # noqa
    phid = sum(sp.diff(phi, qj) * vj for qj, vj in zip(qn, vn))
    normal = (-sp.sin(phi), sp.cos(phi))
    centre = (qn[0] + P["d"] * sp.cos(phi), qn[1] + P["d"] * sp.sin(phi))
    wheels = [(qn[0] + s * P["b"] * normal[0], qn[1] + s * P["b"] * normal[1]) for s in (1, -1)]
    K = (P["m_c"] / 2 * sum(v**2 for v in vel(centre))
         + (P["I_c"] - P["m_c"] * P["d"]**2) / 2 * phid**2       # I_c is about P_o
         + sum(P["m_w"] / 2 * sum(v**2 for v in vel(w)) for w in wheels)
         + P["I_w"] / 2 * (vn[2]**2 + vn[3]**2) + P["I_m"] * phid**2)
    ML = sp.Matrix(4, 4, lambda i, j: sp.diff(K, vn[i], vn[j]))
    dKdv = [sp.diff(K, v) for v in vn]
    VL = sp.Matrix([sum(sp.diff(dKdv[i], qj) * vj for qj, vj in zip(qn, vn)) - sp.diff(K, qn[i])
                    for i in range(4)])
    xs = sym(ROBOT_STATES)
    sub = {xs[0]: qn[0], xs[1]: qn[1], xs[2]: qn[2], xs[3]: qn[3]}
    _, M, _, V, _ = robot_dyn_literal(xs, P, phi_dot_of=phid)
    M, V = M.subs(sub), V.subs(sub)
    M_ok = all(sp.simplify(e) == 0 for e in ML - M)
    V_ok = all(sp.simplify(e) == 0 for e in VL - V)
    # The printed M (no c in the coupling terms).
    a_printed = P["m_c"] * P["d"]
    Mp = M.copy()
    for (i, j) in [(0, 2), (0, 3), (1, 2), (1, 3), (2, 0), (3, 0), (2, 1), (3, 1)]:
        Mp[i, j] = M[i, j] / c  # remove the factor c: a -> m_c d
    printed_ok = all(sp.simplify(e) == 0 for e in ML - Mp)
    assert sp.simplify(Mp[0, 2] + a_printed * sp.sin(phi)) == 0
    print("robot_dyn Lagrangian check: M (with c) %s, V %s, M as printed (no c) %s"
          % ("matches" if M_ok else "DIFFERS", "matches" if V_ok else "DIFFERS",
             "matches" if printed_ok else "differs"))
    if not (M_ok and V_ok) or printed_ok:
        raise RuntimeError("Lagrangian check failed")
    return {"M_with_c_factor_matches_lagrangian": bool(M_ok),
            "V_matches_lagrangian": bool(V_ok),
            "M_as_printed_matches_lagrangian": bool(printed_ok)}


def robot_dyn(pts):
    xs = sym(ROBOT_STATES)
    x1, x2, th1, th2, e1, e2 = xs
    P = RB
    S, M, Sdot, V, phi = robot_dyn_literal(xs, P)
    eta = sp.Matrix([e1, e2])
    SMS_lit = S.T * M * S
    rhs_lit = S.T * M * (Sdot * eta) + S.T * V
    SMS = SMS_lit.applyfunc(lambda e: sp.simplify(sp.trigsimp(sp.expand(e))))
    rhs = rhs_lit.applyfunc(lambda e: sp.factor(sp.simplify(sp.trigsimp(sp.expand(e)))))
    if any(e.free_symbols for e in SMS):
        raise RuntimeError("S^T M S is not constant: %s" % SMS)
    SMS_inv = SMS.inv()
    eta_dot = (-(SMS_inv * rhs)).applyfunc(sp.expand)
    qdot = S * eta
    f = list(qdot) + list(eta_dot)
    g = [[0, 0, 0, 0, SMS_inv[0, j], SMS_inv[1, j]] for j in range(2)]

    # The literal (unsimplified) f and g agree with the simplified ones at every point.
    SMS_lit_inv = SMS_lit.adjugate() / SMS_lit.det()
    f_lit = list(qdot) + list(-(SMS_lit_inv * rhs_lit))
    g_lit = [[0, 0, 0, 0, SMS_lit_inv[0, j], SMS_lit_inv[1, j]] for j in range(2)]
    with mpmath.workdps(80):
        worst = 0
        for pt in pts:
            env = mp_point(xs, pt)
            for a, b in zip(f_lit + g_lit[0] + g_lit[1], f + g[0] + g[1]):
                va = _mp_eval(sp.sympify(a), env, {})
                vb = _mp_eval(sp.sympify(b), env, {})
                worst = max(worst, abs(va - vb) / max(1, abs(vb)))
        if worst > mpmath.mpf(10) ** -45:
            raise RuntimeError("literal and simplified dynamics differ: %s" % worst)
        print("robot_dyn: literal vs simplified f, g at the points: max diff %s"
              % mpmath.nstr(worst, 3))

    # The closed form of WORKLOADS.md section 4.
    c, cb = RB_c, RB_cb
    m = P["m_c"] + 2 * P["m_w"]
    ic2 = (P["I_c"] + 2 * P["m_w"] * P["b"]**2 + 2 * P["I_m"]) * c**2
    SMS_cf = sp.Matrix([[m * cb**2 + ic2 + P["I_w"], m * cb**2 - ic2],
                        [m * cb**2 - ic2, m * cb**2 + ic2 + P["I_w"]]])
    rhs_cf = 2 * P["m_c"] * P["d"] * cb * c**2 * (e1 - e2) * sp.Matrix([e2, -e1])
    eta_cf = sp.Matrix([
        -R(6723, 4965460) * e1**2 - R(27, 730) * e1 * e2 + R(190377, 4965460) * e2**2,
        R(190377, 4965460) * e1**2 - R(27, 730) * e1 * e2 - R(6723, 4965460) * e2**2])
    minv_cf = sp.Matrix([[705100, -24900], [-24900, 705100]]) / 248273
    checks = {
        "SMS_closed_form": SMS == SMS_cf,
        "SMS_numbers": SMS == sp.Matrix([[R("0.35255"), R("0.01245")],
                                          [R("0.01245"), R("0.35255")]]),
        "SMS_inv_closed_form": SMS_inv == minv_cf,
        "rhs_closed_form": all(sp.expand(a - b) == 0 for a, b in zip(rhs, rhs_cf)),
        "eta_dot_closed_form": all(sp.expand(a - b) == 0 for a, b in zip(eta_dot, eta_cf)),
    }
    print("robot_dyn closed form (WORKLOADS.md section 4): %s" % checks)
    if not all(checks.values()):
        raise RuntimeError("closed form check failed")
    checks = {k: bool(v) for k, v in checks.items()}
    checks.update(lagrangian_check(P))

    structure = {
        "note": "M with the c factor (a = m_c d c); f = (S eta, -(S^T M S)^{-1} (S^T M Sdot eta"
                " + S^T V)), g = (0, (S^T M S)^{-1}); symbolic entries simplified from the "
                "literal matrix formulas",
        "SMS": str(mat_list(SMS)), "SMS_inv": str(mat_list(SMS_inv)),
        "det_SMS": str(SMS.det()), "rhs": str(list(rhs)), "eta_dot": str(list(eta_dot)),
        "checks": checks,
    }

    h_center = [x1, x2]
    h_look = [x1 + P["L"] * sp.cos(phi), x2 + P["L"] * sp.sin(phi)]
    params = {"b": P["b"], "d": P["d"], "r": P["r"], "m_c": P["m_c"], "m_w": P["m_w"],
              "I_c": P["I_c"], "I_w": P["I_w"], "I_m": P["I_m"], "L": P["L"],
              "c": c, "cb": cb}
    systems = {}
    for name, h in (("robot_dyn_look", h_look), ("robot_dyn_center", h_center)):
        t = time.time()
        out, _, _ = tables(ROBOT_STATES, xs, params, f, g, h, pts, 4, 3, 3)
        dec, _, _, det = decoupling(xs, f, g, h, (2, 2), pts)
        out["decoupling"] = dec
        systems[name] = out
        print("%-18s done in %5.1f s; det A = %s" % (name, time.time() - t, det))

    # Finite differences on the literal mpmath model: L_gj L_f h_i at the points.
    with mpmath.workdps(FD_DPS):
        for pi, pt in enumerate(pts):
            x0 = [mpmath.mpf(v.p) / v.q for v in pt]
            ff = lambda x: robot_dyn_mp(x, P)[0]  # noqa: E731
            hh = lambda x: robot_dyn_mp(x, P)[2]  # noqa: E731
            Lfh = fd_lie(hh, ff)
            A_fd = []
            for j in range(2):
                gj = lambda x, j=j: robot_dyn_mp(x, P)[1][j]  # noqa: E731
                A_fd.append(fd_lie(Lfh, gj)(x0))
            A_fd = [A_fd[0][0], A_fd[1][0], A_fd[0][1], A_fd[1][1]]  # row-major A[i][j]
            ref = [v for row in systems["robot_dyn_look"]["decoupling"]["A"][pi] for v in row]
            fd_check("robot_dyn look A at point %d" % pi, A_fd, ref, tol=1e-15)
            # The double rounding of the reference is the limit here; compare at high
            # precision as well, against the exact symbolic entries.
            sym_A = sp.Matrix(eval_sym_decoupling(xs, f, g, h_look))
            env = mp_point(xs, pt)
            ref_hp = [_mp_eval(sym_A[i, j], env, {}) for i in range(2) for j in range(2)]
            fd_check("robot_dyn look A at point %d (high precision)" % pi, A_fd, ref_hp)

    # Cross-check with the benchmark's expected values, if present (printed only).
    if os.path.exists(BENCH):
        with open(BENCH) as fh:
            bench = json.load(fh)
        try:
            worst = 0.0
            for output in ("center", "look"):
                ref = bench["W3"]["dyn"][output]["A"]
                mine = systems["robot_dyn_" + output]["decoupling"]["A"]
                for a, b in zip(mine, ref):
                    fa = [v for row in a for v in row]
                    fb = [v for row in b for v in row]
                    worst = max(worst, max(abs(u - v) for u, v in zip(fa, fb))
                                / max(abs(v) for v in fb))
            print("robot_dyn vs shared/bench/expected_values.json W3/dyn A: max normwise "
                  "rel. diff %.2e" % worst)
        except (KeyError, TypeError) as err:
            print("robot_dyn: expected_values.json has no comparable W3/dyn entry (%r)" % err)
    return systems, structure


def eval_sym_decoupling(xs, f, g, h):
    return [[lie(lie(hi, f, xs), gj, xs) for gj in g] for hi in h]


# --------------------------------------------------------------------------
# Catalogue systems
# --------------------------------------------------------------------------


def unicycle():
    names = ["x", "y", "theta"]
    xs = sym(names)
    th = xs[2]
    g = [[sp.cos(th), sp.sin(th), 0], [0, 0, 1]]
    pts = decimals([["0.3", "-1.2", "0.5"], ["-1.5", "0.4", "2.7"], ["1.1", "1.9", "-2.2"]])
    out, _, _ = tables(names, xs, {}, [0, 0, 0], g, xs[:2], pts, 3, 2, 2)
    br = [sp.simplify(e) for e in bracket(*[[sp.sympify(e) for e in gj] for gj in g], xs)]
    out["bracket_g1_g2"] = {"symbolic": str(br), "values": [evaluate(br, xs, pt) for pt in pts]}
    out["decoupling"], _, _, _ = decoupling(xs, [0, 0, 0], g, xs[:2], (1, 1), pts)
    print("unicycle: [g1, g2] = %s" % br)
    return out


def brockett():
    names = ["x", "y", "z"]
    xs = sym(names)
    x, y, _ = xs
    g = [[1, 0, -y], [0, 1, x]]
    pts = decimals([["0.3", "-0.7", "0.2"], ["-0.9", "0.4", "-0.6"], ["0.55", "0.85", "0.95"]])
    out, _, _ = tables(names, xs, {}, [0, 0, 0], g, [x, y], pts, 3, 2, 2)
    br = [sp.simplify(e) for e in bracket(*[[sp.sympify(e) for e in gj] for gj in g], xs)]
    out["bracket_g1_g2"] = {"symbolic": str(br), "values": [evaluate(br, xs, pt) for pt in pts]}
    print("brockett: [g1, g2] = %s" % br)
    return out


PVTOL_POINTS = [["0.5", "-0.3", "1.2", "0.4", "0.7", "-0.2"],
                ["-1.1", "0.8", "-0.6", "-0.5", "-0.9", "0.6"],
                ["0.0", "0.1", "-1.7", "0.9", "1.15", "0.3"]]


def pvtol(eps):
    names = ["x", "xdot", "y", "ydot", "theta", "thetadot"]
    xs = sym(names)
    th = xs[4]
    f = [xs[1], 0, xs[3], -1, xs[5], 0]
    g = [[0, -sp.sin(th), 0, sp.cos(th), 0, 0], [0, eps * sp.cos(th), 0, eps * sp.sin(th), 0, 1]]
    h = [xs[0], xs[2]]
    pts = decimals(PVTOL_POINTS)
    out, _, _ = tables(names, xs, {"epsilon": eps}, f, g, h, pts, 4, 3, 3)
    dec, A, bvec, det = decoupling(xs, f, g, h, (2, 2), pts)
    out["decoupling"] = dec
    print("pvtol eps = %s: det A = %s" % (eps, det))
    if eps != 0:
        # On y = 0: A u = -b, so theta'' = u2.
        u = A.inv() * (-sp.Matrix(bvec))
        thdd = sp.simplify(u[1])
        ok = sp.simplify(eps * thdd - sp.sin(th)) == 0
        print("pvtol eps = %s: zero dynamics theta'' = %s, eps theta'' = sin theta: %s"
              % (eps, thdd, ok))
        if not ok:
            raise RuntimeError("pvtol zero dynamics")
        out["zero_dynamics"] = {"thetaddot": str(thdd), "eps_thetaddot_is_sin_theta": bool(ok)}
    return out


def non_minimum_phase():
    names = ["x1", "x2"]
    xs = sym(names)
    x1, x2 = xs
    f = [x2, -x1 - x2]
    g = [[0, 1]]
    h = [x2 - x1]
    pts = decimals([["0.3", "-0.4"], ["-0.8", "0.6"], ["0.9", "0.9"]])
    out, _, _ = tables(names, xs, {}, f, g, h, pts, 3, 2, 1)
    lgh = sp.simplify(lie(h[0], g[0], xs))
    # Zero dynamics: on y = 0 (x2 = x1), with u keeping y = 0, x1' = x2 = x1.
    u_star = sp.solve(sp.Eq(lie(h[0], f, xs) + lgh * sp.Symbol("u"), 0), sp.Symbol("u"))[0]
    x1dot = f[0].subs(x2, x1)
    out["zero_dynamics"] = {"L_g_h": str(lgh), "u_star": str(u_star),
                            "x1dot_on_y0": str(x1dot)}
    print("non_minimum_phase: L_g h = %s, zero dynamics x1' = %s" % (lgh, x1dot))
    return out


def linear(name, A, B, C, pts):
    n = A.rows
    xs = sym(["x%d" % (i + 1) for i in range(n)])
    X = sp.Matrix(xs)
    f = list(A * X)
    g = [list(B[:, j]) for j in range(B.cols)]
    h = list(C * X)
    out, _, _ = tables([str(s) for s in xs], xs, {}, f, g, h, decimals(pts), n, n - 1, n - 1)
    reach = sp.Matrix.hstack(*[A**k * B for k in range(n)])
    out["controllability_rank"] = int(reach.rank())
    print("%s: rank [B AB ...] = %d" % (name, out["controllability_rank"]))
    return out


def ball_beam():
    names = ["r", "rdot", "theta", "thetadot"]
    xs = sym(names)
    x1, x2, x3, x4 = xs
    B, G = R("0.7143"), R("9.81")
    f = [x2, B * (x1 * x4**2 - G * sp.sin(x3)), x4, 0]
    g = [0, 0, 0, 1]
    h = x1
    pts = decimals([["0.5", "0.2", "0.1", "-0.3"], ["-0.8", "0.4", "-0.25", "0.6"],
                    ["1.2", "-0.5", "0.4", "0.2"]])
    Lk = [h]
    for _ in range(3):
        Lk.append(sp.expand(lie(Lk[-1], f, xs)))
    LgLk = [sp.expand(lie(e, g, xs)) for e in Lk]
    claim = -2 * B * x1 * x4
    claim_ok = sp.expand(LgLk[3] - claim) == 0
    print("ball_beam: L_g L_f^k h, k = 0..3: %s" % LgLk)
    print("ball_beam: L_g L_f^3 h == -2 B x1 x4: %s; L_g L_f^2 h == 2 B x1 x4: %s"
          % (claim_ok, sp.expand(LgLk[2] - 2 * B * x1 * x4) == 0))

    # Finite differences (plain mpmath) for L_g L_f^2 h and L_g L_f^3 h.
    with mpmath.workdps(FD_DPS):
        Bm, Gm = mpmath.mpf(7143) / 10000, mpmath.mpf(981) / 100
        ff = lambda x: [x[1], Bm * (x[0] * x[3]**2 - Gm * mpmath.sin(x[2])), x[3], 0]  # noqa
        gg = lambda x: [0, 0, 0, 1]  # noqa: E731
        hh = lambda x: [x[0]]  # noqa: E731
        L2 = fd_lie(fd_lie(hh, ff), ff)
        L3 = fd_lie(L2, ff)
        for pi, pt in enumerate(pts):
            x0 = [mpmath.mpf(v.p) / v.q for v in pt]
            env = mp_point(xs, pt)
            fd_check("ball_beam L_g L_f^2 h at point %d" % pi, fd_lie(L2, gg)(x0),
                     [_mp_eval(LgLk[2], env, {})])
            fd_check("ball_beam L_g L_f^3 h at point %d" % pi, fd_lie(L3, gg)(x0),
                     [_mp_eval(LgLk[3], env, {})])
    # Cross-check with core.json (derive_core.py): mixed[pt][k][0][0] for k = 2, 3.
    with open(CORE) as fh:
        core = json.load(fh)["systems"]["ball_beam"]
    worst = 0.0
    for pi, pt in enumerate(pts):
        for kk in (2, 3):
            mine = evaluate(LgLk[kk], xs, pt)
            ref = core["mixed"][pi][kk][0][0]
            worst = max(worst, abs(mine - ref) / abs(ref))
    print("ball_beam vs core.json mixed[k = 2, 3]: max rel. diff %.2e" % worst)
    if worst > 1e-15:
        raise RuntimeError("ball_beam disagrees with core.json")
    return {
        "states": names, "params": {"B": float(B), "G": float(G)},
        "points": [[float(v) for v in pt] for pt in pts],
        "LgLfk_h_symbolic": [str(e) for e in LgLk],
        "LgLf2h": [evaluate(LgLk[2], xs, pt) for pt in pts],
        "LgLf3h": [evaluate(LgLk[3], xs, pt) for pt in pts],
        "claim_LgLf3h_is_minus_2Bx1x4": bool(claim_ok),
        "relative_degree_note": "L_g L_f h = 0 and L_g L_f^2 h = 2 B x1 x4: the relative degree "
                                "is 3 where x1 x4 != 0 and is not defined on x1 x4 = 0 (which "
                                "contains the origin); -2 B x1 x4 is not L_g L_f^3 h",
    }


def flexible_joint():
    names = ["q1", "q1dot", "q2", "q2dot"]
    xs = sym(names)
    x1, x2, x3, x4 = xs
    mgl, I, J, k = R("1.2"), R("0.8"), R("0.4"), R("2.5")
    f = [x2, -(mgl / I) * sp.sin(x1) - (k / I) * (x1 - x3), x4, (k / J) * (x1 - x3)]
    g = [0, 0, 0, 1 / J]
    h = x1
    pts = decimals([["0.3", "-0.2", "0.5", "0.1"], ["-1.1", "0.7", "0.4", "-0.6"],
                    ["2.0", "0.0", "-0.5", "1.3"]])
    AD = [[sp.sympify(e) for e in g]]
    for _ in range(3):
        AD.append([sp.simplify(e) for e in bracket(f, AD[-1], xs)])
    dims = []
    for pt in pts:
        sub = dict(zip(xs, pt))
        row = []
        for j in range(1, 5):
            D = sp.Matrix([[e.subs(sub) for e in AD[kk]] for kk in range(j)]).T
            row.append(int(D.rank(simplify=True)))
        dims.append(row)
    Lk = [h]
    for _ in range(3):
        Lk.append(sp.expand(lie(Lk[-1], f, xs)))
    LgLk = [sp.simplify(lie(e, g, xs)) for e in Lk]
    det4 = sp.simplify(sp.Matrix(AD).det())
    print("flexible_joint: dims D_1..D_4 at the points %s; det [g adg ad2g ad3g] = %s; "
          "L_g L_f^k h = %s (k/(I J) = %s)" % (dims, det4, LgLk, k / (I * J)))
    return {
        "states": names, "params": {"mgl": float(mgl), "I": float(I), "J": float(J),
                                    "k": float(k)},
        "points": [[float(v) for v in pt] for pt in pts],
        "ad_symbolic": [str(a) for a in AD],
        "det_D4_symbolic": str(det4),
        "dims_D": dims,
        "LgLfk_h_symbolic": [str(e) for e in LgLk],
        "LgLf3h": [evaluate(LgLk[3], xs, pt) for pt in pts],
        "LgLf3h_equals_k_over_IJ": bool(sp.simplify(LgLk[3] - k / (I * J)) == 0),
    }


def main():
    t0 = time.time()
    pts = robot_points()
    doc = {
        "generator": "tests/reference/derive_analysis.py (SymPy %s, 60/100-digit evaluation)"
                     % sp.__version__,
        "conventions": CONVENTIONS,
        "robot_params": {k: str(v) for k, v in RB.items()},
    }
    doc["robot_kin"] = robot_kin(pts)
    systems, doc["robot_dyn_structure"] = robot_dyn(pts)
    systems["unicycle"] = unicycle()
    systems["brockett"] = brockett()
    systems["pvtol_eps_0"] = pvtol(R(0))
    systems["pvtol_eps_0.1"] = pvtol(R(1, 10))
    systems["non_minimum_phase"] = non_minimum_phase()
    systems["linear_controllable_chain"] = linear(
        "linear_controllable_chain",
        sp.Matrix([[0, 1, 0], [0, 0, 0], [0, 0, 0]]), sp.Matrix([[0, 0], [1, 0], [0, 1]]),
        sp.Matrix([[1, 0, 0], [0, 0, 1]]),
        [["0.3", "-0.5", "0.8"], ["-0.9", "0.2", "-0.4"], ["0.6", "0.7", "0.1"]])
    systems["linear_uncontrollable"] = linear(
        "linear_uncontrollable",
        sp.Matrix([[-1, 0], [0, 1]]), sp.Matrix([[0], [1]]), sp.Matrix([[1, 1]]),
        [["0.3", "-0.5"], ["-0.9", "0.2"], ["0.6", "0.7"]])
    doc["systems"] = systems
    doc["ball_beam"] = ball_beam()
    doc["flexible_joint"] = flexible_joint()
    text = json.dumps(doc, indent=1) + "\n"
    with open(OUT, "w") as fh:
        fh.write(text)
    print("wrote %s (sha256 %s) in %.1f s"
          % (os.path.relpath(OUT), hashlib.sha256(text.encode()).hexdigest()[:16],
             time.time() - t0))


if __name__ == "__main__":
    main()
