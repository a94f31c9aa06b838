//! Datasets in the reference format load, every demonstration replays with R = 1 under its
//! case's ground truth (spec §4 invariant), and every state is collision-free in the world model.
//! The default suite checks the shipped sets and one the generator writes afresh; the reference
//! generator's files and the development set live outside the repository and are checked by hand:
//! `cargo test --release --test reference_data -- --ignored` (reads `../shared/data`).

use std::path::Path;

use apricot::dataset::{self, Case};
use apricot::fridge::Home;
use apricot::preference::reward;
use apricot::world::World;

/// Checks `cases` (named `file` in failures); returns how many placements its states hold.
fn check(file: &str, cases: &[Case]) -> usize {
    let home = Home::paper();
    assert!(!cases.is_empty(), "{file}");
    let mut placed = 0;
    for case in cases {
        let truth = case.ground_truth(home).unwrap_or_else(|e| panic!("{file} case {}: {e}", case.id));
        assert!(truth.is_complete(home), "{file} case {}", case.id);
        for demo in &case.demonstrations {
            let plan = demo.as_plan(home).unwrap();
            assert_eq!(reward(home, &truth, &demo.initial, &plan), 1.0, "{file} case {}", case.id);
        }
        // Spec §1: no overlaps, inside the walls, below the shelf above, including objects that
        // stick out of their half-shelf.
        for state in case.states() {
            let world = World::from_state(home, state).unwrap_or_else(|e| panic!("{file} case {}: {e}", case.id));
            assert!(world.violations().is_empty(), "{file} case {}: {:?}", case.id, world.violations());
            placed += world.placed.len();
        }
    }
    placed
}

fn load(path: &Path) -> Vec<Case> {
    dataset::load(path, Home::paper()).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn shipped_and_freshly_generated_sets_replay_and_are_collision_free() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut placed = 0;
    for file in ["assets/benchmark-seed1.json", "assets/planner-seed1.json"] {
        placed += check(file, &load(&root.join(file)));
    }
    // Written and read back as any user would: the text of the reference format.
    let fresh = apricot::generator::generate(apricot::generator::Profile::Benchmark, 3, 2, Home::paper()).unwrap();
    let text = dataset::format::to_json(&fresh, Home::paper()).to_string();
    placed += check("generated seed 3", &dataset::format::parse("generated seed 3", &text, Home::paper()).unwrap());
    assert!(placed > 2000, "{placed}");
}

/// By hand, where `../shared/data` exists: the reference generator's files and the development set.
#[test]
#[ignore = "reads ../shared/data, outside the repository"]
fn reference_and_dev_sets_replay_and_are_collision_free() {
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    let mut placed = 0;
    for file in
        ["reference/specific_location_tests.json", "reference/generated_specific_location_tests.json", "dev/cases.json"]
    {
        placed += check(file, &load(&shared.join(file)));
    }
    assert!(placed > 2000, "{placed}");
}
