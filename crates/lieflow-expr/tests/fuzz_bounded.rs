//! A bounded, deterministic fuzz run on stable Rust: the seed corpus (the shipped model files,
//! the committed corpus under `fuzz/corpus/` and hand-written tricky inputs) mutated by a
//! seeded generator for a fixed budget. Every input must be answered without a panic; every
//! error must carry a line and a column inside the text (a missing key, which has no place in
//! the file, excepted); every model that compiles must evaluate through the engine to finite
//! numbers or a typed error, never to a silent NaN.
//!
//! The quick run (`cargo test -p lieflow-expr --test fuzz_bounded`) fits the debug test
//! profile; the long run is `#[ignore]`d:
//! `cargo test --release -p lieflow-expr --test fuzz_bounded -- --ignored`.
//! The coverage-guided fuzzers with the same checks are in `fuzz/` (nightly, cargo-fuzz).

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path as FsPath, PathBuf};

use lieflow_core::{
    ControlAffine, LieError, SmoothMap, SplitMix64, ad_sequence, eval_at, jacobian,
    lie_derivatives, mixed_lie_derivatives,
};
use lieflow_expr::{ErrorKind, ExprMap, ExprModel, ModelError};
use num_dual::Dual64;

/// Mutants of model files per quick run.
const QUICK_FILES: usize = 50_000;
/// Mutants of expressions per quick run.
const QUICK_EXPRESSIONS: usize = 50_000;
/// The long run: 50 times the quick one.
const LONG_FACTOR: usize = 50;

