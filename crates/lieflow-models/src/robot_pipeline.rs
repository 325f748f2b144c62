//! The robot's dynamics (28) and reduced system (30), derived by the lieflow-mech pipeline
//! from [`RobotLagrangian`].

use lieflow_core::{ControlAffine, Domain, RankPolicy, Sampling, Scalar, Signature};
use lieflow_mech::{
    ComputedTorque, ConstrainedDynamics, ConstraintClassification, ConstraintNullSpace,
    HolonomicLeaf, classify_constraints,
};

use crate::robot::robot_signature;
use crate::{RobotLagrangian, RobotOutput, RobotParams};

/// The leaf system of the robot: q = (x₁, x₂, θ₁, θ₂) after the pipeline eliminated φ.
pub type RobotLeaf = HolonomicLeaf<RobotLagrangian>;

/// The state-space form (28) of the robot on its leaf, as the pipeline builds it.
pub type RobotLeafDynamics = ConstrainedDynamics<RobotLeaf, ConstraintNullSpace>;

/// The annihilator of Δ* may differ from sample to sample by round-off only.
const LINEAR_TOL: f64 = 1e-9;

/// Brackets of depth up to this are searched for Δ*.
const CLOSURE_DEPTH: usize = 6;

/// The robot through the mechanics pipeline, nothing eliminated by hand:
///
/// 1. [`RobotLagrangian`]: K of the body and wheels from the geometry, the constraints (5),
///    q = (x₁, x₂, φ, θ₁, θ₂);
/// 2. S(q) from A(q), the dependent velocities chosen by column pivoting (they come out as
///    ẋ₁, ẋ₂, φ̇, so η = (θ̇₁, θ̇₂) and S is the paper's (6));
/// 3. the classification by Δ* = span{s₁, s₂, `[s₁,s₂]`, `[s₁,[s₁,s₂]]`}: dim 4, so one
///    holonomic constraint (its differential (0, 0, 1, −c, c) = (A₃ − A₂)/2b, the paper's
///    (8)) and two nonholonomic ones;
/// 4. the leaf φ − c θ₁ + c θ₂ = 0 (the paper's (9)), coordinates (x₁, x₂, θ₁, θ₂), with
///    the constraint rows that stay independent;
/// 5. S again on the leaf, M, V, Ṡη and the state-space form (28) with x = (q, η).
#[derive(Debug, Clone)]
pub struct RobotPipeline {
    full_basis: ConstraintNullSpace,
    classification: ConstraintClassification,
    dynamics: RobotLeafDynamics,
    params: RobotParams,
}

impl RobotPipeline {
    /// Runs the pipeline for the robot with `params` (64 seeded samples plus probes for the
    /// classification, the engine's default rank policy).
    pub fn new(params: RobotParams) -> lieflow_mech::Result<Self> {
        let lagrangian = RobotLagrangian::new(params)?;
        let full_basis = ConstraintNullSpace::automatic(&lagrangian)?;
        let classification = classify_constraints(
            &lagrangian,
            &full_basis,
            &Sampling::default(),
            &RankPolicy::default(),
            CLOSURE_DEPTH,
        )?;
        let levels = vec![0.0; classification.holonomic];
        let leaf = HolonomicLeaf::new(lagrangian, &classification, &levels, LINEAR_TOL)?;
        let basis = ConstraintNullSpace::automatic(&leaf)?;
        let speeds = Domain::new(vec![-2.0, -2.0], vec![2.0, 2.0])?;
        let dynamics = ConstrainedDynamics::new(leaf, basis, &speeds)?;
        Ok(Self {
            full_basis,
            classification,
            dynamics,
            params,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &RobotParams {
        &self.params
    }

    /// The mechanical system on q = (x₁, x₂, φ, θ₁, θ₂).
    pub fn lagrangian(&self) -> &RobotLagrangian {
        self.dynamics.system().system()
    }

    /// The null-space basis of A(q) (5) on the five coordinates.
    pub fn full_basis(&self) -> &ConstraintNullSpace {
        &self.full_basis
    }

    /// The classification of the three constraints.
    pub fn classification(&self) -> &ConstraintClassification {
        &self.classification
    }

    /// The leaf system, q = (x₁, x₂, θ₁, θ₂).
    pub fn leaf(&self) -> &RobotLeaf {
        self.dynamics.system()
    }

    /// The state-space form (28) on the leaf, with output y = q.
    pub fn leaf_dynamics(&self) -> &RobotLeafDynamics {
        &self.dynamics
    }

    /// The dynamics (28) with the robot's state names, box and the chosen output.
    pub fn dynamics(&self, output: RobotOutput) -> lieflow_mech::Result<PipelineRobotDynamics> {
        let signature = robot_signature("robot_dynamics_pipeline", &["tau1", "tau2"], output)?;
        Ok(PipelineRobotDynamics {
            dynamics: self.dynamics.clone(),
            output,
            params: self.params,
            signature,
        })
    }

    /// The reduced system (30): the dynamics under the computed torque (29).
    pub fn reduced(&self, output: RobotOutput) -> lieflow_mech::Result<PipelineReducedRobot> {
        let signature = robot_signature("robot_reduced_pipeline", &["mu1", "mu2"], output)?;
        Ok(PipelineReducedRobot {
            closed_loop: ComputedTorque::new(self.dynamics.clone())?,
            output,
            params: self.params,
            signature,
        })
    }
}

/// The robot's dynamics (28), ẋ = f(x) + g(x) τ on x = (x₁, x₂, θ₁, θ₂, η₁, η₂), as derived
/// by [`RobotPipeline`]: f = (S η, −(SᵀMS)⁻¹(SᵀMṠη + SᵀV)), g = (0, (SᵀMS)⁻¹ SᵀE), with M, V
/// from the kinetic energy by AD. The same state, inputs and box as
/// [`RobotDynamics`](crate::RobotDynamics), so the two can be compared point by point.
#[derive(Debug, Clone)]
pub struct PipelineRobotDynamics {
    dynamics: RobotLeafDynamics,
    output: RobotOutput,
    params: RobotParams,
    signature: Signature,
}

impl PipelineRobotDynamics {
    /// The pipeline's system underneath (output y = q).
    pub fn inner(&self) -> &RobotLeafDynamics {
        &self.dynamics
    }
}

impl ControlAffine for PipelineRobotDynamics {
    fn signature(&self) -> &Signature {
        &self.signature
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        self.dynamics.drift(x, f);
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        self.dynamics.input_fields(x, g);
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        self.output.eval(&self.params, x, y);
    }
}

/// The robot's reduced system (30), ẋ = f¹(x) + g¹(x) μ, obtained from
/// [`PipelineRobotDynamics`] by the computed-torque feedback τ = (SᵀE)⁻¹(SᵀMṠη + SᵀV +
/// SᵀMS μ) (29): f¹ = (S η, 0), g¹ = (0, I), evaluated as f + gα and gβ.
#[derive(Debug, Clone)]
pub struct PipelineReducedRobot {
    closed_loop: ComputedTorque<RobotLeaf, ConstraintNullSpace>,
    output: RobotOutput,
    params: RobotParams,
    signature: Signature,
}

impl PipelineReducedRobot {
    /// The feedback and closed loop underneath.
    pub fn feedback(&self) -> &ComputedTorque<RobotLeaf, ConstraintNullSpace> {
        &self.closed_loop
    }
}

impl ControlAffine for PipelineReducedRobot {
    fn signature(&self) -> &Signature {
        &self.signature
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        self.closed_loop.drift(x, f);
    }
    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        self.closed_loop.input_fields(x, g);
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        self.output.eval(&self.params, x, y);
    }
}
