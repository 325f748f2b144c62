//! Lie words: iterated brackets of the fields of a family, built and evaluated at run time.

use std::fmt;

use crate::{FieldFamily, LieError, RecordedFamily, Result};

/// An iterated Lie bracket of the members of a [`FieldFamily`], e.g. `[X₀, [X₀, X₁]]`.
///
/// A word is a vector field; its value at a point is computed exactly at any depth, on the
/// graph of the family recorded there ([`RecordedFamily`]), each bracket a forward-mode graph
/// transform whose sub-words are shared.
#[derive(Debug, Clone, PartialEq, Eq, Hash, serde::Serialize)]
pub enum LieWord {
    /// The family's field with this index.
    Generator(usize),
    /// The bracket [a, b] = (∂b/∂x) a − (∂a/∂x) b.
    Bracket(Box<LieWord>, Box<LieWord>),
}

impl LieWord {
    /// The word `[a, b]`.
    pub fn bracket(a: LieWord, b: LieWord) -> Self {
        Self::Bracket(Box::new(a), Box::new(b))
    }

    /// ad_{X_i}^k X_j = [X_i, [X_i, … [X_i, X_j]]] (k brackets).
    pub fn ad(i: usize, k: usize, j: usize) -> Self {
        (0..k).fold(Self::Generator(j), |w, _| {
            Self::bracket(Self::Generator(i), w)
        })
    }

    /// The number of nested brackets (0 for a generator).
    pub fn depth(&self) -> usize {
        match self {
            Self::Generator(_) => 0,
            Self::Bracket(a, b) => 1 + a.depth().max(b.depth()),
        }
    }

    /// The largest generator index in the word.
    pub fn max_generator(&self) -> usize {
        match self {
            Self::Generator(i) => *i,
            Self::Bracket(a, b) => a.max_generator().max(b.max_generator()),
        }
    }

    /// The word written with the family's names, e.g. `[f,[f,g_u1]]`.
    pub fn display<'a, F: FieldFamily>(&'a self, family: &'a F) -> impl fmt::Display + 'a {
        Named { word: self, family }
    }

    /// The value of the word at `x`, with dimension and finiteness checks, on the family
    /// recorded at `x`.
    pub fn eval_at<F: FieldFamily>(&self, family: &F, x: &[f64]) -> Result<Vec<f64>> {
        self.check(family)?;
        self.eval_recorded(&RecordedFamily::record(family, x)?, x)
    }

    /// The value of the word at `x` on a family recorded there.
    pub(crate) fn eval_recorded(&self, family: &RecordedFamily, x: &[f64]) -> Result<Vec<f64>> {
        self.check(family)?;
        family.word_at(self, x)
    }

    /// The value of the word at `x` and the size of the terms behind each component: for a
    /// bracket [a, b], |Db·a|ᵢ + |Da·b|ᵢ plus the floor |bᵢ| Σₖ |aₖ|/ℓₖ + |aᵢ| Σₖ |bₖ|/ℓₖ
    /// with ℓ = `scales` (see [`crate::bracket_with_terms`]); for a generator, |Xᵢ(x)|. Feed
    /// both to [`crate::numerical_rank_with_terms`].
    pub fn eval_with_terms<F: FieldFamily>(
        &self,
        family: &F,
        x: &[f64],
        scales: &[f64],
    ) -> Result<(Vec<f64>, Vec<f64>)> {
        self.check(family)?;
        self.eval_with_terms_recorded(&RecordedFamily::record(family, x)?, x, scales)
    }

    /// [`LieWord::eval_with_terms`] on a family recorded at `x`.
    pub(crate) fn eval_with_terms_recorded(
        &self,
        family: &RecordedFamily,
        x: &[f64],
        scales: &[f64],
    ) -> Result<(Vec<f64>, Vec<f64>)> {
        self.check(family)?;
        family.word_with_terms_at(self, x, scales)
    }

    /// Checks that every generator exists in `family`.
    pub fn check<F: FieldFamily>(&self, family: &F) -> Result<()> {
        let index = self.max_generator();
        if index >= family.len() {
            return Err(LieError::IndexOutOfRange {
                what: "generator",
                index,
                count: family.len(),
            });
        }
        Ok(())
    }
}

struct Named<'a, F> {
    word: &'a LieWord,
    family: &'a F,
}

impl<F: FieldFamily> fmt::Display for Named<'_, F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.word {
            LieWord::Generator(i) => write!(f, "{}", self.family.name(*i)),
            LieWord::Bracket(a, b) => {
                write!(f, "[{},{}]", a.display(self.family), b.display(self.family))
            }
        }
    }
}
