//! The planner the console, `learn`, `plan` and replanning use: the complete planner
//! (`complete`, exact packing, the best plan there is) within a node budget the caller sets.
//! Where the budget runs out, beam search with refinement (`refine`, the paper's planner) runs
//! too, and the plan better against the preference is kept: more placements where it allows,
//! then more placed; on a tie the complete planner's best so far. A free-text preference (a
//! language model's) is outside the rule language the complete planner searches, so beam search
//! with refinement plans it alone. The result says which planner made it, whether the budget
//! ran out, and which placements go against the preference and why (`against`). The benchmark
//! (`bench planner`) still runs each planner on its own.

use super::against::{self, Against};
use super::{Placement, World, complete, refine};
use crate::fridge::{Home, ObjectId};
use crate::preference::{Preference, judge};
use crate::reasoner::{Candidate, Context, Reasoner, ReasonerError};

/// The complete planner's budget in search nodes where the caller has no reason to choose
/// another. `apricot bench scaling` measures what a node costs, and so what the budget costs in
/// time; docs/planner.md has the figures.
pub const BUDGET: usize = complete::NODE_BUDGET;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Planner {
    Complete,
    BeamSearch,
}

/// Which planner made a plan, and why that one.
#[derive(Clone, Debug, PartialEq)]
pub enum Made {
    /// The complete planner searched to the end or found a plan with R = 1: none does better.
    Complete { nodes: usize },
    /// The complete planner's budget ran out after `nodes` nodes; beam search with refinement
    /// ran too, and `kept`'s plan is the better against the preference.
    BudgetRanOut { nodes: usize, kept: Planner },
    /// The preference is free text: beam search with refinement planned it alone.
    FreeText,
    /// Beam search with refinement alone, as the caller asked (`plan --beam`), in `attempts`.
    BeamSearch { attempts: usize },
}

impl Made {
    /// The planner whose plan it is.
    pub fn planner(&self) -> Planner {
        match self {
            Made::Complete { .. } | Made::BudgetRanOut { kept: Planner::Complete, .. } => Planner::Complete,
            Made::BudgetRanOut { kept: Planner::BeamSearch, .. } | Made::FreeText | Made::BeamSearch { .. } => {
                Planner::BeamSearch
            }
        }
    }

    /// A few words for a panel's title.
    pub fn brief(&self) -> &'static str {
        match self {
            Made::Complete { .. } => "complete planner",
            Made::BudgetRanOut { kept: Planner::Complete, .. } => "complete planner, budget ran out",
            Made::BudgetRanOut { kept: Planner::BeamSearch, .. } => "beam search, budget ran out",
            Made::FreeText => "beam search, free text",
            Made::BeamSearch { .. } => "beam search",
        }
    }

    /// What happened, in a sentence.
    pub fn said(&self) -> String {
        let nodes = |n: usize| crate::words::count(n, "search node");
        match self {
            Made::Complete { nodes: n } => format!("the complete planner's plan, the best there is ({})", nodes(*n)),
            Made::BudgetRanOut { nodes: n, kept: Planner::Complete } => format!(
                "the complete planner's budget ran out after {}; its best plan so far is kept (beam search with \
                 refinement did no better)",
                nodes(*n)
            ),
            Made::BudgetRanOut { nodes: n, kept: Planner::BeamSearch } => format!(
                "the complete planner's budget ran out after {}; beam search with refinement's plan is kept (it \
                 places more where the preference allows)",
                nodes(*n)
            ),
            Made::FreeText => "beam search with refinement's plan: the preference is free text, which the complete \
                               planner cannot search"
                .to_string(),
            Made::BeamSearch { attempts } => format!(
                "beam search with refinement's plan (the paper's planner), as asked: {}, beam {}, {} positions per \
                 region",
                crate::words::count(*attempts, "attempt"),
                super::grounding::BEAM,
                super::grounding::SAMPLES
            ),
        }
    }
}

/// A plan: positions for what fits, in the order placed, the rest, who made it, and the
/// placements against the preference (none judged for free text).
#[derive(Clone, Debug, PartialEq)]
pub struct Planned {
    pub placements: Vec<Placement>,
    pub unplaced: Vec<ObjectId>,
    pub made: Made,
    pub against: Vec<Against>,
}

