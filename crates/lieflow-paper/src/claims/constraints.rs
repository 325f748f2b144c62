//! Section 2.1: the constraints (5)–(9), classified by the involutive closure of span S.

use lieflow_core::{
    Domain, FieldFamily, LieWord, RankPolicy, Sampling, involutive_closure, majority,
    numerical_rank, span_at,
};
use lieflow_models::{ConstraintFields, RobotParams, constraint_matrix};
use nalgebra::DMatrix;

use crate::deviation::{AGREES, relative_deviation};
use crate::{Claim, Figure, Result, Verdict};

/// Three constraints A(q) q̇ = 0 on q = (x₁, x₂, φ, θ₁, θ₂); Δ = span{s₁, s₂} = ker A(q);
/// dim Δ* = 5 − k gives k holonomic constraints. Checks s₃ = [s₁, s₂], s₄ = [s₁, s₃] against
/// the printed formulas and that dφ − c dθ₁ + c dθ₂ annihilates Δ* (the holonomic
/// constraint (9), φ = c(θ₁ − θ₂) + const).
pub(crate) fn constraints(params: &RobotParams, sampling: &Sampling) -> Result<Claim> {
    let family = ConstraintFields::new(*params);
    let domain = Domain::new(
        vec![-1.0, -1.0, -3.2, -10.0, -10.0],
        vec![1.0, 1.0, 3.2, 10.0, 10.0],
    )?;
    let points = sampling.points(&domain)?;
    let policy = RankPolicy::default();
    let generators = [LieWord::Generator(0), LieWord::Generator(1)];
    let closure = involutive_closure(
        &family,
        &generators,
        &points,
        &domain.scales(),
        &policy,
        // A basis of Δ* has at most n words, each a bracket of earlier ones.
        family.dim(),
    )?;
    let s3 = LieWord::bracket(generators[0].clone(), generators[1].clone());
    let s4 = LieWord::bracket(generators[0].clone(), s3.clone());
    let (r, c) = (params.r, params.c());
    let (mut null_space, mut brackets, mut holonomic) = (Vec::new(), Vec::new(), Vec::new());
    let mut ranks_of_a = Vec::with_capacity(points.len());
    for q in &points {
        let q5 = [q[0], q[1], q[2], q[3], q[4]];
        let a = constraint_matrix(params, &q5);
        let a = DMatrix::from_fn(3, 5, |i, j| a[i][j]);
        ranks_of_a.push(numerical_rank(&a.transpose(), &[1.0; 5], &policy)?.rank);
        let s = span_at(&family, &generators, q)?;
        null_space.extend((&a * &s).iter().map(|&x| (x, 0.0)));
        let (sin, cos) = q[2].sin_cos();
        let printed_s3 = [-r * c * sin, r * c * cos, 0.0, 0.0, 0.0];
        let printed_s4 = [-r * c * c * cos, -r * c * c * sin, 0.0, 0.0, 0.0];
        for (word, printed) in [(&s3, printed_s3), (&s4, printed_s4)] {
            let v = word.eval_at(&family, q)?;
            brackets.extend(v.iter().copied().zip(printed));
        }
        // The covector of (9) on every basis field of Δ*, against the field's size.
        let basis = span_at(&family, &closure.basis, q)?;
        for column in basis.column_iter() {
            let w = column[2] - c * column[3] + c * column[4];
            holonomic.push((w / column.amax().max(f64::MIN_POSITIVE), 0.0));
        }
    }
    let n = family.dim();
    let k = majority(&ranks_of_a);
    let holonomic_count = n - closure.dim;
    let nonholonomic = k.saturating_sub(holonomic_count);
    let null_gap = relative_deviation(null_space);
    let bracket_gap = relative_deviation(brackets);
    let holonomic_gap = relative_deviation(holonomic);
    let reproduced = closure.dim == 4
        && holonomic_count == 1
        && closure.complete
        && bracket_gap < AGREES
        && holonomic_gap < AGREES
        && null_gap < AGREES;
    Ok(Claim {
        id: "constraints",
        section: "2.1",
        equations: "(5)–(9)",
        paper: "three constraints; Δ = span{s₁, s₂} is not involutive, Δ* = span{s₁, s₂, s₃, s₄} \
                has dimension 4: two constraints are nonholonomic and one, φ = c(θ₁ − θ₂) (9), \
                is holonomic",
        finding: format!(
            "dim Δ* = {} (basis {}): {holonomic_count} holonomic and {nonholonomic} \
             nonholonomic constraint(s); dφ − c dθ₁ + c dθ₂ annihilates Δ*",
            closure.dim,
            closure
                .basis
                .iter()
                .map(|w| w.display(&family).to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        computed: vec![
            Figure::new("samples", points.len()),
            Figure::new("rank A(q) (constraints k)", k),
            Figure::new("max |A(q) S(q)|", null_gap),
            Figure::new("dim Δ", n - k),
            Figure::new("dim Δ*", closure.dim),
            Figure::new("holonomic", holonomic_count),
            Figure::new("nonholonomic", nonholonomic),
            Figure::new("s₃, s₄ vs printed: relative deviation", bracket_gap),
            Figure::new(
                "(9) on Δ*: max relative |⟨dφ − c dθ₁ + c dθ₂, v⟩|",
                holonomic_gap,
            ),
            Figure::new("smallest rank margin", closure.min_margin),
        ],
        verdict: if reproduced {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        },
        errata: vec![7],
    })
}
