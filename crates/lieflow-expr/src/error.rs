//! The model-file error: what went wrong, in which file, at which line and column.

use std::fmt;

/// A 1-based line and column (the column counts characters, not bytes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Location {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1, in characters.
    pub column: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

/// Everything that can be wrong with a model file, and what was expected instead.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ErrorKind {
    /// The file could not be read.
    #[error("cannot read the file: {message}")]
    Read {
        /// The operating system's message.
        message: String,
    },
    /// The file is not valid TOML.
    #[error("invalid TOML: {message}")]
    Toml {
        /// The TOML parser's message.
        message: String,
    },
    /// A required key is absent.
    #[error("missing key `{key}`: a model file needs `name`, `states`, `inputs`, `f` and `g`")]
    MissingKey {
        /// The key.
        key: &'static str,
    },
    /// A key the format does not know (a typo?).
    #[error("unknown key `{key}`: expected one of {expected}")]
    UnknownKey {
        /// The key as written.
        key: String,
        /// The keys allowed there.
        expected: &'static str,
    },
    /// A value of the wrong TOML type.
    #[error("{what} must be {expected}, found {found}")]
    WrongType {
        /// What the value is (e.g. "`states`", "entry 2 of `f`").
        what: String,
        /// The type expected.
        expected: &'static str,
        /// The TOML type found.
        found: &'static str,
    },
    /// A list with the wrong number of entries.
    #[error("wrong number of entries in {what}: expected {expected}, found {found}")]
    WrongCount {
        /// Which list.
        what: String,
        /// How many it must have.
        expected: usize,
        /// How many it has.
        found: usize,
    },
    /// An expression that does not parse.
    #[error("syntax error: expected {expected}, found {found}")]
    Syntax {
        /// What the parser expected.
        expected: String,
        /// What it found.
        found: String,
    },
    /// A name that is not a state, a parameter, a def or a constant.
    #[error("unknown name `{name}`: expected a state, a parameter, a def, `pi` or `e`")]
    UnknownName {
        /// The name.
        name: String,
    },
    /// A call of a function the language does not have.
    #[error("unknown function `{name}`: expected one of {}", crate::function::Function::NAMES.join(", "))]
    UnknownFunction {
        /// The name.
        name: String,
    },
    /// A function used as a value, without its argument list.
    #[error("function `{name}` used without arguments: expected `{name}(…)`")]
    MissingArguments {
        /// The function.
        name: String,
    },
    /// A function called with the wrong number of arguments.
    #[error("function `{function}` takes {expected} argument(s), found {found}")]
    WrongArity {
        /// The function.
        function: String,
        /// Its arity.
        expected: usize,
        /// The number given.
        found: usize,
    },
    /// `states = []`: a model has at least one state.
    #[error("`states` is empty: a model needs at least one state")]
    NoStates,
    /// A denominator that is zero by its construction (a literal 0, the same subexpression
    /// subtracted from itself): the expression is not defined anywhere.
    #[error(
        "this denominator is identically zero (zero by its construction), so the expression is defined nowhere"
    )]
    ZeroDenominator,
    /// A name given twice (among states, inputs, params, defs and outputs of its kind).
    #[error("`{name}` is defined twice: first at {first}")]
    DuplicateName {
        /// The name.
        name: String,
        /// Where it was first defined.
        first: Location,
    },
    /// A state, parameter or def named like a function or a constant.
    #[error("`{name}` is reserved (a function or a constant): choose another name")]
    ReservedName {
        /// The name.
        name: String,
    },
    /// A state, input, output, parameter or def whose name is not an identifier.
    #[error("invalid name {name:?}: expected letters, digits and `_`, not starting with a digit")]
    InvalidName {
        /// The name.
        name: String,
    },
    /// Defs that refer to each other in a cycle.
    #[error("the defs form a cycle: {}", cycle.join(" -> "))]
    Cycle {
        /// The defs on the cycle, the first repeated at the end.
        cycle: Vec<String>,
    },
    /// A parameter override for a parameter the file does not have.
    #[error("unknown parameter `{name}`: the model's parameters are {known}")]
    UnknownParam {
        /// The name.
        name: String,
        /// The parameters the model has, comma-separated (or "none").
        known: String,
    },
    /// A number that is not acceptable where it stands.
    #[error("invalid {what}: {value} ({expected})")]
    InvalidNumber {
        /// What the number is.
        what: String,
        /// Its value.
        value: f64,
        /// What is required.
        expected: &'static str,
    },
}

/// An error in a model file: the file, the position (when there is one) and the kind.
///
/// Displayed as `file:line:column: message`, the form editors and terminals link to.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelError {
    /// The file's name as given (or `<string>` for text parsed from memory).
    pub file: String,
    /// Where in the file, if the error has a position.
    pub location: Option<Location>,
    /// What is wrong.
    pub kind: ErrorKind,
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.location {
            Some(at) => write!(f, "{}:{}: {}", self.file, at, self.kind),
            None => write!(f, "{}: {}", self.file, self.kind),
        }
    }
}

impl std::error::Error for ModelError {}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, ModelError>;
