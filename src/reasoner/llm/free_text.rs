//! The language model's roles for free-text candidates (`Candidate::Text`): a plan for the
//! scenario, whether each placement of a plan satisfies the words, questions that tell a pair of
//! candidates apart, and P(yes) for a question, through the `plan`, `score`, `questions` and
//! `likelihood` prompts. Candidates in the rule language stay with the embedded engine, except
//! for questions the engine cannot read (the model's own): the model answers those for them too,
//! from their sentence. What the model said is kept per prompt for the reasoner's life (`memo`),
//! so the learner's repeated asks cost one request. An answer still unusable after the re-asks is
//! said in the log and counted in the run's health line: no plan (the caller drops the candidate,
//! or keeps its first plan), a reward of one half, no questions for that pair. (Likelihoods, for
//! both kinds of candidate, are `likelihood`'s.)

use futures::future::join_all;

use super::memo::{keep, key, recall};
use super::{LlmReasoner, prompt_error};
use crate::fridge::Location;
use crate::llm::error::excerpt;
use crate::llm::prompts::Guess;
use crate::llm::{ChatRequest, Message, reader};
use crate::plan::SemanticPlan;
use crate::preference::Preference;
use crate::reasoner::{Candidate, Context, ErrorKind, PlanFeedback, Question, Reasoner, ReasonerError, Role};

/// A reward the model's answer could not give.
const UNKNOWN: f64 = 0.5;

/// How much of a candidate's words a log line or an error quotes.
pub(super) const QUOTED: usize = 80;

impl LlmReasoner {
    /// The model's plan for the free-text candidate `words` with no feedback, asked once per
    /// scenario; `None` when it is still unusable after the re-asks.
    pub(super) async fn first_plan(
        &self,
        ctx: Context<'_>,
        words: &str,
    ) -> Result<Option<SemanticPlan>, ReasonerError> {
        let messages = self.plan_prompt(ctx, words, &[], &[])?;
        let k = key(&messages);
        if let Some(known) = recall(&self.memo.plans, &k) {
            return Ok(known);
        }
        let plan = self.ask_plan(ctx, messages).await?;
        keep(&self.memo.plans, k, plan.clone());
        Ok(plan)
    }

    /// A plan for free text. After a failed attempt the model plans again with what did not fit;
    /// a replan it cannot give keeps the first plan, and the log says so.
    pub(super) async fn plan_words(
        &self,
        ctx: Context<'_>,
        words: &str,
        feedback: Option<&PlanFeedback>,
    ) -> Result<SemanticPlan, ReasonerError> {
        if let Some(f) = feedback.filter(|f| !f.did_not_fit.is_empty() || !f.keep_free.is_empty()) {
            let keep_free: Vec<Location> = f.keep_free.iter().collect();
            let messages = self.plan_prompt(ctx, words, &f.did_not_fit, &keep_free)?;
            if let Some(plan) = self.ask_plan(ctx, messages).await? {
                return Ok(plan);
            }
            tracing::warn!(
                "plan: the model could not plan again for the free-text candidate \"{}\"; its first plan is kept",
                excerpt(words, QUOTED)
            );
        }
        self.first_plan(ctx, words).await?.ok_or_else(|| {
            ReasonerError::new(
                Role::Plan,
                ErrorKind::InvalidOutput,
                format!("the model gave no usable plan for the free-text candidate \"{}\"", excerpt(words, QUOTED)),
            )
        })
    }

    fn plan_prompt(
        &self,
        ctx: Context<'_>,
        words: &str,
        did_not_fit: &[(crate::fridge::ObjectId, Location)],
        keep_free: &[Location],
    ) -> Result<Vec<Message>, ReasonerError> {
        self.client
            .prompts()
            .plan(ctx.home, ctx.scenario, words, did_not_fit, keep_free)
            .map_err(|e| prompt_error(Role::Plan, e))
    }

    async fn ask_plan(&self, ctx: Context<'_>, messages: Vec<Message>) -> Result<Option<SemanticPlan>, ReasonerError> {
        let objects = &ctx.scenario.objects_to_put_away;
        if objects.is_empty() {
            return Ok(Some(SemanticPlan::default()));
        }
        let names: Vec<&str> = objects.iter().map(|o| ctx.home.name(*o)).collect();
        let req = ChatRequest::new(Role::Plan, messages).with_schema(reader::schema(ctx.home, Role::Plan, &names));
        self.ask_usable(req, |v| reader::read_plan(v, ctx.home, objects)).await
    }

