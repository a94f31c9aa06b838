//! Synthetic benchmark cases drawn to spec §4–§5: a ground-truth preference for each group and
//! sub-variant, two demonstrations whose fridges the preference filled before some half-shelves
//! were emptied, and a discriminating scenario that has a witness plan.
//! Owns the drawing, the layout of positions on half-shelves and the searches that check a case
//! (a witness plan, the naive guess). It decides no rule semantics — what a placement may do is
//! `Rule::allowed`'s call — and reads nothing from disk.

use super::case::{Case, Demonstration, Group, Scenario};
use crate::fridge::{
    Catalog, Category, FridgeState, GeneralLocation, Item, Location, LocationSet, ObjectId, ObjectInfo, Region, Side,
};
use crate::plan::{Action, SemanticPlan};
use crate::preference::{Preference, Rule, text};
use crate::rng::Rng;

const DEMONSTRATIONS: usize = 2;
const DEMO_OBJECTS: usize = 7;
const DEMO_PUT_AWAY: usize = 4;
const SCENARIO_INITIAL: usize = 4;
const SCENARIO_PUT_AWAY: usize = 6;
/// Draws of a pair of demonstrations, then of a scenario for them, before the case starts over
/// with a fresh preference.
const DEMO_TRIES: usize = 100;
const SCENARIO_TRIES: usize = 60;
/// Search nodes before a search gives up; a search that gives up counts as failed, so the
/// generator redraws rather than spending long on an awkward fridge.
const SEARCH_BUDGET: usize = 200_000;
/// Gaps between objects are drawn on this grid. Every catalog width is a multiple of it, so
/// packed edges meet exactly and positions print as short decimals.
const GRID: f64 = 0.025;
/// Tolerance for comparing edges computed in floating point.
const EPS: f64 = 1e-9;

/// `5 * per_group` cases with ids `"0"`, `"1"`, … in group order, the same for the same seed.
pub fn generate(seed: u64, per_group: usize) -> Vec<Case> {
    let root = Rng::new(seed);
    let catalog = Catalog::builtin();
    let mut cases = Vec::with_capacity(Group::ALL.len() * per_group);
    for (g, group) in Group::ALL.into_iter().enumerate() {
        let mut order = variants(group, per_group);
        // Shuffled so that a case's id says nothing about its sub-variant.
        root.fork(u64::MAX - g as u64).shuffle(&mut order);
        for variant in order {
            let id = cases.len();
            cases.push(draw_case(&mut root.fork(id as u64), catalog, id.to_string(), group, variant));
        }
    }
    cases
}

/// A plan for one scenario that scores R = 1 under the case's ground truth, with the fridge it
/// leaves behind (positions included, every object inside its half-shelf, none overlapping).
#[derive(Clone, Debug, PartialEq)]
pub struct Witness {
    pub plan: SemanticPlan,
    pub final_state: FridgeState,
}

/// Searches for a witness for `case.scenarios[scenario]`. `None` when the ground truth does not
/// parse, the scenario does not exist, or no plan both satisfies the truth and fits.
pub fn witness(case: &Case, scenario: usize) -> Option<Witness> {
    let truth = case.ground_truth().ok()?;
    find_witness(Catalog::builtin(), &truth, case.scenarios.get(scenario)?)
}

/// The plan of [`witness`].
pub fn witness_plan(case: &Case, scenario: usize) -> Option<SemanticPlan> {
    witness(case, scenario).map(|w| w.plan)
}

/// Whether the naive guess — every category at the half-shelf where the demonstrations most
/// often show it, ties broken any way — cannot put the scenario's objects away with R = 1 in a
/// way that fits, whatever the order.
pub fn is_discriminating(case: &Case, scenario: usize) -> bool {
    let catalog = Catalog::builtin();
    match (case.ground_truth(), case.scenarios.get(scenario)) {
        (Ok(truth), Some(s)) => naive_fails(catalog, &truth, &naive_guess(catalog, &case.demonstrations), s),
        _ => false,
    }
}

/// The shape of a group's preferences: which rule its special categories get, and how many.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Variant {
    Specific,
    General(usize),
    Together(usize),
    NextTo,
    Except(usize),
    IfSpace(usize),
}

/// The spec's proportions per group (of 20: 10/10, or 10/5/5 for relative position).
fn variant_weights(group: Group) -> &'static [(Variant, usize)] {
    match group {
        Group::SpecificLocation => &[(Variant::Specific, 1)],
        Group::GeneralLocation => &[(Variant::General(1), 1), (Variant::General(2), 1)],
        Group::RelativePosition => &[(Variant::Together(1), 2), (Variant::Together(2), 1), (Variant::NextTo, 1)],
        Group::SubcategoryException => &[(Variant::Except(1), 1), (Variant::Except(2), 1)],
        Group::Conditional => &[(Variant::IfSpace(1), 1), (Variant::IfSpace(2), 1)],
    }
}

