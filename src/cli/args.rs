//! The arguments several commands share: the engine's (`--epsilon`, `--prior`, `--reasoner`,
//! the language model's flags), the world's (`--fridge`, `--catalog`) and the standard-error
//! log's (`--log-level`), with what each turns into; and the engine settings a session journal
//! records and resumes with.

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Args;

use crate::dataset;
use crate::fridge::{Home, WorldName};
use crate::learner::LearnerConfig;
use crate::llm::LlmConfig;
use crate::reasoner::chosen::Backend;
use crate::reasoner::embedded::EmbeddedConfig;
use crate::reasoner::prior::Prior;
use crate::values;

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
    /// P(a demonstrated placement is a slip: the person put the object where their own rule
    /// would not), as the evidence assumes (at least 0 and below 0.5; 0 takes the
    /// demonstrations as infallible).
    #[arg(long, default_value_t = crate::reasoner::embedded::DEFAULT_DEMO_SLIP, value_parser = values::DEMO_SLIP.parser(), allow_negative_numbers = true)]
    pub demo_slip: f64,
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
    pub(super) fn home(&self, file: Option<&Path>) -> Result<&'static Home> {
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
    pub(super) fn load(&self) -> Result<&'static Home> {
        self.home(None)
    }

    /// The home of a run reading the case a `FILE[:ID]` spec names (the bundled set without one).
    pub(super) fn home_of_case(&self, spec: Option<&str>) -> Result<&'static Home> {
        let file = spec.map(dataset::format::case_spec).transpose()?.map(|(file, _)| Path::new(file));
        self.home(file)
    }
}

impl EngineArgs {
    pub(super) fn reasoner(&self) -> Result<EmbeddedConfig> {
        let prior = Prior::named(&self.prior).map_err(|e| anyhow::anyhow!("--prior: {e}"))?;
        Ok(EmbeddedConfig {
            prior,
            answer_noise: self.answer_noise,
            demo_slip: self.demo_slip,
            ..EmbeddedConfig::default()
        })
    }

    /// The reasoner the flags choose, with its configuration checked.
    pub(super) fn backend(&self) -> Result<Backend> {
        let exact = self.reasoner()?;
        if self.reasoner != "llm" {
            return Ok(Backend::Embedded(exact));
        }
        Ok(Backend::Llm { llm: Box::new(self.llm("--reasoner llm")?), exact })
    }

    /// The language model's configuration (`--llm-config`, `--llm-url`, the environment),
    /// checked; `flag` is what asked for it, for the error.
    pub(super) fn llm(&self, flag: &str) -> Result<LlmConfig> {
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
    pub(super) fn llm_client(&self, flag: &str) -> Result<crate::llm::LlmClient> {
        crate::llm::LlmClient::new(self.llm(flag)?).map_err(|e| anyhow::anyhow!("{flag}: {e}"))
    }

    pub(super) fn learner(&self) -> Result<LearnerConfig> {
        Ok(LearnerConfig {
            epsilon: self.epsilon,
            max_questions: self.max_questions,
            near_best: self.near_best,
            ..LearnerConfig::default()
        })
    }
}

impl EngineArgs {
    /// The settings as (flag, value) pairs, for the session journal.
    pub(super) fn settings(&self) -> Vec<(String, String)> {
        vec![
            ("epsilon".into(), self.epsilon.to_string()),
            ("max_questions".into(), self.max_questions.to_string()),
            ("near_best".into(), self.near_best.to_string()),
            ("answer_noise".into(), self.answer_noise.to_string()),
            ("demo_slip".into(), self.demo_slip.to_string()),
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
    /// choice, so it resumes with that choice; one from before `demo_slip`, by evidence that
    /// took the demonstrations as infallible.
    pub(super) fn apply(&mut self, settings: &[(String, String)]) -> Result<()> {
        let recorded = |name: &str| settings.iter().any(|(key, _)| key == name);
        if !recorded("near_best") {
            self.near_best = 0.0;
        }
        if !recorded("demo_slip") {
            self.demo_slip = 0.0;
        }
        for (key, value) in settings {
            let bad = |why: String| anyhow::anyhow!("journal: engine setting {key} = '{value}': {why}");
            match key.as_str() {
                "epsilon" => self.epsilon = values::EPSILON.parse(value).map_err(bad)?,
                "max_questions" => self.max_questions = values::MAX_QUESTIONS.parse(value).map_err(bad)?,
                "near_best" => self.near_best = values::NEAR_BEST.parse(value).map_err(bad)?,
                "answer_noise" => self.answer_noise = values::ANSWER_NOISE.parse(value).map_err(bad)?,
                "demo_slip" => self.demo_slip = values::DEMO_SLIP.parse(value).map_err(bad)?,
                "prior" => self.prior = value.clone(),
                "fridge" => self.objects.fridge = Some(value.clone()).filter(|v| !v.is_empty()),
                "catalog" => self.objects.catalog = Some(value).filter(|v| !v.is_empty()).map(PathBuf::from),
                _ => return Err(bad("not an engine setting".into())),
            }
        }
        Ok(())
    }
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
    pub(super) fn start(&self) -> Result<()> {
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
}
