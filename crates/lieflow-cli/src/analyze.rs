//! `lieflow analyze`: the structural report of lieflow-analysis (`structural_report`) —
//! accessibility, the input-state test, relative degrees, decoupling, the dynamic extension
//! when static feedback cannot decouple, the normal form and the dimension of the zero
//! dynamics, each decided once — as text or JSON; a part that failed is shown as its error.

use clap::Args as ClapArgs;
use lieflow_analysis::{
    AnalysisConfig, AnalysisError, ExtensionOutcome, Part, SingularSample, StructuralReport,
    structural_report,
};
use lieflow_core::{ControlAffine, Sampling};
use serde::Serialize;

use crate::exit::CliError;
use crate::model::{LoadedModel, parse_param};

/// Arguments of `lieflow analyze`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// A model file or the name of a built-in model.
    model: String,
    /// Number of random sample points of the domain (the probes are added). At most what
    /// 8 GiB holds at (2048 + n·(1024 + 32·p·m)) bytes a sample: 1.5 million for the
    /// unicycle.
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

/// One field of the report: its value, `null` when the analysis behind it does not apply
/// (e.g. the decoupling matrix when an output has no relative degree), or
/// `{"error": "<message>"}` when that analysis failed.
#[derive(Debug, Serialize)]
#[serde(untagged)]
pub enum Entry<T> {
    /// The value.
    Value(T),
    /// The analysis failed: why.
    Failed {
        /// The message.
        error: String,
    },
    /// The analysis does not apply.
    Null,
}

impl<T> Entry<T> {
    /// The value, if there is one.
    pub fn value(&self) -> Option<&T> {
        match self {
            Entry::Value(v) => Some(v),
            _ => None,
        }
    }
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

/// The normal-form coordinates z = (ξ, η), ξ = (hᵢ, L_f hᵢ, …, L_f^(rᵢ−1) hᵢ), η chosen among
/// the states.
#[derive(Debug, Serialize)]
pub struct NormalForm {
    /// The states taken as η.
    pub complement: Vec<String>,
    /// The generic rank of ∂z/∂x.
    pub jacobian_rank: usize,
    /// rank ∂z/∂x = n: z is a local diffeomorphism at generic points.
    pub local_diffeomorphism: bool,
}

/// The samples where the decisive decoupling matrix loses rank.
#[derive(Debug, Serialize)]
pub struct SingularSamples {
    /// How many.
    pub count: usize,
    /// The first few: sample index, point, and (as `value`) the rank of the matrix there.
    pub examples: Vec<SingularSample>,
}

/// The output of `lieflow analyze --json`, read off the library's [`StructuralReport`].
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
    pub accessibility_rank: Entry<usize>,
    /// Whether D₁ ⊂ … ⊂ Dₙ are involutive and of constant rank, Dₙ of dimension n.
    pub input_state_linearizable: Entry<bool>,
    /// D₁, …, Dₙ.
    pub distributions: Entry<Vec<Distribution>>,
    /// Per output, the generic relative degree (null: no input reaches it).
    pub relative_degree: Entry<Vec<Option<usize>>>,
    /// Per output, the samples where L_g L_f^(r−1) hᵢ vanishes though not identically.
    pub relative_degree_not_well_defined: Entry<Vec<usize>>,
    /// Generic rank of the decoupling matrix (null when an output has no relative degree).
    pub decoupling_rank: Entry<usize>,
    /// Square with a generically nonsingular decoupling matrix (false when an output has no
    /// relative degree).
    pub static_decouplable: Entry<bool>,
    /// The dynamic extension (null unless square, every degree defined and decoupling singular).
    pub dynamic_extension: Entry<Extension>,
    /// The normal-form coordinates (null unless the decoupling matrix has full row rank p).
    pub normal_form: Entry<NormalForm>,
    /// n − Σ rᵢ of the decoupled system (with the integrators, after an extension that
    /// decouples); null when no feedback decouples.
    pub zero_dynamics_dim: Entry<usize>,
    /// The samples where the decisive decoupling matrix (the extended one after an
    /// extension) has lower rank than generically.
    pub singular_samples: Entry<SingularSamples>,
}

/// How many singular samples the report lists.
pub const SINGULAR_EXAMPLES: usize = 3;

