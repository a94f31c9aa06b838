//! Demonstrations from fallible people (issue 26): a case whose demonstrations no rule fully
//! explains is learned, not refused, and the transcript names the placement taken for a slip;
//! `--demo-slip 0` takes demonstrations as infallible again. Cases come from the generator's
//! `robustness` profile, written by the binary into a temporary folder.

use std::path::{Path, PathBuf};

use apricot::dataset::{self, Case};
use apricot::fridge::Home;
use apricot::preference::reward;

use crate::common::binary::run;
use crate::common::temp::temp_dir;

/// The robustness profile's cases (`per_group` of each of its five groups, in group order).
fn robustness(dir: &Path, seed: u64, per_group: usize) -> (PathBuf, Vec<Case>) {
    let path = dir.join("robustness.json");
    let (ok, _, err) = run(
        dir,
        &[
            "dataset",
            "generate",
            "--profile",
            "robustness",
            "--seed",
            &seed.to_string(),
            "--per-group",
            &per_group.to_string(),
            "--out",
            path.to_str().unwrap(),
        ],
        "",
    );
    assert!(ok, "{err}");
    let cases = dataset::load(&path, Home::paper()).unwrap();
    (path, cases)
}

/// The objects of `case`'s demonstrations put where its ground truth does not allow.
fn slipped(case: &Case) -> Vec<String> {
    let home = Home::paper();
    let truth = case.ground_truth(home).unwrap();
    let mut out = Vec::new();
    for d in &case.demonstrations {
        let plan = d.as_plan(home).unwrap();
        for (action, verdict) in plan.actions.iter().zip(reward::judge(home, &truth, &d.initial, &plan)) {
            if verdict == Some(false) {
                out.push(home.name(action.object).to_string());
            }
        }
    }
    out
}

/// A case of the benchmark's specific-location group with one slip made by hand: the first
/// object the first demonstration puts away moves to an empty half-shelf that shares no shelf
/// or side with its own, so that no rule of the language explains every placement. The case, the
/// slipped object and where it went, in words.
fn hand_slipped(dir: &Path) -> (PathBuf, String, String) {
    let source = dir.join("benchmark.json");
    let (ok, _, err) =
        run(dir, &["dataset", "generate", "--seed", "3", "--per-group", "4", "--out", source.to_str().unwrap()], "");
    assert!(ok, "{err}");
    let all: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&source).unwrap()).unwrap();
    let home = Home::paper();
    for id in 0..4 {
        let mut case = all[id.to_string()].clone();
        let demo = &mut case["demonstrations"][0];
        let object = demo["objects_to_put_away"][0].as_str().unwrap().to_string();
        let final_state = demo["final_state"].as_object_mut().unwrap();
        let (from, index) = final_state
            .iter()
            .find_map(|(place, items)| {
                let i = items.as_array()?.iter().position(|it| it[0] == object.as_str())?;
                Some((place.clone(), i))
            })
            .unwrap();
        let from_place = home.places().find(|&l| home.place_name(l) == from).unwrap();
        // No shelf or side holds both, so no general location explains the two.
        let apart = |l| {
            !home
                .layout
                .groups()
                .any(|g| home.layout.group(g).members.contains(l) && home.layout.group(g).members.contains(from_place))
        };
        let empty = |name: &str| final_state.get(name).and_then(|v| v.as_array()).is_none_or(|v| v.is_empty());
        let Some(to) = home.places().find(|&l| apart(l) && empty(home.place_name(l))) else {
            continue;
        };
        let (x, y) = (home.layout.place(to).left, home.layout.place(to).floor);
        final_state.get_mut(&from).unwrap().as_array_mut().unwrap().remove(index);
        final_state.insert(home.place_name(to).to_string(), serde_json::json!([[object, [x, y]]]));
        let path = dir.join("slipped.json");
        std::fs::write(&path, serde_json::json!({ "0": case }).to_string()).unwrap();
        return (path, object, home.place_words(to));
    }
    panic!("no case of seed 3 has an empty half-shelf to slip to");
}

#[test]
fn a_case_no_rule_fully_explains_is_learned_and_the_transcript_names_the_slip() {
    let dir = temp_dir("slips");
    let (path, object, to) = hand_slipped(&dir);
    let spec = format!("{}:0", path.display());
    let (ok, out, err) = run(&dir, &["learn", "--case", &spec], "");
    assert!(ok, "{err}");
    let slips: Vec<&str> = out.lines().filter(|l| l.starts_with("suspected slip: ")).collect();
    let named = format!("demonstration 1 put the {object} on the {to}");
    assert!(slips.len() == 1 && slips[0].contains(&named), "the transcript does not name {named}:\n{out}");
    assert!(out.contains("(correct)"), "{out}");
    // Taken as infallible, the demonstrations are explained by some rule in full (here one
    // that puts the category next to another) or the case is refused: no slip is named.
    let (ok, out, err) = run(&dir, &["learn", "--case", &spec, "--demo-slip", "0"], "");
    assert!(!out.contains("suspected slip"), "{out}");
    assert!(ok || err.contains("explains the demonstrations"), "{err}");
}

#[test]
fn the_benchmark_refuses_no_case_with_slips_and_records_them() {
    let dir = temp_dir("slips");
    let (path, cases) = robustness(&dir, 9, 4);
    assert!(cases.iter().any(|c| !slipped(c).is_empty()), "the profile draws slips");
    let out_file = dir.join("results.json");
    let (ok, out, err) = run(
        &dir,
        &["bench", "--dataset", path.to_str().unwrap(), "--methods", "apricot", "--out", out_file.to_str().unwrap()],
        "",
    );
    assert!(ok, "{err}\n{out}");
    let results: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out_file).unwrap()).unwrap();
    let records = results["methods"]["apricot"]["cases"].as_array().unwrap();
    assert_eq!(records.len(), cases.len(), "every case has a record: none refused");
    // A recorded slip is one of the demonstration's own placements, at the place it shows.
    for (record, case) in records.iter().zip(&cases) {
        for slip in record["slips"].as_array().into_iter().flatten() {
            let d = &case.demonstrations[slip["demonstration"].as_u64().unwrap() as usize];
            let step = slip["step"].as_u64().unwrap() as usize;
            let object = Home::paper().name(d.objects_to_put_away[step]);
            assert_eq!(slip["object"].as_str(), Some(object), "case {}: {slip}", case.id);
        }
    }
    let recorded = records.iter().filter(|r| r["slips"].as_array().is_some_and(|s| !s.is_empty())).count();
    assert!(recorded > 0, "no case of the slip groups has a slip recorded");
}