/// Hand-written model files at the edges of the format.
const TRICKY_FILES: &[&str] = &[
    // Deep nesting, beyond the parser's limit of 64.
    r#"name = "deep"
states = ["x"]
inputs = []
f = ["((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((x))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))"]
g = []
"#,
    // Huge numbers: overflow at parse time and in evaluation.
    r#"name = "huge"
states = ["x", "y"]
inputs = ["u"]
params = { K = 1e308 }
f = ["K*K*x", "exp(1000*y)"]
g = [["1e400", "0"]]
h = ["10^400 + x"]
"#,
    // Unicode in names, strings and expressions.
    "name = \"ünïcødé\"\nstates = [\"θ\", \"x\"]\ninputs = [\"ω\"]\nf = [\"sin(θ)\", \"x·2\"]\ng = [[\"1\", \"0\"]]\n",
    // Unbalanced brackets, in TOML and in expressions.
    r#"name = "unbalanced"
states = ["x"
inputs = []
f = ["(x"]
g = [[]
"#,
    r#"name = "unbalanced2"
states = ["x"]
inputs = []
f = ["x)) + ((x"]
g = []
"#,
    // A cycle in the defs.
    r#"name = "cycle"
states = ["x"]
inputs = []
defs = { a = "b + x", b = "c", c = "a" }
f = ["a"]
g = []
"#,
    // Duplicate keys and names.
    r#"name = "dup"
name = "dup2"
states = ["x", "x"]
inputs = []
f = ["x", "x"]
g = []
"#,
    r#"name = "dup3"
states = ["x"]
inputs = ["u"]
params = { x = 1.0 }
f = ["x"]
g = [["1"]]
"#,
    // Wrong arity and functions without arguments.
    r#"name = "arity"
states = ["x", "y"]
inputs = []
f = ["atan2(x)", "sin(x, y) + cos"]
g = []
"#,
    // Wrong counts and types.
    r#"name = "counts"
states = ["x", "y"]
inputs = ["u"]
f = ["x"]
g = [["1", "2", "3"]]
h = 3
"#,
    // Non-finite numbers where TOML allows them.
    r#"name = "nan"
states = ["x"]
inputs = []
params = { K = nan, M = inf }
f = ["K*x + M"]
g = []
domain = { x = [-inf, nan] }
"#,
    // Poles and edges of the functions' domains at the centre of the box.
    r#"name = "edges"
states = ["x", "y"]
inputs = ["u"]
defs = { r = "sqrt(x)", q = "1/x" }
f = ["r + q", "log(-1 - y^2) + asin(1 + x^2)"]
g = [["x^0.5", "atan2(0*x, 0*y)"]]
h = ["abs(x) + pow(x, y)", "log10(0*x)"]
"#,
    // Empty system and an empty document.
    r#"name = "empty"
states = []
inputs = []
f = []
g = []
"#,
    "",
    // Keys written as sections, an unknown key, a repeated section.
    "name = \"s\"\nstates = [\"x\"]\ninputs = []\nf = [\"x\"]\ng = []\n[params]\nK = 1\n[params]\nM = 2\n[domian]\n",
    // Multi-line and literal strings with escapes.
    "name = 'lit'\nstates = [\"x\"]\ninputs = []\nf = [\"\"\"\nx +\n  \\u00e9\"\"\"]\ng = []\n",
];

/// Hand-written expressions of (x, y).
const TRICKY_EXPRESSIONS: &[&str] = &[
    "x",
    "2^3^2 - -x^2",
    "atan2(y, x) + pow(x, y) + abs(x)",
    "1/x + log(-x) + sqrt(x) + asin(2*x)",
    "exp(1000*x) * exp(exp(exp(y)))",
    "1e308 * 1e308 * x",
    "10^400",
    "(((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((x)))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))",
    "-----------------------------------------------------------------------------x",
    "x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x^x",
    "sin(",
    "sin)",
    "atan2(x)",
    "pow(x, y, x)",
    "cos",
    "θ + x",
    "x +* y",
    "",
    "   ",
    "1e",
    ".e1",
    "x ^ 0.5 + y ^ -0.5 + x ^ 2147483648 + y ^ -2147483649",
    "tan(pi/2) + tanh(1e308) + sinh(710) + cosh(-710)",
    "ln(0) + log10(0) + acos(-1)",
];

/// Tokens inserted by the mutator: syntax, limits, functions, unicode.
const TOKENS: &[&str] = &[
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    "\"",
    "'",
    "\"\"\"",
    "=",
    ",",
    "\n",
    " ",
    "^",
    "*",
    "/",
    "+",
    "-",
    ".",
    "#",
    "\\",
    "\\u",
    "x",
    "y",
    "theta",
    "pi",
    "e",
    "0",
    "1",
    "-1",
    "0.5",
    "1e308",
    "1e-308",
    "1e400",
    "nan",
    "inf",
    "-inf",
    "2147483648",
    "sin(",
    "atan2(",
    "pow(",
    "sqrt(",
    "log(",
    "exp(",
    "abs(",
    "cos",
    "/0",
    "/x",
    "θ",
    "ω",
    "ü",
    "\u{feff}",
    "\u{0}",
    "🦀",
    "[defs]",
    "[params]",
    "[domain]",
    "defs = { a = \"a\" }",
    "h = [",
    "g = [[",
    "f = [",
    "states = [",
    "inputs = [",
    "name = ",
    "domain = { x = [1, -1] }",
];

/// Tokens inserted inside a string: they keep the TOML valid and change the expression.
const EXPRESSION_TOKENS: &[&str] = &[
    "x", "+x", "-x", "*x", "/x", "*0", "/0", "^2", "^0.5", "^-1", "^x", "+1e308", "*1e308", "(",
    ")", "sin(", "log(", "sqrt(", "exp(", "atan2(x,", "pow(x,", ",", "abs(", "-", "e", "pi",
];

/// The seed corpus of model files: models/*.toml, fuzz/corpus/model_file/*, the tricky ones.
fn file_corpus() -> Vec<String> {
    let root = FsPath::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut corpus: Vec<String> = TRICKY_FILES.iter().map(|s| (*s).to_string()).collect();
    for dir in [root.join("models"), root.join("fuzz/corpus/model_file")] {
        corpus.extend(read_dir_sorted(&dir));
    }
    corpus
}

/// The seed corpus of expressions: the tricky ones and fuzz/corpus/expression/*.
fn expression_corpus() -> Vec<String> {
    let root = FsPath::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut corpus: Vec<String> = TRICKY_EXPRESSIONS
        .iter()
        .map(|s| (*s).to_string())
        .collect();
    corpus.extend(read_dir_sorted(&root.join("fuzz/corpus/expression")));
    corpus
}

/// The UTF-8 files of a folder, in name order (so the run is deterministic).
fn read_dir_sorted(dir: &FsPath) -> Vec<String> {
    let mut paths: Vec<PathBuf> = match std::fs::read_dir(dir) {
        Ok(entries) => entries.filter_map(|e| e.ok().map(|e| e.path())).collect(),
        Err(e) => panic!("cannot read {}: {e}", dir.display()),
    };
    paths.sort();
    paths
        .iter()
        .filter_map(|p| std::fs::read_to_string(p).ok())
        .collect()
}

/// A uniform index below `n` (n ≥ 1).
fn below(rng: &mut SplitMix64, n: usize) -> usize {
    (rng.next_u64() % n as u64) as usize
}

/// One to four random edits of `text`, on character boundaries: delete, duplicate, insert a
/// token, replace a character, splice in a piece of another corpus entry, truncate.
fn mutate(rng: &mut SplitMix64, text: &str, corpus: &[String]) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    let edits = if below(rng, 2) == 0 {
        1
    } else {
        2 + below(rng, 3)
    };
    for _ in 0..edits {
        let len = chars.len();
        let at = below(rng, len + 1);
        let span = (1 + below(rng, 16)).min(len - at.min(len));
        match below(rng, 7) {
            0 if len > 0 => {
                chars.drain(at..at + span);
            }
            1 if len > 0 => {
                let piece: Vec<char> = chars[at..at + span].to_vec();
                let to = below(rng, len + 1);
                chars.splice(to..to, piece);
            }
            2 | 3 => {
                // Inside a string (after an odd number of quotes on the line) an expression
                // token, elsewhere any token.
                let line_start = chars[..at]
                    .iter()
                    .rposition(|&c| c == '\n')
                    .map_or(0, |i| i + 1);
                let quotes = chars[line_start..at].iter().filter(|&&c| c == '"').count();
                let tokens = if quotes % 2 == 1 && below(rng, 4) != 0 {
                    EXPRESSION_TOKENS
                } else {
                    TOKENS
                };
                let token = tokens[below(rng, tokens.len())];
                chars.splice(at..at, token.chars());
            }
            4 if at < len => {
                let token = TOKENS[below(rng, TOKENS.len())];
                chars.splice(at..at + 1, token.chars());
            }
            5 => {
                let other: Vec<char> = corpus[below(rng, corpus.len())].chars().collect();
                let from = below(rng, other.len() + 1);
                let to = (from + below(rng, 64)).min(other.len());
                chars.splice(at..at, other[from..to].iter().copied());
            }
            _ => chars.truncate(at),
        }
    }
    chars.into_iter().collect()
}

/// Checks that an error has a position inside `text` (a missing key has none by design).
fn check_error(error: &ModelError, text: &str) -> Result<(), String> {
    match (&error.kind, error.location) {
        (ErrorKind::MissingKey { .. }, _) => Ok(()),
        (_, None) => Err(format!("error without a position: {error}")),
        (_, Some(at)) => {
            let lines: Vec<&str> = text.split('\n').collect();
            let line = lines
                .get(at.line.wrapping_sub(1))
                .ok_or_else(|| format!("line {} beyond the text: {error}", at.line))?;
            if at.column == 0 || at.column > line.chars().count() + 1 {
                return Err(format!(
                    "column {} beyond line {}: {error}",
                    at.column, at.line
                ));
            }
            Ok(())
        }
    }
}

/// Points where a compiled model is evaluated: the centre and a corner of its box, a point
/// with a zero, and non-finite points (which must be refused).
fn points(model: &ExprModel) -> Vec<Vec<f64>> {
    let domain = model.signature().domain();
    let n = model.signature().n();
    let centre: Vec<f64> = (0..n)
        .map(|i| 0.5 * (domain.lo()[i] + domain.hi()[i]))
        .collect();
    let mut nan = centre.clone();
    let mut inf = centre.clone();
    if n > 0 {
        nan[0] = f64::NAN;
        inf[n - 1] = f64::INFINITY;
    }
    vec![centre, domain.hi().to_vec(), vec![0.0; n], nan, inf]
}

/// Every value of a successful result is finite; a non-finite point is refused.
fn check_values(values: &[f64], x: &[f64], what: &str) -> Result<(), String> {
    if x.iter().any(|v| !v.is_finite()) {
        return Err(format!("{what} accepted the non-finite point {x:?}"));
    }
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(format!("{what} returned {v} at {x:?}")),
        None => Ok(()),
    }
}