/// The sub-variants of `n` cases, in the spec's proportions scaled to `n`: case i takes the
/// variant whose share of the weights covers i/n, so n = 20 gives the spec's counts exactly and
/// the first variant is never left out.
fn variants(group: Group, n: usize) -> Vec<Variant> {
    let weights = variant_weights(group);
    let total: usize = weights.iter().map(|w| w.1).sum();
    (0..n)
        .map(|i| {
            let mut covered = 0;
            weights
                .iter()
                .find(|&&(_, w)| {
                    covered += w;
                    i * total < covered * n
                })
                .map_or(weights[0].0, |&(v, _)| v)
        })
        .collect()
}

/// Rejection sampling: each attempt draws a fresh preference, demonstrations and scenarios, and
/// a fair share of attempts succeed, so the loop ends (the tests generate hundreds of cases).
fn draw_case(rng: &mut Rng, catalog: &Catalog, id: String, group: Group, variant: Variant) -> Case {
    let discriminating = group != Group::SpecificLocation;
    loop {
        let truth = draw_preference(rng, variant);
        let Some(demonstrations) = draw_demonstrations(rng, catalog, &truth) else { continue };
        let naive = naive_guess(catalog, &demonstrations);
        let scenario = (0..SCENARIO_TRIES).find_map(|_| draw_scenario(rng, catalog, &truth, &naive, discriminating));
        if let Some(scenario) = scenario {
            return Case {
                id,
                kind: Some(group),
                label: None,
                gt_preference: Some(text::render(&truth)),
                demonstrations,
                scenarios: vec![scenario],
            };
        }
    }
}

/// A complete preference of the variant's shape. Every category first gets its own half-shelf
/// (its "home"); the special categories then replace that rule, an exception keeping the home as
/// its usual place and a conditional as its first place. So the categories not named by the
/// special rule sit on distinct half-shelves, and no two homes collide.
fn draw_preference(rng: &mut Rng, variant: Variant) -> Preference {
    let mut cats = Category::ALL;
    rng.shuffle(&mut cats);
    let mut homes = Location::ALL;
    rng.shuffle(&mut homes);
    let mut pref = Preference::new();
    for (&c, &home) in cats.iter().zip(&homes) {
        pref.set(c, Rule::Specific(home));
    }
    match variant {
        Variant::Specific => {}
        Variant::General(k) => {
            let mut places = GeneralLocation::ALL;
            rng.shuffle(&mut places);
            for (&c, &g) in cats.iter().zip(&places).take(k) {
                pref.set(c, Rule::General(g));
            }
        }
        Variant::Together(k) => {
            for &c in &cats[..k] {
                pref.set(c, Rule::Together);
            }
        }
        Variant::NextTo => pref.set(cats[0], Rule::NextTo(cats[1])),
        Variant::Except(k) => {
            for (&c, &usual) in cats.iter().zip(&homes).take(k) {
                let attribute = *rng.pick(c.subcategories());
                let others: Vec<Location> = Location::ALL.into_iter().filter(|&l| l != usual).collect();
                pref.set(c, Rule::Except { usual, attribute, other: *rng.pick(&others) });
            }
        }
        Variant::IfSpace(k) => {
            // Overflow never lands on a conditional's first place, so each limit counts only its
            // own category's objects and one conditional does not trip the other.
            let spill: Vec<Location> = Location::ALL.into_iter().filter(|l| !homes[..k].contains(l)).collect();
            for (&c, &first) in cats.iter().zip(&homes).take(k) {
                let limit = 1 + rng.below(3) as u8;
                pref.set(c, Rule::IfSpace { limit, first, otherwise: *rng.pick(&spill) });
            }
        }
    }
    pref
}

/// The categories whose rule is not a plain specific location.
fn special_rules(truth: &Preference) -> Vec<(Category, Rule)> {
    truth.rules().filter(|(_, r)| !matches!(r, Rule::Specific(_))).collect()
}

fn draw_demonstrations(rng: &mut Rng, catalog: &Catalog, truth: &Preference) -> Option<Vec<Demonstration>> {
    (0..DEMO_TRIES).find_map(|_| {
        let demos =
            (0..DEMONSTRATIONS).map(|i| draw_demonstration(rng, catalog, truth, i)).collect::<Option<Vec<_>>>()?;
        shows_enough(catalog, truth, &demos).then_some(demos)
    })
}

/// One demonstration (spec §4): the preference fills a fridge with seven objects one by one,
/// then whole half-shelves holding four objects in all are emptied, and the person puts those
/// four back, in an order in which each placement satisfies the preference.
fn draw_demonstration(rng: &mut Rng, catalog: &Catalog, truth: &Preference, index: usize) -> Option<Demonstration> {
    let mut picker = Picker::default();
    // One object of each special category per demonstration, so that its rule shows; an
    // exception's attribute shows in the first demonstration and the rest of its category in
    // the second.
    for (c, rule) in special_rules(truth) {
        match rule {
            Rule::Except { attribute, .. } => {
                picker.pick(rng, catalog, |o| o.category == c && (o.subcategory == Some(attribute)) == (index == 0))?
            }
            _ => picker.pick(rng, catalog, |o| o.category == c)?,
        };
    }
    while picker.taken.len() < DEMO_OBJECTS {
        picker.pick(rng, catalog, |_| true)?;
    }
    let mut objects = picker.taken;
    rng.shuffle(&mut objects);
    let mut full = FridgeState::new();
    for &object in &objects {
        place(rng, catalog, truth, &mut full, object, Steer::Free)?;
    }

    let emptied = pick_emptied(rng, &full)?;
    let mut initial = FridgeState::new();
    let mut put_away = Vec::new();
    for (l, item) in full.items() {
        if emptied.contains(l) {
            put_away.push((item.object, l));
        } else {
            initial.add(l, *item);
        }
    }
    rng.shuffle(&mut put_away);
    // Each object goes back where it stood; the search only finds an order that works.
    let (ids, spots): (Vec<ObjectId>, Vec<LocationSet>) =
        put_away.iter().map(|&(o, l)| (o, LocationSet::single(l))).unzip();
    let mut search = Search::new(catalog, truth, &ids, spots, None);
    search.run(&initial).then(|| Demonstration {
        objects_to_put_away: search.steps.iter().map(|&(i, _)| ids[i]).collect(),
        initial,
        final_state: full,
    })
}

