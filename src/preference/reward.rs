//! The exact reward R(plan, θ): each placement judged against the fridge as the plan has left it
//! so far (spec §3). The one place that decides whether a placement satisfies a preference.

use super::rule::{Preference, Rule};
use std::sync::OnceLock;

use crate::fridge::{Category, FridgeState, Home, Item, LocationSet};
use crate::plan::{Action, SemanticPlan};

/// Whether one placement satisfies the preference; `None` when the preference has no rule for
/// the object's category (a partial preference).
pub fn judge_action(home: &Home, pref: &Preference, state: &FridgeState, action: &Action) -> Option<bool> {
    let c = home.category(action.object);
    let rule = pref.rule(c)?;
    Some(fits(home, &rule, c, home.members(action.region), action, state))
}

/// Whether `rule` (category `c`'s) allows `action`, whose region covers the places `placed`.
fn fits(home: &Home, rule: &Rule, c: Category, placed: LocationSet, action: &Action, state: &FridgeState) -> bool {
    placed.is_subset(rule.allowed(home, c, action.object, state))
}

/// Judges every placement of `plan` in order, starting from `initial`.
pub fn judge(home: &Home, pref: &Preference, initial: &FridgeState, plan: &SemanticPlan) -> Vec<Option<bool>> {
    let mut state = initial.clone();
    plan.actions
        .iter()
        .map(|action| {
            let verdict = judge_action(home, pref, &state, action);
            state.add(action.landing(home), Item { object: action.object, position: None });
            verdict
        })
        .collect()
}

/// R(plan, θ): satisfied placements over all placements. Placements the (partial) preference
/// does not cover count as unsatisfied, so the rewards of partial preferences over disjoint
/// categories add up to the reward of their union. An empty plan scores 1.
pub fn reward(home: &Home, pref: &Preference, initial: &FridgeState, plan: &SemanticPlan) -> f64 {
    rewards(home, &[pref], initial, plan)[0]
}

/// R(plan, θ) for each of `prefs`, walking the plan once: the fridge after each placement is
/// the same whichever preference judges it.
pub fn rewards(home: &Home, prefs: &[&Preference], initial: &FridgeState, plan: &SemanticPlan) -> Vec<f64> {
    Judges::new(home, prefs).rewards(home, initial, plan)
}

/// Preferences that score many plans: per category, the ones with a rule for it and that rule,
/// found the first time a placement of that category is judged, since it is judged only by
/// those.
pub struct Judges<'a> {
    prefs: &'a [&'a Preference],
    /// Per category, the preferences with a rule for it and that rule, side by side in memory.
    ruled: Vec<OnceLock<Vec<(usize, Rule)>>>,
}

