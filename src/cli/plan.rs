//! `apricot plan`: a case's scenario planned for a preference (the ground truth, the learned
//! one or the most probable one) and grounded in the fridge's geometry by the default planner
//! (`world::default_planner`) or, with `--beam`, the paper's beam search alone; optionally drawn
//! to a PNG.

use std::path::PathBuf;

use anyhow::{Context as _, Result, bail};
use clap::Args;

use super::args::EngineArgs;
use super::new_case::case_to_run;
use super::out_file::check_output;
use crate::bench::{Method, solve};
use crate::dataset::bundled::case_and_scenario;
use crate::reasoner::Context;
use crate::user::SimulatedUser;
use crate::values;
use crate::words::count;
use crate::world::{World, default_planner, picture};

#[derive(Args)]
pub struct PlanArgs {
    /// The case: FILE or FILE:ID (default: the bundled dataset's first case).
    #[arg(long)]
    pub case: Option<String>,
    /// Build a case in the editor (objects from the catalog put on half-shelves), save it to
    /// FILE (a new file, or a dataset to add it to) and plan for it (for its demonstrations'
    /// most probable preference: the case has no answer key).
    #[arg(long, value_name = "FILE", conflicts_with = "case")]
    pub new: Option<PathBuf>,
    #[arg(long, default_value_t = 0)]
    pub scenario: usize,
    /// Whose preference to plan for: `gt` (the case's ground truth), `learned` (what apricot
    /// learns from a noise-free simulated user), `map` (the most probable preference given the
    /// demonstrations alone, no questions) or `auto` (`gt` when the case has an answer key,
    /// else `map`).
    #[arg(long, default_value = "auto")]
    pub preference: String,
    /// Plan with the paper's beam search with refinement alone, instead of the default planner
    /// (the complete planner, with beam search where its budget runs out).
    #[arg(long)]
    pub beam: bool,
    /// The complete planner's budget in search nodes (from 1 to 100000000; the default's time
    /// on a 2-core machine is in docs/planner.md).
    #[arg(long, default_value_t = default_planner::BUDGET, value_parser = values::PLAN_BUDGET.parser(), allow_negative_numbers = true)]
    pub budget: usize,
    /// Also draw the fridge, its objects and the planned placements to this PNG file.
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Replace the --png file if it exists (without it, an existing file is refused before any
    /// work).
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub engine: EngineArgs,
}

pub(super) async fn plan(args: PlanArgs) -> Result<()> {
    if let Some(png) = &args.png {
        check_output(png, args.force)?;
    }
    // Whatever would refuse the run is said before the editor opens.
    if args.new.is_some() && matches!(args.preference.as_str(), "gt" | "learned") {
        bail!(
            "--new: a case built in the editor has no answer key (gt_preference) for --preference {}; \
             plan for its demonstrations' most probable preference with --preference map (what auto takes)",
            args.preference
        );
    }
    let reasoner = Method::Apricot.chosen(&args.engine.backend()?)?;
    let Some((spec, home)) = case_to_run(args.case.as_deref(), args.new.as_deref(), &args.engine.objects).await? else {
        return Ok(());
    };
    let (case, scenario) = case_and_scenario(home, spec.as_deref(), args.scenario)?;
    let ctx = Context { home, demonstrations: &case.demonstrations, scenario: &scenario };
    let choice = match args.preference.as_str() {
        "auto" if case.gt_preference.is_none() => "map",
        "auto" => "gt",
        other => other,
    };
    let preference = match choice {
        "gt" => case.ground_truth(home).with_context(|| format!("case {}: gt_preference", case.id))?.into(),
        "map" => {
            crate::learner::Session::prepare(&reasoner, ctx, args.engine.learner()?).await?.map_outcome().preference
        }
        "learned" => {
            let truth = case.ground_truth(home).with_context(|| format!("case {}: gt_preference", case.id))?;
            let mut user = SimulatedUser::oracle(truth, home);
            solve(Method::Apricot, &reasoner, args.engine.learner()?, ctx, &mut user, 0).await?.preference
        }
        other => bail!("--preference: expected auto, gt, learned or map, got '{other}'"),
    };
    let world = World::from_state(home, &scenario.initial)
        .with_context(|| format!("case {}: scenario {}", case.id, args.scenario))?;
    println!(
        "case {} ({}), scenario {}, {} already in the fridge",
        case.id,
        case.group_name(),
        args.scenario,
        count(world.placed.len(), "object")
    );
    let planned = if args.beam {
        default_planner::beam_search(&reasoner, ctx, &preference, &world).await?
    } else {
        default_planner::plan(&reasoner, ctx, &preference, &world, args.budget).await?
    };
    println!("preference ({}): {}", args.preference, preference.shown(home));
    for line in planned.report(home) {
        println!("{line}");
    }
    if let Some(path) = &args.png {
        picture::save_png(path, &picture::render(home, &world, &planned.placements, &planned.unplaced))
            .map_err(anyhow::Error::msg)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