/// A random set of occupied half-shelves holding exactly the objects to put away.
fn pick_emptied(rng: &mut Rng, state: &FridgeState) -> Option<LocationSet> {
    let occupied: Vec<Location> = Location::ALL.into_iter().filter(|&l| state.count(l) > 0).collect();
    let choices: Vec<LocationSet> = (1u32..1 << occupied.len())
        .map(|mask| occupied.iter().enumerate().filter(|(i, _)| mask >> i & 1 == 1).map(|(_, &l)| l).collect())
        .filter(|set: &LocationSet| set.iter().map(|l| state.count(l)).sum::<usize>() == DEMO_PUT_AWAY)
        .collect();
    (!choices.is_empty()).then(|| *rng.pick(&choices))
}

/// Whether the demonstrations give a learner something to go on: every category shows (so the
/// naive guess is defined for each), each special category at least twice, and an exception
/// both with and without its attribute.
fn shows_enough(catalog: &Catalog, truth: &Preference, demos: &[Demonstration]) -> bool {
    let shown: Vec<&ObjectInfo> =
        demos.iter().flat_map(|d| d.final_state.items().map(|(_, it)| catalog.get(it.object))).collect();
    let count = |keep: &dyn Fn(&ObjectInfo) -> bool| shown.iter().filter(|o| keep(o)).count();
    Category::ALL.into_iter().all(|c| count(&|o| o.category == c) > 0)
        && special_rules(truth).into_iter().all(|(c, rule)| {
            count(&|o| o.category == c) >= 2
                && match rule {
                    Rule::Except { attribute, .. } => {
                        count(&|o| o.category == c && o.subcategory == Some(attribute)) > 0
                            && count(&|o| o.category == c && o.subcategory != Some(attribute)) > 0
                    }
                    _ => true,
                }
        })
}

/// For each category, the half-shelves where the demonstrations' final states most often show
/// it, ties kept (all six when it never shows).
fn naive_guess(catalog: &Catalog, demos: &[Demonstration]) -> [LocationSet; 5] {
    let mut counts = [[0usize; 6]; 5];
    for (l, it) in demos.iter().flat_map(|d| d.final_state.items()) {
        counts[catalog.category(it.object).index()][l.index()] += 1;
    }
    counts.map(|row| {
        let best = row.iter().copied().max().unwrap_or(0);
        Location::ALL.into_iter().filter(|l| best == 0 || row[l.index()] == best).collect()
    })
}

/// How a scenario's initial object is placed: by the preference at random, by the preference at
/// a chosen half-shelf when it allows that one and there is room, or deliberately off the
/// preference (an object someone else left in the wrong place).
#[derive(Clone, Copy, Debug)]
pub(super) enum Steer {
    Free,
    Prefer(Location),
    Force(Location),
}

/// What a scenario holds before it is laid out: the objects already in the fridge, in the
/// order they are placed (steered ones first), and the objects to put away.
struct Recipe {
    initial: Vec<(ObjectId, Steer)>,
    put_away: Vec<ObjectId>,
}

/// A scenario: a fridge holding four objects, laid out by the preference (steered where the
/// recipe says), and six objects to put away; accepted once it has a witness and, outside the
/// specific-location group, defeats the naive guess.
fn draw_scenario(
    rng: &mut Rng,
    catalog: &Catalog,
    truth: &Preference,
    naive: &[LocationSet; 5],
    discriminating: bool,
) -> Option<Scenario> {
    let recipe = recipe(rng, catalog, truth, naive)?;
    let mut initial = FridgeState::new();
    for (object, steer) in recipe.initial {
        place(rng, catalog, truth, &mut initial, object, steer)?;
    }
    let scenario = Scenario { objects_to_put_away: recipe.put_away, initial };
    find_witness(catalog, truth, &scenario)?;
    if discriminating && !naive_fails(catalog, truth, naive, &scenario) {
        return None;
    }
    Some(scenario)
}