/// The engine's answer must be a typed error of the expected kinds at a bad point.
fn check_engine_error(error: &LieError, x: &[f64], what: &str) -> Result<(), String> {
    match error {
        LieError::NonFinite { .. } | LieError::NonFinitePoint { .. } => Ok(()),
        other => Err(format!("{what} at {x:?}: unexpected {other}")),
    }
}

/// What became of one input.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Outcome {
    /// Rejected by the first reader (TOML, or the expression syntax).
    Shallow,
    /// Rejected later (names, counts, arity, cycles): worth mutating further.
    Deep,
    /// Compiled, and evaluated.
    Compiled,
}

/// What became of the inputs of a run.
#[derive(Debug, Default)]
struct Tally {
    /// Inputs tried.
    tried: usize,
    /// Inputs rejected past the first reader.
    deep: usize,
    /// Inputs that compiled (and were evaluated).
    compiled: usize,
}

/// Compiles one model-file text and, if it compiles, evaluates it through the engine.
fn run_file(text: &str) -> Result<Outcome, String> {
    let model = match ExprModel::parse(text, "fuzz.toml") {
        Ok(model) => model,
        // Inputs that get past the TOML reader are worth mutating further.
        Err(error) => {
            check_error(&error, text)?;
            return Ok(if matches!(error.kind, ErrorKind::Toml { .. }) {
                Outcome::Shallow
            } else {
                Outcome::Deep
            });
        }
    };
    for x in points(&model) {
        match lie_derivatives(&model, &x, 3) {
            Ok(v) => check_values(v.as_slice(), &x, "lie_derivatives")?,
            Err(e) => check_engine_error(&e, &x, "lie_derivatives")?,
        }
        match mixed_lie_derivatives(&model, &x, 2) {
            Ok(v) => {
                for a in &v {
                    check_values(a.as_slice(), &x, "mixed_lie_derivatives")?;
                }
            }
            Err(e) => check_engine_error(&e, &x, "mixed_lie_derivatives")?,
        }
        match ad_sequence(&model, &x, 2) {
            Ok(v) => {
                for a in &v {
                    check_values(a.as_slice(), &x, "ad_sequence")?;
                }
            }
            Err(e) => check_engine_error(&e, &x, "ad_sequence")?,
        }
        // The explanation of a non-finite value: any answer, but no panic.
        let _ = model.diagnose(&x);
    }
    Ok(Outcome::Compiled)
}

