//! Printing a report as JSON.

use serde::Serialize;

use crate::exit::CliError;

/// Prints `value` as pretty JSON on standard output.
pub fn print(value: &impl Serialize) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| CliError::Numerical(format!("cannot write JSON: {e}")))?;
    println!("{text}");
    Ok(())
}
