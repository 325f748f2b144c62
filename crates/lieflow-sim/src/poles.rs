//! Gains of the linear outer loop from chosen closed-loop poles.

use crate::Result;
use crate::error::finite;

/// The coefficients k₀ … k_{r−1} of the monic polynomial with the given roots,
///
/// ```text
/// Πⱼ (s − pⱼ) = s^r + k_{r−1} s^{r−1} + … + k₁ s + k₀,
/// ```
///
/// so that the tracking error e = y_d − y of the outer loop v = y_d^(r) + Σᵢ kᵢ e^(i) obeys
/// e^(r) + k_{r−1} e^(r−1) + … + k₀ e = 0, whose characteristic roots are the poles pⱼ.
/// Poles must be finite (real; negative for a decaying error).
pub fn gains_from_poles(poles: &[f64]) -> Result<Vec<f64>> {
    let mut coefficients = vec![1.0];
    for &p in poles {
        finite("pole", p)?;
        // (s − p) · Σ cᵢ sⁱ: the new cᵢ = cᵢ₋₁ − p cᵢ.
        let mut next = vec![0.0; coefficients.len() + 1];
        for (i, &c) in coefficients.iter().enumerate() {
            next[i + 1] += c;
            next[i] -= p * c;
        }
        coefficients = next;
    }
    coefficients.pop();
    Ok(coefficients)
}

#[cfg(test)]
mod tests {
    use super::gains_from_poles;

    #[test]
    fn gains_are_the_coefficients_of_the_characteristic_polynomial() -> crate::Result<()> {
        // (s + 1)(s + 2)(s + 3) = s³ + 6 s² + 11 s + 6.
        assert_eq!(gains_from_poles(&[-1.0, -2.0, -3.0])?, vec![6.0, 11.0, 6.0]);
        assert_eq!(gains_from_poles(&[-4.0])?, vec![4.0]);
        assert!(gains_from_poles(&[f64::NAN]).is_err());
        Ok(())
    }
}
