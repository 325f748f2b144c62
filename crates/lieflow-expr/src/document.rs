//! The TOML document of a model file, read into names, numbers and expression strings, each
//! with its span in the file.

use std::ops::Range;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::error::{ErrorKind, ModelError, Result};
use crate::source::Source;

/// A name with where it is written.
#[derive(Debug, Clone)]
pub struct Named {
    /// The name.
    pub name: String,
    /// Its span in the file.
    pub span: Range<usize>,
}

/// An expression as written in the file: a TOML string, or a TOML number taken as a constant.
#[derive(Debug, Clone)]
pub struct ExprText {
    /// The expression's text.
    pub text: String,
    /// The span of the TOML value (quotes included).
    pub span: Range<usize>,
}

/// A list of expressions with the span of its TOML array.
#[derive(Debug, Clone, Default)]
pub struct ExprList {
    /// The entries.
    pub items: Vec<ExprText>,
    /// The span of the array.
    pub span: Range<usize>,
}

/// The columns of `g`, with the span of the whole array.
#[derive(Debug, Clone, Default)]
pub struct Columns {
    /// One list per input.
    pub columns: Vec<ExprList>,
    /// The span of the array of columns.
    pub span: Range<usize>,
}

/// A sampling interval of one state.
#[derive(Debug, Clone)]
pub struct Interval {
    /// The state.
    pub state: Named,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

/// A model file's content, before names are resolved.
#[derive(Debug, Clone)]
pub struct Document {
    /// `name`.
    pub name: String,
    /// `states`.
    pub states: Vec<Named>,
    /// `inputs`.
    pub inputs: Vec<Named>,
    /// `outputs` (names of the entries of `h`), if given.
    pub outputs: Option<(Vec<Named>, Range<usize>)>,
    /// `params`, in the file's order.
    pub params: Vec<(Named, f64)>,
    /// `defs`, in the file's order.
    pub defs: Vec<(Named, ExprText)>,
    /// `f`.
    pub f: ExprList,
    /// `g`: one array per input.
    pub g: Columns,
    /// `h` (empty if absent).
    pub h: ExprList,
    /// `domain`.
    pub domain: Vec<Interval>,
}

/// The top-level keys of the format.
pub const KEYS: &str = "name, description, states, inputs, outputs, params, defs, f, g, h, domain";

fn type_name(v: &DeValue<'_>) -> &'static str {
    match v {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a date-time",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}

impl Document {
    /// Reads the TOML text of a model file.
    pub fn parse(source: &Source<'_>) -> Result<Self> {
        let table = DeTable::parse(source.text).map_err(|e| {
            let kind = ErrorKind::Toml {
                message: e.message().trim().to_string(),
            };
            match e.span() {
                Some(span) => source.error_at(span.start, kind),
                None => source.error(kind),
            }
        })?;
        let table = table.into_inner();
        let reader = Reader { source };
        let mut entries: Vec<(&Spanned<std::borrow::Cow<'_, str>>, &Spanned<DeValue<'_>>)> =
            table.iter().collect();
        entries.sort_by_key(|(k, _)| k.span().start);
        for (key, _) in &entries {
            if !KEYS.split(", ").any(|k| k == key.get_ref().as_ref()) {
                return Err(source.error_at(
                    key.span().start,
                    ErrorKind::UnknownKey {
                        key: key.get_ref().to_string(),
                        expected: KEYS,
                    },
                ));
            }
        }
        let get = |key: &str| {
            entries
                .iter()
                .find(|(k, _)| k.get_ref().as_ref() == key)
                .map(|(_, v)| *v)
        };
        let required =
            |key: &'static str| get(key).ok_or_else(|| source.error(ErrorKind::MissingKey { key }));
        let name = reader.string(required("name")?, "`name`")?.name;
        if let Some(d) = get("description") {
            reader.string(d, "`description`")?;
        }
        let states_value = required("states")?;
        let states = reader.names(states_value, "`states`")?;
        if states.is_empty() {
            return Err(source.error_at(states_value.span().start, ErrorKind::NoStates));
        }
        let inputs = reader.names(required("inputs")?, "`inputs`")?;
        let outputs = match get("outputs") {
            Some(v) => Some((reader.names(v, "`outputs`")?, v.span())),
            None => None,
        };
        let params = match get("params") {
            Some(v) => reader
                .table(v, "`params`")?
                .into_iter()
                .map(|(k, v)| Ok((k, reader.number(v, "a parameter")?)))
                .collect::<Result<Vec<_>>>()?,
            None => Vec::new(),
        };
        let defs = match get("defs") {
            Some(v) => reader
                .table(v, "`defs`")?
                .into_iter()
                .map(|(k, v)| Ok((k, reader.expression(v, "a def")?)))
                .collect::<Result<Vec<_>>>()?,
            None => Vec::new(),
        };
        let f_value = required("f")?;
        let f = ExprList {
            items: reader.expressions(f_value, "`f`")?,
            span: f_value.span(),
        };
        let g_value = required("g")?;
        let columns = reader
            .array(g_value, "`g` (one array per input)")?
            .iter()
            .enumerate()
            .map(|(j, column)| {
                let what = format!("column {} of `g`", j + 1);
                Ok(ExprList {
                    items: reader.expressions(column, &what)?,
                    span: column.span(),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let g = Columns {
            columns,
            span: g_value.span(),
        };
        let h = match get("h") {
            Some(v) => ExprList {
                items: reader.expressions(v, "`h`")?,
                span: v.span(),
            },
            None => ExprList::default(),
        };
        let domain = match get("domain") {
            Some(v) => reader
                .table(v, "`domain`")?
                .into_iter()
                .map(|(state, bounds)| reader.interval(state, bounds))
                .collect::<Result<Vec<_>>>()?,
            None => Vec::new(),
        };
        Ok(Self {
            name,
            states,
            inputs,
            outputs,
            params,
            defs,
            f,
            g,
            h,
            domain,
        })
    }
}

/// Typed reads of TOML values, with errors at their spans.
struct Reader<'s, 'a> {
    source: &'s Source<'a>,
}

impl Reader<'_, '_> {
    fn wrong_type(
        &self,
        v: &Spanned<DeValue<'_>>,
        what: &str,
        expected: &'static str,
    ) -> ModelError {
        self.source.error_at(
            v.span().start,
            ErrorKind::WrongType {
                what: what.to_string(),
                expected,
                found: type_name(v.get_ref()),
            },
        )
    }

    fn string(&self, v: &Spanned<DeValue<'_>>, what: &str) -> Result<Named> {
        match v.get_ref() {
            DeValue::String(s) => Ok(Named {
                name: s.to_string(),
                span: v.span(),
            }),
            _ => Err(self.wrong_type(v, what, "a string")),
        }
    }

    fn array<'v, 'i>(
        &self,
        v: &'v Spanned<DeValue<'i>>,
        what: &str,
    ) -> Result<&'v [Spanned<DeValue<'i>>]> {
        match v.get_ref() {
            DeValue::Array(a) => Ok(a),
            _ => Err(self.wrong_type(v, what, "an array")),
        }
    }

    fn names(&self, v: &Spanned<DeValue<'_>>, what: &str) -> Result<Vec<Named>> {
        self.array(v, what)?
            .iter()
            .map(|item| self.string(item, &format!("an entry of {what}")))
            .collect()
    }

    /// The entries of a table in the order of the file.
    fn table<'v, 'i>(
        &self,
        v: &'v Spanned<DeValue<'i>>,
        what: &str,
    ) -> Result<Vec<(Named, &'v Spanned<DeValue<'i>>)>> {
        match v.get_ref() {
            DeValue::Table(t) => {
                let mut entries: Vec<_> = t
                    .iter()
                    .map(|(k, v)| {
                        (
                            Named {
                                name: k.get_ref().to_string(),
                                span: k.span(),
                            },
                            v,
                        )
                    })
                    .collect();
                entries.sort_by_key(|(k, _)| k.span.start);
                Ok(entries)
            }
            _ => Err(self.wrong_type(v, what, "a table")),
        }
    }

    fn number(&self, v: &Spanned<DeValue<'_>>, what: &str) -> Result<f64> {
        let parsed = match v.get_ref() {
            DeValue::Integer(i) => i64::from_str_radix(i.as_str(), i.radix())
                .ok()
                .map(|i| i as f64),
            DeValue::Float(x) => x.as_str().parse::<f64>().ok(),
            _ => return Err(self.wrong_type(v, what, "a number")),
        };
        match parsed {
            Some(x) if x.is_finite() => Ok(x),
            _ => Err(self.source.error_at(
                v.span().start,
                ErrorKind::InvalidNumber {
                    what: what.to_string(),
                    value: parsed.unwrap_or(f64::NAN),
                    expected: "a finite number",
                },
            )),
        }
    }

    fn expression(&self, v: &Spanned<DeValue<'_>>, what: &str) -> Result<ExprText> {
        let text = match v.get_ref() {
            DeValue::String(s) => s.to_string(),
            DeValue::Integer(_) | DeValue::Float(_) => {
                let x = self.number(v, what)?;
                // `{:?}` prints the shortest text that reads back as the same number.
                format!("{x:?}")
            }
            _ => return Err(self.wrong_type(v, what, "an expression (a string or a number)")),
        };
        Ok(ExprText {
            text,
            span: v.span(),
        })
    }

    fn expressions(&self, v: &Spanned<DeValue<'_>>, what: &str) -> Result<Vec<ExprText>> {
        self.array(v, what)?
            .iter()
            .enumerate()
            .map(|(k, item)| self.expression(item, &format!("entry {} of {what}", k + 1)))
            .collect()
    }

    fn interval(&self, state: Named, v: &Spanned<DeValue<'_>>) -> Result<Interval> {
        let what = format!("the domain of `{}`", state.name);
        let bounds = self.array(v, &what)?;
        if bounds.len() != 2 {
            return Err(self.source.error_at(
                v.span().start,
                ErrorKind::WrongCount {
                    what: format!("{what} ([lo, hi])"),
                    expected: 2,
                    found: bounds.len(),
                },
            ));
        }
        let lo = self.number(&bounds[0], &format!("lower bound of {what}"))?;
        let hi = self.number(&bounds[1], &format!("upper bound of {what}"))?;
        if lo > hi {
            return Err(self.source.error_at(
                v.span().start,
                ErrorKind::InvalidNumber {
                    what: format!("upper bound of {what}"),
                    value: hi,
                    expected: "at least the lower bound",
                },
            ));
        }
        Ok(Interval { state, lo, hi })
    }
}
