//! The datasets shipped in `assets/` are exactly what their generator commands write, so a
//! reader can reproduce them and a change to a generator cannot alter them unnoticed.

use std::path::Path;
use std::process::Command;

fn regenerates(args: &[&str], shipped: &str) {
    let out =
        std::env::temp_dir().join(format!("apricot-regen-{}-{}.json", std::process::id(), shipped.replace('/', "-")));
    let mut full: Vec<&str> = vec!["dataset", "generate"];
    full.extend_from_slice(args);
    let out_str = out.to_str().unwrap().to_string();
    full.extend_from_slice(&["--out", &out_str]);
    let run = Command::new(env!("CARGO_BIN_EXE_apricot")).args(&full).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let fresh = std::fs::read(&out).unwrap();
    std::fs::remove_file(&out).ok();
    let kept = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(shipped)).unwrap();
    assert!(fresh == kept, "{shipped} differs from `apricot dataset generate {}`", args.join(" "));
}

#[test]
fn the_bundled_preference_dataset_regenerates_from_seed_1() {
    regenerates(&["--seed", "1", "--per-group", "20"], "assets/benchmark-seed1.json");
}

#[test]
fn the_households_dataset_regenerates_from_seed_1() {
    regenerates(&["--profile", "households", "--seed", "1", "--per-group", "20"], "assets/households-seed1.json");
}

#[test]
fn the_planner_dataset_regenerates_from_seed_1() {
    regenerates(&["--planner", "--seed", "1", "--per-level", "10"], "assets/planner-seed1.json");
}

#[test]
fn the_household_fridges_bundled_cases_regenerate_from_seed_1() {
    for fridge in ["top-freezer", "french-door"] {
        let args = ["--profile", "households", "--fridge", fridge, "--seed", "1", "--per-group", "4"];
        regenerates(&args, &format!("assets/cases/{fridge}.json"));
    }
}
