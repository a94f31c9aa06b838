//! `apricot bench` and its subcommands, and `apricot bench-speed`: which benchmark runs, and the
//! small ones (console, bridge, llm, scaling, speed) whole; every method on a dataset is
//! `methods`, the task planners `planner`.

mod methods;
mod planner;

use std::path::PathBuf;

use anyhow::Result;
use clap::{Args, Subcommand};

use super::args::CatalogArgs;
use crate::dataset;
use crate::dataset::bundled::{BUNDLED_NAME, BUNDLED_TEXT, case_and_scenario};
use crate::fridge::Home;
use crate::values;
use crate::words::count;

pub use methods::BenchArgs;
pub use planner::PlannerBenchArgs;

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct BenchCmd {
    #[command(subcommand)]
    pub which: Option<BenchWhich>,
    #[command(flatten)]
    pub args: BenchArgs,
}

#[derive(Args)]
pub struct CalibrationArgs {
    /// The dataset (default: the bundled one).
    #[arg(long)]
    dataset: Option<PathBuf>,
    /// Its first N cases (from 1 to 100000).
    #[arg(long, default_value_t = 6, value_parser = values::CASES.parser(), allow_negative_numbers = true)]
    cases: usize,
    #[command(flatten)]
    engine: super::args::EngineArgs,
}

#[derive(Subcommand)]
pub enum BenchWhich {
    /// Feasibility-Only, Preference-Only, APRICOT (beam search with refinement), the complete
    /// planner and the default one (the console's) on every scenario.
    Planner(Box<PlannerBenchArgs>),
    /// How fast the console draws (200×60) and what it costs while it waits.
    Console {
        /// Frames drawn per size (from 1 to 100000).
        #[arg(long, default_value_t = 2000, value_parser = values::FRAMES.parser(), allow_negative_numbers = true)]
        frames: usize,
        /// How long the idle console is watched, in seconds (above 0 and at most 600).
        #[arg(long, default_value_t = 5.0, value_parser = values::IDLE_SECONDS.parser(), allow_negative_numbers = true)]
        idle_seconds: f64,
    },
    /// What the robot bridge costs over loopback HTTP: event latency, submissions, plans per second.
    Bridge {
        /// Plans sent one after another (from 1 to 100000).
        #[arg(long, default_value_t = 500, value_parser = values::PLANS.parser(), allow_negative_numbers = true)]
        plans: usize,
    },
    /// What preparing a case costs on the LLM back end against a scripted server on loopback
    /// that answers every request after a fixed time: calls, requests in flight, wall time,
    /// and the calls of a rerun on the same cache.
    Llm {
        /// The server's time per request, in milliseconds (from 0 to 60000).
        #[arg(long, default_value_t = 1000, value_parser = values::LATENCY_MS.parser(), allow_negative_numbers = true)]
        latency_ms: usize,
        /// The dataset (default: the bundled one).
        #[arg(long)]
        dataset: Option<PathBuf>,
        /// Its first N cases (from 1 to 100000).
        #[arg(long, default_value_t = 10, value_parser = values::CASES.parser(), allow_negative_numbers = true)]
        cases: usize,
        /// Candidates asked for per case, the paper's N (from 1 to 50).
        #[arg(long, default_value_t = 5, value_parser = values::CANDIDATES.parser(), allow_negative_numbers = true)]
        candidates: usize,
        /// Requests in flight at most (from 1 to 256).
        #[arg(long, default_value_t = 8, value_parser = values::IN_FLIGHT.parser(), allow_negative_numbers = true)]
        in_flight: usize,
    },
    /// How well a language model's P(yes) matches the engine's exact answers, as said and
    /// calibrated as the learner calibrates it: Brier score, log loss, the truth's side.
    Calibration(Box<CalibrationArgs>),
    /// The complete planner's cost for 6, 12, 24 and 48 objects in larger fridges; with
    /// `--learner`, the learner's steps on fridges of 6 to 32 places and 5 to 16 categories.
    Scaling {
        /// Instances per size (from 1 to 100).
        #[arg(long, default_value_t = 10, value_parser = values::INSTANCES.parser(), allow_negative_numbers = true)]
        instances: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Measure the learner (prepare, choose a question, answer) instead of the planner.
        #[arg(long)]
        learner: bool,
        /// With --learner: generated households cases per world (from 1 to 100).
        #[arg(long, default_value_t = 5, value_parser = values::INSTANCES.parser(), allow_negative_numbers = true)]
        cases: usize,
    },
}

