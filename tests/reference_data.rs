//! The shared reference and development datasets load, and every demonstration replays with
//! R = 1 under its case's ground truth (spec §4 invariant).

use std::path::Path;

use apricot::dataset;
use apricot::fridge::Catalog;
use apricot::preference::reward;

fn shared(rel: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data").join(rel)
}

#[test]
fn reference_and_dev_demonstrations_replay_with_full_reward() {
    let catalog = Catalog::builtin();
    for file in
        ["reference/specific_location_tests.json", "reference/generated_specific_location_tests.json", "dev/cases.json"]
    {
        let cases = dataset::load(&shared(file)).unwrap_or_else(|e| panic!("{e}"));
        assert!(!cases.is_empty(), "{file}");
        for case in &cases {
            let truth = case.ground_truth().unwrap_or_else(|e| panic!("{file} case {}: {e}", case.id));
            assert!(truth.is_complete(), "{file} case {}", case.id);
            for demo in &case.demonstrations {
                let plan = demo.as_plan(catalog).unwrap();
                assert_eq!(reward(catalog, &truth, &demo.initial, &plan), 1.0, "{file} case {}", case.id);
            }
        }
    }
}

/// Spec §1: every state in the reference generator's files and the development set is physically
/// valid in the world model (no overlaps, inside the walls, below the shelf above), including the
/// objects that stick out of their half-shelf.
#[test]
fn every_reference_and_dev_state_is_collision_free_in_the_world_model() {
    use apricot::world::{Fridge2D, World};
    let catalog = Catalog::builtin();
    let mut checked = 0;
    for file in
        ["reference/specific_location_tests.json", "reference/generated_specific_location_tests.json", "dev/cases.json"]
    {
        for case in dataset::load(&shared(file)).unwrap() {
            for state in case.states() {
                let world = World::from_state(Fridge2D::benchmark(), catalog, state)
                    .unwrap_or_else(|e| panic!("{file} case {}: {e}", case.id));
                assert!(world.violations().is_empty(), "{file} case {}: {:?}", case.id, world.violations());
                checked += world.placed.len();
            }
        }
    }
    assert!(checked > 2000, "{checked}");
}
