//! The repository stands alone: the README names no path outside it, and every file its example
//! commands name is shipped (a clone with no `../shared` folder runs them all).

use std::path::Path;

fn readme() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap()
}

/// The words of the README's example commands (lines of its `sh` blocks that run `apricot`).
fn command_words(text: &str) -> Vec<String> {
    let mut in_block = false;
    let mut words = Vec::new();
    for line in text.lines() {
        if line.starts_with("```") {
            in_block = line.trim() == "```sh";
            continue;
        }
        let command = line.split('#').next().unwrap_or("").trim();
        if in_block && command.starts_with("apricot ") {
            words.extend(command.split_whitespace().map(|w| w.trim_matches(['[', ']', '"']).to_string()));
        }
    }
    words
}

#[test]
fn the_readme_names_no_path_outside_the_repository() {
    let text = readme();
    for (i, line) in text.lines().enumerate() {
        assert!(!line.contains("../"), "README.md line {}: {line}", i + 1);
        assert!(!line.contains("/work/"), "README.md line {}: {line}", i + 1);
    }
}

#[test]
fn every_file_the_readme_s_commands_read_is_shipped() {
    let words = command_words(&readme());
    // A word with a folder in it names an input (outputs are written to the current folder).
    let inputs: Vec<&String> = words.iter().filter(|w| w.contains('/') && w.contains('.')).collect();
    assert!(inputs.iter().any(|w| w.starts_with("assets/")), "{words:?}");
    for word in inputs {
        // FILE:ID names a case of FILE.
        let file = apricot::dataset::format::split_case_spec(word).0;
        let inside = Path::new(file).components().all(|c| matches!(c, std::path::Component::Normal(_)));
        assert!(inside, "README names {word}, which is not a path inside the repository");
        assert!(
            Path::new(env!("CARGO_MANIFEST_DIR")).join(file).is_file(),
            "README names {word}, which is not shipped"
        );
    }
}
