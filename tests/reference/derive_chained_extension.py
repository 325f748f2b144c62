#!/usr/bin/env python3
"""Independent SymPy derivation of the generic dynamic-extension algorithm on the chained forms.

Regenerate (from the repository root):

    python3 tests/reference/derive_chained_extension.py

which (re)writes ``tests/reference/chained_extension.json``.  The script is
deterministic (sorted keys; two runs with different PYTHONHASHSEEDs give
byte-identical files), prints every check it makes and aborts if one fails.

The algorithm (Descusse-Moog, as implemented in
crates/lieflow-analysis/src/dynamic_extension.rs), 0-based indices throughout,
is run to completion on each system, symbolically:

* Relative degrees: r_i = 1 + the smallest k with the row (L_{G_j} L_F^k h_i)_j
  not identically zero; A[i][j] = L_{G_j} L_F^{r_i-1} h_i, b[i] = L_F^{r_i} h_i.
* If rank A = m (generic rank, exact symbolic): stop, the system is decoupled.
* Pivot rows I: greedily for i = 0..p-1, add i if it raises the rank of A[I, :].
  Pivot columns J: greedily for j = 0..m-1, add j while |J| < |I| if it raises
  the rank of A[I, J].  K = the other inputs in order; O = the other outputs.
* The step's m new input "slots": slot s < rho = |I| is w_{I_s}, slot rho + k
  is u_{K_k} itself.  Feedback u = alpha(x) + beta(x) w with
  alpha_J = -A_IJ^-1 b_I, alpha_K = 0; beta[J, s] = A_IJ^-1 e_s (s < rho);
  beta[J, rho+k] = -A_IJ^-1 A_I,K_k, beta[K_k, rho+k] = 1.
* Slot s < rho is integrated iff column s of C = A_OJ A_IJ^-1 is not
  identically zero.  One new state xi per integrated slot, in slot order, named
  ``xi<step>_<slot+1>`` (steps numbered from 1, as the Rust code names them).
* The extended system on z = (x, xi):
  F(z) = (F + G alpha + sum_{integrated s} G beta_s xi_q(s), 0),
  G~_s = e_{n+q(s)} if s is integrated, else (G beta_s, 0); the outputs stay h.
  Then repeat on the extended system.

Zero tests are exact (expand for polynomials, cancel for rational functions,
simplify only for the trigonometric robot check) and are cross-checked by a
60-digit evaluation at three rational assignments: the two verdicts must agree.

Systems
-------
* ``chained_<n>``, n = 4..10: x' = u1 g1 + u2 g2 with g1 = (1, 0, x2, x3, ...,
  x_{n-1}), g2 = e2 (so x1' = u1, x2' = u2, x_i' = x_{i-1} u1 for i >= 3),
  f = 0, y = (x1, x_n).  Found: n - 2 steps, each with r = (k, k), rank 1,
  I = J = [0] and one integrator on slot 0 (w for y1); final r = (n-1, n-1),
  sum r = 2n - 2 = n + (n - 2) (fully linearized), det A = xi1_1^(n-2).
* ``three_input``: x = (x1..x5), x1' = u1, x2' = u2, x3' = u3, x4' = x2 u1,
  x5' = x3 u1, y = (x1, x4, x5).  Found: one step (r = (1, 1, 1), rank 1,
  I = J = [0], integrator on slot 0), final r = (2, 2, 2), det A = xi1_1^2.

Robot check: the same code run on system (30) of Yun & Yamamoto with the centre
output (c = 1/10, cb = 3/40) reproduces Part B of derive_extension.py: one step,
I = J = [0], integrator on slot 0, final r = (3, 3), and F, G, A, b, det at the
three points of extension.json equal its doubles (``robot_check``).

Points: three exact dyadic points per system (so the JSON doubles are the exact
points): component c of point k is s (2c + 3 + 5k)/64 with s = -1 when
(c + k) % 3 == 1, else +1.  Every component is nonzero, so xi != 0.  Numbers are
evaluated with mpmath at 60 and 100 digits, must agree to 45 digits and are
rounded to the nearest double; exact zeros are 0.0.

Independent check (in the script, no SymPy): for chained_4, chained_5 and
three_input, the whole algorithm is redone in plain mpmath at 300 digits.
Every Lie derivative is a nested central difference
(phi(z + t v) - phi(z - t v)) / (2t), t = 1e-20, of plain Python f, g, h; the
feedback of each step is solved numerically at each evaluation point.  The
degrees, ranks, pivots and integrated slots of every step (decided at the
stage's point) must equal the symbolic ones, and the final F, G, A, b and det
must match the symbolic values to 1e-30 relative at all three points.

JSON layout (all keys sorted)
-----------------------------
    generator, conventions, point_rule,
    systems: { <name>: {
      description, n, m, p,                      (of the original system)
      steps: [ {step (1, 2, ...), relative_degrees, rank, A_symbolic [i][j],
                b_symbolic [i] (of the stage the step starts from), pivot_rows,
                pivot_columns, other_columns, integrated_slots, new_states} ],
      num_steps, num_integrators, outcome ("decoupled"),
      final_n, final_relative_degrees, final_rank, sum_relative_degrees,
      fully_linearized (sum r == final_n),
      states [final_n] (x..., xi<step>_<slot+1>...), inputs (v<last step>_<k+1>),
      points [pt][final_n] (doubles, exact), points_exact [pt][final_n] (strings),
      F_symbolic [comp], G_symbolic [j][comp], h_symbolic [i] (strings),
      A_symbolic [i][j], b_symbolic [i], det_symbolic, det_factored (strings),
      det_constant (string), det_factors [[base (string), exponent]],
      F [pt][comp], G [pt][j][comp], A [pt][i][j], b [pt][i], det [pt]
    } },
    robot_check: {...}, fd_check: {...}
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
from derive_analysis import evaluate, robot_points  # noqa: E402

OUT = os.path.join(HERE, "chained_extension.json")
EXTENSION = os.path.join(HERE, "extension.json")

CONVENTIONS = (
    "L_f h = (dh/dx) f, L_f^0 h = h, L_f^k h = L_f(L_f^{k-1} h); "
    "L_{g_j} L_f^k h_i = (d(L_f^k h_i)/dx) g_j; r_i = 1 + smallest k with "
    "(L_{g_j} L_f^k h_i)_j not identically zero; A[i][j] = L_{g_j} L_f^{r_i-1} h_i, "
    "b[i] = L_f^{r_i} h_i; 0-based arrays, column-vector states; F[pt][comp], "
    "G[pt][j][comp] (column j), A[pt][i][j], b[pt][i], det[pt]; pivot rows/columns, "
    "slots and integrated slots are 0-based; extension states xi<step>_<slot+1>, "
    "steps numbered from 1"
)

POINT_RULE = ("component c (0-based, over the final extended state) of point k (0, 1, 2) is "
              "s*(2c + 3 + 5k)/64 with s = -1 if (c + k) % 3 == 1 else +1 (exact dyadic)")

CHAINED_NS = list(range(4, 11))
FD_SYSTEMS = ["chained_4", "chained_5", "three_input"]


# --------------------------------------------------------------------------
# Exact canonical forms and zero tests
# --------------------------------------------------------------------------

_TRIG = (sp.sin, sp.cos, sp.tan)


def canon(e):
    """A canonical form: expanded polynomial, or cancelled rational function."""
    e = sp.sympify(e)
    if e.is_number:
        return e
    if e.is_polynomial():
        return sp.expand(e)
    return sp.cancel(e)


def _sample(i, k):
    """The i-th symbol's value in the k-th numeric zero-test assignment."""
    return R((-1) ** (i + k) * (3 + 2 * i + 7 * k), 13 + 3 * i + k)


