//! The expression grammar, parsed with winnow:
//!
//! ```text
//! expression := sum
//! sum        := product (('+' | '-') product)*          left-associative
//! product    := unary (('*' | '/') unary)*              left-associative
//! unary      := ('-' | '+') unary | power
//! power      := primary ('^' unary)?                    right-associative, above unary minus
//! primary    := number | name '(' (sum (',' sum)*)? ')' | name | '(' sum ')'
//! number     := digits ('.' digits?)? exponent? | '.' digits exponent?
//! exponent   := ('e' | 'E') ('+' | '-')? digits
//! name       := [A-Za-z_][A-Za-z0-9_]*
//! ```
//!
//! so `-x^2` = −(x²), `2^3^2` = 2⁹ = 512 and `2^-1` = ½, as in mathematics and SymPy. The
//! parser is total: every input gives a tree or a [`SyntaxError`] (nesting is bounded by
//! [`MAX_NESTING`] and the tree's height by [`MAX_HEIGHT`], so no input exhausts the stack).
//! A run of sums or of products is read in a loop into one node, so a sum of 100 000 terms is
//! as shallow as a sum of two.

use std::ops::Range;

use winnow::ascii::{digit0, digit1, multispace0};
use winnow::combinator::{alt, cut_err, eof, opt, preceded};
use winnow::error::{ContextError, ErrMode, ModalResult, StrContext, StrContextValue};
use winnow::prelude::*;
use winnow::stream::{LocatingSlice, Location, Stateful};
use winnow::token::{one_of, take_while};

use crate::ast::{BinaryOp, Expr, ExprKind};

/// The deepest nesting of parentheses, unary signs, exponents and call arguments accepted.
pub const MAX_NESTING: usize = 64;

/// The greatest height of an expression's tree accepted (a run of sums or products is one
/// level; parentheses, signs, powers and calls add one each): deeper expressions should be
/// split into `defs`.
pub const MAX_HEIGHT: usize = 512;

/// A syntax error at a byte offset of the expression's text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SyntaxError {
    /// Byte offset into the expression's text.
    pub offset: usize,
    /// What the parser expected there.
    pub expected: String,
    /// What it found: the character there in quotes, or "the end of the expression".
    pub found: String,
}

type Input<'a> = Stateful<LocatingSlice<&'a str>, usize>;

fn expected(what: &'static str) -> StrContext {
    StrContext::Expected(StrContextValue::Description(what))
}

fn cut_with(what: &'static str) -> ErrMode<ContextError> {
    let mut error = ContextError::new();
    error.push(expected(what));
    ErrMode::Cut(error)
}

/// Parses one expression; the whole text must be consumed.
pub fn parse_expression(text: &str) -> Result<Expr, SyntaxError> {
    let input = Stateful {
        input: LocatingSlice::new(text),
        state: 0,
    };
    let mut whole = (
        multispace0,
        sum,
        multispace0,
        cut_err(eof.context(expected("an operator or the end of the expression"))),
    )
        .map(|(_, e, _, _)| e);
    whole.parse(input).map_err(|error| {
        let offset = error.offset();
        let expected = error
            .inner()
            .context()
            .find_map(|c| match c {
                StrContext::Expected(StrContextValue::Description(d)) => Some((*d).to_string()),
                _ => None,
            })
            .unwrap_or_else(|| "an expression".to_string());
        SyntaxError {
            offset,
            expected,
            found: found_at(text, offset),
        }
    })
}

/// The character at `offset`, quoted, or "the end of the expression".
fn found_at(text: &str, offset: usize) -> String {
    match text.get(offset..).and_then(|rest| rest.chars().next()) {
        Some(c) => format!("{c:?}"),
        None => "the end of the expression".to_string(),
    }
}

