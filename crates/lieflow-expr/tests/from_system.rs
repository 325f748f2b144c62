//! `ModelFile::from_system`: every built-in of the catalogue written as a model file and read
//! back gives the built-in's f, g and h (1e-15 relative) and its Lie derivatives (1e-12) at
//! seeded points; shared nodes become defs, numbers read back bit for bit, and what a model
//! file cannot state is an error.

use std::sync::Arc;

use lieflow_core::graph::{Builder, Fun};
use lieflow_core::{ControlAffine, Domain, Scalar, Signature, System};
use lieflow_expr::{ExprModel, ModelFile, PrintError};
use lieflow_models::catalogue::{self, BUILTINS};

type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;

/// The system written as a model file and compiled back.
fn round_trip(system: &System) -> Result<System> {
    let text = ModelFile::from_system(system)?.to_toml();
    let model = ExprModel::parse(&text, "exported.toml").map_err(|e| format!("{e}\n{text}"))?;
    Ok(model.system().clone())
}

/// |a − b| ≤ tol · max(|a|, |b|), absolute near zero (below 1).
fn close(a: f64, b: f64, tol: f64) -> bool {
    a == b || (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0)
}

fn all_close(what: &str, a: &[f64], b: &[f64], tol: f64) -> Result<()> {
    if a.len() != b.len() {
        return Err(format!("{what}: {} vs {} entries", a.len(), b.len()).into());
    }
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        if !close(*x, *y, tol) {
            return Err(format!("{what}[{k}]: {x} vs {y}").into());
        }
    }
    Ok(())
}

/// f, g, h (1e-15) and L_f^k h, L_g L_f^k h (1e-12) of two systems at 16 seeded points
/// and the probes of the first one's domain.
fn same_system(name: &str, a: &System, b: &System) -> Result<()> {
    assert_eq!(a.signature(), b.signature(), "{name}");
    let points = lieflow_core::Sampling::new(16, 7)?.points(a.signature().domain())?;
    for x in &points {
        let at = |what: &str| format!("{name} at {x:?}: {what}");
        let (fa, ga, ha) = a.fields_at(x)?;
        let (fb, gb, hb) = b.fields_at(x)?;
        all_close(&at("f"), &fa, &fb, 1e-15)?;
        all_close(&at("g"), ga.as_slice(), gb.as_slice(), 1e-15)?;
        all_close(&at("h"), &ha, &hb, 1e-15)?;
        let (la, lb) = (a.lie_derivatives(x, 4)?, b.lie_derivatives(x, 4)?);
        all_close(&at("L_f^k h"), la.as_slice(), lb.as_slice(), 1e-12)?;
        let (ma, mb) = (
            a.mixed_lie_derivatives(x, 3)?,
            b.mixed_lie_derivatives(x, 3)?,
        );
        for (k, (ta, tb)) in ma.iter().zip(&mb).enumerate() {
            all_close(
                &at(&format!("L_g L_f^{k} h")),
                ta.as_slice(),
                tb.as_slice(),
                1e-12,
            )?;
        }
    }
    Ok(())
}

#[test]
fn every_builtin_written_and_read_back_is_the_builtin() -> Result<()> {
    for b in BUILTINS {
        let system = b.system(&[])?;
        same_system(b.name, &system, &round_trip(&system)?)?;
    }
    Ok(())
}

#[test]
fn builtins_with_other_parameters_too() -> Result<()> {
    for (name, params) in [
        ("pvtol", vec![("epsilon", 0.25)]),
        ("chained_form", vec![("n", 8.0)]),
        ("robot_dynamics_look_ahead", vec![("L", 0.3), ("m_c", 12.5)]),
        ("flexible_joint", vec![("k", 1e-3)]),
    ] {
        let params: Vec<(String, f64)> = params
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect();
        let system = catalogue::builtin(name, &params)?;
        same_system(name, &system, &round_trip(&system)?)?;
    }
    Ok(())
}

#[test]
fn nodes_read_twice_are_defs_and_the_rest_is_inline() -> Result<()> {
    let text = r#"
        name = "shared"
        states = ["x", "y"]
        inputs = ["u"]
        f = ["sin(x)*y + sin(x)", "x - (y - x*y)"]
        g = [["1", "-y/(x^2 + 1)"]]
        h = ["atan2(y, x + 2)"]
    "#;
    let system = ExprModel::parse(text, "shared.toml")?.system().clone();
    let file = ModelFile::from_system(&system)?;
    assert_eq!(file.defs, [("t1".to_string(), "sin(x)".to_string())]);
    assert_eq!(file.h, ["atan2(y, x + 2)"]);
    // The graph's grouping is kept: x − (y − x·y) is not x − y − x·y.
    assert_eq!(file.f[1], "x - (y - x*y)");
    same_system("shared", &system, &round_trip(&system)?)
}

