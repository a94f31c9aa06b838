//! `apricot dataset generate`: a synthetic dataset (the benchmark's groups, the households
//! profile or the planner benchmark's levels) written in the reference format.

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Subcommand;

use super::args::CatalogArgs;
use super::out_file::{check_output, write_json};
use crate::dataset;
use crate::generator::Profile;
use crate::values;
use crate::words::count;

#[derive(Subcommand)]
pub enum DatasetCommand {
    /// Write a dataset that keeps the spec's invariants, drawn to the spec's groups (`--profile
    /// benchmark`), to five groups that break that design (`households`), or to five of what
    /// fallible people do (`robustness`: one or two slips in the demonstrations, one
    /// demonstration, four or five categories that follow habits).
    Generate {
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Cases per group (from 1 to 1000).
        #[arg(long, default_value_t = 20, value_parser = values::PER_GROUP.parser(), allow_negative_numbers = true)]
        per_group: usize,
        #[arg(long)]
        out: PathBuf,
        /// Replace the --out file if it exists (without it, an existing file is refused before
        /// any work).
        #[arg(long)]
        force: bool,
        /// `benchmark`: spec §5's groups and proportions, each case with its `type`.
        /// `households`: mixed_kinds, shared_homes, three_of_a_kind, random_scenarios and
        /// sparse_demonstrations, each case with a `group` label (docs/benchmark.md).
        #[arg(long, default_value = "benchmark", conflicts_with = "planner", value_parser = parse_profile)]
        profile: Profile,
        /// Write the planner benchmark's dataset instead (easy, medium and hard scenarios).
        #[arg(long)]
        planner: bool,
        /// Cases per level, with --planner (from 1 to 1000).
        #[arg(long, default_value_t = 10, value_parser = values::PER_LEVEL.parser(), allow_negative_numbers = true)]
        per_level: usize,
        #[command(flatten)]
        objects: CatalogArgs,
    },
}

/// Runs `dataset generate`.
pub(super) fn run(command: DatasetCommand) -> Result<()> {
    match command {
        DatasetCommand::Generate { seed, out, force, planner: true, per_level, objects, .. } => {
            check_output(&out, force)?;
            let home = objects.load()?;
            let cases = crate::generator::planner::generate(seed, per_level, home)?;
            let mut json = crate::generator::planner::to_json(&cases, home);
            dataset::format::name_world(&mut json, home, out.parent().unwrap_or(Path::new(".")));
            write_json(&out, &json)?;
            println!("wrote {} ({per_level} per level) to {}", count(cases.len(), "planner case"), out.display());
            Ok(())
        }
        DatasetCommand::Generate { seed, per_group, out, force, profile, objects, .. } => {
            check_output(&out, force)?;
            let home = objects.load()?;
            let cases = crate::generator::generate(profile, seed, per_group, home)?;
            let mut json = dataset::format::to_json(&cases, home);
            dataset::format::name_world(&mut json, home, out.parent().unwrap_or(Path::new(".")));
            write_json(&out, &json)?;
            println!("wrote {} to {}", count(cases.len(), &format!("{} case", profile.name())), out.display());
            Ok(())
        }
    }
}
fn parse_profile(name: &str) -> std::result::Result<Profile, String> {
    Profile::parse(name).ok_or_else(|| {
        let known: Vec<&str> = Profile::ALL.iter().map(|p| p.name()).collect();
        format!("unknown profile '{name}' (known: {})", known.join(", "))
    })
}
