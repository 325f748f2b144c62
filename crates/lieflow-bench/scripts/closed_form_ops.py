#!/usr/bin/env python3
"""How much arithmetic SymPy's closed forms leave for W2 and W3, on both models.

Run (from the repository root):

    python3 crates/lieflow-bench/scripts/closed_form_ops.py

SymPy is the fastest other tool on W2 dyn (532 ns per point) and W3 (22-31 ns), and
its figures come from expressions it simplified once (WORKLOADS.md §4): Sᵀ M S is the
constant matrix of the closed form (cos² φ + sin² φ = 1), so the dynamics' g is constant
and f's last two components are quadratic forms in η. lieflow records §4's matrix
formulas literally, as §4 asks of every tool but SymPy, and no numerical recording can
fold that identity. This script takes §3's and §4's models, with exact parameters, from
the reference script tests/reference/derive_analysis.py, simplifies the dynamics as
SymPy's route does, differentiates, and counts the operations of the common-
subexpression-eliminated result (the expressions lambdify evaluates), so that
docs/performance.md can set them beside lieflow's instruction counts.

The counts are SymPy's `count_ops` over the CSE'd assignments and results: every
+, -, *, /, power and function call is one operation. An instruction of lieflow's
programs is one such operation, or two to five of them where products are fused into
a sum, so its instruction counts understate its arithmetic. Deterministic: the same
output on every run.
"""

import os
import sys

from sympy import Matrix, count_ops, cse, expand, trigsimp

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..",
                                "tests", "reference"))
from derive_analysis import (RB, RB_c, RB_cb, ROBOT_STATES, robot_dyn_literal,  # noqa: E402
                             robot_kin_fields, sym)
from derive_core import bracket, lie  # noqa: E402

x = sym(ROBOT_STATES)


def dynamics():
    """f and g of §4 (`robot_dyn_literal`), with Sᵀ M S and the right-hand side simplified."""
    S, M, Sd, V, _ = robot_dyn_literal(x, RB)
    eta = Matrix(x[4:])
    SMS = (S.T * M * S).applyfunc(trigsimp)
    rhs = (S.T * M * (Sd * eta) + S.T * V).applyfunc(lambda e: expand(trigsimp(e)))
    assert not SMS.free_symbols, "the closed form's Sᵀ M S is constant"
    Minv = SMS.inv().applyfunc(trigsimp)
    f = list(S * eta) + list((-Minv * rhs).applyfunc(expand))
    g = [[0, 0, 0, 0, Minv[0, j], Minv[1, j]] for j in range(2)]
    assert not any(Matrix(gj).free_symbols for gj in g), "so g is constant"
    return f, g


def operations(exprs):
    """Operations of the CSE'd assignments and results, and how many assignments."""
    assignments, results = cse(exprs)
    count = sum(count_ops(e) for _, e in assignments) + sum(count_ops(e) for e in results)
    return count, len(assignments)


def main():
    kin_f, kin_g, h_center, h_look, _ = robot_kin_fields(x, RB_c, RB_cb, RB["L"])
    outputs = {"center": h_center, "look": h_look}
    for model, (f, g) in (("kin", (kin_f, kin_g)), ("dyn", dynamics())):
        ads = []
        for gj in g:
            v = gj
            for _ in range(4):
                v = [expand(e) for e in bracket(f, v, x)]
                ads.extend(v)
        ops, subs = operations(ads)
        print(f"W2 {model}, ad_f^1..4 g (48 values): {ops} operations ({subs} subexpressions)")
        for name, h in outputs.items():
            A = Matrix(2, 2, lambda i, j: expand(lie(lie(h[i], f, x), g[j], x)))
            det = expand(A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0])
            ops, subs = operations(list(A) + [det])
            print(f"W3 {model} {name}, A and det A (5 values): {ops} operations ({subs} subexpressions)")


if __name__ == "__main__":
    main()
