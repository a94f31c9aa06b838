//! How strongly the demonstrations and the fridge's visible contents support each rule for a
//! category: P(evidence | rule). Put-away placements are replayed in order and must satisfy the
//! rule (the spec guarantees R(demo, θ*) = 1); among the places a rule allows, the person is
//! taken to choose uniformly, so broad rules explain a consistent habit less well than narrow
//! ones (the size principle). Objects already standing in a fridge were put there by the same
//! preference in an unknown order: weaker evidence, judged by where a rule could ever put them.

use crate::dataset::Demonstration;
use crate::fridge::{Catalog, Category, FridgeState, Item, Location};
use crate::preference::Rule;

/// Likelihood of an already-standing object at a place its rule could not have put it. Not zero,
/// so that one odd object (moved by hand, misread by a camera) cannot rule a preference out.
const STANDING_VIOLATION: f64 = 1e-3;

/// Likelihood of an object standing away from the category a next-to rule follows: possible
/// when it went in before any of that category did, or when their half-shelf was emptied.
const NEXT_TO_STRAY: f64 = 0.25;

/// Under a conditional rule, the chance that a standing object is one that overflowed to the
/// second place rather than one at the first: most objects of a category fit where it wants them.
const OVERFLOW_SHARE: f64 = 0.25;

/// P(evidence | rule) for category `c`: the demonstrations' placements, then every state's
/// standing objects (the demonstrations' initial states and the scenario's).
pub fn likelihood(
    catalog: &Catalog,
    c: Category,
    rule: &Rule,
    demos: &[(Demonstration, crate::plan::SemanticPlan)],
    standing: &[&FridgeState],
) -> f64 {
    let mut p = 1.0;
    for (demo, plan) in demos {
        let mut state = demo.initial.clone();
        for action in &plan.actions {
            let at = action.landing();
            if catalog.category(action.object) == c {
                let allowed = rule.allowed(catalog, c, action.object, &state);
                if !allowed.contains(at) {
                    return 0.0;
                }
                p /= allowed.len() as f64;
            }
            state.add(at, Item { object: action.object, position: None });
        }
    }
    for state in standing {
        p *= standing_likelihood(catalog, c, rule, state);
    }
    p
}

fn standing_likelihood(catalog: &Catalog, c: Category, rule: &Rule, state: &FridgeState) -> f64 {
    let own: Vec<(Location, &Item)> = state.items().filter(|(_, it)| catalog.category(it.object) == c).collect();
    if own.is_empty() {
        return 1.0;
    }
    match *rule {
        Rule::Together => {
            // Filled one by one, a together-rule puts every object of c at the first one's place.
            let mut counts = [0usize; 6];
            own.iter().for_each(|(l, _)| counts[l.index()] += 1);
            let modal = counts.iter().max().copied().unwrap_or(0);
            let strays = own.len() - modal;
            (1.0 / 6.0) * STANDING_VIOLATION.powi(strays as i32)
        }
        Rule::NextTo(d) => {
            let near = state.locations_of(catalog, d);
            own.iter()
                .map(|(l, _)| match () {
                    _ if near.is_empty() => 1.0 / 6.0,
                    _ if near.contains(*l) => 1.0 / near.len() as f64,
                    _ => NEXT_TO_STRAY / 6.0,
                })
                .product()
        }
        Rule::IfSpace { limit, first, otherwise } => {
            // Most objects of c stand at the first place; only those that came once it was full
            // went on. The rule never puts more than `limit` of them at the first place.
            // While the first place holds fewer than `limit` objects in all, the rule had no
            // choice: an object there is as certain as under a specific rule.
            let at_first = own.iter().filter(|(l, _)| *l == first).count();
            let excess = at_first.saturating_sub(limit as usize);
            let below_limit = state.count(first) < limit as usize;
            own.iter()
                .map(|(l, _)| match *l {
                    l if l == first && below_limit => 1.0,
                    l if l == first => 1.0 - OVERFLOW_SHARE,
                    l if l == otherwise => OVERFLOW_SHARE,
                    _ => STANDING_VIOLATION,
                })
                .product::<f64>()
                * STANDING_VIOLATION.powi(excess as i32)
        }
        _ => own
            .iter()
            .map(|(l, it)| {
                let home = rule.reachable(Some(catalog.get(it.object).subcategory));
                if home.contains(*l) { 1.0 / home.len() as f64 } else { STANDING_VIOLATION }
            })
            .product(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Apples standing at a conditional rule's first place support it more than apples at its
    /// second place, and more of them at the first place than its limit allows rule it out.
    #[test]
    fn standing_objects_weigh_a_conditional_rule_by_where_they_stand() {
        let catalog = Catalog::builtin();
        let apple = catalog.id("apple").unwrap();
        let rule = Rule::IfSpace { limit: 2, first: Location::TopLeft, otherwise: Location::BottomRight };
        let standing = |places: &[Location]| {
            let mut s = FridgeState::new();
            places.iter().for_each(|&l| s.add(l, Item { object: apple, position: None }));
            standing_likelihood(catalog, Category::Fruits, &rule, &s)
        };
        let at_first = standing(&[Location::TopLeft]);
        let overflowed = standing(&[Location::BottomRight]);
        assert!(at_first > overflowed && overflowed > STANDING_VIOLATION);
        assert!(standing(&[Location::MiddleLeft]) <= STANDING_VIOLATION);
        let too_many = standing(&[Location::TopLeft; 3]);
        assert!(too_many < standing(&[Location::TopLeft; 2]) * STANDING_VIOLATION * 1.01);
    }
}
