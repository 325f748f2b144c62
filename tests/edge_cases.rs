//! Degenerate inputs: empty dimensions, orders at and beyond the limits, brackets that vanish
//! identically but not in floating point.

use lieflow::core::{
    ControlAffine, Domain, FieldFamily, LieError, LieWord, MAX_TABLE_BYTES, RankPolicy, Result,
    Sampling, Scalar, Signature, ad_sequence, involutive_closure, involutivity_at, lie_derivatives,
    mixed_lie_derivatives,
};

/// Two commuting linear fields X = diag(0.1, 0.3, 0.7) x and Y = diag(1.1, 1.3, 0.9) x:
/// [X, Y] = 0 identically, but it is computed as round-off.
struct Commuting;

impl FieldFamily for Commuting {
    fn dim(&self) -> usize {
        3
    }
    fn len(&self) -> usize {
        2
    }
    fn name(&self, i: usize) -> String {
        ["X", "Y"]
            .get(i)
            .map_or_else(|| format!("Z{i}"), |s| (*s).to_string())
    }
    fn eval<S: Scalar>(&self, i: usize, x: &[S], out: &mut [S]) {
        let d = if i == 0 {
            [0.1, 0.3, 0.7]
        } else {
            [1.1, 1.3, 0.9]
        };
        for ((o, &xi), di) in out.iter_mut().zip(x).zip(d) {
            *o = xi * di;
        }
    }
}

#[test]
fn identically_vanishing_brackets_do_not_count_as_directions() -> Result<()> {
    let domain = Domain::cube(3, 1.0)?;
    let points = Sampling::new(50, 3)?.points(&domain)?;
    let words = [LieWord::Generator(0), LieWord::Generator(1)];
    let policy = RankPolicy::default();
    for x in &points {
        let report = involutivity_at(&Commuting, &words, x, &domain.scales(), &policy)?;
        assert!(report.involutive, "not involutive at {x:?}: {report:?}");
    }
    let closure = involutive_closure(&Commuting, &words, &points, &domain.scales(), &policy, 4)?;
    assert_eq!(closure.dim, 2);
    assert_eq!(closure.basis.len(), 2);
    Ok(())
}

fn refs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// A system with n states, m inputs, p outputs and trivial fields.
struct Empty(Signature);

impl Empty {
    fn new(n: usize, m: usize, p: usize) -> Result<Self> {
        let names = |prefix: &str, k: usize| -> Vec<String> {
            (0..k).map(|i| format!("{prefix}{i}")).collect()
        };
        let (s, u, y) = (names("x", n), names("u", m), names("y", p));
        Ok(Self(Signature::new(
            "empty",
            &refs(&s),
            &refs(&u),
            &refs(&y),
            Domain::cube(n, 1.0)?,
        )?))
    }
}

impl ControlAffine for Empty {
    fn signature(&self) -> &Signature {
        &self.0
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        f.copy_from_slice(x);
    }
    fn input_fields<S: Scalar>(&self, _x: &[S], g: &mut [S]) {
        g.fill(S::one());
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        for (i, yi) in y.iter_mut().enumerate() {
            *yi = x.get(i).copied().unwrap_or(S::zero());
        }
    }
}

#[test]
fn empty_dimensions_give_empty_tables() -> Result<()> {
    let no_inputs = Empty::new(2, 0, 1)?;
    assert_eq!(mixed_lie_derivatives(&no_inputs, &[0.1, 0.2], 3)?.len(), 4);
    assert_eq!(ad_sequence(&no_inputs, &[0.1, 0.2], 3)?[0].shape(), (2, 0));
    let no_outputs = Empty::new(2, 1, 0)?;
    assert_eq!(
        lie_derivatives(&no_outputs, &[0.1, 0.2], 3)?.shape(),
        (4, 0)
    );
    let no_states = Empty::new(0, 1, 0)?;
    assert_eq!(ad_sequence(&no_states, &[], 2)?[2].shape(), (0, 1));
    assert_eq!(lie_derivatives(&no_states, &[], 2)?.shape(), (3, 0));
    Ok(())
}

/// Orders have no limit but memory: an order whose table would take more than
/// `MAX_TABLE_BYTES` ((order + 1)·(8·values + 64) bytes) is an error before anything is
/// allocated, even for a table with no values, and high orders below it work.
#[test]
fn orders_are_bounded_by_memory_alone() -> Result<()> {
    let no_inputs = Empty::new(2, 0, 1)?;
    let table_max = |values: usize| MAX_TABLE_BYTES / (8 * values + 64) - 1;
    for order in [table_max(0) + 1, usize::MAX] {
        assert_eq!(
            mixed_lie_derivatives(&no_inputs, &[0.0; 2], order),
            Err(LieError::OrderTooHigh {
                order,
                max: table_max(0)
            })
        );
        assert_eq!(
            ad_sequence(&no_inputs, &[0.0; 2], order),
            Err(LieError::OrderTooHigh {
                order,
                max: table_max(0)
            })
        );
        // L_f^k h meets the table's bound or the Taylor coefficients', whichever is lower.
        match lie_derivatives(&no_inputs, &[0.0; 2], order) {
            Err(LieError::OrderTooHigh { order: o, max }) => {
                assert_eq!(o, order);
                assert!((1 << 20..=table_max(1)).contains(&max), "{max}");
            }
            other => panic!("order {order}: {other:?}"),
        }
    }
    // ẋ = x, h = x₀: L_f^k h = x₀ at every order. k!·[h]_k stays inside f64 up to k = 170
    // (171! overflows, and the table is then an error, not a wrong number).
    let table = lie_derivatives(&no_inputs, &[0.3, 0.4], 170)?;
    for k in 0..=170 {
        assert!(
            (table[(k, 0)] - 0.3).abs() <= 1e-12,
            "L_f^{k} h = {}",
            table[(k, 0)]
        );
    }
    assert!(matches!(
        lie_derivatives(&no_inputs, &[0.3, 0.4], 200),
        Err(LieError::NonFinite { .. })
    ));
    Ok(())
}

#[test]
fn names_of_unknown_generators_do_not_panic() -> Result<()> {
    let system = Empty::new(2, 1, 1)?;
    let word = LieWord::bracket(LieWord::Generator(0), LieWord::Generator(7));
    let family = lieflow::core::InputFields(&system);
    assert_eq!(word.display(&family).to_string(), "[g_u0,X7]");
    assert!(matches!(
        word.eval_at(&family, &[0.0, 0.0]),
        Err(LieError::IndexOutOfRange {
            index: 7,
            count: 1,
            ..
        })
    ));
    Ok(())
}