impl Planned {
    /// The plan as `plan` and `learn` print it: who made it, each placement with its position
    /// (and a mark where it goes against the preference), what did not fit, and why each mark.
    pub fn report(&self, home: &Home) -> Vec<String> {
        let mut out = vec![format!("planner: {}", self.made.said())];
        out.push("placements (x = left edge, y = shelf floor):".to_string());
        for p in &self.placements {
            let mark = if self.against.iter().any(|a| a.placement == *p) { "  ⚠ against the preference" } else { "" };
            out.push(format!(
                "  {:<16} {:<26} x = {:.3}  y = {:.2}  ({} × {}){mark}",
                home.name(p.object),
                home.place_name(p.location),
                p.rect.x,
                p.rect.y,
                p.rect.w,
                p.rect.h
            ));
        }
        if self.unplaced.is_empty() {
            out.push("every object fits".to_string());
        } else {
            let names: Vec<&str> = self.unplaced.iter().map(|&o| home.name(o)).collect();
            out.push(format!("did not fit: {}", names.join(", ")));
        }
        for a in &self.against {
            let p = a.placement;
            out.push(format!(
                "⚠ {} on the {}, not where the preference wants it: {}",
                home.name(p.object),
                home.place_words(p.location),
                a.detail(home)
            ));
        }
        out
    }
}

/// Plans the objects of `ctx`'s scenario into `world` (its fridge) for `preference`; the
/// complete planner spends at most `budget` search nodes.
pub async fn plan<R: Reasoner>(
    reasoner: &R,
    ctx: Context<'_>,
    preference: &Candidate,
    world: &World,
    budget: usize,
) -> Result<Planned, ReasonerError> {
    let Some(rules) = preference.rules() else {
        return Ok(Planned { made: Made::FreeText, ..beam_search(reasoner, ctx, preference, world).await? });
    };
    let hint = reasoner.plan(ctx, rules, None).await?;
    let objects = &ctx.scenario.objects_to_put_away;
    let found = off_the_loop(|| complete::plan(world, ctx.home, rules, objects, Some(&hint), budget));
    let complete = |made| Planned {
        against: against::against(world, ctx.home, rules, &found.placements),
        placements: found.placements.clone(),
        unplaced: found.unplaced.clone(),
        made,
    };
    let complete::Verdict::GaveUp { nodes } = found.verdict else {
        return Ok(complete(Made::Complete { nodes: found.nodes }));
    };
    let beam = beam_search(reasoner, ctx, preference, world).await?;
    let better = |p: &[Placement]| (satisfied(world, ctx.home, rules, p), p.len());
    Ok(if better(&beam.placements) > better(&found.placements) {
        Planned { made: Made::BudgetRanOut { nodes, kept: Planner::BeamSearch }, ..beam }
    } else {
        complete(Made::BudgetRanOut { nodes, kept: Planner::Complete })
    })
}

/// Beam search with refinement alone (the paper's planner), its placements judged as `plan`
/// judges them.
pub async fn beam_search<R: Reasoner>(
    reasoner: &R,
    ctx: Context<'_>,
    preference: &Candidate,
    world: &World,
) -> Result<Planned, ReasonerError> {
    let r = refine::plan_and_ground(reasoner, ctx, preference, world, refine::ATTEMPTS).await?;
    let placements = r.grounded.placements;
    let against = preference.rules().map_or(Vec::new(), |p| against::against(world, ctx.home, p, &placements));
    Ok(Planned { placements, unplaced: r.grounded.unplaced, made: Made::BeamSearch { attempts: r.attempts }, against })
}

/// How many of `placements` (made in order into `world`) the preference allows.
fn satisfied(world: &World, home: &Home, preference: &Preference, placements: &[Placement]) -> usize {
    let verdicts = judge(home, preference, &world.state(), &super::as_plan(placements));
    verdicts.iter().filter(|v| **v == Some(true)).count()
}

