//! What `learn` and `bench` share to solve a scenario: the method a `--method`/`--methods` name
//! means, and solving with it on the chosen back end, saying when the engine stood in for the
//! language model.

use anyhow::{Context as _, Result};

use crate::bench::{Method, Solved};
use crate::learner::LearnerConfig;
use crate::reasoner::chosen::{Backend, Chosen};
use crate::reasoner::{Context, Reasoner};
use crate::user::User;

pub(super) fn parse_method(name: &str) -> Result<Method> {
    Method::parse(name).with_context(|| {
        let known: Vec<&str> = Method::ALL.iter().chain(&Method::LLM_ONLY).map(|m| m.name()).collect();
        format!("unknown method '{name}' (known: {})", known.join(", "))
    })
}

/// Solves a scenario with `method` on the chosen back end; also what its reasoning cost.
pub(super) async fn solve_on(
    backend: &Backend,
    method: Method,
    learner: LearnerConfig,
    ctx: Context<'_>,
    user: &mut dyn User,
    seed: u64,
) -> Result<(Solved, crate::usage::Usage, Option<crate::reasoner::llm::health::Health>)> {
    let reasoner = method.chosen(backend)?;
    let solved = crate::bench::solve_chosen(method, &reasoner, learner, ctx, user, seed).await?;
    warn_fallbacks(&reasoner);
    Ok((solved, reasoner.usage(), reasoner.llm().map(|r| r.health())))
}

/// Says so when the model's candidates were replaced by the engine's.
fn warn_fallbacks(reasoner: &Chosen) {
    if reasoner.fallbacks() > 0 {
        eprintln!("warning: the model proposed no usable candidate; the embedded engine's candidates were used");
    }
}
