//! Writes the tables of the generated path (`src/generated_tables.rs`) out as Rust with
//! `GraphBatch::rust_source`, into `OUT_DIR`: one file per function, and `generated.rs`,
//! which includes them, with their batches and their sources by name.

use std::fmt::Write as _;
use std::path::PathBuf;

#[path = "src/generated_tables.rs"]
mod generated_tables;
// The build uses the models' constructors only.
#[allow(dead_code)]
#[path = "src/models.rs"]
mod models;

use generated_tables::GeneratedTable;

fn main() {
    for file in ["build.rs", "src/generated_tables.rs", "src/models.rs"] {
        println!("cargo::rerun-if-changed={file}");
    }
    let out = PathBuf::from(std::env::var_os("OUT_DIR").unwrap_or_else(|| panic!("OUT_DIR")));
    let mut all = String::new();
    let mut functions = String::new();
    let mut sources = String::new();
    for table in GeneratedTable::all() {
        let name = table.name();
        let source = table
            .source()
            .unwrap_or_else(|e| panic!("the source of {name}: {e}"));
        let file = out.join(format!("{name}.rs"));
        std::fs::write(&file, source).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let _ = writeln!(all, "include!(concat!(env!(\"OUT_DIR\"), \"/{name}.rs\"));");
        let _ = writeln!(
            functions,
            "    (\"{name}\", |xs, out, around| each_point({name}, xs, out, around)),"
        );
        let _ = writeln!(
            sources,
            "    (\"{name}\", include_str!(concat!(env!(\"OUT_DIR\"), \"/{name}.rs\"))),"
        );
    }
    let generated = format!(
        "{all}
/// The generated functions by name, each inlined into its batch.
pub static FUNCTIONS: &[(&str, BatchFn)] = &[
{functions}];

/// The generated functions' sources by name, as compiled into this binary.
pub static SOURCES: &[(&str, &str)] = &[
{sources}];
"
    );
    let file = out.join("generated.rs");
    std::fs::write(&file, generated).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
}
