//! Fuzz target: an expression of (x, y) compiled, then evaluated at arbitrary points (finite
//! or not) on f64 and on dual numbers, and through the checked entry points. The first 16
//! bytes are the point, the rest the expression.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lieflow_core::{LieError, SmoothMap, eval_at, jacobian};
use lieflow_expr::ExprMap;
use num_dual::Dual64;

fuzz_target!(|data: &[u8]| {
    if data.len() < 16 {
        return;
    }
    let (point, text) = data.split_at(16);
    let Ok(text) = std::str::from_utf8(text) else {
        return;
    };
    let coordinate = |b: &[u8]| {
        let mut bytes = [0u8; 8];
        bytes.copy_from_slice(b);
        f64::from_le_bytes(bytes)
    };
    let x = [coordinate(&point[..8]), coordinate(&point[8..])];
    let map = match ExprMap::new(&["x", "y"], &[text]) {
        Ok(map) => map,
        Err(error) => {
            assert!(
                error.location.is_some(),
                "error without a position: {error}"
            );
            return;
        }
    };
    let mut out = vec![0.0; map.dim_out()];
    map.eval(&x, &mut out);
    let mut dual = vec![Dual64::from(0.0); map.dim_out()];
    map.eval(
        &[Dual64::new(x[0], 1.0), Dual64::new(x[1], -0.5)],
        &mut dual,
    );
    let finite = x.iter().all(|v| v.is_finite());
    for result in [
        eval_at(&map, &x).map(|v| v),
        jacobian(&map, &x).map(|j| j.as_slice().to_vec()),
    ] {
        match result {
            Ok(v) => assert!(
                finite && v.iter().all(|v| v.is_finite()),
                "silent non-finite"
            ),
            Err(LieError::NonFinite { .. }) => assert!(finite),
            Err(LieError::NonFinitePoint { .. }) => assert!(!finite),
            Err(e) => panic!("unexpected error {e}"),
        }
    }
});
