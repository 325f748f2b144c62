//! Lie derivatives and brackets of the Yun–Yamamoto mobile robot.
//!
//! Run with `cargo run --release --example robot_lie`. Prints, at one state of the reduced
//! system (30): the Lie derivatives of the look-ahead output (orders up to 3 also by nested
//! dual numbers, for comparison), the decoupling matrices of both outputs, the fields ad_f^k g,
//! and the constraint analysis of section 2.1 (Δ* and the number of holonomic constraints).

use lieflow::core::{
    Algebra, Drift, LieDerivative, LieWord, Output, RankPolicy, Sampling, accessibility,
    ad_sequence, eval_at, involutive_closure, lie_derivatives, mixed_lie_derivatives,
};
use lieflow::models::{ConstraintFields, ReducedRobot, RobotOutput, RobotParams};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let params = RobotParams::default();
    let look = ReducedRobot::new(params, RobotOutput::LookAhead)?;
    let center = ReducedRobot::new(params, RobotOutput::Center)?;
    // x = (x1, x2, θ1, θ2, η1, η2): heading φ = c(θ1 − θ2) = 0.3 rad, turning left.
    let x = [0.2, -0.1, 2.0, -1.0, 1.5, 0.5];
    println!("Yun & Yamamoto (1992), reduced system (30), parameters {params:?}");
    println!("state x = {x:?}\n");

    println!(
        "L_f^k h of the look-ahead output (46): Taylor propagation on the recorded graph; k <= 3 against nested dual numbers"
    );
    let table = lie_derivatives(&look, &x, 8)?;
    // The same derivatives by one dual level per order on the model's own code.
    let (f, h) = (Drift(&look), Output(&look));
    let l1 = LieDerivative::new(&f, &h)?;
    let l2 = LieDerivative::new(&f, &l1)?;
    let l3 = LieDerivative::new(&f, &l2)?;
    let nested = [
        eval_at(&h, &x)?,
        eval_at(&l1, &x)?,
        eval_at(&l2, &x)?,
        eval_at(&l3, &x)?,
    ];
    for k in 0..=8 {
        let against = match nested.get(k) {
            Some(dual) => {
                let diff = (0..2)
                    .map(|i| (table[(k, i)] - dual[i]).abs() / table.row(k).amax().max(1e-300))
                    .fold(0.0, f64::max);
                let verdict = if diff < 1e-12 { "< 1e-12" } else { "LARGE" };
                format!("   |graph - duals| / |graph| = {verdict}")
            }
            None => String::new(),
        };
        println!(
            "  k = {k}:  {:+.12e}  {:+.12e}{against}",
            table[(k, 0)],
            table[(k, 1)]
        );
    }

    for (name, system, k) in [
        ("centre point (31)", &center, 1),
        ("look-ahead point (46)", &look, 1),
    ] {
        let a = &mixed_lie_derivatives(system, &x, k)?[k];
        let det = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)];
        println!("\ndecoupling matrix [L_gj L_f h_i] of the {name}:");
        println!(
            "  [{:+.9} {:+.9}]\n  [{:+.9} {:+.9}]   det = {det:+.9e}",
            a[(0, 0)],
            a[(0, 1)],
            a[(1, 0)],
            a[(1, 1)]
        );
    }
    let c = params.c();
    println!(
        "  paper: det Φ = -2 c² b L = {:+.9e}",
        -2.0 * c * c * params.b * params.look_ahead
    );

    println!("\nad_f^k g_j (columns j = 1, 2):");
    for (k, m) in ad_sequence(&look, &x, 3)?.iter().enumerate() {
        for j in 0..2 {
            let v: Vec<String> = m.column(j).iter().map(|v| format!("{v:+.6}")).collect();
            println!("  ad_f^{k} g{} = ({})", j + 1, v.join(", "));
        }
    }

    println!("\nsection 2.1: constraint fields s1, s2 on q = (x1, x2, phi, theta1, theta2)");
    let family = ConstraintFields::new(params);
    let q = [0.3, -0.7, 0.9, 1.5, -2.0];
    let s3 = LieWord::bracket(LieWord::Generator(0), LieWord::Generator(1));
    let s4 = LieWord::bracket(LieWord::Generator(0), s3.clone());
    for (name, w) in [("s3 = [s1,s2]", &s3), ("s4 = [s1,s3]", &s4)] {
        let v: Vec<String> = w
            .eval_at(&family, &q)?
            .iter()
            .map(|v| format!("{v:+.6}"))
            .collect();
        println!("  {name} at q = {q:?}: ({})", v.join(", "));
    }
    let domain = lieflow::core::Domain::cube(5, 3.0)?;
    let points = Sampling::default().points(&domain)?;
    let generators = [LieWord::Generator(0), LieWord::Generator(1)];
    let closure = involutive_closure(
        &family,
        &generators,
        &points,
        &domain.scales(),
        &RankPolicy::default(),
        4,
    )?;
    let basis: Vec<String> = closure
        .basis
        .iter()
        .map(|w| w.display(&family).to_string())
        .collect();
    println!(
        "  dim Δ* = {} over {} samples (basis {}), so {} constraint(s) holonomic, {} nonholonomic",
        closure.dim,
        points.len(),
        basis.join(", "),
        5 - closure.dim,
        3 - (5 - closure.dim)
    );

    let acc = accessibility(
        &look,
        Algebra::WithDrift,
        &Sampling::default(),
        &RankPolicy::default(),
    )?;
    println!(
        "\naccessibility algebra of (30): rank {} of n = {} (basis {})",
        acc.rank,
        acc.n,
        acc.basis.join(", ")
    );
    Ok(())
}
