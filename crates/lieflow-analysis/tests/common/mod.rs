//! What the invariance tests share.

use lieflow_core::SplitMix64;
use nalgebra::DMatrix;

/// A random orthogonal n × n matrix: the Q factor of a matrix of uniform entries in [−1, 1].
pub fn random_rotation(n: usize, seed: u64) -> DMatrix<f64> {
    let mut rng = SplitMix64::new(seed);
    let a = DMatrix::from_fn(n, n, |_, _| 2.0 * rng.next_unit() - 1.0);
    a.qr().q()
}
