//! The reasoning roles the paper gives an LLM, behind one trait: propose candidate preferences,
//! plan for a preference, score a plan, propose questions that separate two candidates, and
//! estimate how a person with a given preference would answer. `embedded` is the exact offline
//! engine; an HTTP-backed implementation plugs in beside it. Methods take `&self` and return
//! `Send` futures, so callers can issue many calls at once and spawn them on the runtime; errors
//! say which role failed and what kind of failure it was, and every back end meters its calls.
//! The learner reasons over `Candidate`s, in the rule language or free text; the `*_for` roles
//! take them, and a back end that has no words for free text keeps their defaults (rules only).

pub mod candidate;
pub mod chosen;
pub mod embedded;
pub mod evidence;
pub mod llm;
pub mod prior;
pub mod provenance;
pub mod usage;

pub use candidate::Candidate;
pub use provenance::Provenance;
pub use usage::{Meter, Role, RoleUsage, Usage};

use futures::future::join_all;

use crate::dataset::{Demonstration, Scenario};
use crate::fridge::{Home, Location, LocationSet, ObjectId};
use crate::likelihood::Likelihood;
use crate::plan::SemanticPlan;
use crate::preference::Preference;
use crate::question::Query;

/// What every role sees: the demonstrations and the scenario to solve. Never the ground truth.
#[derive(Clone, Copy)]
pub struct Context<'a> {
    pub home: &'a Home,
    pub demonstrations: &'a [Demonstration],
    pub scenario: &'a Scenario,
}

/// One candidate: a (possibly partial) preference, or free text, and its prior weight.
#[derive(Clone, Debug, PartialEq)]
pub struct Hypothesis {
    pub candidate: Candidate,
    pub prior: f64,
}

/// Candidates that are mutually exclusive; exactly one of them is the person's. A factor may
/// cover a single category (the embedded engine's factors) or whole preferences (an LLM's N
/// sampled candidates form one factor).
#[derive(Clone, Debug, PartialEq)]
pub struct Factor {
    pub label: String,
    pub hypotheses: Vec<Hypothesis>,
}

/// One component of a mixture prior: its weight and, per factor, a weight per hypothesis.
#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    pub weight: f64,
    pub factor_weights: Vec<Vec<f64>>,
}

/// Factors of candidates: a complete candidate preference picks one hypothesis from each. The
/// prior is either independent per factor (no components: each hypothesis' `prior`) or a
/// mixture of independent components, which can state joint knowledge exactly.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HypothesisSpace {
    pub factors: Vec<Factor>,
    pub components: Vec<Component>,
    /// Who proposed the candidates (the engine, the model, or the engine standing in).
    pub provenance: Provenance,
}

/// A yes/no question: the text a person reads and, when the asker built it from the question
/// language, its structured form.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Question {
    pub text: String,
    pub query: Option<Query>,
}

impl Question {
    pub fn from_query(home: &Home, query: Query) -> Question {
        Question { text: query.text(home), query: Some(query) }
    }

    /// The structured form, read from the text when the asker did not supply it.
    pub fn meaning(&self, home: &Home) -> Option<Query> {
        self.query.or_else(|| Query::parse(home, &self.text))
    }
}

/// What the planner learned from a failed attempt: objects that did not fit where planned, and
/// how much room the world model found at each place (the widest free stretch of floor, in
/// `Location::index` order) before the attempt.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlanFeedback {
    pub did_not_fit: Vec<(ObjectId, Location)>,
    pub room: Vec<f64>,
    /// Half-shelves that an object needed (the only places its rule allowed) but found taken:
    /// objects with a choice should go elsewhere.
    pub keep_free: LocationSet,
}

/// What kind of failure a reasoning role met: what an operator can do about it differs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The back end could not be reached, or the connection broke.
    Transport,
    /// The back end did not answer in time.
    Timeout,
    /// The back end asked us to slow down (or the quota is used up).
    RateLimited,
    /// The back end answered, but not with something usable (unreadable, unknown objects, numbers
    /// out of range, no candidate at all).
    InvalidOutput,
    /// The back end declined the request.
    Refused,
    /// The back end is set up wrongly (key, model name, URL).
    Configuration,
    /// The operator cancelled the work (a key, Ctrl-C).
    Cancelled,
    /// The case itself cannot be reasoned about (e.g. a demonstration that cannot be replayed).
    Input,
}

/// A reasoning role's failure: which role (none for a back end that could not be set up at all),
/// what kind, and a message for the operator.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{message}", role.map_or(String::new(), |r| format!("{r}: ")))]
pub struct ReasonerError {
    pub role: Option<Role>,
    pub kind: ErrorKind,
    pub message: String,
}

impl ReasonerError {
    pub fn new(role: Role, kind: ErrorKind, message: impl Into<String>) -> ReasonerError {
        ReasonerError { role: Some(role), kind, message: message.into() }
    }

    /// A failure before any role ran: the back end's configuration.
    pub fn setup(kind: ErrorKind, message: impl Into<String>) -> ReasonerError {
        ReasonerError { role: None, kind, message: message.into() }
    }
}