/// Compiles one expression of (x, y) and evaluates it at finite and non-finite points, on
/// f64 and on dual numbers (the raw graph evaluation), and through the checked entry points.
fn run_expression(text: &str, rng: &mut SplitMix64) -> Result<Outcome, String> {
    let map = match ExprMap::new(&["x", "y"], &[text]) {
        Ok(map) => map,
        Err(error) => {
            let quoted = format!("\"{text}\"");
            check_error(&error, &quoted)?;
            return Ok(if matches!(error.kind, ErrorKind::Syntax { .. }) {
                Outcome::Shallow
            } else {
                Outcome::Deep
            });
        }
    };
    const SPECIAL: [f64; 9] = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        f64::MAX,
        f64::MIN_POSITIVE,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for _ in 0..4 {
        let mut coordinate = || {
            if below(rng, 2) == 0 {
                SPECIAL[below(rng, SPECIAL.len())]
            } else {
                f64::from_bits(rng.next_u64())
            }
        };
        let x = [coordinate(), coordinate()];
        // Raw evaluation: any number, NaN included, but no panic.
        let mut out = vec![0.0; map.dim_out()];
        map.eval(&x, &mut out);
        let dual = [Dual64::new(x[0], 1.0), Dual64::new(x[1], -0.5)];
        let mut out = vec![Dual64::from(0.0); map.dim_out()];
        map.eval(&dual, &mut out);
        // Checked evaluation: finite numbers or a typed error.
        match eval_at(&map, &x) {
            Ok(v) => check_values(&v, &x, "eval_at")?,
            Err(e) => check_engine_error(&e, &x, "eval_at")?,
        }
        match jacobian(&map, &x) {
            Ok(j) => check_values(j.as_slice(), &x, "jacobian")?,
            Err(e) => check_engine_error(&e, &x, "jacobian")?,
        }
    }
    Ok(Outcome::Compiled)
}

/// The longest input that may become a parent, libFuzzer's default `-max_len`. Without a bound
/// the parents' lengths drift upwards over millions of generations, and mutating them (a
/// splice into a `Vec<char>`) comes to dominate the run.
const MAX_PARENT_BYTES: usize = 4096;

