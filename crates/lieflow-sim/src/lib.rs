//! Closed-loop simulation for lieflow: Runge-Kutta integrators, feedback and compensators, reference trajectories, events, CSV and SVG output.