/// Chooses the scenario's objects so that one special category is likely to defeat the naive
/// guess; the final word is `naive_fails`. The rest are random objects.
fn recipe(rng: &mut Rng, catalog: &Catalog, truth: &Preference, naive: &[LocationSet; 5]) -> Option<Recipe> {
    let mut picker = Picker::default();
    let mut initial = Vec::new();
    let mut put_away = Vec::new();
    // A category that must not appear beyond what the recipe places (a next-to rule's neighbour).
    let mut banned = None;
    let specials = special_rules(truth);
    if !specials.is_empty() {
        let (c, rule) = *rng.pick(&specials);
        let guess = naive[c.index()];
        let of_c = |o: &ObjectInfo| o.category == c;
        match rule {
            Rule::Specific(_) => {}
            Rule::General(_) => {
                // A general location satisfies every guess inside it, so only room can defeat
                // the guess: crowd the guessed half-shelf so that one of the category's objects
                // no longer fits there, while the rest of the general location has room.
                let crowded = only(guess)?;
                for _ in 0..3 {
                    initial.push((picker.pick(rng, catalog, of_c)?, Steer::Prefer(crowded)));
                }
                for _ in 0..2 {
                    put_away.push(picker.pick(rng, catalog, of_c)?);
                }
            }
            Rule::Together => {
                // The category already stands away from where the demonstrations showed it, so
                // its new objects must join it there.
                let spot = pick_location(rng, minus(LocationSet::ALL, guess))?;
                for _ in 0..1 + rng.below(2) {
                    initial.push((picker.pick(rng, catalog, of_c)?, Steer::Prefer(spot)));
                }
                for _ in 0..1 + rng.below(2) {
                    put_away.push(picker.pick(rng, catalog, of_c)?);
                }
            }
            Rule::NextTo(d) => {
                // Someone left the neighbour category off its own half-shelf: the category must
                // follow it there, not go where the demonstrations showed it (next to the
                // neighbour at home). No other object of the neighbour may show up, or home
                // would be next to it again.
                let Some(Rule::Specific(home)) = truth.rule(d) else { return None };
                let spot = pick_location(rng, minus(minus(LocationSet::ALL, guess), LocationSet::single(home)))?;
                for _ in 0..1 + rng.below(2) {
                    initial.push((picker.pick(rng, catalog, |o| o.category == d)?, Steer::Force(spot)));
                }
                if rng.chance(0.5) {
                    initial.push((picker.pick(rng, catalog, of_c)?, Steer::Free));
                }
                for _ in 0..1 + rng.below(2) {
                    put_away.push(picker.pick(rng, catalog, of_c)?);
                }
                banned = Some(d);
            }
            Rule::Except { usual, attribute, other } => {
                // Put away objects whose place is not the one the demonstrations mostly show.
                let misplaced = |o: &ObjectInfo| {
                    let place = if o.subcategory == Some(attribute) { other } else { usual };
                    o.category == c && !guess.contains(place)
                };
                for _ in 0..1 + rng.below(2) {
                    put_away.push(picker.pick(rng, catalog, misplaced)?);
                }
            }
            Rule::IfSpace { limit, first, otherwise } => {
                let limit = limit as usize;
                let (before, after) = if guess == LocationSet::single(first) {
                    // The guess is the first place: bring one object more than it may hold.
                    let before = rng.below(limit + 1);
                    (before, limit - before + 1)
                } else if guess == LocationSet::single(otherwise) {
                    // The guess is the overflow place: leave the first place room for one.
                    (rng.below(limit), 1 + rng.below(2))
                } else {
                    return None;
                };
                for _ in 0..before {
                    initial.push((picker.pick(rng, catalog, of_c)?, Steer::Free));
                }
                for _ in 0..after {
                    put_away.push(picker.pick(rng, catalog, of_c)?);
                }
            }
        }
    }
    if initial.len() > SCENARIO_INITIAL || put_away.len() > SCENARIO_PUT_AWAY {
        return None;
    }
    let other = |o: &ObjectInfo| Some(o.category) != banned;
    while initial.len() < SCENARIO_INITIAL {
        initial.push((picker.pick(rng, catalog, other)?, Steer::Free));
    }
    while put_away.len() < SCENARIO_PUT_AWAY {
        put_away.push(picker.pick(rng, catalog, other)?);
    }
    rng.shuffle(&mut put_away);
    Some(Recipe { initial, put_away })
}

fn minus(a: LocationSet, b: LocationSet) -> LocationSet {
    a.iter().filter(|&l| !b.contains(l)).collect()
}

/// The one half-shelf of a singleton set.
fn only(set: LocationSet) -> Option<Location> {
    (set.len() == 1).then(|| set.iter().next()).flatten()
}

fn pick_location(rng: &mut Rng, set: LocationSet) -> Option<Location> {
    let options: Vec<Location> = set.iter().collect();
    (!options.is_empty()).then(|| *rng.pick(&options))
}

/// Draws distinct objects from the catalog.
#[derive(Default)]
pub(super) struct Picker {
    taken: Vec<ObjectId>,
}

impl Picker {
    pub(super) fn pick(
        &mut self,
        rng: &mut Rng,
        catalog: &Catalog,
        keep: impl Fn(&ObjectInfo) -> bool,
    ) -> Option<ObjectId> {
        self.pick_where(rng, catalog, |id| keep(catalog.get(id)))
    }

