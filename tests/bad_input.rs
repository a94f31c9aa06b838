//! Every kind of bad input gives one clear line naming the file, the case id and the field (or
//! the step), from the library and from the binary, with a non-zero exit and never a panic.

use std::path::{Path, PathBuf};
use std::process::Command;

use apricot::dataset::{self, format::split_case_spec};
use apricot::fridge::Home;
use serde_json::{Value, json};

use crate::common::cases;
use crate::common::temp;
use cases::good_case;

fn temp_dir() -> PathBuf {
    temp::temp_dir("bad-input")
}

/// A written file; its folder is removed when this is dropped.
struct Written(PathBuf);

impl std::ops::Deref for Written {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Written {
    fn drop(&mut self) {
        if let Some(dir) = self.0.parent() {
            let _ = std::fs::remove_dir_all(dir);
        }
    }
}

/// Writes `text` to a fresh folder; returns the file and its name as messages show it.
fn write(name: &str, text: &str) -> (Written, String) {
    let path = temp_dir().join(name);
    std::fs::write(&path, text).unwrap();
    let shown = path.display().to_string();
    (Written(path), shown)
}

/// Writes `{"7": case}` after `edit` changes the good case.
fn write_case(name: &str, edit: impl FnOnce(&mut Value)) -> (Written, String) {
    let mut case = good_case();
    edit(&mut case);
    write(name, &json!({ "7": case }).to_string())
}

fn load_error(path: &Path) -> String {
    match dataset::load(path, Home::paper()) {
        Ok(cases) => {
            panic!("{} loaded {}; expected an error", path.display(), apricot::words::count(cases.len(), "case"))
        }
        Err(e) => e.to_string(),
    }
}

/// Runs the binary and returns its stderr, after checking the failure is one `error:` line
/// with a non-zero exit and no panic.
fn run_fails(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_apricot")).args(args).output().expect("run apricot");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!out.status.success(), "apricot {args:?} succeeded; stderr: {stderr}");
    assert_eq!(out.status.code(), Some(1), "apricot {args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "apricot {args:?} panicked: {stderr}");
    let line = stderr.trim_end();
    assert!(!line.contains('\n'), "apricot {args:?}: more than one line on stderr: {stderr}");
    assert!(line.starts_with("error: "), "apricot {args:?}: {stderr}");
    line.to_string()
}

fn spec(file: &str, id: &str) -> String {
    format!("{file}:{id}")
}

#[test]
fn the_good_case_loads() {
    let (path, file) = write_case("good.json", |_| {});
    let cases = dataset::load(&path, Home::paper()).unwrap();
    assert_eq!(cases.len(), 1);
    assert_eq!(cases[0].id, "7");
    assert_eq!(dataset::load_case(&spec(&file, "7"), Home::paper()).unwrap().id, "7");
    assert_eq!(dataset::load_case(&file, Home::paper()).unwrap().id, "7");
}

#[test]
fn an_empty_scenario_is_legal() {
    let (path, _) = write_case("empty-scenario.json", |c| c["scenarios"][0]["objects_to_put_away"] = json!([]));
    let cases = dataset::load(&path, Home::paper()).unwrap();
    assert!(cases[0].scenarios[0].objects_to_put_away.is_empty());
}

// ---- the file and its top level ----

#[test]
fn malformed_json_names_the_file_and_serdes_line_and_column() {
    let (path, file) = write("malformed.json", "{\"7\": {\"type\": \"specific_location\",\n  \"gt_preference\": }");
    assert_eq!(load_error(&path), format!("{file}: malformed JSON: expected value at line 2 column 20"));
    let err = run_fails(&["bench", "--dataset", &file]);
    assert_eq!(err, format!("error: {file}: malformed JSON: expected value at line 2 column 20"));
}

#[test]
fn the_top_level_must_be_an_object() {
    let (path, file) = write("top-list.json", "[1, 2]");
    assert_eq!(load_error(&path), format!("{file}: the top level must be an object keyed by case id"));
}

#[test]
fn a_case_must_be_an_object() {
    let (path, file) = write("case-list.json", r#"{"7": [1]}"#);
    assert_eq!(
        load_error(&path),
        format!(
            "{file}: case 7: expected an object with demonstrations and scenarios (and optionally type, group and gt_preference), found a list"
        )
    );
}

#[test]
fn a_case_id_must_not_be_empty() {
    let (path, file) = write("empty-id.json", &json!({ "": good_case() }).to_string());
    assert_eq!(load_error(&path), format!("{file}: a case has an empty id"));
}

#[test]
fn a_missing_file_is_named() {
    let dir = Written(temp_dir().join("absent.json"));
    let path = dir.to_path_buf();
    let file = path.display().to_string();
    let err = load_error(&path);
    assert!(err.starts_with(&format!("{file}: cannot read: ")), "{err}");
    assert!(err.contains("No such file"), "{err}");
    let line = run_fails(&["learn", "--case", &spec(&file, "7"), "--user", "oracle"]);
    assert!(line.starts_with(&format!("error: {file}: cannot read: ")), "{line}");
    // The reason appears once, not once more from the error's source chain.
    assert_eq!(line.matches("No such file").count(), 1, "{line}");
    run_fails(&["bench", "--dataset", &file]);
}

// ---- fields of a case ----

#[test]
fn a_missing_field_is_named_with_its_path() {
    let (path, file) = write_case("missing-initial.json", |c| {
        c["scenarios"][0].as_object_mut().unwrap().remove("initial_state");
    });
    assert_eq!(load_error(&path), format!("{file}: case 7: scenarios[0].initial_state: missing field"));
    let line = run_fails(&["learn", "--case", &spec(&file, "7"), "--user", "oracle"]);
    assert_eq!(line, format!("error: {file}: case 7: scenarios[0].initial_state: missing field"));

    let (path, file) = write_case("missing-demonstrations.json", |c| {
        c.as_object_mut().unwrap().remove("demonstrations");
    });
    assert_eq!(load_error(&path), format!("{file}: case 7: demonstrations: missing field"));
}

#[test]
fn a_wrong_type_is_named_with_what_was_found() {
    let (path, file) = write_case("demos-object.json", |c| c["demonstrations"] = json!({}));
    assert_eq!(load_error(&path), format!("{file}: case 7: demonstrations: expected a list, found an object"));
    let line = run_fails(&["bench", "--dataset", &file]);
    assert_eq!(line, format!("error: {file}: case 7: demonstrations: expected a list, found an object"));

    let (path, file) = write_case("gt-number.json", |c| c["gt_preference"] = json!(3));
    assert_eq!(load_error(&path), format!("{file}: case 7: gt_preference: expected a string, found a number"));

    let (path, file) = write_case("demo-string.json", |c| c["demonstrations"][1] = json!("a demonstration"));
    assert_eq!(load_error(&path), format!("{file}: case 7: demonstrations[1]: expected an object, found a string"));

    let (path, file) = write_case("state-list.json", |c| c["scenarios"][0]["initial_state"] = json!([]));
    assert_eq!(
        load_error(&path),
        format!("{file}: case 7: scenarios[0].initial_state: expected an object keyed by location, found a list")
    );
}

#[test]
fn an_unknown_object_name_is_named() {
    let (path, file) =
        write_case("durian.json", |c| c["demonstrations"][1]["objects_to_put_away"][0] = json!("durian"));
    let expected = format!(
        "{file}: case 7: demonstrations[1].objects_to_put_away[0]: unknown object 'durian' (not in the builtin catalog; add it with --catalog FILE)"
    );
    assert_eq!(load_error(&path), expected);
    assert_eq!(run_fails(&["learn", "--case", &spec(&file, "7"), "--user", "oracle"]), format!("error: {expected}"));

    let (path, file) = write_case("durian-in-state.json", |c| {
        c["scenarios"][0]["initial_state"]["left side of top shelf"][0][0] = json!("durian");
    });
    assert_eq!(
        load_error(&path),
        format!(
            "{file}: case 7: scenarios[0].initial_state.left side of top shelf[0]: unknown object 'durian' (not in the builtin catalog; add it with --catalog FILE)"
        )
    );

    let (path, file) = write_case("scenario-number.json", |c| c["scenarios"][0]["objects_to_put_away"][1] = json!(5));
    assert_eq!(
        load_error(&path),
        format!("{file}: case 7: scenarios[0].objects_to_put_away[1]: expected a string, found a number")
    );
}

#[test]
fn an_unknown_location_name_is_named() {
    let (path, file) = write_case("freezer.json", |c| c["scenarios"][0]["initial_state"]["freezer"] = json!([]));
    let expected = format!("{file}: case 7: scenarios[0].initial_state.freezer: unknown location 'freezer'");
    assert_eq!(load_error(&path), expected);
    assert_eq!(run_fails(&["bench", "--dataset", &file]), format!("error: {expected}"));
}

#[test]
fn a_bad_position_is_named() {
    let at = "scenarios[0].initial_state.left side of top shelf[0]";
    let cases: [(&str, Value, String); 5] = [
        ("one-coordinate.json", json!(["carrot", [0.3]]), "expected a position [x, y]".into()),
        ("no-position.json", json!(["carrot"]), "expected [name, [x, y]]".into()),
        (
            "string-coordinate.json",
            json!(["carrot", ["0.3", 0.66]]),
            "position coordinates must be numbers, found a string".into(),
        ),
        ("outside.json", json!(["carrot", [1.5, 0.66]]), "x = 1.5 is outside the fridge (0 to 1)".into()),
        (
            "wrong-floor.json",
            json!(["carrot", [0.3, 0.33]]),
            "y = 0.33 is not the floor of the left side of top shelf (0.66)".into(),
        ),
    ];
    for (name, item, reason) in cases {
        let (path, file) = write_case(name, |c| c["scenarios"][0]["initial_state"]["left side of top shelf"][0] = item);
        assert_eq!(load_error(&path), format!("{file}: case 7: {at}: {reason}"), "{name}");
    }
    let (_written, file) = write_case("wrong-floor-bin.json", |c| {
        c["scenarios"][0]["initial_state"]["left side of top shelf"][0] = json!(["carrot", [0.3, 0.0]]);
    });
    let line = run_fails(&["learn", "--case", &file, "--user", "oracle"]);
    assert_eq!(
        line,
        format!("error: {file}: case 7: {at}: y = 0 is not the floor of the left side of top shelf (0.66)")
    );
}

#[test]
fn a_case_type_the_spec_does_not_name_labels_the_case_instead_of_refusing_it() {
    let (path, _file) = write_case("fancy.json", |c| c["type"] = json!("fancy"));
    let cases = dataset::load(&path, Home::paper()).unwrap();
    assert_eq!((cases[0].kind, cases[0].group_name()), (None, "fancy"));
    let (path, _file) = write_case("fancy-grouped.json", |c| {
        c["type"] = json!("fancy");
        c["group"] = json!("mixed_kinds");
    });
    let cases = dataset::load(&path, Home::paper()).unwrap();
    assert_eq!(cases[0].group_name(), "mixed_kinds");
}

#[test]
fn a_case_needs_scenarios_and_demonstrations() {
    let (path, file) = write_case("no-scenarios.json", |c| c["scenarios"] = json!([]));
    assert_eq!(load_error(&path), format!("{file}: case 7: scenarios: a case needs at least one scenario"));

    let (path, file) = write_case("no-demos.json", |c| c["demonstrations"] = json!([]));
    let expected = format!("{file}: case 7: demonstrations: a case needs at least one demonstration");
    assert_eq!(load_error(&path), expected);
    assert_eq!(run_fails(&["bench", "--dataset", &file, "--methods", "non-interactive"]), format!("error: {expected}"));
}

// ---- impossible demonstrations ----

#[test]
fn a_put_away_object_the_final_state_does_not_show() {
    let (path, file) = write_case("no-corn.json", |c| {
        c["demonstrations"][1]["final_state"].as_object_mut().unwrap().remove("left side of top shelf");
    });
    let expected = format!(
        "{file}: case 7: demonstrations[1].final_state: 'corn' is put away but the final state does not show it"
    );
    assert_eq!(load_error(&path), expected);
    assert_eq!(run_fails(&["learn", "--case", &spec(&file, "7"), "--user", "oracle"]), format!("error: {expected}"));

    // Put away twice but shown once.
    let (path, file) = write_case("mango-twice.json", |c| {
        c["demonstrations"][0]["objects_to_put_away"] = json!(["mango", "coke bottle", "mango"])
    });
    assert_eq!(
        load_error(&path),
        format!(
            "{file}: case 7: demonstrations[0].final_state: 'mango' is put away but the final state does not show it"
        )
    );
}

#[test]
fn a_final_state_that_lost_an_initial_object() {
    let (path, file) = write_case("no-butter.json", |c| {
        c["demonstrations"][0]["final_state"].as_object_mut().unwrap().remove("left side of middle shelf");
    });
    let expected = format!(
        "{file}: case 7: demonstrations[0].final_state: 'butter' was on the left side of middle shelf in the initial state but the final state does not show it there"
    );
    assert_eq!(load_error(&path), expected);
    assert_eq!(run_fails(&["bench", "--dataset", &file]), format!("error: {expected}"));

    // Moved rather than lost: still not where the initial state had it.
    let (path, file) = write_case("butter-moved.json", |c| {
        let fin = c["demonstrations"][0]["final_state"].as_object_mut().unwrap();
        fin.remove("left side of middle shelf");
        fin.insert("left side of bottom shelf".into(), json!([["butter", [0.2, 0.0]]]));
    });
    assert_eq!(
        load_error(&path),
        format!(
            "{file}: case 7: demonstrations[0].final_state: 'butter' was on the left side of middle shelf in the initial state but the final state does not show it there"
        )
    );
}

#[test]
fn a_final_state_object_from_nowhere() {
    let (path, file) = write_case("extra-pear.json", |c| {
        c["demonstrations"][0]["final_state"]["right side of top shelf"] = json!([["pear", [0.6, 0.66]]]);
    });
    assert_eq!(
        load_error(&path),
        format!(
            "{file}: case 7: demonstrations[0].final_state: 'pear' on the right side of top shelf is neither in the initial state nor among objects_to_put_away"
        )
    );
}

// ---- the ground truth ----

#[test]
fn an_unreadable_ground_truth_is_named() {
    let (path, file) = write_case("bad-gt.json", |c| c["gt_preference"] = json!("I want fruits in the freezer."));
    let expected = format!(
        "{file}: case 7: gt_preference: cannot read the clause 'fruits in the freezer': 'freezer' is not a location"
    );
    assert_eq!(load_error(&path), expected);
    let with_id = spec(&file, "7");
    for args in [
        vec!["learn", "--case", &with_id, "--user", "oracle"],
        vec!["learn", "--case", &file, "--user", "coin"],
        vec!["bench", "--dataset", &file, "--methods", "non-interactive"],
    ] {
        assert_eq!(run_fails(&args), format!("error: {expected}"), "{args:?}");
    }
}

#[test]
fn an_incomplete_ground_truth_is_named() {
    let (path, file) = write_case("partial-gt.json", |c| c["gt_preference"] = json!("I want fruits on the top shelf."));
    assert_eq!(
        load_error(&path),
        format!(
            "{file}: case 7: gt_preference: gives no rule for vegetables, juice and soft drinks, dairy products, condiments (every category needs one)"
        )
    );
}

// ---- choosing a case: FILE:ID ----

#[test]
fn case_specs_split_at_the_last_colon() {
    assert_eq!(split_case_spec("data.json:7"), ("data.json", Some("7")));
    assert_eq!(split_case_spec("data.json"), ("data.json", None));
    assert_eq!(split_case_spec("dir:x/data.json"), ("dir:x/data.json", None));
    assert_eq!(split_case_spec("a:b.json:12"), ("a:b.json", Some("12")));
}

#[test]
fn an_unknown_case_id_is_named() {
    let (_written, file) = write_case("ids.json", |_| {});
    let err = dataset::load_case(&spec(&file, "99"), Home::paper()).unwrap_err().to_string();
    assert_eq!(err, format!("{file}: no case with id '99' (cases in the file: 7)"));
    assert_eq!(run_fails(&["learn", "--case", &spec(&file, "99"), "--user", "oracle"]), format!("error: {err}"));

    let err = dataset::load_case(&format!("{file}:"), Home::paper()).unwrap_err().to_string();
    assert_eq!(err, format!("{file}: no case id after ':' (use FILE or FILE:ID)"));

    let (_empty, empty) = write("no-cases.json", "{}");
    assert_eq!(
        dataset::load_case(&empty, Home::paper()).unwrap_err().to_string(),
        format!("{empty}: the dataset has no cases")
    );
}

#[test]
fn a_file_name_with_a_colon_still_loads() {
    let (_written, file) = write_case("cases:v2.json", |_| {});
    assert_eq!(dataset::load_case(&file, Home::paper()).unwrap().id, "7");
    assert_eq!(dataset::load_case(&spec(&file, "7"), Home::paper()).unwrap().id, "7");
}

// ---- command-line values ----

#[test]
fn a_bad_user_value_is_named() {
    let (_written, file) = write_case("user.json", |_| {});
    for user in ["noisy:2", "noisy:x", "bob"] {
        let line = run_fails(&["learn", "--case", &spec(&file, "7"), "--user", user]);
        assert!(line.starts_with("error: --user: "), "{line}");
        assert!(line.contains(&format!("'{user}'")), "{line}");
    }
}

#[test]
fn an_unknown_method_is_named() {
    let (_written, file) = write_case("methods.json", |_| {});
    let line = run_fails(&["bench", "--dataset", &file, "--methods", "apricot,telepathy"]);
    assert!(line.starts_with("error: unknown method 'telepathy' (known: apricot, "), "{line}");
    let line = run_fails(&["learn", "--case", &file, "--method", "telepathy"]);
    assert!(line.starts_with("error: unknown method 'telepathy' (known: apricot, "), "{line}");
}

#[test]
fn a_group_size_out_of_range_is_refused_before_anything_is_written() {
    let out = temp_dir().join("never.json");
    let out = out.to_str().unwrap();
    for (n, profile) in [("0", "benchmark"), ("1001", "households")] {
        let run = Command::new(env!("CARGO_BIN_EXE_apricot"))
            .args(["dataset", "generate", "--profile", profile, "--per-group", n, "--out", out])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success(), "{stderr}");
        assert!(stderr.contains("expected a whole number from 1 to 1000"), "{stderr}");
    }
    assert!(!Path::new(out).exists());
}

#[test]
fn a_scenario_out_of_range_is_named() {
    let (_written, file) = write_case("scenario.json", |_| {});
    let line = run_fails(&["learn", "--case", &spec(&file, "7"), "--scenario", "9", "--user", "oracle"]);
    assert!(line.starts_with(&format!("error: {file}")), "{line}");
    assert!(line.contains("case 7") && line.contains("scenario 9"), "{line}");
}

#[test]
fn a_bad_prior_file_names_the_file_and_the_structure() {
    let (file, path) = write(
        "prior.toml",
        "shared_location = 0.5\ndiscriminating = 0.2\n[[structure]]\nspecial = \"general\"\nweight = 1\n",
    );
    let err = run_fails(&["learn", "--user", "oracle", "--prior", &path]);
    assert!(err.contains("prior.toml") && err.contains("structure 1: count 0"), "{err}");
    drop(file);
    let (file, path) =
        write("prior2.toml", "shared_location = 0.5\n[[structure]]\nspecial = \"sometimes\"\nweight = 1\n");
    let err = run_fails(&["learn", "--user", "oracle", "--prior", &path]);
    assert!(err.contains("prior2.toml") && err.contains("sometimes"), "{err}");
    drop(file);
}

// ---- a person at the terminal ----

/// Runs `learn --user interactive` on the bundled case with `input` as standard input.
fn learn_interactively(input: &str) -> std::process::Output {
    use std::io::Write as _;
    let mut child = Command::new(env!("CARGO_BIN_EXE_apricot"))
        .args(["learn", "--user", "interactive"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
    child.wait_with_output().unwrap()
}

#[test]
fn the_end_of_the_input_stops_an_interactive_session_with_an_error() {
    for (input, asked) in [("", 1), ("n\n", 2)] {
        let out = learn_interactively(input);
        let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
        assert_eq!(out.status.code(), Some(1), "{input:?}: {stderr}");
        assert_eq!(
            stderr.trim_end(),
            format!(
                "error: standard input ended before question {asked} was answered: the session stops here, without a plan"
            )
        );
        // Nothing more is asked once the input has ended, and no plan is given.
        assert_eq!(stdout.matches("[y/n/s]").count(), asked, "{stdout}");
        assert!(!stdout.contains("skipped") && !stdout.contains("pickandplace"), "{stdout}");
    }
    // Answering every question still ends with a plan.
    let out = learn_interactively(&"y\n".repeat(20));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("pickandplace"));
}

// ---- empty datasets and output paths ----

#[test]
fn an_empty_dataset_is_an_error_for_every_command() {
    let (path, file) = write("empty.json", "{}");
    let expected = format!("error: {file}: the dataset has no cases");
    assert_eq!(load_error(&path), format!("{file}: the dataset has no cases"));
    for args in [
        vec!["bench", "--dataset", &file],
        vec!["bench", "planner", "--dataset", &file],
        vec!["bench-speed", "--dataset", &file],
        vec!["learn", "--case", &file],
        vec!["plan", "--case", &file],
        vec!["tui", "--plain", "--case", &file],
    ] {
        assert_eq!(run_fails(&args), expected, "{args:?}");
    }
}

/// An output path that cannot be written is named before any work is done (nothing printed),
/// and an existing file is not touched by the check.
#[test]
fn an_unwritable_output_path_fails_before_the_work() {
    let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/benchmark-seed1.json");
    let planner = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/planner-seed1.json");
    let dir = Written(temp_dir().join("x"));
    let folder = dir.parent().unwrap().display().to_string();
    for (args, out) in [
        (vec!["bench", "--dataset", shipped, "--out"], "/no/such/dir/r.json"),
        (vec!["bench", "planner", "--dataset", planner, "--out"], "/no/such/dir/p.json"),
        (vec!["dataset", "generate", "--out"], "/no/such/dir/c.json"),
        (vec!["dataset", "generate", "--planner", "--out"], "/no/such/dir/c.json"),
        (vec!["plan", "--png"], "/no/such/dir/plan.png"),
        (vec!["bench", "--dataset", shipped, "--out"], folder.as_str()),
    ] {
        let mut full = args.clone();
        full.push(out);
        let out_run = Command::new(env!("CARGO_BIN_EXE_apricot")).args(&full).output().unwrap();
        let stderr = String::from_utf8_lossy(&out_run.stderr);
        assert_eq!(out_run.status.code(), Some(1), "{full:?}: {stderr}");
        assert!(stderr.starts_with(&format!("error: {out}: cannot create: ")), "{full:?}: {stderr}");
        assert!(out_run.stdout.is_empty(), "{full:?} worked first: {}", String::from_utf8_lossy(&out_run.stdout));
    }
    // A writable path is checked without creating or changing anything (one that exists, to be
    // replaced, with --force).
    let (kept, kept_name) = write("kept.json", "old");
    let run = run_fails(&["bench", "--dataset", "/no/such/cases.json", "--out", &kept_name, "--force"]);
    assert!(run.contains("/no/such/cases.json"), "{run}");
    assert_eq!(std::fs::read_to_string(&*kept).unwrap(), "old");
    let fresh = dir.parent().unwrap().join("fresh.json");
    run_fails(&["bench", "--dataset", "/no/such/cases.json", "--out", fresh.to_str().unwrap()]);
    assert!(!fresh.exists());
}

// ---- counts in messages ----

#[test]
fn counts_in_messages_are_grammatical() {
    let (_written, file) = write_case("one-scenario.json", |_| {});
    let line = run_fails(&["learn", "--case", &spec(&file, "7"), "--scenario", "1"]);
    assert_eq!(line, format!("error: {file}:7: case 7 has 1 scenario, no scenario 1"));

    let run = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_apricot")).args(args).output().unwrap();
        assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8_lossy(&out.stdout).to_string()
    };
    // A conditional case of the shipped set, which asks more than one question.
    let text = run(&["learn", "--case", "assets/benchmark-seed1.json:80", "--max-questions", "1"]);
    assert!(text.contains("question limit reached after 1 question ("), "{text}");
    // The good case's scenario has one object standing in the fridge.
    let text = run(&["plan", "--case", &file]);
    assert!(text.contains("scenario 0, 1 object already in the fridge"), "{text}");

    let (_cloud, cloud) = write(
        "one.ply",
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n",
    );
    let text = run(&["scan", "--object", "apple", "--cloud", &cloud]);
    assert!(text.starts_with(&format!("1 point from {cloud}")), "{text}");
}

// ---- objects that overlap (spec §1) ----

#[test]
fn overlapping_objects_are_named_with_the_state_and_their_positions() {
    // The carrot (0.1 wide) at x = 0.3 and the corn at x = 0.35 share floor: they overlap.
    let (path, file) = write_case("overlap.json", |c| {
        c["scenarios"][0]["initial_state"]["left side of top shelf"] =
            json!([["carrot", [0.3, 0.66]], ["corn", [0.35, 0.66]]]);
    });
    let expected = format!(
        "{file}: case 7: scenarios[0].initial_state: 'carrot' at [0.3, 0.66] on the left side of top shelf and 'corn' at [0.35, 0.66] on the left side of top shelf overlap"
    );
    assert_eq!(load_error(&path), expected);
    assert_eq!(run_fails(&["learn", "--case", &file]), format!("error: {expected}"));

    // Across the half-shelves' split: the butter (0.2 wide) sticks out past x = 0.5.
    let (path, file) = write_case("overlap-split.json", |c| {
        let fin = &mut c["demonstrations"][0]["final_state"];
        fin["left side of middle shelf"] = json!([["butter", [0.35, 0.33]]]);
        fin["right side of middle shelf"] = json!([["mango", [0.5, 0.33]]]);
        c["demonstrations"][0]["initial_state"]["left side of middle shelf"] = json!([["butter", [0.35, 0.33]]]);
    });
    assert_eq!(
        load_error(&path),
        format!(
            "{file}: case 7: demonstrations[0].final_state: 'butter' at [0.35, 0.33] on the left side of middle shelf and 'mango' at [0.5, 0.33] on the right side of middle shelf overlap"
        )
    );
}

#[test]
fn touching_objects_and_objects_sticking_out_past_the_split_are_fine() {
    let (path, _) = write_case("touching.json", |c| {
        c["scenarios"][0]["initial_state"]["left side of top shelf"] =
            json!([["carrot", [0.3, 0.66]], ["corn", [0.4, 0.66]]]);
        // Sticking out of its half-shelf, touching the mango on the right (spec §1 allows it).
        let fin = &mut c["demonstrations"][0]["final_state"];
        fin["left side of middle shelf"] = json!([["butter", [0.35, 0.33]]]);
        fin["right side of middle shelf"] = json!([["mango", [0.55, 0.33]]]);
        c["demonstrations"][0]["initial_state"]["left side of middle shelf"] = json!([["butter", [0.35, 0.33]]]);
    });
    assert_eq!(dataset::load(&path, Home::paper()).unwrap().len(), 1);
}
