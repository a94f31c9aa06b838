//! The language-model reasoner: any OpenAI-compatible server (`crate::llm`) proposes candidate
//! preferences in plain language, the paper's N at a time, and each is read into the rule
//! language — by the project's parser, or else by the model's `read` role. A candidate read that
//! way is exact, from the embedded engine: its plans, rewards, questions and answer likelihoods
//! need no further call. One the rule language cannot say stays free text, and the model plans,
//! scores, asks and answers for it (`free_text`); the learner weighs both kinds together.
//!
//! A proposal still unusable after the client's re-asks falls back to the engine's candidates,
//! as does one whose every candidate is dropped. A candidate the demonstrations contradict is
//! dropped, and so is a free-text one the model cannot plan for (the log says which); a
//! candidate that leaves categories out gets the engine's most probable rule for them (unless
//! `complete` is off). The hypothesis space says all of it (`provenance`).

use futures::future::join_all;

use super::embedded::{Embedded, EmbeddedConfig};
use super::provenance::{Origin, Provenance, ReadBy};
use super::{
    Candidate, Context, ErrorKind, Factor, Hypothesis, HypothesisSpace, PlanFeedback, Question, Reasoner,
    ReasonerError, Role, Usage,
};
use crate::fridge::{Category, Home};
use crate::llm::{self, ChatRequest, LlmClient, LlmConfig, LlmError, reader};
use crate::plan::SemanticPlan;
use crate::preference::{Preference, text};

pub mod calibration;
mod free_text;
pub mod health;
mod likelihood;
mod memo;

use health::{Health, Tally};

pub struct LlmReasoner {
    client: LlmClient,
    exact: Embedded,
    /// Candidates to ask for (the paper's N).
    candidates: usize,
    /// Questions to ask for per pair of candidates when one is free text (the paper's M).
    questions_per_pair: usize,
    /// What the model said for free-text candidates, so that it is asked once per case.
    memo: memo::Memo,
    /// What the engine had to do in the model's place (fallbacks, dropped candidates, ...).
    tally: Tally,
    /// Weigh the candidates equally, as the paper does, instead of by the evidence.
    uniform: bool,
    /// Fill the categories a candidate leaves out with the engine's most probable rule
    /// (`--llm-complete`).
    complete: bool,
    /// Calibrate the model's P(yes) against the engine's exact answers (`likelihood`).
    calibrate: bool,
}

/// The model's usable candidates with where each came from, and, for when there are none, why.
pub struct Proposals {
    pub kept: Vec<(Origin, Hypothesis)>,
    pub why_none: String,
}

impl LlmReasoner {
    pub fn new(config: LlmConfig, exact: EmbeddedConfig) -> Result<LlmReasoner, ReasonerError> {
        let candidates = config.candidates.max(1);
        let questions_per_pair = config.questions_per_pair.max(1);
        let (complete, calibrate) = (config.complete, config.calibrate);
        let client = LlmClient::new(config).map_err(from_llm)?;
        Ok(LlmReasoner {
            client,
            exact: Embedded::new(exact),
            candidates,
            questions_per_pair,
            memo: memo::Memo::default(),
            tally: Tally::default(),
            uniform: false,
            complete,
            calibrate,
        })
    }

    /// Candidates weighed equally (the paper's uniform prior over its N samples).
    pub fn uniform(mut self) -> LlmReasoner {
        self.uniform = true;
        self
    }

    pub fn client(&self) -> &LlmClient {
        &self.client
    }

    /// How many times the model proposed nothing usable and the engine's candidates were used.
    pub fn fallbacks(&self) -> usize {
        Tally::read(&self.tally.fallbacks) as usize
    }

    /// How many free-text candidates were dropped because the model could not plan for them.
    pub fn unplannable(&self) -> usize {
        Tally::read(&self.tally.unplannable) as usize
    }

