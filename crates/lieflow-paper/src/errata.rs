//! The errata of the printed paper, with the figures computed here that show them.

use crate::claims::{InternalMotionErrata, REFERENCE_SPEED};
use crate::{Erratum, Figure};

/// The list of `docs/paper-errata.md`, numbered as there. `internal` carries the figures of
/// the internal-motion errata when that claim could be computed (not for L = 0).
pub(crate) fn errata(internal: Option<&InternalMotionErrata>) -> Vec<Erratum> {
    let mut list = vec![
        Erratum {
            number: 1,
            equation: "(15), the cross term of the kinetic energy",
            printed: "m_c d (θ̇₁ − θ̇₂)(ẋ₂ cos φ − ẋ₁ sin φ)",
            correct: "m_c d c (θ̇₁ − θ̇₂)(ẋ₂ cos φ − ẋ₁ sin φ) = m_c d φ̇ (ẋ₂ cos φ − ẋ₁ sin φ)",
            evidence: "φ = c(θ₁ − θ₂), so the mass centre moves with d φ̇; the kinetic energy \
                       built from the positions of the mass centre and the wheels \
                       (tests/reference/derive_analysis.py) has the factor c",
            computed: vec![],
        },
        Erratum {
            number: 2,
            equation: "(21), M(q), entries (1,3), (1,4), (2,3), (2,4) and their mirrors",
            printed: "∓m_c d sin φ, ±m_c d cos φ",
            correct: "∓m_c d c sin φ, ±m_c d c cos φ (M = ∂²K/∂q̇² of the corrected (15))",
            evidence: "tests/reference/analysis.json, robot_dyn_structure: \
                       M_as_printed_matches_lagrangian = false, \
                       M_with_c_factor_matches_lagrangian = true; V as printed is right",
            computed: vec![],
        },
        Erratum {
            number: 3,
            equation: "(28), the drift f(x)",
            printed: "−(SᵀMS)⁻¹(SᵀMSṠη + SᵀV)",
            correct: "−(SᵀMS)⁻¹(SᵀMṠη + SᵀV)",
            evidence: "(26) and (29) have SᵀMṠη; the printed product SᵀMS·Ṡη multiplies a \
                       2 × 2 matrix with a 4-vector",
            computed: vec![],
        },
        Erratum {
            number: 4,
            equation: "§4.4, ζ̇ of the backward motion",
            printed: "ε/(2c²bL)·[cb sin ψ − cL cos ψ + 1/r; −cb sin ψ − cL cos ψ + 1/r]",
            correct: "ε/(2c²bL)·[cb sin ψ − cL cos ψ + cL; −cb sin ψ − cL cos ψ + cL], \
                      ψ = c(ζ₁ − ζ₂)",
            evidence: "ζ̇ = ż² − ż²* with ż²* = −(ε/r)(1, 1), and ε/r = ε/(2c²bL)·cL since \
                       r = 2cb; the Lyapunov conclusion V̇ = (ε/L) sin²ψ is unaffected",
            computed: vec![],
        },
        Erratum {
            number: 5,
            equation: "(55)–(56)",
            printed: "z₅* = z₆* = −t/r + c₁",
            correct: "z₅* = z₆* = −(1/r)∫ε dt + c₁",
            evidence: "on the straight backward motion both wheels turn at −ε/r; the printed \
                       form holds only for ε ≡ 1",
            computed: vec![],
        },
        Erratum {
            number: 6,
            equation: "§4.4, the forward motion",
            printed: "(ẏ₁, ẏ₂) = (ż₂, ż₄) = (ε, 0)",
            correct: "(ẏ₁, ẏ₂) = (z₂, z₄) = (ε, 0)",
            evidence: "z₂ = L_f h₁ = ẏ₁ by (50), as the backward case writes",
            computed: vec![],
        },
        Erratum {
            number: 7,
            equation: "(8)–(9)",
            printed: "θ_r, θ_l",
            correct: "θ₁, θ₂ (right, left)",
            evidence: "notation only: (2)–(3) use θ₁ for the wheel at +b",
            computed: vec![],
        },
        Erratum {
            number: 8,
            equation: "(19)–(20), the coupling term of the θ-equations",
            printed: "±m_c d (ẍ₂ cos φ − ẍ₁ sin φ)",
            correct: "±m_c d c (ẍ₂ cos φ − ẍ₁ sin φ)",
            evidence: "the missing c of #1 and #2 again: ∂/∂θ̇ of the cross term brings out c; \
                       tests/reference/mech.json (eq19_as_printed_matches = false, \
                       eq19_with_c_matches = true), and the Lagrangian pipeline \
                       (crates/lieflow-models/tests/mech_robot.rs)",
            computed: vec![],
        },
    ];
    if let Some(internal) = internal {
        list[3].computed = vec![
            Figure::new(
                "printed ζ̇ vs computed: relative deviation",
                internal.zeta_printed_gap,
            ),
            Figure::new(
                "corrected ζ̇ vs computed: relative deviation",
                internal.zeta_corrected_gap,
            ),
        ];
        list[4].computed = vec![
            Figure::new(
                format!("computed θ̇ at ε = {REFERENCE_SPEED} m/s (rad/s)"),
                internal.wheel_rate,
            ),
            Figure::new("printed −1/r (rad/s)", internal.printed_wheel_rate),
        ];
    }
    list
}
