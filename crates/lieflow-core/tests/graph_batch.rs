//! The tables of a runtime [`System`] compiled from its graph ([`GraphBatch`], and the batch
//! functions `System::lie_derivatives_batch`, `mixed_lie_derivatives_batch`, `ad_batch`)
//! against the single-point functions of the system at every point: the same values, the same
//! errors, and a point-by-point fallback where the table has no graph valid everywhere.

use lieflow_core::graph::Id;
use lieflow_core::{
    ControlAffine, Domain, GraphBatch, LieError, Scalar, Signature, SplitMix64, System,
};

mod common;
use common::{assert_close, elementary_terms};

type Result<T> = lieflow_core::Result<T>;

/// Which drift a [`Model`] has.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    /// Every elementary function the graph has, sin and cos of the same value, constants on
    /// either side, constant components: compiled.
    Smooth,
    /// [`Kind::Smooth`] plus |a − b|: the sweep takes the sign of a − b at each point, so the
    /// L_f^k h and L_g L_f^k h tables have no Taylor-route graph, and compile on the
    /// forward-mode route (|u| is a node, its tangent (u/|u|)·du).
    Abs,
    /// [`Kind::Smooth`] plus a branch on a > b: the graph holds only on one side, so every
    /// table goes point by point (the system records the model again on the other side).
    Branch,
}

/// A system on ℝ³ with two inputs and two outputs.
struct Model {
    signature: Signature,
    kind: Kind,
}

impl Model {
    fn new(kind: Kind) -> Result<Self> {
        let domain = Domain::cube(3, 1.0)?;
        let signature =
            Signature::new("model", &["a", "b", "c"], &["u", "v"], &["y", "z"], domain)?;
        Ok(Self { signature, kind })
    }
}

impl ControlAffine for Model {
    fn signature(&self) -> &Signature {
        &self.signature
    }

    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        let (a, b, c) = (x[0], x[1], x[2]);
        let [s, e, l, r] = elementary_terms(a, b, c);
        let t = (a * 0.4).asin() + (b * 0.3).acos() + c.atan() + c.asinh() - (c * c + 2.0).acosh()
            + (a * 0.3).atanh()
            + b.cosh()
            + (a + 2.0).atan2(b - 3.0) * 0.1;
        f[0] = s + e / (b * b + 1.0) - (c * c + 2.0).recip() - S::from(3.0) / (a * a + 1.0);
        let (p, q) = (a * a + 1.0, b * b + 1.0);
        f[1] = l * 0.3 - r * 0.1 + S::from(2.0) - a / 4.0 + (b - a) * 0.25 + (p / q - q / p) * 0.1;
        f[2] = -(t * 0.2) - c + S::from(0.5) - (S::from(1.5) - b) + a.sin() * a.cos();
        match self.kind {
            Kind::Smooth => {}
            Kind::Abs => f[0] += (a - b).abs() * 0.1,
            Kind::Branch => f[0] += if a > b { a - b } else { (b - a) * 2.0 },
        }
    }

    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        let zero = S::zero();
        // g₁ = e₁ (constant), g₂ = (sin b, a·c, 1).
        g[..3].copy_from_slice(&[S::one(), zero, zero]);
        g[3..].copy_from_slice(&[x[1].sin(), x[0] * x[2], S::one()]);
    }

    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[0] * x[1].sin() + x[2];
        y[1] = (x[0] * x[0] + x[2]).cos();
    }
}

/// `count` seeded points in [−0.8, 0.8)³, one after the other.
fn points(count: usize, seed: u64) -> Vec<f64> {
    let mut rng = SplitMix64::new(seed);
    (0..3 * count)
        .map(|_| -0.8 + 1.6 * rng.next_unit())
        .collect()
}

