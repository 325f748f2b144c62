//! Every kind of bad model file gets a typed error naming the file, the line and the column.

use lieflow_expr::{ErrorKind, ExprModel, Location, ModelError};

/// A valid file; each test breaks one line of it.
const GOOD: &str = r#"name = "unicycle"
states = ["x", "y", "theta"]
inputs = ["v", "omega"]
params = { L = 0.5 }
defs = { px = "x + L*cos(theta)", py = "y + L*sin(theta)" }
f = ["0", "0", "0"]
g = [["cos(theta)", "sin(theta)", "0"], ["0", "0", "1"]]
h = ["px", "py"]
domain = { theta = [-3.0, 3.0] }
"#;

/// The error of `GOOD` with `from` replaced by `to`.
fn error(from: &str, to: &str) -> ModelError {
    assert!(GOOD.contains(from), "{from}");
    match ExprModel::parse(&GOOD.replacen(from, to, 1), "m.toml") {
        Ok(_) => panic!("{from} -> {to} was accepted"),
        Err(e) => e,
    }
}

fn at(e: &ModelError) -> (usize, usize) {
    let Location { line, column } = e.location.unwrap_or(Location { line: 0, column: 0 });
    (line, column)
}

#[test]
fn the_good_file_compiles() -> Result<(), ModelError> {
    ExprModel::parse(GOOD, "m.toml").map(|_| ())
}

#[test]
fn unknown_name() {
    let e = error("\"x + L*cos(theta)\"", "\"x + M*cos(theta)\"");
    assert_eq!(e.kind, ErrorKind::UnknownName { name: "M".into() });
    assert_eq!(at(&e), (5, 20));
    assert_eq!(
        e.to_string(),
        "m.toml:5:20: unknown name `M`: expected a state, a parameter, a def, `pi` or `e`"
    );
    // In f, g and h too, and in the domain.
    assert_eq!(at(&error("f = [\"0\",", "f = [\"u\",")), (6, 7));
    assert_eq!(
        at(&error("[\"0\", \"0\", \"1\"]]", "[\"0\", \"0\", \"2*z\"]]")),
        (7, 55)
    );
    assert_eq!(at(&error("h = [\"px\",", "h = [\"qx\",")), (8, 7));
    let e = error("{ theta = [", "{ phi = [");
    assert_eq!(
        (e.kind.clone(), at(&e)),
        (ErrorKind::UnknownName { name: "phi".into() }, (9, 12))
    );
}

