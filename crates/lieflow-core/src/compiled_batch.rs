//! [`CompiledBatch`]: one of a system's derivative tables, prepared once and then evaluated at
//! any number of points, from any number of threads.

use num_dual::Dual;
use num_traits::Zero;

use crate::calls::Calls;
use crate::compiled::{self, Checked, Program};
use crate::derivatives::{ad_sequence, lie_derivatives, mixed_lie_derivatives};
use crate::levels;
use crate::map::check_point;
use crate::nested::{MaxNesting, Nesting};
use crate::trace::Trace;
use crate::{
    ControlAffine, Drift, InputField, LieError, Output, Path, Result, SmoothMap, sweep, taylor,
};
use std::ops::RangeInclusive;

/// The fewest points for which the batch functions ([`crate::lie_derivatives_batch`], …)
/// compile their computation: recording and compiling cost some 40–150 evaluations at one
/// point (the robot's L_g L_f h, ad_f^0..4 g and L_f^0..8 h), so a smaller batch goes point by
/// point.
pub(crate) const MIN_COMPILED_POINTS: usize = 256;

/// Which table a [`CompiledBatch`] computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Table {
    /// L_f^k hᵢ, k = 0..=order: [`lie_derivatives`].
    Lie,
    /// L_gⱼ L_f^k hᵢ: [`mixed_lie_derivatives`].
    Mixed,
    /// ad_f^k gⱼ: [`ad_sequence`].
    Ad,
}

