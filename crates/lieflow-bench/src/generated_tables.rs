//! The tables of the generated path: which workload tables the build writes out as Rust with
//! [`GraphBatch::rust_source`] (`build.rs`, which includes this file), prepared exactly as
//! the graph path prepares them, so that the bench can check at run time that the functions
//! compiled into it are the source of the tables it measures.

use lieflow_core::{GraphBatch, Result, System};

use crate::models::{Family, Robot, RobotModel, RobotOutput};

/// One table of the generated path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GeneratedTable {
    /// W1: L_f^k h of the look-ahead output, k = 1..=8.
    W1(RobotModel),
    /// W2: ad_f^k g, k = 1..=4.
    W2(RobotModel),
    /// W3: the decoupling matrix, L_g L_f h.
    W3(RobotModel, RobotOutput),
    /// W5: L_f^k h of the family member of dimension `n`, for one k.
    W5 {
        /// The dimension.
        n: usize,
        /// The order.
        k: usize,
    },
}

impl GeneratedTable {
    /// Every table of the generated path: those of W1, W2, W3 and W5 (W1_k's are W1's orders
    /// one by one, and W4's columns are a `CompiledWords`, which has no source).
    pub fn all() -> Vec<Self> {
        let mut all = Vec::new();
        for model in RobotModel::ALL {
            all.extend([Self::W1(model), Self::W2(model)]);
        }
        for model in RobotModel::ALL {
            for output in RobotOutput::ALL {
                all.push(Self::W3(model, output));
            }
        }
        for n in [6, 12, 24, 48] {
            for k in 1..=6 {
                all.push(Self::W5 { n, k });
            }
        }
        all
    }

    /// The name of its function, e.g. `w3_kin_center` or `w5_n48_k6`.
    pub fn name(self) -> String {
        match self {
            Self::W1(m) => format!("w1_{}", m.key()),
            Self::W2(m) => format!("w2_{}", m.key()),
            Self::W3(m, o) => format!("w3_{}_{}", m.key(), o.key()),
            Self::W5 { n, k } => format!("w5_n{n}_k{k}"),
        }
    }

    /// Its source, from the table the graph path prepares: the model recorded into a
    /// [`System`] and the table compiled from its graph.
    pub fn source(self) -> Result<String> {
        let name = self.name();
        match self {
            Self::W1(m) => {
                let robot = System::record(Robot::new(m, RobotOutput::Look)?)?;
                GraphBatch::lie_derivatives(&robot, 1..=8)?.rust_source(&name)
            }
            Self::W2(m) => {
                let robot = System::record(Robot::new(m, RobotOutput::Look)?)?;
                GraphBatch::ad(&robot, 1..=4)?.rust_source(&name)
            }
            Self::W3(m, o) => {
                let robot = System::record(Robot::new(m, o)?)?;
                GraphBatch::mixed_lie_derivatives(&robot, 1..=1)?.rust_source(&name)
            }
            Self::W5 { n, k } => {
                let family = System::record(Family::new(n)?)?;
                GraphBatch::lie_derivatives(&family, k..=k)?.rust_source(&name)
            }
        }
    }
}