def numeric_size(e, zs):
    worst = mpmath.mpf(0)
    with mpmath.workdps(60):
        for k in range(3):
            env = {s: mpmath.mpf(_sample(i, k).p) / _sample(i, k).q for i, s in enumerate(zs)}
            worst = max(worst, abs(_mp_eval(sp.sympify(e), env, {})))
    return worst


def is_zero(e, zs, what):
    """Exact zero test of an expression in zs, cross-checked numerically."""
    c = canon(e)
    z = c == 0
    if not z and c.has(*_TRIG):
        z = sp.simplify(c) == 0
    n = numeric_size(c, zs) < mpmath.mpf(10) ** -45
    if z != n:
        raise RuntimeError("symbolic and numeric zero tests disagree on %s: %s" % (what, e))
    return z


def rank(M, zs, what):
    """The generic rank of a small matrix (nested lists): the largest nonzero minor."""
    rows, cols = len(M), (len(M[0]) if M else 0)
    from itertools import combinations
    for r in range(min(rows, cols), 0, -1):
        for ri in combinations(range(rows), r):
            for ci in combinations(range(cols), r):
                minor = sp.Matrix([[M[a][b] for b in ci] for a in ri]).det(method="berkowitz")
                if not is_zero(minor, zs, what):
                    return r
    return 0