/// Runs `check` on every corpus entry and on `budget` mutants, catching panics. Inputs that
/// compile (and at times those rejected past the first reader), up to [`MAX_PARENT_BYTES`],
/// join the pool of parents: a poor man's coverage guidance.
/// Fails with the first offending input.
fn fuzz(
    corpus: &[String],
    budget: usize,
    seed: u64,
    mut check: impl FnMut(&str, &mut SplitMix64) -> Result<Outcome, String>,
) -> Tally {
    let mut rng = SplitMix64::new(seed);
    let mut inputs: Vec<String> = corpus.to_vec();
    let mut tally = Tally::default();
    let mut pool = corpus.to_vec();
    for k in 0..corpus.len() + budget {
        let text = match inputs.get_mut(k) {
            Some(seed) => std::mem::take(seed),
            None => {
                let parent = &pool[below(&mut rng, pool.len())];
                mutate(&mut rng, parent, corpus)
            }
        };
        let mut local = SplitMix64::new(rng.next_u64());
        let outcome = catch_unwind(AssertUnwindSafe(|| check(&text, &mut local)));
        match outcome {
            Ok(Ok(outcome)) => {
                tally.compiled += usize::from(outcome == Outcome::Compiled);
                tally.deep += usize::from(outcome == Outcome::Deep);
                // Compiled inputs always, rejected ones at times (to keep variety).
                let keep = match outcome {
                    Outcome::Compiled => true,
                    Outcome::Deep => below(&mut rng, 4) == 0,
                    Outcome::Shallow => false,
                };
                if keep && text.len() <= MAX_PARENT_BYTES {
                    if pool.len() < 4 * corpus.len() + 64 {
                        pool.push(text);
                    } else {
                        let slot = below(&mut rng, pool.len());
                        pool[slot] = text;
                    }
                }
            }
            Ok(Err(message)) => panic!("input {k} {text:?}: {message}"),
            Err(_) => panic!("input {k} {text:?} panicked"),
        }
        tally.tried += 1;
    }
    eprintln!("{tally:?}");
    tally
}

#[test]
fn model_files_never_panic_and_every_error_has_a_position() {
    let corpus = file_corpus();
    assert!(
        corpus.len() > TRICKY_FILES.len() + 10,
        "the corpus is missing"
    );
    let tally = fuzz(&corpus, QUICK_FILES, 0x11ef_10f1, |text, _| run_file(text));
    assert_eq!(tally.tried, corpus.len() + QUICK_FILES);
    // The mutants must reach the evaluator, not only the TOML parser.
    assert!(tally.compiled * 10 > tally.tried, "{tally:?}");
}

#[test]
fn expressions_never_panic_and_evaluate_to_numbers_or_typed_errors() {
    let corpus = expression_corpus();
    let tally = fuzz(&corpus, QUICK_EXPRESSIONS, 0xe4a1_0a7e, run_expression);
    assert_eq!(tally.tried, corpus.len() + QUICK_EXPRESSIONS);
    assert!(tally.compiled * 10 > tally.tried, "{tally:?}");
}

#[test]
#[ignore = "long fuzz run: cargo test --release -p lieflow-expr --test fuzz_bounded -- --ignored"]
fn long_fuzz_run() {
    let files = file_corpus();
    fuzz(&files, QUICK_FILES * LONG_FACTOR, 0x10e6_f11e, |text, _| {
        run_file(text)
    });
    let expressions = expression_corpus();
    fuzz(
        &expressions,
        QUICK_EXPRESSIONS * LONG_FACTOR,
        0x10e6_e4a1,
        run_expression,
    );
}

/// Found by this run: an integer power near `i32::MIN` overflowed inside num-dual's `powi` on
/// dual numbers (`n − 3` in `i32`). Large integer exponents now go to `powf`.
#[test]
fn huge_integer_powers_evaluate_on_duals_and_jets() {
    let map = ExprMap::new(&["x", "y"], &["x ^ 2147483647 + y ^ -2147483647"])
        .unwrap_or_else(|e| panic!("{e}"));
    let mut out = [Dual64::from(0.0)];
    map.eval(&[Dual64::new(1.0, 1.0), Dual64::new(1.0, 0.0)], &mut out);
    // 1ⁿ + 1⁻ⁿ = 2 and d/dx xⁿ at 1 is n.
    assert_eq!(out[0].re, 2.0);
    assert_eq!(out[0].eps, 2_147_483_647.0);
    // Through the engine: a typed error at most, here finite values.
    match lie_derivatives(
        &ExprModel::parse(
            "name = \"p\"\nstates = [\"x\"]\ninputs = []\nf = [\"1\"]\ng = []\nh = [\"x^-2147483647\"]\n",
            "p.toml",
        )
        .unwrap_or_else(|e| panic!("{e}")),
        &[1.0],
        2,
    ) {
        Ok(v) => assert_eq!(v[(0, 0)], 1.0),
        Err(e) => assert!(matches!(e, LieError::NonFinite { .. }), "{e}"),
    }
}
