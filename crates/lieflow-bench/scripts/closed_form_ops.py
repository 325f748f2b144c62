#!/usr/bin/env python3
"""How much arithmetic SymPy's closed forms leave for W2 and W3, on both models.

Run (from the repository root):

    python3 crates/lieflow-bench/scripts/closed_form_ops.py

SymPy is the fastest other tool on W2 dyn (532 ns per point) and W3 (22-31 ns), and
its figures come from expressions it simplified once (WORKLOADS.md §4): Sᵀ M S is the
constant matrix of the closed form (cos² φ + sin² φ = 1), so the dynamics' g is constant
and f's last two components are quadratic forms in η. lieflow records §4's matrix
formulas literally, as §4 asks of every tool but SymPy, and no numerical recording can
fold that identity. This script builds §4's model with exact parameters, simplifies it
as SymPy's route does, differentiates, and counts the operations of the common-
subexpression-eliminated result (the expressions lambdify evaluates), so that
docs/performance.md can set them beside lieflow's instruction counts.

The counts are SymPy's `count_ops` over the CSE'd assignments and results: every
+, -, *, /, power and function call is one operation. An instruction of lieflow's
programs is one such operation, or two to five of them where products are fused into
a sum, so its instruction counts understate its arithmetic. Deterministic: the same
output on every run.
"""

from sympy import (Matrix, Rational, cos, count_ops, cse, expand, sin, symbols,
                   trigsimp, zeros)

b, d, r = Rational(3, 4), Rational(3, 10), Rational(3, 20)
m_c, m_w = 30, 1
I_c, I_w, I_m = Rational(125, 8), Rational(1, 200), Rational(1, 400)
L = Rational(1, 2)
c, cb = r / (2 * b), r / 2
m = m_c + 2 * m_w
Ic2 = (I_c + 2 * m_w * b**2 + 2 * I_m) * c**2
a, mcd = m_c * d * c, m_c * d

x = Matrix(symbols("x1 x2 th1 th2 eta1 eta2"))
phi = c * (x[2] - x[3])
eta = Matrix([x[4], x[5]])


def kinematics():
    """f and g of §3: the model SymPy and lieflow both evaluate as written."""
    s = eta[0] + eta[1]
    f = Matrix([cb * cos(phi) * s, cb * sin(phi) * s, eta[0], eta[1], 0, 0])
    g = [Matrix([0, 0, 0, 0, 1, 0]), Matrix([0, 0, 0, 0, 0, 1])]
    return f, g


def dynamics():
    """f and g of §4, with Sᵀ M S and the right-hand side simplified."""
    cp, sp = cos(phi), sin(phi)
    S = Matrix([[cb * cp, cb * cp], [cb * sp, cb * sp], [1, 0], [0, 1]])
    M = Matrix([[m, 0, -a * sp, a * sp],
                [0, m, a * cp, -a * cp],
                [-a * sp, a * cp, Ic2 + I_w, -Ic2],
                [a * sp, -a * cp, -Ic2, Ic2 + I_w]])
    phid = c * (eta[0] - eta[1])
    Sd = Matrix([[-cb * sp * phid, -cb * sp * phid], [cb * cp * phid, cb * cp * phid],
                 [0, 0], [0, 0]])
    V = Matrix([-mcd * phid**2 * cp, -mcd * phid**2 * sp, 0, 0])
    SMS = (S.T * M * S).applyfunc(trigsimp)
    rhs = (S.T * M * (Sd * eta) + S.T * V).applyfunc(lambda e: expand(trigsimp(e)))
    assert not SMS.free_symbols, "the closed form's Sᵀ M S is constant"
    Minv = SMS.inv().applyfunc(trigsimp)
    f = Matrix.vstack(S * eta, (-Minv * rhs).applyfunc(expand))
    g = [Matrix.vstack(zeros(4, 1), Minv[:, j]) for j in range(2)]
    assert not any(gj.free_symbols for gj in g), "so g is constant"
    return f, g


def bracket(v, w):
    """[v, w] = (∂w/∂x) v − (∂v/∂x) w, the paper's convention."""
    return (w.jacobian(x) * v - v.jacobian(x) * w).applyfunc(expand)


def operations(exprs):
    """Operations of the CSE'd assignments and results, and how many assignments."""
    assignments, results = cse(exprs)
    count = sum(count_ops(e) for _, e in assignments) + sum(count_ops(e) for e in results)
    return count, len(assignments)


def main():
    outputs = {
        "center": Matrix([x[0], x[1]]),
        "look": Matrix([x[0] + L * cos(phi), x[1] + L * sin(phi)]),
    }
    for model, (f, g) in (("kin", kinematics()), ("dyn", dynamics())):
        ads = []
        for gj in g:
            v = gj
            for _ in range(4):
                v = bracket(f, v)
                ads.extend(v)
        ops, subs = operations(ads)
        print(f"W2 {model}, ad_f^1..4 g (48 values): {ops} operations ({subs} subexpressions)")
        for name, h in outputs.items():
            lfh = (h.jacobian(x) * f).applyfunc(expand)
            A = Matrix(2, 2, lambda i, j: expand((Matrix([lfh[i]]).jacobian(x) * g[j])[0]))
            det = expand(A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0])
            ops, subs = operations(list(A) + [det])
            print(f"W3 {model} {name}, A and det A (5 values): {ops} operations ({subs} subexpressions)")


if __name__ == "__main__":
    main()