# --------------------------------------------------------------------------
# The generic algorithm, symbolically
# --------------------------------------------------------------------------


class System:
    def __init__(self, names, F, G, h):
        self.names = list(names)
        self.zs = list(sp.symbols(" ".join(names), real=True)) if len(names) > 1 else \
            [sp.Symbol(names[0], real=True)]
        self.F = [sp.sympify(e) for e in F]
        self.G = [[sp.sympify(e) for e in Gj] for Gj in G]
        self.h = [sp.sympify(e) for e in h]

    @property
    def n(self):
        return len(self.zs)

    @property
    def m(self):
        return len(self.G)

    @property
    def p(self):
        return len(self.h)


def stage(S):
    """Relative degrees, A, b of the system S (exact)."""
    degrees, A, b = [], [], []
    for i, hi in enumerate(S.h):
        e = hi
        for k in range(S.n + 1):
            row = [canon(lie(e, Gj, S.zs)) for Gj in S.G]
            if not all(is_zero(a, S.zs, "row %d, k = %d" % (i, k)) for a in row):
                degrees.append(k + 1)
                A.append(row)
                b.append(canon(lie(e, S.F, S.zs)))
                break
            e = canon(lie(e, S.F, S.zs))
        else:
            raise RuntimeError("output %d is reached by no input (not right-invertible)" % i)
    return degrees, A, b


def plan(S, A):
    m, p = S.m, S.p
    rows = []
    for i in range(p):
        trial = rows + [i]
        if rank([A[a] for a in trial], S.zs, "pivot rows") > len(rows):
            rows = trial
    cols = []
    for j in range(m):
        trial = cols + [j]
        if len(cols) < len(rows) and \
                rank([[A[a][c] for c in trial] for a in rows], S.zs, "pivot columns") > len(cols):
            cols = trial
    others = [j for j in range(m) if j not in cols]
    outs = [i for i in range(p) if i not in rows]
    return rows, cols, others, outs


def extension_step(S, step, A, b, rows, cols, others, outs):
    """The extended system of one step, and its integrated slots."""
    n, m, rho = S.n, S.m, len(rows)
    A_IJ = sp.Matrix([[A[i][j] for j in cols] for i in rows])
    inv = A_IJ.inv(method="LU").applyfunc(canon)
    alpha = [sp.Integer(0)] * m
    beta = [[sp.Integer(0)] * m for _ in range(m)]  # beta[row j][slot]
    aJ = inv * sp.Matrix([-b[i] for i in rows])
    for c, j in enumerate(cols):
        alpha[j] = canon(aJ[c])
    for s in range(rho):
        for c, j in enumerate(cols):
            beta[j][s] = inv[c, s]
    for k, uk in enumerate(others):
        col = inv * sp.Matrix([-A[i][uk] for i in rows])
        for c, j in enumerate(cols):
            beta[j][rho + k] = canon(col[c])
        beta[uk][rho + k] = sp.Integer(1)
    Cm = (sp.Matrix([[A[o][j] for j in cols] for o in outs]) * inv).applyfunc(canon) \
        if outs else sp.zeros(0, rho)
    integrated = [s for s in range(rho)
                  if any(not is_zero(Cm[o, s], S.zs, "C") for o in range(len(outs)))]
    new_names = ["xi%d_%d" % (step, s + 1) for s in integrated]
    xis = [sp.Symbol(nm, real=True) for nm in new_names]

    def Gbeta(s):
        return [sp.Add(*[S.G[j][c] * beta[j][s] for j in range(m)]) for c in range(n)]

    F = [S.F[c] + sp.Add(*[S.G[j][c] * alpha[j] for j in range(m)]) for c in range(n)]
    for q, s in enumerate(integrated):
        col = Gbeta(s)
        F = [F[c] + col[c] * xis[q] for c in range(n)]
    F = [canon(e) for e in F] + [sp.Integer(0)] * len(xis)
    G = []
    for s in range(m):
        if s in integrated:
            q = integrated.index(s)
            G.append([sp.Integer(0)] * n + [sp.Integer(1 if k == q else 0)
                                            for k in range(len(xis))])
        else:
            G.append([canon(e) for e in Gbeta(s)] + [sp.Integer(0)] * len(xis))
    ext = System(S.names + new_names, F, G, S.h)
    assert ext.zs[:n] == S.zs and ext.zs[n:] == xis
    return ext, integrated, new_names


