#!/usr/bin/env python3
"""Independent SymPy reference values for lieflow's core operators.

Regenerate (from the repository root):

    python3 tests/reference/derive_core.py

which (re)writes ``tests/reference/core.json``.  The script is deterministic:
running it twice gives byte-identical output.

Conventions (these are what the Rust tests assume)
---------------------------------------------------
* Lie derivative:   L_f h = (dh/dx) f,  L_f^0 h = h,  L_f^k h = L_f(L_f^{k-1} h).
* Mixed derivative: L_{g_j} L_f^k h_i = (d(L_f^k h_i)/dx) g_j.
* Lie bracket:      [X, Y] = (dY/dx) X - (dX/dx) Y,
                    ad_f^0 g = g,  ad_f^k g = [f, ad_f^{k-1} g].
* All arrays are 0-based; states are column vectors.

JSON layout per system (see README.md):
    f[pt][comp], g[pt][j][comp], h[pt][i],
    lie[pt][k][i]       = L_f^k h_i            k = 0..max_lie_order
    mixed[pt][k][i][j]  = L_{g_j} L_f^k h_i    k = 0..max_mixed_order
    ad[pt][k][j][comp]  = (ad_f^k g_j)_comp    k = 0..max_ad_order

Exactness
---------
* Parameters are the exact decimals given (``Rational('0.075')`` etc.) and are
  substituted into the formulas before differentiating.
* Points given as decimals are exact decimals (``Rational('0.3')``); the robot
  points are exact binary values of the listed doubles (``Rational(float)``).
  The JSON stores ``float()`` of the point, i.e. the nearest double.  For the
  decimal points this differs from the exact point by <= 1 ulp, which is far
  below the 1e-12 comparison tolerance.
* All derivatives are exact symbolic SymPy derivatives (no simplification is
  needed for correctness).  L_f^k h is built symbolically for k <= K-1; the
  top order is obtained as grad(L_f^{K-1} h)(x0) . f(x0), i.e. the last
  differentiation is symbolic but the contraction with f happens after
  substituting the point (this avoids building one multi-million-node tree).
  The mixed derivatives use the same gradients contracted with g(x0).
* Numbers: each expression is evaluated at the exact rational point with
  mpmath at 60 significant digits by a memoised walk over the expression DAG,
  and re-evaluated at 100 digits; the two must agree to 45 significant digits
  (checked, the script aborts otherwise).  The result is then rounded to the
  nearest double.  (``expr.evalf(40, subs=...)`` gives the same numbers but
  takes minutes on the largest expressions.)
* Constraint fields (section 2.1 of Yun & Yamamoto): s3, s4, s5 are simplified
  with b, r symbolic (c = r/(2b), cb = r/2); their numbers come from
  ``evalf(40, subs=...)`` with b = 0.75, r = 0.15 (exact decimals).  The script
  prints whether SymPy agrees with the paper's s3 and s4 (it does not force it).
* Exact zeros are reported as 0.0; a nonzero value below 1e-40 aborts the
  script (it would indicate an unsimplified symbolic zero).
"""

import json
import os
import sys
import time

import mpmath
import sympy as sp
from sympy import Rational as R

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "core.json")

CONVENTIONS = (
    "L_f h = (dh/dx) f, L_f^0 h = h, L_f^k h = L_f(L_f^{k-1} h); "
    "mixed[k][i][j] = L_{g_j} L_f^k h_i = (d(L_f^k h_i)/dx) g_j; "
    "[X,Y] = (dY/dx) X - (dX/dx) Y, ad_f^0 g = g, ad_f^k g = [f, ad_f^{k-1} g]; "
    "0-based arrays, column-vector states; g[pt][j][comp], lie[pt][k][i], "
    "mixed[pt][k][i][j], ad[pt][k][j][comp]"
)

MAX_LIE, MAX_MIXED, MAX_AD = 6, 5, 4

sys.setrecursionlimit(1_000_000)

# --------------------------------------------------------------------------
# High-precision evaluation of SymPy expressions (memoised over the DAG)
# --------------------------------------------------------------------------

_FUNCS = {
    sp.sin: mpmath.sin,
    sp.cos: mpmath.cos,
    sp.tan: mpmath.tan,
    sp.exp: mpmath.exp,
    sp.log: mpmath.log,
    sp.sinh: mpmath.sinh,
    sp.cosh: mpmath.cosh,
    sp.tanh: mpmath.tanh,
    sp.atan: mpmath.atan,
    sp.asinh: mpmath.asinh,
    sp.atan2: mpmath.atan2,
}