/// A derivative table of a system — [`lie_derivatives`], [`mixed_lie_derivatives`] or
/// [`ad_sequence`] for a range of orders k = lo..=hi, on one [`Path`] — prepared once, then
/// evaluated at many points with [`CompiledBatch::eval`]. It is `Sync` when the system is:
/// threads can share one and evaluate disjoint chunks of a batch.
///
/// On the nested path the nested-dual computation is recorded once, on tracing scalars at the
/// point given, and compiled to a straight-line `f64` program:
/// - constants are folded, with the exact zeros that the dual parts of constants are full of
///   (0·a → 0 for a finite a, which the program checks; 1·a → a; a ± 0 → a);
/// - repeated operations are merged (value numbering), since the dual levels evaluate the model
///   again and again on the same values;
/// - what no result needs is dropped (the orders below the range among them, where the
///   computation of the higher orders does not pass through them).
///
/// L_f^k h, L_g L_f^k h and ad_f^k g are recorded level by level: the computation of each
/// order is recorded once as the calls it makes of its scalar (each distinct call once, exact
/// zeros folded), and the next order evaluates those calls on duals at x + ε f(x), so that only
/// the last level is traced for the compiler instead of the 2ᵏ dual parts of k nested levels. The
/// calls a dual number makes of its parts do not depend on their type, so every level is the
/// nested duals' computation. A model that reads a value is recorded on the nested duals.
///
/// The program runs on 64 points at a time (128 if it has 512 instructions or more), one operation
/// over all of them, in AVX2 where the processor has it (chosen at run time, same bits); the
/// points after the last group run as one group of 8 or 64 padded with copies of their last
/// point, and a last point alone on its own. Its working slots are kept per thread
/// between calls, so a prepared table evaluated at one point at a time (a controller's step, say)
/// costs one pass of the program and the result's allocation ([`CompiledBatch::eval_into`] avoids
/// even that), where the single-point [`lie_derivatives`] records the computation again at every
/// call. At one point the program pays its dispatch per instruction (a few ns), so it wins where
/// recording is the cost (L_f^0..8 h of the robot's kinematics: 0.7 against 20 µs) and loses on
/// long programs at low order (L_f h of its dynamics: 0.66 against 0.22 µs).
///
/// For the robot of the paper (kinematic model, look-ahead output), L_g L_f h compiles to 36
/// instructions, ad_f^0..4 g to 84, and L_f^0..8 h to 73, with the products and sums that one sum
/// alone reads fused into it (40, 84 and 91 without): the 2⁸ dual parts of L_f^0..8 h hold some
/// 50 000 operations, of which about a hundred are distinct and not folded. Level by level,
/// its preparation takes 0.1–0.2 ms instead of 0.7–2.2 ms.
///
/// **Values and errors.** Every value is computed by the `f64` operations of the single-point
/// function, in its order, so it equals (`==`) that function's value at that point; a zero
/// may differ in sign. A point where a folded operand is not finite, or whose point, f(x) or
/// results are not finite, is recomputed by the single-point function, and its error is the
/// error of the batch.
///
/// A model that looks at its values (comparisons, `abs`, `atan2`, `re()`) may compute
/// different operations at other points, so it is not compiled ([`CompiledBatch::is_compiled`]
/// is `false`), and its points go one by one.
///
/// **The Taylor path.** L_f^k h from order 1 on compiles the coefficient sweep itself (see
/// [`taylor::lie_derivatives`]): f and h are recorded once at the point given, and the sweep's
/// coefficient rules, run on tracing scalars, become the program, with the same operations
/// lane by lane as the single-point sweep, so its values equal (`==`) that function's. For
/// the robot's dynamics, L_f^1..8 h (look-ahead output) then runs at about 0.4–0.5 µs per
/// point against the sweep's 1.1 µs and the nested program's 3.8 µs. A model that looks at a
/// value goes through the sweep of [`taylor::lie_derivatives_batch`]; the other tables, and
/// L_f^0 h alone, go point by point.
///
/// ```
/// # use lieflow_core::{ControlAffine, Domain, Path, Scalar, Signature};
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
/// use lieflow_core::CompiledBatch;
///
/// // The decoupling matrix [L_gj h_i] of the unicycle, compiled at the origin.
/// let table = CompiledBatch::mixed_lie_derivatives(&unicycle, 0..=0, Path::Nested, &[0.0; 3])?;
/// assert!(table.is_compiled());
/// let points = [0.0, 0.0, 0.5, 1.0, 2.0, -0.25];
/// let a = table.eval(&points)?;
/// // Per point p × m = 2 × 2 values, row-major: (cos θ, 0; sin θ, 0).
/// assert_eq!(a[..4], [0.5f64.cos(), 0.0, 0.5f64.sin(), 0.0]);
/// assert_eq!(a[4..], [(-0.25f64).cos(), 0.0, (-0.25f64).sin(), 0.0]);
/// # Ok(())
/// # }
/// ```
#[derive(Debug)]
pub struct CompiledBatch<'a, Sys> {
    system: &'a Sys,
    table: Table,
    /// The lowest order of the table, lo.
    lowest: usize,
    /// The highest order of the table, hi.
    order: usize,
    path: Path,
    program: Option<Program>,
}

impl<'a, Sys: ControlAffine> CompiledBatch<'a, Sys> {
    /// L_f^k hᵢ for k = lo..=hi (`orders`; [`lie_derivatives`]), compiled at `at` on the
    /// nested path. Per point (hi−lo+1)·p values, row-major: value `(k−lo)·p + i` is
    /// L_f^k hᵢ.
    pub fn lie_derivatives(
        system: &'a Sys,
        orders: RangeInclusive<usize>,
        path: Path,
        at: &[f64],
    ) -> Result<Self> {
        Self::new(system, Table::Lie, orders, path, Some(at))
    }

    /// L_gⱼ L_f^k hᵢ for k = lo..=hi (`orders`; [`mixed_lie_derivatives`]), compiled at `at`
    /// on the nested path. Per point (hi−lo+1)·p·m values, table k row-major: value
    /// `(k−lo)·p·m + i·m + j` is L_gⱼ L_f^k hᵢ (at k = rᵢ − 1, row i of the decoupling
    /// matrix).
    pub fn mixed_lie_derivatives(
        system: &'a Sys,
        orders: RangeInclusive<usize>,
        path: Path,
        at: &[f64],
    ) -> Result<Self> {
        Self::new(system, Table::Mixed, orders, path, Some(at))
    }