def run(S0, max_steps=20):
    S, steps = S0, []
    for step in range(1, max_steps + 2):
        degrees, A, b = stage(S)
        rk = rank(A, S.zs, "rank A")
        if rk == S.m:
            return S, steps, degrees, A, b, rk
        if step > max_steps:
            raise RuntimeError("no decoupling after %d steps" % max_steps)
        rows, cols, others, outs = plan(S, A)
        S, integrated, new_names = extension_step(S, step, A, b, rows, cols, others, outs)
        steps.append({"step": step, "relative_degrees": degrees, "rank": rk,
                      "A_symbolic": [[str(e) for e in row] for row in A],
                      "b_symbolic": [str(e) for e in b],
                      "pivot_rows": rows, "pivot_columns": cols, "other_columns": others,
                      "integrated_slots": integrated, "new_states": new_names})
        print("    step %d: r = %s, rank %d, I = %s, J = %s, K = %s, integrated slots %s"
              % (step, degrees, rk, rows, cols, others, integrated))


# --------------------------------------------------------------------------
# Systems
# --------------------------------------------------------------------------


def chained(n):
    names = ["x%d" % (i + 1) for i in range(n)]
    xs = sp.symbols(" ".join(names), real=True)
    g1 = [1, 0] + [xs[i - 1] for i in range(2, n)]  # component i (0-based) is x_{i-1}, i >= 2
    g2 = [1 if i == 1 else 0 for i in range(n)]
    desc = ("chained form, n = %d: x1' = u1, x2' = u2, x_i' = x_{i-1} u1 (i = 3..%d); f = 0, "
            "g1 = (%s), g2 = e2; y = (x1, x%d)"
            % (n, n, ", ".join(str(e) for e in g1), n))
    return System(names, [0] * n, [g1, g2], [xs[0], xs[n - 1]]), desc


def three_input():
    names = ["x1", "x2", "x3", "x4", "x5"]
    x1, x2, x3, x4, x5 = sp.symbols(" ".join(names), real=True)
    G = [[1, 0, 0, x2, x3], [0, 1, 0, 0, 0], [0, 0, 1, 0, 0]]
    desc = ("three inputs: x1' = u1, x2' = u2, x3' = u3, x4' = x2 u1, x5' = x3 u1; f = 0; "
            "y = (x1, x4, x5)")
    return System(names, [0] * 5, G, [x1, x4, x5]), desc


def robot_center():
    names = ["x1", "x2", "theta1", "theta2", "eta1", "eta2"]
    x1, x2, th1, th2, e1, e2 = sp.symbols(" ".join(names), real=True)
    c, cb = R(1, 10), R(3, 40)
    phi = c * (th1 - th2)
    f = [cb * sp.cos(phi) * (e1 + e2), cb * sp.sin(phi) * (e1 + e2), e1, e2, 0, 0]
    G = [[0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]]
    return System(names, f, G, [x1, x2])


def points(nz):
    return [[R((-1 if (c + k) % 3 == 1 else 1) * (2 * c + 3 + 5 * k), 64) for c in range(nz)]
            for k in range(3)]


# --------------------------------------------------------------------------
# Plain mpmath redo (no SymPy): nested central differences
# --------------------------------------------------------------------------

FD_DPS = 300
FD_TOL = mpmath.mpf(10) ** -30
FD_NONZERO = mpmath.mpf(10) ** -25


class Plain:
    """A control-affine system as plain Python functions of an mpmath state list."""

    def __init__(self, n, m, p, F, G, h):
        self.n, self.m, self.p = n, m, p
        self._F, self._G, self.h = F, G, h
        self._cF, self._cG = {}, {}

    def F(self, z):
        key = tuple(z)
        v = self._cF.get(key)
        if v is None:
            v = self._cF[key] = self._F(z)
        return v

    def G(self, z):
        key = tuple(z)
        v = self._cG.get(key)
        if v is None:
            v = self._cG[key] = self._G(z)
        return v