/// Runs `search` (work for the processor alone, bounded by its budget) so that the other tasks
/// of a multi-threaded runtime (the console's robot and journal) move to another thread
/// meanwhile; on a single-threaded runtime (tests), in place.
fn off_the_loop<T>(search: impl FnOnce() -> T) -> T {
    use tokio::runtime::{Handle, RuntimeFlavor};
    match Handle::try_current() {
        Ok(h) if h.runtime_flavor() == RuntimeFlavor::MultiThread => tokio::task::block_in_place(search),
        _ => search(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::Scenario;
    use crate::fridge::FridgeState;
    use crate::fridge::testing::*;
    use crate::preference::Rule;
    use crate::reasoner::embedded::Embedded;

    fn three_bananas(home: &Home) -> Scenario {
        let banana = home.id("banana").unwrap();
        Scenario { objects_to_put_away: vec![banana; 3], initial: FridgeState::new() }
    }

    /// The case: fruit belongs on the right side of the middle shelf, where two of three
    /// 0.2-wide bananas fit. Beam search with refinement puts none there; the default planner
    /// puts two there and says why the third is elsewhere.
    #[tokio::test]
    async fn the_bananas_that_fit_go_where_fruit_belongs_and_the_rest_is_marked_no_room() {
        let home = Home::paper();
        let scenario = three_bananas(home);
        let ctx = Context { home, demonstrations: &[], scenario: &scenario };
        let world = World::empty(&home.layout);
        let pref: Candidate = Preference::new().with(FRUITS, Rule::Specific(MIDDLE_RIGHT)).into();
        let r = plan(&Embedded::default(), ctx, &pref, &world, BUDGET).await.unwrap();
        assert!(matches!(r.made, Made::Complete { .. }), "{:?}", r.made);
        let there = r.placements.iter().filter(|p| p.location == MIDDLE_RIGHT).count();
        assert_eq!((there, r.placements.len(), r.unplaced.len()), (2, 3, 0));
        assert_eq!(r.against.len(), 1);
        assert_ne!(r.against[0].placement.location, MIDDLE_RIGHT);
        assert_eq!(r.against[0].reason(home, false), "no room on the right side of the middle shelf");
        let beam = refine::plan_and_ground(&Embedded::default(), ctx, &pref, &world, refine::ATTEMPTS).await.unwrap();
        let beam_there = beam.grounded.placements.iter().filter(|p| p.location == MIDDLE_RIGHT).count();
        assert!(beam_there < there, "beam search no longer drops the learned place: fix the docs ({beam_there})");
        let report = r.report(home).join("\n");
        assert!(report.contains("planner: the complete planner's plan, the best there is"), "{report}");
        assert!(report.contains("⚠ against the preference"), "{report}");
        assert!(report.contains("not where the preference wants it: no free stretch wide enough"), "{report}");
    }

    /// Out of budget, the plan better against the preference is kept, and the result says so.
    #[tokio::test]
    async fn when_the_budget_runs_out_the_better_plan_is_kept_and_said() {
        let home = Home::paper();
        let apple = home.id("apple").unwrap();
        let scenario = Scenario { objects_to_put_away: vec![apple; 6], initial: FridgeState::new() };
        let ctx = Context { home, demonstrations: &[], scenario: &scenario };
        let world = World::empty(&home.layout);
        let pref: Candidate = Preference::new().with(FRUITS, Rule::Specific(TOP_LEFT)).into();
        let full = plan(&Embedded::default(), ctx, &pref, &world, BUDGET).await.unwrap();
        assert!(matches!(full.made, Made::Complete { .. }));
        // Three nodes: the complete planner has no plan yet; beam search places all six (none
        // where fruit belongs: told that an apple did not fit there, it moves every apple).
        let r = plan(&Embedded::default(), ctx, &pref, &world, 3).await.unwrap();
        assert_eq!(r.made, Made::BudgetRanOut { nodes: 3, kept: Planner::BeamSearch });
        assert_eq!(r.made.planner(), Planner::BeamSearch);
        assert_eq!((r.placements.len(), satisfied(&world, home, pref.rules().unwrap(), &r.placements)), (6, 0));
        assert_eq!(r.against.len(), 6);
        assert!(r.made.said().contains("budget ran out after 3 search nodes; beam search"), "{}", r.made.said());
        // A budget that finds the best plan but not the proof keeps the complete planner's: beam
        // search does no better (five apples where they belong, the sixth elsewhere).
        let rules = pref.rules().unwrap();
        let hint = Embedded::default().plan(ctx, rules, None).await.unwrap();
        let enough = (4..200)
            .find(|&n| {
                let c = complete::plan(&world, home, rules, &scenario.objects_to_put_away, Some(&hint), n);
                c.satisfied == 5 && c.placements.len() == 6 && c.verdict != complete::Verdict::Optimal
            })
            .expect("some budget finds the best plan before it proves it the best");
        let r = plan(&Embedded::default(), ctx, &pref, &world, enough).await.unwrap();
        assert!(matches!(r.made, Made::BudgetRanOut { kept: Planner::Complete, .. }), "{:?}", r.made);
        assert!(r.made.said().contains("its best plan so far is kept"), "{}", r.made.said());
    }

    /// Free text needs a back end with words (tests/llm_free_text.rs plans one on a scripted
    /// model); the embedded engine alone refuses, as before.
    #[tokio::test]
    async fn free_text_goes_to_beam_search_which_needs_words() {
        let home = Home::paper();
        let scenario = three_bananas(home);
        let ctx = Context { home, demonstrations: &[], scenario: &scenario };
        let world = World::empty(&home.layout);
        let text = Candidate::text("fruit where grandmother kept it");
        assert!(plan(&Embedded::default(), ctx, &text, &world, BUDGET).await.is_err());
        assert_eq!(Made::FreeText.planner(), Planner::BeamSearch);
        assert!(Made::FreeText.said().contains("the preference is free text"), "{}", Made::FreeText.said());
    }
}
