//! The reproduction on the default robot and on parameters where the paper's claims change:
//! L = 0 (the look-ahead point is the centre point) and L < 0 (a point behind the axle, which
//! the robot pushes when moving forward). Expected values are worked out by hand from the
//! paper's formulas, not taken from the code.

use lieflow_analysis::AnalysisConfig;
use lieflow_models::RobotParams;
use lieflow_paper::{Paper, PaperError, Verdict, reproduce, reproduce_claims, set_parameter};

fn figure(paper: &Paper, claim: &str, name: &str) -> serde_json::Value {
    let claim = paper
        .claim(claim)
        .unwrap_or_else(|| panic!("no claim {claim}"));
    claim
        .computed
        .iter()
        .find(|f| f.name == name)
        .unwrap_or_else(|| panic!("no figure {name} in {}", claim.id))
        .value
        .clone()
}

fn verdicts(paper: &Paper) -> Vec<Verdict> {
    paper.abstract_results.iter().map(|r| r.verdict).collect()
}

#[test]
fn default_robot_reproduces_the_five_results_of_the_abstract() -> lieflow_paper::Result<()> {
    let paper = reproduce_claims(&RobotParams::default(), &AnalysisConfig::default())?;
    assert_eq!(
        verdicts(&paper),
        [
            Verdict::Reproduced,
            Verdict::Reproduced,
            Verdict::Reproduced,
            Verdict::Reproduced,
            Verdict::ReproducedWithErrata
        ]
    );
    // Section 2.1: 5 coordinates, 3 constraints, dim Δ* = 4 → 1 holonomic, 2 nonholonomic.
    assert_eq!(figure(&paper, "constraints", "dim Δ*"), 4);
    assert_eq!(figure(&paper, "constraints", "holonomic"), 1);
    assert_eq!(figure(&paper, "constraints", "nonholonomic"), 2);
    // Theorem 1: dim D₁ = 2 (the two inputs), D₂ adds the two fields S η-directions.
    assert_eq!(figure(&paper, "theorem-1", "first non-involutive Dⱼ"), 2);
    // det Φ = −2 c² b L = −2 · 0.1² · 0.75 · 0.5 = −0.0075.
    let det = figure(&paper, "look-ahead", "det A(x) at the first sample");
    let det = det.as_f64().unwrap_or(f64::NAN);
    assert!((det + 0.0075).abs() < 1e-15, "det Φ = {det}");
    // The heading's rate at φ = 0 is ∓ε/L = ∓0.5/0.5 = ∓1 per second.
    let forward = figure(&paper, "internal-motion", "forward dφ̇/dφ at φ = 0 (1/s)");
    let backward = figure(&paper, "internal-motion", "backward dφ̇/dφ at φ = 0 (1/s)");
    assert!((forward.as_f64().unwrap_or(f64::NAN) + 1.0).abs() < 1e-7);
    assert!((backward.as_f64().unwrap_or(f64::NAN) - 1.0).abs() < 1e-7);
    // Every erratum of docs/paper-errata.md is listed, numbered 1 to 8.
    let numbers: Vec<usize> = paper.errata.iter().map(|e| e.number).collect();
    assert_eq!(numbers, [1, 2, 3, 4, 5, 6, 7, 8]);
    Ok(())
}

#[test]
fn look_ahead_zero_degenerates_to_the_centre_point() -> lieflow_paper::Result<()> {
    let mut params = RobotParams::default();
    set_parameter(&mut params, "L", "0")?;
    let paper = reproduce_claims(&params, &AnalysisConfig::default().with_samples(16)?)?;
    let look = paper.claim("look-ahead").map(|c| c.verdict);
    assert_eq!(look, Some(Verdict::Degenerate));
    assert_eq!(figure(&paper, "look-ahead", "generic rank of A(x)"), 1);
    assert_eq!(paper.abstract_results[3].verdict, Verdict::Degenerate);
    assert_eq!(paper.abstract_results[4].verdict, Verdict::Degenerate);
    // The results that do not involve L are unchanged.
    assert_eq!(paper.abstract_results[0].verdict, Verdict::Reproduced);
    assert_eq!(paper.abstract_results[2].verdict, Verdict::Reproduced);
    Ok(())
}

#[test]
fn a_point_behind_the_axle_is_pushed_forward_unstable() -> lieflow_paper::Result<()> {
    // With L < 0, φ̇ = −σ(ε/L) sin φ: forward motion (σ = 1) now has rate +ε/|L|.
    let mut params = RobotParams::default();
    set_parameter(&mut params, "L", "-0.5")?;
    let paper = reproduce_claims(&params, &AnalysisConfig::default().with_samples(16)?)?;
    let forward = figure(&paper, "internal-motion", "forward dφ̇/dφ at φ = 0 (1/s)");
    assert!((forward.as_f64().unwrap_or(f64::NAN) - 1.0).abs() < 1e-7);
    let internal = paper.claim("internal-motion").map(|c| c.verdict);
    assert_eq!(internal, Some(Verdict::NotReproduced));
    // The look-ahead decoupling itself holds for any L ≠ 0: det Φ = +0.0075.
    assert_eq!(paper.abstract_results[3].verdict, Verdict::Reproduced);
    Ok(())
}

