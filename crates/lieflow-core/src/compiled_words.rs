//! [`CompiledWords`]: Lie words of a family of vector fields, prepared once and then evaluated
//! at any number of points, from any number of threads.

use crate::batch::{check_output, eval_prepared};
use crate::compiled::Program;
use crate::map::check_point;
use crate::{FieldFamily, LieWord, RecordedFamily, Result};

/// The values of some [`LieWord`]s of a [`FieldFamily`] — the columns of a distribution
/// whose rank an involutivity or accessibility test needs, say D = span{g₁, g₂, ad_f g₁,
/// ad_f g₂} and the brackets of its columns — prepared once, then evaluated at many points
/// with [`CompiledWords::eval`]. Per point, word w's value occupies the values
/// `w·n..(w+1)·n`: for a bracket \[a, b\](x) = Db(x)·a(x) − Da(x)·b(x), as
/// [`LieWord::eval_at`] computes it. The family is kept by value ([`SystemFields`] is a
/// reference; a reference to any other family is a family too). It is `Sync` when the family
/// is: threads can share one and evaluate disjoint chunks of a batch.
///
/// The family is recorded once at the point given ([`RecordedFamily`]), all the words are
/// built on its graph as bracket nodes (a sub-word that several words contain once), and that
/// graph is compiled to one straight-line `f64` program, as [`crate::GraphBatch`] compiles a
/// table (constants folded, repeated operations merged, vector instructions over 64 or 128
/// points).
///
/// **Values and errors.** Every value is the graph's operation by operation, so it equals
/// (`==`) [`LieWord::eval_at`]'s at that point up to the sign of a zero where the words
/// share no sub-word, and agrees with it to round-off where they do (shared sub-words are
/// built once, and the graph's builder folds and merges across words). A point where a result
/// is not finite is recomputed word by word by [`LieWord::eval_at`], whose error is the error
/// of the batch. A family that branches or looks at its values (comparisons, `abs`, `re()`)
/// while it is recorded is not compiled ([`CompiledWords::is_compiled`] is `false`), and its
/// points go one by one.
///
/// [`SystemFields`]: crate::SystemFields
///
/// ```
/// # use lieflow_core::{ControlAffine, Domain, Scalar, Signature};
/// # struct Unicycle(Signature);
/// # impl ControlAffine for Unicycle {
/// #     fn signature(&self) -> &Signature { &self.0 }
/// #     fn drift<S: Scalar>(&self, _x: &[S], f: &mut [S]) { f.fill(S::zero()) }
/// #     fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
/// #         let (s, c) = x[2].sin_cos();
/// #         g.copy_from_slice(&[c, s, S::zero(), S::zero(), S::zero(), S::one()]);
/// #     }
/// #     fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) { y.copy_from_slice(&x[..2]) }
/// # }
/// # fn main() -> lieflow_core::Result<()> {
/// # let unicycle = Unicycle(Signature::new("unicycle", &["x", "y", "theta"], &["v", "omega"],
/// #                                        &["x", "y"], Domain::cube(3, 3.0)?)?);
/// use lieflow_core::{CompiledWords, LieWord, SystemFields};
///
/// // g₁ = (cos θ, sin θ, 0), g₂ = (0, 0, 1) and [g₁, g₂] = (sin θ, −cos θ, 0).
/// let words = [
///     LieWord::Generator(1),
///     LieWord::Generator(2),
///     LieWord::bracket(LieWord::Generator(1), LieWord::Generator(2)),
/// ];
/// let columns = CompiledWords::new(SystemFields(&unicycle), &words, &[0.0; 3])?;
/// assert!(columns.is_compiled());
/// let values = columns.eval(&[0.0, 0.0, 0.5, 1.0, 2.0, -0.25])?;
/// assert_eq!(values.len(), 2 * 3 * 3);
/// assert_eq!(values[6..9], [0.5f64.sin(), -0.5f64.cos(), 0.0]);
/// assert_eq!(values[9..12], [(-0.25f64).cos(), (-0.25f64).sin(), 0.0]);
/// # Ok(())
/// # }
/// ```
#[derive(Debug)]
pub struct CompiledWords<F> {
    family: F,
    words: Vec<LieWord>,
    program: Option<Program>,
}

impl<F: FieldFamily> CompiledWords<F> {
    /// The values of `words` (each checked as [`LieWord::check`] does), compiled at `at`.
    pub fn new(family: F, words: &[LieWord], at: &[f64]) -> Result<Self> {
        for word in words {
            word.check(&family)?;
        }
        let n = family.dim();
        check_point(at, n)?;
        let recorded = RecordedFamily::record(&family, at)?;
        let program = match recorded.holds_everywhere() {
            true => Program::compile_graph(&recorded.words_program(words)?, &[], words.len() * n)
                .filter(|p| p.results() == words.len() * n),
            false => None,
        };
        Ok(Self {
            family,
            words: words.to_vec(),
            program,
        })
    }

    /// The family.
    pub fn family(&self) -> &F {
        &self.family
    }

    /// The words, in the order of their values.
    pub fn words(&self) -> &[LieWord] {
        &self.words
    }

    /// Values per point: n per word.
    pub fn width(&self) -> usize {
        self.words.len() * self.family.dim()
    }

    /// Whether the computation was compiled (otherwise [`CompiledWords::eval`] goes point by
    /// point).
    pub fn is_compiled(&self) -> bool {
        self.program.is_some()
    }

    /// The instructions of the compiled program (`None` if it is not compiled).
    pub fn instructions(&self) -> Option<usize> {
        self.program.as_ref().map(Program::instructions)
    }

    /// The words' values at every point of `points` (N states one after the other, length
    /// N·n): [`CompiledWords::width`] values per point, point by point.
    pub fn eval(&self, points: &[f64]) -> Result<Vec<f64>> {
        let n = self.family.dim();
        let mut out = vec![0.0; points.len() / n.max(1) * self.width()];
        self.eval_into(points, &mut out)?;
        Ok(out)
    }

    /// [`CompiledWords::eval`] into `out`, of length N·[`width`](CompiledWords::width), so
    /// that repeated batches need not allocate.
    pub fn eval_into(&self, points: &[f64], out: &mut [f64]) -> Result<()> {
        let (n, width) = (self.family.dim(), self.width());
        check_output(points, n, width, out)?;
        let single = |x: &[f64], o: &mut [f64]| self.single(x, o);
        eval_prepared(self.program.as_ref(), n, width, points, out, single)
    }

    /// The words' values at one point by [`LieWord::eval_at`], one after the other; the point
    /// is checked also when there are no words.
    fn single(&self, x: &[f64], out: &mut [f64]) -> Result<()> {
        let n = self.family.dim();
        check_point(x, n)?;
        for (w, word) in self.words.iter().enumerate() {
            out[w * n..(w + 1) * n].copy_from_slice(&word.eval_at(&self.family, x)?);
        }
        Ok(())
    }
}