/// Builds a node, refusing trees higher than [`MAX_HEIGHT`].
fn node(kind: ExprKind, span: Range<usize>) -> ModalResult<Expr> {
    let e = Expr::new(kind, span);
    if e.height > MAX_HEIGHT {
        Err(cut_with(
            "a shorter expression (split it into defs: at most 512 levels of operations)",
        ))
    } else {
        Ok(e)
    }
}

fn ws(i: &mut Input<'_>) -> ModalResult<()> {
    multispace0.void().parse_next(i)
}

fn sum(i: &mut Input<'_>) -> ModalResult<Expr> {
    chain(i, ['+', '-'], product)
}

fn product(i: &mut Input<'_>) -> ModalResult<Expr> {
    chain(i, ['*', '/'], unary)
}

/// `operand (op operand)*` with the two operators `ops` (`+ -` or `* /`), read in a loop into
/// one [`ExprKind::Chain`] node (a single operand is itself): a chain of any length adds one
/// level to the tree.
fn chain(
    i: &mut Input<'_>,
    ops: [char; 2],
    mut operand: impl FnMut(&mut Input<'_>) -> ModalResult<Expr>,
) -> ModalResult<Expr> {
    let first = operand(i)?;
    let mut rest = Vec::new();
    loop {
        let checkpoint = i.checkpoint();
        ws(i)?;
        let Some(op) = opt(one_of(ops)).parse_next(i)? else {
            i.reset(&checkpoint);
            break;
        };
        ws(i)?;
        let rhs = cut_err(|i: &mut Input<'_>| operand(i)).parse_next(i)?;
        let op = match op {
            '+' => BinaryOp::Add,
            '-' => BinaryOp::Sub,
            '*' => BinaryOp::Mul,
            _ => BinaryOp::Div,
        };
        rest.push((op, rhs));
    }
    match rest.last() {
        None => Ok(first),
        Some((_, last)) => {
            let span = first.span.start..last.span.end;
            node(ExprKind::Chain(Box::new(first), rest), span)
        }
    }
}

/// Every recursion of the grammar passes through `unary`, so its depth bounds the stack.
fn unary(i: &mut Input<'_>) -> ModalResult<Expr> {
    if i.state >= MAX_NESTING {
        return Err(cut_with(
            "less nesting (at most 64 levels of parentheses, signs and exponents)",
        ));
    }
    i.state += 1;
    let result = unary_inner(i);
    i.state -= 1;
    result
}

fn unary_inner(i: &mut Input<'_>) -> ModalResult<Expr> {
    let start = i.current_token_start();
    match opt(one_of(['-', '+'])).parse_next(i)? {
        Some(sign) => {
            ws(i)?;
            let operand = cut_err(unary).parse_next(i)?;
            if sign == '+' {
                return Ok(operand);
            }
            let span = start..operand.span.end;
            node(ExprKind::Neg(Box::new(operand)), span)
        }
        None => power(i),
    }
}

fn power(i: &mut Input<'_>) -> ModalResult<Expr> {
    let base = primary(i)?;
    let checkpoint = i.checkpoint();
    ws(i)?;
    if opt('^').parse_next(i)?.is_none() {
        i.reset(&checkpoint);
        return Ok(base);
    }
    ws(i)?;
    let exponent = cut_err(unary).parse_next(i)?;
    let span = base.span.start..exponent.span.end;
    node(
        ExprKind::Binary(BinaryOp::Pow, Box::new(base), Box::new(exponent)),
        span,
    )
}

fn primary(i: &mut Input<'_>) -> ModalResult<Expr> {
    alt((number, call_or_name, parenthesized))
        .context(expected("a number, a name, a function call or '('"))
        .parse_next(i)
}

fn parenthesized(i: &mut Input<'_>) -> ModalResult<Expr> {
    let start = i.current_token_start();
    '('.parse_next(i)?;
    ws(i)?;
    let mut inner = cut_err(sum).parse_next(i)?;
    ws(i)?;
    cut_err(')'.context(expected("')' or an operator"))).parse_next(i)?;
    // The parentheses belong to the node, so errors about it underline them too.
    inner.span = start..i.current_token_start();
    Ok(inner)
}

fn number(i: &mut Input<'_>) -> ModalResult<Expr> {
    let exponent = (
        one_of(['e', 'E']),
        opt(one_of(['+', '-'])),
        cut_err(digit1.context(expected("the digits of the exponent"))),
    );
    let start = i.checkpoint();
    let (text, span) = (
        alt(((digit1, opt(('.', digit0))).void(), ('.', digit1).void())),
        opt(exponent),
    )
        .take()
        .with_span()
        .parse_next(i)?;
    match text.parse::<f64>() {
        Ok(value) if value.is_finite() => node(ExprKind::Number(value), span),
        _ => {
            // Point at the number, not past it.
            i.reset(&start);
            Err(cut_with("a finite number"))
        }
    }
}

fn identifier<'a>(i: &mut Input<'a>) -> ModalResult<&'a str> {
    (
        one_of(|c: char| c.is_ascii_alphabetic() || c == '_'),
        take_while(0.., |c: char| c.is_ascii_alphanumeric() || c == '_'),
    )
        .take()
        .parse_next(i)
}

