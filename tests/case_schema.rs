//! `assets/case.schema.json` (JSON Schema, draft 2020-12) describes the case file: every shipped
//! dataset (the planner set too, whose cases add `level`), every case file under `tests/` and a
//! generated household case without `type` and `gt_preference` are valid; malformed files are
//! not, and the loader refuses each of them as well (but for a misspelt field, which it ignores).

use std::path::{Path, PathBuf};

use apricot::dataset;
use apricot::fridge::Home;
use apricot::generator as generate;
use serde_json::{Value, json};

use crate::common::cases;
use cases::good_case;

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn validator() -> jsonschema::Validator {
    let schema = read_json(&repo("assets/case.schema.json"));
    jsonschema::meta::validate(&schema).unwrap_or_else(|e| panic!("the schema breaks draft 2020-12: {e}"));
    assert_eq!(schema["$schema"], "https://json-schema.org/draft/2020-12/schema");
    jsonschema::validator_for(&schema).unwrap_or_else(|e| panic!("the schema does not compile: {e}"))
}

/// Every problem the schema finds, one line each, naming where in the file.
fn problems(validator: &jsonschema::Validator, value: &Value) -> Vec<String> {
    validator.iter_errors(value).map(|e| format!("{}: {e}", e.instance_path())).collect()
}

/// The JSON files below `dir`, at any depth.
fn json_files(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap().map(Result::unwrap) {
        let path = entry.path();
        if path.is_dir() {
            found.extend(json_files(&path));
        } else if path.extension().is_some_and(|e| e == "json") {
            found.push(path);
        }
    }
    found
}

#[test]
fn every_shipped_case_file_is_valid() {
    let validator = validator();
    let mut files: Vec<PathBuf> =
        ["assets/benchmark-seed1.json", "assets/households-seed1.json", "assets/planner-seed1.json"]
            .into_iter()
            .map(repo)
            .collect();
    files.extend(json_files(&repo("tests")));
    for file in files {
        let value = read_json(&file);
        assert_eq!(problems(&validator, &value), Vec::<String>::new(), "{}", file.display());
        // The loader agrees: what the schema passes here, it reads.
        dataset::load(&file, Home::paper()).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn a_generated_household_case_without_an_answer_key_is_valid() {
    let home = Home::paper();
    let mut cases = generate::generate(generate::Profile::Households, 5, 1, home).unwrap();
    for case in &mut cases {
        case.kind = None;
        case.gt_preference = None;
    }
    let value = dataset::format::to_json(&cases, home);
    let first = value.as_object().unwrap().values().next().unwrap();
    assert!(first.get("type").is_none() && first.get("gt_preference").is_none(), "{first}");
    assert_eq!(problems(&validator(), &value), Vec::<String>::new());
    assert_eq!(dataset::format::parse("generated.json", &value.to_string(), home).unwrap(), cases);
    // The smallest such file: one case, one demonstration, one scenario, no answer key.
    let minimal = json!({"kitchen": {
        "demonstrations": [{
            "objects_to_put_away": ["apple"],
            "initial_state": {},
            "final_state": {"right side of middle shelf": [["apple", [0.6, 0.33]]]}
        }],
        "scenarios": [{"objects_to_put_away": ["banana"], "initial_state": {}}]
    }});
    assert_eq!(problems(&validator(), &minimal), Vec::<String>::new());
    dataset::format::parse("minimal.json", &minimal.to_string(), home).unwrap();
}

#[test]
fn malformed_files_are_rejected_by_the_schema_and_by_the_loader() {
    let validator = validator();
    let home = Home::paper();
    let edited = |edit: &dyn Fn(&mut Value)| {
        let mut case = good_case();
        edit(&mut case);
        json!({ "7": case })
    };
    let cases: Vec<(&str, Value)> = vec![
        ("a list at the top", json!([good_case()])),
        ("no cases", json!({})),
        ("a blank id", json!({ " ": good_case() })),
        ("no demonstrations", edited(&|c| drop(c.as_object_mut().unwrap().remove("demonstrations")))),
        ("no scenario", edited(&|c| c["scenarios"] = json!([]))),
        ("a number for a type", edited(&|c| c["type"] = json!(5))),
        ("a number for an answer key", edited(&|c| c["gt_preference"] = json!(3))),
        ("an unknown location", edited(&|c| c["scenarios"][0]["initial_state"]["door"] = json!([]))),
        (
            "a position off its shelf floor",
            edited(&|c| c["scenarios"][0]["initial_state"]["left side of top shelf"][0][1] = json!([0.3, 0.33])),
        ),
        (
            "x outside the fridge",
            edited(&|c| c["scenarios"][0]["initial_state"]["left side of top shelf"][0][1] = json!([1.2, 0.66])),
        ),
        (
            "an item without its position",
            edited(&|c| c["scenarios"][0]["initial_state"]["left side of top shelf"][0] = json!(["carrot"])),
        ),
        ("a name that is a number", edited(&|c| c["scenarios"][0]["objects_to_put_away"][0] = json!(5))),
        (
            "a demonstration without its final state",
            edited(&|c| drop(c["demonstrations"][0].as_object_mut().unwrap().remove("final_state"))),
        ),
    ];
    for (what, value) in &cases {
        assert!(!problems(&validator, value).is_empty(), "the schema accepts {what}: {value}");
        assert!(dataset::format::parse("bad.json", &value.to_string(), home).is_err(), "the loader accepts {what}");
    }
    // A misspelt optional field: the loader ignores fields it does not know, the schema names it.
    let misspelt = edited(&|c| {
        let gt = c.as_object_mut().unwrap().remove("gt_preference").unwrap();
        c["gt_prefrence"] = gt;
    });
    let found = problems(&validator, &misspelt);
    assert!(found.iter().any(|p| p.contains("gt_prefrence")), "{found:?}");
    assert!(dataset::format::parse("misspelt.json", &misspelt.to_string(), home).is_ok());
    // Another generator's group name as the type: a label, valid for both.
    let foreign = edited(&|c| c["type"] = json!("mixed_kinds"));
    assert_eq!(problems(&validator, &foreign), Vec::<String>::new());
    assert!(dataset::format::parse("foreign.json", &foreign.to_string(), home).is_ok());
}
