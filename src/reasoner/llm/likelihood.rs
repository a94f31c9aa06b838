//! Answer likelihoods on the language-model back end: P(yes | question, candidate) for a case's
//! questions about candidates of both kinds. They are exact, from the engine, for a candidate in
//! the rule language on a question the engine can read; the model says the rest (from the
//! candidate's sentence and the question's text, through the `likelihood` prompt).
//!
//! What the model says is calibrated against the engine in the same case (`calibration`): on a
//! question the engine can read and the model is asked anyway (there is a free-text candidate),
//! the model is also asked about up to two candidates in the rule language, one whose true answer
//! is yes and one whose is no, and the pairs (said, true) fit the map its other answers go
//! through. Without pairs (or with `calibrate` off) what it says is kept within the engine's
//! answer noise η of 0 and 1, so that one slip of the person rules a free-text candidate out no
//! more than one in the rule language. A likelihood the model's answers could not give is the
//! mean of the others' for that question: the answer then moves that candidate no more than the
//! average one (against a single other candidate, not at all), where ½ beside exact 0.98 / 0.02
//! would make a "no" raise it 25-fold.

use futures::future::join_all;

use super::calibration::Calibration;
use super::free_text::{QUOTED, interleave};
use super::{LlmReasoner, Tally, from_llm, prompt_error};
use crate::llm::LlmError;
use crate::llm::error::excerpt;
use crate::preference::Preference;
use crate::reasoner::{Candidate, Context, Question, Reasoner, ReasonerError, Role};

/// One question's likelihoods in the making.
struct Worked {
    /// The engine's answers for the candidates it answers exactly, in their order (or why not).
    exact: Result<Vec<f64>, ReasonerError>,
    /// Whether the engine can read the question (then it answers the rule-language candidates).
    readable: bool,
    /// Candidates in the rule language the model is also asked about, to calibrate it, with the
    /// true answer.
    probes: Vec<(usize, bool)>,
}

/// Whether the engine answers for `c` exactly: it is in the rule language and the question is
/// one the engine can read.
fn engine_answers(readable: bool, c: &Candidate) -> bool {
    readable && !c.is_text()
}

impl LlmReasoner {
    /// P(yes) for each of `questions` about `candidates`, in order.
    pub(super) async fn p_yes_batch(
        &self,
        ctx: Context<'_>,
        questions: &[Question],
        candidates: &[Candidate],
    ) -> Vec<Result<Vec<f64>, ReasonerError>> {
        let work = join_all(questions.iter().map(|q| self.worked(ctx, q, candidates))).await;
        // Every request to the model at once: the answers the case needs, then the probes.
        let mut asks = Vec::new();
        for (qi, w) in work.iter().enumerate() {
            asks.extend(
                (0..candidates.len()).filter(|&ci| !engine_answers(w.readable, &candidates[ci])).map(|ci| (qi, ci)),
            );
        }
        let needed = asks.len();
        for (qi, w) in work.iter().enumerate() {
            asks.extend(w.probes.iter().map(|&(ci, _)| (qi, ci)));
        }
        let said =
            join_all(asks.iter().map(|&(qi, ci)| self.p_yes_said(ctx, &questions[qi].text, &candidates[ci]))).await;
        let truths = work.iter().flat_map(|w| w.probes.iter().map(|&(_, yes)| yes));
        let pairs: Vec<(f64, bool)> =
            said[needed..].iter().zip(truths).filter_map(|(m, yes)| Some(((*m.as_ref().ok()?)?, yes))).collect();
        let calibration = Calibration::fit(&pairs);
        Tally::add(&self.tally.calibration_pairs, pairs.len());
        let eta = self.exact.config.answer_noise;
        let map = |m: f64| calibration.map_or(m.clamp(eta, 1.0 - eta), |c| c.likelihood(m, eta));
        let mut by_question: Vec<Vec<_>> = work.iter().map(|_| Vec::new()).collect();
        for (&(qi, _), m) in asks[..needed].iter().zip(said) {
            by_question[qi].push(m);
        }
        work.into_iter()
            .zip(by_question)
            .map(|(w, said)| {
                let words = said.into_iter().map(|m| Ok(m?.map(map))).collect::<Result<Vec<_>, ReasonerError>>()?;
                let exact = w.exact?;
                let known: Vec<f64> = exact.iter().copied().chain(words.iter().flatten().copied()).collect();
                let neutral = if known.is_empty() { 0.5 } else { known.iter().sum::<f64>() / known.len() as f64 };
                Tally::add(&self.tally.likelihoods_unestimated, words.iter().filter(|w| w.is_none()).count());
                let words = words.into_iter().map(|w| Ok(w.unwrap_or(neutral))).collect();
                interleave(Role::Likelihood, candidates, |c| engine_answers(w.readable, c), exact, words)
            })
            .collect()
    }

    /// What the engine answers for `question` and which candidates the model is asked about.
    async fn worked(&self, ctx: Context<'_>, question: &Question, candidates: &[Candidate]) -> Worked {
        let readable = question.meaning(ctx.home).is_some();
        let rules: Vec<&Preference> = candidates.iter().filter_map(Candidate::rules).filter(|_| readable).collect();
        let exact = if rules.is_empty() { Ok(Vec::new()) } else { self.exact.p_yes(ctx, question, &rules).await };
        let mut w = Worked { exact, readable, probes: Vec::new() };
        let asked_anyway = candidates.iter().any(|c| !engine_answers(readable, c));
        if let (true, true, Ok(values)) = (self.calibrate, asked_anyway, &w.exact) {
            let exact_at: Vec<usize> =
                (0..candidates.len()).filter(|&i| engine_answers(readable, &candidates[i])).collect();
            for want in [true, false] {
                if let Some(k) = values.iter().position(|&p| (p > 0.5) == want) {
                    w.probes.push((exact_at[k], want));
                }
            }
        }
        w
    }

    /// What the model says P(yes) is for one candidate's sentence, as it said it (not kept
    /// from 0 and 1, not calibrated); `None` when its answers gave none.
    pub async fn p_yes_said(
        &self,
        ctx: Context<'_>,
        question: &str,
        c: &Candidate,
    ) -> Result<Option<f64>, ReasonerError> {
        let words = c.sentence(ctx.home);
        let messages =
            self.client.prompts().likelihood(&words, question).map_err(|e| prompt_error(Role::Likelihood, e))?;
        match self.client.p_yes(messages).await {
            Ok(said) => Ok(Some(said.p)),
            Err(e @ LlmError::InvalidOutput { .. }) => {
                tracing::warn!(
                    "{e}; P(yes) for \"{}\" is not known: the answer carries no evidence about it",
                    excerpt(&words, QUOTED)
                );
                Ok(None)
            }
            Err(e) => Err(from_llm(e)),
        }
    }
}