    /// ad_f^k gⱼ for k = lo..=hi (`orders`; [`ad_sequence`]), compiled at `at` on the nested
    /// path. Per point (hi−lo+1)·n·m values, table k column-major: value
    /// `(k−lo)·n·m + j·n + i` is (ad_f^k gⱼ)ᵢ.
    pub fn ad_sequence(
        system: &'a Sys,
        orders: RangeInclusive<usize>,
        path: Path,
        at: &[f64],
    ) -> Result<Self> {
        Self::new(system, Table::Ad, orders, path, Some(at))
    }

    /// The table for the batch `points` of the batch functions: compiled at the first point
    /// when there are at least [`MIN_COMPILED_POINTS`].
    pub(crate) fn for_batch(
        system: &'a Sys,
        table: Table,
        order: usize,
        path: Path,
        points: &[f64],
    ) -> Result<Self> {
        let n = system.signature().n();
        let count = points.len() / n.max(1);
        let at = points.get(..n).filter(|_| count >= MIN_COMPILED_POINTS);
        Self::new(system, table, 0..=order, path, at)
    }

    fn new(
        system: &'a Sys,
        table: Table,
        orders: RangeInclusive<usize>,
        path: Path,
        at: Option<&[f64]>,
    ) -> Result<Self> {
        let (lowest, order) = orders.into_inner();
        path.check_order(order)?;
        if lowest > order {
            return Err(LieError::EmptyOrders {
                lowest,
                highest: order,
            });
        }
        let mut batch = Self {
            system,
            table,
            lowest,
            order,
            path,
            program: None,
        };
        if let Some(x) = at {
            check_point(x, system.signature().n())?;
            if path == Path::Nested {
                let lower = batch.lower_calls(x);
                batch.program = compiled::compile_at(x, |x, results, checked| {
                    batch.record(x, lower.as_deref(), results, checked);
                })
                .filter(|p| p.results() == batch.width());
            } else if table == Table::Lie
                && order >= taylor::SWEEP_MIN_ORDER
                && system.signature().n() > 0
            {
                let (f, h) = (Drift(system), Output(system));
                batch.program = sweep::compiled_lie_series(&f, &h, x, lowest, order)
                    .filter(|p| p.results() == batch.width());
            }
        }
        Ok(batch)
    }