/// L_f^k h for k = lo..=hi at every point by [`System::lie_derivatives`], in the batch layout.
fn lie_one_by_one(system: &System, xs: &[f64], lo: usize, hi: usize) -> Result<Vec<f64>> {
    let mut all = Vec::new();
    for x in xs.chunks(3) {
        let table = system.lie_derivatives(x, hi)?;
        let p = table.ncols();
        all.extend_from_slice(&table.transpose().as_slice()[lo * p..]);
    }
    Ok(all)
}

/// L_g L_f^k h for k = lo..=hi at every point by [`System::mixed_lie_derivatives`].
fn mixed_one_by_one(system: &System, xs: &[f64], lo: usize, hi: usize) -> Result<Vec<f64>> {
    let mut all = Vec::new();
    for x in xs.chunks(3) {
        for table in &system.mixed_lie_derivatives(x, hi)?[lo..] {
            all.extend_from_slice(table.transpose().as_slice());
        }
    }
    Ok(all)
}

/// ad_f^k g for k = lo..=hi at every point by [`System::ad`].
fn ad_one_by_one(system: &System, xs: &[f64], lo: usize, hi: usize) -> Result<Vec<f64>> {
    let mut all = Vec::new();
    for x in xs.chunks(3) {
        for table in &system.ad(x, hi)?[lo..] {
            all.extend_from_slice(table.as_slice());
        }
    }
    Ok(all)
}

/// The three tables of `system` for the orders `lo..=hi`, compiled or not as `compiled` says
/// (L_f^k h and L_g L_f^k h, then ad_f^k g), equal to the single-point functions at `xs`.
fn check_tables(
    system: &System,
    xs: &[f64],
    (lo, hi): (usize, usize),
    compiled: [bool; 2],
) -> Result<()> {
    let lie = GraphBatch::lie_derivatives(system, lo..=hi)?;
    let mixed = GraphBatch::mixed_lie_derivatives(system, lo..=hi)?;
    let ad = GraphBatch::ad(system, lo..=hi)?;
    let what = |t: &str| format!("{t}, k = {lo}..={hi}");
    assert_eq!(lie.is_compiled(), compiled[0], "{}", what("L_f^k h"));
    assert_eq!(mixed.is_compiled(), compiled[0], "{}", what("L_g L_f^k h"));
    assert_eq!(ad.is_compiled(), compiled[1], "{}", what("ad_f^k g"));
    assert_eq!(lie.width(), (hi + 1 - lo) * 2);
    assert_eq!(mixed.width(), (hi + 1 - lo) * 4);
    assert_eq!(ad.width(), (hi + 1 - lo) * 6);
    let single = lie_one_by_one(system, xs, lo, hi)?;
    assert_close(&lie.eval(xs)?, &single, lie.width(), &what("L_f^k h"));
    let single = mixed_one_by_one(system, xs, lo, hi)?;
    assert_close(
        &mixed.eval(xs)?,
        &single,
        mixed.width(),
        &what("L_g L_f^k h"),
    );
    let single = ad_one_by_one(system, xs, lo, hi)?;
    // The bracket graphs are the single-point function's own: the same bits (±0 equal).
    let batch = ad.eval(xs)?;
    assert!(
        batch.iter().zip(&single).all(|(b, s)| b == s),
        "{}",
        what("ad_f^k g")
    );
    assert_eq!(batch.len(), single.len());
    Ok(())
}

#[test]
fn compiled_tables_equal_the_single_point_functions() -> Result<()> {
    // 300 points: a wide group (the long programs), groups of 64, a padded remainder; 70,
    // 5 and 1 points: a group and a remainder, a short padded group, a point alone.
    let system = System::record(Model::new(Kind::Smooth)?)?;
    for (count, orders) in [
        (300, (0, 3)),
        (300, (2, 5)),
        (140, (6, 6)),
        (70, (0, 0)),
        (5, (0, 1)),
        (1, (1, 1)),
    ] {
        check_tables(&system, &points(count, 7), orders, [true, true])?;
    }
    Ok(())
}

