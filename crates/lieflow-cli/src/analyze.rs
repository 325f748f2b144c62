//! `lieflow analyze`: the structural report — accessibility, the input-state test, relative
//! degrees, decoupling, the dynamic extension when static feedback cannot decouple, and the
//! dimension of the zero dynamics.

use clap::Args as ClapArgs;
use lieflow_analysis::{
    AnalysisConfig, AnalysisError, ExtensionOutcome, SingularSample, decoupling, dynamic_extension,
    input_state_linearizability, relative_degree,
};
use lieflow_core::{Algebra, Sampling, accessibility};
use serde::Serialize;

use crate::exit::CliError;
use crate::model::{LoadedModel, parse_param};

/// Arguments of `lieflow analyze`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// A model file or the name of a built-in model.
    model: String,
    /// Number of random sample points of the domain (the probes are added).
    #[arg(long, default_value_t = Sampling::DEFAULT_COUNT, value_name = "N")]
    samples: usize,
    /// Seed of the sample points.
    #[arg(long, default_value_t = Sampling::DEFAULT_SEED, value_name = "S")]
    seed: u64,
    /// Override a parameter (repeatable).
    #[arg(long = "param", value_name = "NAME=VALUE", value_parser = parse_param)]
    params: Vec<(String, f64)>,
    /// Print JSON (the schema is in docs/cli.md).
    #[arg(long)]
    json: bool,
}

/// One distribution Dₖ = span{ad_f^i g : i < k} of the input-state test.
#[derive(Debug, Serialize)]
pub struct Distribution {
    /// k.
    pub order: usize,
    /// Its generic dimension.
    pub dim: usize,
    /// Whether it is involutive.
    pub involutive: bool,
}

/// The dynamic extension, when static feedback cannot decouple.
#[derive(Debug, Serialize)]
pub struct Extension {
    /// dim ξ: the integrators added.
    pub integrators: usize,
    /// The relative degrees of the extended system.
    pub relative_degree: Vec<usize>,
    /// Σ rᵢ = n + dim ξ with a nonsingular decoupling matrix.
    pub fully_linearizable: bool,
    /// How the algorithm ended: `Decoupled`, `NotRightInvertible` or `StepLimit`.
    pub outcome: ExtensionOutcome,
    /// The steps taken, in order.
    pub steps: Vec<Step>,
}

/// One step of the dynamic extension.
#[derive(Debug, Serialize)]
pub struct Step {
    /// 1, 2, …
    pub step: usize,
    /// The relative degrees of the system the step starts from.
    pub relative_degree: Vec<usize>,
    /// The generic rank of its decoupling matrix.
    pub decoupling_rank: usize,
    /// The pivot outputs, decoupled by the step's feedback.
    pub pivot_outputs: Vec<String>,
    /// The pivot inputs, solved for.
    pub pivot_inputs: Vec<String>,
    /// The integrators the step adds, named after the pivot outputs whose input they integrate.
    pub integrators: Vec<String>,
}

/// The samples where the decisive decoupling matrix loses rank.
#[derive(Debug, Serialize)]
pub struct SingularSamples {
    /// How many.
    pub count: usize,
    /// The first few: sample index, point, and (as `value`) the rank of the matrix there.
    pub examples: Vec<SingularSample>,
}

