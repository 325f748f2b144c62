//! The catalogue by name (`lieflow_models::catalogue`): every built-in builds with its
//! defaults into a runtime system equal to its Rust model, overrides apply, and unknown
//! names, unknown parameters and invalid values are errors carrying what was asked and what
//! exists.

use lieflow_core::{ControlAffine, System};
use lieflow_models::catalogue::{self, BUILTINS, CatalogueError, MAX_CHAINED_STATES};
use lieflow_models::{ChainedForm, Pvtol, ReducedRobot, RobotOutput, RobotParams};

type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;

fn params(list: &[(&str, f64)]) -> Vec<(String, f64)> {
    list.iter().map(|(k, v)| ((*k).to_string(), *v)).collect()
}

/// f, g and h of the catalogue's system and of the model itself, bit for bit, at seeded
/// points of the model's domain.
fn same_fields(system: &System, model: &impl ControlAffine) -> Result<()> {
    assert_eq!(system.signature(), model.signature());
    let reference = System::snapshot(model)?;
    let points = lieflow_core::Sampling::new(8, 3)?.points(model.signature().domain())?;
    for x in &points {
        assert_eq!(system.fields_at(x)?, reference.fields_at(x)?, "at {x:?}");
    }
    Ok(())
}

#[test]
fn every_builtin_builds_with_its_defaults() -> Result<()> {
    let mut names: Vec<&str> = BUILTINS.iter().map(|b| b.name).collect();
    assert_eq!(names.len(), 14);
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), 14, "names are unique");
    for b in BUILTINS {
        let system = b.system(&[])?;
        let s = system.signature();
        assert!(s.n() > 0 && s.m() > 0 && s.p() > 0, "{}", b.name);
        assert_eq!(
            b.values(&[])?,
            b.params.iter().map(|p| p.default).collect::<Vec<_>>()
        );
    }
    Ok(())
}

#[test]
fn the_catalogue_records_the_models_with_the_parameters_asked_for() -> Result<()> {
    same_fields(
        &catalogue::builtin("pvtol", &params(&[("epsilon", 0.25)]))?,
        &Pvtol::new(0.25)?,
    )?;
    let robot = RobotParams {
        look_ahead: 0.2,
        b: 0.5,
        ..RobotParams::default()
    };
    same_fields(
        &catalogue::builtin(
            "robot_reduced_look_ahead",
            &params(&[("L", 0.2), ("b", 0.5)]),
        )?,
        &ReducedRobot::new(robot, RobotOutput::LookAhead)?,
    )?;
    // The chained form: 5 states by default, n from --param.
    same_fields(
        &catalogue::builtin("chained_form", &[])?,
        &ChainedForm::new(5)?,
    )?;
    let chained = catalogue::builtin("chained_form", &params(&[("n", 8.0)]))?;
    same_fields(&chained, &ChainedForm::new(8)?)?;
    assert_eq!(chained.signature().n(), 8);
    Ok(())
}

#[test]
fn unknown_names_and_parameters_list_what_exists() {
    let error = catalogue::builtin("no_such_model", &[]).map(|_| ()).err();
    let Some(CatalogueError::UnknownModel { name, known }) = &error else {
        panic!("{error:?}");
    };
    assert_eq!(name, "no_such_model");
    assert_eq!(known.len(), BUILTINS.len());
    assert!(known.contains(&"chained_form"));
    let message = error.map(|e| e.to_string()).unwrap_or_default();
    assert!(
        message.starts_with(
            "no built-in model `no_such_model`: the built-ins are robot_reduced_center, "
        ),
        "{message}"
    );

    let error = catalogue::builtin("kinematic_car", &params(&[("L", 0.5)]))
        .map(|_| ())
        .err();
    assert_eq!(
        error,
        Some(CatalogueError::UnknownParameter {
            model: "kinematic_car",
            name: "L".to_string(),
            known: vec!["wheelbase"],
        })
    );
    let error = catalogue::builtin("unicycle", &params(&[("L", 0.5)]))
        .map(|_| ())
        .err();
    assert_eq!(
        error.map(|e| e.to_string()).as_deref(),
        Some("unknown parameter `L` for unicycle: its parameters are none")
    );
}

#[test]
fn the_chained_form_needs_an_integer_of_at_least_three_states() {
    for n in [2.0, 4.5, -3.0, 0.0, (MAX_CHAINED_STATES + 1) as f64, 1e300] {
        let error = catalogue::builtin("chained_form", &params(&[("n", n)]))
            .map(|_| ())
            .err();
        assert!(
            matches!(
                &error,
                Some(CatalogueError::InvalidParameter {
                    model: "chained_form",
                    name: "n",
                    ..
                })
            ),
            "n = {n}: {error:?}"
        );
        let message = error.map(|e| e.to_string()).unwrap_or_default();
        assert!(message.contains("expected an integer from 3"), "{message}");
    }
    assert!(catalogue::builtin("chained_form", &params(&[("n", 3.0)])).is_ok());
    let error = catalogue::builtin("chained_form", &params(&[("n", f64::NAN)]))
        .map(|_| ())
        .err();
    assert!(
        matches!(error, Some(CatalogueError::InvalidParameter { .. })),
        "{error:?}"
    );
}
