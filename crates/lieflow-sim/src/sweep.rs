//! Many runs — parameter sweeps, many initial conditions — in parallel, with a progress bar.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

/// How a sweep runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SweepOptions {
    /// Run the items on rayon's thread pool (otherwise one after the other).
    pub parallel: bool,
    /// Show a progress bar on standard error — only when it is a terminal.
    pub progress: bool,
}

impl Default for SweepOptions {
    fn default() -> Self {
        Self {
            parallel: true,
            progress: true,
        }
    }
}

/// `run` applied to every item, results in the items' order. Each run is independent and
/// deterministic (the integrators hold no shared state), so a parallel sweep returns exactly —
/// bit for bit — what a serial one does.
pub fn sweep<T: Sync, R: Send>(
    items: &[T],
    options: SweepOptions,
    run: impl Fn(&T) -> R + Sync,
) -> Vec<R> {
    let bar = if options.progress && std::io::stderr().is_terminal() {
        let bar =
            ProgressBar::with_draw_target(Some(items.len() as u64), ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed}") {
            bar.set_style(style);
        }
        bar
    } else {
        ProgressBar::hidden()
    };
    let step = |item: &T| {
        let result = run(item);
        bar.inc(1);
        result
    };
    let results = if options.parallel {
        items.par_iter().map(step).collect()
    } else {
        items.iter().map(step).collect()
    };
    bar.finish_and_clear();
    results
}
