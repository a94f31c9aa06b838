//! Any fridge, any groceries, from the command line: a case file names its world (a bundled
//! fridge, or a layout and a catalog file beside it) so later commands need no flag, `--fridge`
//! and `--catalog` name one, and a world that cannot be used is refused with the file named.

use std::path::Path;

use apricot::fridge::{Home, WorldName};

use crate::common::binary::run;
use crate::common::temp::temp_dir;

/// A layout of one shelf over one drawer, in metres.
const SMALL_LAYOUT: &str = r#"name = "small"
metres_per_unit = 1.0
[[place]]
name = "upper shelf"
kind = "shelf"
x = [0.0, 0.5]
floor = 0.35
height = 0.3
depth = 0.4
[[place]]
name = "lower drawer"
kind = "drawer"
x = [0.0, 0.5]
floor = 0.0
height = 0.3
depth = 0.4
[[group]]
name = "inside"
places = ["upper shelf", "lower drawer"]
"#;

/// Two categories with an attribute each, and enough objects to fill the fridge.
fn small_catalog() -> String {
    let mut tsv = String::from(
        "category\tpickles\nattribute\tsweet pickles\tof=pickles\ncategory\tspreads\nattribute\tnut butters\tof=spreads\n",
    );
    tsv.push_str("name\tcategory\tsubcategory\twidth\theight\n");
    for i in 0..6 {
        tsv.push_str(&format!("dill jar {i}\tpickles\t\t0.06\t0.12\n"));
        tsv.push_str(&format!("bread and butter jar {i}\tpickles\tsweet pickles\t0.06\t0.12\n"));
        tsv.push_str(&format!("peanut butter {i}\tspreads\tnut butters\t0.07\t0.1\n"));
        tsv.push_str(&format!("jam {i}\tspreads\t\t0.06\t0.1\n"));
    }
    tsv
}