#[test]
fn tables_whose_sweep_reads_values_compile_by_forward_mode() -> Result<()> {
    let xs = points(200, 3);
    let abs = System::record(Model::new(Kind::Abs)?)?;
    let err = abs.lie_table_graph(2).err();
    assert!(
        matches!(err, Some(LieError::NoTableGraph { .. })),
        "{err:?}"
    );
    for orders in [(0, 2), (1, 3)] {
        check_tables(&abs, &xs, orders, [true, true])?;
    }
    // On both sides of the branch, each side recorded where the points are.
    let branch = System::record(Model::new(Kind::Branch)?)?;
    check_tables(&branch, &xs, (0, 2), [false, false])
}

#[test]
fn a_system_with_a_linear_solve_goes_point_by_point() -> Result<()> {
    // f̃ = f + (0, X) with X = A⁻¹ (f₀, f₁)ᵀ, A = [[2 + a², b], [b, 3]] (a solve node).
    let system = System::record(Model::new(Kind::Smooth)?)?;
    let signature = system.signature().clone();
    let (composed, ()) = system.compose(signature, 3, |b, s| {
        let x: Vec<Id> = (0..3).map(|i| b.input(i)).collect();
        let (two, three) = (b.constant(2.0), b.constant(3.0));
        let a2 = b.mul(x[0], x[0]);
        let a00 = b.add(two, a2);
        let f = s.drift_nodes().to_vec();
        let solved = b
            .solve(2, &[a00, x[1], x[1], three], &f[..2])
            .expect("sizes");
        let f1 = b.add(f[1], solved[0]);
        let f2 = b.add(f[2], solved[1]);
        let fields = (vec![f[0], f1, f2], s.input_nodes().to_vec());
        Ok((fields.0, fields.1, s.output_nodes().to_vec(), ()))
    })?;
    check_tables(&composed, &points(100, 5), (0, 2), [false, false])
}

#[test]
fn the_batch_functions_equal_the_tables() -> Result<()> {
    let system = System::record(Model::new(Kind::Smooth)?)?;
    // 300 points compile, 20 go point by point: the same values.
    for count in [300, 20] {
        let xs = points(count, 13);
        for order in [0, 2, 4] {
            let width = order + 1;
            let lie = system.lie_derivatives_batch(&xs, order)?;
            let single = lie_one_by_one(&system, &xs, 0, order)?;
            assert_close(&lie, &single, 2 * width, "L_f^k h");
            let mixed = system.mixed_lie_derivatives_batch(&xs, order)?;
            let single = mixed_one_by_one(&system, &xs, 0, order)?;
            assert_close(&mixed, &single, 4 * width, "L_g L_f^k h");
            let ad = system.ad_batch(&xs, order)?;
            let single = ad_one_by_one(&system, &xs, 0, order)?;
            assert_close(&ad, &single, 6 * width, "ad_f^k g");
        }
    }
    Ok(())
}

#[test]
fn a_point_the_program_refuses_gets_the_single_point_error() -> Result<()> {
    let system = System::record(Model::new(Kind::Smooth)?)?;
    let table = GraphBatch::lie_derivatives(&system, 0..=3)?;
    assert!(table.is_compiled());
    // atanh(0.3·a) is infinite at a = 1/0.3: f is not finite there.
    for bad in [f64::NAN, 1.0 / 0.3] {
        let mut xs = points(100, 17);
        xs[3 * 70] = bad;
        let batch = table.eval(&xs).err();
        let single = system.lie_derivatives(&xs[210..213], 3).err();
        assert!(single.is_some(), "{bad}");
        assert_eq!(
            batch.map(|e| e.to_string()),
            single.map(|e| e.to_string()),
            "{bad}"
        );
    }
    assert!(matches!(
        GraphBatch::ad(&system, std::ops::RangeInclusive::new(3, 2)),
        Err(LieError::EmptyOrders { .. })
    ));
    let mut out = vec![0.0; 7];
    let err = table.eval_into(&points(2, 1), &mut out).err();
    assert!(
        matches!(err, Some(LieError::DimensionMismatch { .. })),
        "{err:?}"
    );
    Ok(())
}
