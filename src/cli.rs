//! The command line: `learn` (one case, with a transcript), `bench` (every method on a dataset)
//! and `dataset generate`. Parses arguments and prints; the work happens in the library.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result, bail};
use clap::{Args, Parser, Subcommand};

use crate::bench::Solved;
use crate::bench::report::{CaseRecord, Results, table};
use crate::bench::{Method, solve};
use crate::dataset::{self, Case};
use crate::fridge::{Home, WorldName};
use crate::generator::Profile;
use crate::learner::LearnerConfig;
use crate::llm::LlmConfig;
use crate::reasoner::chosen::{Backend, Chosen};
use crate::reasoner::embedded::EmbeddedConfig;
use crate::reasoner::prior::Prior;
use crate::reasoner::{Context, Reasoner};
use crate::rng::Rng;
use crate::user::literal::LiteralUser;
use crate::user::{CoinFlipUser, SimulatedUser, TerminalUser, User};
use crate::words::count;
use crate::world::{World, complete, grounding, picture, refine};

pub(crate) use crate::dataset::bundled::case_and_scenario;
use crate::dataset::bundled::{BUNDLED_NAME, BUNDLED_TEXT, bundled_cases, scenario_of};
pub(crate) use crate::values;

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

#[derive(Args, Clone)]
pub struct EngineArgs {
    /// Stop asking once some plan's expected disadvantage is at most this (from 0 to 1).
    #[arg(long, default_value_t = crate::learner::DEFAULT_EPSILON, value_parser = values::EPSILON.parser(), allow_negative_numbers = true)]
    pub epsilon: f64,
    /// The most questions to ask in one case (from 0 to 100).
    #[arg(long, default_value_t = crate::learner::DEFAULT_MAX_QUESTIONS, value_parser = values::MAX_QUESTIONS.parser(), allow_negative_numbers = true)]
    pub max_questions: usize,
    /// Among the questions whose information gain is within this share of the most informative
    /// one's, ask the one most likely to let the learner stop after its answer (at least 0 and
    /// below 1; 0 always asks the most informative).
    #[arg(long, default_value_t = crate::learner::NEAR_BEST, value_parser = values::NEAR_BEST.parser(), allow_negative_numbers = true)]
    pub near_best: f64,
    /// The answer model's noise: P(a person answers against their preference) (at least 0 and
    /// below 0.5).
    #[arg(long, default_value_t = crate::reasoner::embedded::DEFAULT_ANSWER_NOISE, value_parser = values::ANSWER_NOISE.parser(), allow_negative_numbers = true)]
    pub answer_noise: f64,
    /// Prior over preferences: `household` (the default, assets/prior.toml: no benchmark design
    /// assumed), `benchmark` (the benchmark's own design, assets/prior-benchmark.toml),
    /// `uniform` (every rule equally likely), or a TOML file like either.
    #[arg(long, default_value = "household")]
    pub prior: String,
    /// Who proposes the candidate preferences: `embedded` (the exact offline engine, the
    /// default) or `llm` (an OpenAI-compatible server, docs/llm.md; its candidates are read into
    /// the rule language and learned from exactly).
    #[arg(long, default_value = "embedded", value_parser = ["embedded", "llm"])]
    pub reasoner: String,
    /// The server's base URL, up to and including /v1 (else APRICOT_LLM_URL or the config file).
    #[arg(long, value_name = "URL")]
    pub llm_url: Option<String>,
    /// The LLM config file (else APRICOT_LLM_CONFIG, or $XDG_CONFIG_HOME/apricot/llm.toml). The
    /// API key comes from APRICOT_LLM_KEY or this file, never from a flag.
    #[arg(long, value_name = "FILE")]
    pub llm_config: Option<PathBuf>,
    /// Whether the engine fills the categories a model's candidate leaves out with its most
    /// probable rule (on, the default, or `complete` in the config file) or the candidates are
    /// learned from as the model said them (off). Each case's record says what was completed.
    #[arg(long, value_name = "on|off", value_parser = ["on", "off"])]
    pub llm_complete: Option<String>,
    /// The model-answer cache: on (the default: a rerun asks nothing it asked before), off (ask
    /// everything, keep nothing), or refresh (ask everything again and keep the new answers).
    #[arg(long, value_name = "on|off|refresh", value_parser = ["on", "off", "refresh"])]
    pub llm_cache: Option<String>,
    /// The run's seed for sampled model requests (set from `--seed` by the commands that have one).
    #[arg(skip)]
    pub sample_seed: Option<u64>,
    #[command(flatten)]
    pub objects: CatalogArgs,
}

/// `--fridge` and `--catalog`: the world the cases live in (docs/fridge-format.md). Without
/// them, what the case file names, else the paper's fridge.
#[derive(Args, Clone, Default)]
pub struct CatalogArgs {
    /// The fridge: a bundled one (paper, top-freezer, french-door; each with its catalog) or a
    /// layout file of your own (TOML, with --catalog). Default: the one the case file names, else
    /// paper.
    #[arg(long, value_name = "NAME|FILE")]
    pub fridge: Option<String>,
    /// Your own objects: a TSV file like assets/objects.tsv (the taxonomy's declarations, then
    /// name, category, subcategory, width, height). Merged over the fridge's bundled catalog (a
    /// name it holds is overridden, a new one added); with a layout file of your own, the whole
    /// catalog.
    #[arg(long, value_name = "FILE")]
    pub catalog: Option<PathBuf>,
}

