//! The analyses give the catalogue's documented answers.

use lieflow_analysis::{
    AnalysisConfig, Result, decoupling, input_state_linearizability, relative_degree,
};
use lieflow_core::{Algebra, accessibility};
use lieflow_models::{BrockettIntegrator, LinearSystem, NonMinimumPhase, Unicycle};

#[test]
fn linear_controllable_chain() -> Result<()> {
    let system = LinearSystem::controllable_chain()?;
    let config = AnalysisConfig::default();
    let report = input_state_linearizability(&system, &config)?;
    assert!(report.linearizable, "{report}");
    assert_eq!(report.controllability_indices, [2, 1]);
    let (degrees, d) = decoupling(&system, &config)?;
    assert_eq!(degrees.vector, Some(vec![2, 1]));
    assert!(d.static_decouplable);
    Ok(())
}

#[test]
fn linear_uncontrollable_system() -> Result<()> {
    let system = LinearSystem::uncontrollable()?;
    let config = AnalysisConfig::default();
    let report = input_state_linearizability(&system, &config)?;
    assert!(!report.controllable);
    assert!(!report.linearizable);
    assert_eq!(report.distributions.last().map(|d| d.dim), Some(1));
    let strong = accessibility(
        &system,
        Algebra::Strong,
        config.sampling(),
        config.rank_policy(),
    )?;
    assert_eq!(strong.rank, 1);
    let with_drift = accessibility(
        &system,
        Algebra::WithDrift,
        config.sampling(),
        config.rank_policy(),
    )?;
    assert_eq!(with_drift.rank, 2);
    Ok(())
}

#[test]
fn brockett_integrator_is_accessible_not_linearizable() -> Result<()> {
    let system = BrockettIntegrator::new()?;
    let config = AnalysisConfig::default();
    let access = accessibility(
        &system,
        Algebra::InputsOnly,
        config.sampling(),
        config.rank_policy(),
    )?;
    assert!(access.accessible);
    let report = input_state_linearizability(&system, &config)?;
    assert!(!report.linearizable);
    assert!(!report.distributions[0].involutive);
    Ok(())
}

#[test]
fn unicycle_and_non_minimum_phase_degrees() -> Result<()> {
    let config = AnalysisConfig::default();
    let (degrees, d) = decoupling(&Unicycle::new()?, &config)?;
    assert_eq!(degrees.vector, Some(vec![1, 1]));
    assert_eq!(d.generic_rank, 1);
    assert!(!d.static_decouplable);
    assert_eq!(
        relative_degree(&NonMinimumPhase::new()?, &config)?.vector,
        Some(vec![1])
    );
    Ok(())
}

#[test]
fn reports_serialize_to_json() -> std::result::Result<(), Box<dyn std::error::Error>> {
    let config = AnalysisConfig::default().with_samples(8)?;
    let system = Unicycle::new()?;
    let (degrees, d) = decoupling(&system, &config)?;
    let json = serde_json::to_value(&degrees)?;
    assert_eq!(json["vector"], serde_json::json!([1, 1]));
    assert_eq!(json["config"]["sampling"]["count"], serde_json::json!(8));
    let json = serde_json::to_value(&d)?;
    assert_eq!(json["generic_rank"], serde_json::json!(1));
    assert_eq!(json["static_decouplable"], serde_json::json!(false));
    let report = input_state_linearizability(&system, &config)?;
    let json = serde_json::to_value(&report)?;
    assert_eq!(json["linearizable"], serde_json::json!(false));
    Ok(())
}