/// A field from a part of the structural report: `value` of a decided part, `absent` of one
/// that does not apply, the (explained) error of a failed one.
fn entry<T, U>(
    part: &Part<T>,
    explain: &impl Fn(AnalysisError) -> CliError,
    absent: Entry<U>,
    value: impl FnOnce(&T) -> U,
) -> Entry<U> {
    match part {
        Part::Decided(v) => Entry::Value(value(v)),
        Part::NotApplicable { .. } => absent,
        Part::Failed(e) => Entry::Failed {
            error: message(explain(e.clone())),
        },
    }
}

/// The message of an error, without its kind.
fn message(error: CliError) -> String {
    match error {
        CliError::Usage(m) | CliError::Model(m) | CliError::Numerical(m) => m,
    }
}

/// The command line's report from the library's structural report; `explain` turns an
/// analysis error into the command's error (naming the expression at fault of a model file).
pub fn analyze_report(
    report: &StructuralReport,
    explain: &impl Fn(AnalysisError) -> CliError,
) -> AnalyzeReport {
    let config = &report.config;
    let singular = report.decisive_decoupling();
    AnalyzeReport {
        model: report.system.clone(),
        n: report.n,
        m: report.m,
        p: report.p,
        samples: config.sampling().count(),
        seed: config.sampling().seed(),
        skipped_samples: report.skipped_samples(),
        accessibility_rank: entry(&report.accessibility, explain, Entry::Null, |a| a.rank),
        input_state_linearizable: entry(&report.input_state, explain, Entry::Null, |r| {
            r.linearizable
        }),
        distributions: entry(&report.input_state, explain, Entry::Null, |r| {
            r.distributions
                .iter()
                .map(|d| Distribution {
                    order: d.order,
                    dim: d.dim,
                    involutive: d.involutive,
                })
                .collect()
        }),
        relative_degree: entry(&report.relative_degree, explain, Entry::Null, |r| {
            r.outputs.iter().map(|o| o.relative_degree).collect()
        }),
        relative_degree_not_well_defined: entry(
            &report.relative_degree,
            explain,
            Entry::Null,
            |r| r.outputs.iter().map(|o| o.not_well_defined.len()).collect(),
        ),
        decoupling_rank: entry(&report.decoupling, explain, Entry::Null, |d| d.generic_rank),
        static_decouplable: entry(&report.decoupling, explain, Entry::Value(false), |d| {
            d.static_decouplable
        }),
        dynamic_extension: entry(&report.dynamic_extension, explain, Entry::Null, |e| {
            let e = &e.report;
            Extension {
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
            }
        }),
        normal_form: entry(&report.normal_form, explain, Entry::Null, |r| NormalForm {
            complement: r.complement.clone(),
            jacobian_rank: r.jacobian_rank,
            local_diffeomorphism: r.local_diffeomorphism,
        }),
        zero_dynamics_dim: entry(&report.zero_dynamics, explain, Entry::Null, |z| z.dimension),
        singular_samples: entry(
            &singular,
            explain,
            Entry::Value(SingularSamples {
                count: 0,
                examples: Vec::new(),
            }),
            |d| SingularSamples {
                count: d.singular_samples.len(),
                examples: d
                    .singular_samples
                    .iter()
                    .take(SINGULAR_EXAMPLES)
                    .cloned()
                    .collect(),
            },
        ),
    }
}

/// Runs the analyses: the structural report of `system` and the command line's view of it,
/// with the error of the first part that failed (the report still holds the others).
pub fn analyze(
    system: &impl ControlAffine,
    config: &AnalysisConfig,
    explain: &impl Fn(AnalysisError) -> CliError,
) -> Result<(AnalyzeReport, Option<CliError>), CliError> {
    let report = structural_report(system, config).map_err(explain)?;
    let failed = report
        .failures()
        .first()
        .map(|(part, e)| match explain((*e).clone()) {
            CliError::Numerical(m) => CliError::Numerical(format!("{part}: {m}")),
            other => other,
        });
    Ok((analyze_report(&report, explain), failed))
}

/// Runs `lieflow analyze`: prints the report, then fails (exit 4) if a part of it failed.
pub fn run(args: &Args) -> Result<(), CliError> {
    let config = AnalysisConfig::default()
        .with_samples(args.samples)
        .and_then(|c| c.with_seed(args.seed))
        .map_err(|e| CliError::Usage(e.to_string()))?;
    let model = LoadedModel::load(&args.model, &args.params)?;
    let explain = |e: AnalysisError| match e {
        AnalysisError::Engine(e) => model.explain(e),
        e => CliError::from(e),
    };
    let (report, failed) = analyze(&model.system, &config, &explain)?;
    if args.json {
        crate::json::print(&report)?;
    } else {
        crate::json::print_text(&text(&report))?;
    }
    failed.map_or(Ok(()), Err)
}

