//! The LU factorization of a solve node's matrix, on `f64` or on any num-dual number.

use num_dual::DualNum;

/// Gaussian elimination with partial pivoting on the real parts of the n×n row-major `a`,
/// in place: the multipliers below the diagonal (at the positions the rows had when they were
/// computed), U on and above it, and the pivot row of step `col` in `pivots[col]`. The
/// factorization of every solve node, in evaluation ([`crate::eval()`]) and in Taylor
/// propagation ([`crate::taylor`]), so that both choose the same pivots.
pub(crate) fn lu_factor<C: DualNum<Primitive = f64> + Copy>(
    n: usize,
    a: &mut [C],
    pivots: &mut [usize],
) {
    for col in 0..n {
        let pivot = (col..n)
            .max_by(|&i, &j| {
                a[i * n + col]
                    .re()
                    .abs()
                    .total_cmp(&a[j * n + col].re().abs())
            })
            .unwrap_or(col);
        pivots[col] = pivot;
        if pivot != col {
            for k in col..n {
                a.swap(col * n + k, pivot * n + k);
            }
        }
        let d = a[col * n + col];
        for row in col + 1..n {
            let factor = a[row * n + col] / d;
            for k in col + 1..n {
                let t = a[col * n + k];
                a[row * n + k] -= factor * t;
            }
            a[row * n + col] = factor;
        }
    }
}

/// Solves A X = B in place (B n×r row-major, X overwrites it) with the factors of
/// [`lu_factor`]: the row swaps and eliminations step by step, then back substitution.
pub(crate) fn lu_solve<C: DualNum<Primitive = f64> + Copy>(
    n: usize,
    r: usize,
    a: &[C],
    pivots: &[usize],
    b: &mut [C],
) {
    for col in 0..n {
        let pivot = pivots[col];
        if pivot != col {
            for k in 0..r {
                b.swap(col * r + k, pivot * r + k);
            }
        }
        for row in col + 1..n {
            let factor = a[row * n + col];
            for k in 0..r {
                let t = b[col * r + k];
                b[row * r + k] -= factor * t;
            }
        }
    }
    for col in (0..n).rev() {
        let d = a[col * n + col];
        for k in 0..r {
            let mut s = b[col * r + k];
            for j in col + 1..n {
                s -= a[col * n + j] * b[j * r + k];
            }
            b[col * r + k] = s / d;
        }
    }
}