#[test]
fn parameters_are_validated() {
    let mut params = RobotParams::default();
    assert!(matches!(
        set_parameter(&mut params, "wheelbase", "1"),
        Err(PaperError::UnknownParameter { .. })
    ));
    for (name, value) in [
        ("b", "0"),
        ("r", "-0.1"),
        ("m_w", "-1"),
        ("L", "nan"),
        ("d", "x"),
    ] {
        assert!(
            matches!(
                set_parameter(&mut params, name, value),
                Err(PaperError::InvalidParameter { .. })
            ),
            "{name}={value} accepted"
        );
    }
    assert_eq!(
        params,
        RobotParams::default(),
        "a rejected value changed the robot"
    );
    assert!(set_parameter(&mut params, "I_c", "10").is_ok());
    assert_eq!(params.i_c, 10.0);
}

#[test]
fn paper_json_holds_every_claim_with_its_statement_figures_and_verdict()
-> Result<(), Box<dyn std::error::Error>> {
    let paper = reproduce(
        &RobotParams::default(),
        &AnalysisConfig::default().with_samples(8)?,
    )?;
    let dir = std::env::temp_dir().join(format!("lieflow-paper-{}", std::process::id()));
    let files = paper.write_to(&dir)?;
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&files[0])?)?;
    let fresh: Vec<(std::path::PathBuf, Vec<u8>)> = files
        .iter()
        .map(|f| std::fs::read(f).map(|bytes| (f.clone(), bytes)))
        .collect::<Result<_, _>>()?;
    let fresh_bytes = |path: &std::path::PathBuf| -> Result<Vec<u8>, String> {
        fresh
            .iter()
            .find(|(p, _)| p == path)
            .map(|(_, b)| b.clone())
            .ok_or_else(|| format!("{} was not read", path.display()))
    };
    std::fs::remove_dir_all(&dir)?;
    let claims = json["claims"].as_array().ok_or("claims is not an array")?;
    assert_eq!(claims.len(), 9);
    for claim in claims {
        for key in [
            "id",
            "section",
            "equations",
            "paper",
            "finding",
            "computed",
            "verdict",
        ] {
            assert!(!claim[key].is_null(), "claim without {key}: {claim}");
        }
    }
    assert_eq!(json["abstract_results"].as_array().map(Vec::len), Some(5));
    // Two look-ahead runs and three centre-point runs, each a CSV and its plots.
    let simulations = json["simulations"]
        .as_array()
        .ok_or("simulations is not an array")?;
    assert_eq!(simulations.len(), 5);
    for sim in simulations {
        assert_eq!(sim["verdict"], "reproduced", "{sim}");
    }
    assert!(
        files
            .iter()
            .any(|f| f.ends_with("look-ahead-backward_internal.svg"))
    );
    assert!(files.iter().any(|f| f.ends_with("centre-circle.csv")));
    // The plots of docs/paper.md are this output: they must not drift from the code.
    let figures = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/figures");
    for entry in std::fs::read_dir(&figures)? {
        let committed = entry?.path();
        let name = committed.file_name().ok_or("a file name")?;
        let written = files
            .iter()
            .find(|f| f.file_name() == Some(name))
            .ok_or_else(|| format!("{} is not written by the report", committed.display()))?;
        assert!(
            std::fs::read(&committed)? == fresh_bytes(written)?,
            "{} differs from the report's output: regenerate it with `lieflow paper --out DIR`",
            committed.display()
        );
    }
    assert_eq!(json["parameters"]["L"], 0.5);
    for erratum in json["errata"].as_array().ok_or("errata is not an array")? {
        for key in ["equation", "printed", "correct", "evidence"] {
            assert!(erratum[key].is_string(), "erratum without {key}: {erratum}");
        }
    }
    Ok(())
}

#[test]
fn a_look_ahead_of_a_nanometre_is_undecided_not_flipped() -> lieflow_paper::Result<()> {
    // L = 1e-9 m: det Φ = −2c²bL = −1.5e-11 against entries of size cb = 0.075, a condition
    // number of b/L = 7.5e8, within a factor of a few of the rank threshold 1e-9.
    let mut params = RobotParams::default();
    set_parameter(&mut params, "L", "1e-9")?;
    let paper = reproduce_claims(&params, &AnalysisConfig::default().with_samples(16)?)?;
    assert_eq!(
        paper.claim("look-ahead").map(|c| c.verdict),
        Some(Verdict::Undecided)
    );
    let margin = figure(&paper, "look-ahead", "smallest rank margin");
    assert!(
        margin.as_f64().unwrap_or(f64::NAN) < 10.0,
        "margin {margin}"
    );
    assert_eq!(paper.abstract_results[3].verdict, Verdict::Undecided);
    assert_eq!(paper.abstract_results[4].verdict, Verdict::Undecided);
    Ok(())
}

#[test]
fn a_look_ahead_of_a_micrometre_still_decouples() -> lieflow_paper::Result<()> {
    // L = 1e-6 m: condition number 7.5e5, far enough from the threshold to decide.
    let mut params = RobotParams::default();
    set_parameter(&mut params, "L", "1e-6")?;
    let paper = reproduce_claims(&params, &AnalysisConfig::default().with_samples(16)?)?;
    assert_eq!(
        paper.claim("look-ahead").map(|c| c.verdict),
        Some(Verdict::Reproduced),
        "{paper}"
    );
    assert_eq!(paper.abstract_results[3].verdict, Verdict::Reproduced);
    Ok(())
}
