//! A person's slips in their demonstrations: an object put away where their own preference
//! would not have put it at that moment (the cucumber on a shelf their vegetables never go to),
//! as people do while showing a robot. Drawn after the clean demonstrations, so that the rest of
//! the case is what it would have been; every other placement still satisfies the preference.

use super::layout::{EPS, draw_x, free_spans};
use crate::dataset::Demonstration;
use crate::fridge::{FridgeState, Home, Item, Location};
use crate::preference::{Preference, reward};
use crate::rng::Rng;

/// Draws of `count` slips before the demonstrations are given up (some placements have no
/// other place with room, and a slip may upset a later placement's rule: a conditional's count).
const SLIP_TRIES: usize = 50;

/// Moves `count` put-away objects of `demos` to half-shelves the preference did not allow when
/// each was put away, where they fit; `None` when no such draw leaves exactly `count`
/// placements against the preference.
pub(super) fn slip(
    rng: &mut Rng,
    home: &Home,
    truth: &Preference,
    demos: &[Demonstration],
    count: usize,
) -> Option<Vec<Demonstration>> {
    if count == 0 {
        return Some(demos.to_vec());
    }
    (0..SLIP_TRIES).find_map(|_| {
        let mut slipped = demos.to_vec();
        for _ in 0..count {
            let d = rng.below(slipped.len());
            slip_one(rng, home, truth, &mut slipped[d])?;
        }
        (against(home, truth, &slipped) == count).then_some(slipped)
    })
}

/// How many of the demonstrations' placements the preference does not allow.
pub(super) fn against(home: &Home, truth: &Preference, demos: &[Demonstration]) -> usize {
    demos
        .iter()
        .map(|d| match d.as_plan(home) {
            Ok(plan) => reward::judge(home, truth, &d.initial, &plan).into_iter().filter(|v| *v == Some(false)).count(),
            Err(_) => usize::MAX / 4,
        })
        .sum()
}

/// One put-away object of `demo` at random moves to a half-shelf its rule did not allow then.
fn slip_one(rng: &mut Rng, home: &Home, truth: &Preference, demo: &mut Demonstration) -> Option<()> {
    let plan = demo.as_plan(home).ok()?;
    let step = rng.below(plan.actions.len().max(1));
    let action = plan.actions.get(step)?;
    let object = action.object;
    let from = action.landing(home);
    let mut before = demo.initial.clone();
    for earlier in &plan.actions[..step] {
        before.add(earlier.landing(home), Item { object: earlier.object, position: None });
    }
    let info = home.get(object);
    let allowed = truth.rule(info.category)?.allowed(home, info.category, object, &before);
    let mut rest: FridgeState = demo.final_state.clone();
    rest.remove(from, object)?;
    let fits = |l: Location| {
        info.height <= home.layout.place(l).height + EPS
            && free_spans(home, &rest, l).iter().any(|&(a, b)| b - a >= info.width - EPS)
    };
    let options: Vec<Location> = home.places().filter(|&l| l != from && !allowed.contains(l) && fits(l)).collect();
    if options.is_empty() {
        return None;
    }
    let at = *rng.pick(&options);
    let x = draw_x(rng, &free_spans(home, &rest, at), info.width)?;
    rest.add(at, Item { object, position: Some([x, home.layout.place(at).floor]) });
    demo.final_state = rest;
    Some(())
}
