//! The layering `src/lib.rs` promises, checked on the source: data flows one way (the dataset
//! layer below the world model below the generators), the console, the command line, the
//! benchmarks and the language-model modules import one way only (no file on a circle of
//! imports, read by `imports`), and the benchmark fridge's geometry is written down in one place.

mod imports;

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

/// The modules where no file may be on a circle of imports: the console, the command line, the
/// benchmarks and the language-model back end and reasoner.
const ONE_WAY: [&str; 5] = ["tui", "cli", "bench", "llm", "reasoner::llm"];

/// Circles among the console's own files, there before this test: the rule holds for every
/// other file, and this list may only shrink (the test says when one is gone, or smaller, so
/// that it is taken off). It is empty: the editor's (`command`, `doc` taken out of `keys` and
/// `state`), the journal's (`Exchange` and the running plan's record moved), the panels'
/// (`view::pane`), the line console's (`tui::runner`) and the last, one state split over files
/// (what the keys mean moved to `tui::command`, the robot's closed loop to `tui::robot_loop`,
/// so `app` imports neither `keys` nor a file that holds `impl App`), are gone.
const CONSOLE_TANGLES: [&[&str]; 0] = [];

#[test]
fn the_faces_and_the_language_model_modules_import_one_way() {
    let graph = imports::Graph::of_crate(&src(""), &sources(&src("")), code);
    let watched = |m: &str| ONE_WAY.iter().any(|w| m == *w || m.strip_prefix(w).is_some_and(|r| r.starts_with("::")));
    let tangles: Vec<Vec<String>> = graph.tangles().into_iter().filter(|t| t.iter().any(|m| watched(m))).collect();
    let mut found = Vec::new();
    for tangle in &tangles {
        let known = CONSOLE_TANGLES.iter().find(|k| tangle.iter().all(|m| k.contains(&m.as_str())));
        match known {
            Some(k) if k.len() == tangle.len() => {}
            Some(k) => found.push(format!("{k:?} is down to {tangle:?}: take it off CONSOLE_TANGLES, or shrink it")),
            None => {
                let start = tangle.iter().find(|m| watched(m)).unwrap();
                let circle = graph.circle_through(start).unwrap_or_default().join(" -> ");
                found.push(format!("import circle: {circle} (all of it: {})", tangle.join(", ")));
            }
        }
    }
    for k in CONSOLE_TANGLES {
        if !tangles.iter().any(|t| t.iter().any(|m| k.contains(&m.as_str()))) {
            found.push(format!("{k:?} is no longer a circle: take it off CONSOLE_TANGLES"));
        }
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}

/// The reader behind the test above sees the ways a file names another (a `use` tree, a path in
/// the code, a module brought in by name, a re-export followed to its source), and not a comment,
/// a string, a visibility or a `pub use` of the module's own child.
#[test]
fn the_import_reader_sees_every_way_a_file_names_another() {
    let file = |module: &str, text: &str| {
        let path = if module.is_empty() { Vec::new() } else { module.split("::").map(String::from).collect() };
        (path, text.to_string())
    };
    let graph = imports::Graph::new(&[
        file("", "pub mod a;\npub mod b;\npub mod c;\npub mod d;"),
        file("a", "mod x;\nmod y;\npub use x::Thing;\npub(crate) use y::*;"),
        file("a::x", "pub struct Thing;\nfn f() { super::y::g() }"),
        file("a::y", "use crate::{b::{self, Q}, c as see};\npub fn g() { b::h(); }"),
        file(
            "b",
            "//! crate::c::Said in a comment\npub(in crate::c) fn h() { let _ = \"crate::c\"; }\n\
             use crate::a::Thing;",
        ),
        file("c", "pub fn k() {}"),
        file("d", "const C: char = '\"';\nfn m<'a>(_: &'a str) { crate::b::h(); crate::c::k(); }"),
    ]);
    assert_eq!(graph.imports_of("a"), Vec::<String>::new(), "a pub use of its own child is not an import");
    assert_eq!(graph.imports_of("a::x"), ["a::y"]);
    assert_eq!(graph.imports_of("a::y"), ["b", "c"]);
    assert_eq!(graph.imports_of("b"), ["a::x"], "through the re-export, never the comment, string or pub(in)");
    assert_eq!(graph.imports_of("d"), ["b", "c"], "after a character literal and a lifetime");
    assert_eq!(graph.tangles(), [["a::x", "a::y", "b"]]);
    assert_eq!(graph.circle_through("b").unwrap(), ["b", "a::x", "a::y", "b"]);
    assert_eq!(graph.circle_through("d"), None);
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
