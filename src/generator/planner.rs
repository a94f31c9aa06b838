//! The planner benchmark's dataset: scenarios at three levels of difficulty for the task
//! planner, in the reference format plus a `level` field. Each case borrows a ground-truth
//! preference and demonstrations from the preference dataset's generator (groups mixed) and gets
//! a new scenario. Levels differ in how many objects already stand in the fridge and how many are
//! put away. Easy and medium scenarios have a collision-free plan with R = 1 (proved by the
//! complete planner). On the hard level, the half-shelves the new objects belong to are filled
//! first until it is nearly full (less than `SLACK` of spare floor beyond what they need, or
//! slightly too little), so that space and preference are in tension: every object still fits
//! somewhere, and the best plan leaves at most one object away from where the preference wants it.

use super::{self as generate, Picker, Steer, free_spans, place};
use crate::dataset::{Case, Scenario};
use crate::fridge::{FridgeState, Home, Location, LocationSet};
use crate::preference::Preference;
use crate::rng::Rng;
use crate::world::{World, complete};

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Level {
    Easy,
    Medium,
    Hard,
}

impl Level {
    pub const ALL: [Level; 3] = [Level::Easy, Level::Medium, Level::Hard];

    pub fn name(self) -> &'static str {
        match self {
            Level::Easy => "easy",
            Level::Medium => "medium",
            Level::Hard => "hard",
        }
    }

    pub fn parse(text: &str) -> Option<Level> {
        Level::ALL.into_iter().find(|l| l.name() == text)
    }

    /// Objects already in the fridge, and objects to put away.
    pub fn counts(self) -> (usize, usize) {
        match self {
            Level::Easy => (4, 6),
            Level::Medium => (6, 7),
            Level::Hard => (8, 8),
        }
    }
}

/// Attempts at a scenario before a case is drawn again with the next seed.
const TRIES: usize = 60;

/// A hard scenario's tight half-shelf has less spare floor than this beyond what its objects need.
const SLACK: f64 = 0.05;

/// `per_level` cases per level, ids `"0"`, `"1"`, … in level order, objects drawn from
/// `catalog`; the same for the same seed and catalog.
pub fn generate(seed: u64, per_level: usize, home: &Home) -> Result<Vec<(Case, Level)>, generate::DrawError> {
    let base = generate::generate(generate::Profile::Benchmark, seed, per_level.max(1), home)?;
    let groups = base.len() / per_level.max(1);
    let root = Rng::new(seed ^ 0x0070_6c61_6e6e_6572);
    let mut out = Vec::with_capacity(3 * per_level);
    for (k, level) in Level::ALL.into_iter().enumerate() {
        // Successive preferences (groups mixed) until the level has its cases; a preference for
        // which no scenario works out is passed over.
        let mut made = 0;
        for attempt in 0..base.len() * 4 {
            if made == per_level {
                break;
            }
            let idx = k * base.len() * 4 + attempt;
            let from = &base[(idx % groups) * per_level + (idx / groups) % per_level];
            let Ok(truth) = from.ground_truth(home) else { continue };
            let mut rng = root.fork(idx as u64);
            let Some(scenario) = (0..TRIES).find_map(|_| draw(&mut rng, home, &truth, level)) else { continue };
            out.push((Case { id: out.len().to_string(), scenarios: vec![scenario], ..from.clone() }, level));
            made += 1;
        }
    }
    Ok(out)
}

/// The dataset as reference-format JSON, with each case's `level`.
pub fn to_json(cases: &[(Case, Level)], home: &Home) -> serde_json::Value {
    let plain: Vec<Case> = cases.iter().map(|(c, _)| c.clone()).collect();
    let mut value = crate::dataset::format::to_json(&plain, home);
    if let Some(map) = value.as_object_mut() {
        for (case, level) in cases {
            if let Some(obj) = map.get_mut(&case.id).and_then(|v| v.as_object_mut()) {
                obj.insert("level".into(), level.name().into());
            }
        }
    }
    value
}

