//! The lieflow command line: analyze, eval, simulate, models and paper.

fn main() {}
