//! The Lie algebra rank condition and involutivity on systems with known answers.

use lieflow::core::{
    Algebra, ControlAffine, Domain, InputFields, LieWord, RankPolicy, Result, Sampling, Scalar,
    Signature, accessibility, involutivity_at,
};
use lieflow::models::{FlexibleJoint, ReducedRobot, RobotOutput, RobotParams};

/// Brockett's nonholonomic integrator ẋ = u₁, ẏ = u₂, ż = x u₂ − y u₁ (Brockett 1983):
/// drift-free, span{g₁, g₂} not involutive, [g₁, g₂] = (0, 0, 2) completes the tangent space.
struct Brockett(Signature);

impl ControlAffine for Brockett {
    fn signature(&self) -> &Signature {
        &self.0
    }
    fn drift<S: Scalar>(&self, _x: &[S], f: &mut [S]) {
        f.fill(S::zero());
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        g.copy_from_slice(&[S::one(), S::zero(), -x[1], S::zero(), S::one(), x[0]]);
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y.copy_from_slice(x);
    }
}

/// ẋ₁ = x₁, ẋ₂ = 2 x₂ + u: a linear system whose first mode no input reaches. It is
/// accessible (the drift moves x₁) but not strongly accessible (𝒞₀ = span{e₂}).
struct Uncontrollable(Signature);

impl ControlAffine for Uncontrollable {
    fn signature(&self) -> &Signature {
        &self.0
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        f[0] = x[0];
        f[1] = x[1] * 2.0;
    }
    fn input_fields<S: Scalar>(&self, _x: &[S], g: &mut [S]) {
        g.copy_from_slice(&[S::zero(), S::one()]);
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[1];
    }
}

fn brockett() -> Result<Brockett> {
    Ok(Brockett(Signature::new(
        "brockett",
        &["x", "y", "z"],
        &["u1", "u2"],
        &["x", "y", "z"],
        Domain::cube(3, 1.0)?,
    )?))
}

#[test]
fn brockett_integrator_is_controllable_but_not_involutive() -> Result<()> {
    let system = brockett()?;
    let report = accessibility(
        &system,
        Algebra::InputsOnly,
        &Sampling::default(),
        &RankPolicy::default(),
    )?;
    assert_eq!(report.rank, 3);
    assert!(report.accessible);
    assert_eq!(report.basis, ["g_u1", "g_u2", "[g_u1,g_u2]"]);
    assert!(report.closure.singular_samples.is_empty());
    let bracket = LieWord::bracket(LieWord::Generator(0), LieWord::Generator(1));
    assert_eq!(
        bracket.eval_at(&InputFields(&system), &[0.3, -0.2, 0.1])?,
        [0.0, 0.0, 2.0]
    );
    let words = [LieWord::Generator(0), LieWord::Generator(1)];
    let inv = involutivity_at(
        &InputFields(&system),
        &words,
        &[0.3, -0.2, 0.1],
        &[2.0; 3],
        &RankPolicy::default(),
    )?;
    assert!(!inv.involutive);
    assert_eq!((inv.span.rank, inv.augmented.rank), (2, 3));
    Ok(())
}

#[test]
fn uncontrollable_linear_system_is_accessible_but_not_strongly() -> Result<()> {
    let system = Uncontrollable(Signature::new(
        "uncontrollable",
        &["x1", "x2"],
        &["u"],
        &["y"],
        Domain::cube(2, 1.0)?,
    )?);
    let (sampling, policy) = (Sampling::default(), RankPolicy::default());
    let with_drift = accessibility(&system, Algebra::WithDrift, &sampling, &policy)?;
    assert_eq!(with_drift.rank, 2);
    let strong = accessibility(&system, Algebra::Strong, &sampling, &policy)?;
    assert_eq!(strong.rank, 1);
    assert!(!strong.accessible);
    Ok(())
}

#[test]
fn robot_and_flexible_joint_are_strongly_accessible() -> Result<()> {
    let (sampling, policy) = (Sampling::default(), RankPolicy::default());
    let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::LookAhead)?;
    let report = accessibility(&robot, Algebra::Strong, &sampling, &policy)?;
    assert_eq!((report.rank, report.n), (6, 6));
    let joint = FlexibleJoint::new(1.2, 0.8, 0.4, 2.5)?;
    let report = accessibility(&joint, Algebra::Strong, &sampling, &policy)?;
    assert_eq!(report.rank, 4);
    // The flexible joint's algebra is spanned by g and ad_f g, ad_f² g, ad_f³ g.
    assert_eq!(
        report.basis,
        ["g_u", "[f,g_u]", "[f,[f,g_u]]", "[f,[f,[f,g_u]]]"]
    );
    Ok(())
}

#[test]
fn the_drift_free_robot_needs_the_drift() -> Result<()> {
    // The reduced robot's input fields are constant: Lie{g} has rank 2 only.
    let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::Center)?;
    let report = accessibility(
        &robot,
        Algebra::InputsOnly,
        &Sampling::default(),
        &RankPolicy::default(),
    )?;
    assert_eq!(report.rank, 2);
    assert!(!report.accessible);
    Ok(())
}