    /// How the model fared so far: the client's calls and repairs, and the reasoner's tally.
    pub fn health(&self) -> Health {
        let usage = self.client.usage().total();
        let t = &self.tally;
        Health {
            calls: usage.calls,
            retries: usage.retries,
            cache_hits: usage.cache_hits,
            reasks: self.client.reasks(),
            fallbacks: Tally::read(&t.fallbacks),
            contradicted: Tally::read(&t.contradicted),
            unplannable: Tally::read(&t.unplannable),
            completed: Tally::read(&t.completed),
            likelihoods_unestimated: Tally::read(&t.likelihoods_unestimated),
            rewards_unestimated: Tally::read(&t.rewards_unestimated),
            calibration_pairs: Tally::read(&t.calibration_pairs),
            downgrades: self.client.downgrades().into_iter().collect(),
        }
    }

    /// A sentence in the rule language of `home`, and who read it: the project's parser when it
    /// is written that way, else the model's `read` role. `None` when it cannot be said in the
    /// language.
    pub async fn read(&self, home: &Home, sentence: &str) -> Result<Option<(Preference, ReadBy)>, ReasonerError> {
        if let Ok(p) = text::parse(home, sentence) {
            return Ok(Some((p, ReadBy::Parser)));
        }
        let messages = self.client.prompts().read(home, sentence).map_err(|e| prompt_error(Role::Read, e))?;
        let req = ChatRequest::new(Role::Read, messages).with_schema(reader::schema(home, Role::Read, &[]));
        // A model that cannot restate it leaves it unreadable, not the whole case.
        Ok(self.ask_usable(req, |v| reader::read_rules(v, home)).await?.flatten().map(|p| (p, ReadBy::Model)))
    }

    /// The client's `ask_json`, with an answer still unusable after the re-asks as `None` (the
    /// caller falls back, and the log says why) and every other failure as the reasoner's error.
    pub async fn ask_usable<T>(
        &self,
        req: ChatRequest,
        check: impl Fn(&serde_json::Value) -> Result<T, String> + Send + Sync,
    ) -> Result<Option<T>, ReasonerError> {
        match self.client.ask_json(req, check).await {
            Ok(t) => Ok(Some(t)),
            Err(e @ LlmError::InvalidOutput { .. }) => {
                tracing::warn!("{e}");
                Ok(None)
            }
            Err(e) => Err(from_llm(e)),
        }
    }

    /// The model's N candidate sentences, as it wrote them; `None` when its proposal is still
    /// unusable after the re-asks.
    pub async fn sentences(&self, ctx: Context<'_>) -> Result<Option<Vec<String>>, ReasonerError> {
        let messages = self
            .client
            .prompts()
            .propose(ctx.home, ctx.demonstrations, self.candidates)
            .map_err(|e| prompt_error(Role::Propose, e))?;
        let req = ChatRequest::new(Role::Propose, messages).with_schema(reader::schema(ctx.home, Role::Propose, &[]));
        let n = self.candidates;
        self.ask_usable(req, move |v| reader::read_preferences(v, n)).await
    }

    /// The model's plan for a preference it said in words the rule language cannot say, or
    /// `None` when it gave no usable plan after the re-asks.
    pub async fn plan_said(&self, ctx: Context<'_>, words: &str) -> Result<Option<SemanticPlan>, ReasonerError> {
        self.first_plan(ctx, words).await
    }