fn list<T: ToString>(v: &[T]) -> String {
    v.iter().map(T::to_string).collect::<Vec<_>>().join(", ")
}

/// The report for people: one line (or block) per field, `FAILED: <message>` for a failed
/// analysis.
fn text(r: &AnalyzeReport) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let yes = |b: bool| if b { "yes" } else { "no" };
    // A field's line: `decided` for a value, `absent` when it does not apply.
    fn show<T>(
        out: &mut String,
        label: &str,
        entry: &Entry<T>,
        absent: Option<&str>,
        decided: impl FnOnce(&mut String, &T),
    ) {
        match entry {
            Entry::Value(v) => decided(out, v),
            Entry::Failed { error } => {
                let _ = writeln!(out, "{label}: FAILED: {error}");
            }
            Entry::Null => {
                if let Some(absent) = absent {
                    let _ = writeln!(out, "{label}: {absent}");
                }
            }
        }
    }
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
    show(
        &mut out,
        "accessibility rank",
        &r.accessibility_rank,
        None,
        |out, &rank| {
            let _ = writeln!(
                out,
                "accessibility rank: {rank} of {} ({})",
                r.n,
                if rank == r.n {
                    "accessible"
                } else {
                    "not accessible"
                }
            );
        },
    );
    show(
        &mut out,
        "input-state linearizable",
        &r.input_state_linearizable,
        None,
        |out, &b| {
            let _ = writeln!(out, "input-state linearizable: {}", yes(b));
        },
    );
    if let Some(distributions) = r.distributions.value() {
        for d in distributions {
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
    }
    show(
        &mut out,
        "relative degrees",
        &r.relative_degree,
        None,
        |out, degrees| {
            let degrees: Vec<String> = degrees
                .iter()
                .map(|d| d.map_or("none".to_string(), |d| d.to_string()))
                .collect();
            let _ = writeln!(out, "relative degrees: ({})", degrees.join(", "));
        },
    );
    if let Some(counts) = r.relative_degree_not_well_defined.value()
        && counts.iter().any(|&c| c > 0)
    {
        let _ = writeln!(out, "  not well defined at ({}) samples", list(counts));
    }
    show(
        &mut out,
        "decoupling matrix",
        &r.decoupling_rank,
        Some("not defined"),
        |out, rank| {
            let _ = writeln!(out, "decoupling matrix: generic rank {rank}");
        },
    );
    show(
        &mut out,
        "static decoupling",
        &r.static_decouplable,
        None,
        |out, &b| {
            let _ = writeln!(out, "static decoupling: {}", yes(b));
        },
    );
    show(
        &mut out,
        "dynamic extension",
        &r.dynamic_extension,
        None,
        |out, e| {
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
        },
    );
    show(&mut out, "normal form", &r.normal_form, None, |out, z| {
        let complement = if z.complement.is_empty() {
            "none".to_string()
        } else {
            z.complement.join(", ")
        };
        let _ = writeln!(
            out,
            "normal form: complementary coordinates ({complement}), rank {} of {} ({})",
            z.jacobian_rank,
            r.n,
            if z.local_diffeomorphism {
                "a local diffeomorphism"
            } else {
                "not a diffeomorphism"
            }
        );
    });
    show(
        &mut out,
        "zero dynamics",
        &r.zero_dynamics_dim,
        Some("not defined (no decoupling feedback)"),
        |out, d| {
            let _ = writeln!(out, "zero dynamics: dimension {d}");
        },
    );
    show(
        &mut out,
        "singular samples",
        &r.singular_samples,
        None,
        |out, singular| {
            let _ = writeln!(out, "singular samples: {}", singular.count);
            for s in &singular.examples {
                let point: Vec<String> = s.point.iter().map(|v| format!("{v:+.4}")).collect();
                let _ = writeln!(
                    out,
                    "  sample {}: x = ({}), rank {}",
                    s.index,
                    point.join(", "),
                    s.value
                );
            }
        },
    );
    out
}
