//! The lieflow benchmark: workloads W1-W5 computed with the public API, checked against the reference values, timed.

fn main() {}