def _mp_eval(expr, env, memo):
    """Evaluate a SymPy expression with mpmath at the current precision."""
    v = memo.get(expr)
    if v is not None:
        return v
    if expr.is_Symbol:
        v = env[expr]
    elif expr.is_Rational:
        v = mpmath.mpf(expr.p) / expr.q
    elif expr.is_Add:
        v = mpmath.fsum(_mp_eval(a, env, memo) for a in expr.args)
    elif expr.is_Mul:
        v = mpmath.fprod(_mp_eval(a, env, memo) for a in expr.args)
    elif expr.is_Pow:
        base, ex = expr.args
        b = _mp_eval(base, env, memo)
        if ex.is_Integer:
            v = b ** int(ex)
        else:
            if b <= 0:
                raise ValueError("non-integer power of non-positive base: %s" % expr)
            v = b ** _mp_eval(ex, env, memo)
    elif expr.func in _FUNCS:
        v = _FUNCS[expr.func](*[_mp_eval(a, env, memo) for a in expr.args])
    elif expr.is_number:  # pi, E, ... (not expected, but harmless)
        v = mpmath.mpf(str(sp.N(expr, mpmath.mp.dps + 10)))
    else:
        raise TypeError("cannot evaluate %r (%s)" % (expr, expr.func))
    memo[expr] = v
    return v


# --------------------------------------------------------------------------
# Differential-geometric operators (exact, symbolic)
# --------------------------------------------------------------------------


def grad(e, xs):
    return [sp.diff(e, x) for x in xs]


def lie(e, v, xs):
    """L_v e = (de/dx) v."""
    return sp.Add(*[sp.diff(e, x) * vi for x, vi in zip(xs, v)])


def jac_times(F, v, xs):
    """(dF/dx) v for a vector field F."""
    return [sp.Add(*[sp.diff(Fi, x) * vk for x, vk in zip(xs, v)]) for Fi in F]


def bracket(X, Y, xs):
    """[X, Y] = (dY/dx) X - (dX/dx) Y."""
    a = jac_times(Y, X, xs)
    b = jac_times(X, Y, xs)
    return [ai - bi for ai, bi in zip(a, b)]


# --------------------------------------------------------------------------
# Systems
# --------------------------------------------------------------------------


def sym(names):
    return list(sp.symbols(" ".join(names), real=True))


def robot(look_ahead):
    names = ["x1", "x2", "theta1", "theta2", "eta1", "eta2"]
    x1, x2, th1, th2, e1, e2 = xs = sym(names)
    c, cb, L = R("0.1"), R("0.075"), R("0.5")
    phi = c * (th1 - th2)
    f = [cb * sp.cos(phi) * (e1 + e2), cb * sp.sin(phi) * (e1 + e2), e1, e2, 0, 0]
    g = [[0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]]
    if look_ahead:
        h = [x1 + L * sp.cos(phi), x2 + L * sp.sin(phi)]
        params = {"c": c, "cb": cb, "L": L}
    else:
        h = [x1, x2]
        params = {"c": c, "cb": cb}
    pts = [
        (-0.9489930316408608, 0.2681768950610566, -9.83385066634417,
         6.582307756035224, -1.9077558038401854, -1.5215352032961231),
        (-0.47172103574934154, -0.42140976111025763, 6.655359584427924,
         -4.959406768174133, 1.0511893457811308, -1.3741625115698035),
        (0.5523086566851994, -0.7865120815708293, 9.00696043688001,
         -1.793062280565941, 1.6305448923289911, -1.1289036768286893),
    ]
    pts = [[R(v) for v in p] for p in pts]  # exact binary values of the doubles
    return names, xs, params, f, g, h, pts


def flexible_joint():
    names = ["q1", "q1dot", "q2", "q2dot"]
    x1, x2, x3, x4 = xs = sym(names)
    mgl, I, J, k = R("1.2"), R("0.8"), R("0.4"), R("2.5")
    f = [x2, -(mgl / I) * sp.sin(x1) - (k / I) * (x1 - x3), x4, (k / J) * (x1 - x3)]
    g = [[0, 0, 0, 1 / J]]
    h = [x1]
    pts = [["0.3", "-0.2", "0.5", "0.1"], ["-1.1", "0.7", "0.4", "-0.6"],
           ["2.0", "0.0", "-0.5", "1.3"]]
    return names, xs, {"mgl": mgl, "I": I, "J": J, "k": k}, f, g, h, \
        [[R(v) for v in p] for p in pts]


