//! [`GraphBatch::rust_source`]: the generated functions, compiled by rustc and run, give the
//! bits of [`GraphBatch::eval`] at every point they vouch for, and refuse the points whose
//! checks fail; only a compiled table has a source, under a name that is a Rust identifier.

use lieflow_core::{
    ControlAffine, Domain, GraphBatch, LieError, Scalar, Signature, SplitMix64, System,
    lie_derivatives, mixed_lie_derivatives,
};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::Command;

mod common;
use common::elementary_terms;

type Result<T> = lieflow_core::Result<T>;

/// A system on ℝ³ with two inputs and two outputs that applies every function a compiled
/// program can hold — the elementary functions, `powf`, `atan2` and `abs` (so every template
/// of the generated source is compiled and run) — and whose second output has a pole at
/// b = 1/2 (a divisor the program checks). With `branch`, its drift also branches on a > b:
/// its graph then holds only on one side, and its tables are not compiled.
struct Model {
    signature: Signature,
    branch: bool,
}

impl ControlAffine for Model {
    fn signature(&self) -> &Signature {
        &self.signature
    }

    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        let (a, b, c) = (x[0], x[1], x[2]);
        let [s, e, l, r] = elementary_terms(a, b, c);
        let t = (a * 0.4).asin() + (b * 0.3).acos() + c.atan() + c.asinh() - (c * c + 2.0).acosh()
            + (a * 0.3).atanh()
            + b.cosh()
            + (a + 2.0).atan2(b - 3.0) * 0.1;
        f[0] = s + e / (b * b + 1.0) - (c * c + 2.0).recip() + (a - b).abs() * 0.1;
        f[1] = l * 0.3 - r * 0.1 + S::from(2.0) - a / 4.0;
        f[2] = -(t * 0.2) - c;
        if self.branch && a > b {
            f[2] += a - b;
        }
    }

    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        let zero = S::zero();
        g[..3].copy_from_slice(&[S::one(), zero, zero]);
        g[3..].copy_from_slice(&[x[1].sin(), x[0] * x[2], S::one()]);
    }

    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[0] * x[1].sin() + x[2];
        y[1] = x[0] * 0.0 / (x[1] - 0.5) + (x[0] * x[0] + x[2]).cos();
    }
}

fn model(branch: bool) -> Result<Model> {
    let domain = Domain::cube(3, 1.0)?;
    let name = if branch { "branching" } else { "model" };
    let signature = Signature::new(name, &["a", "b", "c"], &["u", "v"], &["y", "z"], domain)?;
    Ok(Model { signature, branch })
}

/// `count` seeded points in [−0.8, 0.8)³, one after the other.
fn points(count: usize) -> Vec<f64> {
    let mut rng = SplitMix64::new(17);
    (0..3 * count)
        .map(|_| -0.8 + 1.6 * rng.next_unit())
        .collect()
}

/// Asserts that `batch` equals `single` to round-off, max |b − s| ≤ 1e-11·(1 + max |s|): the
/// contract of a compiled table against the single-point functions (the forward-mode route
/// sums the same terms in another order than the Taylor sweep).
fn assert_close(batch: &[f64], single: &[f64], what: &str) {
    assert_eq!(batch.len(), single.len(), "{what}: length");
    let scale = 1.0 + single.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (i, (b, s)) in batch.iter().zip(single).enumerate() {
        assert!(
            (b - s).abs() <= 1e-11 * scale,
            "{what}: entry {i} is {b:e} in the batch, {s:e} alone"
        );
    }
}