impl<'a> Judges<'a> {
    pub fn new(home: &Home, prefs: &'a [&'a Preference]) -> Judges<'a> {
        Judges { prefs, ruled: (0..home.taxonomy().len()).map(|_| OnceLock::new()).collect() }
    }

    /// The preferences with a rule for category `c`, each with that rule.
    fn ruled(&self, c: Category) -> &[(usize, Rule)] {
        let Some(once) = self.ruled.get(c.index()) else { return &[] };
        once.get_or_init(|| self.prefs.iter().enumerate().filter_map(|(i, p)| Some((i, p.rule(c)?))).collect())
    }

    /// [`rewards`] of `plan` for each preference.
    pub fn rewards(&self, home: &Home, initial: &FridgeState, plan: &SemanticPlan) -> Vec<f64> {
        Judges::rewards_of_each(std::slice::from_ref(self), home, initial, plan).pop().unwrap_or_default()
    }

    /// [`Judges::rewards`] for each of `judges`, walking the plan once for all of them.
    pub fn rewards_of_each(
        judges: &[Judges],
        home: &Home,
        initial: &FridgeState,
        plan: &SemanticPlan,
    ) -> Vec<Vec<f64>> {
        if plan.actions.is_empty() {
            return judges.iter().map(|j| vec![1.0; j.prefs.len()]).collect();
        }
        let mut satisfied: Vec<Vec<usize>> = judges.iter().map(|j| vec![0; j.prefs.len()]).collect();
        let mut state = initial.clone();
        for action in &plan.actions {
            let c = home.category(action.object);
            let placed = home.members(action.region);
            for (judge, satisfied) in judges.iter().zip(&mut satisfied) {
                for (i, rule) in judge.ruled(c) {
                    if fits(home, rule, c, placed, action, &state) {
                        satisfied[*i] += 1;
                    }
                }
            }
            state.add(action.landing(home), Item { object: action.object, position: None });
        }
        let n = plan.actions.len() as f64;
        satisfied.into_iter().map(|row| row.into_iter().map(|ok| ok as f64 / n).collect()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::testing::*;
    use crate::fridge::{Location, Region};

    fn plan(items: &[(&str, Location)]) -> SemanticPlan {
        let cat = Home::paper();
        SemanticPlan {
            actions: items
                .iter()
                .map(|(n, l)| Action { object: cat.id(n).unwrap(), region: Region::Specific(*l) })
                .collect(),
        }
    }

    #[test]
    fn conditional_rule_counts_objects_placed_earlier_in_the_plan() {
        let cat = Home::paper();
        let pref = Preference::single(FRUITS, Rule::IfSpace { limit: 2, first: TOP_LEFT, otherwise: BOTTOM_RIGHT });
        let p = plan(&[("apple", TOP_LEFT), ("pear", TOP_LEFT), ("peach", BOTTOM_RIGHT)]);
        assert_eq!(judge(cat, &pref, &FridgeState::new(), &p), vec![Some(true), Some(true), Some(true)]);
        let p = plan(&[("apple", TOP_LEFT), ("pear", TOP_LEFT), ("peach", TOP_LEFT)]);
        assert_eq!(reward(cat, &pref, &FridgeState::new(), &p), 2.0 / 3.0);
    }

    #[test]
    fn together_allows_anywhere_until_the_first_object_lands() {
        let cat = Home::paper();
        let pref = Preference::single(VEGETABLES, Rule::Together);
        let p = plan(&[("onion", MIDDLE_RIGHT), ("carrot", MIDDLE_RIGHT), ("potato", TOP_LEFT)]);
        assert_eq!(judge(cat, &pref, &FridgeState::new(), &p), vec![Some(true), Some(true), Some(false)]);
    }

    #[test]
    fn general_placement_must_be_wholly_allowed() {
        let cat = Home::paper();
        let pref = Preference::single(FRUITS, Rule::General(TOP_SHELF));
        let mut p = plan(&[("apple", TOP_RIGHT)]);
        p.actions.push(Action { object: cat.id("pear").unwrap(), region: Region::General(LEFT_SIDE) });
        assert_eq!(judge(cat, &pref, &FridgeState::new(), &p), vec![Some(true), Some(false)]);
        assert_eq!(judge(cat, &Preference::new(), &FridgeState::new(), &p), vec![None, None]);
    }

    #[test]
    fn judging_for_several_factors_at_once_gives_what_judging_each_alone_gives() {
        let cat = Home::paper();
        // Rules that read the fridge (a conditional's count, together's places, next to another
        // kind) beside one that does not.
        let fruit_rules = [
            Preference::single(FRUITS, Rule::IfSpace { limit: 1, first: TOP_LEFT, otherwise: BOTTOM_RIGHT }),
            Preference::single(FRUITS, Rule::Together),
            Preference::single(FRUITS, Rule::NextTo(VEGETABLES)),
            Preference::single(FRUITS, Rule::Specific(TOP_LEFT)),
        ];
        let veg_rules = [
            Preference::single(VEGETABLES, Rule::Together),
            Preference::single(VEGETABLES, Rule::Specific(MIDDLE_RIGHT)),
        ];
        let fruits: Vec<&Preference> = fruit_rules.iter().collect();
        let veg: Vec<&Preference> = veg_rules.iter().collect();
        let judges = [Judges::new(cat, &fruits), Judges::new(cat, &veg)];
        let plans = [
            plan(&[("apple", TOP_LEFT), ("onion", MIDDLE_RIGHT), ("pear", TOP_LEFT)]),
            // The vegetable elsewhere (the pear sees another fridge)...
            plan(&[("apple", TOP_LEFT), ("onion", BOTTOM_LEFT), ("pear", TOP_LEFT)]),
            // ...the first plan again, and the vegetable first.
            plan(&[("apple", TOP_LEFT), ("onion", MIDDLE_RIGHT), ("pear", TOP_LEFT)]),
            plan(&[("onion", TOP_LEFT), ("apple", TOP_LEFT), ("pear", TOP_LEFT)]),
        ];
        let initial = FridgeState::new();
        // Each preference alone, placement by placement (`judge`, its own walk of the plan).
        let alone = |prefs: &[&Preference], p: &SemanticPlan| -> Vec<f64> {
            let n = p.actions.len() as f64;
            prefs
                .iter()
                .map(|&q| judge(cat, q, &initial, p).iter().filter(|v| **v == Some(true)).count() as f64 / n)
                .collect()
        };
        for p in &plans {
            let shared = Judges::rewards_of_each(&judges, cat, &initial, p);
            assert_eq!(shared, vec![alone(&fruits, p), alone(&veg, p)]);
        }
    }
}
