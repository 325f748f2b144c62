//! The term sizes of `magnitude::magnitudes` against the rules written out by hand.

use lieflow_graph::magnitude::magnitudes;
use lieflow_graph::{Builder, Fun, Id, eval};

type TestResult = Result<(), Box<dyn std::error::Error>>;

/// The values and the term sizes of `outputs` at x.
fn sized(
    b: Builder,
    outputs: &[Id],
    x: &[f64],
) -> Result<(Vec<f64>, Vec<f64>), Box<dyn std::error::Error>> {
    let mut b = b;
    let sizes = magnitudes(&mut b, outputs)?;
    let graph = b.finish();
    let values = eval(&graph, x, &[])?;
    Ok((
        outputs.iter().map(|id| values[id.index()]).collect(),
        sizes.iter().map(|id| values[id.index()]).collect(),
    ))
}

#[test]
fn cancelling_terms_keep_their_size() -> TestResult {
    let mut b = Builder::new(3, 0);
    let (x, y, z) = (b.input(0), b.input(1), b.input(2));
    // (x + y)·z − (x·z + y·z): zero, which the builder does not see.
    let sum = b.add(x, y);
    let p = b.mul(sum, z);
    let xz = b.mul(x, z);
    let yz = b.mul(y, z);
    let q = b.add(xz, yz);
    let zero = b.sub(p, q);
    // sin of it keeps its scale: |sin 0| + |cos 0|·m.
    let s = b.unary(Fun::Sin, zero);
    // A quotient: (x + y)/z.
    let ratio = b.div(sum, z);
    let (x0, y0, z0) = (0.3, -1.7, 2.5);
    let (values, sizes) = sized(b, &[zero, s, ratio], &[x0, y0, z0])?;
    // m((x + y)·z) = (|x| + |y|)·|z| + |x + y|·|z|, m(x·z + y·z) = 2|x||z| + 2|y||z|.
    let terms = (x0.abs() + y0.abs()) * z0;
    let want = 3.0 * terms + (x0 + y0).abs() * z0;
    assert!(values[0].abs() <= 1e-15 * terms);
    assert!(
        (sizes[0] - want).abs() <= 1e-15 * want,
        "{} vs {want}",
        sizes[0]
    );
    assert!(
        (sizes[1] - want).abs() <= 1e-15 * want,
        "{} vs {want}",
        sizes[1]
    );
    let v = (x0 + y0) / z0;
    let want = (x0.abs() + y0.abs() + v.abs() * z0) / z0;
    assert!(
        (sizes[2] - want).abs() <= 1e-15 * want,
        "{} vs {want}",
        sizes[2]
    );
    Ok(())
}

#[test]
fn a_solve_adds_the_spread_of_its_inverse() -> TestResult {
    // 1 × 1: X = b/a, m(X) = |X| + |1/a|·(|b| + |a|·|X|) = 3|b/a|.
    let mut b = Builder::new(2, 0);
    let (a, rhs) = (b.input(0), b.input(1));
    let x = b.solve(1, &[a], &[rhs])?;
    let (values, sizes) = sized(b, &x, &[-4.0, 3.0])?;
    assert_eq!(values[0], -0.75);
    assert_eq!(sizes[0], 2.25);
    Ok(())
}
