//! How strongly the demonstrations and the fridge's visible contents support each rule for a
//! category: P(evidence | rule). Put-away placements are replayed in order; among the places a
//! rule allows, the person is taken to choose uniformly, so broad rules explain a consistent
//! habit less well than narrow ones (the size principle). A person may slip: with a small
//! probability a placement goes to any place at all, whatever their rule, so a rule that one
//! placement contradicts is weighed down, not ruled out. Objects already standing in a fridge
//! were put there by the same preference in an unknown order: weaker evidence, judged by where a
//! rule could ever put them.

use crate::dataset::Demonstration;
use crate::fridge::{Category, FridgeState, Home, Item, Location, ObjectId};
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

/// What the evidence says of one rule for a category.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evidence {
    /// P(evidence | rule).
    pub likelihood: f64,
    /// How many demonstrated placements the rule does not allow (each explained as a slip).
    pub slips: usize,
}

/// P(evidence | rule) for category `c`: the demonstrations' placements, each a slip with
/// probability `slip` (then at any of the fridge's places), then every state's standing objects
/// (the demonstrations' initial states and the scenario's). With `slip` = 0 a placement the rule
/// does not allow rules it out.
pub fn likelihood(
    home: &Home,
    c: Category,
    rule: &Rule,
    demos: &[(Demonstration, crate::plan::SemanticPlan)],
    standing: &[&FridgeState],
    slip: f64,
) -> Evidence {
    let anywhere = slip / home.layout.len() as f64;
    let mut p = 1.0;
    let mut slips = 0;
    for placement in placements(home, c, rule, demos) {
        let chosen = if placement.allowed { (1.0 - slip) / placement.choices as f64 } else { 0.0 };
        slips += usize::from(!placement.allowed);
        p *= chosen + anywhere;
    }
    if p > 0.0 {
        for state in standing {
            p *= standing_likelihood(home, c, rule, state);
        }
    }
    Evidence { likelihood: p, slips }
}

/// One demonstrated placement of a category's object, judged by a rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Placement {
    /// Which demonstration, and which of its placements (both from 0).
    pub demonstration: usize,
    pub step: usize,
    pub object: ObjectId,
    pub at: Location,
    /// Whether the rule allowed it, and how many places it allowed then.
    pub allowed: bool,
    pub choices: usize,
}

/// Category `c`'s demonstrated placements in order, each judged by `rule` against the fridge as
/// the demonstration had left it.
pub fn placements(
    home: &Home,
    c: Category,
    rule: &Rule,
    demos: &[(Demonstration, crate::plan::SemanticPlan)],
) -> Vec<Placement> {
    let mut out = Vec::new();
    for (demonstration, (demo, plan)) in demos.iter().enumerate() {
        let mut state = demo.initial.clone();
        for (step, action) in plan.actions.iter().enumerate() {
            let at = action.landing(home);
            if home.category(action.object) == c {
                let allowed = rule.allowed(home, c, action.object, &state);
                out.push(Placement {
                    demonstration,
                    step,
                    object: action.object,
                    at,
                    allowed: allowed.contains(at),
                    choices: allowed.len(),
                });
            }
            state.add(at, Item { object: action.object, position: None });
        }
    }
    out
}

/// A demonstrated placement that a preference's rule for its category does not allow: the
/// learner, having settled on that preference, takes it for the person's slip, and says so.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Slip {
    /// Which demonstration (from 0) and which of its placements.
    pub demonstration: usize,
    pub step: usize,
    pub object: String,
    pub at: String,
    pub category: String,
    /// The rule the placement goes against, in words.
    pub rule: String,
}

impl Slip {
    /// One line for a transcript.
    pub fn words(&self) -> String {
        format!(
            "demonstration {} put the {} on the {}, against the learned rule ({})",
            self.demonstration + 1,
            self.object,
            self.at,
            self.rule
        )
    }
}

/// The placements of `demonstrations` that `pref` does not allow, in order. A demonstration
/// that cannot be replayed (its final state lacks an object it puts away) has none.
pub fn slips(home: &Home, pref: &crate::preference::Preference, demonstrations: &[Demonstration]) -> Vec<Slip> {
    let demos: Vec<(Demonstration, crate::plan::SemanticPlan)> =
        demonstrations.iter().filter_map(|d| d.as_plan(home).ok().map(|p| (d.clone(), p))).collect();
    let mut out = Vec::new();
    for (c, rule) in pref.rules() {
        for p in placements(home, c, &rule, &demos).into_iter().filter(|p| !p.allowed) {
            out.push(Slip {
                demonstration: p.demonstration,
                step: p.step,
                object: home.name(p.object).to_string(),
                at: home.place_words(p.at),
                category: home.category_name(c).to_string(),
                rule: crate::preference::text::spoken_clause(home, c, &rule),
            });
        }
    }
    out.sort_by_key(|s| (s.demonstration, s.step));
    out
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

    /// Three fruits put on the top left and one on the bottom right: a rule for the top left
    /// explains the fourth as a slip, weighed ε/places, and is ruled out only with ε = 0; the
    /// rule for the bottom right needs three slips and weighs far less.
    #[test]
    fn a_placement_against_a_rule_weighs_it_down_by_a_slip_and_rules_it_out_only_without_slips() {
        let home = Home::paper();
        let apples: Vec<ObjectId> = ["apple", "orange", "peach", "pear"].iter().map(|n| home.id(n).unwrap()).collect();
        let mut final_state = FridgeState::new();
        for (i, &o) in apples.iter().enumerate() {
            final_state.add(if i == 3 { BOTTOM_RIGHT } else { TOP_LEFT }, Item { object: o, position: None });
        }
        let demo = Demonstration { objects_to_put_away: apples.clone(), initial: FridgeState::new(), final_state };
        let demos = vec![(demo.clone(), demo.as_plan(home).unwrap())];
        let top_left = Rule::Specific(TOP_LEFT);
        let slip = 0.02;
        let e = likelihood(home, FRUITS, &top_left, &demos, &[], slip);
        let anywhere = slip / home.layout.len() as f64;
        let want = ((1.0 - slip) + anywhere).powi(3) * anywhere;
        assert_eq!(e.slips, 1);
        assert!((e.likelihood - want).abs() < 1e-15, "{} against {want}", e.likelihood);
        assert_eq!(likelihood(home, FRUITS, &top_left, &demos, &[], 0.0), Evidence { likelihood: 0.0, slips: 1 });
        let bottom_right = likelihood(home, FRUITS, &Rule::Specific(BOTTOM_RIGHT), &demos, &[], slip);
        assert!(bottom_right.slips == 3 && bottom_right.likelihood < e.likelihood * anywhere);
        let found = slips(home, &crate::preference::Preference::single(FRUITS, top_left), &[demo]);
        assert_eq!(found.len(), 1);
        assert_eq!((found[0].demonstration, found[0].step, found[0].object.as_str()), (0, 3, "pear"));
    }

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