def fd_lie(phi, field, t):
    def d(z):
        v = field(z)
        zp = [a + t * c for a, c in zip(z, v)]
        zm = [a - t * c for a, c in zip(z, v)]
        return [(a - c) / (2 * t) for a, c in zip(phi(zp), phi(zm))]
    return d


def plain_lf(P, k, t):
    """z -> (L_F^k h_i)_i."""
    fun = P.h
    for _ in range(k):
        fun = fd_lie(fun, P.F, t)
    return fun


def plain_rows(P, degrees, which, z, t, need_b=True):
    """A rows and b entries for the outputs `which` at z."""
    A, b = {}, {}
    for r in sorted(set(degrees[i] for i in which)):
        base = plain_lf(P, r - 1, t)
        cols = [fd_lie(base, (lambda zz, j=j: P.G(zz)[j]), t)(z) for j in range(P.m)]
        lb = fd_lie(base, P.F, t)(z) if need_b else None
        for i in which:
            if degrees[i] == r:
                A[i] = [cols[j][i] for j in range(P.m)]
                if need_b:
                    b[i] = lb[i]
    return A, b


def plain_det(M):
    M = [list(r) for r in M]
    return mpmath.det(mpmath.matrix(M)) if M else mpmath.mpf(1)


def plain_rank(M):
    from itertools import combinations
    rows, cols = len(M), (len(M[0]) if M else 0)
    for r in range(min(rows, cols), 0, -1):
        for ri in combinations(range(rows), r):
            for ci in combinations(range(cols), r):
                if abs(plain_det([[M[a][b] for b in ci] for a in ri])) > FD_NONZERO:
                    return r
    return 0


def plain_stage(P, z, t):
    degrees = []
    for i in range(P.p):
        for k in range(P.n + 1):
            base = plain_lf(P, k, t)
            row = [fd_lie(base, (lambda zz, j=j: P.G(zz)[j]), t)(z)[i] for j in range(P.m)]
            if max(abs(a) for a in row) > FD_NONZERO:
                degrees.append(k + 1)
                break
        else:
            raise RuntimeError("plain: output %d unreachable" % i)
    A, b = plain_rows(P, degrees, list(range(P.p)), z, t)
    return degrees, [A[i] for i in range(P.p)], [b[i] for i in range(P.p)]


def plain_step(P, degrees, A, t):
    """Plan at the stage's point and build the extended plain system."""
    m, p, n = P.m, P.p, P.n
    rows = []
    for i in range(p):
        if plain_rank([A[a] for a in rows + [i]]) > len(rows):
            rows.append(i)
    cols = []
    for j in range(m):
        if len(cols) < len(rows) and \
                plain_rank([[A[a][c] for c in cols + [j]] for a in rows]) > len(cols):
            cols.append(j)
    others = [j for j in range(m) if j not in cols]
    outs = [i for i in range(p) if i not in rows]
    rho = len(rows)
    inv = mpmath.inverse(mpmath.matrix([[A[i][j] for j in cols] for i in rows]))
    integrated = [s for s in range(rho)
                  if any(abs(mpmath.fsum(A[o][cols[c]] * inv[c, s] for c in range(rho)))
                         > FD_NONZERO for o in outs)]

    def feedback(x):
        Ax, bx = plain_rows(P, degrees, rows, x, t)
        inv = mpmath.inverse(mpmath.matrix([[Ax[i][j] for j in cols] for i in rows]))
        alpha = [mpmath.mpf(0)] * m
        beta = [[mpmath.mpf(0)] * m for _ in range(m)]
        for c, j in enumerate(cols):
            alpha[j] = -mpmath.fsum(inv[c, r] * bx[i] for r, i in enumerate(rows))
            for s in range(rho):
                beta[j][s] = inv[c, s]
            for k, uk in enumerate(others):
                beta[j][rho + k] = -mpmath.fsum(inv[c, r] * Ax[i][uk] for r, i in enumerate(rows))
        for k, uk in enumerate(others):
            beta[uk][rho + k] = mpmath.mpf(1)
        return alpha, beta

    nq = len(integrated)

    def F(z):
        x, xi = z[:n], z[n:]
        alpha, beta = feedback(x)
        w = [mpmath.mpf(0)] * m
        for q, s in enumerate(integrated):
            w[s] = xi[q]
        u = [alpha[j] + mpmath.fsum(beta[j][s] * w[s] for s in range(m)) for j in range(m)]
        fx, gx = P.F(x), P.G(x)
        return [fx[c] + mpmath.fsum(gx[j][c] * u[j] for j in range(m)) for c in range(n)] \
            + [mpmath.mpf(0)] * nq

    def G(z):
        x = z[:n]
        _, beta = feedback(x)
        gx = P.G(x)
        out = []
        for s in range(m):
            if s in integrated:
                q = integrated.index(s)
                out.append([mpmath.mpf(0)] * n + [mpmath.mpf(1 if k == q else 0)
                                                  for k in range(nq)])
            else:
                out.append([mpmath.fsum(gx[j][c] * beta[j][s] for j in range(m))
                            for c in range(n)] + [mpmath.mpf(0)] * nq)
        return out

    ext = Plain(n + nq, m, p, F, G, lambda z: P.h(z[:n]))
    return ext, {"rows": rows, "cols": cols, "others": others, "integrated": integrated}


