//! `apricot bench planner`: Feasibility-Only, Preference-Only, APRICOT and the complete planner
//! on every scenario of a planner dataset, for the ground truth or the learned preference.

use std::path::PathBuf;

use anyhow::{Context as _, Result, bail};
use clap::Args;

use crate::bench::{Method, solve};
use crate::cli::args::EngineArgs;
use crate::cli::out_file::{check_output, write_json};
use crate::dataset;
use crate::reasoner::Context;
use crate::user::SimulatedUser;

#[derive(Args)]
pub struct PlannerBenchArgs {
    #[arg(long)]
    pub dataset: PathBuf,
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace the --out file if it exists (without it, an existing file is refused before any
    /// work).
    #[arg(long)]
    pub force: bool,
    /// Plan for `gt` (each case's ground truth) or `learned` (what apricot learns from a
    /// noise-free simulated user); placements are judged against the same preference.
    #[arg(long, default_value = "gt")]
    pub preference: String,
    #[command(flatten)]
    pub engine: EngineArgs,
}

pub(super) async fn bench_planner(args: PlannerBenchArgs) -> Result<()> {
    use crate::bench::planner::{self, PlannerMethod};
    if let Some(out) = &args.out {
        check_output(out, args.force)?;
    }
    let home = args.engine.objects.home(Some(&args.dataset))?;
    let cases = dataset::load(&args.dataset, home)?;
    let text =
        std::fs::read_to_string(&args.dataset).with_context(|| format!("{}: cannot read", args.dataset.display()))?;
    let levels = crate::generator::planner::levels(&serde_json::from_str(&text)?);
    let reasoner = Method::Apricot.chosen(&args.engine.backend()?)?;
    let mut preferences = Vec::with_capacity(cases.len());
    for case in &cases {
        let truth = case
            .ground_truth(home)
            .with_context(|| format!("{}: case {}: gt_preference", args.dataset.display(), case.id))?;
        preferences.push(match args.preference.as_str() {
            "gt" => truth,
            "learned" => {
                let Some(scenario) = case.scenarios.first() else {
                    bail!("{}: case {} has no scenario", args.dataset.display(), case.id)
                };
                let mut user = SimulatedUser::oracle(truth, home);
                let ctx = Context { home, demonstrations: &case.demonstrations, scenario };
                match solve(Method::Apricot, &reasoner, args.engine.learner()?, ctx, &mut user, 0).await?.preference {
                    crate::reasoner::Candidate::Rules(p) => p,
                    text => bail!(
                        "{}: case {}: the planners work in the rule language; the learned preference is free text: {}",
                        args.dataset.display(),
                        case.id,
                        text.shown(home)
                    ),
                }
            }
            other => bail!("--preference: expected gt or learned, got '{other}'"),
        });
    }
    let started = std::time::Instant::now();
    let results = planner::bench(&cases, &levels, &PlannerMethod::ALL, &reasoner, home, &preferences)
        .await
        .map_err(|(at, e)| anyhow::anyhow!("{}: {at}: {e}", args.dataset.display()))?;
    print!("{}", planner::table(&results));
    println!("total wall time: {:.2} s", started.elapsed().as_secs_f64());
    if let Some(out) = &args.out {
        write_json(out, &serde_json::to_value(&results)?)?;
        println!("wrote {}", out.display());
    }
    Ok(())
}
