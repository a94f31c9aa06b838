//! The world model and the beam-search grounding on the shipped dataset
//! (`assets/benchmark-seed1.json`, whose every scenario has a plan that fits with R = 1): every
//! grounded plan is physically valid when re-checked independently, and `apricot plan` prints it.

use std::path::Path;
use std::process::Command;

use apricot::dataset;
use apricot::fridge::Home;
use apricot::reasoner::embedded::Embedded;
use apricot::reasoner::{Context, Reasoner};
use apricot::world::{World, refine};

fn shipped() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/benchmark-seed1.json")
}

/// The case the `plan` command tests use, and the name of an object its scenario puts away.
fn planned_case() -> (String, String) {
    let case = dataset::load_case(&format!("{}:81", shipped().display()), Home::paper()).unwrap();
    let object = Home::paper().name(case.scenarios[0].objects_to_put_away[0]).to_string();
    (format!("{}:81", shipped().display()), object)
}

#[tokio::test]
async fn refined_ground_truth_plans_are_collision_free_and_account_for_every_object() {
    let home = Home::paper();
    let reasoner = Embedded::default();
    let (mut placed, mut total) = (0, 0);
    for case in dataset::load(&shipped(), Home::paper()).unwrap() {
        let truth = case.ground_truth(home).unwrap();
        for scenario in &case.scenarios {
            let ctx = Context { home, demonstrations: &case.demonstrations, scenario };
            let world = World::from_state(home, &scenario.initial).unwrap();
            let refined =
                refine::plan_and_ground(&reasoner, ctx, &truth.into(), &world, refine::ATTEMPTS).await.unwrap();
            let (plan, g) = (&refined.semantic, &refined.grounded);
            assert_eq!(g.placements.len() + g.unplaced.len(), plan.actions.len(), "case {}", case.id);
            let mut after = world.clone();
            after.placed.extend(g.placements.iter().copied());
            assert!(after.violations().is_empty(), "case {}: {:?}", case.id, after.violations());
            for (p, a) in g.placements.iter().zip(plan.actions.iter().filter(|a| !g.unplaced.contains(&a.object))) {
                assert!(home.members(a.region).contains(p.location), "case {}: placed off its region", case.id);
            }
            placed += g.placements.len();
            total += plan.actions.len();
        }
    }
    // The generator guarantees each scenario a plan with R = 1 that fits; beam search (with its
    // flush positions) and refinement place every object of the shipped set.
    assert_eq!(placed, total, "{placed} of {total} placed");
}

#[test]
fn the_plan_command_prints_positions_and_rejects_an_unknown_preference_source() {
    let (case, object) = planned_case();
    let out = Command::new(env!("CARGO_BIN_EXE_apricot")).args(["plan", "--case", &case]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains(&object) && text.contains("x = ") && text.contains("every object fits"), "{text}");
    let out = Command::new(env!("CARGO_BIN_EXE_apricot")).args(["plan", "--preference", "mine"]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--preference"));
}

/// The generator guarantees every scenario a plan that fits with R = 1 (spec §4); the complete
/// planner must find it, and the placements must pass the independent check.
#[tokio::test]
async fn the_complete_planner_finds_a_fitting_r_equal_one_plan_for_every_shipped_scenario() {
    use apricot::world::complete;
    let home = Home::paper();
    let reasoner = Embedded::default();
    for case in dataset::load(&shipped(), Home::paper()).unwrap() {
        let truth = case.ground_truth(home).unwrap();
        for scenario in &case.scenarios {
            let ctx = Context { home, demonstrations: &case.demonstrations, scenario };
            let world = World::from_state(home, &scenario.initial).unwrap();
            let hint = reasoner.plan(ctx, &truth, None).await.unwrap();
            let result =
                complete::plan(&world, home, &truth, &scenario.objects_to_put_away, Some(&hint), complete::NODE_BUDGET);
            assert_eq!(result.satisfied, scenario.objects_to_put_away.len(), "case {}: {:?}", case.id, result.verdict);
            assert!(result.unplaced.is_empty(), "case {}", case.id);
            let mut after = world.clone();
            after.placed.extend(result.placements.iter().copied());
            assert!(after.violations().is_empty(), "case {}: {:?}", case.id, after.violations());
            // Judged again by the reward, in the order placed: R = 1.
            let placed = apricot::world::as_plan(&result.placements);
            assert_eq!(apricot::preference::reward(home, &truth, &scenario.initial, &placed), 1.0, "case {}", case.id);
        }
    }
}

#[test]
fn the_plan_command_draws_a_png_and_can_use_the_complete_planner() {
    let (case, _) = planned_case();
    let png = std::env::temp_dir().join(format!("apricot-plan-{}.png", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_apricot"))
        .args(["plan", "--complete", "--case", &case, "--png", png.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("complete planner: best possible plan"));
    let img = image::open(&png).unwrap();
    std::fs::remove_file(&png).ok();
    assert_eq!((img.width(), img.height()), (apricot::world::picture::WIDTH, apricot::world::picture::HEIGHT));
    let bad =
        Command::new(env!("CARGO_BIN_EXE_apricot")).args(["plan", "--png", "/nonexistent-dir/x.png"]).output().unwrap();
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("/nonexistent-dir/x.png"));
}

#[test]
fn scan_finds_the_sample_clouds_objects_and_names_a_bad_cloud() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cloud = root.join("assets/sample_fridge.ply");
    let out = Command::new(env!("CARGO_BIN_EXE_apricot"))
        .args(["scan", "--object", "whole milk", "--cloud", cloud.to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // The sample has a milk carton on the left of the middle shelf and apples on the right of the
    // bottom shelf: those half-shelves have fewer free feet than the empty ones.
    let free = |name: &str| -> usize {
        let line = text.lines().find(|l| l.trim_start().starts_with(name)).unwrap_or_else(|| panic!("{text}"));
        line[name.len() + 2..].split_whitespace().next().unwrap().parse().unwrap()
    };
    assert!(free("left side of middle shelf") < free("left side of top shelf"), "{text}");
    assert!(free("right side of bottom shelf") < free("left side of bottom shelf"), "{text}");
    let bad = std::env::temp_dir().join(format!("apricot-bad-{}.ply", std::process::id()));
    std::fs::write(&bad, "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n1\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_apricot"))
        .args(["scan", "--object", "apple", "--cloud", bad.to_str().unwrap()])
        .output()
        .unwrap();
    std::fs::remove_file(&bad).ok();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains(bad.file_name().unwrap().to_str().unwrap()));
}

/// Without `--cloud`, scan uses the sample cloud built into the binary, from any folder.
#[test]
fn scan_without_a_cloud_uses_the_built_in_sample_from_any_folder() {
    let elsewhere = std::env::temp_dir();
    let run = |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_apricot")).args(args).current_dir(&elsewhere).output();
    let built_in = run(&["scan", "--object", "whole milk"]).unwrap();
    assert!(built_in.status.success(), "{}", String::from_utf8_lossy(&built_in.stderr));
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sample_fridge.ply");
    let from_file = run(&["scan", "--object", "whole milk", "--cloud", shipped.to_str().unwrap()]).unwrap();
    let text = String::from_utf8_lossy(&built_in.stdout);
    assert!(text.starts_with("4158 points from assets/sample_fridge.ply (built in)"), "{text}");
    // The same counts per half-shelf as the shipped file gives.
    let counts = |out: &[u8]| String::from_utf8_lossy(out).lines().skip(1).map(str::to_string).collect::<Vec<_>>();
    assert_eq!(counts(&built_in.stdout), counts(&from_file.stdout));
}