#[test]
fn a_generated_case_names_its_bundled_fridge_and_later_commands_need_no_flag() {
    let dir = temp_dir("any-fridge");
    let args = ["dataset", "generate", "--profile", "households", "--fridge", "top-freezer"];
    let (ok, _, err) = run(&dir, &[&args[..], &["--seed", "3", "--per-group", "1", "--out", "tf.json"]].concat(), "");
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(dir.join("tf.json")).unwrap();
    assert!(text.contains("\"fridge\": \"top-freezer\""), "the file names its fridge");
    let named = apricot::dataset::format::named_world(&dir.join("tf.json")).unwrap();
    assert_eq!(named, WorldName { fridge: Some("top-freezer".into()), catalog: None });
    let home = Home::bundled("top-freezer").unwrap();
    let cases = apricot::dataset::load(&dir.join("tf.json"), home).unwrap();
    assert_eq!(cases.len(), 5);
    // Without a flag the case is read in its own fridge: its plan names the fridge's places.
    let (ok, out, err) = run(&dir, &["learn", "--case", "tf.json:0"], "");
    assert!(ok, "{err}");
    let planned: Vec<&str> = out.lines().filter(|l| l.trim_start().starts_with("pickandplace(")).collect();
    assert!(!planned.is_empty(), "{out}");
    assert!(
        planned.iter().all(|l| home.places().any(|p| l.contains(home.place_name(p)))
            || l.contains(home.group_name(apricot::fridge::GeneralLocation(0)))),
        "{out}"
    );
    // The paper's fridge does not know those places.
    let (ok, _, err) = run(&dir, &["learn", "--case", "tf.json:0", "--fridge", "paper"], "");
    assert!(!ok && err.contains("tf.json: case 0"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_fridge_of_your_own_with_its_catalog_generates_learns_and_is_named_relative_to_the_file() {
    let dir = temp_dir("any-fridge");
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    // A household's own files: the bundled top-freezer's, renamed.
    std::fs::copy(assets.join("fridges/top-freezer.toml"), dir.join("mine.toml")).unwrap();
    std::fs::copy(assets.join("catalogs/groceries.tsv"), dir.join("mine.tsv")).unwrap();
    std::fs::create_dir_all(dir.join("out")).unwrap();
    let args = ["dataset", "generate", "--fridge", "mine.toml", "--catalog", "mine.tsv", "--out", "out/cases.json"];
    let (ok, _, err) = run(&dir, &[&args[..], &["--profile", "households", "--per-group", "1"]].concat(), "");
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(dir.join("out/cases.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let first = json.as_object().unwrap().values().next().unwrap();
    let (fridge, catalog) =
        (Path::new(first["fridge"].as_str().unwrap()), Path::new(first["catalog"].as_str().unwrap()));
    assert!(fridge.ends_with("mine.toml") && catalog.ends_with("mine.tsv"), "{first}");
    // Read from the case file's own folder, with no flag.
    let (ok, out, err) = run(&dir.join("out"), &["learn", "--case", "cases.json"], "");
    assert!(ok, "{err}");
    assert!(out.contains("judged against the ground truth"), "{out}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_bundled_fridge_without_a_case_runs_on_its_bundled_cases() {
    let dir = temp_dir("any-fridge");
    let (ok, out, err) = run(&dir, &["learn", "--fridge", "french-door", "--max-questions", "1"], "");
    assert!(ok, "{err}");
    assert!(out.contains("judged against the ground truth"), "{out}");
    std::fs::write(dir.join("small.toml"), SMALL_LAYOUT).unwrap();
    std::fs::write(dir.join("small.tsv"), small_catalog()).unwrap();
    let (ok, _, err) = run(&dir, &["learn", "--fridge", "small.toml", "--catalog", "small.tsv"], "");
    assert!(!ok && err.contains("has no bundled cases: name one with --case FILE"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_planner_dataset_and_benchmark_run_on_a_household_fridge() {
    let dir = temp_dir("any-fridge");
    let args = ["dataset", "generate", "--planner", "--fridge", "top-freezer", "--per-level", "2", "--out", "pl.json"];
    let (ok, _, err) = run(&dir, &args, "");
    assert!(ok, "{err}");
    let (ok, out, err) = run(&dir, &["bench", "planner", "--dataset", "pl.json", "--out", "pl.results.json"], "");
    assert!(ok, "{err}");
    let complete = out.lines().find(|l| l.starts_with("complete") && l.contains(" all ")).unwrap_or_default();
    assert!(complete.contains("100.0%"), "every placement of the complete planner fits:\n{out}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_world_that_cannot_be_used_is_refused_naming_the_file() {
    let dir = temp_dir("any-fridge");
    let (ok, _, err) = run(&dir, &["learn", "--fridge", "no-such-fridge.toml"], "");
    assert!(!ok && err.contains("no-such-fridge.toml") && err.contains("top-freezer"), "{err}");
    std::fs::write(dir.join("small.toml"), SMALL_LAYOUT).unwrap();
    let (ok, _, err) = run(&dir, &["learn", "--fridge", "small.toml"], "");
    assert!(!ok && err.contains("small.toml: a fridge of your own needs its catalog"), "{err}");
    std::fs::write(dir.join("bad.toml"), SMALL_LAYOUT.replace("floor = 0.0", "floor = 0.2")).unwrap();
    std::fs::write(dir.join("small.tsv"), small_catalog()).unwrap();
    let (ok, _, err) = run(&dir, &["learn", "--fridge", "bad.toml", "--catalog", "small.tsv"], "");
    assert!(!ok && err.contains("bad.toml: place 'lower drawer': it overlaps place 'upper shelf'"), "{err}");
    // Two cases of one file that name different worlds.
    let case =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/benchmark-seed1.json")).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&case).unwrap();
    json["0"]["fridge"] = "top-freezer".into();
    std::fs::write(dir.join("mixed.json"), json.to_string()).unwrap();
    let (ok, _, err) = run(&dir, &["learn", "--case", "mixed.json:1"], "");
    assert!(!ok && err.contains("mixed.json") && err.contains("share one world"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
