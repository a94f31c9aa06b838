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
fn the_plan_command_draws_a_png_and_plans_with_the_complete_planner_by_default() {
    let (case, _) = planned_case();
    let png = std::env::temp_dir().join(format!("apricot-plan-{}.png", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_apricot"))
        .args(["plan", "--case", &case, "--png", png.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("planner: the complete planner's plan, the best there is"), "{text}");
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

/// `plan` on the bananas (tests/data/banana-case.json): one demonstration puts fruit on
/// the right side of the middle shelf, and three 0.2-wide bananas are to be put away. The
/// default planner puts the two that fit there and says why the third is elsewhere; the paper's
/// beam search (`--beam`) puts none there; a budget too small says it ran out.
#[test]
fn the_plan_command_puts_the_bananas_that_fit_where_fruit_was_shown() {
    let case = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/banana-case.json");
    let plan = |extra: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_apricot"))
            .args(["plan", "--case", case.to_str().unwrap()])
            .args(extra)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8_lossy(&out.stdout).to_string()
    };
    let on_mid_r = |text: &str| {
        text.lines()
            .filter(|l| l.trim_start().starts_with("banana ") && l.contains(" right side of middle shelf x = "))
            .count()
    };
    let text = plan(&[]);
    assert!(text.contains("preference (auto): I want fruits on the right side of the middle shelf"), "{text}");
    assert!(text.contains("planner: the complete planner's plan, the best there is"), "{text}");
    assert_eq!(on_mid_r(&text), 2, "{text}");
    assert_eq!(text.matches("⚠ against the preference").count(), 1, "{text}");
    assert!(
        text.contains("not where the preference wants it: no free stretch wide enough: it needs 0.2; the widest free stretch on the right side of the middle shelf is 0.1"),
        "{text}"
    );
    let beam = plan(&["--beam"]);
    assert!(beam.contains("planner: beam search with refinement's plan (the paper's planner), as asked"), "{beam}");
    assert_eq!(on_mid_r(&beam), 0, "{beam}");
    assert!(beam.contains("the right side of the middle shelf has room for it, but the plan left it unused"), "{beam}");
    let starved = plan(&["--budget", "1"]);
    assert!(starved.contains("the complete planner's budget ran out after 1 search node;"), "{starved}");
    // `learn` ends with the same plan for the preference it learned (a person who says no to
    // the exception).
    use std::io::Write;
    let mut learn = Command::new(env!("CARGO_BIN_EXE_apricot"))
        .args(["learn", "--case", case.to_str().unwrap(), "--user", "interactive"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    learn.stdin.take().unwrap().write_all(b"n\nn\nn\n").unwrap();
    let out = learn.wait_with_output().unwrap();
    let learned = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{learned}");
    assert!(learned.contains("planner: the complete planner's plan, the best there is"), "{learned}");
    assert_eq!(on_mid_r(&learned), 2, "{learned}");
    assert_eq!(learned.matches("⚠ against the preference").count(), 1, "{learned}");
}

/// The shipped sets, each case planned for its ground truth: wherever the complete planner puts
/// every object where the truth allows, the console's default planner does too, and it never
/// places fewer where the truth allows. Beam search with refinement (the paper's planner) does
/// not always: the check tells the two apart.
#[tokio::test]
async fn the_default_planner_places_everything_where_the_truth_allows_whenever_the_complete_planner_can() {
    use apricot::bench::planner::{self, PlannerCase, PlannerMethod, everything_allowed};
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let sets = [
        ("assets/benchmark-seed1.json", Home::paper()),
        ("assets/households-seed1.json", Home::paper()),
        ("assets/planner-seed1.json", Home::paper()),
        ("assets/cases/french-door.json", Home::bundled("french-door").unwrap()),
        ("assets/cases/top-freezer.json", Home::bundled("top-freezer").unwrap()),
    ];
    let methods = [PlannerMethod::Apricot, PlannerMethod::Complete, PlannerMethod::Default];
    let (mut scenarios, mut full, mut beam_short) = (0, 0, 0);
    for (file, home) in sets {
        let cases = dataset::load(&root.join(file), home).unwrap();
        let truths: Vec<_> = cases.iter().map(|c| c.ground_truth(home).unwrap()).collect();
        let results = planner::bench(&cases, &Default::default(), &methods, &Embedded::default(), home, &truths)
            .await
            .unwrap_or_else(|(at, e)| panic!("{file}: {at}: {e}"));
        let of = |m: PlannerMethod| &results.methods[m.name()].cases;
        let allowed = |c: &PlannerCase| c.placements.iter().filter(|p| p.satisfies && p.feasible).count();
        for ((complete, default), beam) in
            of(PlannerMethod::Complete).iter().zip(of(PlannerMethod::Default)).zip(of(PlannerMethod::Apricot))
        {
            assert_eq!((&complete.id, complete.scenario), (&default.id, default.scenario));
            let at = format!("{file}: case {} scenario {}", complete.id, complete.scenario);
            assert!(allowed(default) >= allowed(complete), "{at}: {} < {}", allowed(default), allowed(complete));
            if everything_allowed(complete) {
                full += 1;
                assert!(everything_allowed(default), "{at}: the default planner left an object elsewhere");
                beam_short += usize::from(!everything_allowed(beam));
            }
            scenarios += 1;
        }
    }
    eprintln!(
        "{scenarios} scenarios; the complete planner places every object where the truth allows on {full}, the \
         default planner on all of them, beam search with refinement on {}",
        full - beam_short
    );
    assert_eq!(scenarios, 270);
    assert!(beam_short > 0, "beam search now places everything where the complete planner does: update the docs");
}
