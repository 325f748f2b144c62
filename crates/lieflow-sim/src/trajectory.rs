//! A simulated trajectory: times, states and observables, with named columns.

use serde::Serialize;

use crate::{Result, SimError};

/// Samples (tₖ, xₖ, oₖ) of a run: the n states and the observables (outputs, references,
/// errors, controls) at each recorded time, in columns named by `names` (states first).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trajectory {
    /// The column names: the n states, then the observables, then any added columns.
    pub names: Vec<String>,
    /// n, the number of state columns.
    pub states: usize,
    /// The recorded times, increasing.
    pub times: Vec<f64>,
    /// One row per time, one value per column.
    pub rows: Vec<Vec<f64>>,
}

impl Trajectory {
    /// An empty trajectory with the given columns (the first `states` are the state).
    pub fn new(names: Vec<String>, states: usize) -> Self {
        Self {
            names,
            states,
            times: Vec::new(),
            rows: Vec::new(),
        }
    }

    /// Appends the row recorded at time t.
    pub(crate) fn push(&mut self, t: f64, row: Vec<f64>) {
        self.times.push(t);
        self.rows.push(row);
    }

    /// The number of recorded times.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The index of the column `name`.
    pub fn index(&self, name: &str) -> Result<usize> {
        self.names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| SimError::NoSuchColumn {
                name: name.to_string(),
            })
    }

    /// The column `name` over time.
    pub fn column(&self, name: &str) -> Result<Vec<f64>> {
        let k = self.index(name)?;
        Ok(self.rows.iter().map(|r| r[k]).collect())
    }

    /// The state xₖ at row k (its first n entries).
    pub fn state(&self, k: usize) -> Option<&[f64]> {
        self.rows.get(k).map(|r| &r[..self.states])
    }

    /// The last recorded time and state.
    pub fn last(&self) -> Option<(f64, &[f64])> {
        let k = self.len().checked_sub(1)?;
        Some((self.times[k], &self.rows[k][..self.states]))
    }

    /// Adds a column computed from each (t, row).
    pub fn add_column(&mut self, name: impl Into<String>, value: impl Fn(f64, &[f64]) -> f64) {
        self.names.push(name.into());
        for (t, row) in self.times.iter().zip(self.rows.iter_mut()) {
            let v = value(*t, row);
            row.push(v);
        }
    }
}
