//! The public API driven with bad input: wrong dimensions, empty systems, orders and depths
//! beyond the limits, invalid tolerances and sample counts, non-finite points, and models
//! that produce NaN or ±∞. Each gets its typed error — never a panic, never a silent NaN —
//! and sampling analyses skip non-finite samples, count them, and refuse a verdict when too
//! few good ones remain. The table in `docs/reliability.md` follows this file.

use lieflow::analysis::{AnalysisConfig, AnalysisError, decoupling, relative_degree};
use lieflow::core::{
    Algebra, ControlAffine, Domain, LieError, LieWord, RankPolicy, Sampling, Signature,
    SystemFields, accessibility, ad_sequence, lie_derivatives, mixed_lie_derivatives,
};
use lieflow_expr::{ErrorKind, ExprModel};

type TestResult = Result<(), Box<dyn std::error::Error>>;

/// A model file of n states with the given drift, one input field (1, 0, …) and outputs.
fn model(states: &[&str], f: &[&str], h: &[&str], domain: &str) -> ExprModel {
    let quote = |v: &[&str]| {
        v.iter()
            .map(|s| format!("\"{s}\""))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let g: Vec<&str> = (0..states.len())
        .map(|i| if i == 0 { "1" } else { "0" })
        .collect();
    let text = format!(
        "name = \"misuse\"\nstates = [{}]\ninputs = [\"u\"]\nf = [{}]\ng = [[{}]]\nh = [{}]\n{domain}",
        quote(states),
        quote(f),
        quote(&g),
        quote(h)
    );
    match ExprModel::parse(&text, "misuse.toml") {
        Ok(m) => m,
        Err(e) => panic!("{e}\n{text}"),
    }
}

#[test]
fn wrong_dimensions_are_reported_with_both_numbers() {
    let m = model(&["x", "y"], &["y", "-x"], &["x"], "");
    for bad in [&[][..], &[0.1][..], &[0.1, 0.2, 0.3][..]] {
        let expected = LieError::DimensionMismatch {
            what: "point",
            expected: 2,
            found: bad.len(),
        };
        assert_eq!(lie_derivatives(&m, bad, 2), Err(expected.clone()));
        assert_eq!(mixed_lie_derivatives(&m, bad, 2), Err(expected.clone()));
        assert_eq!(ad_sequence(&m, bad, 2), Err(expected));
    }
    // A domain with the wrong number of sides, and lower/upper corners of different lengths.
    assert!(matches!(
        Signature::new(
            "s",
            &["x", "y"],
            &[],
            &[],
            Domain::cube(3, 1.0).unwrap_or_else(|e| panic!("{e}"))
        ),
        Err(LieError::DimensionMismatch {
            what: "domain",
            expected: 2,
            found: 3
        })
    ));
    assert!(matches!(
        Domain::new(vec![0.0, 0.0], vec![1.0]),
        Err(LieError::DimensionMismatch {
            expected: 2,
            found: 1,
            ..
        })
    ));
}

#[test]
fn empty_systems_build_and_give_empty_answers() -> TestResult {
    // n = 0, m = 0, p = 0: a signature can be built, and every table is empty.
    let empty = Signature::new("empty", &[], &[], &[], Domain::cube(0, 1.0)?)?;
    assert_eq!((empty.n(), empty.m(), empty.p()), (0, 0, 0));
    // What Signature::new refuses is not emptiness but duplicates and a mismatched box.
    assert_eq!(
        Signature::new("dup", &["x", "x"], &[], &[], Domain::cube(2, 1.0)?),
        Err(LieError::DuplicateName {
            what: "state",
            name: "x".into()
        })
    );
    // The same through a model file with no inputs and no outputs.
    let text = "name = \"e\"\nstates = [\"x\"]\ninputs = []\nf = [\"-x\"]\ng = []\n";
    let m = ExprModel::parse(text, "e.toml")?;
    assert_eq!(lie_derivatives(&m, &[0.5], 3)?.shape(), (4, 0));
    assert_eq!(ad_sequence(&m, &[0.5], 3)?[3].shape(), (1, 0));
    let config = AnalysisConfig::default();
    let degrees = relative_degree(&m, &config)?;
    assert!(degrees.outputs.is_empty());
    assert_eq!(degrees.vector, Some(vec![]));
    // Zero states: accessibility of an empty algebra is rank 0 = n.
    let z = ZeroStates(Signature::new("z", &[], &[], &[], Domain::cube(0, 1.0)?)?);
    let report = accessibility(
        &z,
        Algebra::WithDrift,
        config.sampling(),
        config.rank_policy(),
    )?;
    assert_eq!((report.n, report.rank, report.accessible), (0, 0, true));
    // A model file must have a state: `states = []` is a model error at the list.
    let zero = "name = \"z\"\nstates = []\ninputs = []\nf = []\ng = []\n";
    let e = ExprModel::parse(zero, "z.toml").err();
    assert_eq!(
        e.as_ref().map(|e| &e.kind),
        Some(&ErrorKind::NoStates),
        "{e:?}"
    );
    let location = e.and_then(|e| e.location).map(|l| (l.line, l.column));
    assert_eq!(location, Some((2, 10)));
    Ok(())
}

/// A system with no states, inputs or outputs.
struct ZeroStates(Signature);

impl ControlAffine for ZeroStates {
    fn signature(&self) -> &Signature {
        &self.0
    }
    fn drift<S: lieflow::core::Scalar>(&self, _x: &[S], _f: &mut [S]) {}
    fn input_fields<S: lieflow::core::Scalar>(&self, _x: &[S], _g: &mut [S]) {}
    fn output<S: lieflow::core::Scalar>(&self, _x: &[S], _y: &mut [S]) {}
}

#[test]
fn orders_and_words_of_any_depth_evaluate() -> TestResult {
    let m = model(&["x", "y"], &["y", "-x"], &["x"], "");
    let x = [0.1, 0.2];
    // f = (y, −x) rotates: L_f^k x cycles through x, y, −x, −y, at every order.
    let table = lie_derivatives(&m, &x, 120)?;
    for k in 0..=120 {
        let expected = [x[0], x[1], -x[0], -x[1]][k % 4];
        let got = table[(k, 0)];
        assert!(
            (got - expected).abs() <= 1e-15,
            "L_f^{k} h = {got}, expected {expected}"
        );
    }
    assert_eq!(ad_sequence(&m, &x, 120)?.len(), 121);
    // Lie words have no depth limit: for f = Ax (A = [[0, 1], [−1, 0]]) and the constant
    // g = e₁, ad_f^k g = (−A)^k e₁, and (−A)² = −I.
    for (k, expected) in [(12, [1.0, 0.0]), (13, [0.0, 1.0]), (14, [-1.0, 0.0])] {
        let word = LieWord::ad(0, k, 1);
        assert_eq!(word.depth(), k);
        let value = word.eval_at(&SystemFields(&m), &x)?;
        assert!(
            value
                .iter()
                .zip(expected)
                .all(|(v, e)| (v - e).abs() < 1e-15),
            "ad_f^{k} g = {value:?}, expected {expected:?}"
        );
    }
    Ok(())
}

#[test]
fn tolerances_and_sample_counts_are_validated() {
    for bad in [
        0.0,
        -1e-9,
        1.0,
        2.0,
        f64::NAN,
        f64::INFINITY,
        -f64::INFINITY,
    ] {
        assert!(matches!(
            RankPolicy::new(bad),
            Err(LieError::InvalidTolerance { what: "rank tolerance", value }) if value.to_bits() == bad.to_bits()
        ));
        assert!(matches!(
            RankPolicy::default().with_zero_rtol(bad),
            Err(LieError::InvalidTolerance {
                what: "zero-test tolerance",
                ..
            })
        ));
        assert!(matches!(
            AnalysisConfig::new(64, 1, bad, 1e-10),
            Err(AnalysisError::Engine(LieError::InvalidTolerance { .. }))
        ));
        assert!(matches!(
            AnalysisConfig::new(64, 1, 1e-9, bad),
            Err(AnalysisError::Engine(LieError::InvalidTolerance { .. }))
        ));
    }
    // Sample counts are `usize`: a negative count cannot be written; zero is refused.
    assert_eq!(
        Sampling::new(0, 1),
        Err(LieError::EmptyCount {
            what: "sample count"
        })
    );
    assert!(matches!(
        AnalysisConfig::new(0, 1, 1e-9, 1e-10),
        Err(AnalysisError::Engine(LieError::EmptyCount { .. }))
    ));
    assert!(AnalysisConfig::default().with_samples(0).is_err());
    // Domains: inverted, NaN or infinite sides.
    for (lo, hi) in [(1.0, -1.0), (f64::NAN, 1.0), (0.0, f64::INFINITY)] {
        assert!(matches!(
            Domain::new(vec![lo], vec![hi]),
            Err(LieError::InvalidDomain { state: 0, .. })
        ));
    }
}

#[test]
fn non_finite_points_are_refused_before_the_model_runs() {
    let m = model(&["x", "y"], &["y", "-x"], &["x"], "");
    for (bad, index) in [
        ([f64::NAN, 0.0], 0),
        ([0.0, f64::INFINITY], 1),
        ([f64::NEG_INFINITY, 1.0], 0),
    ] {
        assert!(matches!(
            lie_derivatives(&m, &bad, 2),
            Err(LieError::NonFinitePoint { index: i, .. }) if i == index
        ));
        assert!(matches!(
            ad_sequence(&m, &bad, 2),
            Err(LieError::NonFinitePoint { .. })
        ));
    }
}

#[test]
fn models_that_produce_nan_or_inf_give_an_error_naming_the_point_and_the_expression() -> TestResult
{
    // 1/x at x = 0, log of a negative number, and exp(1000) overflowing.
    let cases = [
        (["1/x", "y"], [0.0, 1.0], "1/x"),
        (["log(y)", "0"], [0.5, -1.0], "log(y)"),
        (["exp(1000*x)", "0"], [1.0, 0.0], "exp(1000*x)"),
    ];
    for (f, x, expression) in cases {
        let m = model(&["x", "y"], &f, &["x + y"], "");
        match lie_derivatives(&m, &x, 2) {
            Err(LieError::NonFinite { point, .. }) => assert_eq!(point, x.to_vec()),
            other => panic!("{f:?} at {x:?}: expected NonFinite, got {other:?}"),
        }
        let ad = ad_sequence(&m, &x, 2);
        assert!(
            matches!(ad, Err(LieError::NonFinite { .. })),
            "{f:?} {ad:?}"
        );
        let diagnosis = m.diagnose(&x).ok_or("no diagnosis")?;
        assert!(diagnosis.to_string().contains(expression), "{diagnosis}");
    }
    // Overflow only at a high order: exp(x) is finite, its 31st Lie derivative along
    // ẋ = 1e12 is (1e12)^31 e^x = ∞.
    let m = model(&["x", "y"], &["1e12", "0"], &["exp(x)"], "");
    assert!(lie_derivatives(&m, &[0.0, 0.0], 2).is_ok());
    assert!(matches!(
        lie_derivatives(&m, &[0.0, 0.0], 31),
        Err(LieError::NonFinite { .. })
    ));
    Ok(())
}

#[test]
fn sampling_analyses_skip_non_finite_samples_and_count_them() -> TestResult {
    // 1/x is infinite at the probes that put x at the centre of its side (x = 0).
    let m = model(&["x", "y"], &["y", "1/x"], &["y"], "");
    let config = AnalysisConfig::new(32, 7, 1e-9, 1e-10)?;
    let degrees = relative_degree(&m, &config)?;
    assert!(degrees.skipped >= 1, "{degrees:?}");
    assert!(degrees.skipped < degrees.samples);
    assert_eq!(degrees.vector, Some(vec![2]));
    let (_, matrix) = decoupling(&m, &config)?;
    assert_eq!(matrix.skipped, degrees.skipped);
    Ok(())
}

#[test]
fn too_few_finite_samples_refuse_a_verdict() -> TestResult {
    // log(x) is NaN on the half x < 0 of the box and at x = 0: fewer than half are usable.
    let m = model(
        &["x", "y"],
        &["log(x)", "0"],
        &["x"],
        "domain = { x = [-3.0, 1.0] }\n",
    );
    let config = AnalysisConfig::new(32, 7, 1e-9, 1e-10)?;
    match relative_degree(&m, &config) {
        Err(AnalysisError::Engine(LieError::TooFewSamples {
            good,
            total,
            needed,
        })) => {
            assert!(good < needed && needed <= total, "{good} {needed} {total}");
        }
        other => panic!("expected TooFewSamples, got {other:?}"),
    }
    assert!(matches!(
        decoupling(&m, &config),
        Err(AnalysisError::Engine(LieError::TooFewSamples { .. }))
    ));
    // Accessibility refuses a verdict on the same grounds.
    assert!(matches!(
        accessibility(
            &m,
            Algebra::WithDrift,
            config.sampling(),
            config.rank_policy()
        ),
        Err(LieError::TooFewSamples { .. })
    ));
    Ok(())
}

/// Accessibility skips the samples where a field or a bracket is not finite and counts them:
/// ẋ = y + u, ẏ = 1/x is not finite on the line x = 0, which the sampling probes (the
/// coordinate hyperplanes through the centre of the box). Elsewhere f, g and
/// [f, g] = (0, 1/x²) span the plane, so the verdict is "accessible" with exactly the samples on
/// x = 0 skipped.
#[test]
fn accessibility_skips_and_counts_non_finite_samples() -> TestResult {
    let m = model(&["x", "y"], &["y", "1/x"], &["y"], "");
    let config = AnalysisConfig::new(32, 7, 1e-9, 1e-10)?;
    let points = config.sampling().points(m.signature().domain())?;
    let on_the_line: Vec<usize> = (0..points.len()).filter(|&i| points[i][0] == 0.0).collect();
    assert!(!on_the_line.is_empty(), "the probes include x = 0");
    let report = accessibility(
        &m,
        Algebra::WithDrift,
        config.sampling(),
        config.rank_policy(),
    )?;
    assert_eq!(report.closure.skipped, on_the_line);
    assert!(report.accessible && report.rank == 2, "{report}");
    for (i, rank) in report.closure.ranks.iter().enumerate() {
        assert_eq!(
            rank.is_none(),
            on_the_line.contains(&i),
            "sample {i}: {rank:?}"
        );
    }
    assert!(
        report
            .to_string()
            .contains(&format!("{} skipped", on_the_line.len())),
        "{report}"
    );
    Ok(())
}

/// A test of an error's kind.
type KindCheck = fn(&ErrorKind) -> bool;

#[test]
fn model_file_errors_are_typed_and_positioned() {
    let base = "name = \"m\"\nstates = [\"x\"]\ninputs = []\nf = [\"x\"]\ng = []\n";
    let cases: [(String, KindCheck); 4] = [
        (base.replace("\"x\"]\ng", "\"sin(x, x)\"]\ng"), |k| {
            matches!(k, ErrorKind::WrongArity { .. })
        }),
        (base.replace("f = [\"x\"]", "f = [\"x\", \"x\"]"), |k| {
            matches!(k, ErrorKind::WrongCount { .. })
        }),
        (format!("{base}params = {{ K = nan }}\n"), |k| {
            matches!(k, ErrorKind::InvalidNumber { .. })
        }),
        (format!("{base}domain = {{ x = [1.0, -1.0] }}\n"), |k| {
            matches!(k, ErrorKind::InvalidNumber { .. })
        }),
    ];
    for (text, expected) in cases {
        match ExprModel::parse(&text, "m.toml") {
            Err(e) => {
                assert!(expected(&e.kind), "{e}");
                assert!(e.location.is_some(), "{e}");
            }
            Ok(_) => panic!("accepted:\n{text}"),
        }
    }
    // A parameter override that is not finite.
    let with_param = format!("{base}params = {{ K = 1.0 }}\n");
    assert!(matches!(
        ExprModel::parse_with(&with_param, "m.toml", &[("K".into(), f64::NAN)]),
        Err(e) if matches!(e.kind, ErrorKind::InvalidNumber { .. })
    ));
}

#[test]
fn a_finite_derivative_of_a_non_finite_value_is_not_an_answer() -> TestResult {
    use lieflow::core::{Drift, InputField, bracket_with_terms, jacobian};
    // log(x) at x = −1: the value is NaN, the derivative 1/x = −1 is finite.
    let map = lieflow_expr::ExprMap::new(&["x"], &["log(x)"])?;
    assert!(matches!(
        jacobian(&map, &[-1.0]),
        Err(LieError::NonFinite { .. })
    ));
    // [f, g] with a constant g sees only ∂f/∂x, finite where f is NaN.
    let m = model(&["x", "y"], &["log(y)", "0"], &["x"], "");
    let g = InputField::new(&m, 0)?;
    assert!(matches!(
        bracket_with_terms(&Drift(&m), &g, &[0.5, -1.0], &[1.0, 1.0]),
        Err(LieError::NonFinite { .. })
    ));
    // L_f h of an h that does not depend on y, with f NaN through y.
    let m = model(&["x", "y"], &["0", "log(y)"], &["x"], "");
    assert!(matches!(
        lie_derivatives(&m, &[0.5, -1.0], 1),
        Err(LieError::NonFinite {
            quantity: "drift",
            ..
        })
    ));
    Ok(())
}

/// Model files are shared across threads like the Rust models (tests/thread_safety.rs).
#[test]
fn compiled_model_files_are_send_and_sync() {
    const fn shareable<T: Send + Sync>() {}
    shareable::<ExprModel>();
    shareable::<lieflow_expr::ExprMap>();
    shareable::<lieflow_expr::ModelError>();
}

/// ẋ = x²: from x(0) = 1 the solution 1/(1 − t) blows up at t = 1.
struct BlowUp;

impl lieflow_sim::Dynamics for BlowUp {
    fn dim(&self) -> usize {
        1
    }
    fn state_names(&self) -> Vec<String> {
        vec!["x".into()]
    }
    fn rate<S: lieflow::core::Scalar>(
        &self,
        _t: S,
        x: &[S],
        dx: &mut [S],
    ) -> Result<(), lieflow_sim::Singularity> {
        dx[0] = x[0] * x[0];
        Ok(())
    }
}

#[test]
fn simulate_refuses_bad_settings_and_stops_cleanly_at_a_blow_up() -> TestResult {
    use lieflow_sim::{LinearOde, Method, Settings, SimError, Termination, simulate};
    let ode = LinearOde::new(2, vec![0.0, 1.0, -1.0, 0.0])?;
    let settings = Settings::dopri5(1e-8, 1e-10)?;
    assert!(matches!(
        LinearOde::new(2, vec![0.0; 3]),
        Err(SimError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        simulate(&ode, &[1.0], 0.0, 1.0, &settings, &[]),
        Err(SimError::DimensionMismatch {
            expected: 2,
            found: 1,
            ..
        })
    ));
    assert!(matches!(
        simulate(&ode, &[f64::NAN, 0.0], 0.0, 1.0, &settings, &[]),
        Err(SimError::NonFiniteInitialState { index: 0, .. })
    ));
    for t_end in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            simulate(&ode, &[1.0, 0.0], 0.0, t_end, &settings, &[]),
            Err(SimError::InvalidSetting { .. })
        ));
    }
    for bad in [0.0, -1e-8, f64::NAN] {
        assert!(matches!(
            Settings::dopri5(bad, 1e-10),
            Err(SimError::InvalidSetting { .. })
        ));
        assert!(matches!(
            Settings::fixed(Method::Rk4, bad),
            Err(SimError::InvalidSetting { .. })
        ));
    }
    assert!(matches!(
        Settings::adaptive(Method::Rk4, 1e-6, 1e-9),
        Err(SimError::NotAdaptive { .. })
    ));
    // Past the blow-up the run stops with the reason; the trajectory holds no NaN.
    let sim = simulate(&BlowUp, &[1.0], 0.0, 2.0, &settings, &[])?;
    assert!(
        !matches!(sim.report.termination, Termination::Completed),
        "{:?}",
        sim.report.termination
    );
    let (t, x) = sim.trajectory.last().ok_or("empty trajectory")?;
    assert!(t < 1.0 && x.iter().all(|v| v.is_finite()), "{t} {x:?}");
    for k in 0..sim.trajectory.len() {
        let state = sim.trajectory.state(k).ok_or("missing sample")?;
        assert!(state.iter().all(|v| v.is_finite()));
    }
    Ok(())
}
