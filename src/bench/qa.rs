//! The paper's two question-asking baselines on a language model, beside APRICOT in `bench
//! --reasoner llm`. `llm-qa`: the model reads the demonstrations, asks yes/no questions of its
//! own choosing until it says it knows enough (or the question limit), then states the
//! preference in words, which is read into the rule language. `cand-llm-qa`: the same, but the
//! model first proposes its N candidates (as APRICOT's LLM back end does) and at the end picks
//! one of them. Neither keeps a posterior or estimates what an answer is worth: that is what
//! APRICOT adds. Plans come from the embedded engine, so the comparison is of learning alone
//! (a free-text candidate that `cand-llm-qa` picks is planned by the model, as APRICOT's are).
//! When the model's final word cannot be used, the engine's most probable preference is taken
//! and counted as a fallback.

use std::time::Instant;

use super::methods::{Method, Solved, Step};
use crate::learner::{LearnerConfig, Session};
use crate::llm::{ChatRequest, reader};
use crate::reasoner::llm::{LlmReasoner, complete, prompt_error};
use crate::reasoner::provenance::Origin;
use crate::reasoner::{Candidate, Context, Hypothesis, Provenance, Reasoner, ReasonerError, Role};
use crate::user::User;

/// Runs `method` (`llm-qa` or `cand-llm-qa`) on the scenario of `ctx`, asking `user` at most
/// `max_questions` questions.
pub async fn solve(
    method: Method,
    llm: &LlmReasoner,
    max_questions: usize,
    ctx: Context<'_>,
    user: &mut dyn User,
) -> Result<Solved, ReasonerError> {
    let start = Instant::now();
    let prompts = llm.client().prompts();
    let engine = llm.exact().propose(ctx).await?;
    let candidates: Vec<(Origin, Hypothesis)> = match method {
        Method::CandLlmQa => llm.proposals(ctx, &engine).await?.kept,
        _ => Vec::new(),
    };
    if method == Method::CandLlmQa && candidates.is_empty() {
        // Nothing to choose between: the model states the preference, as in llm-qa.
        llm.fell_back();
    }
    let sentences: Vec<String> = candidates.iter().map(|(o, _)| o.sentence.clone()).collect();
    let mut transcript: Vec<(String, &str)> = Vec::new();
    let mut steps = Vec::new();
    let mut user_gone = false;
    while steps.len() < max_questions {
        let left = max_questions - steps.len();
        let messages = prompts
            .interview(ctx.home, ctx.demonstrations, &sentences, &transcript, false, left)
            .map_err(|e| prompt_error(Role::Questions, e))?;
        // A model that cannot say what to ask has nothing more to ask.
        let next = llm.ask_usable(ChatRequest::new(Role::Questions, messages), reader::read_next_question).await?;
        let Some(question) = next.flatten() else { break };
        let Ok(answer) = user.answer(&question) else {
            user_gone = true;
            break;
        };
        transcript.push((question.clone(), answer.map_or("not sure", |a| a.word())));
        steps.push(Step { question, expected_yes: None, answer, posterior: Vec::new() });
    }
    let messages = prompts
        .interview(ctx.home, ctx.demonstrations, &sentences, &transcript, true, 0)
        .map_err(|e| prompt_error(Role::Questions, e))?;
    let req = ChatRequest::new(Role::Propose, messages);
    let decided: Option<(Candidate, Origin)> = if candidates.is_empty() {
        match llm.ask_usable(req, reader::read_stated).await? {
            Some(sentence) => llm.read(ctx.home, &sentence).await?.and_then(|(p, read_by)| {
                let (h, completed) = complete(ctx, &engine, p, true)?;
                let completed = completed.into_iter().map(|c| ctx.home.category_name(c).to_string()).collect();
                Some((h.candidate, Origin { sentence, read_by, completed }))
            }),
            None => None,
        }
    } else {
        let n = candidates.len();
        let chosen = llm.ask_usable(req, move |v| reader::read_choice(v, n)).await?;
        chosen.map(|k| (candidates[k].1.candidate.clone(), candidates[k].0.clone()))
    };
    let (preference, provenance) = match decided {
        Some((p, origin)) => (p, Provenance::Model { candidates: vec![origin] }),
        None => {
            llm.fell_back();
            tracing::warn!(method = method.name(), "the model's final answer could not be used; the engine's is taken");
            let engine = Session::prepare(llm.exact(), ctx, LearnerConfig::default()).await?.map_outcome().preference;
            (engine, Provenance::Fallback { why: "the model's final answer could not be used".into() })
        }
    };
    let plan = llm.plan_for(ctx, &preference, None).await?;
    Ok(Solved {
        queries: steps,
        user_gone,
        preference,
        plan,
        stop: None,
        // These methods keep no posterior, so they have no expected disadvantage to report.
        expected_disadvantage: f64::NAN,
        seconds: start.elapsed().as_secs_f64(),
        provenance,
    })
}
