//! A household's own case has no answer key: `type` and `gt_preference` are optional. Such a
//! case loads, learns from a person at the terminal, plans, and opens in the console; only the
//! benchmark, which must judge, refuses it and names it.

use std::path::{Path, PathBuf};

use apricot::dataset;
use apricot::fridge::Home;
use serde_json::Value;

use crate::common::binary;

fn run(args: &[&str], input: &str) -> (bool, String, String) {
    binary::run(&std::env::temp_dir(), args, input)
}

/// The shipped set's first case without its type and answer key, written to a temp file.
fn case_without_truth(name: &str) -> PathBuf {
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/benchmark-seed1.json");
    let all: Value = serde_json::from_str(&std::fs::read_to_string(shipped).unwrap()).unwrap();
    let mut case = all["0"].clone();
    let fields = case.as_object_mut().unwrap();
    fields.remove("type");
    fields.remove("gt_preference");
    let dir = std::env::temp_dir().join(format!("apricot-household-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, serde_json::json!({ "home": case }).to_string()).unwrap();
    path
}

#[test]
fn a_case_without_an_answer_key_loads_with_neither_field() {
    let home = apricot::fridge::Home::paper();
    let path = case_without_truth("load.json");
    let cases = dataset::load(&path, Home::paper()).unwrap();
    assert_eq!((cases[0].kind, cases[0].gt_preference.as_deref()), (None, None));
    assert_eq!(cases[0].group_name(), "unlabelled");
    let err = cases[0].ground_truth(home).unwrap_err().to_string();
    assert!(err.contains("case home has no gt_preference"), "{err}");
}

#[test]
fn learn_plan_and_the_console_work_without_an_answer_key() {
    let path = case_without_truth("use.json");
    let case = format!("{}:home", path.display());
    let answers = "y\n".repeat(12);
    let (ok, out, err) = run(&["learn", "--case", &case, "--user", "interactive"], &answers);
    assert!(ok, "learn failed: {err}");
    assert!(out.contains("preference: I want"), "{out}");
    assert!(out.contains("answer: yes (the engine gave it "), "each answer shows the chance it had: {out}");
    assert!(!out.contains("judged against the ground truth"), "{out}");

    let (ok, out, err) = run(&["plan", "--case", &case], "");
    assert!(ok, "plan failed: {err}");
    assert!(out.contains("case home (unlabelled)"), "{out}");

    let journal = path.with_extension("journal");
    let (ok, out, err) = run(&["tui", "--plain", "--case", &case, "--journal", journal.to_str().unwrap()], &answers);
    assert!(ok, "console failed: {err}\n{out}");
    assert!(out.contains('?'), "the console asked nothing: {out}");
}

#[test]
fn the_benchmark_refuses_a_case_without_an_answer_key_and_names_it() {
    let path = case_without_truth("bench.json");
    let (ok, _, err) = run(&["bench", "--dataset", path.to_str().unwrap()], "");
    assert!(!ok);
    assert!(err.contains("case home has no gt_preference"), "{err}");
    assert!(err.contains("bench.json"), "{err}");
}