/// The output of `lieflow analyze --json`.
#[derive(Debug, Serialize)]
pub struct AnalyzeReport {
    /// The model's name.
    pub model: String,
    /// States.
    pub n: usize,
    /// Inputs.
    pub m: usize,
    /// Outputs.
    pub p: usize,
    /// Random sample points (the probes come on top).
    pub samples: usize,
    /// Their seed.
    pub seed: u64,
    /// Samples skipped because the model (or a bracket of its fields) is not finite there:
    /// the most that any of the analyses skipped.
    pub skipped_samples: usize,
    /// Generic rank of the accessibility algebra Lie{f, g₁, …, g_m}.
    pub accessibility_rank: usize,
    /// Whether D₁ ⊂ … ⊂ Dₙ are involutive and of constant rank, Dₙ of dimension n.
    pub input_state_linearizable: bool,
    /// D₁, …, Dₙ.
    pub distributions: Vec<Distribution>,
    /// Per output, the generic relative degree (null: no input reaches it).
    pub relative_degree: Vec<Option<usize>>,
    /// Per output, the samples where L_g L_f^(r−1) hᵢ vanishes though not identically.
    pub relative_degree_not_well_defined: Vec<usize>,
    /// Generic rank of the decoupling matrix (null when an output has no relative degree).
    pub decoupling_rank: Option<usize>,
    /// Square with a generically nonsingular decoupling matrix.
    pub static_decouplable: bool,
    /// The dynamic extension (null unless square, every degree defined and decoupling singular).
    pub dynamic_extension: Option<Extension>,
    /// n − Σ rᵢ of the decoupled system (with the integrators, after an extension that
    /// decouples); null when no feedback decouples.
    pub zero_dynamics_dim: Option<usize>,
    /// The samples where the decisive decoupling matrix (the extended one after an
    /// extension) has lower rank than generically.
    pub singular_samples: SingularSamples,
}

/// How many singular samples the report lists.
pub const SINGULAR_EXAMPLES: usize = 3;

/// Runs the analyses.
pub fn analyze(loaded: &LoadedModel, config: &AnalysisConfig) -> Result<AnalyzeReport, CliError> {
    let model = &loaded.system;
    let explain = |e: AnalysisError| match e {
        AnalysisError::Engine(e) => loaded.explain(e),
        e => CliError::from(e),
    };
    let s = model.signature();
    let (n, m, p) = (s.n(), s.m(), s.p());
    let access = accessibility(
        model,
        Algebra::WithDrift,
        config.sampling(),
        config.rank_policy(),
    )
    .map_err(|e| loaded.explain(e))?;
    let input_state = input_state_linearizability(model, config).map_err(explain)?;
    let degrees = relative_degree(model, config).map_err(explain)?;
    let mut decoupling_rank = None;
    let mut static_decouplable = false;
    let mut extension = None;
    let mut zero_dynamics_dim = None;
    let mut singular: Vec<SingularSample> = Vec::new();
    if let Some(r) = &degrees.vector {
        let (_, report) = decoupling(model, config).map_err(explain)?;
        decoupling_rank = Some(report.generic_rank);
        static_decouplable = report.static_decouplable;
        singular = report.singular_samples.clone();
        let total: usize = r.iter().sum();
        if static_decouplable {
            zero_dynamics_dim = n.checked_sub(total);
        } else if p == m && p > 0 {
            let ext = dynamic_extension(model, config).map_err(explain)?;
            let e = &ext.report;
            singular = e.final_decoupling.singular_samples.clone();
            if e.outcome == ExtensionOutcome::Decoupled {
                let total: usize = e.relative_degree.iter().sum();
                zero_dynamics_dim = (n + e.integrators).checked_sub(total);
            }
            extension = Some(Extension {
                integrators: e.integrators,
                relative_degree: e.relative_degree.clone(),
                fully_linearizable: e.fully_linearizable,
                outcome: e.outcome,
                steps: e
                    .steps
                    .iter()
                    .map(|s| Step {
                        step: s.step,
                        relative_degree: s.relative_degree.clone(),
                        decoupling_rank: s.decoupling_rank,
                        pivot_outputs: s.pivot_outputs.clone(),
                        pivot_inputs: s.pivot_inputs.clone(),
                        integrators: s.integrators.clone(),
                    })
                    .collect(),
            });
        }
    }
    Ok(AnalyzeReport {
        model: s.name().to_string(),
        n,
        m,
        p,
        samples: config.sampling().count(),
        seed: config.sampling().seed(),
        skipped_samples: access
            .closure
            .skipped
            .len()
            .max(input_state.skipped)
            .max(degrees.skipped),
        accessibility_rank: access.rank,
        input_state_linearizable: input_state.linearizable,
        distributions: input_state
            .distributions
            .iter()
            .map(|d| Distribution {
                order: d.order,
                dim: d.dim,
                involutive: d.involutive,
            })
            .collect(),
        relative_degree: degrees.outputs.iter().map(|o| o.relative_degree).collect(),
        relative_degree_not_well_defined: degrees
            .outputs
            .iter()
            .map(|o| o.not_well_defined.len())
            .collect(),
        decoupling_rank,
        static_decouplable,
        dynamic_extension: extension,
        zero_dynamics_dim,
        singular_samples: SingularSamples {
            count: singular.len(),
            examples: singular.into_iter().take(SINGULAR_EXAMPLES).collect(),
        },
    })
}

