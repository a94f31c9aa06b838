//! The paper's two question-asking baselines on a language model, beside APRICOT in `bench
//! --reasoner llm`. `llm-qa`: the model reads the demonstrations, asks yes/no questions of its
//! own choosing until it says it knows enough (or the question limit), then states the
//! preference in words. `cand-llm-qa`: the same, but the model first proposes its N candidates
//! and at the end picks one of them. Neither keeps a posterior or estimates what an answer is
//! worth: that is what APRICOT adds. Each is scored on its final words as said (nothing
//! completed, nothing filtered): read into the rule language and planned by the engine, so the
//! comparison is of learning alone, or, when they cannot be read so, planned by the model, as
//! APRICOT's free-text candidates are. When the model's final word cannot be used, the engine's
//! most probable preference is taken and recorded as a fallback (a failure in a strict bench).

use std::time::Instant;

use super::methods::{Method, Solved, Step};
use crate::learner::{LearnerConfig, Session};
use crate::llm::{ChatRequest, reader};
use crate::plan::SemanticPlan;
use crate::reasoner::llm::{LlmReasoner, prompt_error};
use crate::reasoner::provenance::{Origin, ReadBy};
use crate::reasoner::{Candidate, Context, Provenance, Reasoner, ReasonerError, Role};
use crate::user::User;

/// Runs `method` (`llm-qa` or `cand-llm-qa`) on the scenario of `ctx`, asking `user` at most
/// `max_questions` questions. Scored on what the model finally said, as it said it: its
/// sentence read into the rule language (by the parser or the `read` role, nothing completed),
/// or else kept as free text and planned by the model. A final answer that cannot be used (none,
/// or words the model then cannot plan for) is the engine's most probable preference, recorded
/// as a fallback: `bench` counts it a failure unless `--allow-fallback`.
pub async fn solve(
    method: Method,
    llm: &LlmReasoner,
    max_questions: usize,
    ctx: Context<'_>,
    user: &mut dyn User,
) -> Result<Solved, ReasonerError> {
    let start = Instant::now();
    let prompts = llm.client().prompts();
    let sentences: Vec<String> = match method {
        Method::CandLlmQa => llm.sentences(ctx).await?.unwrap_or_default(),
        _ => Vec::new(),
    };
    if method == Method::CandLlmQa && sentences.is_empty() {
        // Nothing to choose between: the model states the preference, as in llm-qa.
        tracing::warn!("cand-llm-qa: the model proposed no usable candidates; it states the preference instead");
    }
    let mut transcript: Vec<(String, &str)> = Vec::new();
    let mut steps = Vec::new();
    let mut user_gone = false;
    while steps.len() < max_questions {
        let left = max_questions - steps.len();
        let messages = prompts
            .interview(ctx.home, ctx.demonstrations, &sentences, &transcript, false, left)
            .map_err(|e| prompt_error(Role::Interview, e))?;
        // A model that cannot say what to ask has nothing more to ask.
        let next = llm.ask_usable(ChatRequest::new(Role::Interview, messages), reader::read_next_question).await?;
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
        .map_err(|e| prompt_error(Role::Interview, e))?;
    let req = ChatRequest::new(Role::Interview, messages);
    let said: Option<String> = if sentences.is_empty() {
        llm.ask_usable(req, reader::read_stated).await?
    } else {
        let n = sentences.len();
        llm.ask_usable(req, move |v| reader::read_choice(v, n)).await?.map(|k| sentences[k].clone())
    };
    let decided = match said {
        Some(sentence) => as_said(llm, ctx, sentence).await?,
        None => None,
    };
    let (preference, plan, provenance) = match decided {
        Some((preference, plan, origin)) => (preference, plan, Provenance::Model { candidates: vec![origin] }),
        None => {
            llm.fell_back();
            tracing::warn!(method = method.name(), "the model's final answer could not be used; the engine's is taken");
            let engine = Session::prepare(llm.exact(), ctx, LearnerConfig::default()).await?.map_outcome().preference;
            let plan = llm.plan_for(ctx, &engine, None).await?;
            (engine, plan, Provenance::Fallback { why: "the model's final answer could not be used".into() })
        }
    };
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
        // The baselines reason in the model's words, not over the demonstrations' placements.
        slips: Vec::new(),
    })
}

/// The model's final sentence as the candidate it says, its plan and where it came from: in the
/// rule language when it can be read so (planned by the engine), else free text planned by the
/// model; `None` when the model cannot plan for its own words.
async fn as_said(
    llm: &LlmReasoner,
    ctx: Context<'_>,
    sentence: String,
) -> Result<Option<(Candidate, SemanticPlan, Origin)>, ReasonerError> {
    let (candidate, read_by) = match llm.read(ctx.home, &sentence).await? {
        Some((p, read_by)) => (Candidate::Rules(p), read_by),
        None => (Candidate::text(&sentence), ReadBy::FreeText),
    };
    let plan = match &candidate {
        Candidate::Rules(p) => Some(llm.plan(ctx, p, None).await?),
        Candidate::Text(words) => llm.plan_said(ctx, words).await?,
    };
    Ok(plan.map(|plan| (candidate, plan, Origin { sentence, read_by, completed: Vec::new() })))
}
