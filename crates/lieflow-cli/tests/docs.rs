//! The JSON examples of docs/cli.md are what the binary prints.

mod common;

use common::{close, json, root};

/// The (command, JSON) pairs of the page: a one-line ```sh block running `lieflow … --json`
/// followed by a ```json block.
fn examples(page: &str) -> Vec<(String, String)> {
    let lines: Vec<&str> = page.lines().collect();
    let mut found = Vec::new();
    let mut k = 0;
    while k + 2 < lines.len() {
        let is_command = lines[k] == "```sh"
            && lines[k + 1].starts_with("lieflow ")
            && lines[k + 1].ends_with("--json")
            && lines[k + 2] == "```";
        if !is_command {
            k += 1;
            continue;
        }
        let command = lines[k + 1].to_string();
        let mut j = k + 3;
        while j < lines.len() && lines[j].trim().is_empty() {
            j += 1;
        }
        assert_eq!(lines.get(j), Some(&"```json"), "no JSON after `{command}`");
        let end = (j + 1..lines.len())
            .find(|&e| lines[e] == "```")
            .unwrap_or_else(|| panic!("unterminated JSON after `{command}`"));
        found.push((command, lines[j + 1..end].join("\n")));
        k = end + 1;
    }
    found
}

#[test]
fn every_json_example_matches_the_real_output() {
    let page = std::fs::read_to_string(root().join("docs").join("cli.md"))
        .unwrap_or_else(|e| panic!("docs/cli.md: {e}"));
    let examples = examples(&page);
    assert!(
        examples.len() >= 3,
        "only {} examples found",
        examples.len()
    );
    for (command, documented) in examples {
        let args: Vec<&str> = command.split_whitespace().skip(1).collect();
        let documented: serde_json::Value = serde_json::from_str(&documented)
            .unwrap_or_else(|e| panic!("the JSON of `{command}` in docs/cli.md: {e}"));
        let real = json(&args);
        if let Err(e) = close(&real, &documented, 1e-12) {
            panic!("`{command}` differs from docs/cli.md at {e}");
        }
    }
}