/// The `level` of each case in a dataset file's JSON, if it has one.
pub fn levels(json: &serde_json::Value) -> std::collections::HashMap<String, Level> {
    json.as_object()
        .map(|m| m.iter().filter_map(|(id, v)| Some((id.clone(), Level::parse(v.get("level")?.as_str()?)?))).collect())
        .unwrap_or_default()
}

fn draw(rng: &mut Rng, home: &Home, truth: &Preference, level: Level) -> Option<Scenario> {
    let (in_fridge, put_away) = level.counts();
    let mut picker = Picker::fitting(home, truth);
    let objects: Vec<_> = (0..put_away).map(|_| picker.pick(rng, home, |_| true)).collect::<Option<_>>()?;
    let mut state = FridgeState::new();
    let crowded = if level == Level::Hard {
        crowd_preferred_places(rng, home, truth, &mut state, &mut picker, &objects, in_fridge)?
    } else {
        LocationSet::EMPTY
    };
    while state.total() < in_fridge {
        // The rest of the fridge fills up elsewhere: crowded half-shelves stay nearly full.
        let elsewhere = |id| {
            let c = home.category(id);
            truth.rule(c).is_some_and(|r| r.allowed(home, c, id, &state).iter().all(|l| !crowded.contains(l)))
        };
        let object = picker.pick_where(rng, home, elsewhere)?;
        // An object with no room where it belongs is skipped; the picker moves on.
        let _ = place(rng, home, truth, &mut state, object, Steer::Free);
    }
    let tension = crowded.iter().any(|l| spare_room(home, truth, &state, &objects, l) < SLACK);
    let scenario = Scenario { objects_to_put_away: objects, initial: state };
    // Easy and medium scenarios can be solved perfectly. Hard ones have a nearly full preferred
    // half-shelf, and the best plan misses at most one object.
    let needed = if level == Level::Hard { (tension, 1) } else { (true, 0) };
    (needed.0 && best_possible(home, &scenario, truth).is_some_and(|missed| missed <= needed.1)).then_some(scenario)
}

/// The floor left on half-shelf `l`'s widest free stretch beyond what the objects to put away
/// whose place it is (in the empty fridge) need side by side; negative when they cannot all fit.
fn spare_room(
    home: &Home,
    truth: &Preference,
    state: &FridgeState,
    objects: &[crate::fridge::ObjectId],
    l: Location,
) -> f64 {
    let empty = FridgeState::new();
    let bound: f64 = objects
        .iter()
        .filter(|&&o| {
            let c = home.category(o);
            truth.rule(c).and_then(|r| r.allowed(home, c, o, &empty).iter().next()) == Some(l)
        })
        .map(|&o| home.get(o).width)
        .sum();
    free_spans(home, state, l).iter().map(|(a, b)| b - a).fold(0.0, f64::max) - bound
}

/// Fills the half-shelf most of the objects to put away belong to (as the empty fridge is) with
/// other objects the preference puts there, until it is nearly full: its widest free stretch is
/// at most `SLACK` wider than the objects bound for it need (or, failing that, narrower than they
/// need by less than the widest of them).
fn crowd_preferred_places(
    rng: &mut Rng,
    home: &Home,
    truth: &Preference,
    state: &mut FridgeState,
    picker: &mut Picker,
    objects: &[crate::fridge::ObjectId],
    limit: usize,
) -> Option<LocationSet> {
    let empty = FridgeState::new();
    let (mut demand, mut largest) = (vec![0.0f64; home.layout.len()], vec![0.0f64; home.layout.len()]);
    for &o in objects {
        let c = home.category(o);
        let allowed = truth.rule(c)?.allowed(home, c, o, &empty);
        let at = allowed.iter().next()?.index();
        demand[at] += home.get(o).width;
        largest[at] = largest[at].max(home.get(o).width);
    }
    let widest =
        |state: &FridgeState, l: Location| free_spans(home, state, l).iter().map(|(a, b)| b - a).fold(0.0, f64::max);
    // The half-shelf most objects are bound for is the one made tight.
    let target = home.places().max_by(|a, b| demand[a.index()].total_cmp(&demand[b.index()]))?;
    for l in [target] {
        for _ in 0..20 {
            if state.total() >= limit || widest(state, l) < demand[l.index()] + SLACK {
                break;
            }
            let fits_here = |id| {
                let c = home.category(id);
                truth.rule(c).is_some_and(|r| r.allowed(home, c, id, state).contains(l))
            };
            let Some(object) = picker.pick_where(rng, home, fits_here) else { break };
            let before = state.count(l);
            let _ = place(rng, home, truth, state, object, Steer::Prefer(l));
            // Nearly full, not blocked: room stays for all but at most one of the objects bound here.
            if state.count(l) > before && widest(state, l) < demand[l.index()] - largest[l.index()] {
                state.remove_last(l);
            }
        }
    }
    Some(LocationSet::single(target))
}

