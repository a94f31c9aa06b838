//! What a TOML file the user writes got wrong, in words: where (the key path, such as
//! `llm.roles.propose.timeout` or `place[2].name`, arrays counted from 1; else the line) and
//! what (`expected a string, found an integer`). Every loader of the user's TOML (console
//! settings and themes, the LLM config, fridge layouts, 3-D fridges, priors) says it this way;
//! each puts its file's name in front.

use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// Where in a file an error is, and what it is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TomlError {
    /// "key `a.b`", "line 3", or "the file" when the error points nowhere.
    pub at: String,
    pub message: String,
}

impl std::fmt::Display for TomlError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.at, self.message)
    }
}

/// `e`, an error reading `text`, with the key it is at (else its line) and its message reworded.
pub fn explain(text: &str, e: &toml::de::Error) -> TomlError {
    let message = reworded(e.message());
    let Some(span) = e.span() else { return TomlError { at: "the file".into(), message } };
    let at = match key_path(text, span.start) {
        Some(path) => format!("key `{path}`"),
        None => format!("line {}", text.get(..span.start).map_or(1, |t| t.lines().count().max(1))),
    };
    TomlError { at, message }
}

/// The path of the innermost key whose name or value spans byte `at` of `text`, if any.
pub fn key_path(text: &str, at: usize) -> Option<String> {
    let doc = DeTable::parse(text).ok()?;
    let mut best: Option<(usize, String)> = None;
    walk_table(doc.get_ref(), "", at, &mut best);
    best.map(|(_, path)| path)
}

/// Keeps in `best` the narrowest entry under `table` (at `path`) spanning `at`, with its path.
fn walk_table(table: &DeTable<'_>, path: &str, at: usize, best: &mut Option<(usize, String)>) {
    for (key, value) in table {
        let here = if path.is_empty() { quoted(key.get_ref()) } else { format!("{path}.{}", quoted(key.get_ref())) };
        for span in [key.span(), value.span()] {
            if span.contains(&at) {
                keep(best, span.len(), &here);
            }
        }
        walk_value(value, &here, at, best);
    }
}

fn walk_value(value: &Spanned<DeValue<'_>>, path: &str, at: usize, best: &mut Option<(usize, String)>) {
    match value.get_ref() {
        DeValue::Table(t) => walk_table(t, path, at, best),
        DeValue::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                let here = format!("{path}[{}]", i + 1);
                if item.span().contains(&at) {
                    keep(best, item.span().len(), &here);
                }
                walk_value(item, &here, at, best);
            }
        }
        _ => {}
    }
}

/// `path` in `best` if its span (`len` bytes) is narrower; a tie goes to the deeper, later one.
fn keep(best: &mut Option<(usize, String)>, len: usize, path: &str) {
    if best.as_ref().is_none_or(|(l, _)| len <= *l) {
        *best = Some((len, path.to_string()));
    }
}

/// A key as written in a path: bare when it can be, else in quotes.
fn quoted(key: &str) -> String {
    let bare = !key.is_empty() && key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare { key.to_string() } else { format!("{key:?}") }
}

/// serde's "invalid type: integer `3`, expected a string" as "expected a string, found an
/// integer"; any other message as it is.
fn reworded(message: &str) -> String {
    let Some((found, expected)) = message.strip_prefix("invalid type: ").and_then(|m| m.split_once(", expected "))
    else {
        return message.to_string();
    };
    // The kind, without the value serde quotes after it (the key says where that is).
    let kind = found.split(" `").next().unwrap_or(found).split(" \"").next().unwrap_or(found);
    let kind = match kind {
        "sequence" => "an array",
        "map" => "a table",
        "floating point" => "a float",
        "integer" => "an integer",
        "string" => "a string",
        "boolean" => "a boolean",
        other => other,
    };
    format!("expected {}, found {kind}", in_toml(expected))
}

/// What serde says a Rust type expects, in TOML's words ("f64" is a number).
fn in_toml(expected: &str) -> &str {
    match expected {
        "f64" | "f32" => "a number",
        "u8" | "u16" | "u32" | "u64" | "usize" => "a whole number (0 or more)",
        "i8" | "i16" | "i32" | "i64" | "isize" => "a whole number",
        "a sequence" => "an array",
        "a boolean" => "true or false",
        e if e.starts_with("struct ") || e == "a map" => "a table",
        e => e,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[allow(dead_code)]
    struct File {
        theme: Option<String>,
        llm: Option<Llm>,
        place: Option<Vec<Place>>,
    }
    #[derive(Debug, serde::Deserialize)]
    #[allow(dead_code)]
    struct Llm {
        roles: std::collections::BTreeMap<String, Role>,
    }
    #[derive(Debug, serde::Deserialize)]
    #[allow(dead_code)]
    struct Role {
        timeout: Option<f64>,
    }
    #[derive(Debug, serde::Deserialize)]
    #[allow(dead_code)]
    struct Place {
        name: String,
    }

    fn error(text: &str) -> String {
        let e = toml::from_str::<File>(text).unwrap_err();
        explain(text, &e).to_string()
    }

    #[test]
    fn a_wrong_type_names_its_key_path_and_what_was_expected() {
        assert_eq!(error("theme = 3\n"), "key `theme`: expected a string, found an integer");
        let nested = "[llm.roles.propose]\ntimeout = \"x\"\n";
        assert_eq!(error(nested), "key `llm.roles.propose.timeout`: expected a number, found a string");
        let dotted = "llm.roles.propose.timeout = true\n";
        assert_eq!(error(dotted), "key `llm.roles.propose.timeout`: expected a number, found a boolean");
        let inline = "llm = { roles = { read = { timeout = [1] } } }\n";
        assert_eq!(error(inline), "key `llm.roles.read.timeout`: expected a number, found an array");
        let array = "[[place]]\nname = \"a\"\n[[place]]\nname = 2\n";
        assert_eq!(error(array), "key `place[2].name`: expected a string, found an integer");
    }

    #[test]
    fn a_syntax_error_names_its_line() {
        let text = "theme = \"a\"\ntheme =\n";
        let e = toml::from_str::<File>(text).unwrap_err();
        assert!(explain(text, &e).at.starts_with("line 2"), "{}", explain(text, &e));
    }

    #[test]
    fn other_messages_are_kept() {
        assert_eq!(reworded("missing field `name`"), "missing field `name`");
        assert_eq!(reworded("invalid type: unit value, expected a string"), "expected a string, found unit value");
        assert_eq!(
            reworded("invalid type: string \"x\", expected u64"),
            "expected a whole number (0 or more), found a string"
        );
    }
}