def plain_base(name):
    mp = mpmath
    if name.startswith("chained_"):
        n = int(name.split("_")[1])

        def G(x):
            return [[mp.mpf(1), mp.mpf(0)] + [x[i - 1] for i in range(2, n)],
                    [mp.mpf(1 if i == 1 else 0) for i in range(n)]]
        return Plain(n, 2, 2, lambda x: [mp.mpf(0)] * n, G, lambda x: [x[0], x[n - 1]])
    if name == "three_input":
        def G(x):
            o, i = mp.mpf(0), mp.mpf(1)
            return [[i, o, o, x[1], x[2]], [o, i, o, o, o], [o, o, i, o, o]]
        return Plain(5, 3, 3, lambda x: [mp.mpf(0)] * 5, G, lambda x: [x[0], x[3], x[4]])
    raise KeyError(name)


def fd_check(name, record, syms, final):
    """Redo the whole algorithm in plain mpmath at each point; compare."""
    t0 = time.time()
    F_s, G_s, A_s, b_s, det_s = final
    worst = mpmath.mpf(0)
    with mpmath.workdps(FD_DPS):
        t = mpmath.mpf(10) ** -20
        for k, pt in enumerate(record["_points"]):
            z0 = [mpmath.mpf(v.p) / v.q for v in pt]
            P = plain_base(name)
            for st in record["steps"]:
                degrees, A, _ = plain_stage(P, z0[:P.n], t)
                P, pl = plain_step(P, degrees, A, t)
                got = {"relative_degrees": degrees, "rank": plain_rank(A),
                       "pivot_rows": pl["rows"], "pivot_columns": pl["cols"],
                       "integrated_slots": pl["integrated"]}
                want = {key: st[key] for key in got}
                if got != want:
                    raise RuntimeError("plain %s, point %d, step %d: %s != %s"
                                       % (name, k, st["step"], got, want))
            degrees, A, b = plain_stage(P, z0, t)
            if degrees != record["final_relative_degrees"] or plain_rank(A) != P.m:
                raise RuntimeError("plain %s: final degrees %s" % (name, degrees))
            env = {s: v for s, v in zip(syms, z0)}
            memo = {}

            def ref(e):
                return _mp_eval(sp.sympify(e), env, memo)
            pairs = {
                "F": (P.F(z0), [ref(e) for e in F_s]),
                "G": ([c for col in P.G(z0) for c in col], [ref(e) for col in G_s for e in col]),
                "A": ([a for row in A for a in row], [ref(e) for row in A_s for e in row]),
                "b": (b, [ref(e) for e in b_s]),
                "det": ([plain_det(A)], [ref(det_s)]),
            }
            for key, (fdv, rv) in pairs.items():
                scale = max(abs(v) for v in rv) or mpmath.mpf(1)
                err = max(abs(a - c) for a, c in zip(fdv, rv)) / scale
                worst = max(worst, err)
                if err > FD_TOL:
                    raise RuntimeError("plain %s, point %d: %s differs by %s"
                                       % (name, k, key, mpmath.nstr(err, 3)))
    print("    plain mpmath (%d digits, t = 1e-20): steps, final r, F, G, A, b, det at the 3 "
          "points agree, max rel. error %s (%.1f s)"
          % (FD_DPS, mpmath.nstr(worst, 3), time.time() - t0))
    return worst


