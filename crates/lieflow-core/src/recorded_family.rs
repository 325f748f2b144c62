//! A family of vector fields recorded into a graph at a point, and its Lie words as graphs:
//! the form in which the bracket algorithms evaluate any [`FieldFamily`].

use std::collections::HashMap;
use std::sync::Arc;

use lieflow_graph::record::{Recording, Var, record};
use lieflow_graph::{Builder, Graph, Id, Program, jvp};

use crate::bracket::{bracket_from_parts, check_scales};
use crate::map::{check_finite, check_point};
use crate::{FieldFamily, LieWord, Result, Scalar};

/// The fields X₀, …, X_{k−1} of a family, recorded once at a point x₀ into one graph, with
/// the family's names. The graph is the family's computation at x₀, branches and value reads
/// included, so evaluations at x₀ are exact; the algorithms record a family again at each
/// point they evaluate it at. A Lie word is built on the graph as the nodes of its brackets
/// ([X, Y] = (∂Y/∂x)X − (∂X/∂x)Y by forward mode, [`jvp::lie_bracket`]), so words of any
/// depth are evaluated, at a cost that grows with the size of their graph. Recording
/// compiles the family's fields once, on the recording scalar: every algorithm on families
/// runs on this one type.
#[derive(Debug, Clone)]
pub struct RecordedFamily {
    dim: usize,
    names: Vec<String>,
    graph: Arc<Graph>,
    /// The n nodes of each field.
    fields: Vec<Vec<Id>>,
    at: Vec<f64>,
    everywhere: bool,
}

impl RecordedFamily {
    /// Records the fields of `family` at `x` (n finite components or an error).
    pub fn record<F: FieldFamily + ?Sized>(family: &F, x: &[f64]) -> Result<Self> {
        let (n, k) = (family.dim(), family.len());
        check_point(x, n)?;
        let Recording {
            graph,
            outputs,
            reads_values,
        } = record(x, &[], |vars, _| {
            let mut out = vec![Var::from(0.0); n * k];
            for (i, field) in out.chunks_mut(n.max(1)).enumerate().take(k) {
                family.eval(i, vars, field);
            }
            out
        })?;
        let fields: Vec<Vec<Id>> = (0..k)
            .map(|i| outputs[i * n..(i + 1) * n].to_vec())
            .collect();
        Ok(Self {
            dim: n,
            names: (0..k).map(|i| family.name(i)).collect(),
            everywhere: !reads_values && graph.guards().is_empty(),
            graph: Arc::new(graph),
            fields,
            at: x.to_vec(),
        })
    }

    /// Whether the recording holds at every point (the family neither branched nor read a
    /// value while it was recorded).
    pub fn holds_everywhere(&self) -> bool {
        self.everywhere
    }

    /// The point the family was recorded at.
    pub fn recorded_at(&self) -> &[f64] {
        &self.at
    }

    /// The nodes of `word` in `b` (a builder extending the recording), sub-words shared
    /// through `memo`.
    fn word_nodes(
        &self,
        b: &mut Builder,
        word: &LieWord,
        memo: &mut HashMap<LieWord, Vec<Id>>,
    ) -> Result<Vec<Id>> {
        if let Some(nodes) = memo.get(word) {
            return Ok(nodes.clone());
        }
        let nodes = match word {
            LieWord::Generator(i) => self.fields[*i].clone(),
            LieWord::Bracket(a, c) => {
                let a = self.word_nodes(b, a, memo)?;
                let c = self.word_nodes(b, c, memo)?;
                jvp::lie_bracket(b, &a, &c)?
            }
        };
        memo.insert(word.clone(), nodes.clone());
        Ok(nodes)
    }

    /// The program of `words` (n outputs each) on the recording's graph. The words'
    /// generators must be fields of the family (see [`LieWord::check`]).
    pub(crate) fn words_program(&self, words: &[LieWord]) -> Result<Program> {
        let mut b = self.graph.extend();
        let mut memo = HashMap::new();
        let mut nodes: Vec<Id> = Vec::with_capacity(words.len() * self.dim);
        for word in words {
            nodes.extend(self.word_nodes(&mut b, word, &mut memo)?);
        }
        Ok(Program::new(&b.finish(), &nodes)?)
    }

    /// The value of `word` at x (the recording point), checked finite.
    pub(crate) fn word_at(&self, word: &LieWord, x: &[f64]) -> Result<Vec<f64>> {
        check_point(x, self.dim)?;
        let value: Vec<f64> = self
            .words_program(std::slice::from_ref(word))?
            .eval_outputs(x, &[])?;
        check_finite(&value, "Lie bracket", x)?;
        Ok(value)
    }

    /// The value of `word` at x and the size of the terms behind each component: for
    /// [a, b], tᵢ = |Db·a|ᵢ + |Da·b|ᵢ + |bᵢ| Σₖ |aₖ|/ℓₖ + |aᵢ| Σₖ |bₖ|/ℓₖ with ℓ = `scales`
    /// (as [`crate::bracket_with_terms`]); for a generator, |Xᵢ(x)|.
    pub(crate) fn word_with_terms_at(
        &self,
        word: &LieWord,
        x: &[f64],
        scales: &[f64],
    ) -> Result<(Vec<f64>, Vec<f64>)> {
        let n = self.dim;
        let LieWord::Bracket(a, c) = word else {
            let v = self.word_at(word, x)?;
            let terms = v.iter().map(|c| c.abs()).collect();
            return Ok((v, terms));
        };
        check_point(x, n)?;
        check_scales(scales, n)?;
        let mut b = self.graph.extend();
        let mut memo = HashMap::new();
        let a = self.word_nodes(&mut b, a, &mut memo)?;
        let c = self.word_nodes(&mut b, c, &mut memo)?;
        let dc_a = jvp::jvp(&mut b, &c, &a)?;
        let da_c = jvp::jvp(&mut b, &a, &c)?;
        let nodes: Vec<Id> = a
            .iter()
            .chain(&c)
            .chain(&dc_a)
            .chain(&da_c)
            .copied()
            .collect();
        let values: Vec<f64> = Program::new(&b.finish(), &nodes)?.eval_outputs(x, &[])?;
        let (av, rest) = values.split_at(n);
        let (cv, rest) = rest.split_at(n);
        let (dc_a, da_c) = rest.split_at(n);
        bracket_from_parts([av, cv, dc_a, da_c], x, scales)
    }
}

impl FieldFamily for RecordedFamily {
    fn dim(&self) -> usize {
        self.dim
    }
    fn len(&self) -> usize {
        self.fields.len()
    }
    fn name(&self, i: usize) -> String {
        self.names[i].clone()
    }
    /// Xᵢ by the recorded graph (NaN where it cannot be evaluated). The bracket algorithms
    /// build words on the graph instead; this is the family's generic evaluation.
    fn eval<S: Scalar>(&self, i: usize, x: &[S], out: &mut [S]) {
        match lieflow_graph::eval(&self.graph, x, &[]) {
            Ok(values) => {
                for (o, id) in out.iter_mut().zip(&self.fields[i]) {
                    *o = values[id.index()];
                }
            }
            Err(_) => out.fill(S::from(f64::NAN)),
        }
    }
}
