//! The layering `src/lib.rs` promises, checked on the source: data flows one way (the dataset
//! layer below the world model below the generators), and the benchmark fridge's geometry is
//! written down in one place.

use std::path::{Path, PathBuf};

fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(sources(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
    out
}

/// The code of a source file without its test module (tests may reach anywhere).
fn code(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    match text.find("#[cfg(test)]") {
        Some(i) => text[..i].to_string(),
        None => text,
    }
}

fn src(module: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src").join(module)
}

#[test]
fn lower_layers_never_import_higher_ones() {
    let rules: [(&str, &[&str]); 6] = [
        ("fridge", &["crate::preference", "crate::dataset", "crate::world", "crate::generator", "crate::learner"]),
        ("preference", &["crate::dataset", "crate::world", "crate::generator", "crate::learner", "crate::reasoner"]),
        ("dataset", &["crate::world", "crate::generator", "crate::learner", "crate::reasoner", "crate::tui"]),
        ("world", &["crate::generator", "crate::bench", "crate::tui", "crate::cli", "crate::bridge"]),
        ("learner", &["crate::world", "crate::generator", "crate::bench", "crate::tui", "crate::cli", "crate::user"]),
        // The robot bridge is a face the console drives; it never reaches into the console or
        // the command line.
        ("bridge", &["crate::tui", "crate::cli", "crate::learner", "crate::user"]),
    ];
    let mut found = Vec::new();
    for (module, forbidden) in rules {
        for file in sources(&src(module)) {
            let text = code(&file);
            for f in forbidden {
                if text.contains(f) {
                    found.push(format!("{} uses {f}", file.display()));
                }
            }
        }
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}

#[test]
fn the_fridge_geometry_is_data_not_code() {
    let mut found = Vec::new();
    for file in sources(&src("")) {
        if file.ends_with("tests.rs") {
            continue;
        }
        for (i, line) in code(&file).lines().enumerate() {
            let code_part = line.split("//").next().unwrap_or("");
            if code_part.contains("0.33") || code_part.contains("0.66") {
                found.push(format!("{}:{}: {}", file.display(), i + 1, line.trim()));
            }
        }
    }
    assert!(found.is_empty(), "shelf floors written in code, not in assets/fridges/:\n{}", found.join("\n"));
}

/// The names a bundled layout or catalog gives its places, general locations, categories and
/// attributes (and every word declared for them), and the names of its objects.
fn bundled_names() -> (Vec<String>, Vec<String>) {
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    let (mut names, mut objects) = (Vec::new(), Vec::new());
    for entry in std::fs::read_dir(assets.join("fridges")).unwrap() {
        let text = std::fs::read_to_string(entry.unwrap().path()).unwrap();
        // Names inside [[place]] and [[group]] tables, not the layout's own.
        let mut inside = false;
        for line in text.lines().map(str::trim) {
            if line.starts_with('[') {
                inside = line == "[[place]]" || line == "[[group]]";
            }
            let value = |key: &str| line.strip_prefix(key).and_then(|n| n.strip_suffix('"')).map(str::to_string);
            if inside {
                names.extend(value("name = \"").or_else(|| value("short = \"")));
            }
        }
    }
    for entry in std::fs::read_dir(&assets).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "tsv") || path.ends_with("depths.tsv") {
            continue;
        }
        for line in std::fs::read_to_string(&path).unwrap().lines() {
            let cells: Vec<&str> = line.split('\t').collect();
            if cells.len() == 5 && cells[0] != "name" {
                objects.push(cells[0].to_string());
            }
            if matches!(cells[0], "category" | "attribute") {
                names.push(cells[1].to_string());
                for cell in &cells[2..] {
                    if let Some(words) = cell.strip_prefix("also=").or_else(|| cell.strip_prefix("short=")) {
                        names.extend(words.split(',').map(|w| w.trim().to_string()));
                    }
                }
            }
        }
    }
    names.retain(|n| !n.is_empty());
    (names, objects)
}

/// Whether `text` holds `name`: a name of several words as a phrase of whole words, a name of
/// one word ("door", "eggs") only as the whole text, so that a kind of place ("door bin") or a
/// bundled fridge's name ("french-door") is not taken for it.
fn names(text: &str, name: &str) -> bool {
    if !name.contains(' ') {
        return text.trim().eq_ignore_ascii_case(name);
    }
    let words = |t: &str| {
        t.split(|c: char| !c.is_alphanumeric()).filter(|w| !w.is_empty()).map(str::to_lowercase).collect::<Vec<_>>()
    };
    let (text, name) = (words(text), words(name));
    text.windows(name.len()).any(|w| w == name.as_slice())
}

#[test]
fn nothing_in_the_code_names_a_particular_place_or_category() {
    let (names_found, objects) = bundled_names();
    assert!(names_found.iter().any(|n| n == "left side of top shelf") && names_found.iter().any(|n| n == "dairy"));
    assert!(objects.iter().any(|n| n == "whole milk"));
    let mut found = Vec::new();
    for file in sources(&src("")) {
        if file.ends_with("tests.rs") || file.ends_with("paper_ids.rs") {
            continue;
        }
        for (i, line) in code(&file).lines().enumerate() {
            let code_part = match line.find("//") {
                Some(at) if !line[..at].contains('"') => &line[..at],
                _ => line,
            };
            // An object's name may hold a category's word ("whole milk"): objects are data too,
            // and a sample scene may name one.
            for literal in code_part.split('"').skip(1).step_by(2).filter(|l| !objects.iter().any(|o| o == l)) {
                if let Some(name) = names_found.iter().find(|n| names(literal, n)) {
                    found.push(format!("{}:{}: '{name}' in {}", file.display(), i + 1, line.trim()));
                }
            }
        }
    }
    assert!(found.is_empty(), "names from the bundled files written in code:\n{}", found.join("\n"));
}
