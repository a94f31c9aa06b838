//! The reasoner a run chose on its command line (`--reasoner embedded|llm`), as one type that
//! every face holds: the console, `learn`, `plan` and `bench` work on either back end without
//! knowing which. `Backend` is the checked configuration; `Chosen` the reasoner built from it.

use std::sync::Arc;

use super::embedded::{Embedded, EmbeddedConfig};
use super::llm::LlmReasoner;
use super::{Candidate, Context, HypothesisSpace, PlanFeedback, Question, Reasoner, ReasonerError, Usage};
use crate::likelihood::Likelihood;
use crate::llm::LlmConfig;
use crate::plan::SemanticPlan;
use crate::preference::Preference;

/// Which back end, configured.
#[derive(Clone)]
pub enum Backend {
    Embedded(EmbeddedConfig),
    /// A language model proposes; the embedded engine (`exact`) does the exact work.
    Llm {
        llm: Box<LlmConfig>,
        exact: EmbeddedConfig,
    },
}

impl Backend {
    pub fn is_llm(&self) -> bool {
        matches!(self, Backend::Llm { .. })
    }
}

/// A reasoner on the chosen back end. Cloning shares the language model's client (its cache,
/// its bound on requests in flight and its meter).
#[derive(Clone)]
pub enum Chosen {
    Embedded(Embedded),
    Llm(Arc<LlmReasoner>),
}

impl From<Embedded> for Chosen {
    fn from(e: Embedded) -> Chosen {
        Chosen::Embedded(e)
    }
}

impl Chosen {
    /// How many times the model proposed nothing usable and the engine's candidates were used.
    pub fn fallbacks(&self) -> usize {
        match self {
            Chosen::Embedded(_) => 0,
            Chosen::Llm(r) => r.fallbacks(),
        }
    }

    /// The language model's client, when the back end has one.
    pub fn llm(&self) -> Option<&LlmReasoner> {
        match self {
            Chosen::Embedded(_) => None,
            Chosen::Llm(r) => Some(r),
        }
    }
}

/// The same call on whichever back end this is.
macro_rules! on_backend {
    ($self:ident, $r:ident => $call:expr) => {
        match $self {
            Chosen::Embedded($r) => $call,
            Chosen::Llm($r) => $call,
        }
    };
}

impl Reasoner for Chosen {
    async fn propose(&self, ctx: Context<'_>) -> Result<HypothesisSpace, ReasonerError> {
        on_backend!(self, r => r.propose(ctx).await)
    }

    async fn plan(
        &self,
        ctx: Context<'_>,
        pref: &Preference,
        feedback: Option<&PlanFeedback>,
    ) -> Result<SemanticPlan, ReasonerError> {
        on_backend!(self, r => r.plan(ctx, pref, feedback).await)
    }

    async fn score(
        &self,
        ctx: Context<'_>,
        plan: &SemanticPlan,
        prefs: &[&Preference],
    ) -> Result<Vec<f64>, ReasonerError> {
        on_backend!(self, r => r.score(ctx, plan, prefs).await)
    }

    async fn questions(
        &self,
        ctx: Context<'_>,
        a: &Preference,
        b: &Preference,
        max: usize,
    ) -> Result<Vec<Question>, ReasonerError> {
        on_backend!(self, r => r.questions(ctx, a, b, max).await)
    }

    async fn p_yes(
        &self,
        ctx: Context<'_>,
        question: &Question,
        prefs: &[&Preference],
    ) -> Result<Vec<f64>, ReasonerError> {
        on_backend!(self, r => r.p_yes(ctx, question, prefs).await)
    }

    async fn p_yes_many(
        &self,
        ctx: Context<'_>,
        questions: &[Question],
        candidates: &[Candidate],
    ) -> Vec<Result<Likelihood, ReasonerError>> {
        on_backend!(self, r => r.p_yes_many(ctx, questions, candidates).await)
    }

    fn usage(&self) -> Usage {
        on_backend!(self, r => r.usage())
    }

    async fn plan_for(
        &self,
        ctx: Context<'_>,
        candidate: &Candidate,
        feedback: Option<&PlanFeedback>,
    ) -> Result<SemanticPlan, ReasonerError> {
        on_backend!(self, r => r.plan_for(ctx, candidate, feedback).await)
    }

    async fn score_for(
        &self,
        ctx: Context<'_>,
        plan: &SemanticPlan,
        candidates: &[Candidate],
    ) -> Result<Vec<f64>, ReasonerError> {
        on_backend!(self, r => r.score_for(ctx, plan, candidates).await)
    }

    async fn plan_many(&self, ctx: Context<'_>, candidates: &[Candidate]) -> Vec<Result<SemanticPlan, ReasonerError>> {
        on_backend!(self, r => r.plan_many(ctx, candidates).await)
    }

    async fn score_many(
        &self,
        ctx: Context<'_>,
        plans: &[&SemanticPlan],
        factors: &[&[Candidate]],
    ) -> Result<Vec<Vec<Vec<f64>>>, ReasonerError> {
        on_backend!(self, r => r.score_many(ctx, plans, factors).await)
    }

    async fn questions_for(
        &self,
        ctx: Context<'_>,
        a: &Candidate,
        b: &Candidate,
        max: usize,
    ) -> Result<Vec<Question>, ReasonerError> {
        on_backend!(self, r => r.questions_for(ctx, a, b, max).await)
    }

    async fn p_yes_for(
        &self,
        ctx: Context<'_>,
        question: &Question,
        candidates: &[Candidate],
    ) -> Result<Vec<f64>, ReasonerError> {
        on_backend!(self, r => r.p_yes_for(ctx, question, candidates).await)
    }

    async fn every_question(
        &self,
        ctx: Context<'_>,
        candidates: &[Candidate],
    ) -> Result<Option<Vec<Question>>, ReasonerError> {
        on_backend!(self, r => r.every_question(ctx, candidates).await)
    }
}
