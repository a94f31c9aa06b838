//! `apricot bench`: every method on a dataset's scenarios with simulated users, the accuracy
//! table, what the reasoning cost, and a run stopped early (Ctrl-C, a server gone) keeping the
//! scenarios it finished.

use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result, bail};
use clap::Args;

use crate::bench::Method;
use crate::bench::report::{CaseRecord, Results, table};
use crate::cli::args::{EngineArgs, StderrLog};
use crate::cli::out_file::{check_output, write_json};
use crate::cli::solving::{parse_method, solve_on};
use crate::dataset;
use crate::reasoner::Context;
use crate::rng::Rng;
use crate::user::literal::LiteralUser;
use crate::user::{CoinFlipUser, SimulatedUser, User};
use crate::values;
use crate::words::count;

#[derive(Args)]
pub struct BenchArgs {
    #[arg(long, required = true)]
    pub dataset: Option<PathBuf>,
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace the --out file if it exists (without it, an existing file is refused before any
    /// work).
    #[arg(long)]
    pub force: bool,
    /// Judge the plans of cases where the engine stood in for the language model (it proposed
    /// nothing usable) like any other; without it such a case counts as a failure and the run
    /// exits with status 1 after writing its results.
    #[arg(long)]
    pub allow_fallback: bool,
    /// Probability that the simulated user flips an answer (from 0 to 1).
    #[arg(long, default_value_t = 0.0, value_parser = values::NOISE.parser(), allow_negative_numbers = true)]
    pub noise: f64,
    /// Answer by coin flip instead (a user who tells nothing).
    #[arg(long)]
    pub coin: bool,
    /// Answer as a person who reads each question's words literally, with a reading of its own
    /// (`user::literal`), instead of the engine's question language.
    #[arg(long, conflicts_with = "coin")]
    pub literal: bool,
    /// Answer as the paper's simulated user does: a language model (the `--llm-url` /
    /// `--llm-config` server) role-plays a person who holds each case's ground truth.
    #[arg(long, conflicts_with_all = ["coin", "literal"])]
    pub llm_user: bool,
    /// Only the dataset's first N cases (from 1 to 100000).
    #[arg(long, value_name = "N", value_parser = values::CASES.parser(), allow_negative_numbers = true)]
    pub cases: Option<usize>,
    /// Methods to run, comma-separated (default: all).
    #[arg(long, value_delimiter = ',')]
    pub methods: Vec<String>,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[command(flatten)]
    pub log: StderrLog,
    #[command(flatten)]
    pub engine: EngineArgs,
}

pub(super) async fn bench(mut args: BenchArgs) -> Result<()> {
    args.log.start()?;
    args.engine.sample_seed = Some(args.seed);
    let dataset = args.dataset.clone().context("--dataset is required")?;
    if let Some(out) = &args.out {
        check_output(out, args.force)?;
    }
    let home = args.engine.objects.home(Some(&dataset))?;
    let mut cases = dataset::load(&dataset, home)?;
    cases.truncate(args.cases.unwrap_or(usize::MAX));
    let llm_user = if args.llm_user { Some(args.engine.llm_client("--llm-user")?) } else { None };
    // The paper's baselines ask free-form questions: only a person on a model can hear them.
    let methods: Vec<Method> = if args.methods.is_empty() && args.engine.reasoner == "llm" && args.llm_user {
        Method::ALL.into_iter().chain(Method::LLM_ONLY).collect()
    } else if args.methods.is_empty() {
        Method::ALL.to_vec()
    } else {
        args.methods.iter().map(|m| parse_method(m)).collect::<Result<_>>()?
    };
    if let Some(m) = methods.iter().find(|m| m.needs_llm()).filter(|_| !args.llm_user) {
        bail!(
            "--methods {}: the paper's LLM baselines ask questions of their own, in words only a person \
             can answer, and the default simulated user answers only the engine's question language; \
             add --llm-user (a person played by the model, as in the paper) or leave them out",
            m.name()
        );
    }
    if let Some(case) = cases.iter().find(|c| c.gt_preference.is_none()) {
        bail!(
            "{}: case {} has no gt_preference (answer key): the benchmark judges every case against its truth",
            dataset.display(),
            case.id
        );
    }
    let backend = args.engine.backend()?;
    let mut results = Results::default();
    let started = std::time::Instant::now();
    let interrupted = watch_interrupt()?;
    let scenarios: usize = cases.iter().map(|c| c.scenarios.len()).sum();
    eprintln!(
        "bench: {} on {} (Ctrl-C stops after the scenario under way and keeps the finished ones)",
        count(methods.len(), "method"),
        count(scenarios, "scenario")
    );
    let bar = crate::bench::progress::Progress::new(methods.len() * scenarios);
    let run = async {
        for &method in &methods {
            let record = results.methods.entry(method.name().to_string()).or_default();
            for (ci, case) in cases.iter().enumerate() {
                for si in 0..case.scenarios.len() {
                    if interrupted.load(std::sync::atomic::Ordering::SeqCst) {
                        bail!("interrupted (Ctrl-C) before case {} scenario {si}: {}", case.id, method.name());
                    }
                    let at = || format!("{}: case {} scenario {si}: {}", dataset.display(), case.id, method.name());
                    bar.at(format!("{}: case {} scenario {si}", method.name(), case.id));
                    let seed = Rng::new(args.seed).fork(ci as u64 * 1000 + si as u64).next_u64();
                    let truth = case
                        .ground_truth(home)
                        .with_context(|| format!("{}: case {}: gt_preference", dataset.display(), case.id))?;
                    let mut user: Box<dyn User> = if args.coin {
                        Box::new(CoinFlipUser(Rng::new(seed)))
                    } else if args.literal {
                        Box::new(LiteralUser::new(truth, home))
                    } else if let Some(client) = &llm_user {
                        Box::new(crate::user::llm::LlmUser::new(client.clone(), home, &truth))
                    } else {
                        Box::new(SimulatedUser::noisy(truth, home, args.noise, seed))
                    };
                    let ctx = Context { home, demonstrations: &case.demonstrations, scenario: &case.scenarios[si] };
                    let (solved, usage, health) =
                        solve_on(&backend, method, args.engine.learner()?, ctx, user.as_mut(), seed)
                            .await
                            .with_context(at)?;
                    // Only a simulated user on a language model can go (its server failed, as said
                    // above): a case it left half asked cannot be judged, so the run stops there.
                    if solved.user_gone {
                        bail!(
                            "{}: the simulated user stopped answering before question {}",
                            at(),
                            solved.queries.len() + 1
                        );
                    }
                    record.usage += usage;
                    if let Some(health) = health {
                        *record.health.get_or_insert_default() += health;
                    }
                    record.cases.push(CaseRecord::new(home, case, si, &solved, args.allow_fallback)?);
                }
            }
        }
        Ok::<(), anyhow::Error>(())
    };
    let ran = run.await;
    drop(bar);
    if let Err(e) = ran {
        return Err(keep_partial(results, args.out.as_deref(), e));
    }
    print!("{}", table(&results));
    for (name, m) in &results.methods {
        let cases = m.cases.len().max(1) as f64;
        let total = m.usage.total();
        println!(
            "{name}: reasoning calls per case {:.1}, tokens per case {:.0}, time per case {:.2} s",
            total.calls as f64 / cases,
            total.tokens() as f64 / cases,
            total.time.as_secs_f64() / cases
        );
        if backend.is_llm() {
            print!("{}", m.usage);
        }
        if let Some(health) = &m.health {
            println!("{name}: {health}");
        }
    }
    if let Some(client) = &llm_user {
        println!("simulated user (language model): {}", client.usage().summary());
    }
    println!("total wall time: {:.2} s", started.elapsed().as_secs_f64());
    if let Some(out) = &args.out {
        write_json(out, &serde_json::to_value(&results)?)?;
        println!("wrote {}", out.display());
    }
    let cases: Vec<&CaseRecord> = results.methods.values().flat_map(|m| &m.cases).collect();
    let fell_back = cases.iter().filter(|r| r.provenance.fell_back()).count();
    if fell_back > 0 && !args.allow_fallback {
        bail!(
            "the engine stood in for the language model in {fell_back} of {} cases; they count as failures \
             (the fallback column; each record's provenance says why): pass --allow-fallback to judge their plans",
            cases.len()
        );
    }
    Ok(())
}

/// The first Ctrl-C sets the flag (the benchmark stops between scenarios and keeps what it has
/// done); a second one quits at once, as Ctrl-C would without the watcher. The handler is in
/// place when this returns, so a Ctrl-C after the run's first line is never the default one.
#[cfg(unix)]
fn watch_interrupt() -> Result<std::sync::Arc<std::sync::atomic::AtomicBool>> {
    use std::sync::atomic::{AtomicBool, Ordering};
    let flag = std::sync::Arc::new(AtomicBool::new(false));
    let mut signals =
        tokio::signal::unix::signal(tokio::signal::unix::SignalKind::interrupt()).context("cannot watch for Ctrl-C")?;
    let set = flag.clone();
    tokio::spawn(async move {
        if signals.recv().await.is_some() {
            set.store(true, Ordering::SeqCst);
            eprintln!("bench: interrupted: stopping after the scenario under way (Ctrl-C again quits now)");
            if signals.recv().await.is_some() {
                std::process::exit(130);
            }
        }
    });
    Ok(flag)
}

/// Elsewhere Ctrl-C keeps its default meaning.
#[cfg(not(unix))]
fn watch_interrupt() -> Result<std::sync::Arc<std::sync::atomic::AtomicBool>> {
    Ok(Default::default())
}

/// A benchmark stopped by an error (a language model server gone, say) keeps what it had done:
/// the summary of the scenarios finished so far is printed and, with `--out`, written with the
/// reason it stopped, and the error says where they are.
fn keep_partial(mut results: Results, out: Option<&Path>, e: anyhow::Error) -> anyhow::Error {
    results.methods.retain(|_, m| !m.cases.is_empty());
    let done: usize = results.methods.values().map(|m| m.cases.len()).sum();
    if done == 0 {
        return e;
    }
    print!("{}", table(&results));
    let finished = count(done, "scenario");
    let Some(out) = out else {
        return anyhow::anyhow!("{e:#}; what finished before it ({finished}) is in the table above");
    };
    results.stopped = Some(format!("{e:#}"));
    match serde_json::to_value(&results).map_err(anyhow::Error::from).and_then(|v| write_json(out, &v)) {
        Ok(()) => anyhow::anyhow!("{e:#}; what finished before it ({finished}) is in {}", out.display()),
        Err(write) => anyhow::anyhow!("{e:#}; writing what finished before it ({finished}) failed: {write:#}"),
    }
}
