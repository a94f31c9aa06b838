//! The methods compared by the benchmark, each one reasoner configuration plus one learner
//! configuration, and how one of the engine's solves one scenario with one user (`chosen` runs
//! any method, the language-model baselines of `qa` too).

use std::time::Instant;

use crate::learner::{Answer, LearnerConfig, Selection, Session, StopReason};
use crate::llm::LlmConfig;
use crate::plan::SemanticPlan;
use crate::reasoner::chosen::{Backend, Chosen};
use crate::reasoner::embedded::{Embedded, EmbeddedConfig};
use crate::reasoner::llm::LlmReasoner;
use crate::reasoner::{Candidate, Context, Provenance, Reasoner, ReasonerError, evidence};
use crate::user::User;

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Method {
    /// The full hypothesis space of the embedded engine.
    Apricot,
    /// The paper's method and hyperparameters: N = 5 candidates, M = 2 questions per pair,
    /// ε = 0.07, each question about one category, always the most informative one.
    ApricotPaper,
    /// APRICOT's candidates and termination, questions chosen at random.
    RandomQuestions,
    /// The most probable preference from the demonstrations; no questions.
    NonInteractive,
    /// The paper's baseline: a language model asks questions of its own choosing, then states
    /// the preference (`bench::qa`). Needs `--reasoner llm`.
    LlmQa,
    /// The paper's baseline: a language model proposes candidates, asks questions of its own
    /// choosing, then picks one (`bench::qa`). Needs `--reasoner llm`.
    CandLlmQa,
}

impl Method {
    pub const ALL: [Method; 4] =
        [Method::Apricot, Method::ApricotPaper, Method::RandomQuestions, Method::NonInteractive];

    pub fn name(self) -> &'static str {
        match self {
            Method::Apricot => "apricot",
            Method::ApricotPaper => "apricot-paper",
            Method::RandomQuestions => "random-questions",
            Method::NonInteractive => "non-interactive",
            Method::LlmQa => "llm-qa",
            Method::CandLlmQa => "cand-llm-qa",
        }
    }

    /// The methods that only a language model can run.
    pub const LLM_ONLY: [Method; 2] = [Method::LlmQa, Method::CandLlmQa];

    pub fn needs_llm(self) -> bool {
        Method::LLM_ONLY.contains(&self)
    }

    pub fn parse(text: &str) -> Option<Method> {
        Method::ALL.into_iter().chain(Method::LLM_ONLY).find(|m| m.name() == text.trim())
    }

    pub fn reasoner(self, base: &EmbeddedConfig) -> Embedded {
        let mut config = base.clone();
        if self == Method::ApricotPaper {
            config.candidates = Some(5);
        }
        Embedded::new(config)
    }

    /// The method on a language model: its candidates (the config's N), read into the rule
    /// language; `apricot-paper` weighs them equally, as the paper does.
    pub fn llm_reasoner(self, llm: &LlmConfig, exact: &EmbeddedConfig) -> Result<LlmReasoner, ReasonerError> {
        let reasoner = LlmReasoner::new(llm.clone(), exact.clone())?;
        Ok(if self == Method::ApricotPaper { reasoner.uniform() } else { reasoner })
    }

    /// The method's reasoner on the chosen back end.
    pub fn chosen(self, backend: &Backend) -> Result<Chosen, ReasonerError> {
        Ok(match backend {
            Backend::Embedded(config) => Chosen::Embedded(self.reasoner(config)),
            Backend::Llm { llm, exact } => Chosen::Llm(std::sync::Arc::new(self.llm_reasoner(llm, exact)?)),
        })
    }

    pub fn learner(self, base: LearnerConfig, seed: u64) -> LearnerConfig {
        match self {
            Method::Apricot | Method::NonInteractive | Method::LlmQa | Method::CandLlmQa => base,
            Method::ApricotPaper => LearnerConfig {
                questions_per_pair: 2,
                every_question: false,
                epsilon: crate::learner::PAPER_EPSILON,
                join_questions: false,
                near_best: 0.0,
                ..base
            },
            Method::RandomQuestions => LearnerConfig { selection: Selection::Random { seed }, ..base },
        }
    }
}

/// One question asked, the learner's chance of a yes before it, its answer, and the asked-about
/// factor's posterior right after it.
#[derive(Clone, Debug)]
pub struct Step {
    pub question: String,
    /// `None` for methods that keep no posterior.
    pub expected_yes: Option<f64>,
    pub answer: Option<Answer>,
    pub posterior: Vec<(String, f64)>,
}

/// What one method did on one scenario.
#[derive(Clone, Debug)]
pub struct Solved {
    pub queries: Vec<Step>,
    /// The user was gone (their input ended) when question `queries.len() + 1` was put: the
    /// session stopped there, short of its own termination test.
    pub user_gone: bool,
    /// The winning candidate: in the rule language or free text.
    pub preference: Candidate,
    pub plan: SemanticPlan,
    pub stop: Option<StopReason>,
    pub expected_disadvantage: f64,
    pub seconds: f64,
    /// Who proposed the candidates (or, for the language-model baselines, the final answer).
    pub provenance: Provenance,
    /// The demonstrated placements the learner took for slips.
    pub slips: Vec<crate::reasoner::evidence::Slip>,
}

/// Runs a prepared learner against a user until it stops or the user is gone (then the flag is
/// true). Only question text goes to the user.
pub async fn converse<R: Reasoner>(
    session: &mut Session,
    reasoner: &R,
    ctx: Context<'_>,
    user: &mut dyn User,
) -> Result<(Vec<Step>, bool), ReasonerError> {
    let mut steps = Vec::new();
    while let Some(q) = session.next_question() {
        let question = session.questions[q].question.text.clone();
        let expected_yes = Some(session.p_yes(q));
        let Ok(answer) = user.answer(&question) else { return Ok((steps, true)) };
        session.answer(reasoner, ctx, q, answer).await?;
        let posterior = session.candidates(ctx.home, session.questions[q].factor);
        steps.push(Step { question, expected_yes, answer, posterior });
    }
    Ok((steps, false))
}

/// Solves the scenario of `ctx` (a case's demonstrations and one of its scenarios, objects named
/// in the run's catalog) with `method`, asking `user`.
pub async fn solve<R: Reasoner>(
    method: Method,
    reasoner: &R,
    learner_config: LearnerConfig,
    ctx: Context<'_>,
    user: &mut dyn User,
    seed: u64,
) -> Result<Solved, ReasonerError> {
    let start = Instant::now();
    let mut session = Session::prepare(reasoner, ctx, method.learner(learner_config, seed)).await?;
    let (outcome, queries, user_gone) = if method == Method::NonInteractive {
        (session.map_outcome(), Vec::new(), false)
    } else {
        let (steps, gone) = converse(&mut session, reasoner, ctx, user).await?;
        (session.outcome(), steps, gone)
    };
    // What the learned preference says of the demonstrations: the placements it takes for slips.
    let slips = match &outcome.preference {
        Candidate::Rules(p) => evidence::slips(ctx.home, p, ctx.demonstrations),
        Candidate::Text(_) => Vec::new(),
    };
    Ok(Solved {
        queries,
        user_gone,
        preference: outcome.preference,
        plan: outcome.plan,
        stop: session.stop_reason(),
        expected_disadvantage: outcome.expected_disadvantage,
        seconds: start.elapsed().as_secs_f64(),
        provenance: session.provenance().clone(),
        slips,
    })
}