    pub(super) fn pick_where(
        &mut self,
        rng: &mut Rng,
        catalog: &Catalog,
        keep: impl Fn(ObjectId) -> bool,
    ) -> Option<ObjectId> {
        let options: Vec<ObjectId> = catalog.ids().filter(|id| !self.taken.contains(id) && keep(*id)).collect();
        if options.is_empty() {
            return None;
        }
        let id = *rng.pick(&options);
        self.taken.push(id);
        Some(id)
    }
}

/// Puts `object` into `state` the way a person following `truth` would: at a half-shelf the
/// preference allows at this moment and that has room (the steered one if it qualifies, else one
/// at random), at a random free position there. `None` when no allowed half-shelf has room.
pub(super) fn place(
    rng: &mut Rng,
    catalog: &Catalog,
    truth: &Preference,
    state: &mut FridgeState,
    object: ObjectId,
    steer: Steer,
) -> Option<()> {
    let info = catalog.get(object);
    let allowed = match steer {
        Steer::Force(l) => LocationSet::single(l),
        _ => truth.rule(info.category)?.allowed(catalog, info.category, object, state),
    };
    let roomy: Vec<Location> = allowed
        .iter()
        .filter(|&l| free_spans(catalog, state, l).iter().any(|&(a, b)| b - a >= info.width - EPS))
        .collect();
    let at = match steer {
        Steer::Prefer(l) if roomy.contains(&l) => l,
        _ if roomy.is_empty() => return None,
        _ => *rng.pick(&roomy),
    };
    let x = draw_x(rng, &free_spans(catalog, state, at), info.width)?;
    state.add(at, Item { object, position: Some([x, at.shelf().floor()]) });
    Some(())
}

/// The x-range of a half-shelf.
fn x_range(l: Location) -> (f64, f64) {
    match l.side() {
        Side::Left => (0.0, 0.5),
        Side::Right => (0.5, 1.0),
    }
}

/// The stretches of a half-shelf no object covers, left to right. Objects without a position
/// take no room: there is nothing to lay out around.
pub(super) fn free_spans(catalog: &Catalog, state: &FridgeState, l: Location) -> Vec<(f64, f64)> {
    let (lo, hi) = x_range(l);
    let mut covered: Vec<(f64, f64)> =
        state.at(l).iter().filter_map(|it| it.position.map(|[x, _]| (x, x + catalog.get(it.object).width))).collect();
    covered.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut spans = Vec::new();
    let mut cursor = lo;
    for (start, end) in covered {
        if start.min(hi) > cursor + EPS {
            spans.push((cursor, start.min(hi)));
        }
        cursor = cursor.max(end);
    }
    if hi > cursor + EPS {
        spans.push((cursor, hi));
    }
    spans
}

/// A left edge in a span wide enough: flush against one end of it, give or take up to two grid
/// steps, so that the rest of the span stays in one piece for later objects.
fn draw_x(rng: &mut Rng, spans: &[(f64, f64)], width: f64) -> Option<f64> {
    let fitting: Vec<(f64, f64)> = spans.iter().copied().filter(|&(a, b)| b - a >= width - EPS).collect();
    if fitting.is_empty() {
        return None;
    }
    let (a, b) = *rng.pick(&fitting);
    let steps = (((b - a - width).max(0.0) + EPS) / GRID).floor().min(2.0) as usize;
    let gap = rng.below(steps + 1) as f64 * GRID;
    let x = if rng.chance(0.5) { a + gap } else { b - width - gap };
    Some(tidy(x))
}

/// Removes floating-point noise from sums of grid values (0.35000000000000003 → 0.35) so that a
/// written dataset reads back bit for bit; any other value is left as it is.
fn tidy(x: f64) -> f64 {
    let r = (x * 1000.0).round() / 1000.0;
    if (r - x).abs() < EPS { r } else { x }
}

/// Left edges for `widths` inside `spans`, or `None` when they cannot all fit. Each object goes
/// to a span (largest first, backtracking) so that no span is overfilled, and objects in a span
/// stand side by side from its left end; exact for the handful of objects a half-shelf holds.
fn pack(spans: &[(f64, f64)], widths: &[f64]) -> Option<Vec<f64>> {
    let room: Vec<f64> = spans.iter().map(|&(a, b)| b - a).collect();
    let slot = crate::world::packing::assign(&room, widths)?;
    let mut cursor: Vec<f64> = spans.iter().map(|s| s.0).collect();
    Some(
        (0..widths.len())
            .map(|i| {
                let x = tidy(cursor[slot[i]]);
                cursor[slot[i]] += widths[i];
                x
            })
            .collect(),
    )
}

/// Room left on each half-shelf for the objects a search puts there: the free spans of the
/// fridge the search started from, and the widths placed on each so far, in placement order.
struct Room {
    spans: [Vec<(f64, f64)>; 6],
    placed: [Vec<f64>; 6],
}

impl Room {
    fn new(catalog: &Catalog, state: &FridgeState) -> Room {
        Room { spans: Location::ALL.map(|l| free_spans(catalog, state, l)), placed: Default::default() }
    }

    fn fits(&self, l: Location, width: f64) -> bool {
        let mut widths = self.placed[l.index()].clone();
        widths.push(width);
        pack(&self.spans[l.index()], &widths).is_some()
    }

    /// Left edges for everything placed at `l`, in placement order.
    fn layout(&self, l: Location) -> Vec<f64> {
        pack(&self.spans[l.index()], &self.placed[l.index()]).unwrap_or_default()
    }
}