    /// The model's candidates, each with where it came from: read into the rule language,
    /// completed (unless `complete` is off) and weighed by the engine's evidence (`engine`, the
    /// engine's own proposal), or kept as free text when the model can plan for them; none, and
    /// why, when it proposed nothing usable. Each of the N is a priori as likely as the model's
    /// others (the paper's uniform prior): the free-text ones get 1/N each, and the evidence
    /// shares the rest among the readable ones.
    pub async fn proposals(&self, ctx: Context<'_>, engine: &HypothesisSpace) -> Result<Proposals, ReasonerError> {
        // Still unusable after the re-asks: the case goes on with the engine's candidates.
        let Some(sentences) = self.sentences(ctx).await? else {
            return Ok(Proposals {
                kept: Vec::new(),
                why_none: "the model's proposal was unusable after the re-asks".into(),
            });
        };
        let read = join_all(sentences.iter().map(|s| self.read(ctx.home, s))).await;
        let mut hypotheses: Vec<(Origin, Hypothesis)> = Vec::new();
        let mut contradicted = 0;
        for (sentence, candidate) in sentences.iter().zip(read) {
            let (h, origin) = match candidate? {
                Some((p, read_by)) => match complete(ctx, engine, p, self.complete) {
                    Some((h, completed)) => {
                        Tally::add(&self.tally.completed, completed.len());
                        let completed = completed.into_iter().map(|c| ctx.home.category_name(c).to_string()).collect();
                        (h, Origin { sentence: sentence.clone(), read_by, completed })
                    }
                    None => {
                        tracing::info!(%sentence, "candidate contradicts the demonstrations; dropped");
                        Tally::add(&self.tally.contradicted, 1);
                        contradicted += 1;
                        continue;
                    }
                },
                None => {
                    tracing::info!(%sentence, "candidate cannot be said in the rule language; kept as free text");
                    let origin =
                        Origin { sentence: sentence.clone(), read_by: ReadBy::FreeText, completed: Vec::new() };
                    (Hypothesis { candidate: Candidate::text(sentence), prior: 0.0 }, origin)
                }
            };
            if !hypotheses.iter().any(|(_, known)| known.candidate == h.candidate) {
                hypotheses.push((origin, h));
            }
        }
        let proposed = hypotheses.len();
        let kept = weighed(self.plannable(ctx, hypotheses).await?);
        let why_none = format!(
            "of the model's {} sentences, {contradicted} contradict the demonstrations and {} free-text ones could not be planned for",
            sentences.len(),
            proposed - kept.len()
        );
        Ok(Proposals { kept, why_none })
    }

    /// The candidates without the free-text ones the model cannot plan for after the re-asks:
    /// each is said in the log and counted (`unplannable`).
    async fn plannable(
        &self,
        ctx: Context<'_>,
        hypotheses: Vec<(Origin, Hypothesis)>,
    ) -> Result<Vec<(Origin, Hypothesis)>, ReasonerError> {
        let plans = join_all(hypotheses.iter().map(|(_, h)| async move {
            match &h.candidate {
                Candidate::Text(words) => self.first_plan(ctx, words).await.map(|p| p.is_some()),
                Candidate::Rules(_) => Ok(true),
            }
        }))
        .await;
        let mut kept = Vec::new();
        for ((origin, h), planned) in hypotheses.into_iter().zip(plans) {
            if planned? {
                kept.push((origin, h));
            } else {
                Tally::add(&self.tally.unplannable, 1);
                tracing::warn!(
                    "plan: the model gave no usable plan for the free-text candidate \"{}\" after the re-asks; \
                     it is removed from the candidates",
                    llm::error::excerpt(&origin.sentence, 80)
                );
            }
        }
        Ok(kept)
    }

    /// Counts a case whose candidates came from the engine instead of the model.
    pub fn fell_back(&self) {
        Tally::add(&self.tally.fallbacks, 1);
    }

    /// The embedded engine that does the exact work.
    pub fn exact(&self) -> &Embedded {
        &self.exact
    }
}