/// How many objects, at best, cannot go where `preference` allows, when every object must fit
/// somewhere; `None` when they cannot all fit or the complete planner could not decide.
fn best_possible(home: &Home, scenario: &Scenario, preference: &Preference) -> Option<usize> {
    let world = World::from_state(home, &scenario.initial).ok()?;
    let result = complete::plan(&world, home, preference, &scenario.objects_to_put_away, None, complete::NODE_BUDGET);
    let decided =
        result.verdict == complete::Verdict::Optimal || result.satisfied == scenario.objects_to_put_away.len();
    (decided && result.unplaced.is_empty()).then(|| scenario.objects_to_put_away.len() - result.satisfied)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preference::reward;

    #[test]
    fn levels_have_their_counts_and_every_object_fits() {
        let cases = generate(3, 4, Home::paper()).unwrap();
        assert_eq!(cases.len(), 12);
        let home = Home::paper();
        for (case, level) in &cases {
            let s = &case.scenarios[0];
            assert_eq!((s.initial.total(), s.objects_to_put_away.len()), level.counts(), "case {}", case.id);
            let world = World::from_state(home, &s.initial).unwrap();
            assert!(world.violations().is_empty(), "case {}", case.id);
            let truth = case.ground_truth(home).unwrap();
            let missed = best_possible(home, s, &truth).expect("every object fits");
            assert!(missed <= usize::from(*level == Level::Hard), "case {}: {missed} cannot go where wanted", case.id);
            // The demonstrations still replay with R = 1 under the case's truth.
            for d in &case.demonstrations {
                assert_eq!(reward(home, &truth, &d.initial, &d.as_plan(home).unwrap()), 1.0);
            }
        }
        assert_eq!(cases.iter().filter(|(_, l)| *l == Level::Hard).count(), 4);
    }

    /// Checked with the world model's own free-floor computation: in every hard scenario some
    /// half-shelf has less than SLACK of free floor beyond what the objects bound for it need.
    #[test]
    fn hard_scenarios_have_a_nearly_full_preferred_half_shelf() {
        let home = Home::paper();
        let empty = FridgeState::new();
        for (case, level) in generate(4, 3, Home::paper()).unwrap().into_iter().filter(|(_, l)| *l == Level::Hard) {
            let truth = case.ground_truth(home).unwrap();
            let s = &case.scenarios[0];
            let world = World::from_state(home, &s.initial).unwrap();
            let tight = home.places().any(|l| {
                let need: f64 = s
                    .objects_to_put_away
                    .iter()
                    .filter(|&&o| {
                        truth
                            .rule(home.category(o))
                            .and_then(|r| r.allowed(home, home.category(o), o, &empty).iter().next())
                            == Some(l)
                    })
                    .map(|&o| home.get(o).width)
                    .sum();
                need > 0.0 && world.widest_gap(l) < need + SLACK
            });
            assert!(tight, "case {} ({level:?}) has room to spare everywhere", case.id);
        }
    }

    #[test]
    fn the_json_carries_levels_and_reads_back() {
        let cases = generate(5, 2, Home::paper()).unwrap();
        let json = to_json(&cases, Home::paper());
        let back = crate::dataset::format::parse("planner.json", &json.to_string(), Home::paper()).unwrap();
        assert_eq!(back.len(), cases.len());
        let levels = levels(&json);
        assert!(cases.iter().all(|(c, l)| levels.get(&c.id) == Some(l)));
    }
}