/// A depth-first search for an order of `objects`, and a half-shelf for each among its
/// `options`, in which every placement satisfies `truth` at the moment it is made and, with a
/// `room`, everything fits. Objects are tried in list order first, so a list that already works
/// comes back unchanged.
struct Search<'a> {
    catalog: &'a Catalog,
    truth: &'a Preference,
    objects: &'a [ObjectId],
    options: Vec<LocationSet>,
    room: Option<Room>,
    used: Vec<bool>,
    /// The placements found, as (index into `objects`, half-shelf).
    steps: Vec<(usize, Location)>,
    budget: usize,
}

impl<'a> Search<'a> {
    fn new(
        catalog: &'a Catalog,
        truth: &'a Preference,
        objects: &'a [ObjectId],
        options: Vec<LocationSet>,
        room: Option<Room>,
    ) -> Search<'a> {
        Search {
            catalog,
            truth,
            objects,
            options,
            room,
            used: vec![false; objects.len()],
            steps: Vec::new(),
            budget: SEARCH_BUDGET,
        }
    }

    /// Whether a plan was found (then in `steps`); false also when the budget ran out.
    fn run(&mut self, initial: &FridgeState) -> bool {
        self.dfs(initial)
    }

    fn dfs(&mut self, state: &FridgeState) -> bool {
        if self.steps.len() == self.objects.len() {
            return true;
        }
        for i in 0..self.objects.len() {
            if self.used[i] {
                continue;
            }
            let object = self.objects[i];
            let info = self.catalog.get(object);
            let Some(rule) = self.truth.rule(info.category) else { return false };
            let options = self.options[i];
            let allowed = rule.allowed(self.catalog, info.category, object, state);
            for l in allowed.iter().filter(|&l| options.contains(l)) {
                if self.budget == 0 {
                    return false;
                }
                self.budget -= 1;
                if self.room.as_ref().is_some_and(|room| !room.fits(l, info.width)) {
                    continue;
                }
                let mut next = state.clone();
                next.add(l, Item { object, position: None });
                self.used[i] = true;
                self.steps.push((i, l));
                if let Some(room) = &mut self.room {
                    room.placed[l.index()].push(info.width);
                }
                if self.dfs(&next) {
                    return true;
                }
                if let Some(room) = &mut self.room {
                    room.placed[l.index()].pop();
                }
                self.steps.pop();
                self.used[i] = false;
            }
        }
        false
    }
}

/// A plan for the scenario scoring R = 1 under `truth` that fits, with its final fridge.
fn find_witness(catalog: &Catalog, truth: &Preference, scenario: &Scenario) -> Option<Witness> {
    let objects = &scenario.objects_to_put_away;
    let room = Room::new(catalog, &scenario.initial);
    let mut search = Search::new(catalog, truth, objects, vec![LocationSet::ALL; objects.len()], Some(room));
    if !search.run(&scenario.initial) {
        return None;
    }
    let room = search.room?;
    let xs = Location::ALL.map(|l| room.layout(l));
    let mut next = [0usize; 6];
    let mut final_state = scenario.initial.clone();
    let mut actions = Vec::with_capacity(objects.len());
    for &(i, l) in &search.steps {
        let x = *xs[l.index()].get(next[l.index()])?;
        next[l.index()] += 1;
        final_state.add(l, Item { object: objects[i], position: Some([x, l.shelf().floor()]) });
        actions.push(Action { object: objects[i], region: Region::Specific(l) });
    }
    Some(Witness { plan: SemanticPlan { actions }, final_state })
}