def ball_beam():
    names = ["r", "rdot", "theta", "thetadot"]
    x1, x2, x3, x4 = xs = sym(names)
    B, G = R("0.7143"), R("9.81")
    f = [x2, B * (x1 * x4**2 - G * sp.sin(x3)), x4, 0]
    g = [[0, 0, 0, 1]]
    h = [x1]
    pts = [["0.5", "0.2", "0.1", "-0.3"], ["-0.8", "0.4", "-0.25", "0.6"],
           ["1.2", "-0.5", "0.4", "0.2"]]
    return names, xs, {"B": B, "G": G}, f, g, h, [[R(v) for v in p] for p in pts]


def stress():
    names = ["x1", "x2", "x3"]
    x1, x2, x3 = xs = sym(names)
    f = [
        sp.sin(x2) * x3 + sp.exp(R(3, 10) * x1),
        sp.tanh(x1) - sp.sqrt(1 + x3**2),
        sp.atan(x1 * x2) + sp.log(2 + sp.cos(x3)),
    ]
    g = [
        [1 / (1 + x2**2), 0, sp.cos(x1)],
        [(2 + sp.sin(x3)) ** R(3, 2), x1 / (1 + x3**2), 0],
    ]
    h = [x1 * x2 + x3**3, sp.asinh(x2) + sp.atan2(x3, 2 + x1)]
    pts = [["0.4", "-0.3", "0.7"], ["-0.9", "0.5", "0.2"], ["0.1", "1.2", "-0.6"]]
    return names, xs, {}, f, g, h, [[R(v) for v in p] for p in pts]


SYSTEMS = [
    ("robot_kin_look", lambda: robot(True)),
    ("robot_kin_center", lambda: robot(False)),
    ("flexible_joint", flexible_joint),
    ("ball_beam", ball_beam),
    ("stress", stress),
]


def derive_system(builder):
    names, xs, params, f, g, h, pts = builder()
    f = [sp.sympify(e) for e in f]
    g = [[sp.sympify(e) for e in gj] for gj in g]
    h = [sp.sympify(e) for e in h]
    n, m, p = len(xs), len(g), len(h)
    assert len(f) == n and all(len(gj) == n for gj in g)

    # Symbolic L_f^k h_i for k = 0..top and their gradients G[k][i][comp].
    # lie[k+1] = G[k] . f, mixed[k] = G[k] . g, so top = max(K_lie - 1, K_mixed).
    top = max(MAX_LIE - 1, MAX_MIXED)
    Lk = [list(h)]
    for _ in range(top):
        Lk.append([lie(e, f, xs) for e in Lk[-1]])
    G = [[grad(e, xs) for e in Lk[k]] for k in range(top + 1)]

    # Symbolic ad_f^k g_j, AD[k][j][comp].
    AD = [list(g)]
    for _ in range(MAX_AD):
        AD.append([bracket(f, a, xs) for a in AD[-1]])

    def numbers_at(pt, dps):
        """All reference numbers at one point, as mpf at `dps` digits."""
        with mpmath.workdps(dps):
            env = {s: mpmath.mpf(v.p) / v.q for s, v in zip(xs, pt)}
            memo = {}

            def ev(e):
                return _mp_eval(e, env, memo)

            fv = [ev(e) for e in f]
            gv = [[ev(e) for e in gj] for gj in g]
            hv = [ev(e) for e in h]
            Gv = [[[ev(e) for e in G[k][i]] for i in range(p)] for k in range(top + 1)]
            dot = lambda a, b: mpmath.fsum(ai * bi for ai, bi in zip(a, b))  # noqa: E731
            lie_v = [hv] + [[dot(Gv[k - 1][i], fv) for i in range(p)]
                            for k in range(1, MAX_LIE + 1)]
            mixed_v = [[[dot(Gv[k][i], gv[j]) for j in range(m)] for i in range(p)]
                       for k in range(MAX_MIXED + 1)]
            ad_v = [[[ev(e) for e in AD[k][j]] for j in range(m)] for k in range(MAX_AD + 1)]
            return {"f": fv, "g": gv, "h": hv, "lie": lie_v, "mixed": mixed_v, "ad": ad_v}

    out = {
        "states": names, "n": n, "m": m, "p": p,
        "params": {k: float(v) for k, v in params.items()},
        "max_lie_order": MAX_LIE, "max_mixed_order": MAX_MIXED, "max_ad_order": MAX_AD,
        "points": [[float(v) for v in pt] for pt in pts],
        "f": [], "g": [], "h": [], "lie": [], "mixed": [], "ad": [],
    }
    for pt in pts:
        lo, hi = numbers_at(pt, 60), numbers_at(pt, 100)
        for key in ("f", "g", "h", "lie", "mixed", "ad"):
            out[key].append(to_float(lo[key], hi[key], key))
    return out


