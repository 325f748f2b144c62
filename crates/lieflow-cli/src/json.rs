//! Writing to standard output: text and JSON, without panicking on a closed pipe.

use std::io::Write as _;

use serde::Serialize;

use crate::exit::CliError;

/// Writes `text` to standard output. A closed pipe (`lieflow models | head`) ends the output
/// quietly; any other failure to write is an error, never a panic.
pub fn print_text(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::Numerical(format!("cannot write the output: {e}"))),
    }
}

/// Prints `value` as pretty JSON, with a final newline.
pub fn print(value: &impl Serialize) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| CliError::Numerical(format!("cannot write JSON: {e}")))?;
    print_text(&format!("{text}\n"))
}