/// Whether every way of breaking the naive guess's ties fails: no order of putting the
/// scenario's objects at their guessed half-shelves scores R = 1 and fits. A search that runs
/// out of budget proves nothing, so it counts as the guess succeeding.
fn naive_fails(catalog: &Catalog, truth: &Preference, naive: &[LocationSet; 5], scenario: &Scenario) -> bool {
    let objects = &scenario.objects_to_put_away;
    let mut guesses = vec![[LocationSet::ALL; 5]];
    for c in Category::ALL.into_iter().filter(|&c| objects.iter().any(|&o| catalog.category(o) == c)) {
        guesses = guesses
            .into_iter()
            .flat_map(|g| {
                naive[c.index()].iter().map(move |l| {
                    let mut g = g;
                    g[c.index()] = LocationSet::single(l);
                    g
                })
            })
            .collect();
    }
    guesses.iter().all(|guess| {
        let options = objects.iter().map(|&o| guess[catalog.category(o).index()]).collect();
        let room = Room::new(catalog, &scenario.initial);
        let mut search = Search::new(catalog, truth, objects, options, Some(room));
        !search.run(&scenario.initial) && search.budget > 0
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::format;
    use crate::preference::{RuleKind, reward};
    use std::collections::HashSet;
    use std::sync::OnceLock;

    const PER_GROUP: usize = 20;
    const SEEDS: [u64; 2] = [7, 2024];

    fn dataset(seed: u64) -> &'static [Case] {
        static SETS: OnceLock<Vec<Vec<Case>>> = OnceLock::new();
        let sets = SETS.get_or_init(|| SEEDS.iter().map(|&s| generate(s, PER_GROUP)).collect());
        &sets[SEEDS.iter().position(|&s| s == seed).expect("a seed of SEEDS")]
    }

    fn all_cases() -> impl Iterator<Item = &'static Case> {
        SEEDS.iter().flat_map(|&s| dataset(s).iter())
    }

    fn truth(case: &Case) -> Preference {
        case.ground_truth().unwrap_or_else(|e| panic!("case {}: {e}", case.id))
    }

    /// Every object has a position on its shelf floor, inside its half-shelf and under the shelf
    /// above, and no two objects on a half-shelf overlap (touching is fine).
    fn layout_problems(state: &FridgeState) -> Vec<String> {
        let catalog = Catalog::builtin();
        let mut problems = Vec::new();
        for l in Location::ALL {
            let (lo, hi) = x_range(l);
            let mut boxes = Vec::new();
            for it in state.at(l) {
                let info = catalog.get(it.object);
                let Some([x, y]) = it.position else {
                    problems.push(format!("{} at {l} has no position", info.name));
                    continue;
                };
                if (y - l.shelf().floor()).abs() > EPS || y + info.height > l.shelf().ceiling() + EPS {
                    problems.push(format!("{} at {l} stands at y = {y}", info.name));
                }
                if x < lo - EPS || x + info.width > hi + EPS {
                    problems.push(format!("{} at {l} spans {x}..{}", info.name, x + info.width));
                }
                boxes.push((x, x + info.width, &info.name));
            }
            for (i, a) in boxes.iter().enumerate() {
                for b in &boxes[i + 1..] {
                    if a.0 < b.1 - EPS && b.0 < a.1 - EPS {
                        problems.push(format!("{} and {} overlap at {l}", a.2, b.2));
                    }
                }
            }
        }
        problems
    }

    #[test]
    fn cases_have_the_spec_shape_and_order() {
        let catalog = Catalog::builtin();
        for seed in SEEDS {
            let cases = dataset(seed);
            assert_eq!(cases.len(), 5 * PER_GROUP);
            for (i, case) in cases.iter().enumerate() {
                assert_eq!(case.id, i.to_string());
                assert_eq!(case.kind.unwrap(), Group::ALL[i / PER_GROUP]);
                assert_eq!(case.demonstrations.len(), 2);
                for d in &case.demonstrations {
                    assert_eq!((d.initial.total(), d.final_state.total(), d.objects_to_put_away.len()), (3, 7, 4));
                    let names: HashSet<ObjectId> = d.final_state.items().map(|(_, it)| it.object).collect();
                    assert_eq!(names.len(), 7, "case {}: an object twice in a demonstration", case.id);
                }
                let s = &case.scenarios[0];
                assert_eq!((case.scenarios.len(), s.initial.total(), s.objects_to_put_away.len()), (1, 4, 6));
                let mut names: HashSet<ObjectId> = s.initial.items().map(|(_, it)| it.object).collect();
                names.extend(&s.objects_to_put_away);
                assert_eq!(names.len(), 10, "case {}: an object twice in the scenario", case.id);
                let shown: HashSet<Category> = case
                    .demonstrations
                    .iter()
                    .flat_map(|d| d.final_state.items().map(|(_, it)| catalog.category(it.object)))
                    .collect();
                assert_eq!(shown.len(), 5, "case {}: a category never shows", case.id);
            }
        }
    }

    #[test]
    fn sub_variants_follow_the_spec_proportions() {
        for seed in SEEDS {
            let mut seen: Vec<(Group, Vec<RuleKind>)> = dataset(seed)
                .iter()
                .map(|case| {
                    let mut kinds: Vec<RuleKind> =
                        truth(case).rules().map(|(_, r)| r.kind()).filter(|&k| k != RuleKind::Specific).collect();
                    kinds.sort();
                    (case.kind.unwrap(), kinds)
                })
                .collect();
            seen.sort();
            let count = |g: Group, kinds: &[RuleKind]| seen.iter().filter(|(sg, k)| *sg == g && k == kinds).count();
            use RuleKind as K;
            assert_eq!(count(Group::SpecificLocation, &[]), 20);
            assert_eq!(count(Group::GeneralLocation, &[K::General]), 10);
            assert_eq!(count(Group::GeneralLocation, &[K::General, K::General]), 10);
            assert_eq!(count(Group::RelativePosition, &[K::Together]), 10);
            assert_eq!(count(Group::RelativePosition, &[K::Together, K::Together]), 5);
            assert_eq!(count(Group::RelativePosition, &[K::NextTo]), 5);
            assert_eq!(count(Group::SubcategoryException, &[K::Except]), 10);
            assert_eq!(count(Group::SubcategoryException, &[K::Except, K::Except]), 10);
            assert_eq!(count(Group::Conditional, &[K::IfSpace]), 10);
            assert_eq!(count(Group::Conditional, &[K::IfSpace, K::IfSpace]), 10);
        }
    }

    #[test]
    fn homes_are_distinct_and_special_rules_well_formed() {
        for case in all_cases() {
            let t = truth(case);
            let mut homes = Vec::new();
            for (c, rule) in t.rules() {
                assert!(rule.is_valid_for(c), "case {}: {rule:?}", case.id);
                match rule {
                    Rule::Specific(l) | Rule::Except { usual: l, .. } | Rule::IfSpace { first: l, .. } => homes.push(l),
                    Rule::NextTo(d) => assert!(matches!(t.rule(d), Some(Rule::Specific(_))), "case {}", case.id),
                    _ => {}
                }
                if let Rule::IfSpace { limit, otherwise, .. } = rule {
                    assert!((1..=3).contains(&limit));
                    let first_of_other = t
                        .rules()
                        .any(|(d, r)| d != c && matches!(r, Rule::IfSpace { first, .. } if first == otherwise));
                    assert!(!first_of_other, "case {}: overflow onto another conditional", case.id);
                }
            }
            let distinct: HashSet<Location> = homes.iter().copied().collect();
            assert_eq!(distinct.len(), homes.len(), "case {}: two categories share a home", case.id);
        }
    }

    #[test]
    fn demonstrations_replay_with_full_reward() {
        let catalog = Catalog::builtin();
        for case in all_cases() {
            let t = truth(case);
            for (i, d) in case.demonstrations.iter().enumerate() {
                let plan = d.as_plan(catalog).unwrap_or_else(|e| panic!("case {} demo {i}: {e}", case.id));
                assert_eq!(reward(catalog, &t, &d.initial, &plan), 1.0, "case {} demo {i}", case.id);
            }
        }
    }

    #[test]
    fn every_scenario_has_a_witness_that_scores_one_and_fits() {
        let catalog = Catalog::builtin();
        for case in all_cases() {
            let s = &case.scenarios[0];
            let w = witness(case, 0).unwrap_or_else(|| panic!("case {}: no witness", case.id));
            assert_eq!(w.plan.actions.len(), s.objects_to_put_away.len());
            assert_eq!(reward(catalog, &truth(case), &s.initial, &w.plan), 1.0, "case {}", case.id);
            assert_eq!(w.final_state.total(), s.initial.total() + s.objects_to_put_away.len());
            assert_eq!(layout_problems(&w.final_state), Vec::<String>::new(), "case {}", case.id);
            assert_eq!(witness_plan(case, 0), Some(w.plan));
        }
    }

    #[test]
    fn every_state_is_laid_out_without_overlaps() {
        for case in all_cases() {
            for state in case.states() {
                assert_eq!(layout_problems(state), Vec::<String>::new(), "case {}", case.id);
            }
        }
    }

    #[test]
    fn scenarios_defeat_the_naive_guess() {
        for case in all_cases().filter(|c| c.kind != Some(Group::SpecificLocation)) {
            assert!(is_discriminating(case, 0), "case {} ({})", case.id, case.gt_preference.as_deref().unwrap_or(""));
        }
        // Where every rule is a specific location the demonstrations show it exactly.
        for case in all_cases().filter(|c| c.kind == Some(Group::SpecificLocation)) {
            assert!(!is_discriminating(case, 0), "case {}", case.id);
        }
    }

    #[test]
    fn ground_truth_sentences_round_trip() {
        for case in all_cases() {
            let t = truth(case);
            assert!(t.is_complete(), "case {}", case.id);
            assert_eq!(Some(text::render(&t)), case.gt_preference);
        }
    }

    #[test]
    fn same_seed_same_cases_other_seed_differs() {
        assert_eq!(generate(SEEDS[0], PER_GROUP), dataset(SEEDS[0]));
        assert_ne!(dataset(SEEDS[0]), dataset(SEEDS[1]));
    }

    #[test]
    fn written_cases_read_back_equal() {
        for seed in SEEDS {
            let text = format::to_json(dataset(seed)).to_string();
            let back = format::parse("generated.json", &text).expect("the written dataset parses");
            assert_eq!(back, dataset(seed));
        }
    }

    #[test]
    fn other_group_sizes_scale_the_proportions() {
        assert!(generate(1, 0).is_empty());
        assert_eq!(variants(Group::RelativePosition, 1), vec![Variant::Together(1)]);
        assert_eq!(
            variants(Group::RelativePosition, 4),
            vec![Variant::Together(1), Variant::Together(1), Variant::Together(2), Variant::NextTo]
        );
        let cases = generate(3, 3);
        assert_eq!(cases.len(), 15);
        assert_eq!(cases.iter().map(|c| c.kind).collect::<Vec<_>>()[3..6], [Some(Group::GeneralLocation); 3]);
    }

    #[test]
    fn packing_is_exact_and_rejects_what_cannot_fit() {
        // 0.2 + 0.3 fill a 0.5 span exactly; a third object cannot join them.
        assert_eq!(pack(&[(0.0, 0.5)], &[0.2, 0.3]), Some(vec![0.0, 0.2]));
        assert_eq!(pack(&[(0.0, 0.5)], &[0.2, 0.3, 0.1]), None);
        // Two gaps of 0.2 hold two objects of 0.2 but not one of 0.3.
        assert!(pack(&[(0.5, 0.7), (0.8, 1.0)], &[0.2, 0.2]).is_some());
        assert_eq!(pack(&[(0.5, 0.7), (0.8, 1.0)], &[0.3]), None);
    }
}