    /// R(plan, candidate) for each candidate: exact for rules (one engine call), the model's
    /// judgements for free text (one request per candidate, at once).
    pub(super) async fn score_words(
        &self,
        ctx: Context<'_>,
        plan: &SemanticPlan,
        candidates: &[Candidate],
    ) -> Result<Vec<f64>, ReasonerError> {
        let rules: Vec<&Preference> = candidates.iter().filter_map(Candidate::rules).collect();
        let exact = if rules.is_empty() { Vec::new() } else { self.exact.score(ctx, plan, &rules).await? };
        let words = join_all(candidates.iter().filter(|c| c.is_text()).map(|c| self.score_one(ctx, plan, c))).await;
        interleave(Role::Score, candidates, |c| !c.is_text(), exact, words)
    }

    async fn score_one(&self, ctx: Context<'_>, plan: &SemanticPlan, c: &Candidate) -> Result<f64, ReasonerError> {
        // An empty plan satisfies every preference (the engine's reward says so too).
        if plan.actions.is_empty() {
            return Ok(1.0);
        }
        let words = c.sentence(ctx.home);
        let messages = self
            .client
            .prompts()
            .score(ctx.home, &ctx.scenario.initial, &words, plan)
            .map_err(|e| prompt_error(Role::Score, e))?;
        let k = key(&messages);
        if let Some(known) = recall(&self.memo.scores, &k) {
            return Ok(known);
        }
        let names: Vec<&str> = plan.actions.iter().map(|a| ctx.home.name(a.object)).collect();
        let req = ChatRequest::new(Role::Score, messages).with_schema(reader::schema(ctx.home, Role::Score, &names));
        let score = match self.ask_usable(req, |v| reader::read_judgements(v, ctx.home, plan)).await? {
            Some(judged) => judged.iter().filter(|ok| **ok).count() as f64 / judged.len() as f64,
            None => {
                tracing::warn!(
                    "score: the model's judgements of a plan for the free-text candidate \"{}\" could not be used; \
                     its reward is taken as {UNKNOWN}",
                    excerpt(&words, QUOTED)
                );
                super::Tally::add(&self.tally.rewards_unestimated, 1);
                UNKNOWN
            }
        };
        keep(&self.memo.scores, k, score);
        Ok(score)
    }

    /// Up to `n` questions from the model that tell `a` from `b`, at least one of them free text:
    /// shown with each one's plan and the plans' rewards under both (the paper's question prompt).
    pub(super) async fn questions_words(
        &self,
        ctx: Context<'_>,
        a: &Candidate,
        b: &Candidate,
        n: usize,
    ) -> Result<Vec<Question>, ReasonerError> {
        let (plan_a, plan_b) = futures::join!(self.plan_for(ctx, a, None), self.plan_for(ctx, b, None));
        let (plan_a, plan_b) = (plan_a?, plan_b?);
        let pair = [a.clone(), b.clone()];
        let (on_a, on_b) = futures::join!(self.score_for(ctx, &plan_a, &pair), self.score_for(ctx, &plan_b, &pair));
        let (on_a, on_b) = (on_a?, on_b?);
        let (words_a, words_b) = (a.sentence(ctx.home), b.sentence(ctx.home));
        let guesses = [
            Guess { preference: &words_a, plan: &plan_a, scores: [on_a[0], on_a[1]] },
            Guess { preference: &words_b, plan: &plan_b, scores: [on_b[0], on_b[1]] },
        ];
        let messages = self
            .client
            .prompts()
            .questions(ctx.home, ctx.scenario, guesses, n)
            .map_err(|e| prompt_error(Role::Questions, e))?;
        let req =
            ChatRequest::new(Role::Questions, messages).with_schema(reader::schema(ctx.home, Role::Questions, &[]));
        match self.ask_usable(req, |v| reader::read_questions(v, n)).await? {
            Some(texts) => Ok(texts.into_iter().map(|text| Question { text, query: None }).collect()),
            None => {
                tracing::warn!(
                    "questions: the model wrote no usable question to tell \"{}\" from \"{}\"; none is asked for them",
                    excerpt(&words_a, QUOTED),
                    excerpt(&words_b, QUOTED)
                );
                Ok(Vec::new())
            }
        }
    }
}

/// Values in the candidates' order: from `exact` where `is_exact` holds, else from `words`.
pub(super) fn interleave(
    role: Role,
    candidates: &[Candidate],
    is_exact: impl Fn(&Candidate) -> bool,
    exact: Vec<f64>,
    words: Vec<Result<f64, ReasonerError>>,
) -> Result<Vec<f64>, ReasonerError> {
    let (mut exact, mut words) = (exact.into_iter(), words.into_iter());
    candidates
        .iter()
        .map(|c| {
            let next = if is_exact(c) { exact.next().map(Ok) } else { words.next() };
            next.unwrap_or_else(|| {
                Err(ReasonerError::new(role, ErrorKind::InvalidOutput, "fewer answers than candidates asked about"))
            })
        })
        .collect()
}