fn call_or_name(i: &mut Input<'_>) -> ModalResult<Expr> {
    let (name, name_span) = identifier.with_span().parse_next(i)?;
    let checkpoint = i.checkpoint();
    ws(i)?;
    if opt('(').parse_next(i)?.is_none() {
        i.reset(&checkpoint);
        return node(ExprKind::Name(name.to_string()), name_span);
    }
    ws(i)?;
    let mut args = Vec::new();
    if opt(')').parse_next(i)?.is_none() {
        loop {
            args.push(cut_err(argument).parse_next(i)?);
            ws(i)?;
            let separator =
                cut_err(one_of([',', ')']).context(expected("',' or ')'"))).parse_next(i)?;
            if separator == ')' {
                break;
            }
            ws(i)?;
        }
    }
    let span = name_span.start..i.current_token_start();
    node(
        ExprKind::Call {
            name: name.to_string(),
            name_span,
            args,
        },
        span,
    )
}

/// A call argument: a sum, counted as one level of nesting.
fn argument(i: &mut Input<'_>) -> ModalResult<Expr> {
    if i.state >= MAX_NESTING {
        return Err(cut_with(
            "less nesting (at most 64 levels of parentheses, signs and exponents)",
        ));
    }
    i.state += 1;
    let result = preceded(ws, sum).parse_next(i);
    i.state -= 1;
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tree as a fully parenthesized string.
    fn show(e: &Expr) -> String {
        match &e.kind {
            ExprKind::Number(v) => format!("{v}"),
            ExprKind::Name(n) => n.clone(),
            ExprKind::Neg(a) => format!("(-{})", show(a)),
            ExprKind::Binary(op, a, b) => format!("({} {} {})", show(a), op.symbol(), show(b)),
            ExprKind::Chain(first, rest) => rest.iter().fold(show(first), |s, (op, e)| {
                format!("({s} {} {})", op.symbol(), show(e))
            }),
            ExprKind::Call { name, args, .. } => {
                let args: Vec<String> = args.iter().map(show).collect();
                format!("{name}({})", args.join(", "))
            }
        }
    }

    fn tree(text: &str) -> String {
        match parse_expression(text) {
            Ok(e) => show(&e),
            Err(e) => format!(
                "error at {}: expected {}, found {}",
                e.offset, e.expected, e.found
            ),
        }
    }

    #[test]
    fn precedence_and_associativity() {
        let cases = [
            ("-x^2", "(-(x ^ 2))"),
            ("2^3^2", "(2 ^ (3 ^ 2))"),
            ("2^-1", "(2 ^ (-1))"),
            ("2^-x^2", "(2 ^ (-(x ^ 2)))"),
            ("(-x)^2", "((-x) ^ 2)"),
            ("a - b - c", "((a - b) - c)"),
            ("a / b / c", "((a / b) / c)"),
            ("a + b * c", "(a + (b * c))"),
            ("a * b ^ c", "(a * (b ^ c))"),
            ("-a * b", "((-a) * b)"),
            ("a * -b", "(a * (-b))"),
            ("--a", "(-(-a))"),
            ("+a", "a"),
            ("a - -b", "(a - (-b))"),
            ("x^2^-1", "(x ^ (2 ^ (-1)))"),
            ("atan2(y, x) + pow(a, 2)", "(atan2(y, x) + pow(a, 2))"),
            ("sin (x)", "sin(x)"),
            ("f()", "f()"),
            ("1e-3 * .5 + 2.", "((0.001 * 0.5) + 2)"),
            ("  x\t*\ny ", "(x * y)"),
        ];
        for (text, expected) in cases {
            assert_eq!(tree(text), expected, "{text}");
        }
    }

    #[test]
    fn spans_cover_the_source() -> Result<(), SyntaxError> {
        let e = parse_expression("  a + sin(b)")?;
        assert_eq!(e.span, 2..12);
        let ExprKind::Chain(a, rest) = &e.kind else {
            panic!("not a sum: {e:?}");
        };
        let [(BinaryOp::Add, b)] = rest.as_slice() else {
            panic!("not one sum: {rest:?}");
        };
        assert_eq!(a.span, 2..3);
        assert_eq!(b.span, 6..12);
        let ExprKind::Call { name_span, .. } = &b.kind else {
            panic!("not a call: {b:?}");
        };
        assert_eq!(*name_span, 6..9);
        Ok(())
    }

    #[test]
    fn syntax_errors_say_where_and_what() {
        let cases = [
            (
                "",
                "error at 0: expected a number, a name, a function call or '(', found the end of the expression",
            ),
            (
                "x +",
                "error at 3: expected a number, a name, a function call or '(', found the end of the expression",
            ),
            (
                "x y",
                "error at 2: expected an operator or the end of the expression, found 'y'",
            ),
            (
                "(x + 1",
                "error at 6: expected ')' or an operator, found the end of the expression",
            ),
            (
                "sin(x",
                "error at 5: expected ',' or ')', found the end of the expression",
            ),
            (
                "sin(x,)",
                "error at 6: expected a number, a name, a function call or '(', found ')'",
            ),
            (
                "1e",
                "error at 2: expected the digits of the exponent, found the end of the expression",
            ),
            ("1e999", "error at 0: expected a finite number, found '1'"),
            (
                "x * # 2",
                "error at 4: expected a number, a name, a function call or '(', found '#'",
            ),
            (
                "2 ^ ^ 3",
                "error at 4: expected a number, a name, a function call or '(', found '^'",
            ),
            (
                "x)",
                "error at 1: expected an operator or the end of the expression, found ')'",
            ),
        ];
        for (text, expected) in cases {
            assert_eq!(tree(text), expected, "{text:?}");
        }
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_stack_overflow() {
        let deep = format!("{}x{}", "(".repeat(10_000), ")".repeat(10_000));
        assert!(tree(&deep).contains("less nesting"), "{}", tree(&deep));
        let signs = format!("{}x", "-".repeat(10_000));
        assert!(tree(&signs).contains("less nesting"));
        let tower = vec!["2"; 10_000].join("^");
        assert!(tree(&tower).contains("less nesting"));
        // A long sum is not nesting: one chain, two levels high.
        let long = parse_expression(&vec!["x"; 10_000].join("+"));
        assert_eq!(long.map(|e| e.height), Ok(2));
        // Just within the limits.
        let ok = format!(
            "{}x{}",
            "(".repeat(MAX_NESTING - 1),
            ")".repeat(MAX_NESTING - 1)
        );
        assert_eq!(tree(&ok), "x");
        let ok = vec!["x"; MAX_HEIGHT].join("+");
        assert!(parse_expression(&ok).is_ok());
    }
}
