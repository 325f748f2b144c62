//! Section 2.1 of Yun & Yamamoto (1992), reproduced: the constraint matrix A(q) (5), its
//! null-space fields s₁, s₂ (6), the brackets s₃ = [s₁, s₂] and s₄ = [s₁, s₃] against the
//! paper's printed formulas, and Δ* of dimension 4 (7): one holonomic constraint (9) and two
//! nonholonomic ones.

use lieflow::core::{
    Domain, FieldFamily, LieWord, RankPolicy, Result, Sampling, involutive_closure,
    involutivity_at, numerical_rank, span_at,
};
use lieflow::models::{ConstraintFields, RobotParams, constraint_matrix};
use nalgebra::DMatrix;

fn setup() -> Result<(RobotParams, ConstraintFields, Domain, Vec<Vec<f64>>)> {
    let params = RobotParams::default();
    let domain = Domain::new(
        vec![-2.0, -2.0, -3.2, -10.0, -10.0],
        vec![2.0, 2.0, 3.2, 10.0, 10.0],
    )?;
    let points = Sampling::new(100, 7)?.points(&domain)?;
    Ok((params, ConstraintFields::new(params), domain, points))
}

fn words() -> [LieWord; 4] {
    let s1 = LieWord::Generator(0);
    let s2 = LieWord::Generator(1);
    let s3 = LieWord::bracket(s1.clone(), s2.clone());
    let s4 = LieWord::bracket(s1.clone(), s3.clone());
    [s1, s2, s3, s4]
}

#[test]
fn s1_and_s2_span_the_null_space_of_a() -> Result<()> {
    let (params, family, domain, points) = setup()?;
    let policy = RankPolicy::default();
    for q in &points {
        let q5: [f64; 5] = [q[0], q[1], q[2], q[3], q[4]];
        let a = constraint_matrix(&params, &q5);
        let a = DMatrix::from_fn(3, 5, |i, j| a[i][j]);
        let s = span_at(&family, &words()[..2], q)?;
        let product = &a * &s;
        assert!(product.amax() < 1e-15, "A(q) S(q) = {product} at {q:?}");
        // rank A = 3 and rank S = 2 = 5 − 3: span S is the whole null space.
        assert_eq!(numerical_rank(&a.transpose(), &[1.0; 5], &policy)?.rank, 3);
        assert_eq!(numerical_rank(&s, &domain.scales(), &policy)?.rank, 2);
    }
    Ok(())
}

#[test]
fn brackets_equal_the_printed_formulas() -> Result<()> {
    let (params, family, _, points) = setup()?;
    let (r, c) = (params.r, params.c());
    let [_, _, s3, s4] = words();
    for q in &points {
        let (sin, cos) = q[2].sin_cos();
        let s3_paper = [-r * c * sin, r * c * cos, 0.0, 0.0, 0.0];
        let s4_paper = [-r * c * c * cos, -r * c * c * sin, 0.0, 0.0, 0.0];
        for (word, paper) in [(&s3, s3_paper), (&s4, s4_paper)] {
            let v = word.eval_at(&family, q)?;
            let scale = paper.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for (a, b) in v.iter().zip(&paper) {
                assert!(
                    (a - b).abs() <= 1e-14 * scale,
                    "{v:?} vs paper {paper:?} at {q:?}"
                );
            }
        }
    }
    Ok(())
}

#[test]
fn delta_star_has_dimension_four_one_constraint_is_holonomic() -> Result<()> {
    let (_, family, domain, points) = setup()?;
    let policy = RankPolicy::default();
    let scales = domain.scales();
    let w = words();
    // Δ = span{s1, s2} is not involutive; span{s1, s2, s3, s4} is, with rank 4 everywhere.
    for q in &points {
        let delta = involutivity_at(&family, &w[..2], q, &scales, &policy)?;
        assert!(!delta.involutive);
        assert_eq!((delta.span.rank, delta.augmented.rank), (2, 3));
        assert_eq!(delta.escaping_pairs, vec![(0, 1)]);
        let star = involutivity_at(&family, &w, q, &scales, &policy)?;
        assert!(star.involutive, "span{{s1..s4}} not involutive at {q:?}");
        assert_eq!(star.span.rank, 4);
        assert!(
            star.span.margin > 1e6,
            "rank-4 decision margin {} at {q:?}",
            star.span.margin
        );
    }
    let closure = involutive_closure(&family, &w[..2], &points, &scales, &policy, 6)?;
    assert_eq!(closure.dim, 4);
    assert!(closure.complete);
    assert!(closure.singular_samples.is_empty());
    let names: Vec<String> = closure
        .basis
        .iter()
        .map(|b| b.display(&family).to_string())
        .collect();
    assert_eq!(names, ["s1", "s2", "[s1,s2]", "[s1,[s1,s2]]"]);
    // k = 5 − dim Δ* constraints are holonomic; of the three, the others are nonholonomic.
    let holonomic = family.dim() - closure.dim;
    assert_eq!((holonomic, 3 - holonomic), (1, 2));
    Ok(())
}

#[test]
fn the_holonomic_constraint_is_equation_9() -> Result<()> {
    // φ − c (θ₁ − θ₂) is constant along every field of Δ*: its differential
    // (0, 0, 1, −c, c) annihilates the basis, so φ = c (θ₁ − θ₂) (9) is the integral.
    let (params, family, _, points) = setup()?;
    let c = params.c();
    let differential = [0.0, 0.0, 1.0, -c, c];
    for q in &points {
        for word in &words() {
            let v = word.eval_at(&family, q)?;
            let dot: f64 = v.iter().zip(&differential).map(|(a, b)| a * b).sum();
            assert!(dot.abs() < 1e-16, "d(φ − c(θ1 − θ2)) · {word:?} = {dot}");
        }
    }
    Ok(())
}