    /// The system.
    pub fn system(&self) -> &'a Sys {
        self.system
    }

    /// The orders lo..=hi of the table.
    pub fn orders(&self) -> RangeInclusive<usize> {
        self.lowest..=self.order
    }

    /// Values per point: (hi−lo+1) times the values of one order.
    pub fn width(&self) -> usize {
        (self.order + 1 - self.lowest) * self.per_order()
    }

    /// Values per point of one order: p, p·m or n·m.
    fn per_order(&self) -> usize {
        let s = self.system.signature();
        match self.table {
            Table::Lie => s.p(),
            Table::Mixed => s.p() * s.m(),
            Table::Ad => s.n() * s.m(),
        }
    }

    /// The values of the orders below lo in a table of orders 0..=hi, which this table skips.
    fn skipped(&self) -> usize {
        self.lowest * self.per_order()
    }

    /// Whether the computation was compiled (otherwise [`CompiledBatch::eval`] goes point by
    /// point, or through the Taylor sweep).
    pub fn is_compiled(&self) -> bool {
        self.program.is_some()
    }

    /// The number of instructions of the compiled program (checks included), if compiled.
    pub fn instructions(&self) -> Option<usize> {
        self.program.as_ref().map(Program::instructions)
    }

    /// The compiled program as the source of a Rust function, for a build that wants the table
    /// without lieflow's interpreter (code generation, like CasADi's C or SymPy's codegen):
    ///
    /// ```text
    /// pub fn name(x: &[f64; n], out: &mut [f64; width]) -> bool
    /// ```
    ///
    /// It writes the table at the point `x` into `out`, in the layout of
    /// [`CompiledBatch::eval`], by the program's own operations in their order: every value
    /// equals (`==`) what [`CompiledBatch::eval`] gives, bit for bit, where it returns `true`.
    /// It returns `false` where the program cannot vouch for the point (an input, a checked
    /// value or a result is not finite); compute such a point with [`CompiledBatch::eval`],
    /// which falls back to the single-point function and reports its error.
    ///
    /// The source needs only `std`; it allows clippy's lints, since its literals and
    /// operations are the recording's, not a person's.
    ///
    /// # Errors
    /// [`LieError::NotCompiled`] for a table that is not compiled (one that reads its values;
    /// on the Taylor path, L_g L_f^k h, ad_f^k g and L_f^0 h alone);
    /// [`LieError::InvalidIdentifier`] unless `name` is a Rust identifier.
    pub fn rust_source(&self, name: &str) -> Result<String> {
        let program = self.program.as_ref().ok_or_else(|| LieError::NotCompiled {
            what: format!(
                "{} of {}",
                self.table_name(),
                self.system.signature().name()
            ),
        })?;
        check_identifier(name)?;
        let s = self.system.signature();
        let (lo, hi) = (self.lowest, self.order);
        let layout = match self.table {
            Table::Lie => format!("value (k−{lo})·{} + i is L_f^k h_i", s.p()),
            Table::Mixed => format!(
                "value ((k−{lo})·{p} + i)·{m} + j is L_g_j L_f^k h_i",
                p = s.p(),
                m = s.m()
            ),
            Table::Ad => format!(
                "value ((k−{lo})·{m} + j)·{n} + l is component l of ad_f^k g_j",
                m = s.m(),
                n = s.n()
            ),
        };
        let doc = [
            format!(
                "{} of `{}` for k = {lo}..={hi} at the point `x` ({}), into `out`: {layout}.",
                self.table_name(),
                s.name(),
                s.states().join(", ")
            ),
            String::new(),
            format!(
                "Generated by lieflow {} ({} instructions); equal to `CompiledBatch::eval` where \
                 it returns `true`. `false`: an input, a checked value or a result is not \
                 finite here; compute this point with lieflow.",
                env!("CARGO_PKG_VERSION"),
                program.instructions()
            ),
        ];
        Ok(program.rust_source(name, &doc))
    }

    /// The table's name: L_f^k h, L_g L_f^k h or ad_f^k g.
    fn table_name(&self) -> &'static str {
        match self.table {
            Table::Lie => "L_f^k h",
            Table::Mixed => "L_g L_f^k h",
            Table::Ad => "ad_f^k g",
        }
    }

    /// The table at every point of `points` (N states one after the other, length N·n):
    /// [`CompiledBatch::width`] values per point, point by point.
    pub fn eval(&self, points: &[f64]) -> Result<Vec<f64>> {
        let n = self.system.signature().n();
        let mut out = vec![0.0; points.len() / n.max(1) * self.width()];
        self.eval_into(points, &mut out)?;
        Ok(out)
    }

    /// [`CompiledBatch::eval`] into `out`, of length N·[`width`](CompiledBatch::width), so
    /// that repeated batches need not allocate.
    pub fn eval_into(&self, points: &[f64], out: &mut [f64]) -> Result<()> {
        let n = self.system.signature().n();
        let width = self.width();
        check_output(points, n, width, out)?;
        if self.program.is_none() && self.table == Table::Lie && self.path == Path::Taylor {
            let (f, h) = (Drift(self.system), Output(self.system));
            if self.lowest == 0 {
                return taylor::lie_derivatives_batch_into(&f, &h, points, self.order, out);
            }
            // The sweep computes the orders from 0: into a table of all of them, whose
            // orders from lo on are kept.
            let full = self.skipped() + width;
            let mut all = vec![0.0; points.len() / n.max(1) * full];
            taylor::lie_derivatives_batch_into(&f, &h, points, self.order, &mut all)?;
            for (o, t) in out.chunks_mut(width.max(1)).zip(all.chunks(full.max(1))) {
                o.copy_from_slice(&t[self.skipped()..]);
            }
            return Ok(());
        }
        let single = |x: &[f64], o: &mut [f64]| self.single(x, o);
        eval_prepared(self.program.as_ref(), n, width, points, out, single)
    }

    /// The table at one point by the single-point function, in the layout of a batch.
    fn single(&self, x: &[f64], out: &mut [f64]) -> Result<()> {
        let (system, order, path, lo) = (self.system, self.order, self.path, self.lowest);
        match self.table {
            Table::Lie => {
                let table = lie_derivatives(system, x, order, path)?;
                out.copy_from_slice(&table.transpose().as_slice()[self.skipped()..]);
            }
            Table::Mixed => {
                let tables = mixed_lie_derivatives(system, x, order, path)?;
                for (block, t) in out.chunks_mut(t_len(&tables)).zip(&tables[lo..]) {
                    block.copy_from_slice(t.transpose().as_slice());
                }
            }
            Table::Ad => {
                let tables = ad_sequence(system, x, order, path)?;
                for (block, t) in out.chunks_mut(t_len(&tables)).zip(&tables[lo..]) {
                    block.copy_from_slice(t.as_slice());
                }
            }
        }
        Ok(())
    }

    /// The calls that the table's recording evaluates on duals, recorded level by level at
    /// `at` ([`levels`]): L_f^0..k−1 h for L_f^0..k h, L_f^0..k h for L_g L_f^0..k h, and
    /// ad_f^0..k−1 gⱼ for ad_f^0..k gⱼ (one per input). `None` at order 0 of L_f^k h and
    /// ad_f^k g, and where a level's recording fails; the recording then runs the nested duals.
    fn lower_calls(&self, at: &[f64]) -> Option<Vec<Calls>> {
        let (f, h) = (Drift(self.system), Output(self.system));
        match self.table {
            Table::Lie => Some(vec![levels::lie_calls(
                &f,
                &h,
                self.order.checked_sub(1)?,
                at,
            )?]),
            Table::Mixed => Some(vec![levels::lie_calls(&f, &h, self.order, at)?]),
            Table::Ad => {
                let below = self.order.checked_sub(1)?;
                (0..self.system.signature().m())
                    .map(|j| {
                        levels::ad_calls(&f, &InputField::new(self.system, j).ok()?, below, at)
                    })
                    .collect()
            }
        }
    }

    /// The table's computation on traces at `x`, on nested duals or through the calls `lower`
    /// ([`CompiledBatch::lower_calls`]): its results (the orders lo..=hi of the table of
    /// orders 0..=hi it computes), and f(x) (and g(x)) among the values to check, as the
    /// single-point functions check them.
    fn record(
        &self,
        x: &[Trace],
        lower: Option<&[Calls]>,
        results: &mut Vec<Trace>,
        checked: &mut Checked,
    ) {
        let (system, order) = (self.system, self.order);
        let signature = system.signature();
        let (n, p, m) = (signature.n(), signature.p(), signature.m());
        let (f, h) = (Drift(system), Output(system));
        let mut fx = vec![Trace::zero(); n];
        f.eval(x, &mut fx);
        checked.extend(fx);
        results.resize(self.skipped() + self.width(), Trace::zero());
        match self.table {
            Table::Lie => match lower {
                Some([lower]) => levels::lie_step(&f, lower, x, results),
                _ => MaxNesting::lie(&f, &h, order, x, results),
            },
            Table::Mixed => {
                let mut g = vec![Trace::zero(); n * m];
                system.input_fields(x, &mut g);
                checked.extend_from_slice(&g);
                // L_gⱼ L_f^k h(x) = d/dε L_f^k h(x + ε gⱼ(x)).
                let mut seeded = vec![Dual::<Trace>::zero(); n];
                let mut values = vec![Dual::<Trace>::zero(); (order + 1) * p];
                for (j, gj) in g.chunks(n).enumerate() {
                    for ((s, &xi), &gi) in seeded.iter_mut().zip(x).zip(gj) {
                        *s = Dual::new(xi, gi);
                    }
                    match lower {
                        Some([lower]) => lower.eval(&seeded, &mut values),
                        _ => MaxNesting::lie(&f, &h, order, &seeded, &mut values),
                    }
                    for (at, v) in values.iter().enumerate() {
                        results[at * m + j] = v.eps;
                    }
                }
            }
            Table::Ad => {
                let mut series = vec![Trace::zero(); (order + 1) * n];
                for j in 0..m {
                    let Ok(g) = InputField::new(system, j) else {
                        continue;
                    };
                    match lower.and_then(|lower| lower.get(j)) {
                        Some(lower) => levels::ad_step(&f, lower, x, &mut series),
                        None => MaxNesting::ad(&f, &g, order, x, &mut series),
                    }
                    for (k, block) in series.chunks(n).enumerate() {
                        results[k * n * m + j * n..][..n].copy_from_slice(block);
                    }
                }
            }
        }
        results.drain(..self.skipped());
    }
}