# --------------------------------------------------------------------------
# Driver
# --------------------------------------------------------------------------


def derive(name, S0, desc):
    t0 = time.time()
    print("  %s (n = %d, m = %d, p = %d)" % (name, S0.n, S0.m, S0.p))
    S, steps, degrees, A, b, rk = run(S0)
    Am = sp.Matrix(A)
    det = canon(Am.det(method="berkowitz"))
    det_f = sp.factor(det)
    total = sum(degrees)
    pts = points(S.n)
    last = steps[-1]["step"] if steps else 0
    rec = {
        "description": desc,
        "n": S0.n, "m": S0.m, "p": S0.p,
        "steps": steps,
        "num_steps": len(steps),
        "num_integrators": S.n - S0.n,
        "outcome": "decoupled",
        "final_n": S.n,
        "final_relative_degrees": degrees,
        "final_rank": rk,
        "sum_relative_degrees": total,
        "fully_linearized": total == S.n,
        "states": S.names,
        "inputs": ["v%d_%d" % (last, k + 1) for k in range(S.m)] if steps
        else ["u%d" % (k + 1) for k in range(S.m)],
        "points": [[float(v) for v in pt] for pt in pts],
        "points_exact": [[str(v) for v in pt] for pt in pts],
        "F_symbolic": [str(e) for e in S.F],
        "G_symbolic": [[str(e) for e in Gj] for Gj in S.G],
        "h_symbolic": [str(e) for e in S.h],
        "A_symbolic": [[str(e) for e in row] for row in A],
        "b_symbolic": [str(e) for e in b],
        "det_symbolic": str(det),
        "det_factored": str(det_f),
        "det_factors": [[str(base), int(e)] for base, e in sp.factor_list(det)[1]],
        "det_constant": str(sp.factor_list(det)[0]),
        "F": [evaluate(S.F, S.zs, pt) for pt in pts],
        "G": [evaluate(S.G, S.zs, pt) for pt in pts],
        "A": [evaluate(A, S.zs, pt) for pt in pts],
        "b": [evaluate(b, S.zs, pt) for pt in pts],
        "det": [evaluate(det, S.zs, pt) for pt in pts],
    }
    assert all(float(v) == f for pt, fp in zip(pts, rec["points"]) for v, f in zip(pt, fp))
    print("    final r = %s (sum %d, dim z = %d), det A = %s  (%.1f s)"
          % (degrees, total, S.n, det_f, time.time() - t0))
    return rec, S, (S.F, S.G, A, b, det), pts


def check_chained(n, rec, S):
    """The expected structure of the chained form's extension."""
    ok = (rec["num_steps"] == n - 2 and rec["num_integrators"] == n - 2
          and rec["final_relative_degrees"] == [n - 1, n - 1]
          and rec["fully_linearized"] and rec["sum_relative_degrees"] == 2 * n - 2
          and all(st["integrated_slots"] == [0] and st["pivot_rows"] == [0]
                  and st["pivot_columns"] == [0] and st["rank"] == 1
                  and st["relative_degrees"] == [st["step"], st["step"]]
                  for st in rec["steps"])
          and rec["states"][n:] == ["xi%d_1" % k for k in range(1, n - 1)])
    xi = S.zs[n]
    det_ok = sp.expand(sp.sympify(rec["det_symbolic"], locals={s.name: s for s in S.zs})
                       - xi ** (n - 2)) == 0
    if not (ok and det_ok):
        raise RuntimeError("chained_%d: unexpected structure %s" % (n, rec["steps"]))
    print("    expected: n - 2 = %d steps, integrators on slot 0, r = (%d, %d), "
          "det = %s^%d  ok" % (n - 2, n - 1, n - 1, xi, n - 2))