impl Reasoner for LlmReasoner {
    async fn propose(&self, ctx: Context<'_>) -> Result<HypothesisSpace, ReasonerError> {
        let engine = self.exact.propose(ctx).await?;
        let Proposals { kept, why_none } = self.proposals(ctx, &engine).await?;
        if kept.is_empty() {
            self.fell_back();
            tracing::warn!(
                "the model proposed no candidate the engine can use ({why_none}); the engine's own candidates are used"
            );
            return Ok(HypothesisSpace { provenance: Provenance::Fallback { why: why_none }, ..engine });
        }
        let (origins, mut hypotheses): (Vec<Origin>, Vec<Hypothesis>) = kept.into_iter().unzip();
        if self.uniform {
            let n = hypotheses.len() as f64;
            hypotheses.iter_mut().for_each(|h| h.prior = 1.0 / n);
        }
        Ok(HypothesisSpace {
            factors: vec![Factor { label: "preference".into(), hypotheses }],
            components: Vec::new(),
            provenance: Provenance::Model { candidates: origins },
        })
    }

    async fn plan(
        &self,
        ctx: Context<'_>,
        pref: &Preference,
        feedback: Option<&PlanFeedback>,
    ) -> Result<SemanticPlan, ReasonerError> {
        self.exact.plan(ctx, pref, feedback).await
    }

    async fn score(
        &self,
        ctx: Context<'_>,
        plan: &SemanticPlan,
        prefs: &[&Preference],
    ) -> Result<Vec<f64>, ReasonerError> {
        self.exact.score(ctx, plan, prefs).await
    }

    async fn questions(
        &self,
        ctx: Context<'_>,
        a: &Preference,
        b: &Preference,
        max: usize,
    ) -> Result<Vec<Question>, ReasonerError> {
        self.exact.questions(ctx, a, b, max).await
    }

    async fn p_yes(
        &self,
        ctx: Context<'_>,
        question: &Question,
        prefs: &[&Preference],
    ) -> Result<Vec<f64>, ReasonerError> {
        self.exact.p_yes(ctx, question, prefs).await
    }

    /// The model's requests, per role (the engine's exact work costs nothing worth counting).
    fn usage(&self) -> Usage {
        self.client.usage()
    }

    async fn plan_for(
        &self,
        ctx: Context<'_>,
        candidate: &Candidate,
        feedback: Option<&PlanFeedback>,
    ) -> Result<SemanticPlan, ReasonerError> {
        match candidate {
            Candidate::Rules(p) => self.exact.plan(ctx, p, feedback).await,
            Candidate::Text(words) => self.plan_words(ctx, words, feedback).await,
        }
    }

    async fn score_for(
        &self,
        ctx: Context<'_>,
        plan: &SemanticPlan,
        candidates: &[Candidate],
    ) -> Result<Vec<f64>, ReasonerError> {
        self.score_words(ctx, plan, candidates).await
    }

    async fn questions_for(
        &self,
        ctx: Context<'_>,
        a: &Candidate,
        b: &Candidate,
        max: usize,
    ) -> Result<Vec<Question>, ReasonerError> {
        match (a, b) {
            (Candidate::Rules(a), Candidate::Rules(b)) => self.exact.questions(ctx, a, b, max).await,
            _ => self.questions_words(ctx, a, b, max.min(self.questions_per_pair)).await,
        }
    }

    async fn p_yes_for(
        &self,
        ctx: Context<'_>,
        question: &Question,
        candidates: &[Candidate],
    ) -> Result<Vec<f64>, ReasonerError> {
        let mut one = self.p_yes_batch(ctx, std::slice::from_ref(question), candidates).await;
        one.pop()
            .unwrap_or_else(|| Err(ReasonerError::new(Role::Likelihood, ErrorKind::InvalidOutput, "no likelihoods")))
    }

    /// All of a factor's questions at once, so that the model's calibration sees every pair.
    async fn p_yes_many(
        &self,
        ctx: Context<'_>,
        questions: &[Question],
        candidates: &[Candidate],
    ) -> Vec<Result<super::Likelihood, ReasonerError>> {
        let batch = self.p_yes_batch(ctx, questions, candidates).await;
        batch.into_iter().map(|p| p.map(|p| super::Likelihood::new(&p))).collect()
    }
}

