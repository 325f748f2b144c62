//! Constrained Lagrangian mechanics by automatic differentiation: mass matrix, Coriolis terms, Pfaffian constraints and the reduced state-space form, for lieflow.
