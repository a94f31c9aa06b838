//! Any method on the chosen back end: the engine's methods (`methods`) or the paper's
//! language-model baselines (`qa`), whichever `Method` names. It sits above both, so that `qa`
//! (which takes `Method` and gives `Solved`) and `methods` import one way only.

use super::methods::{Method, Solved, solve};
use super::qa;
use crate::learner::LearnerConfig;
use crate::reasoner::chosen::Chosen;
use crate::reasoner::{Context, ErrorKind, ReasonerError, Role};
use crate::user::User;

/// [`solve`] on the chosen back end, where the language-model baselines can run too (on the
/// embedded engine they are a configuration error that says which flag they need).
pub async fn solve_chosen(
    method: Method,
    reasoner: &Chosen,
    learner_config: LearnerConfig,
    ctx: Context<'_>,
    user: &mut dyn User,
    seed: u64,
) -> Result<Solved, ReasonerError> {
    if !method.needs_llm() {
        return solve(method, reasoner, learner_config, ctx, user, seed).await;
    }
    match reasoner.llm() {
        Some(llm) => qa::solve(method, llm, learner_config.max_questions, ctx, user).await,
        None => Err(ReasonerError::new(
            Role::Questions,
            ErrorKind::Configuration,
            format!("the {} method asks a language model: run it with --reasoner llm", method.name()),
        )),
    }
}
