//! [`CompiledBatch::rust_source`]: the generated functions, compiled by rustc and run, give the
//! bits of [`CompiledBatch::eval`] at every point they vouch for, and refuse the points whose
//! checks fail.

use lieflow_core::{
    CompiledBatch, ControlAffine, Domain, LieError, Path, Scalar, Signature, SplitMix64,
    lie_derivatives,
};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::Command;

mod common;
use common::elementary_terms;

type Result<T> = lieflow_core::Result<T>;

/// A system on ℝ³ with two inputs and two outputs that applies every function a compiled
/// program can hold (so every template of the generated source is compiled and run; `atan2`
/// and `%` read their values, and are never compiled), and whose
/// second output has a pole at b = 1/2 (a divisor the program checks).
struct Model(Signature);

impl ControlAffine for Model {
    fn signature(&self) -> &Signature {
        &self.0
    }

    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        let (a, b, c) = (x[0], x[1], x[2]);
        let [s, e, l, r] = elementary_terms(a, b, c);
        let t = (a * 0.4).asin() + (b * 0.3).acos() + c.atan() + c.asinh() - (c * c + 2.0).acosh()
            + (a * 0.3).atanh()
            + b.cosh();
        f[0] = s + e / (b * b + 1.0) - (c * c + 2.0).recip();
        f[1] = l * 0.3 - r * 0.1 + S::from(2.0) - a / 4.0;
        f[2] = -(t * 0.2) - c;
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

fn model() -> Result<Model> {
    let domain = Domain::cube(3, 1.0)?;
    let signature = Signature::new("model", &["a", "b", "c"], &["u", "v"], &["y", "z"], domain)?;
    Ok(Model(signature))
}

/// `count` seeded points in [−0.8, 0.8)³, one after the other.
fn points(count: usize) -> Vec<f64> {
    let mut rng = SplitMix64::new(17);
    (0..3 * count)
        .map(|_| -0.8 + 1.6 * rng.next_unit())
        .collect()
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
    let model = model()?;
    let mut xs = points(40);
    // Point 7 on the pole of the second output.
    xs[7 * 3 + 1] = 0.5;
    let at = &xs[..3];
    let tables = [
        CompiledBatch::lie_derivatives(&model, 0..=2, Path::Nested, at)?,
        CompiledBatch::lie_derivatives(&model, 2..=3, Path::Nested, at)?,
        CompiledBatch::mixed_lie_derivatives(&model, 0..=1, Path::Nested, at)?,
        CompiledBatch::ad_sequence(&model, 1..=2, Path::Nested, at)?,
        CompiledBatch::lie_derivatives(&model, 1..=3, Path::Taylor, at)?,
    ];
    let names = ["lie_0_2", "lie_2_3", "mixed_0_1", "ad_1_2", "taylor_1_3"];
    let mut sources = Vec::new();
    for (table, name) in tables.iter().zip(names) {
        assert!(table.is_compiled(), "{name}");
        sources.push(table.rust_source(name)?);
    }
    let widths: Vec<usize> = tables.iter().map(CompiledBatch::width).collect();
    let runs = run_generated(&sources, &names, &widths, &xs);
    for ((table, name), run) in tables.iter().zip(names).zip(runs) {
        assert_eq!(run.len(), 40, "{name}: a line per point");
        for (p, (ok, values)) in run.iter().enumerate() {
            let x = &xs[p * 3..p * 3 + 3];
            if p == 7 && name != "ad_1_2" {
                // The table of h: the divisor x₂ − 1/2 is zero, which the program checks.
                assert!(!ok, "{name}: the pole is refused");
                assert!(table.eval(x).is_err(), "{name}: and is an error in lieflow");
                continue;
            }
            assert!(ok, "{name}: point {p} computed");
            let expected = table.eval(x)?;
            for (i, (g, e)) in values.iter().zip(&expected).enumerate() {
                assert!(
                    g.to_bits() == e.to_bits(),
                    "{name}: point {p}, value {i}: generated {g:e}, lieflow {e:e}"
                );
            }
        }
    }
    // The Taylor table's program has the values of the single-point sweep, orders 1..=3.
    for (p, x) in xs.chunks(3).enumerate().filter(|(p, _)| *p != 7) {
        let single = lie_derivatives(&model, x, 3)?.transpose();
        assert_eq!(
            tables[4].eval(x)?,
            single.as_slice()[2..],
            "taylor_1_3: point {p}"
        );
    }
    Ok(())
}

#[test]
fn only_a_compiled_table_with_an_identifier_has_a_source() -> Result<()> {
    let model = model()?;
    let at = [0.1, 0.2, 0.3];
    // On the Taylor path only L_f^k h from order 1 on is compiled (its sweep).
    for taylor in [
        CompiledBatch::lie_derivatives(&model, 0..=0, Path::Taylor, &at)?,
        CompiledBatch::mixed_lie_derivatives(&model, 0..=2, Path::Taylor, &at)?,
    ] {
        assert!(matches!(
            taylor.rust_source("f"),
            Err(LieError::NotCompiled { .. })
        ));
    }
    let taylor = CompiledBatch::lie_derivatives(&model, 0..=1, Path::Taylor, &at)?;
    assert!(taylor.rust_source("f").is_ok());
    let nested = CompiledBatch::lie_derivatives(&model, 0..=1, Path::Nested, &at)?;
    for bad in ["", "_", "1a", "a-b", "fn", "gen", "lie derivative", "ẋ"] {
        assert_eq!(
            nested.rust_source(bad),
            Err(LieError::InvalidIdentifier {
                name: bad.to_string()
            }),
            "{bad:?}"
        );
    }
    for good in ["a", "_a", "lie_f_h_2", "A1"] {
        assert!(nested.rust_source(good).is_ok(), "{good:?}");
    }
    Ok(())
}