/// The entries of one table of a sequence (at least 1, for `chunks_mut`).
fn t_len(tables: &[nalgebra::DMatrix<f64>]) -> usize {
    tables.first().map_or(1, |t| t.len().max(1))
}

/// The values of a prepared computation at the `points` (states of dimension n) into `out`
/// (`width` per point): through `program` if there is one, whose failed points go to
/// `single`, otherwise point by point through `single`.
pub(crate) fn eval_prepared(
    program: Option<&Program>,
    n: usize,
    width: usize,
    points: &[f64],
    out: &mut [f64],
    mut single: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
) -> Result<()> {
    check_batch(points, n)?;
    match program {
        Some(program) => compiled::run_batch(program, n, points, out, single),
        None => {
            // Indices rather than chunks of `out`: a table may have no entries.
            for p in 0..points.len() / n.max(1) {
                single(
                    &points[p * n..(p + 1) * n],
                    &mut out[p * width..(p + 1) * width],
                )?;
            }
            Ok(())
        }
    }
}

/// Checks that `out` holds `width` values for each state of dimension n in `points`.
pub(crate) fn check_output(points: &[f64], n: usize, width: usize, out: &[f64]) -> Result<()> {
    let expected = points.len() / n.max(1) * width;
    if out.len() != expected {
        return Err(LieError::DimensionMismatch {
            what: "batch output",
            expected,
            found: out.len(),
        });
    }
    Ok(())
}

