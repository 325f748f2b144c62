//! A program: the nodes of a graph that some outputs need, renumbered into a graph of their
//! own, with the outputs listed.

use crate::error::{GraphError, Result};
use crate::graph::{Builder, Graph};
use crate::op::{Id, Op};

/// The part of a graph that computes `outputs`: dead nodes dropped, the rest renumbered in the
/// same order (so still topological). Evaluation ([`crate::eval()`]) and Taylor propagation
/// ([`crate::taylor`]) run over programs. The guards of the graph whose nodes the outputs
/// need are kept.
#[derive(Debug, Clone, PartialEq)]
pub struct Program {
    graph: Graph,
    outputs: Vec<Id>,
}

impl Program {
    /// The program of `outputs` in `graph`.
    pub fn new(graph: &Graph, outputs: &[Id]) -> Result<Self> {
        let len = graph.len();
        if let Some(bad) = outputs.iter().find(|id| id.index() >= len) {
            return Err(GraphError::NoSuchNode {
                index: bad.index(),
                len,
            });
        }
        let mut live = vec![false; len];
        for id in outputs {
            live[id.index()] = true;
        }
        for guard in graph.guards() {
            live[guard.node.index()] = true;
        }
        for i in (0..len).rev() {
            if !live[i] {
                continue;
            }
            let op = graph.op(Id(i as u32));
            for a in op.operands().as_slice() {
                live[a.index()] = true;
            }
            // A solve's entries live together: the head computes them all.
            if let Op::SolveOut(head, _) = op {
                live[head.index()] = true;
            }
        }
        // A live head keeps all its entries (the evaluation writes them in one go).
        for i in 0..len {
            if let Op::SolveOut(head, _) = graph.op(Id(i as u32))
                && live[head.index()]
            {
                live[i] = true;
            }
        }
        let mut map = vec![Id(u32::MAX); len];
        let mut b = Builder::new(graph.n_inputs(), graph.n_params());
        for i in 0..len {
            if !live[i] {
                continue;
            }
            let renumber = |id: &Id| map[id.index()];
            let op = match graph.op(Id(i as u32)) {
                Op::Add(a, c) => Op::Add(renumber(a), renumber(c)),
                Op::Sub(a, c) => Op::Sub(renumber(a), renumber(c)),
                Op::Mul(a, c) => Op::Mul(renumber(a), renumber(c)),
                Op::Div(a, c) => Op::Div(renumber(a), renumber(c)),
                Op::Atan2(a, c) => Op::Atan2(renumber(a), renumber(c)),
                Op::Neg(a) => Op::Neg(renumber(a)),
                Op::Powf(a, e) => Op::Powf(renumber(a), *e),
                Op::Unary(f, a) => Op::Unary(*f, renumber(a)),
                Op::SolveOut(h, k) => Op::SolveOut(renumber(h), *k),
                Op::Solve { n, r, args } => Op::Solve {
                    n: *n,
                    r: *r,
                    args: args.iter().map(renumber).collect(),
                },
                op @ (Op::Input(_) | Op::Param(_) | Op::Const(_)) => op.clone(),
            };
            map[i] = b.push_verbatim(op);
        }
        for guard in graph.guards() {
            b.guard(crate::Guard {
                node: map[guard.node.index()],
                side: guard.side,
            });
        }
        Ok(Self {
            graph: b.finish(),
            outputs: outputs.iter().map(|id| map[id.index()]).collect(),
        })
    }

    /// The program's own graph.
    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    /// The output nodes, in the order given.
    pub fn outputs(&self) -> &[Id] {
        &self.outputs
    }

    /// The values of the outputs at the inputs `x` and parameters `p` (see [`crate::eval()`]).
    pub fn eval_outputs<S: num_dual::DualNum<Primitive = f64> + Copy>(
        &self,
        x: &[S],
        p: &[f64],
    ) -> Result<Vec<S>> {
        let values = crate::eval(&self.graph, x, p)?;
        Ok(self.outputs.iter().map(|id| values[id.index()]).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dead_nodes_are_dropped() {
        let mut b = Builder::new(2, 0);
        let (x, y) = (b.input(0), b.input(1));
        let s = b.add(x, y);
        let _dead = b.mul(s, s);
        let e = b.unary(crate::Fun::Exp, x);
        let g = b.finish();
        let p = Program::new(&g, &[e]).expect("valid outputs");
        assert_eq!(p.graph().len(), 2);
        assert!(matches!(
            p.graph().op(p.outputs()[0]),
            Op::Unary(crate::Fun::Exp, _)
        ));
        assert!(Program::new(&g, &[Id(99)]).is_err());
    }
}
