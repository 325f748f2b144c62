//! A [`Program`] written out as the source of a Rust function, the same operations in the same
//! order: compiled by rustc, it computes at one point the bits the program computes there, with
//! its values in registers instead of slots and no dispatch per instruction.

use std::fmt::Write as _;

use super::{Check, Instr, Operand, Program, Slot};
use crate::trace::Arith;

impl Program {
    /// The source of `pub fn {name}(x: &[f64; n], out: &mut [f64; results]) -> bool`, with
    /// the lines of `doc` as its doc comment: the program's results at the point `x` into
    /// `out`, and whether the point was computed (the program's inputs, checks and results
    /// are finite there; where not, `out` holds what the operations gave, and the point is to
    /// be computed the ordinary way). Each value is a `let`, named by its instruction.
    pub(crate) fn rust_source(&self, name: &str, doc: &[String]) -> String {
        let values = Values::of(self);
        let mut body = Vec::new();
        let mut checked = false;
        let mut next = 0;
        let mut current = vec![String::new(); self.slots];
        let read = |current: &[String], s: Slot| current[s as usize].clone();
        let operand = |current: &[String], v: Operand| match v {
            Operand::Slot(s) => read(current, s),
            Operand::Const(c) => literal(c),
        };
        let mut define = |current: &mut Vec<String>, s: Slot| {
            let name = values.name(next);
            next += 1;
            current[s as usize].clone_from(&name);
            name
        };
        for instr in &self.instrs {
            match *instr {
                Instr::Load(i, d) => {
                    let v = define(&mut current, d);
                    body.push(format!("let {v} = x[{i}];"));
                }
                Instr::Arith(o, a, b, d) => {
                    let (a, b) = (read(&current, a), read(&current, b));
                    let v = define(&mut current, d);
                    body.push(format!("let {v} = {a} {} {b};", symbol(o)));
                }
                Instr::ArithConst(o, a, c, d) => {
                    let a = read(&current, a);
                    let v = define(&mut current, d);
                    body.push(format!("let {v} = {a} {} {};", symbol(o), literal(c)));
                }
                Instr::ConstArith(o, c, b, d) => {
                    let b = read(&current, b);
                    let v = define(&mut current, d);
                    body.push(format!("let {v} = {} {} {b};", literal(c), symbol(o)));
                }
                Instr::Unary(phi, a, d) => {
                    let a = read(&current, a);
                    let v = define(&mut current, d);
                    body.push(format!("let {v} = {};", phi.code(&[&a])));
                }
                Instr::Binary(phi, a, b, d) => {
                    let (a, b) = (operand(&current, a), operand(&current, b));
                    let v = define(&mut current, d);
                    body.push(format!("let {v} = {};", phi.code(&[&a, &b])));
                }
                Instr::Pair(phi, a, d, e) => {
                    let a = read(&current, a);
                    let first = define(&mut current, d);
                    let second = define(&mut current, e);
                    body.push(format!("let ({first}, {second}) = {};", phi.code(&[&a])));
                }
                Instr::Check(check, s) => {
                    let v = read(&current, s);
                    checked = true;
                    body.push(match check {
                        Check::Finite => format!("ok &= {v}.is_finite();"),
                        Check::FiniteNonzero => format!("ok &= {v}.is_finite() && {v} != 0.0;"),
                    });
                }
            }
        }
        for (i, &r) in self.results.iter().enumerate() {
            body.push(format!("out[{i}] = {};", operand(&current, r)));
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
        if !values.loads {
            let _ = writeln!(src, "    let _ = x;");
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

/// The values a program defines, in order (a pair defines two), and which of them are read.
struct Values {
    read: Vec<bool>,
    loads: bool,
}

impl Values {
    fn of(program: &Program) -> Self {
        let mut read = Vec::new();
        let mut current = vec![usize::MAX; program.slots];
        for instr in &program.instrs {
            let (reads, writes) = access(instr);
            for s in reads.into_iter().flatten() {
                read[current[s as usize]] = true;
            }
            for s in writes.into_iter().flatten() {
                current[s as usize] = read.len();
                read.push(false);
            }
        }
        for &r in &program.results {
            if let Operand::Slot(s) = r {
                read[current[s as usize]] = true;
            }
        }
        let loads = program.instrs.iter().any(|i| matches!(i, Instr::Load(..)));
        Self { read, loads }
    }

    /// The variable of value `i`: `v{i}`, or `_v{i}` if nothing reads it (the unread half of
    /// a pair).
    fn name(&self, i: usize) -> String {
        if self.read[i] {
            format!("v{i}")
        } else {
            format!("_v{i}")
        }
    }
}

/// The slots an instruction reads, and those it writes (in the order of its values).
fn access(instr: &Instr) -> ([Option<Slot>; 2], [Option<Slot>; 2]) {
    let slot = |v: Operand| match v {
        Operand::Slot(s) => Some(s),
        Operand::Const(_) => None,
    };
    match *instr {
        Instr::Load(_, d) => ([None, None], [Some(d), None]),
        Instr::Arith(_, a, b, d) => ([Some(a), Some(b)], [Some(d), None]),
        Instr::ArithConst(_, a, _, d) | Instr::ConstArith(_, _, a, d) | Instr::Unary(_, a, d) => {
            ([Some(a), None], [Some(d), None])
        }
        Instr::Binary(_, a, b, d) => ([slot(a), slot(b)], [Some(d), None]),
        Instr::Pair(_, a, d, e) => ([Some(a), None], [Some(d), Some(e)]),
        Instr::Check(_, s) => ([Some(s), None], [None, None]),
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
    use crate::compiled::compile_at;

    #[test]
    fn a_divisor_of_a_folded_zero_is_checked_nonzero() {
        // x₀ + (x₀·0)/x₁: the quotient folds to 0, so x₁ must be finite and nonzero.
        let program = compile_at(&[1.0, 2.0], |x, results, _| {
            results.push(x[0] + x[0] * 0.0 / x[1]);
        });
        let program = program.unwrap_or_else(|| panic!("a replayable recording compiles"));
        let source = program.rust_source("f", &["doc".to_string()]);
        let expected = "/// doc
#[allow(clippy::all, clippy::pedantic)]
#[inline]
pub fn f(x: &[f64; 2], out: &mut [f64; 1]) -> bool {
    let mut ok = true;
    let v0 = x[0];
    ok &= v0.is_finite();
    let v1 = x[1];
    ok &= v1.is_finite() && v1 != 0.0;
    out[0] = v0;
    ok && out.iter().all(|v| v.is_finite())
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