/// Checks that `name` is a Rust identifier: ASCII letters, digits and `_`, not starting with a
/// digit, not `_` alone, and not a keyword.
fn check_identifier(name: &str) -> Result<()> {
    const KEYWORDS: [&str; 52] = [
        "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum",
        "extern", "false", "fn", "for", "gen", "if", "impl", "in", "let", "loop", "match", "mod",
        "move", "mut", "pub", "ref", "return", "self", "Self", "static", "struct", "super",
        "trait", "true", "type", "unsafe", "use", "where", "while", "abstract", "become", "box",
        "do", "final", "macro", "override", "priv", "try", "typeof", "unsized", "virtual", "yield",
    ];
    let mut chars = name.chars();
    let starts = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_');
    let rest = chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if starts && rest && name != "_" && !KEYWORDS.contains(&name) {
        Ok(())
    } else {
        Err(LieError::InvalidIdentifier {
            name: name.to_string(),
        })
    }
}

/// Checks that `points` is a whole number of states of dimension n.
fn check_batch(points: &[f64], n: usize) -> Result<()> {
    if (n == 0 && !points.is_empty()) || !points.len().is_multiple_of(n.max(1)) {
        return Err(LieError::DimensionMismatch {
            what: "batch of points",
            expected: n,
            found: points.len(),
        });
    }
    Ok(())
}

/// The batch functions' tables: [`CompiledBatch`] for `points`, evaluated there.
pub(crate) fn batch_of<Sys: ControlAffine>(
    system: &Sys,
    table: Table,
    order: usize,
    path: Path,
    points: &[f64],
) -> Result<Vec<f64>> {
    CompiledBatch::for_batch(system, table, order, path, points)?.eval(points)
}
