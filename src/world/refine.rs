//! Plan, ground, and refine, as the paper's task planner does: when objects do not fit where the
//! semantic plan put them, the reasoner's plan step is told which (object, half-shelf) pairs
//! failed and plans again, up to a number of attempts. The best attempt is kept: most objects
//! placed, then the highest reward under the preference (exact for rules, the reasoner's score
//! for a free-text candidate).

use super::World;
use super::grounding::{self, Grounded};
use crate::fridge::{Item, LocationSet};
use crate::plan::SemanticPlan;
use crate::preference::Preference;
use crate::reasoner::{Candidate, Context, PlanFeedback, Reasoner, ReasonerError};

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

pub async fn plan_and_ground<R: Reasoner>(
    reasoner: &R,
    ctx: Context<'_>,
    preference: &Candidate,
    world: &World,
    attempts: usize,
) -> Result<Refined, ReasonerError> {
    let mut feedback =
        PlanFeedback { room: ctx.home.places().map(|l| world.widest_gap(l)).collect(), ..PlanFeedback::default() };
    let mut best: Option<Refined> = None;
    for attempt in 1..=attempts.max(1) {
        let semantic = reasoner.plan_for(ctx, preference, (attempt > 1).then_some(&feedback)).await?;
        let grounded = grounding::ground(world, ctx.home, &semantic, grounding::BEAM, grounding::SAMPLES);
        // The reward of the placements made, at the half-shelves they landed on.
        let placed = super::as_plan(&grounded.placements);
        let r =
            reasoner.score_for(ctx, &placed, std::slice::from_ref(preference)).await?.first().copied().unwrap_or(0.0);
        let better =
            best.as_ref().is_none_or(|b| (grounded.placements.len(), r) > (b.grounded.placements.len(), b.reward));
        let done = grounded.unplaced.is_empty() && r >= 1.0;
        for &object in &grounded.unplaced {
            if let Some(a) = semantic.actions.iter().find(|a| a.object == object) {
                for l in ctx.home.members(a.region).iter() {
                    if !feedback.did_not_fit.contains(&(object, l)) {
                        feedback.did_not_fit.push((object, l));
                    }
                }
            }
        }
        if let Some(rules) = preference.rules() {
            feedback.keep_free = feedback.keep_free.union(needed_but_taken(ctx, rules, &placed));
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

/// The places the preference allowed for each placement that broke it (the object went
/// elsewhere because they were full).
fn needed_but_taken(ctx: Context<'_>, preference: &Preference, placed: &SemanticPlan) -> LocationSet {
    let mut state = ctx.scenario.initial.clone();
    let mut out = LocationSet::EMPTY;
    for a in &placed.actions {
        let c = ctx.home.category(a.object);
        if let Some(rule) = preference.rule(c) {
            let allowed = rule.allowed(ctx.home, c, a.object, &state);
            if !allowed.contains(a.landing(ctx.home)) {
                out = out.union(allowed);
            }
        }
        state.add(a.landing(ctx.home), Item { object: a.object, position: None });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::Scenario;
    use crate::fridge::testing::*;
    use crate::fridge::{FridgeState, Home, Region};
    use crate::preference::Rule;
    use crate::reasoner::embedded::Embedded;

    /// The habit says the left side of the top shelf, which is full; the rule allows the whole
    /// top shelf, so after one failed attempt the apple goes to the right side.
    #[tokio::test]
    async fn feedback_moves_an_object_to_another_place_its_rule_allows() {
        let home = Home::paper();
        let apple = home.id("apple").unwrap();
        let mut initial = FridgeState::new();
        for i in 0..5 {
            initial.add(TOP_LEFT, Item { object: apple, position: Some([0.1 * i as f64, 0.66]) });
        }
        let scenario = Scenario { objects_to_put_away: vec![apple], initial };
        let ctx = Context { home, demonstrations: &[], scenario: &scenario };
        let world = World::from_state(home, &scenario.initial).unwrap();
        let pref = Preference::new().with(FRUITS, Rule::General(TOP_SHELF));
        let first = Embedded::default().plan(ctx, &pref, None).await.unwrap();
        assert_eq!(first.actions[0].region, Region::Specific(TOP_LEFT));
        let r = plan_and_ground(&Embedded::default(), ctx, &pref.into(), &world, ATTEMPTS).await.unwrap();
        assert_eq!(r.attempts, 2);
        assert_eq!(r.grounded.placements[0].location, TOP_RIGHT);
        assert_eq!(r.reward, 1.0);
    }
}