/// The reasoning roles. Implementations must be deterministic for the embedded engine and may
/// be stochastic for LLM back ends. Every future is `Send`, so a caller can spawn the work on the
/// runtime; the roles the learner asks many times at once (rewards, answer likelihoods) take a
/// slice of candidates, so that a remote back end can answer them in one request.
pub trait Reasoner: Sync {
    /// Candidate preferences consistent with the demonstrations, as independent factors.
    fn propose(&self, ctx: Context<'_>) -> impl Future<Output = Result<HypothesisSpace, ReasonerError>> + Send;

    /// A semantic plan for the scenario that satisfies `pref` as well as possible.
    fn plan(
        &self,
        ctx: Context<'_>,
        pref: &Preference,
        feedback: Option<&PlanFeedback>,
    ) -> impl Future<Output = Result<SemanticPlan, ReasonerError>> + Send;

    /// R(plan, pref) for each of `prefs`: satisfied placements over all placements; placements
    /// of categories a partial preference does not cover count as unsatisfied.
    fn score(
        &self,
        ctx: Context<'_>,
        plan: &SemanticPlan,
        prefs: &[&Preference],
    ) -> impl Future<Output = Result<Vec<f64>, ReasonerError>> + Send;

    /// Up to `max` yes/no questions whose answers differ between `a` and `b`.
    fn questions(
        &self,
        ctx: Context<'_>,
        a: &Preference,
        b: &Preference,
        max: usize,
    ) -> impl Future<Output = Result<Vec<Question>, ReasonerError>> + Send;

    /// P(yes | question, pref) for each of `prefs`: how likely a person holding it answers yes.
    fn p_yes(
        &self,
        ctx: Context<'_>,
        question: &Question,
        prefs: &[&Preference],
    ) -> impl Future<Output = Result<Vec<f64>, ReasonerError>> + Send;

    /// Every question this back end can ask that some two of `candidates` (one factor's)
    /// answer differently, when it can list them all; `None` (the default) when it can only
    /// write questions for a pair at a time (`questions`).
    fn every_question(
        &self,
        _ctx: Context<'_>,
        _candidates: &[Candidate],
    ) -> impl Future<Output = Result<Option<Vec<Question>>, ReasonerError>> + Send {
        async { Ok(None) }
    }

    /// What the roles have cost so far.
    fn usage(&self) -> Usage;

    /// `plan` for a candidate of either kind; free text needs a back end with words.
    fn plan_for(
        &self,
        ctx: Context<'_>,
        candidate: &Candidate,
        feedback: Option<&PlanFeedback>,
    ) -> impl Future<Output = Result<SemanticPlan, ReasonerError>> + Send {
        async move { self.plan(ctx, rules_only(Role::Plan, [candidate])?[0], feedback).await }
    }

    /// `score` for candidates of either kind.
    fn score_for(
        &self,
        ctx: Context<'_>,
        plan: &SemanticPlan,
        candidates: &[Candidate],
    ) -> impl Future<Output = Result<Vec<f64>, ReasonerError>> + Send {
        async move { self.score(ctx, plan, &rules_only(Role::Score, candidates)?).await }
    }

    /// `plan_for` (without feedback) for each of `candidates`, in order. A back end that can
    /// share the work out among the cores (the embedded engine) does it here.
    fn plan_many(
        &self,
        ctx: Context<'_>,
        candidates: &[Candidate],
    ) -> impl Future<Output = Vec<Result<SemanticPlan, ReasonerError>>> + Send {
        join_all(candidates.iter().map(move |c| self.plan_for(ctx, c, None)))
    }

    /// `score_for` of each of `plans` for each factor's `candidates`: per plan, one reward row
    /// per factor. The default asks plan by plan, factor by factor; the embedded engine shares
    /// the plans out among the cores.
    fn score_many(
        &self,
        ctx: Context<'_>,
        plans: &[&SemanticPlan],
        factors: &[&[Candidate]],
    ) -> impl Future<Output = Result<Vec<Vec<Vec<f64>>>, ReasonerError>> + Send {
        async move {
            let mut out = Vec::with_capacity(plans.len());
            for plan in plans {
                let mut rows = Vec::with_capacity(factors.len());
                for candidates in factors {
                    rows.push(self.score_for(ctx, plan, candidates).await?);
                }
                out.push(rows);
            }
            Ok(out)
        }
    }

    /// `questions` for candidates of either kind.
    fn questions_for(
        &self,
        ctx: Context<'_>,
        a: &Candidate,
        b: &Candidate,
        max: usize,
    ) -> impl Future<Output = Result<Vec<Question>, ReasonerError>> + Send {
        async move {
            let rules = rules_only(Role::Questions, [a, b])?;
            self.questions(ctx, rules[0], rules[1], max).await
        }
    }

    /// [`Reasoner::p_yes_for`] for each of `questions`, about the same candidates: one list of
    /// likelihoods per question, in order. A back end that can share work across the questions
    /// (the embedded engine) does it here.
    fn p_yes_many(
        &self,
        ctx: Context<'_>,
        questions: &[Question],
        candidates: &[Candidate],
    ) -> impl Future<Output = Vec<Result<Likelihood, ReasonerError>>> + Send {
        let each = questions
            .iter()
            .map(move |q| async move { Ok(Likelihood::new(&self.p_yes_for(ctx, q, candidates).await?)) });
        join_all(each)
    }

    /// `p_yes` for candidates of either kind.
    fn p_yes_for(
        &self,
        ctx: Context<'_>,
        question: &Question,
        candidates: &[Candidate],
    ) -> impl Future<Output = Result<Vec<f64>, ReasonerError>> + Send {
        async move { self.p_yes(ctx, question, &rules_only(Role::Likelihood, candidates)?).await }
    }
}

/// The candidates' rules, or the error for a back end that cannot reason about free text.
pub(crate) fn rules_only<'a>(
    role: Role,
    candidates: impl IntoIterator<Item = &'a Candidate>,
) -> Result<Vec<&'a Preference>, ReasonerError> {
    candidates
        .into_iter()
        .map(|c| {
            c.rules().ok_or_else(|| {
                ReasonerError::new(
                    role,
                    ErrorKind::Input,
                    format!(
                        "this back end cannot reason about the free-text candidate \"{}\"",
                        c.words().unwrap_or("")
                    ),
                )
            })
        })
        .collect()
}