impl CatalogArgs {
    /// The run's home: the flags over what the case file `file` names (a flag's fridge comes
    /// with its own catalog unless --catalog is given too). It is kept for the rest of the run,
    /// as the bundled ones are, so that the console's state and its background work can borrow
    /// it (one home a command, so leaking it costs nothing).
    fn home(&self, file: Option<&Path>) -> Result<&'static Home> {
        let mut name = match file {
            Some(f) => dataset::format::named_world(f)?,
            None => WorldName::default(),
        };
        if self.fridge.is_some() {
            name = WorldName { fridge: self.fridge.clone(), catalog: None };
        }
        if self.catalog.is_some() {
            name.catalog = self.catalog.clone();
        }
        if name.is_default() {
            return Ok(Home::paper());
        }
        if let Some(home) = name.fridge.as_deref().and_then(Home::bundled).filter(|_| name.catalog.is_none()) {
            return Ok(home);
        }
        Ok(Box::leak(Box::new(name.open().map_err(anyhow::Error::msg)?)))
    }

    /// The home of a run that reads no case file.
    fn load(&self) -> Result<&'static Home> {
        self.home(None)
    }

    /// The home of a run reading the case a `FILE[:ID]` spec names (the bundled set without one).
    fn home_of_case(&self, spec: Option<&str>) -> Result<&'static Home> {
        self.home(spec.map(|s| Path::new(dataset::format::case_file(s))))
    }
}

impl EngineArgs {
    fn reasoner(&self) -> Result<EmbeddedConfig> {
        let prior = Prior::named(&self.prior).map_err(|e| anyhow::anyhow!("--prior: {e}"))?;
        Ok(EmbeddedConfig { prior, answer_noise: self.answer_noise, candidates: None })
    }

    /// The reasoner the flags choose, with its configuration checked.
    fn backend(&self) -> Result<Backend> {
        let exact = self.reasoner()?;
        if self.reasoner != "llm" {
            return Ok(Backend::Embedded(exact));
        }
        Ok(Backend::Llm { llm: Box::new(self.llm("--reasoner llm")?), exact })
    }

    /// The language model's configuration (`--llm-config`, `--llm-url`, the environment),
    /// checked; `flag` is what asked for it, for the error.
    fn llm(&self, flag: &str) -> Result<LlmConfig> {
        let env = |name: &str| std::env::var(name).ok();
        let path = self.llm_config.clone().or_else(|| LlmConfig::user_path(&env));
        let mut llm = LlmConfig::load(path.as_deref(), &env).map_err(|e| anyhow::anyhow!("{flag}: {e}"))?;
        if let Some(url) = &self.llm_url {
            llm.url = url.trim_end_matches('/').to_string();
        }
        if let Some(complete) = &self.llm_complete {
            llm.complete = complete == "on";
        }
        match self.llm_cache.as_deref() {
            Some("off") => llm.cache_dir = None,
            Some("refresh") => llm.cache_refresh = true,
            _ => {}
        }
        llm.sample_seed = self.sample_seed;
        llm.check().map_err(|e| anyhow::anyhow!("{flag}: {e}"))?;
        Ok(llm)
    }

    /// A client for the language model `llm` configures (for the simulated user on a model).
    fn llm_client(&self, flag: &str) -> Result<crate::llm::LlmClient> {
        crate::llm::LlmClient::new(self.llm(flag)?).map_err(|e| anyhow::anyhow!("{flag}: {e}"))
    }

    fn learner(&self) -> Result<LearnerConfig> {
        Ok(LearnerConfig {
            epsilon: self.epsilon,
            max_questions: self.max_questions,
            near_best: self.near_best,
            ..LearnerConfig::default()
        })
    }
}

#[derive(Args)]
pub struct LearnArgs {
    /// The case: FILE or FILE:ID (default: the bundled dataset's first case).
    #[arg(long)]
    pub case: Option<String>,
    /// Build a case in the editor (objects from the catalog put on half-shelves), save it to
    /// FILE (a new file, or a dataset to add it to) and learn from it.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["case", "resume"])]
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

/// `--log-level`: what `learn` and `bench` say on standard error beside their results (what a
/// language model's roles had to repair or drop, retries, downgrades).
#[derive(Args, Clone, Default)]
pub struct StderrLog {
    /// The standard-error log: error, warn (the default), info, debug or trace; without it,
    /// RUST_LOG (e.g. `apricot=debug`) when set.
    #[arg(long, value_name = "LEVEL")]
    pub log_level: Option<String>,
}

impl StderrLog {
    /// Installs the log for this process (a second call, in tests, keeps the first).
    fn start(&self) -> Result<()> {
        use tracing_subscriber::EnvFilter;
        let filter = match self.log_level.as_deref() {
            Some(l) => {
                let level: tracing::Level = l
                    .parse()
                    .map_err(|_| anyhow::anyhow!("--log-level: '{l}' is not error, warn, info, debug or trace"))?;
                EnvFilter::new(level.as_str())
            }
            None => EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("warn")),
        };
        let _ = tracing_subscriber::fmt().with_writer(std::io::stderr).with_env_filter(filter).try_init();
        Ok(())
    }
}