#[test]
fn wrong_number_of_entries() {
    let e = error("f = [\"0\", \"0\", \"0\"]", "f = [\"0\", \"0\"]");
    assert_eq!(
        e.kind,
        ErrorKind::WrongCount {
            what: "`f` (one per state)".into(),
            expected: 3,
            found: 2
        }
    );
    assert_eq!(at(&e), (6, 5));
    let e = error(", [\"0\", \"0\", \"1\"]]", "]");
    assert!(
        matches!(
            e.kind,
            ErrorKind::WrongCount {
                expected: 2,
                found: 1,
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(at(&e), (7, 5));
    let e = error("[\"0\", \"0\", \"1\"]]", "[\"0\", \"1\"]]");
    assert!(
        matches!(
            e.kind,
            ErrorKind::WrongCount {
                expected: 3,
                found: 2,
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(at(&e), (7, 41));
    let e = error("h = [", "outputs = [\"a\"]\nh = [");
    assert!(
        matches!(
            e.kind,
            ErrorKind::WrongCount {
                expected: 2,
                found: 1,
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(at(&e), (8, 11));
    let e = error("[-3.0, 3.0]", "[-3.0]");
    assert!(
        matches!(
            e.kind,
            ErrorKind::WrongCount {
                expected: 2,
                found: 1,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn syntax_errors_point_into_the_string() {
    let e = error("\"y + L*sin(theta)\"", "\"y + L*sin(theta))\"");
    assert_eq!(
        e.kind,
        ErrorKind::Syntax {
            expected: "an operator or the end of the expression".into(),
            found: "')'".into()
        }
    );
    assert_eq!(at(&e), (5, 57));
    let e = error("\"x + L*cos(theta)\"", "\"x + * L\"");
    assert_eq!(at(&e), (5, 20));
    assert!(
        e.to_string()
            .contains("expected a number, a name, a function call or '('")
    );
    // A literal string: the same columns.
    let e = error("\"x + L*cos(theta)\"", "'x + * L'");
    assert_eq!(at(&e), (5, 20));
    // A multi-line string: the line of the error.
    let e = error("h = [\"px\", \"py\"]", "h = [\"px\", \"\"\"\npy +\n\"\"\"]");
    assert_eq!(at(&e), (10, 1));
}

#[test]
fn toml_errors() {
    let e = error("states = [", "states = [[");
    assert!(matches!(e.kind, ErrorKind::Toml { .. }), "{e}");
    assert!(at(&e).0 >= 2, "{e}");
    let e = error("inputs = [\"v\", \"omega\"]", "inputs = \"v\"");
    assert_eq!(
        e.kind,
        ErrorKind::WrongType {
            what: "`inputs`".into(),
            expected: "an array",
            found: "a string"
        }
    );
    assert_eq!(at(&e), (3, 10));
    let e = error("f = [\"0\",", "f = [true,");
    assert!(matches!(e.kind, ErrorKind::WrongType { .. }), "{e}");
    assert_eq!(at(&e), (6, 6));
    let e = error("name = \"unicycle\"\n", "");
    assert_eq!(e.kind, ErrorKind::MissingKey { key: "name" });
    let e = error("domain", "domian");
    assert!(matches!(e.kind, ErrorKind::UnknownKey { .. }), "{e}");
    assert_eq!(at(&e), (9, 1));
}

#[test]
fn wrong_arity_and_unknown_functions() {
    let e = error("cos(theta)\", \"sin", "cos(theta, x)\", \"sin");
    assert_eq!(
        e.kind,
        ErrorKind::WrongArity {
            function: "cos".into(),
            expected: 1,
            found: 2
        }
    );
    assert_eq!(at(&e), (7, 8));
    let e = error("cos(theta)\", \"sin", "atan2(theta)\", \"sin");
    assert!(
        matches!(
            e.kind,
            ErrorKind::WrongArity {
                expected: 2,
                found: 1,
                ..
            }
        ),
        "{e}"
    );
    let e = error("cos(theta)\", \"sin", "cosine(theta)\", \"sin");
    assert_eq!(
        e.kind,
        ErrorKind::UnknownFunction {
            name: "cosine".into()
        }
    );
    assert_eq!(at(&e), (7, 8));
    let e = error("cos(theta)\", \"sin", "cos\", \"sin");
    assert_eq!(e.kind, ErrorKind::MissingArguments { name: "cos".into() });
}

#[test]
fn names_defined_twice() {
    let e = error("params = { L = 0.5 }", "params = { x = 0.5 }");
    assert_eq!(
        e.kind,
        ErrorKind::DuplicateName {
            name: "x".into(),
            first: Location {
                line: 2,
                column: 11
            }
        }
    );
    assert_eq!(at(&e), (4, 12));
    let e = error("py = \"y", "L = \"y");
    assert!(matches!(e.kind, ErrorKind::DuplicateName { .. }), "{e}");
    assert_eq!(at(&e), (5, 35));
    let e = error("[\"v\", \"omega\"]", "[\"v\", \"v\"]");
    assert!(matches!(e.kind, ErrorKind::DuplicateName { .. }), "{e}");
    assert_eq!(at(&e), (3, 16));
    // An input named like a state, a parameter or a def named like an input: the error at
    // the later of the two.
    let e = error("inputs = [\"v\"", "inputs = [\"x\"");
    assert_eq!(
        e.kind,
        ErrorKind::DuplicateName {
            name: "x".into(),
            first: Location {
                line: 2,
                column: 11
            }
        }
    );
    assert_eq!(at(&e), (3, 11));
    let e = error("params = { L = 0.5 }", "params = { omega = 0.5 }");
    assert_eq!(
        e.kind,
        ErrorKind::DuplicateName {
            name: "omega".into(),
            first: Location {
                line: 3,
                column: 16
            }
        }
    );
    assert_eq!(at(&e), (4, 12));
    let e = error("defs = { px", "defs = { v");
    assert!(
        matches!(e.kind, ErrorKind::DuplicateName { ref name, .. } if name == "v"),
        "{e}"
    );
    assert_eq!(at(&e), (5, 10));
    // The TOML parser itself refuses a key given twice in one table.
    let e = error("py = \"y", "px = \"y");
    assert!(matches!(e.kind, ErrorKind::Toml { .. }), "{e}");
    let e = error("\"theta\"]", "\"pi\"]");
    assert_eq!(e.kind, ErrorKind::ReservedName { name: "pi".into() });
    let e = error("\"theta\"]", "\"2theta\"]");
    assert_eq!(
        e.kind,
        ErrorKind::InvalidName {
            name: "2theta".into()
        }
    );
}

#[test]
fn cycles_in_defs() {
    let e = error(
        "px = \"x + L*cos(theta)\", py = \"y + L*sin(theta)\"",
        "px = \"x + py\", py = \"y + px\"",
    );
    assert_eq!(
        e.kind,
        ErrorKind::Cycle {
            cycle: vec!["px".into(), "py".into(), "px".into()]
        }
    );
    let text = e.to_string();
    assert!(text.starts_with("m.toml:5:"), "{text}");
    assert!(
        text.ends_with("the defs form a cycle: px -> py -> px"),
        "{text}"
    );
    let e = error("px = \"x + L*cos(theta)\"", "px = \"px\"");
    assert_eq!(
        e.kind,
        ErrorKind::Cycle {
            cycle: vec!["px".into(), "px".into()]
        }
    );
    assert_eq!(at(&e), (5, 10));
}

#[test]
fn defs_may_come_in_any_order() -> Result<(), ModelError> {
    let text = GOOD.replace(
        "defs = { px = \"x + L*cos(theta)\", py = \"y + L*sin(theta)\" }",
        "defs = { px = \"a + L*c\", c = \"cos(theta)\", a = \"x\", py = \"y + L*sin(theta)\" }",
    );
    ExprModel::parse(&text, "m.toml").map(|_| ())
}

#[test]
fn parameter_overrides() {
    let unknown = ExprModel::parse_with(GOOD, "m.toml", &[("K".into(), 1.0)]);
    assert!(
        matches!(&unknown, Err(ModelError { kind: ErrorKind::UnknownParam { name, known }, .. }) if name == "K" && known == "L"),
        "{unknown:?}"
    );
    let nan = ExprModel::parse_with(GOOD, "m.toml", &[("L".into(), f64::NAN)]);
    assert!(matches!(
        nan,
        Err(ModelError {
            kind: ErrorKind::InvalidNumber { .. },
            ..
        })
    ));
}

#[test]
fn bad_numbers() {
    let e = error("[-3.0, 3.0]", "[3.0, -3.0]");
    assert!(matches!(e.kind, ErrorKind::InvalidNumber { .. }), "{e}");
    assert_eq!(at(&e), (9, 20));
    let e = error("L = 0.5", "L = inf");
    assert!(matches!(e.kind, ErrorKind::InvalidNumber { .. }), "{e}");
    let e = error("L = 0.5", "L = \"half\"");
    assert!(matches!(e.kind, ErrorKind::WrongType { .. }), "{e}");
}

#[test]
fn unreadable_files() {
    let e = ExprModel::load(std::path::Path::new("/nonexistent/model.toml"), &[]);
    assert!(matches!(
        e,
        Err(ModelError {
            kind: ErrorKind::Read { .. },
            location: None,
            ..
        })
    ));
}

/// A denominator that is zero by its construction is a model error at the denominator; one
/// that vanishes only at some points, or only by an identity, is left to evaluation.
#[test]
fn denominators_zero_by_construction() {
    for (to, column) in [
        // The same subexpression subtracted from itself.
        ("f = [\"1/(y - y)\"", 9),
        ("f = [\"1/(cos(theta) - cos(theta))\"", 9),
        // A literal 0, and a parameter expression equal to 0 (L = 0.5).
        ("f = [\"theta/0\"", 13),
        ("f = [\"x/(L - 0.5)\"", 9),
        // A product with such a factor, in a chain of quotients.
        ("f = [\"x/2/((y - y)*theta)\"", 11),
    ] {
        let e = error("f = [\"0\"", to);
        assert_eq!(e.kind, ErrorKind::ZeroDenominator, "{to}: {e}");
        assert_eq!(at(&e), (6, column), "{to}: {e}");
    }
    // Through a def.
    let e = error("py = \"y + L*sin(theta)\"", "py = \"x / (theta - theta)\"");
    assert_eq!(e.kind, ErrorKind::ZeroDenominator, "{e}");
    assert_eq!(at(&e), (5, 45));
    for accepted in [
        "f = [\"1/theta\"",
        "f = [\"1/(sin(theta)^2 + cos(theta)^2 - 1)\"",
    ] {
        let text = GOOD.replacen("f = [\"0\"", accepted, 1);
        assert!(ExprModel::parse(&text, "m.toml").is_ok(), "{accepted}");
    }
}