#[test]
fn numbers_read_back_bit_for_bit() -> Result<()> {
    let constants = [
        0.1 + 0.2,
        -2.5e17,
        1e-300,
        f64::MIN_POSITIVE / 8.0,
        std::f64::consts::PI,
        123_456_789.123_456_78,
        -3.0,
        4.0e15,
        -0.0,
        -1.0 / 3.0,
    ];
    let signature = Signature::new(
        "numbers",
        &["x"],
        &["u"],
        &["y1", "y2", "y3", "y4", "y5", "y6", "y7", "y8", "y9", "y10"],
        Domain::cube(1, 1.0)?,
    )?;
    let mut b = Builder::new(1, 0);
    let x = b.input(0);
    let h: Vec<_> = constants
        .iter()
        .map(|&c| {
            let c = b.constant(c);
            b.mul(x, c)
        })
        .collect();
    let zero = b.constant(0.0);
    let one = b.constant(1.0);
    let system = System::from_graph(
        signature,
        Arc::new(b.finish()),
        vec![zero],
        vec![one],
        h,
        Vec::new(),
    )?;
    let back = round_trip(&system)?;
    for x in [1.0, -0.75] {
        let (_, _, want) = system.fields_at(&[x])?;
        let (_, _, got) = back.fields_at(&[x])?;
        for (got, want) in got.iter().zip(&want) {
            assert_eq!(got.to_bits(), want.to_bits(), "{got} vs {want}");
        }
    }
    Ok(())
}

#[test]
fn powers_parameters_and_deep_expressions() -> Result<()> {
    let signature = Signature::new(
        "deep",
        &["x", "t1"],
        &["u"],
        &["y1", "y2"],
        Domain::new(vec![0.5, -1.0], vec![2.0, 1.0])?,
    )?;
    let mut b = Builder::new(2, 1);
    let (x, t1, p) = (b.input(0), b.input(1), b.param(0));
    // A chain of 600 sums: too deep for one expression of the grammar.
    let mut sum = x;
    for k in 0..600 {
        let c = b.constant(f64::from(k) * 0.5 + 0.25);
        let term = b.mul(t1, c);
        sum = b.add(term, sum);
    }
    let root = b.powf(x, -0.5);
    let scaled = b.mul(p, root);
    let neg = b.neg(scaled);
    let h = vec![sum, b.sub(t1, neg)];
    let one = b.constant(1.0);
    let system = System::from_graph(
        signature,
        Arc::new(b.finish()),
        vec![one, t1],
        vec![one, one],
        h,
        vec![1.5],
    )?;
    let file = ModelFile::from_system(&system)?;
    assert_eq!(file.params, [("p1".to_string(), 1.5)]);
    // The state `t1` is not reused as a def's name.
    assert!(file.defs.iter().all(|(name, _)| name != "t1"), "{file:?}");
    assert!(!file.defs.is_empty());
    assert!(file.h[1].contains("x^(-0.5)"), "{}", file.h[1]);
    let model = ExprModel::parse(&file.to_toml(), "deep.toml")?;
    let back = model.system();
    for x in [[0.7, 0.3], [1.9, -0.8]] {
        let (_, _, want) = system.fields_at(&x)?;
        let (_, _, got) = back.fields_at(&x)?;
        all_close("deep h", &got, &want, 1e-15)?;
    }
    Ok(())
}

/// ẋ = |x| recorded through a comparison.
struct Branching(Signature);

impl ControlAffine for Branching {
    fn signature(&self) -> &Signature {
        &self.0
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        f[0] = if x[0].is_positive() { x[0] } else { -x[0] };
    }
    fn input_fields<S: Scalar>(&self, _x: &[S], g: &mut [S]) {
        g[0] = S::one();
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[0];
    }
}

#[test]
fn what_a_model_file_cannot_state_is_an_error() -> Result<()> {
    let one_state = |name: &str| -> lieflow_core::Result<Signature> {
        Signature::new("bad", &[name], &["u"], &["y"], Domain::cube(1, 1.0)?)
    };
    let with_h = |signature: Signature, build: &dyn Fn(&mut Builder) -> lieflow_core::graph::Id| {
        let mut b = Builder::new(1, 0);
        let h = build(&mut b);
        let one = b.constant(1.0);
        System::from_graph(
            signature,
            Arc::new(b.finish()),
            vec![one],
            vec![one],
            vec![h],
            vec![],
        )
    };
    // A linear solve.
    let solve = with_h(one_state("x")?, &|b| {
        let x = b.input(0);
        let two = b.constant(2.0);
        b.solve(1, &[x], &[two]).expect("sizes")[0]
    })?;
    assert!(matches!(
        ModelFile::from_system(&solve),
        Err(PrintError::Solve { .. })
    ));
    // A function the grammar lacks.
    let cbrt = with_h(one_state("x")?, &|b| {
        let x = b.input(0);
        b.unary(Fun::Cbrt, x)
    })?;
    let error = ModelFile::from_system(&cbrt).map(|_| ()).err();
    assert!(
        matches!(
            error,
            Some(PrintError::Function {
                function: "cbrt",
                ..
            })
        ),
        "{error:?}"
    );
    // A reserved name.
    let reserved = with_h(one_state("pi")?, &|b| b.input(0))?;
    assert!(matches!(
        ModelFile::from_system(&reserved),
        Err(PrintError::Name { .. })
    ));
    // A recording through a branch.
    let branching = System::record(Branching(one_state("x")?))?;
    let error = ModelFile::from_system(&branching).map(|_| ()).err();
    assert!(
        matches!(error, Some(PrintError::Guards { .. })),
        "{error:?}"
    );
    assert!(
        error
            .map(|e| e.to_string())
            .unwrap_or_default()
            .contains("a model file has no branches")
    );
    Ok(())
}