/// Runs the benchmark `command` names.
pub(super) async fn run(command: BenchCmd) -> Result<()> {
    match command.which {
        Some(BenchWhich::Planner(args)) => planner::bench_planner(*args).await,
        Some(BenchWhich::Console { frames, idle_seconds }) => console(frames, idle_seconds).await,
        Some(BenchWhich::Bridge { plans }) => {
            let report = crate::bridge::bench::run(plans).await?;
            report.lines().iter().for_each(|l| println!("{l}"));
            Ok(())
        }
        Some(BenchWhich::Llm { latency_ms, dataset: path, cases, candidates, in_flight }) => {
            let home = Home::paper();
            let all = first_cases(path.as_deref(), cases, home)?;
            let latency = std::time::Duration::from_millis(latency_ms as u64);
            let cache = std::env::temp_dir().join(format!("apricot-bench-llm-{}", std::process::id()));
            let rows = crate::bench::llm::measure(home, &all, latency, candidates, in_flight, &cache).await;
            let _ = std::fs::remove_dir_all(&cache);
            print!("{}", crate::bench::llm::table(&rows?, latency));
            Ok(())
        }
        Some(BenchWhich::Calibration(args)) => {
            let CalibrationArgs { dataset: path, cases, engine } = *args;
            let home = Home::paper();
            let all = first_cases(path.as_deref(), cases, home)?;
            let llm = engine.llm("bench calibration")?;
            let reasoner = crate::reasoner::llm::LlmReasoner::new(llm, engine.reasoner()?)?;
            print!("{}", crate::bench::calibration::measure(home, &all, &reasoner).await?);
            eprintln!("{}", reasoner.health());
            Ok(())
        }
        Some(BenchWhich::Scaling { seed, learner: true, cases, .. }) => {
            let rows = crate::bench::learner_scaling::measure(cases, seed, |row| {
                eprintln!("measured {} ({} cases)", row.world, row.cases);
            })
            .await;
            print!("{}", crate::bench::learner_scaling::table(&rows));
            Ok(())
        }
        Some(BenchWhich::Scaling { instances, seed, .. }) => {
            // Random instances of the builtin objects, so that runs compare.
            let rows = crate::bench::scaling::measure(Home::paper(), instances, seed);
            print!("{}", crate::bench::scaling::table(&rows));
            Ok(())
        }
        None => methods::bench(command.args).await,
    }
}

/// `bench console`: how fast the console draws and what it costs while it waits.
async fn console(frames: usize, idle_seconds: f64) -> Result<()> {
    use crate::bench::console;
    // Fixed inputs (the bundled case, the builtin objects), so that runs compare.
    let home = Home::paper();
    let (case, _) = case_and_scenario(home, None, 0)?;
    let app = console::plan_shown(case, home).await.map_err(anyhow::Error::msg)?;
    for size in [(200, 60), (120, 40), (80, 24)] {
        let t = console::render(&app, frames, size);
        println!(
            "render {}×{}: median {:.1} µs, p90 {:.1} µs over {} (plan shown, every panel filled)",
            size.0,
            size.1,
            t.median_us,
            t.p90_us,
            count(t.frames, "frame")
        );
    }
    let idle = console::idle(idle_seconds).map_err(anyhow::Error::msg)?;
    println!(
        "idle console waiting on a question: {:.2}% of one core over {:.0} s; resident memory {:.1} MB",
        idle.cpu_percent, idle.seconds, idle.rss_mb
    );
    Ok(())
}

/// `bench-speed`: the learner's steps timed on a dataset's cases.
pub(super) async fn speed(path: &std::path::Path, repeats: usize, objects: &CatalogArgs) -> Result<()> {
    let home = objects.home(Some(path))?;
    let cases = dataset::load(path, home)?;
    print!("{}", crate::bench::speed::measure(home, &cases, repeats).await?.table());
    Ok(())
}

/// The first `n` cases of the dataset at `path` (the bundled one without), in the paper's fridge.
fn first_cases(path: Option<&std::path::Path>, n: usize, home: &Home) -> Result<Vec<dataset::Case>> {
    let mut all = match path {
        Some(p) => dataset::load(p, home)?,
        None => dataset::format::parse(BUNDLED_NAME, BUNDLED_TEXT, home)?,
    };
    all.truncate(n);
    Ok(all)
}