#[derive(Args)]
pub struct TuiArgs {
    /// The case: FILE or FILE:ID (default: the bundled dataset's first case).
    #[arg(long)]
    pub case: Option<String>,
    /// Build a case in the editor (objects from the catalog put on half-shelves), save it to
    /// FILE (a new file, or a dataset to add it to) and learn from it.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["case", "resume"])]
    pub new: Option<PathBuf>,
    #[arg(long, default_value_t = 0)]
    pub scenario: usize,
    /// Line by line, no full-screen drawing: for screen readers and logs (also used when there
    /// is no terminal).
    #[arg(long)]
    pub plain: bool,
    /// `default`, `light`, `mono` or a theme file; NO_COLOR forces `mono` (config: theme).
    #[arg(long)]
    pub theme: Option<String>,
    /// Bring back the last session from its journal: the case and every answer.
    #[arg(long)]
    pub resume: bool,
    /// The session journal (config: journal; default $XDG_STATE_HOME/apricot/journal.json).
    #[arg(long)]
    pub journal: Option<PathBuf>,
    /// The simulated robot's time per placement, in milliseconds (config: robot_step_ms) (from 0
    /// to 60000).
    #[arg(long, value_parser = values::ROBOT_STEP_MS.parser(), allow_negative_numbers = true)]
    pub robot_step_ms: Option<usize>,
    /// Where accepted plans go: sim, or a robot bridge's address such as http://127.0.0.1:8765
    /// (config: robot; the token from APRICOT_BRIDGE_TOKEN).
    #[arg(long)]
    pub robot: Option<String>,
    /// The log file (config: log_file; default $XDG_STATE_HOME/apricot/console.log).
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// error, warn, info, debug or trace (config: log_level).
    #[arg(long)]
    pub log_level: Option<String>,
    /// The settings file (default: $APRICOT_CONFIG, else $XDG_CONFIG_HOME/apricot/config.toml).
    #[arg(long)]
    pub config: Option<PathBuf>,
    #[command(flatten)]
    pub engine: EngineArgs,
}

#[derive(Args)]
pub struct ScanArgs {
    /// The point cloud (PLY, ASCII or binary; default: assets/sample_fridge.ply, built in, on the
    /// paper's fridge; on a fridge without a 3D model file, its empty inside sampled from its layout).
    #[arg(long)]
    pub cloud: Option<PathBuf>,
    /// The real fridge's 3D model in metres (default: the one the layout names, assets/fridge3d.toml
    /// for the paper's fridge; for a layout naming none, its own geometry).
    #[arg(long, value_name = "FILE.toml")]
    pub model: Option<PathBuf>,
    /// The object to place, by catalog name.
    #[arg(long)]
    pub object: String,
    /// Candidate feet per half-shelf across (from 1 to 1000).
    #[arg(long, default_value_t = 10, value_parser = values::GRID.parser(), allow_negative_numbers = true)]
    pub nx: usize,
    /// Candidate feet per half-shelf front to back (from 1 to 1000).
    #[arg(long, default_value_t = 5, value_parser = values::GRID.parser(), allow_negative_numbers = true)]
    pub nz: usize,
    /// Points closer than this to the box's faces do not count (metres): the shelf it stands on,
    /// sensor noise (from 0 to 0.1, and below half the object's smallest side).
    #[arg(long, default_value_t = 0.005, value_parser = values::MARGIN.parser(), allow_negative_numbers = true)]
    pub margin: f64,
    #[command(flatten)]
    pub objects: CatalogArgs,
}

#[derive(Args)]
pub struct PlanArgs {
    /// The case: FILE or FILE:ID (default: the bundled dataset's first case).
    #[arg(long)]
    pub case: Option<String>,
    /// Build a case in the editor (objects from the catalog put on half-shelves), save it to
    /// FILE (a new file, or a dataset to add it to) and learn from it.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["case", "resume"])]
    pub new: Option<PathBuf>,
    #[arg(long, default_value_t = 0)]
    pub scenario: usize,
    /// Whose preference to plan for: `gt` (the case's ground truth), `learned` (what apricot
    /// learns from a noise-free simulated user), `map` (the most probable preference given the
    /// demonstrations alone, no questions) or `auto` (`gt` when the case has an answer key,
    /// else `map`).
    #[arg(long, default_value = "auto")]
    pub preference: String,
    /// Plan with the complete planner instead of beam search with refinement.
    #[arg(long)]
    pub complete: bool,
    /// Also draw the fridge, its objects and the planned placements to this PNG file.
    #[arg(long)]
    pub png: Option<PathBuf>,
    #[command(flatten)]
    pub engine: EngineArgs,
}

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct BenchCmd {
    #[command(subcommand)]
    pub which: Option<BenchWhich>,
    #[command(flatten)]
    pub args: BenchArgs,
}