/// The candidates' priors: 1/N for each free-text one, the rest shared among the readable ones
/// in proportion to the engine's evidence.
fn weighed(mut hypotheses: Vec<(Origin, Hypothesis)>) -> Vec<(Origin, Hypothesis)> {
    let n = hypotheses.len() as f64;
    let readable = hypotheses.iter().filter(|(_, h)| !h.candidate.is_text()).count() as f64;
    let evidence: f64 = hypotheses.iter().filter(|(_, h)| !h.candidate.is_text()).map(|(_, h)| h.prior).sum();
    for (_, h) in &mut hypotheses {
        h.prior = if h.candidate.is_text() { 1.0 / n } else { h.prior / evidence * readable / n };
    }
    hypotheses
}

/// A candidate as the engine would hold it, and the categories the engine completed: with `fill`,
/// the categories it leaves out get the engine's most probable rule (without, they stay out and
/// its plans place their objects anywhere); every rule is put in its canonical form, and its
/// weight is the engine's (`engine`, its own proposal) for each rule it has. `None` when the
/// demonstrations rule it out.
pub fn complete(
    ctx: Context<'_>,
    engine: &HypothesisSpace,
    mut p: Preference,
    fill: bool,
) -> Option<(Hypothesis, Vec<Category>)> {
    let home = ctx.home;
    let factor = |c: Category| engine.factors.iter().find(|f| f.label == home.category_name(c));
    let mut completed = Vec::new();
    for c in home.categories().filter(|_| fill) {
        if p.rule(c).is_none()
            && let Some(m) = factor(c).and_then(|f| f.hypotheses.iter().max_by(|a, b| a.prior.total_cmp(&b.prior)))
            && let Some(best) = m.candidate.rules()
        {
            p = p.merged(best);
            completed.push(c);
        }
    }
    let canonical = home.categories().fold(Preference::new(), |q, c| match p.rule(c) {
        Some(r) => q.with(c, r.canonical(home, c)),
        None => q,
    });
    let weight_of = |c: Category| -> Option<f64> {
        let Some(rule) = canonical.rule(c) else {
            // A category the candidate leaves out (not filled) is not judged by the evidence.
            return Some(1.0);
        };
        factor(c)?
            .hypotheses
            .iter()
            .find(|h| h.candidate.rules().and_then(|p| p.rule(c)) == Some(rule))
            .map(|h| h.prior)
    };
    let weight: f64 = home.categories().map(|c| weight_of(c).unwrap_or(0.0)).product();
    (weight > 0.0).then_some((Hypothesis { candidate: Candidate::Rules(canonical), prior: weight }, completed))
}

/// The language model's failure as the reasoner reports it: the same role and kind.
pub fn from_llm(e: LlmError) -> ReasonerError {
    let kind = match e.kind() {
        llm::error::ErrorKind::Transport => ErrorKind::Transport,
        llm::error::ErrorKind::Timeout => ErrorKind::Timeout,
        llm::error::ErrorKind::RateLimited => ErrorKind::RateLimited,
        llm::error::ErrorKind::InvalidOutput => ErrorKind::InvalidOutput,
        llm::error::ErrorKind::Refused => ErrorKind::Refused,
        llm::error::ErrorKind::Configuration => ErrorKind::Configuration,
        llm::error::ErrorKind::Cancelled => ErrorKind::Cancelled,
    };
    // The LLM error already says which role failed; keep its words as they are.
    let message = e.to_string();
    match e.role() {
        Some(role) => {
            let message = message.strip_prefix(&format!("{role}: ")).map(str::to_string).unwrap_or(message);
            ReasonerError::new(role, kind, message)
        }
        None => ReasonerError::setup(kind, message),
    }
}

/// A prompt that could not be rendered: a configuration error of `role` (a template edited wrongly).
pub fn prompt_error(role: Role, e: impl std::fmt::Display) -> ReasonerError {
    ReasonerError::new(role, ErrorKind::Configuration, format!("the prompt cannot be written: {e}"))
}