def to_float(lo, hi, where):
    """Check 60- vs 100-digit agreement (45 digits) and round to double."""
    if isinstance(hi, list):
        return [to_float(a, b, where) for a, b in zip(lo, hi)]
    with mpmath.workdps(100):
        if abs(lo - hi) > mpmath.mpf(10) ** -45 * abs(hi):  # relative; zero must be exact
            raise RuntimeError("precision check failed in %s: %s vs %s" % (where, lo, hi))
        if hi != 0 and abs(hi) < mpmath.mpf(10) ** -40:
            raise RuntimeError("near-zero value in %s (unsimplified zero?): %s" % (where, hi))
    return mpmath.libmp.to_float(hi._mpf_, rnd="n")  # round to nearest double


# --------------------------------------------------------------------------
# Constraint vector fields of the mobile robot (section 2.1)
# --------------------------------------------------------------------------


def constraint_fields():
    names = ["x1", "x2", "phi", "theta1", "theta2"]
    q = sym(names)
    phi = q[2]
    b, r = sp.symbols("b r", positive=True)
    bv, rv = R("0.75"), R("0.15")
    c, cb = r / (2 * b), r / 2
    s1 = [cb * sp.cos(phi), cb * sp.sin(phi), c, 1, 0]
    s2 = [cb * sp.cos(phi), cb * sp.sin(phi), -c, 0, 1]
    s1 = [sp.sympify(e) for e in s1]
    s2 = [sp.sympify(e) for e in s2]
    s3 = [sp.simplify(e) for e in bracket(s1, s2, q)]
    s4 = [sp.simplify(e) for e in bracket(s1, s3, q)]
    s5 = [sp.simplify(e) for e in bracket(s2, s3, q)]

    # Paper's statement (Yun & Yamamoto 1992, sec. 2.1), for the record.
    paper_s3 = [-r * c * sp.sin(phi), r * c * sp.cos(phi), 0, 0, 0]
    paper_s4 = [-r * c**2 * sp.cos(phi), -r * c**2 * sp.sin(phi), 0, 0, 0]
    agree3 = all(sp.simplify(a - bb) == 0 for a, bb in zip(s3, paper_s3))
    agree4 = all(sp.simplify(a - bb) == 0 for a, bb in zip(s4, paper_s4))
    print("constraint fields: s3 = %s" % (s3,))
    print("constraint fields: s4 = %s" % (s4,))
    print("constraint fields: s5 = %s" % (s5,))
    print("constraint fields: SymPy %s the paper's s3" % ("AGREES with" if agree3 else "DISAGREES with"))
    print("constraint fields: SymPy %s the paper's s4" % ("AGREES with" if agree4 else "DISAGREES with"))

    pts = [["0.3", "-0.7", "0.9", "1.5", "-2.0"], ["-1.2", "0.4", "-2.3", "0.0", "3.1"],
           ["0.0", "0.0", "1.5707", "0.2", "0.2"]]
    pts = [[R(v) for v in p] for p in pts]
    out = {"states": names, "params": {"b": float(bv), "r": float(rv)},
           "points": [[float(v) for v in pt] for pt in pts]}
    for name, field in (("s1", s1), ("s2", s2), ("s3", s3), ("s4", s4), ("s5", s5)):
        rows = []
        for pt in pts:
            subs = dict(zip(q, pt))
            subs.update({b: bv, r: rv})
            row = []
            for e in field:
                v = sp.sympify(e).evalf(40, subs=subs)
                row.append(float(v))  # Float.__float__ rounds to nearest
            rows.append(row)
        out[name] = rows
    out["symbolic"] = {"s3": str(s3), "s4": str(s4), "s5": str(s5)}
    out["symbolic_note"] = "b, r kept symbolic with c = r/(2*b), cb = r/2; phi is state index 2"
    out["paper_agrees"] = {"s3": bool(agree3), "s4": bool(agree4)}
    return out


def main():
    t0 = time.time()
    doc = {
        "generator": "tests/reference/derive_core.py (SymPy %s, 40-digit evaluation)"
                     % sp.__version__,
        "conventions": CONVENTIONS,
        "systems": {},
    }
    for name, builder in SYSTEMS:
        t = time.time()
        doc["systems"][name] = derive_system(builder)
        print("%-18s done in %6.1f s" % (name, time.time() - t), flush=True)
    doc["constraint_fields"] = constraint_fields()
    with open(OUT, "w") as fh:
        json.dump(doc, fh, indent=1)
        fh.write("\n")
    print("wrote %s in %.1f s" % (os.path.relpath(OUT), time.time() - t0))


if __name__ == "__main__":
    main()