#[derive(Subcommand)]
pub enum BenchWhich {
    /// Feasibility-Only, Preference-Only, APRICOT and the complete planner on every scenario.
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

#[derive(Args)]
pub struct PlannerBenchArgs {
    #[arg(long)]
    pub dataset: PathBuf,
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Plan for `gt` (each case's ground truth) or `learned` (what apricot learns from a
    /// noise-free simulated user); placements are judged against the same preference.
    #[arg(long, default_value = "gt")]
    pub preference: String,
    #[command(flatten)]
    pub engine: EngineArgs,
}

#[derive(Args)]
pub struct BenchArgs {
    #[arg(long, required = true)]
    pub dataset: Option<PathBuf>,
    #[arg(long)]
    pub out: Option<PathBuf>,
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

#[derive(Subcommand)]
pub enum DatasetCommand {
    /// Write a dataset that keeps the spec's invariants, drawn to the spec's groups (`--profile
    /// benchmark`) or to five groups that break that design (`households`).
    Generate {
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Cases per group (from 1 to 1000).
        #[arg(long, default_value_t = 20, value_parser = values::PER_GROUP.parser(), allow_negative_numbers = true)]
        per_group: usize,
        #[arg(long)]
        out: PathBuf,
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

pub async fn run(cli: Cli) -> Result<()> {
    let Some(command) = cli.command else {
        let defaults = Cli::parse_from(["apricot", "tui"]);
        let Some(Command::Tui(args)) = defaults.command else { unreachable!("tui parses") };
        return crate::tui::exit_if_interrupted(tui(args).await);
    };
    match command {
        Command::Tui(args) => crate::tui::exit_if_interrupted(tui(args).await),
        Command::Learn(args) => learn(args).await,
        Command::Plan(args) => plan(args).await,
        Command::Scan(args) => scan(&args),
        Command::Bridge { command } => crate::bridge::command::run(command).await,
        Command::Bench(BenchCmd { which: Some(BenchWhich::Planner(args)), .. }) => bench_planner(*args).await,
        Command::Bench(BenchCmd { which: Some(BenchWhich::Console { frames, idle_seconds }), .. }) => {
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
        Command::Bench(BenchCmd { which: Some(BenchWhich::Bridge { plans }), .. }) => {
            let report = crate::bridge::bench::run(plans).await?;
            report.lines().iter().for_each(|l| println!("{l}"));
            Ok(())
        }
        Command::Bench(BenchCmd {
            which: Some(BenchWhich::Llm { latency_ms, dataset: path, cases, candidates, in_flight }),
            ..
        }) => {
            let home = Home::paper();
            let mut all = match &path {
                Some(p) => dataset::load(p, home)?,
                None => dataset::format::parse(BUNDLED_NAME, BUNDLED_TEXT, home)?,
            };
            all.truncate(cases);
            let latency = std::time::Duration::from_millis(latency_ms as u64);
            let cache = std::env::temp_dir().join(format!("apricot-bench-llm-{}", std::process::id()));
            let rows = crate::bench::llm::measure(home, &all, latency, candidates, in_flight, &cache).await;
            let _ = std::fs::remove_dir_all(&cache);
            print!("{}", crate::bench::llm::table(&rows?, latency));
            Ok(())
        }
        Command::Bench(BenchCmd { which: Some(BenchWhich::Scaling { seed, learner: true, cases, .. }), .. }) => {
            let rows = crate::bench::learner_scaling::measure(cases, seed, |row| {
                eprintln!("measured {} ({} cases)", row.world, row.cases);
            })
            .await;
            print!("{}", crate::bench::learner_scaling::table(&rows));
            Ok(())
        }
        Command::Bench(BenchCmd { which: Some(BenchWhich::Scaling { instances, seed, .. }), .. }) => {
            // Random instances of the builtin objects, so that runs compare.
            let rows = crate::bench::scaling::measure(Home::paper(), instances, seed);
            print!("{}", crate::bench::scaling::table(&rows));
            Ok(())
        }
        Command::Bench(BenchCmd { args, .. }) => bench(args).await,
        Command::BenchSpeed { dataset: path, repeats, objects } => {
            let home = objects.home(Some(&path))?;
            let cases = dataset::load(&path, home)?;
            print!("{}", crate::bench::speed::measure(home, &cases, repeats).await?.table());
            Ok(())
        }
        Command::Dataset { command: DatasetCommand::Generate { seed, out, planner: true, per_level, objects, .. } } => {
            check_writable(&out)?;
            let home = objects.load()?;
            let cases = crate::generator::planner::generate(seed, per_level, home)?;
            let mut json = crate::generator::planner::to_json(&cases, home);
            dataset::format::name_world(&mut json, home, out.parent().unwrap_or(Path::new(".")));
            write_json(&out, &json)?;
            println!("wrote {} ({per_level} per level) to {}", count(cases.len(), "planner case"), out.display());
            Ok(())
        }
        Command::Dataset { command: DatasetCommand::Generate { seed, per_group, out, profile, objects, .. } } => {
            check_writable(&out)?;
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

fn parse_method(name: &str) -> Result<Method> {
    Method::parse(name).with_context(|| {
        let known: Vec<&str> = Method::ALL.iter().chain(&Method::LLM_ONLY).map(|m| m.name()).collect();
        format!("unknown method '{name}' (known: {})", known.join(", "))
    })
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

impl EngineArgs {
    /// The settings as (flag, value) pairs, for the session journal.
    fn settings(&self) -> Vec<(String, String)> {
        vec![
            ("epsilon".into(), self.epsilon.to_string()),
            ("max_questions".into(), self.max_questions.to_string()),
            ("near_best".into(), self.near_best.to_string()),
            ("answer_noise".into(), self.answer_noise.to_string()),
            ("prior".into(), self.prior.clone()),
            // Absolute, so that a resume from another folder finds them; empty for the defaults.
            (
                "fridge".into(),
                self.objects.fridge.as_deref().map_or(String::new(), |f| match Home::bundled(f) {
                    Some(_) => f.to_string(),
                    None => std::path::absolute(f).map_or_else(|_| f.to_string(), |p| p.display().to_string()),
                }),
            ),
            (
                "catalog".into(),
                self.objects.catalog.as_deref().map_or(String::new(), |p| {
                    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf()).display().to_string()
                }),
            ),
        ]
    }

    /// Takes the settings a journal recorded (resuming asks the same questions as before). A
    /// journal from before `near_best` was recorded was written by the pure information-gain
    /// choice, so it resumes with that choice.
    fn apply(&mut self, settings: &[(String, String)]) -> Result<()> {
        if !settings.iter().any(|(key, _)| key == "near_best") {
            self.near_best = 0.0;
        }
        for (key, value) in settings {
            let bad = |why: String| anyhow::anyhow!("journal: engine setting {key} = '{value}': {why}");
            match key.as_str() {
                "epsilon" => self.epsilon = values::EPSILON.parse(value).map_err(bad)?,
                "max_questions" => self.max_questions = values::MAX_QUESTIONS.parse(value).map_err(bad)?,
                "near_best" => self.near_best = values::NEAR_BEST.parse(value).map_err(bad)?,
                "answer_noise" => self.answer_noise = values::ANSWER_NOISE.parse(value).map_err(bad)?,
                "prior" => self.prior = value.clone(),
                "fridge" => self.objects.fridge = Some(value.clone()).filter(|v| !v.is_empty()),
                "catalog" => self.objects.catalog = Some(value).filter(|v| !v.is_empty()).map(PathBuf::from),
                _ => return Err(bad("not an engine setting".into())),
            }
        }
        Ok(())
    }
}

async fn tui(mut args: TuiArgs) -> Result<()> {
    use crate::tui::config::Config;
    use std::io::IsTerminal;
    let config_path = args.config.clone().or_else(crate::tui::config::user_path);
    let config = Config::load(config_path.as_deref()).map_err(anyhow::Error::msg)?;
    let robot_step_ms = match args.robot_step_ms {
        Some(ms) => ms,
        None => values::ROBOT_STEP_MS.check(config.robot_step_ms).map_err(|why| {
            let file =
                config_path.as_ref().map_or("built-in console settings".into(), |p| format!("config {}", p.display()));
            anyhow::anyhow!("{file}: robot_step_ms = {}: {why}", config.robot_step_ms)
        })?,
    };
    let robot_step = std::time::Duration::from_millis(robot_step_ms as u64);
    let robot = crate::bridge::link::Target::parse(args.robot.as_deref().unwrap_or(&config.robot))
        .map_err(|e| anyhow::anyhow!("--robot (config: robot): {e}"))?;
    let journal = args.journal.clone().unwrap_or_else(|| Config::state_path(&config.journal, "journal.json"));
    let log = args.log.clone().unwrap_or_else(|| Config::state_path(&config.log_file, "console.log"));
    let level = match &args.log_level {
        Some(l) => {
            l.parse().map_err(|_| anyhow::anyhow!("--log-level: '{l}' is not error, warn, info, debug or trace"))?
        }
        None => config.level().unwrap_or(tracing::Level::INFO),
    };
    let _log_guard = start_log(&log, level)?;
    tracing::info!(journal = %journal.display(), "console starting");
    let catalog_flag = args.engine.objects.catalog.clone();
    if catalog_flag.is_none() && !config.catalog.is_empty() {
        args.engine.objects.catalog = Some(PathBuf::from(&config.catalog));
    }
    let (spec, bundled_id, scenario, replay, done) = if args.resume {
        let (j, answers) = crate::tui::journal::read(&journal).map_err(anyhow::Error::msg)?;
        if args.case.is_some() {
            eprintln!("warning: --resume takes the case from the journal; --case is ignored");
        }
        args.engine.apply(&j.engine)?;
        let journalled = args.engine.objects.catalog.as_deref().and_then(|p| std::path::absolute(p).ok());
        if catalog_flag.is_some_and(|flag| std::path::absolute(flag).ok() != journalled) {
            eprintln!("warning: --resume takes the catalog from the journal; --catalog is ignored");
        }
        let case = if j.case.is_empty() { None } else { Some(j.case.clone()) };
        (case, j.bundled_id.clone(), j.scenario, answers, Some(j))
    } else {
        (args.case.clone(), None, args.scenario, Vec::new(), None)
    };
    let no_color = std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty());
    let theme = crate::tui::theme::Theme::choose(args.theme.as_deref().unwrap_or(&config.theme), no_color)
        .map_err(anyhow::Error::msg)?;
    let plain = args.plain || !std::io::stdout().is_terminal() || !std::io::stdin().is_terminal();
    let home = match &args.new {
        Some(file) => args.engine.objects.home(Some(file))?,
        None => args.engine.objects.home_of_case(spec.as_deref())?,
    };
    // A file of several cases without an id: let the operator choose one, or make a new one.
    use crate::tui::picker::Pick;
    let spec = match &args.new {
        Some(file) => {
            let Some(spec) = new_case(file, home, &theme, plain).await? else { return Ok(()) };
            Some(spec)
        }
        None => spec,
    };
    let spec = match spec {
        Some(s) if dataset::format::split_case_spec(&s).1.is_none() => {
            let cases = dataset::load(std::path::Path::new(&s), home)?;
            let chosen = match cases.len() {
                1 => Some(Pick::Case(0)),
                _ if plain => crate::tui::picker::choose_plain(&s, &cases, home)?.map(Pick::Case),
                _ => crate::tui::picker::choose(&s, &cases, home, &theme).await?,
            };
            match chosen {
                None => return Ok(()),
                Some(Pick::Case(i)) => Some(format!("{s}:{}", cases[i].id)),
                Some(Pick::New) => {
                    let Some(spec) = new_case(std::path::Path::new(&s), home, &theme, plain).await? else {
                        return Ok(());
                    };
                    Some(spec)
                }
            }
        }
        other => other,
    };
    let series = console_series(home, spec.as_deref(), bundled_id.as_deref())
        .map_err(|e| if args.resume { e.context(format!("journal {}", journal.display())) } else { e })?;
    scenario_of(&series.cases[series.index], scenario, spec.as_deref())?;
    // What the robot finished before the resume: the plan is for the rest.
    let placed = match &done {
        Some(j) => j.placements(&journal, home).map_err(anyhow::Error::msg)?,
        None => Vec::new(),
    };
    // A plan the console before left running: followed, never sent again.
    let running = match &done {
        Some(j) => j.running(&journal, home).map_err(anyhow::Error::msg)?,
        None => None,
    };
    crate::tui::run(crate::tui::Options {
        series,
        home,
        scenario,
        reasoner: Method::Apricot.chosen(&args.engine.backend()?)?,
        learner: args.engine.learner()?,
        theme,
        plain,
        journal,
        replay,
        engine_settings: args.engine.settings(),
        robot_step,
        robot,
        placed,
        running,
    })
    .await
}

/// The case editor on `file` (a new file, or a dataset to add a case to): the saved case as
/// FILE:ID when the operator goes on to learn from it. A file the case could not be saved to is
/// refused first, naming it, so that no editing is lost.
async fn new_case(
    file: &std::path::Path,
    home: &'static Home,
    theme: &crate::tui::theme::Theme,
    plain: bool,
) -> Result<Option<String>> {
    check_writable(file)?;
    let editor = crate::tui::editor::open(home, file).map_err(anyhow::Error::msg)?;
    if plain {
        bail!(
            "{}: the case editor needs a terminal (it draws full screen); run it in one, without --plain",
            file.display()
        );
    }
    crate::tui::editor::run(editor, file, theme).await
}

/// Logs go to a file, never to the terminal the console draws on.
fn start_log(path: &std::path::Path, level: tracing::Level) -> Result<tracing_appender::non_blocking::WorkerGuard> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
    std::fs::create_dir_all(dir).with_context(|| format!("log {}: cannot create its folder", path.display()))?;
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .with_context(|| format!("log {}: cannot open", path.display()))?;
    let (writer, guard) = tracing_appender::non_blocking(file);
    // A second console in the same process (tests) keeps the first subscriber.
    let _ = tracing_subscriber::fmt().with_writer(writer).with_max_level(level).with_ansi(false).try_init();
    Ok(guard)
}

/// The console's series: every case of the file `spec` names (or of the bundled set, at the
/// case `bundled` names by id, else its first), at the case `spec` or `bundled` names.
fn console_series(home: &Home, spec: Option<&str>, bundled: Option<&str>) -> Result<crate::tui::series::Series> {
    use crate::tui::series::{Series, Source};
    let Some(spec) = spec else {
        let cases = bundled_cases(home)?;
        let index = match bundled {
            None => 0,
            Some(id) => cases.iter().position(|c| c.id == id).with_context(|| {
                format!(
                    "its case {id} of the bundled set is not in this build's set; start a new session without --resume"
                )
            })?,
        };
        return Ok(Series::new(Source::Bundled, cases, index));
    };
    let picked = dataset::format::load_case_in(spec, home)?;
    Ok(Series::new(Source::File(picked.file.to_string()), picked.cases, picked.index))
}

async fn learn(mut args: LearnArgs) -> Result<()> {
    args.log.start()?;
    args.engine.sample_seed = Some(args.seed);
    let home = args.engine.objects.home_of_case(args.case.as_deref())?;
    let (case, scenario) = case_and_scenario(home, args.case.as_deref(), args.scenario)?;
    let scenario = &scenario;
    let method = parse_method(&args.method)?;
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
        solve_on(&args.engine.backend()?, method, args.engine.learner()?, ctx, user.as_mut(), args.seed).await?;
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

async fn plan(args: PlanArgs) -> Result<()> {
    if let Some(png) = &args.png {
        check_writable(png)?;
    }
    let home = args.engine.objects.home_of_case(args.case.as_deref())?;
    let (case, scenario) = case_and_scenario(home, args.case.as_deref(), args.scenario)?;
    let reasoner = Method::Apricot.chosen(&args.engine.backend()?)?;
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
    let grounded = if args.complete {
        let Some(rules) = preference.rules() else {
            let preference = preference.shown(home);
            bail!("--complete searches over the rule language; the {choice} preference is free text: {preference}")
        };
        let hint = reasoner.plan(ctx, rules, None).await?;
        let r = complete::plan(&world, home, rules, &scenario.objects_to_put_away, Some(&hint), complete::NODE_BUDGET);
        match r.verdict {
            complete::Verdict::Optimal => {
                println!("complete planner: best possible plan ({})", count(r.nodes, "search node"))
            }
            complete::Verdict::GaveUp { nodes } => {
                println!("complete planner: gave up after {}; best plan found so far", count(nodes, "search node"))
            }
        }
        grounding::Grounded { placements: r.placements, unplaced: r.unplaced }
    } else {
        let refined = refine::plan_and_ground(&reasoner, ctx, &preference, &world, refine::ATTEMPTS).await?;
        println!(
            "attempts: {} (beam search, beam {}, {} positions per region)",
            refined.attempts,
            grounding::BEAM,
            grounding::SAMPLES
        );
        refined.grounded
    };
    println!("preference ({}): {}", args.preference, preference.shown(home));
    println!("placements (x = left edge, y = shelf floor):");
    for p in &grounded.placements {
        println!(
            "  {:<16} {:<26} x = {:.3}  y = {:.2}  ({} × {})",
            home.name(p.object),
            home.place_name(p.location),
            p.rect.x,
            p.rect.y,
            p.rect.w,
            p.rect.h
        );
    }
    if grounded.unplaced.is_empty() {
        println!("every object fits");
    } else {
        let names: Vec<&str> = grounded.unplaced.iter().map(|&o| home.name(o)).collect();
        println!("did not fit: {}", names.join(", "));
    }
    if let Some(path) = &args.png {
        picture::save_png(path, &picture::render(home, &world, &grounded.placements, &grounded.unplaced))
            .map_err(anyhow::Error::msg)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

fn scan(args: &ScanArgs) -> Result<()> {
    use crate::world::fridge3d::{Depths, Fridge3D, PointCloud};
    let home = args.objects.load()?;
    let fridge = match &args.model {
        Some(path) => Fridge3D::load(path)?,
        None => Fridge3D::for_layout(&home.layout)?,
    };
    let object = home.id(&args.object).with_context(|| format!("--object: {}", home.unknown(&args.object)))?;
    let depths = Depths::builtin()?;
    let shape = fridge.object_box(home, &depths, object)?;
    let (cloud, cloud_name) = match &args.cloud {
        Some(path) => (PointCloud::load_ply(path)?, path.display().to_string()),
        None if fridge.is_own_geometry() => {
            let points = crate::world::fridge3d::empty_cloud(&fridge, crate::world::fridge3d::SAMPLE_SEED);
            (PointCloud::from_points(points), format!("the empty {} fridge, sampled from its layout", home.layout.name))
        }
        None => (PointCloud::sample()?, crate::world::fridge3d::SAMPLE_NAME.to_string()),
    };
    let size = shape.size;
    let smallest_half = size.x.min(size.y).min(size.z) / 2.0;
    if args.margin >= smallest_half {
        bail!(
            "--margin {} must be smaller than half the object's smallest side ({smallest_half:.3} m), or no point could ever hit it",
            args.margin
        );
    }
    if cloud.is_empty() {
        eprintln!("warning: {cloud_name} has no points: every place looks free");
    }
    println!(
        "{} from {}; {} is {:.3} × {:.3} × {:.3} m",
        count(cloud.len(), "point"),
        cloud_name,
        args.object,
        size.x,
        size.y,
        size.z
    );
    if fridge.assumes_depth(home, &depths, object) {
        println!("  (assets/depths.tsv has no depth for {}: taken as its width, {:.3} m)", args.object, size.z);
    }
    for l in home.places() {
        let region = fridge.region(&home.layout, l);
        let grid = fridge.grid(region, &shape, args.nx, args.nz).len();
        let free = fridge.free_placements(&cloud, region, &shape, args.nx, args.nz, args.margin);
        match free.first() {
            Some(f) => println!(
                "  {:<26} {:>3} of {:>3} free, e.g. foot at x = {:.3}, y = {:.3}, z = {:.3}",
                home.place_name(l),
                free.len(),
                grid,
                f.x,
                f.y,
                f.z
            ),
            None => println!("  {:<26} {:>3} of {:>3} free", home.place_name(l), 0, grid),
        }
    }
    Ok(())
}

async fn bench_planner(args: PlannerBenchArgs) -> Result<()> {
    use crate::bench::planner::{self, PlannerMethod};
    if let Some(out) = &args.out {
        check_writable(out)?;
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

async fn bench(mut args: BenchArgs) -> Result<()> {
    args.log.start()?;
    args.engine.sample_seed = Some(args.seed);
    let dataset = args.dataset.clone().context("--dataset is required")?;
    if let Some(out) = &args.out {
        check_writable(out)?;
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
    let run = async {
        for &method in &methods {
            let record = results.methods.entry(method.name().to_string()).or_default();
            for (ci, case) in cases.iter().enumerate() {
                for si in 0..case.scenarios.len() {
                    if interrupted.load(std::sync::atomic::Ordering::SeqCst) {
                        bail!("interrupted (Ctrl-C) before case {} scenario {si}: {}", case.id, method.name());
                    }
                    let at = || format!("{}: case {} scenario {si}: {}", dataset.display(), case.id, method.name());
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
    if let Err(e) = run.await {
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

/// Solves a scenario with `method` on the chosen back end; also what its reasoning cost.
async fn solve_on(
    backend: &Backend,
    method: Method,
    learner: LearnerConfig,
    ctx: Context<'_>,
    user: &mut dyn User,
    seed: u64,
) -> Result<(Solved, crate::usage::Usage, Option<crate::reasoner::llm::health::Health>)> {
    let reasoner = method.chosen(backend)?;
    let solved = crate::bench::methods::solve_chosen(method, &reasoner, learner, ctx, user, seed).await?;
    warn_fallbacks(&reasoner);
    Ok((solved, reasoner.usage(), reasoner.llm().map(|r| r.health())))
}

/// Says so when the model's candidates were replaced by the engine's.
fn warn_fallbacks(reasoner: &Chosen) {
    if reasoner.fallbacks() > 0 {
        eprintln!("warning: the model proposed no usable candidate; the embedded engine's candidates were used");
    }
}

fn cannot_create(path: &std::path::Path) -> String {
    format!("{}: cannot create", path.display())
}

/// Fails now, naming `path`, if the file could not be written later, so that no work is done for
/// nothing. Neither creates nor changes the file.
fn check_writable(path: &std::path::Path) -> Result<()> {
    let cannot = || cannot_create(path);
    if path.is_dir() {
        bail!("{}: it is a folder", cannot());
    }
    if path.exists() {
        std::fs::OpenOptions::new().append(true).open(path).with_context(cannot)?;
    } else {
        std::fs::OpenOptions::new().write(true).create_new(true).open(path).with_context(cannot)?;
        std::fs::remove_file(path).with_context(cannot)?;
    }
    Ok(())
}

fn write_json(path: &Path, value: &serde_json::Value) -> Result<()> {
    let mut f = std::fs::File::create(path).with_context(|| cannot_create(path))?;
    serde_json::to_writer_pretty(&mut f, value)?;
    writeln!(f)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The engine's flags as the command line gives them with nothing set.
    fn default_engine() -> EngineArgs {
        #[derive(clap::Parser)]
        struct Only {
            #[command(flatten)]
            engine: EngineArgs,
        }
        <Only as clap::Parser>::try_parse_from(["apricot"]).unwrap().engine
    }

    /// A journal that records the near-best share resumes with it; one from before it was
    /// recorded resumes with the pure information-gain choice that wrote it.
    #[test]
    fn a_journal_without_near_best_resumes_with_the_choice_that_wrote_it() {
        let mut engine = default_engine();
        assert_eq!(engine.near_best, crate::learner::NEAR_BEST);
        engine.apply(&[("near_best".into(), "0.1".into())]).unwrap();
        assert_eq!(engine.near_best, 0.1);
        engine.apply(&[("epsilon".into(), "0.02".into())]).unwrap();
        assert_eq!((engine.near_best, engine.epsilon), (0.0, 0.02));
        let err = engine.apply(&[("near_best".into(), "1.5".into())]).unwrap_err().to_string();
        assert!(err.contains("near_best") && err.contains("1.5"), "{err}");
    }

    /// The console's series starts at the case asked for, read from one file or the bundled set,
    /// and a bundled case this build does not have is refused with what to do instead.
    #[test]
    fn the_console_series_starts_at_the_named_case() {
        let home = Home::paper();
        let bundled = console_series(home, None, None).unwrap();
        assert_eq!(bundled.index, 0);
        let id = bundled.cases[3].id.clone();
        assert_eq!(console_series(home, None, Some(&id)).unwrap().index, 3);
        let err = console_series(home, None, Some("no-such-case")).unwrap_err().to_string();
        assert!(err.contains("no-such-case") && err.contains("without --resume"), "{err}");

        let file = std::env::temp_dir().join(format!("apricot-series-{}.json", std::process::id()));
        std::fs::write(&file, BUNDLED_TEXT).unwrap();
        let path = file.to_str().unwrap();
        let series = console_series(home, Some(&format!("{path}:{id}")), None).unwrap();
        assert_eq!((series.index, series.cases.len()), (3, bundled.cases.len()));
        assert!(matches!(&series.source, crate::tui::series::Source::File(f) if f == path));
        assert_eq!(console_series(home, Some(path), None).unwrap().index, 0);
        let err = console_series(home, Some(&format!("{path}:no-such-case")), None).unwrap_err().to_string();
        assert!(err.contains("no case with id 'no-such-case'"), "{err}");
        std::fs::remove_file(&file).unwrap();
    }
}