/// Compiles `sources` (functions of `width` values each, named in `names`) with a `main` that
/// runs each at every point of `xs`, runs it, and returns per function and point whether it
/// computed the point, with its values.
fn run_generated(
    sources: &[String],
    names: &[&str],
    widths: &[usize],
    xs: &[f64],
) -> Vec<Vec<(bool, Vec<f64>)>> {
    let mut main = String::from("#![allow(clippy::all)]\n");
    for source in sources {
        main.push_str(source);
    }
    main.push_str("fn main() {\n    let points: &[[u64; 3]] = &[\n");
    for x in xs.chunks(3) {
        let bits = x.iter().map(|v| format!("{:#x}", v.to_bits()));
        let _ = writeln!(main, "        [{}],", bits.collect::<Vec<_>>().join(", "));
    }
    main.push_str("    ];\n    for p in points {\n        let x = p.map(f64::from_bits);\n");
    for (name, width) in names.iter().zip(widths) {
        let _ = writeln!(
            main,
            "        let mut out = [0.0; {width}];\n        let ok = {name}(&x, &mut out);\n        \
             let bits: Vec<String> = out.iter().map(|v| v.to_bits().to_string()).collect();\n        \
             println!(\"{name} {{ok}} {{}}\", bits.join(\" \"));"
        );
    }
    main.push_str("    }\n}\n");
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("rust_source");
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    let (src, bin) = (dir.join("generated.rs"), dir.join("generated"));
    std::fs::write(&src, main).unwrap_or_else(|e| panic!("{}: {e}", src.display()));
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".to_string());
    let built = Command::new(rustc)
        .args(["--edition", "2024", "-o"])
        .arg(&bin)
        .arg(&src)
        .output()
        .unwrap_or_else(|e| panic!("rustc: {e}"));
    let stderr = String::from_utf8_lossy(&built.stderr);
    assert!(built.status.success(), "rustc failed:\n{stderr}");
    assert!(stderr.is_empty(), "rustc warned:\n{stderr}");
    let ran = Command::new(&bin)
        .output()
        .unwrap_or_else(|e| panic!("{}: {e}", bin.display()));
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    let mut runs = vec![Vec::new(); names.len()];
    for line in String::from_utf8_lossy(&ran.stdout).lines() {
        let mut words = line.split(' ');
        let name = words.next().unwrap_or_default();
        let ok = words.next() == Some("true");
        let values = words
            .map(|w| f64::from_bits(w.parse().unwrap_or_else(|e| panic!("{w}: {e}"))))
            .collect();
        let f = names.iter().position(|n| *n == name);
        runs[f.unwrap_or_else(|| panic!("unknown line {line}"))].push((ok, values));
    }
    runs
}

