//! One part of a structural report: decided, not applicable, or failed — so that an analysis
//! that fails does not take the others with it.

use serde::ser::{Serialize, SerializeMap, Serializer};

use crate::{AnalysisError, Result};

/// The outcome of one analysis inside a [`crate::StructuralReport`], like a `Result` with a
/// third case for an analysis that does not apply.
///
/// It serializes as the report itself when decided, as `{"not_applicable": "<reason>"}` when
/// not applicable and as `{"error": "<message>"}` when it failed.
#[derive(Debug, Clone, PartialEq)]
pub enum Part<T> {
    /// The analysis ran and decided.
    Decided(T),
    /// The analysis was not run: what it needs is not there (an output without relative
    /// degree has no decoupling matrix; a statically decouplable system needs no dynamic
    /// extension).
    NotApplicable {
        /// The part, e.g. `"dynamic extension"`.
        part: &'static str,
        /// Why it does not apply.
        reason: String,
    },
    /// The analysis failed, or an analysis it needs failed: the error.
    Failed(AnalysisError),
}

impl<T> Part<T> {
    /// The part from the result of its analysis.
    pub fn from_result(result: Result<T>) -> Self {
        match result {
            Ok(value) => Part::Decided(value),
            Err(e) => Part::Failed(e),
        }
    }

    /// A part that does not apply, with the reason.
    pub fn not_applicable(part: &'static str, reason: impl Into<String>) -> Self {
        Part::NotApplicable {
            part,
            reason: reason.into(),
        }
    }

    /// The decided value, if any.
    pub fn decided(&self) -> Option<&T> {
        match self {
            Part::Decided(value) => Some(value),
            _ => None,
        }
    }

    /// The error of a failed part, if it failed.
    pub fn failure(&self) -> Option<&AnalysisError> {
        match self {
            Part::Failed(e) => Some(e),
            _ => None,
        }
    }

    /// The decided value, or the error: the part's own when it failed,
    /// [`AnalysisError::NotApplicable`] when it does not apply.
    pub fn result(&self) -> Result<&T> {
        match self {
            Part::Decided(value) => Ok(value),
            Part::NotApplicable { part, reason } => Err(AnalysisError::NotApplicable {
                part,
                reason: reason.clone(),
            }),
            Part::Failed(e) => Err(e.clone()),
        }
    }

    /// The same part with `f` applied to a decided value.
    pub fn map<'a, U>(&'a self, f: impl FnOnce(&'a T) -> U) -> Part<U> {
        match self {
            Part::Decided(value) => Part::Decided(f(value)),
            Part::NotApplicable { part, reason } => Part::NotApplicable {
                part,
                reason: reason.clone(),
            },
            Part::Failed(e) => Part::Failed(e.clone()),
        }
    }
}

impl<T: Serialize> Serialize for Part<T> {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            Part::Decided(value) => value.serialize(serializer),
            Part::NotApplicable { reason, .. } => {
                let mut map = serializer.serialize_map(Some(1))?;
                map.serialize_entry("not_applicable", reason)?;
                map.end()
            }
            Part::Failed(e) => {
                let mut map = serializer.serialize_map(Some(1))?;
                map.serialize_entry("error", &e.to_string())?;
                map.end()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Part;
    use crate::AnalysisError;

    #[test]
    fn parts_serialize_as_value_reason_or_error() {
        let decided: Part<usize> = Part::Decided(3);
        let skipped: Part<usize> = Part::not_applicable("dynamic extension", "decoupled");
        let failed: Part<usize> = Part::Failed(AnalysisError::NotSquare {
            outputs: 1,
            inputs: 2,
        });
        let json = |p: &Part<usize>| serde_json::to_value(p).unwrap_or_default();
        assert_eq!(json(&decided), serde_json::json!(3));
        assert_eq!(
            json(&skipped),
            serde_json::json!({"not_applicable": "decoupled"})
        );
        assert_eq!(
            json(&failed),
            serde_json::json!({"error": "the system is not square: 1 outputs, 2 inputs"})
        );
        assert_eq!(decided.result(), Ok(&3));
        assert!(matches!(
            skipped.result(),
            Err(AnalysisError::NotApplicable {
                part: "dynamic extension",
                ..
            })
        ));
        assert_eq!(failed.map(|v| v + 1).failure(), failed.failure());
    }
}