def robot_check():
    """The generic rule on system (30), centre output, against extension.json Part B."""
    print("  robot_kin_center (the rule against derive_extension.py Part B)")
    t0 = time.time()
    S, steps, degrees, A, b, rk = run(robot_center())
    with open(EXTENSION) as fh:
        gen = json.load(fh)["generic"]
    from derive_extension import XIS
    pts = [list(p) + [xi] for p, xi in zip(robot_points(), XIS)]
    det = sp.simplify(sp.Matrix(A).det())
    ours = {"F": [evaluate(S.F, S.zs, pt) for pt in pts],
            "G1": [evaluate(S.G[0], S.zs, pt) for pt in pts],
            "G2": [evaluate(S.G[1], S.zs, pt) for pt in pts],
            "A_ext": [evaluate(A, S.zs, pt) for pt in pts],
            "b_ext": [evaluate(b, S.zs, pt) for pt in pts],
            "det_A_ext": [evaluate(det, S.zs, pt) for pt in pts]}

    def flat(t):
        return [a for s in t for a in flat(s)] if isinstance(t, list) else [t]
    worst = 0.0
    for key, val in ours.items():
        a, c = flat(val), flat(gen[key])
        scale = max(abs(v) for v in c)
        worst = max(worst, max(abs(x - y) for x, y in zip(a, c)) / scale)
    structure = (len(steps) == 1 and steps[0]["relative_degrees"] == [2, 2]
                 and steps[0]["rank"] == 1 and steps[0]["pivot_rows"] == [0]
                 and steps[0]["pivot_columns"] == [0] and steps[0]["integrated_slots"] == [0]
                 and degrees == gen["relative_degrees"] == [3, 3])
    if not structure or worst > 1e-15:
        raise RuntimeError("robot check fails: %s, %s, %g" % (steps, degrees, worst))
    print("    F, G1, G2, A_ext, b_ext, det at extension.json's points: max rel. difference "
          "%.3g  ok (%.1f s)" % (worst, time.time() - t0))
    return {"note": "the generic rule of this script run on system (30) with the centre "
                    "output (c = 1/10, cb = 3/40) reproduces extension.json generic: the step, "
                    "the final degrees and F, G1, G2, A_ext, b_ext, det_A_ext at its points",
            "steps": steps, "final_relative_degrees": degrees,
            "states": S.names, "max_rel_difference_to_extension_json": worst,
            "reproduces_extension_json_generic": True}


def main():
    t0 = time.time()
    systems, fd = {}, {}
    print("Symbolic derivation")
    cases = [("chained_%d" % n,) + chained(n) for n in CHAINED_NS]
    cases.append(("three_input",) + three_input())
    finals = {}
    for name, S0, desc in cases:
        rec, S, final, pts = derive(name, S0, desc)
        if name.startswith("chained_"):
            check_chained(S0.n, rec, S)
        else:
            ok = (rec["num_steps"] == 1 and rec["final_relative_degrees"] == [2, 2, 2]
                  and rec["steps"][0]["integrated_slots"] == [0] and rec["fully_linearized"]
                  and sp.expand(sp.sympify(rec["det_symbolic"], locals={"xi1_1": S.zs[5]})
                                - S.zs[5] ** 2) == 0)
            if not ok:
                raise RuntimeError("three_input: unexpected structure")
            print("    expected: one step, integrator on slot 0, r = (2, 2, 2), "
                  "det = xi1_1^2  ok")
        systems[name] = rec
        finals[name] = (S, final, pts)
    robot = robot_check()
    print("Independent check (plain mpmath, no SymPy)")
    for name in FD_SYSTEMS:
        S, final, pts = finals[name]
        rec = dict(systems[name], _points=pts)
        print("  %s" % name)
        fd[name] = mpmath.nstr(fd_check(name, rec, S.zs, final), 2)
    doc = {
        "generator": "tests/reference/derive_chained_extension.py (SymPy %s, 60/100-digit "
                     "evaluation)" % sp.__version__,
        "conventions": CONVENTIONS,
        "point_rule": POINT_RULE,
        "systems": systems,
        "robot_check": robot,
        "fd_check": {
            "note": "the algorithm redone in plain mpmath at %d digits (nested central "
                    "differences, t = 1e-20, feedback solved numerically at every evaluation "
                    "point): the steps match and the final F, G, A, b, det agree at the 3 "
                    "points to the relative error given (tolerance 1e-30)" % FD_DPS,
            "max_rel_error": fd,
        },
    }
    text = json.dumps(doc, indent=1, sort_keys=True) + "\n"
    with open(OUT, "w") as fh:
        fh.write(text)
    print("wrote %s (sha256 %s) in %.1f s"
          % (os.path.relpath(OUT), hashlib.sha256(text.encode()).hexdigest()[:16],
             time.time() - t0))


if __name__ == "__main__":
    main()
