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
        // The robot bridge is a face the console drives; it never reaches into the console.
        ("bridge", &["crate::tui", "crate::learner", "crate::user"]),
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
fn the_fridge_geometry_is_defined_once() {
    let home = src("fridge/location.rs");
    let mut found = Vec::new();
    for file in sources(&src("")) {
        if file == home || file.ends_with("tests.rs") {
            continue;
        }
        for (i, line) in code(&file).lines().enumerate() {
            let code_part = line.split("//").next().unwrap_or("");
            if code_part.contains("0.33") || code_part.contains("0.66") {
                found.push(format!("{}:{}: {}", file.display(), i + 1, line.trim()));
            }
        }
    }
    assert!(found.is_empty(), "shelf floors written outside fridge/location.rs:\n{}", found.join("\n"));
}