#[test]
fn the_generated_functions_compute_the_batch_bits_and_refuse_the_poles() -> Result<()> {
    let model = model(false)?;
    let system = System::snapshot(&model)?;
    let mut xs = points(40);
    // Point 7 on the pole of the second output.
    xs[7 * 3 + 1] = 0.5;
    let tables = [
        GraphBatch::lie_derivatives(&system, 0..=2)?,
        GraphBatch::lie_derivatives(&system, 2..=3)?,
        GraphBatch::mixed_lie_derivatives(&system, 0..=1)?,
        GraphBatch::ad(&system, 1..=2)?,
    ];
    let names = ["lie_0_2", "lie_2_3", "mixed_0_1", "ad_1_2"];
    let mut sources = Vec::new();
    for (table, name) in tables.iter().zip(names) {
        assert!(table.is_compiled(), "{name}");
        let source = table.rust_source(name)?;
        let signature = format!(
            "pub fn {name}(x: &[f64; 3], out: &mut [f64; {}]) -> bool {{",
            table.width()
        );
        assert!(
            source.contains(&signature),
            "{name}: {signature} in\n{source}"
        );
        sources.push(source);
    }
    assert!(
        sources[0].starts_with(
            "/// L_f^k h of `model` for k = 0..=2 at the point `x` (a, b, c), into `out`: \
             value (k−0)·2 + i is L_f^k h_i.\n"
        ),
        "{}",
        sources[0]
    );
    // Every template of the generated source is there, and so compiled and run below.
    let all = sources.concat();
    for function in [
        "sqrt", "cbrt", "exp", "exp_m1", "ln", "ln_1p", "tan", "asin", "acos", "atan", "tanh",
        "asinh", "acosh", "atanh", "abs", "powf", "atan2", "sin_cos", "sinh", "cosh",
    ] {
        assert!(all.contains(&format!("f64::{function}(")), "{function}");
    }
    let widths: Vec<usize> = tables.iter().map(GraphBatch::width).collect();
    assert_eq!(widths, [6, 4, 8, 12]);
    let runs = run_generated(&sources, &names, &widths, &xs);
    for ((table, name), run) in tables.iter().zip(names).zip(runs) {
        assert_eq!(run.len(), 40, "{name}: a line per point");
        for (p, (ok, values)) in run.iter().enumerate() {
            let x = &xs[p * 3..p * 3 + 3];
            if p == 7 {
                // The divisor x₂ − 1/2 of h is zero, which every program checks (h is checked
                // finite by the single-point functions, also by ad_f^k g, which does not
                // otherwise read it).
                assert!(!ok, "{name}: the pole is refused");
                let err = table.eval(x).err();
                assert!(
                    matches!(
                        err,
                        Some(LieError::NonFinite {
                            quantity: "output",
                            ..
                        })
                    ),
                    "{name}: and is an error in lieflow: {err:?}"
                );
                continue;
            }
            assert!(ok, "{name}: point {p} computed");
            let expected = table.eval(x)?;
            assert_eq!(values.len(), expected.len(), "{name}: point {p}");
            for (i, (g, e)) in values.iter().zip(&expected).enumerate() {
                assert!(
                    g.to_bits() == e.to_bits(),
                    "{name}: point {p}, value {i}: generated {g:e}, lieflow {e:e}"
                );
            }
        }
    }
    // The programs compute the single-point functions' values, to round-off.
    for (p, x) in xs.chunks(3).enumerate().filter(|(p, _)| *p != 7) {
        let single = lie_derivatives(&model, x, 3)?.transpose();
        let what = |t: &str| format!("{t}: point {p}");
        assert_close(
            &tables[0].eval(x)?,
            &single.as_slice()[..6],
            &what("lie_0_2"),
        );
        assert_close(
            &tables[1].eval(x)?,
            &single.as_slice()[4..],
            &what("lie_2_3"),
        );
        let mixed: Vec<f64> = mixed_lie_derivatives(&model, x, 1)?
            .iter()
            .flat_map(|t| t.transpose().as_slice().to_vec())
            .collect();
        assert_close(&tables[2].eval(x)?, &mixed, &what("mixed_0_1"));
    }
    Ok(())
}

#[test]
fn only_a_compiled_table_with_an_identifier_has_a_source() -> Result<()> {
    // A system whose graph holds only on one side of a branch is not compiled: its tables go
    // point by point, and have no program to write out.
    let branching = System::record(model(true)?)?;
    let not_compiled = [
        GraphBatch::lie_derivatives(&branching, 0..=1)?,
        GraphBatch::mixed_lie_derivatives(&branching, 0..=2)?,
        GraphBatch::ad(&branching, 1..=1)?,
    ];
    for (table, what) in not_compiled
        .iter()
        .zip(["L_f^k h", "L_g L_f^k h", "ad_f^k g"])
    {
        assert!(!table.is_compiled(), "{what}");
        assert_eq!(
            table.rust_source("f"),
            Err(LieError::NotCompiled {
                what: format!("{what} of branching")
            })
        );
    }
    let compiled = GraphBatch::lie_derivatives(&System::snapshot(&model(false)?)?, 0..=1)?;
    assert!(compiled.is_compiled());
    for bad in ["", "_", "1a", "a-b", "fn", "gen", "lie derivative", "ẋ"] {
        assert_eq!(
            compiled.rust_source(bad),
            Err(LieError::InvalidIdentifier {
                name: bad.to_string()
            }),
            "{bad:?}"
        );
    }
    for good in ["a", "_a", "lie_f_h_2", "A1"] {
        assert!(compiled.rust_source(good).is_ok(), "{good:?}");
    }
    Ok(())
}
