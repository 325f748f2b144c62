//! How far computed values are from printed ones.

/// The largest |computed − printed| over the pairs, relative to the largest |printed|
/// (or 1 when all printed values vanish): 0 means the printed formula is reproduced exactly.
pub(crate) fn relative_deviation(pairs: impl IntoIterator<Item = (f64, f64)>) -> f64 {
    let (mut gap, mut size) = (0.0f64, 0.0f64);
    for (computed, printed) in pairs {
        gap = gap.max((computed - printed).abs());
        size = size.max(printed.abs());
    }
    if size > 0.0 { gap / size } else { gap }
}

/// Agreement to the engine's precision: a relative deviation below 1e-12.
pub(crate) const AGREES: f64 = 1e-12;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deviation_is_relative_to_the_printed_size() {
        assert_eq!(relative_deviation([(2.0, 2.0), (1.0, 1.0)]), 0.0);
        assert_eq!(relative_deviation([(3.0, 2.0), (1.0, 1.0)]), 0.5);
        assert_eq!(relative_deviation([(1e-3, 0.0)]), 1e-3);
    }
}
