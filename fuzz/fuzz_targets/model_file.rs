//! Fuzz target: the model-file reader and compiler on arbitrary text, then the engine on what
//! compiles. No input may panic; every error but a missing key has a line and a column; a
//! compiled model evaluates to finite numbers or a typed error.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lieflow_core::{ControlAffine, LieError, ad_sequence, lie_derivatives};
use lieflow_expr::{ErrorKind, ExprModel};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let model = match ExprModel::parse(text, "fuzz.toml") {
        Ok(model) => model,
        Err(error) => {
            assert!(
                error.location.is_some() || matches!(error.kind, ErrorKind::MissingKey { .. }),
                "error without a position: {error}"
            );
            return;
        }
    };
    let domain = model.signature().domain();
    let centre: Vec<f64> = domain
        .lo()
        .iter()
        .zip(domain.hi())
        .map(|(lo, hi)| 0.5 * (lo + hi))
        .collect();
    match lie_derivatives(&model, &centre, 3) {
        Ok(v) => assert!(v.iter().all(|v| v.is_finite()), "silent non-finite value"),
        Err(e) => assert!(matches!(e, LieError::NonFinite { .. }), "{e}"),
    }
    match ad_sequence(&model, &centre, 2) {
        Ok(v) => assert!(v.iter().all(|a| a.iter().all(|v| v.is_finite()))),
        Err(e) => assert!(matches!(e, LieError::NonFinite { .. }), "{e}"),
    }
    let _ = model.diagnose(&centre);
});
