//! The operator's own objects (`--catalog FILE`): a new object makes a case that holds it load,
//! learn and plan through the real binary; without the file the error names the object, the
//! case and the flag; an override of a builtin object's size is what the loader's geometry and
//! the world model use; the console's journal keeps the catalog for `--resume`, and its settings
//! file may name one.

use std::path::{Path, PathBuf};

use crate::common::paper::*;
use apricot::dataset;
use apricot::fridge::Home;
use apricot::world::World;
use serde_json::{Value, json};

use crate::common::binary;
use crate::common::cases;
use crate::common::temp;
use binary::run;
use cases::good_case;

const HEADER: &str = "name\tcategory\tsubcategory\twidth\theight\n";
const KOMBUCHA: &str = "kombucha\tjuice and soft drinks\tsoft drinks\t0.1\t0.25\n";

/// The shared small case (id 7) with a kombucha put away in its first demonstration where it
/// had a coke bottle, and another kombucha and an apple to put away in its scenario.
fn kombucha_case() -> Value {
    let mut case = good_case();
    case["demonstrations"][0]["objects_to_put_away"][1] = json!("kombucha");
    case["demonstrations"][0]["final_state"]["right side of bottom shelf"][0][0] = json!("kombucha");
    case["scenarios"][0]["objects_to_put_away"] = json!(["kombucha", "apple", "ketchup"]);
    json!({ "7": case })
}

fn temp_dir() -> PathBuf {
    temp::temp_dir("own-catalog")
}

/// The catalog `rows` and the kombucha case, written into `dir`; (catalog, case) paths.
fn write_inputs(dir: &Path, rows: &str) -> (String, String) {
    let catalog = dir.join("my-objects.tsv");
    std::fs::write(&catalog, format!("{HEADER}{rows}")).unwrap();
    let case = dir.join("cases.json");
    std::fs::write(&case, kombucha_case().to_string()).unwrap();
    (catalog.display().to_string(), case.display().to_string())
}

