//! The tables of the generated path: which workload tables the build writes out as Rust with
//! [`CompiledBatch::rust_source`] (`build.rs`, which includes this file), prepared exactly as
//! the nested path prepares them, so that the bench can check at run time that the functions
//! compiled into it are the source of the tables it measures.

use lieflow_core::{CompiledBatch, Path, Result};

use crate::models::{Family, Robot, RobotModel, RobotOutput};
use crate::points::PointSet;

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

    /// Its source, from the table prepared on the nested path at point 0 of its point set, as
    /// the workload prepares it.
    pub fn source(self) -> Result<String> {
        let name = self.name();
        let robot_at = PointSet::robot(1);
        let at = robot_at.point(0);
        match self {
            Self::W1(m) => {
                let robot = Robot::new(m, RobotOutput::Look)?;
                CompiledBatch::lie_derivatives(&robot, 1..=8, Path::Nested, at)?.rust_source(&name)
            }
            Self::W2(m) => {
                let robot = Robot::new(m, RobotOutput::Look)?;
                CompiledBatch::ad_sequence(&robot, 1..=4, Path::Nested, at)?.rust_source(&name)
            }
            Self::W3(m, o) => {
                let robot = Robot::new(m, o)?;
                CompiledBatch::mixed_lie_derivatives(&robot, 1..=1, Path::Nested, at)?
                    .rust_source(&name)
            }
            Self::W5 { n, k } => {
                let family = Family::new(n)?;
                let points = PointSet::family(n, 1);
                CompiledBatch::lie_derivatives(&family, k..=k, Path::Nested, points.point(0))?
                    .rust_source(&name)
            }
        }
    }
}
