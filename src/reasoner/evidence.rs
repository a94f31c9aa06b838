//! How strongly the demonstrations and the fridge's visible contents support each rule for a
//! category: P(evidence | rule). Put-away placements are replayed in order and must satisfy the
//! rule (the spec guarantees R(demo, θ*) = 1); among the places a rule allows, the person is
//! taken to choose uniformly, so broad rules explain a consistent habit less well than narrow
//! ones (the size principle). Objects already standing in a fridge were put there by the same
//! preference in an unknown order: weaker evidence, judged by where a rule could ever put them.

use crate::dataset::Demonstration;
use crate::fridge::{Category, FridgeState, Home, Item, Location};
use crate::preference::Rule;

/// Likelihood of an already-standing object at a place its rule could not have put it. Not zero,
/// so that one odd object (moved by hand, misread by a camera) cannot rule a preference out.
const STANDING_VIOLATION: f64 = 1e-3;

/// Likelihood of an object standing away from the category a next-to rule follows: possible
/// when it went in before any of that category did, or when their half-shelf was emptied.
const NEXT_TO_STRAY: f64 = 0.25;

/// Under a conditional rule, the weight of an object of the category standing at the second
/// place: it came while the first was full, and the first may have emptied since, so nothing
/// in the fridge now says when; most objects of a category fit where it wants them.
const OVERFLOW_SHARE: f64 = 0.25;

/// P(evidence | rule) for category `c`: the demonstrations' placements, then every state's
/// standing objects (the demonstrations' initial states and the scenario's).
pub fn likelihood(
    home: &Home,
    c: Category,
    rule: &Rule,
    demos: &[(Demonstration, crate::plan::SemanticPlan)],
    standing: &[&FridgeState],
) -> f64 {
    let mut p = 1.0;
    for (demo, plan) in demos {
        let mut state = demo.initial.clone();
        for action in &plan.actions {
            let at = action.landing(home);
            if home.category(action.object) == c {
                let allowed = rule.allowed(home, c, action.object, &state);
                if !allowed.contains(at) {
                    return 0.0;
                }
                p /= allowed.len() as f64;
            }
            state.add(at, Item { object: action.object, position: None });
        }
    }
    for state in standing {
        p *= standing_likelihood(home, c, rule, state);
    }
    p
}

fn standing_likelihood(home: &Home, c: Category, rule: &Rule, state: &FridgeState) -> f64 {
    let own: Vec<(Location, &Item)> = state.items().filter(|(_, it)| home.category(it.object) == c).collect();
    if own.is_empty() {
        return 1.0;
    }
    // Where nothing narrows it, any of the fridge's places is equally likely.
    let places = home.layout.len() as f64;
    let anywhere = 1.0 / places;
    match *rule {
        Rule::Together => {
            // Filled one by one, a together-rule puts every object of c at the first one's place.
            let mut counts = vec![0usize; home.layout.len()];
            own.iter().for_each(|(l, _)| counts[l.index()] += 1);
            let modal = counts.iter().max().copied().unwrap_or(0);
            let strays = own.len() - modal;
            anywhere * STANDING_VIOLATION.powi(strays as i32)
        }
        Rule::NextTo(d) => {
            let near = state.locations_of(home, d);
            own.iter()
                .map(|(l, _)| match () {
                    _ if near.is_empty() => anywhere,
                    _ if near.contains(*l) => 1.0 / near.len() as f64,
                    _ => NEXT_TO_STRAY / places,
                })
                .product()
        }
        Rule::IfSpace { limit, first, otherwise } => {
            // The rule sends an object of c to the first place only while that place holds fewer
            // than `limit` objects in all, and to the second place otherwise. The first place's
            // k objects arrived in an unknown order, each one equally likely to be any; c's n
            // (`at_first`) objects there had to be among the first `limit` to arrive:
            // C(min(k, limit), n) / C(k, n), which is 1 when the place holds no more than
            // `limit` (every object there came while it had room) and 0 when c alone has more
            // than `limit` there (each one too many is then an odd object). An object at the
            // second place is one that came while the first was full, which it may no longer be
            // (OVERFLOW_SHARE).
            let limit = limit as usize;
            let at_first = own.iter().filter(|(l, _)| *l == first).count();
            let k = state.count(first);
            let arrived_in_time = if at_first > limit {
                STANDING_VIOLATION.powi((at_first - limit) as i32)
            } else {
                choose(k.min(limit), at_first) / choose(k, at_first)
            };
            let elsewhere: f64 = own
                .iter()
                .filter(|(l, _)| *l != first)
                .map(|(l, _)| if *l == otherwise { OVERFLOW_SHARE } else { STANDING_VIOLATION })
                .product();
            arrived_in_time * elsewhere
        }
        _ => own
            .iter()
            .map(|(l, it)| {
                let reach = rule.reachable(home, Some(home.get(it.object).subcategory));
                if reach.contains(*l) { 1.0 / reach.len() as f64 } else { STANDING_VIOLATION }
            })
            .product(),
    }
}

