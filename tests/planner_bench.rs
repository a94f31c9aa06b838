//! `apricot bench planner` on the shipped planner dataset, with feasibility re-checked here from
//! the written JSON alone: object sizes read straight from `assets/objects.tsv`, the fridge of
//! spec §1, and plain interval arithmetic (no code of the world model).

use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

use serde_json::Value;

fn sizes() -> HashMap<String, (f64, f64)> {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/objects.tsv")).unwrap();
    text.lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            Some((f.first()?.to_string(), (f.get(3)?.parse().ok()?, f.get(4)?.parse().ok()?)))
        })
        .collect()
}

/// (x, y, w, h) of every object in a scenario's initial state.
fn initial(case: &Value, sizes: &HashMap<String, (f64, f64)>) -> Vec<(f64, f64, f64, f64)> {
    let state = case["scenarios"][0]["initial_state"].as_object().unwrap();
    state
        .values()
        .flat_map(|items| items.as_array().unwrap().iter())
        .map(|item| {
            let (w, h) = sizes[item[0].as_str().unwrap()];
            (item[1][0].as_f64().unwrap(), item[1][1].as_f64().unwrap(), w, h)
        })
        .collect()
}

fn feasible(all: &[(f64, f64, f64, f64)]) -> Result<(), String> {
    for (i, a) in all.iter().enumerate() {
        let Some(top) =
            [(0.0, 0.33), (0.33, 0.66), (0.66, 1.0)].iter().find(|(floor, _)| (a.1 - floor).abs() < 1e-9).map(|f| f.1)
        else {
            return Err(format!("object {i} does not stand on a shelf floor: {a:?}"));
        };
        if a.0 < -1e-9 || a.0 + a.2 > 1.0 + 1e-9 || a.1 + a.3 > top + 1e-9 {
            return Err(format!("object {i} outside the fridge: {a:?}"));
        }
        for b in &all[i + 1..] {
            let same_floor = (a.1 - b.1).abs() < 1e-9;
            let overlap = a.0.max(b.0) < (a.0 + a.2).min(b.0 + b.2) - 1e-9;
            if same_floor && overlap {
                return Err(format!("{a:?} overlaps {b:?}"));
            }
        }
    }
    Ok(())
}

/// Runs `apricot bench planner` on the shipped set: its table and its JSON.
fn bench_planner(tag: &str) -> (String, Value) {
    let dataset = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/planner-seed1.json");
    let out = std::env::temp_dir().join(format!("apricot-planner-{tag}-{}.json", std::process::id()));
    let run = Command::new(env!("CARGO_BIN_EXE_apricot"))
        .args(["bench", "planner", "--dataset", dataset.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let results: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    std::fs::remove_file(&out).ok();
    (String::from_utf8_lossy(&run.stdout).to_string(), results)
}

#[test]
fn every_method_s_placements_are_really_collision_free_and_complete_places_everything() {
    let (table, results) = bench_planner("all");
    assert!(table.contains("hard") && table.contains("R = 1"), "{table}");
    // The console's planner is as good as the complete one wherever that places everything
    // where the preference allows.
    assert!(
        table.contains("the default planner places every object where the preference allows on 23 of those 23"),
        "{table}"
    );
    let dataset = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/planner-seed1.json");
    let cases: Value = serde_json::from_str(&std::fs::read_to_string(&dataset).unwrap()).unwrap();
    let sizes = sizes();
    for method in ["feasibility-only", "preference-only", "apricot", "complete", "default"] {
        let records = results["methods"][method]["cases"].as_array().unwrap_or_else(|| panic!("{method} missing"));
        assert_eq!(records.len(), 30, "{method}");
        for r in records {
            let id = r["id"].as_str().unwrap();
            let mut all = initial(&cases[id], &sizes);
            for p in r["placements"].as_array().unwrap() {
                let (w, h) = sizes[p["object"].as_str().unwrap()];
                assert_eq!((p["width"].as_f64().unwrap(), p["height"].as_f64().unwrap()), (w, h));
                let (x, y) = (p["x"].as_f64().unwrap(), p["y"].as_f64().unwrap());
                // The named half-shelf holds the whole object, on its floor.
                let location = p["location"].as_str().unwrap();
                let (left, floor) = half_shelf(location);
                assert!(
                    x >= left - 1e-9 && x + w <= left + 0.5 + 1e-9 && (y - floor).abs() < 1e-9,
                    "{method} case {id}: {p} is not inside the {location}"
                );
                all.push((x, y, w, h));
            }
            feasible(&all).unwrap_or_else(|e| panic!("{method} case {id}: {e}"));
            let put_away = cases[id]["scenarios"][0]["objects_to_put_away"].as_array().unwrap().len();
            assert_eq!(r["placements"].as_array().unwrap().len() + r["unplaced"].as_array().unwrap().len(), put_away);
            if method == "complete" || method == "default" {
                assert!(r["unplaced"].as_array().unwrap().is_empty(), "{method} left objects out in case {id}");
                // Easy and medium scenarios are made to have a fitting R = 1 plan: complete finds it.
                if r["level"] != "hard" {
                    assert!(r["placements"].as_array().unwrap().iter().all(|p| p["satisfies"] == true), "case {id}");
                }
            }
        }
    }
}

/// The left edge and floor of a half-shelf, from its name (spec §1).
fn half_shelf(name: &str) -> (f64, f64) {
    let left = if name.starts_with("left") { 0.0 } else { 0.5 };
    let floor = if name.ends_with("top shelf") {
        0.66
    } else if name.ends_with("middle shelf") {
        0.33
    } else {
        0.0
    };
    (left, floor)
}

/// The bar for the shipped planner set's hard level: APRICOT (beam search and
/// refinement) at least the paper's 96% feasible and 89% satisfied. A regression guard on this
/// one set; other seeds' hard levels are harder (docs/planner.md).
#[test]
fn apricot_meets_the_papers_bar_on_the_shipped_hard_level() {
    let (_, results) = bench_planner("bar");
    let hard: Vec<&Value> =
        results["methods"]["apricot"]["cases"].as_array().unwrap().iter().filter(|c| c["level"] == "hard").collect();
    let total: usize =
        hard.iter().map(|c| c["placements"].as_array().unwrap().len() + c["unplaced"].as_array().unwrap().len()).sum();
    let count = |key: &str| -> usize {
        hard.iter()
            .map(|c| {
                c["placements"].as_array().unwrap().iter().filter(|p| p[key] == true && p["feasible"] == true).count()
            })
            .sum()
    };
    let feasible = hard
        .iter()
        .map(|c| c["placements"].as_array().unwrap().iter().filter(|p| p["feasible"] == true).count())
        .sum::<usize>();
    assert!(feasible * 100 >= total * 96, "{feasible} of {total} feasible");
    assert!(count("satisfies") * 100 >= total * 89, "{} of {total} satisfied", count("satisfies"));
}

#[test]
fn the_independent_check_catches_an_overlap() {
    assert!(feasible(&[(0.1, 0.0, 0.1, 0.1), (0.15, 0.0, 0.1, 0.1)]).is_err());
    assert!(feasible(&[(0.1, 0.0, 0.1, 0.1), (0.2, 0.0, 0.1, 0.1)]).is_ok());
    assert!(feasible(&[(0.95, 0.33, 0.1, 0.1)]).is_err());
    assert!(feasible(&[(0.1, 0.2, 0.1, 0.1)]).is_err(), "floating between shelves");
}
