//! A [`Program`] written out as the source of a Rust function, the same operations in the same
//! order: compiled by rustc, it computes at one point the bits the program computes there, with
//! its values in registers and no dispatch per instruction.

use std::fmt::Write as _;

use super::{Instr, Operand, Program, Slot};
use crate::f64_fn::Arith;

impl Program {
    /// The source of `pub fn {name}(x: &[f64; n], out: &mut [f64; results]) -> bool`, with
    /// the lines of `doc` as its doc comment: the program's results at the point `x` into
    /// `out`, and whether the point was computed (the program's inputs, checks and results
    /// are finite there; where not, `out` holds what the operations gave, and the point is to
    /// be computed the ordinary way).
    ///
    /// The values live in an array of the program's slots, `s`, each instruction a statement
    /// on it: one `let` per value would nest a lexical scope per value in the debug
    /// information, and LLVM overflowed its stack on a function of 7 000 of them. Indexed by
    /// constants only, the array is taken apart into registers by the optimizer.
    pub(crate) fn rust_source(&self, name: &str, doc: &[String]) -> String {
        let slot = |s: Slot| format!("s[{s}]");
        let operand = |v: Operand| match v {
            Operand::Slot(s) => slot(s),
            Operand::Const(c) => literal(c),
        };
        let mut checked = false;
        let mut body = Vec::new();
        for instr in &self.instrs {
            body.push(match *instr {
                Instr::Load(i, d) => format!("{} = x[{i}];", slot(d)),
                Instr::Arith(o, a, b, d) => {
                    format!("{} = {} {} {};", slot(d), slot(a), symbol(o), slot(b))
                }
                Instr::ArithConst(o, a, c, d) => {
                    format!("{} = {} {} {};", slot(d), slot(a), symbol(o), literal(c))
                }
                Instr::ConstArith(o, c, b, d) => {
                    format!("{} = {} {} {};", slot(d), literal(c), symbol(o), slot(b))
                }
                Instr::MulAdd(a, b, c, d) => {
                    format!("{} = {} * {} + {};", slot(d), slot(a), slot(b), slot(c))
                }
                Instr::Three(products, operands, d) => {
                    let terms: Vec<String> = (0..3)
                        .map(|k| match products[k] {
                            true => {
                                format!("{} * {}", slot(operands[2 * k]), slot(operands[2 * k + 1]))
                            }
                            false => slot(operands[2 * k]),
                        })
                        .collect();
                    format!("{} = {};", slot(d), terms.join(" + "))
                }
                Instr::Dot([a, b, c, e], d) => {
                    let [a, b, c, e] = [a, b, c, e].map(slot);
                    format!("{} = {a} * {b} + {c} * {e};", slot(d))
                }
                Instr::MulConstAdd(a, k, c, d) => {
                    format!("{} = {} * {} + {};", slot(d), slot(a), literal(k), slot(c))
                }
                Instr::Unary(phi, a, d) => format!("{} = {};", slot(d), phi.code(&[&slot(a)])),
                Instr::Binary(phi, a, b, d) => {
                    format!("{} = {};", slot(d), phi.code(&[&operand(a), &operand(b)]))
                }
                Instr::Pair(phi, a, d, e) => {
                    format!("({}, {}) = {};", slot(d), slot(e), phi.code(&[&slot(a)]))
                }
                Instr::Check(s) => {
                    checked = true;
                    format!("ok &= {}.is_finite();", slot(s))
                }
            });
        }
        for (i, &r) in self.results.iter().enumerate() {
            body.push(format!("out[{i}] = {};", operand(r)));
        }
        let mut src = String::new();
        for line in doc {
            let _ = writeln!(src, "{}", format!("/// {line}").trim_end());
        }
        let (n, width) = (self.inputs, self.results.len());
        let _ = writeln!(src, "#[allow(clippy::all, clippy::pedantic)]");
        let _ = writeln!(src, "#[inline]");
        let _ = writeln!(
            src,
            "pub fn {name}(x: &[f64; {n}], out: &mut [f64; {width}]) -> bool {{"
        );
        if self.instrs.iter().all(|i| !matches!(i, Instr::Load(..))) {
            let _ = writeln!(src, "    let _ = x;");
        }
        if self.slots > 0 {
            let _ = writeln!(src, "    let mut s = [0.0_f64; {}];", self.slots);
        }
        if checked {
            let _ = writeln!(src, "    let mut ok = true;");
        }
        for line in body {
            let _ = writeln!(src, "    {line}");
        }
        let finite = "out.iter().all(|v| v.is_finite())";
        if checked {
            let _ = writeln!(src, "    ok && {finite}");
        } else {
            let _ = writeln!(src, "    {finite}");
        }
        src.push_str("}\n");
        src
    }
}

/// The operator of `o`.
fn symbol(o: Arith) -> &'static str {
    match o {
        Arith::Add => "+",
        Arith::Sub => "-",
        Arith::Mul => "*",
        Arith::Div => "/",
    }
}

/// `c` as Rust code of exactly its bits: the shortest literal that reads back as `c` (Rust's
/// `{:?}`), the infinities by name, and a NaN by its bits.
fn literal(c: f64) -> String {
    match c {
        c if c.is_finite() => format!("{c:?}"),
        f64::INFINITY => "f64::INFINITY".to_string(),
        f64::NEG_INFINITY => "f64::NEG_INFINITY".to_string(),
        nan => format!("f64::from_bits({:#018x})", nan.to_bits()),
    }
}

#[cfg(test)]
mod tests {
    use super::literal;
    use crate::compiled::tests::compile_at;
    use num_dual::DualNum;

    #[test]
    fn a_program_as_rust_applies_the_graphs_operations_and_checks_its_result() {
        // x₀·x₁ + sin x₀: the product fused into the sum, sin from one `sin_cos` call; a
        // finite result implies finite inputs, so they need no checks of their own.
        let program = compile_at(&[1.0, 2.0], |x, results, _| {
            results.push(x[0] * x[1] + x[0].sin());
        });
        let source = program.rust_source("f", &["doc".to_string()]);
        let expected = "/// doc
#[allow(clippy::all, clippy::pedantic)]
#[inline]
pub fn f(x: &[f64; 2], out: &mut [f64; 1]) -> bool {
    let mut s = [0.0_f64; 4];
    s[0] = x[0];
    s[1] = x[1];
    (s[2], s[3]) = f64::sin_cos(s[0]);
    s[2] = s[0] * s[1] + s[2];
    out[0] = s[2];
    out.iter().all(|v| v.is_finite())
}
";
        assert_eq!(source, expected);
    }

    #[test]
    fn a_literal_reads_back_as_its_bits() {
        for c in [0.1, -0.0, 0.0, 1e-300, 5e-324, 1.5e300, -0.075, f64::MAX] {
            let text = literal(c);
            assert_eq!(
                text.parse::<f64>().map(f64::to_bits),
                Ok(c.to_bits()),
                "{text}"
            );
        }
        assert_eq!(literal(f64::NEG_INFINITY), "f64::NEG_INFINITY");
        assert_eq!(literal(f64::NAN), "f64::from_bits(0x7ff8000000000000)");
    }
}