/// The binomial coefficient C(n, k) as a float (0 when k > n).
fn choose(n: usize, k: usize) -> f64 {
    if k > n {
        return 0.0;
    }
    (0..k).map(|i| (n - i) as f64 / (k - i) as f64).product()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::testing::*;

    /// Apples standing at a conditional rule's first place support it more than apples at its
    /// second place, and more of them at the first place than its limit allows rule it out.
    #[test]
    fn standing_objects_weigh_a_conditional_rule_by_where_they_stand() {
        let home = Home::paper();
        let apple = home.id("apple").unwrap();
        let rule = Rule::IfSpace { limit: 2, first: TOP_LEFT, otherwise: BOTTOM_RIGHT };
        let standing = |places: &[Location]| {
            let mut s = FridgeState::new();
            places.iter().for_each(|&l| s.add(l, Item { object: apple, position: None }));
            standing_likelihood(home, FRUITS, &rule, &s)
        };
        let at_first = standing(&[TOP_LEFT]);
        let overflowed = standing(&[BOTTOM_RIGHT]);
        assert!(at_first > overflowed && overflowed > STANDING_VIOLATION);
        assert!(standing(&[MIDDLE_LEFT]) <= STANDING_VIOLATION);
        let too_many = standing(&[TOP_LEFT; 3]);
        assert!(too_many < standing(&[TOP_LEFT; 2]) * STANDING_VIOLATION * 1.01);
    }

    /// The conditional's weight for a first place holding k objects, n of them c's, against its
    /// definition: the share of the orders in which those k objects could have arrived in which
    /// the rule sends each of c's objects there (the others go there by their own rules).
    #[test]
    fn a_conditionals_first_place_is_weighed_by_the_orders_that_fill_it() {
        let home = Home::paper();
        let apple = home.id("apple").unwrap();
        let butter = home.id("butter").unwrap();
        let first = TOP_LEFT;
        for limit in 1..=3u8 {
            let rule = Rule::IfSpace { limit, first, otherwise: BOTTOM_RIGHT };
            for k in 0..=5usize {
                for n in 0..=k {
                    let (mut orders, mut filling) = (0usize, 0usize);
                    for mask in 0u32..1 << k {
                        if mask.count_ones() as usize != n {
                            continue;
                        }
                        orders += 1;
                        let mut state = FridgeState::new();
                        let mut all_there = true;
                        for i in 0..k {
                            let object = if mask >> i & 1 == 1 { apple } else { butter };
                            if object == apple && !rule.allowed(home, FRUITS, apple, &state).contains(first) {
                                all_there = false;
                            }
                            state.add(first, Item { object, position: None });
                        }
                        filling += usize::from(all_there);
                    }
                    let mut state = FridgeState::new();
                    (0..k).for_each(|i| {
                        state.add(first, Item { object: if i < n { apple } else { butter }, position: None })
                    });
                    let got = standing_likelihood(home, FRUITS, &rule, &state);
                    let want = filling as f64 / orders as f64;
                    if want == 0.0 {
                        assert!(got <= STANDING_VIOLATION, "limit {limit}, {n} of {k}: {got}");
                    } else {
                        assert!((got - want).abs() < 1e-12, "limit {limit}, {n} of {k}: {got} against {want}");
                    }
                }
            }
        }
    }
}