/// Runs `lieflow analyze`.
pub fn run(args: &Args) -> Result<(), CliError> {
    let config = AnalysisConfig::default()
        .with_samples(args.samples)
        .and_then(|c| c.with_seed(args.seed))
        .map_err(|e| CliError::Usage(e.to_string()))?;
    let model = LoadedModel::load(&args.model, &args.params)?;
    let report = analyze(&model, &config)?;
    if args.json {
        crate::json::print(&report)
    } else {
        crate::json::print_text(&text(&report))
    }
}

fn list<T: ToString>(v: &[T]) -> String {
    v.iter().map(T::to_string).collect::<Vec<_>>().join(", ")
}

/// The report for people.
fn text(r: &AnalyzeReport) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let yes = |b: bool| if b { "yes" } else { "no" };
    let _ = writeln!(
        out,
        "{} (n = {}, m = {}, p = {}; {} samples, seed {})",
        r.model, r.n, r.m, r.p, r.samples, r.seed
    );
    if r.skipped_samples > 0 {
        let _ = writeln!(
            out,
            "skipped {} samples where the model is not finite",
            r.skipped_samples
        );
    }
    let _ = writeln!(
        out,
        "accessibility rank: {} of {} ({})",
        r.accessibility_rank,
        r.n,
        if r.accessibility_rank == r.n {
            "accessible"
        } else {
            "not accessible"
        }
    );
    let _ = writeln!(
        out,
        "input-state linearizable: {}",
        yes(r.input_state_linearizable)
    );
    for d in &r.distributions {
        let _ = writeln!(
            out,
            "  D{}: dim {}, {}",
            d.order,
            d.dim,
            if d.involutive {
                "involutive"
            } else {
                "not involutive"
            }
        );
    }
    let degrees: Vec<String> = r
        .relative_degree
        .iter()
        .map(|d| d.map_or("none".to_string(), |d| d.to_string()))
        .collect();
    let _ = writeln!(out, "relative degrees: ({})", degrees.join(", "));
    if r.relative_degree_not_well_defined.iter().any(|&c| c > 0) {
        let _ = writeln!(
            out,
            "  not well defined at ({}) samples",
            list(&r.relative_degree_not_well_defined)
        );
    }
    match r.decoupling_rank {
        Some(rank) => {
            let _ = writeln!(out, "decoupling matrix: generic rank {rank}");
        }
        None => {
            let _ = writeln!(out, "decoupling matrix: not defined");
        }
    }
    let _ = writeln!(out, "static decoupling: {}", yes(r.static_decouplable));
    if let Some(e) = &r.dynamic_extension {
        let _ = writeln!(
            out,
            "dynamic extension: {} integrator(s), relative degrees ({}), {:?}, fully linearizable: {}",
            e.integrators,
            list(&e.relative_degree),
            e.outcome,
            yes(e.fully_linearizable)
        );
        for s in &e.steps {
            let _ = writeln!(
                out,
                "  step {}: relative degrees ({}), decoupling rank {}; pivots ({}) by ({}); integrators on ({})",
                s.step,
                list(&s.relative_degree),
                s.decoupling_rank,
                s.pivot_outputs.join(", "),
                s.pivot_inputs.join(", "),
                s.integrators.join(", ")
            );
        }
    }
    match r.zero_dynamics_dim {
        Some(d) => {
            let _ = writeln!(out, "zero dynamics: dimension {d}");
        }
        None => {
            let _ = writeln!(out, "zero dynamics: not defined (no decoupling feedback)");
        }
    }
    let _ = writeln!(out, "singular samples: {}", r.singular_samples.count);
    for s in &r.singular_samples.examples {
        let point: Vec<String> = s.point.iter().map(|v| format!("{v:+.4}")).collect();
        let _ = writeln!(
            out,
            "  sample {}: x = ({}), rank {}",
            s.index,
            point.join(", "),
            s.value
        );
    }
    out
}
