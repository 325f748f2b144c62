//! The seeded point sets of `WORKLOADS.md` §7, drawn with lieflow's [`SplitMix64`].

use lieflow_core::SplitMix64;

/// Points stored row-major: point `i` is `data[i * n..(i + 1) * n]`.
#[derive(Debug, Clone)]
pub struct PointSet {
    /// The dimension of each point.
    pub n: usize,
    /// The coordinates, point by point.
    pub data: Vec<f64>,
}

impl PointSet {
    /// `count` points from the box [lo, hi] with the SplitMix64 stream of `seed`, drawn
    /// component by component: x = lo + (hi − lo)·u.
    pub fn draw(seed: u64, lo: &[f64], hi: &[f64], count: usize) -> Self {
        let n = lo.len();
        let mut rng = SplitMix64::new(seed);
        let mut data = Vec::with_capacity(count * n);
        for _ in 0..count {
            for (&l, &h) in lo.iter().zip(hi) {
                data.push(l + (h - l) * rng.next_unit());
            }
        }
        Self { n, data }
    }

    /// The robot set: seed 20240601, 6 states, `count` points.
    pub fn robot(count: usize) -> Self {
        Self::draw(
            20_240_601,
            &[-1.0, -1.0, -10.0, -10.0, -2.0, -2.0],
            &[1.0, 1.0, 10.0, 10.0, 2.0, 2.0],
            count,
        )
    }

    /// The family set of dimension n: seed 1000000 + n, the cube [−1, 1]ⁿ.
    pub fn family(n: usize, count: usize) -> Self {
        Self::draw(1_000_000 + n as u64, &vec![-1.0; n], &vec![1.0; n], count)
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.data.len().checked_div(self.n).unwrap_or(0)
    }

    /// Point `i`.
    pub fn point(&self, i: usize) -> &[f64] {
        &self.data[i * self.n..(i + 1) * self.n]
    }

    /// The first `count` points.
    pub fn head(&self, count: usize) -> Self {
        Self {
            n: self.n,
            data: self.data[..count.min(self.len()) * self.n].to_vec(),
        }
    }
}
