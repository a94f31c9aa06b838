//! `apricot learn`: one case learned with a user asking questions, printed as a transcript, the
//! preference and its plan, judged against the ground truth when a simulated user answered.

use std::path::PathBuf;

use anyhow::{Context as _, Result, bail};
use clap::Args;

use super::args::{EngineArgs, StderrLog};
use super::new_case::case_to_run;
use super::solving::{parse_method, solve_on};
use crate::bench::report::CaseRecord;
use crate::dataset::Case;
use crate::dataset::bundled::case_and_scenario;
use crate::fridge::Home;
use crate::reasoner::Context;
use crate::rng::Rng;
use crate::user::literal::LiteralUser;
use crate::user::{CoinFlipUser, SimulatedUser, TerminalUser, User};
use crate::values;
use crate::world::{World, default_planner};

#[derive(Args)]
pub struct LearnArgs {
    /// The case: FILE or FILE:ID (default: the bundled dataset's first case).
    #[arg(long)]
    pub case: Option<String>,
    /// Build a case in the editor (objects from the catalog put on half-shelves), save it to
    /// FILE (a new file, or a dataset to add it to) and learn from it, answering yourself (with
    /// --user interactive: the case has no answer key for a simulated user).
    #[arg(long, value_name = "FILE", conflicts_with = "case")]
    pub new: Option<PathBuf>,
    /// Which scenario of the case to solve.
    #[arg(long, default_value_t = 0)]
    pub scenario: usize,
    /// Who answers: interactive, oracle, literal (reads the words with its own semantics), llm (a
    /// language model role-plays the person, from the case's ground truth), noisy:P or coin.
    #[arg(long, default_value = "oracle")]
    pub user: String,
    /// Which method learns.
    #[arg(long, default_value = "apricot")]
    pub method: String,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[command(flatten)]
    pub log: StderrLog,
    #[command(flatten)]
    pub engine: EngineArgs,
}

pub(super) async fn learn(mut args: LearnArgs) -> Result<()> {
    args.log.start()?;
    args.engine.sample_seed = Some(args.seed);
    // Whatever would refuse the run is said before the editor opens.
    if args.new.is_some() && args.user != "interactive" {
        bail!(
            "--new: a case built in the editor has no answer key (gt_preference) for --user {} to answer from; \
             answer yourself with --user interactive",
            args.user
        );
    }
    let method = parse_method(&args.method)?;
    let backend = args.engine.backend()?;
    let Some((spec, home)) = case_to_run(args.case.as_deref(), args.new.as_deref(), &args.engine.objects).await? else {
        return Ok(());
    };
    let (case, scenario) = case_and_scenario(home, spec.as_deref(), args.scenario)?;
    let scenario = &scenario;
    let mut user = make_user(&args.user, &case, home, args.seed, &args.engine)?;
    println!(
        "case {} ({}), scenario {}: put away {}",
        case.id,
        case.group_name(),
        args.scenario,
        scenario.objects_to_put_away.iter().map(|&o| home.name(o)).collect::<Vec<_>>().join(", ")
    );
    let ctx = Context { home, demonstrations: &case.demonstrations, scenario };
    let (solved, usage, health) =
        solve_on(&backend, method, args.engine.learner()?, ctx, user.as_mut(), args.seed).await?;
    for slip in &solved.slips {
        println!("suspected slip: {}", slip.words());
    }
    for (i, step) in solved.queries.iter().enumerate() {
        let chance = match (step.answer, step.expected_yes) {
            (Some(a), Some(p)) => format!(" (the engine gave it {:.0}%)", 100.0 * a.chance(p)),
            _ => String::new(),
        };
        println!("Q{}: {}\n    answer: {}{chance}", i + 1, step.question, step.answer.map_or("skipped", |a| a.word()));
        for (candidate, p) in step.posterior.iter().take(3) {
            println!("    {:>5.1}%  {candidate}", 100.0 * p);
        }
    }
    if solved.user_gone && args.user != "interactive" {
        bail!(
            "--user {}: the user stopped answering before question {}: the session stops here, without a plan",
            args.user,
            solved.queries.len() + 1
        );
    }
    if solved.user_gone {
        bail!(
            "standard input ended before question {} was answered: the session stops here, without a plan",
            solved.queries.len() + 1
        );
    }
    if let Some(stop) = solved.stop {
        println!("stopped: {stop}");
    }
    if let Some(line) = solved.provenance.summary() {
        println!("{line}");
    }
    println!("preference: {}", solved.preference.shown(home));
    println!("plan:");
    for a in &solved.plan.actions {
        println!("  pickandplace({}, {})", home.name(a.object), home.region_name(a.region));
    }
    // Where each object goes, by the planner the console uses.
    let world = World::from_state(home, &scenario.initial)
        .with_context(|| format!("case {}: scenario {}", case.id, args.scenario))?;
    let reasoner = method.chosen(&args.engine.backend()?)?;
    let planned = default_planner::plan(&reasoner, ctx, &solved.preference, &world, default_planner::BUDGET).await?;
    for line in planned.report(home) {
        println!("{line}");
    }
    println!("reasoning: {}", usage.summary());
    if let Some(health) = health {
        println!("{health}");
    }
    if args.user != "interactive" {
        // The plan itself is judged here; the line above says whether the engine stood in.
        let record = CaseRecord::new(home, &case, args.scenario, &solved, true)?;
        println!(
            "judged against the ground truth: R = {:.3} ({})",
            record.reward,
            if record.correct { "correct" } else { "wrong" }
        );
    }
    Ok(())
}

fn make_user(spec: &str, case: &Case, home: &Home, seed: u64, engine: &EngineArgs) -> Result<Box<dyn User>> {
    let truth = || case.ground_truth(home).with_context(|| format!("case {}: gt_preference", case.id));
    Ok(match spec {
        "llm" => Box::new(crate::user::llm::LlmUser::new(engine.llm_client("--user llm")?, home, &truth()?)),
        "interactive" => Box::new(TerminalUser::new(std::io::stdin().lock(), std::io::stdout())),
        "oracle" => Box::new(SimulatedUser::oracle(truth()?, home)),
        "coin" => Box::new(CoinFlipUser(Rng::new(seed))),
        "literal" => Box::new(LiteralUser::new(truth()?, home)),
        s => match s.strip_prefix("noisy:").map(|p| values::NOISE.parse(p)) {
            Some(Ok(p)) => Box::new(SimulatedUser::noisy(truth()?, home, p, seed)),
            _ => bail!(
                "--user: expected interactive, oracle, literal, llm, coin or noisy:P with P {}, got '{spec}'",
                values::NOISE.describe()
            ),
        },
    })
}