#[test]
fn a_new_object_loads_and_the_binary_learns_and_plans_with_it() {
    let dir = temp_dir();
    let (catalog, case) = write_inputs(&dir, KOMBUCHA);
    let objects = Home::paper().with_catalog_file(Path::new(&catalog)).unwrap();
    let kombucha = objects.id("kombucha").unwrap();
    let info = objects.get(kombucha);
    assert_eq!((info.category, info.subcategory), (DRINKS, Some(SOFT_DRINKS)));
    let cases = dataset::load(Path::new(&case), &objects).unwrap();
    assert_eq!(cases[0].scenarios[0].objects_to_put_away[0], kombucha);
    // What is written names the object as the file does, and reads back equal.
    let written = dataset::format::to_json(&cases, &objects).to_string();
    assert!(written.contains("kombucha"));
    assert_eq!(dataset::format::parse("again.json", &written, &objects).unwrap(), cases);

    let spec = format!("{case}:7");
    let (ok, out, err) = run(&dir, &["learn", "--case", &spec, "--user", "oracle", "--catalog", &catalog], "");
    assert!(ok, "learn failed: {err}");
    assert!(out.contains("put away kombucha, apple, ketchup"), "{out}");
    assert!(out.contains("pickandplace(kombucha, right side of bottom shelf)"), "{out}");
    assert!(out.contains("(correct)"), "{out}");

    let (ok, out, err) = run(&dir, &["plan", "--case", &spec, "--catalog", &catalog], "");
    assert!(ok, "plan failed: {err}");
    let line = out.lines().find(|l| l.trim_start().starts_with("kombucha")).unwrap_or_else(|| panic!("{out}"));
    assert!(line.contains("right side of bottom shelf") && line.contains("(0.1 × 0.25)"), "{line}");
    assert!(out.contains("every object fits"), "{out}");

    // The benchmark judges it too.
    let (ok, out, err) = run(&dir, &["bench", "--dataset", &case, "--catalog", &catalog, "--methods", "apricot"], "");
    assert!(ok, "bench failed: {err}");
    assert!(out.contains("apricot"), "{out}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn without_the_catalog_the_error_names_the_object_the_case_and_the_flag() {
    let dir = temp_dir();
    let (catalog, case) = write_inputs(&dir, KOMBUCHA);
    let expected = format!(
        "{case}: case 7: demonstrations[0].objects_to_put_away[1]: unknown object 'kombucha' (not in the builtin catalog; add it with --catalog FILE)"
    );
    assert_eq!(dataset::load(Path::new(&case), Home::paper()).unwrap_err().to_string(), expected);
    for command in ["learn", "plan", "tui"] {
        let args: Vec<&str> = match command {
            "tui" => vec!["tui", "--plain", "--case", &case],
            other => vec![other, "--case", &case],
        };
        let (ok, _, err) = run(&dir, &args, "");
        assert!(!ok, "{command} should fail");
        assert_eq!(err.trim(), format!("error: {expected}"), "{command}");
    }
    let (ok, _, err) = run(&dir, &["bench", "--dataset", &case], "");
    assert!(!ok && err.contains(&expected), "{err}");

    // With a catalog that lacks it, the message points at that file.
    std::fs::write(&catalog, HEADER).unwrap();
    let (ok, _, err) = run(&dir, &["plan", "--case", &case, "--catalog", &catalog], "");
    assert!(!ok);
    assert!(
        err.contains(&format!(
            "unknown object 'kombucha' (not in the builtin catalog or {catalog}; add it to {catalog})"
        )),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_bad_catalog_row_is_named_with_its_file_line_and_column() {
    let dir = temp_dir();
    let (catalog, case) = write_inputs(&dir, &format!("{KOMBUCHA}kefir\tdairy\t\t0,1\t0.2\n"));
    for args in [
        vec!["learn", "--case", &case, "--catalog", &catalog],
        vec!["plan", "--case", &case, "--catalog", &catalog],
        vec!["bench", "--dataset", &case, "--catalog", &catalog],
        vec!["dataset", "generate", "--out", "out.json", "--catalog", &catalog],
    ] {
        let (ok, _, err) = run(&dir, &args, "");
        assert!(!ok, "{args:?}");
        assert_eq!(err.trim(), format!("error: catalog {catalog}: line 3, column 4 (width): '0,1' is not a number"));
    }
    let (ok, _, err) = run(&dir, &["plan", "--case", &case, "--catalog", "missing.tsv"], "");
    assert!(!ok && err.starts_with("error: catalog missing.tsv: cannot read"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_override_changes_a_builtin_objects_size_for_the_loader_and_the_world_model() {
    let dir = temp_dir();
    let (catalog, case) = write_inputs(&dir, &format!("{KOMBUCHA}apple\tfruits\t\t0.3\t0.1\n"));
    let objects = Home::paper().with_catalog_file(Path::new(&catalog)).unwrap();
    let apple = objects.id("apple").unwrap();
    assert_eq!(Home::paper().id("apple"), Some(apple), "an override keeps the object's id");
    assert_eq!(objects.get(apple).width, 0.3);

    // The world model stands the apple with its new width.
    let mut state = apricot::fridge::FridgeState::new();
    let at = MIDDLE_RIGHT;
    state.add(at, apricot::fridge::Item { object: apple, position: Some([0.55, 0.33]) });
    let world = World::from_state(&objects, &state).unwrap();
    assert_eq!(world.placed[0].rect.w, 0.3);
    let builtin_world = World::from_state(Home::paper(), &state).unwrap();
    assert_eq!(builtin_world.placed[0].rect.w, 0.1);

    // The loader's geometry too: apples 0.15 apart overlap once they are 0.3 wide.
    let mut two = kombucha_case();
    two["7"]["scenarios"][0]["initial_state"]["right side of middle shelf"] =
        json!([["apple", [0.55, 0.33]], ["apple", [0.7, 0.33]]]);
    let two_path = dir.join("two-apples.json");
    std::fs::write(&two_path, two.to_string()).unwrap();
    assert!(dataset::load(&two_path, Home::paper()).is_err(), "kombucha is unknown without the file");
    let err = dataset::load(&two_path, &objects).unwrap_err().to_string();
    assert!(
        err.contains("'apple' at [0.55, 0.33] on the right side of middle shelf and 'apple' at [0.7, 0.33]"),
        "{err}"
    );
    assert!(err.contains("overlap"), "{err}");

    // And the binary plans the apple with it.
    let (ok, out, err) = run(&dir, &["plan", "--case", &case, "--catalog", &catalog], "");
    assert!(ok, "plan failed: {err}");
    let line = out.lines().find(|l| l.trim_start().starts_with("apple ")).unwrap_or_else(|| panic!("{out}"));
    assert!(line.contains("(0.3 × 0.1)"), "{line}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_console_journal_keeps_the_catalog_for_resume_and_the_settings_may_name_one() {
    let dir = temp_dir();
    let (catalog, case) = write_inputs(&dir, KOMBUCHA);
    let journal = dir.join("journal.json").display().to_string();
    let spec = format!("{case}:7");
    let (ok, out, err) =
        run(&dir, &["tui", "--plain", "--case", &spec, "--catalog", &catalog, "--journal", &journal], "y\n");
    assert!(ok, "console failed: {err}\n{out}");
    assert!(out.contains("Q1:"), "{out}");
    let saved: Value = serde_json::from_str(&std::fs::read_to_string(&journal).unwrap()).unwrap();
    // The path is kept absolute (it already is here), so that a resume from elsewhere finds it.
    assert!(saved["engine"].as_array().unwrap().contains(&json!(["catalog", catalog])), "{saved}");
    assert_eq!(saved["answers"], json!(["yes"]));

    // Resumed without the flag, from another folder: the journal's catalog is used.
    let elsewhere = temp_dir();
    let (ok, out, err) = run(&elsewhere, &["tui", "--plain", "--resume", "--journal", &journal], "");
    assert!(ok, "resume failed: {err}\n{out}");
    assert!(out.contains("Q2:") || out.contains("accept the plan?"), "{out}");
    assert!(!err.contains("warning"), "{err}");
    // A --catalog given with --resume gives way to the journal's, and says so.
    let (ok, _, err) =
        run(&elsewhere, &["tui", "--plain", "--resume", "--journal", &journal, "--catalog", "other.tsv"], "");
    assert!(ok && err.contains("--resume takes the catalog from the journal; --catalog is ignored"), "{err}");

    // The settings file may name the catalog; the flag still wins over it.
    let config = dir.join("config.toml");
    std::fs::write(&config, format!("catalog = {:?}\n", catalog)).unwrap();
    let config = config.display().to_string();
    let other_journal = dir.join("other.json").display().to_string();
    let (ok, out, err) =
        run(&dir, &["tui", "--plain", "--case", &spec, "--config", &config, "--journal", &other_journal], "");
    assert!(ok, "console with a catalog in its settings failed: {err}\n{out}");
    let (ok, _, err) = run(
        &dir,
        &[
            "tui",
            "--plain",
            "--case",
            &spec,
            "--config",
            &config,
            "--catalog",
            "missing.tsv",
            "--journal",
            &other_journal,
        ],
        "",
    );
    assert!(!ok && err.contains("catalog missing.tsv: cannot read"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
    std::fs::remove_dir_all(&elsewhere).ok();
}

#[test]
fn a_generated_dataset_draws_the_operators_objects_and_reads_back_with_them() {
    let dir = temp_dir();
    let (catalog, _) = write_inputs(&dir, KOMBUCHA);
    let (ok, out, err) = run(
        &dir,
        &["dataset", "generate", "--seed", "3", "--per-group", "4", "--out", "mine.json", "--catalog", &catalog],
        "",
    );
    assert!(ok, "generate failed: {err}\n{out}");
    let text = std::fs::read_to_string(dir.join("mine.json")).unwrap();
    assert!(text.contains("kombucha"), "no case drew the new object");
    let objects = Home::paper().with_catalog_file(Path::new(&catalog)).unwrap();
    assert_eq!(dataset::format::parse("mine.json", &text, &objects).unwrap().len(), 20);
    std::fs::remove_dir_all(&dir).ok();
}
