//! Plan, ground, and refine, as the paper's task planner does: when objects do not fit where the
//! semantic plan put them, the reasoner's plan step is told which (object, half-shelf) pairs
//! failed and plans again, up to a number of attempts. The best attempt is kept: most objects
//! placed, then the highest reward under the preference.

use super::grounding::{self, Grounded};
use super::World;
use crate::plan::{Action, SemanticPlan};
use crate::preference::{reward, Preference};
use crate::reasoner::{Context, PlanFeedback, Reasoner, ReasonerError};
use crate::fridge::Region;

/// The paper's limit on attempts.
pub const ATTEMPTS: usize = 4;

/// The kept attempt: its semantic plan, its grounding, the reward of what was placed, and how
/// many attempts were made.
#[derive(Clone, Debug, PartialEq)]
pub struct Refined {
    pub semantic: SemanticPlan,
    pub grounded: Grounded,
    pub reward: f64,
    pub attempts: usize,
}

pub async fn plan_and_ground<R: Reasoner>(reasoner: &R, ctx: Context<'_>, preference: &Preference, world: &World, attempts: usize) -> Result<Refined, ReasonerError> {
    let mut feedback = PlanFeedback::default();
    let mut best: Option<Refined> = None;
    for attempt in 1..=attempts.max(1) {
        let semantic = reasoner.plan(ctx, preference, (attempt > 1).then_some(&feedback)).await?;
        let grounded = grounding::ground(world, ctx.catalog, &semantic, grounding::BEAM, grounding::SAMPLES);
        // The reward of the placements made, at the half-shelves they landed on.
        let placed = SemanticPlan {
            actions: grounded.placements.iter().map(|p| Action { object: p.object, region: Region::Specific(p.location) }).collect(),
        };
        let r = reward(ctx.catalog, preference, &ctx.scenario.initial, &placed);
        let better = best.as_ref().is_none_or(|b| (grounded.placements.len(), r) > (b.grounded.placements.len(), b.reward));
        let done = grounded.unplaced.is_empty();
        for &object in &grounded.unplaced {
            if let Some(a) = semantic.actions.iter().find(|a| a.object == object) {
                for l in a.region.members().iter() {
                    if !feedback.did_not_fit.contains(&(object, l)) {
                        feedback.did_not_fit.push((object, l));
                    }
                }
            }
        }
        if better {
            best = Some(Refined { semantic, grounded, reward: r, attempts: attempt });
        }
        if let Some(b) = best.as_mut() {
            b.attempts = attempt;
        }
        if done {
            break;
        }
    }
    Ok(best.expect("at least one attempt"))
}
