//! The whole reproduction: the five results of the abstract, every claim, every erratum.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::{Claim, Erratum, PaperError, ParameterRecord, Result, SimulationRecord, Verdict};

/// One of the five main results listed in the paper's abstract, and how it fared.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AbstractResult {
    /// 1 to 5, as numbered in the abstract.
    pub number: usize,
    /// The result as the abstract states it.
    pub statement: &'static str,
    /// The claims (by id) that decide it.
    pub claims: Vec<&'static str>,
    /// The weakest verdict of those claims and of their simulations.
    pub verdict: Verdict,
}

/// The reproduction of Yun & Yamamoto (1992): written as `paper.json` by [`Paper::write_to`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Paper {
    /// The paper.
    pub title: &'static str,
    /// The robot's parameters.
    pub parameters: ParameterRecord,
    /// Samples drawn by each sampled analysis (plus the probes).
    pub samples: usize,
    /// Their seed.
    pub seed: u64,
    /// The five results of the abstract.
    pub abstract_results: Vec<AbstractResult>,
    /// Every claim, in the order of the paper.
    pub claims: Vec<Claim>,
    /// The closed-loop simulations that show the claims in time.
    pub simulations: Vec<SimulationRecord>,
    /// Every erratum found.
    pub errata: Vec<Erratum>,
}

/// The paper's title and reference.
pub const TITLE: &str = "X. Yun and Y. Yamamoto, On Feedback Linearization of Mobile Robots, \
                         GRASP Lab, University of Pennsylvania, MS-CIS-92-45 (1992)";

/// The abstract's five results and the claims deciding each.
const ABSTRACT: [(&str, &[&str]); 5] = [
    (
        "the system is not input-state linearizable",
        &["theorem-1", "corollary-1"],
    ),
    (
        "with a point on the wheel axis as output, no static state feedback input-output \
         linearizes it",
        &["centre-point"],
    ),
    ("but a dynamic state feedback does", &["dynamic-feedback"]),
    (
        "with a reference point in front of the robot as output, a static state feedback \
         input-output linearizes it",
        &["look-ahead"],
    ),
    (
        "the internal motion is asymptotically stable when the reference point moves forward \
         and unstable when it moves backward",
        &["internal-motion"],
    ),
];

/// The weakest of several verdicts: not reproduced, then undecided, then degenerate, then
/// with errata.
fn weakest(verdicts: impl IntoIterator<Item = Verdict>) -> Verdict {
    let rank = |v: Verdict| match v {
        Verdict::NotReproduced => 0,
        Verdict::Undecided => 1,
        Verdict::Degenerate => 2,
        Verdict::ReproducedWithErrata => 3,
        Verdict::Reproduced => 4,
    };
    verdicts
        .into_iter()
        .min_by_key(|&v| rank(v))
        .unwrap_or(Verdict::NotReproduced)
}

impl Paper {
    /// Assembles the report and judges the abstract's results from the claims.
    pub(crate) fn new(
        parameters: ParameterRecord,
        samples: usize,
        seed: u64,
        claims: Vec<Claim>,
        simulations: Vec<SimulationRecord>,
        errata: Vec<Erratum>,
    ) -> Self {
        let abstract_results = ABSTRACT
            .iter()
            .enumerate()
            .map(|(i, (statement, ids))| AbstractResult {
                number: i + 1,
                statement,
                claims: ids.to_vec(),
                verdict: weakest(
                    claims
                        .iter()
                        .filter(|c| ids.contains(&c.id))
                        .map(|c| c.verdict)
                        .chain(
                            simulations
                                .iter()
                                .filter(|s| ids.contains(&s.claim))
                                .map(|s| s.verdict),
                        ),
                ),
            })
            .collect();
        Self {
            title: TITLE,
            parameters,
            samples,
            seed,
            abstract_results,
            claims,
            simulations,
            errata,
        }
    }

    /// The claim with the given id.
    pub fn claim(&self, id: &str) -> Option<&Claim> {
        self.claims.iter().find(|c| c.id == id)
    }

    /// Writes `paper.json` into `dir` (created if missing), and for each simulation its
    /// trajectory as `<id>.csv` and its plots as `<id>_path.svg`, `<id>_errors.svg` and
    /// `<id>_internal.svg` (the heading φ and the wheel speeds); returns the files written.
    pub fn write_to(&self, dir: &Path) -> Result<Vec<PathBuf>> {
        let io = |path: &Path| {
            let path = path.display().to_string();
            move |source| PaperError::Io { path, source }
        };
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let path = dir.join("paper.json");
        let json = serde_json::to_string_pretty(self).map_err(|e| PaperError::Io {
            path: path.display().to_string(),
            source: std::io::Error::other(e),
        })?;
        std::fs::write(&path, json + "\n").map_err(io(&path))?;
        let mut written = vec![path];
        for sim in &self.simulations {
            let csv = dir.join(format!("{}.csv", sim.id));
            lieflow_sim::write_csv(&csv, &sim.trajectory)?;
            written.push(csv);
            written.extend(lieflow_sim::plot_tracking(
                dir,
                sim.id,
                &sim.trajectory,
                &["phi", "eta1", "eta2"],
            )?);
        }
        Ok(written)
    }
}

impl fmt::Display for Paper {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = &self.parameters;
        writeln!(f, "{}", self.title)?;
        writeln!(
            f,
            "reproduced by lieflow from first principles: b = {}, d = {}, r = {}, m_c = {}, \
             m_w = {}, I_c = {}, I_w = {}, I_m = {}, L = {} (c = r/2b = {}); {} seeded samples \
             (seed {}) per analysis",
            p.b,
            p.d,
            p.r,
            p.m_c,
            p.m_w,
            p.i_c,
            p.i_w,
            p.i_m,
            p.look_ahead,
            p.c,
            self.samples,
            self.seed
        )?;
        writeln!(f, "\nThe five results of the abstract")?;
        for result in &self.abstract_results {
            writeln!(
                f,
                "  ({}) {:<24} {} [{}]",
                result.number,
                result.verdict.to_string(),
                result.statement,
                result.claims.join(", ")
            )?;
        }
        writeln!(
            f,
            "\nClaim by claim: what the paper states, what lieflow computed"
        )?;
        for claim in &self.claims {
            write!(f, "{claim}")?;
        }
        writeln!(f, "\nIn time: closed-loop simulations against closed forms")?;
        for sim in &self.simulations {
            write!(f, "{sim}")?;
        }
        writeln!(f, "\nErrata of the printed paper")?;
        for erratum in &self.errata {
            write!(f, "{erratum}")?;
        }
        Ok(())
    }
}
