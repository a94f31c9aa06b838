//! The command line: the `apricot` commands and which one runs. Each command's flags and work
//! live in the file named after it (`tui`, `learn`, `plan`, `scan`, `bench`, `dataset`; the
//! robot bridge's in `crate::bridge::command`); the flags several share are in `args`, writing
//! a file the user names in `out_file`, the case editor's `--new` in `new_case`, solving a
//! scenario in `solving`. Parses arguments and prints; the work happens in the library.

mod args;
mod bench;
mod dataset;
mod learn;
mod new_case;
mod out_file;
mod plan;
mod scan;
mod solving;
mod tui;

use std::path::PathBuf;

use anyhow::Result;
use clap::{Parser, Subcommand};

use crate::values;

pub use args::{CatalogArgs, EngineArgs, StderrLog};
pub use bench::{BenchArgs, BenchCmd, BenchWhich, PlannerBenchArgs};
pub use dataset::DatasetCommand;
pub use learn::LearnArgs;
pub use plan::PlanArgs;
pub use scan::ScanArgs;
pub use tui::TuiArgs;

#[derive(Parser)]
#[command(name = "apricot", version, about = "Learn where a person wants their groceries, and plan where to put them")]
pub struct Cli {
    /// Without a command: the operator console on the bundled case (`apricot tui`).
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand)]
pub enum Command {
    /// The operator console: answer the robot's questions, see the plan, send it to the robot.
    Tui(TuiArgs),
    /// Learn a preference for one case, asking a user, and print the transcript and the plan.
    Learn(LearnArgs),
    /// Plan where a case's scenario objects go and ground the plan in the fridge's geometry.
    Plan(PlanArgs),
    /// Run every method on a dataset with simulated users and report accuracy and questions;
    /// `bench planner` compares the task planners instead.
    Bench(BenchCmd),
    /// Time the learner's steps (prepare, choose a question, answer) on a dataset's cases.
    BenchSpeed {
        #[arg(long)]
        dataset: PathBuf,
        /// How many times each case is measured (from 1 to 100).
        #[arg(long, default_value_t = 3, value_parser = values::REPEATS.parser(), allow_negative_numbers = true)]
        repeats: usize,
        #[command(flatten)]
        objects: CatalogArgs,
    },
    /// Where an object can stand in a scanned fridge: its box checked against a PLY point cloud.
    Scan(ScanArgs),
    /// The robot bridge: protocol v1 over HTTP in front of the simulator (docs/bridge.md).
    Bridge {
        #[command(subcommand)]
        command: crate::bridge::command::BridgeCommand,
    },
    /// Datasets in the reference format.
    Dataset {
        #[command(subcommand)]
        command: DatasetCommand,
    },
}

pub async fn run(cli: Cli) -> Result<()> {
    let Some(command) = cli.command else {
        let defaults = Cli::parse_from(["apricot", "tui"]);
        let Some(Command::Tui(args)) = defaults.command else { unreachable!("tui parses") };
        return crate::tui::exit_if_interrupted(tui::tui(args).await);
    };
    match command {
        Command::Tui(args) => crate::tui::exit_if_interrupted(tui::tui(args).await),
        // Ctrl-C in the editor (`--new`) ends them as it ends the console.
        Command::Learn(args) => crate::tui::exit_if_interrupted(learn::learn(args).await),
        Command::Plan(args) => crate::tui::exit_if_interrupted(plan::plan(args).await),
        Command::Scan(args) => scan::scan(&args),
        Command::Bridge { command } => crate::bridge::command::run(command).await,
        Command::Bench(command) => bench::run(command).await,
        Command::BenchSpeed { dataset: path, repeats, objects } => bench::speed(&path, repeats, &objects).await,
        Command::Dataset { command } => dataset::run(command),
    }
}
