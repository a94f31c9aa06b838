//! Synthetic cases that keep spec §4's invariants: a ground-truth preference of a variant's
//! shape, two demonstrations whose fridges the preference filled before some half-shelves were
//! emptied, and a scenario that has a witness plan (and, where the group wants it, defeats the
//! naive guess). Three profiles share this one code path: `benchmark` draws spec §5's groups and
//! proportions, `households` (households.rs) five groups that break that design, `robustness`
//! (robustness.rs) five of what real people do (slips, one demonstration, many habits).
//! Owns the drawing, the layout of positions on half-shelves and the searches that check a case
//! (a witness plan, the naive guess). It decides no rule semantics — what a placement may do is
//! `Rule::allowed`'s call — and reads nothing from disk.

use crate::dataset::{Case, Demonstration, Group, Scenario};
use crate::fridge::{Category, FridgeState, GeneralLocation, Home, Location, LocationSet, ObjectId, ObjectInfo};
use crate::plan::SemanticPlan;
use crate::preference::{Preference, Rule, RuleKind, text};
use crate::rng::Rng;

mod households;
mod layout;
pub mod planner;
mod robustness;
mod search;
mod slips;
#[cfg(test)]
mod tests;

use households::HouseholdGroup;
use layout::{Steer, free_spans, place};
use robustness::RobustnessGroup;
use search::{Search, find_witness, naive_fails, naive_guess};

const DEMONSTRATIONS: usize = 2;
const SCENARIO_INITIAL: usize = 4;
const SCENARIO_PUT_AWAY: usize = 6;
/// Draws of a pair of demonstrations, then of a scenario for them, before the case starts over
/// with a fresh preference.
const DEMO_TRIES: usize = 100;
const SCENARIO_TRIES: usize = 60;
/// Fresh preferences tried for one case before the generator gives up on the catalog. The
/// builtin catalog never needed more than 10 (both profiles, seeds 1, 2, 3 and 7); objects too
/// large for the half-shelves would otherwise keep it drawing for ever.
const CASE_TRIES: usize = 1000;

/// The generator could not draw a case from this catalog.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "case {case} ({group}): no case could be drawn in {CASE_TRIES} attempts; are the catalog's objects too large for the half-shelves?"
)]
pub struct DrawError {
    pub case: String,
    pub group: String,
}

/// Which groups a dataset is drawn from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Profile {
    /// Spec §5's five groups in its proportions, each case with its `type`.
    Benchmark,
    /// Five groups that break §5's design as real households do (households.rs), each case with
    /// a `group` label and no `type`.
    Households,
    /// Five groups of what real people do: slips in a demonstration, one demonstration, four
    /// or five categories that follow habits (robustness.rs); `group` labels, no `type`.
    Robustness,
}

impl Profile {
    pub const ALL: [Profile; 3] = [Profile::Benchmark, Profile::Households, Profile::Robustness];

    pub fn name(self) -> &'static str {
        match self {
            Profile::Benchmark => "benchmark",
            Profile::Households => "households",
            Profile::Robustness => "robustness",
        }
    }

    pub fn parse(text: &str) -> Option<Profile> {
        Profile::ALL.into_iter().find(|p| p.name() == text.trim())
    }

    fn designs(self) -> [Design; GROUPS] {
        match self {
            Profile::Benchmark => Group::ALL.map(Design::Benchmark),
            Profile::Households => HouseholdGroup::ALL.map(Design::Households),
            Profile::Robustness => RobustnessGroup::ALL.map(Design::Robustness),
        }
    }

    /// The generator all of a dataset's draws come from. The households' is salted so that its
    /// case i does not start from the benchmark's case i (same categories on the same homes).
    fn root(self, seed: u64) -> Rng {
        match self {
            Profile::Benchmark => Rng::new(seed),
            Profile::Households => Rng::new(seed).fork(0x686f_7573_6568_6f6c),
            Profile::Robustness => Rng::new(seed).fork(0x726f_6275_7374),
        }
    }
}

/// How many groups (designs) every profile draws its cases in.
pub const GROUPS: usize = 5;

/// `GROUPS * per_group` cases with ids `"0"`, `"1"`, … in group order, their objects drawn from
/// `catalog`, the same for the same profile, seed and catalog.
pub fn generate(profile: Profile, seed: u64, per_group: usize, home: &Home) -> Result<Vec<Case>, DrawError> {
    let root = profile.root(seed);
    let designs = profile.designs();
    let mut cases = Vec::with_capacity(designs.len() * per_group);
    for (g, design) in designs.into_iter().enumerate() {
        for variant in design.variants(&mut root.fork(u64::MAX - g as u64), per_group) {
            let id = cases.len();
            let mut drawn = draw_case(&mut root.fork(id as u64), home, id.to_string(), design, &variant);
            // A variant this fridge cannot host (too few places of the right height for it)
            // gives way to other variants of its group, drawn from the case's own stream
            // (with the paper's fridge every variant is drawn at once, so nothing changes).
            let mut again = root.fork(id as u64).fork(u64::MAX);
            for _ in 0..VARIANT_TRIES {
                if drawn.is_ok() {
                    break;
                }
                let other = design.variants(&mut again, 1).swap_remove(0);
                drawn = draw_case(&mut again, home, id.to_string(), design, &other);
            }
            cases.push(drawn?);
        }
    }
    Ok(cases)
}

/// Other variants tried for a case whose own variant cannot be drawn in this fridge.
const VARIANT_TRIES: usize = 5;

/// A plan for one scenario that scores R = 1 under the case's ground truth, with the fridge it
/// leaves behind (positions included, every object inside its half-shelf, none overlapping).
#[derive(Clone, Debug, PartialEq)]
pub struct Witness {
    pub plan: SemanticPlan,
    pub final_state: FridgeState,
}

/// Searches for a witness for `case.scenarios[scenario]`. `None` when the ground truth does not
/// parse, the scenario does not exist, or no plan both satisfies the truth and fits.
pub fn witness(home: &Home, case: &Case, scenario: usize) -> Option<Witness> {
    let truth = case.ground_truth(home).ok()?;
    find_witness(home, &truth, case.scenarios.get(scenario)?)
}

/// The plan of [`witness`].
pub fn witness_plan(home: &Home, case: &Case, scenario: usize) -> Option<SemanticPlan> {
    witness(home, case, scenario).map(|w| w.plan)
}

/// Whether the naive guess — every category at the half-shelf where the demonstrations most
/// often show it, ties broken any way — cannot put the scenario's objects away with R = 1 in a
/// way that fits, whatever the order.
pub fn is_discriminating(home: &Home, case: &Case, scenario: usize) -> bool {
    match (case.ground_truth(home), case.scenarios.get(scenario)) {
        (Ok(truth), Some(s)) => naive_fails(home, &truth, &naive_guess(home, &case.demonstrations), s),
        _ => false,
    }
}

/// How one group of cases is drawn: a benchmark group (spec §5) or a households group.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Design {
    Benchmark(Group),
    Households(HouseholdGroup),
    Robustness(RobustnessGroup),
}

impl Design {
    /// The variants of the group's `n` cases, in id order, drawn with the group's own generator.
    fn variants(self, rng: &mut Rng, n: usize) -> Vec<Variant> {
        match self {
            Design::Benchmark(group) => {
                let mut order = variants(group, n);
                // Shuffled so that a case's id says nothing about its sub-variant.
                rng.shuffle(&mut order);
                order
            }
            Design::Households(group) => group.variants(rng, n),
            Design::Robustness(group) => group.variants(rng, n),
        }
    }

    fn demos(self) -> DemoShape {
        match self {
            Design::Benchmark(_) => SPEC_DEMOS,
            Design::Households(group) => group.demos(),
            Design::Robustness(group) => group.demos(),
        }
    }

    /// Whether a scenario must defeat the naive guess when the preference has a special rule
    /// (without one the demonstrations show every rule exactly, and nothing can defeat it).
    fn discriminating(self) -> bool {
        match self {
            Design::Benchmark(_) | Design::Robustness(_) => true,
            Design::Households(group) => group.discriminating(),
        }
    }
}

/// The shape of a case's preference: the rule kind of each special category (the shuffled
/// categories take them in order; none: every rule is a specific location), and whether two
/// plain categories share one half-shelf.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Variant {
    specials: Vec<RuleKind>,
    shared_home: bool,
}

impl Variant {
    fn of(specials: &[RuleKind]) -> Variant {
        Variant { specials: specials.to_vec(), shared_home: false }
    }
}

/// The spec's sub-variants and proportions per group (of 20: 10/10, or 10/5/5 for relative
/// position), as the special categories' kinds.
fn variant_weights(group: Group) -> &'static [(&'static [RuleKind], usize)] {
    use RuleKind as K;
    match group {
        Group::SpecificLocation => &[(&[], 1)],
        Group::GeneralLocation => &[(&[K::General], 1), (&[K::General; 2], 1)],
        Group::RelativePosition => &[(&[K::Together], 2), (&[K::Together; 2], 1), (&[K::NextTo], 1)],
        Group::SubcategoryException => &[(&[K::Except], 1), (&[K::Except; 2], 1)],
        Group::Conditional => &[(&[K::IfSpace], 1), (&[K::IfSpace; 2], 1)],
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
            let (kinds, _) = weights
                .iter()
                .find(|&&(_, w)| {
                    covered += w;
                    i * total < covered * n
                })
                .unwrap_or(&weights[0]);
            Variant::of(kinds)
        })
        .collect()
}

/// One of the benchmark's sub-variants at random: a group uniformly, then a sub-variant in the
/// group's proportions (`variants` of the weights' total lists each as often as its weight).
fn random_benchmark_variant(rng: &mut Rng) -> Variant {
    let group = *rng.pick(&Group::ALL);
    let total = variant_weights(group).iter().map(|w| w.1).sum();
    variants(group, total).swap_remove(rng.below(total))
}

/// A case's demonstrations: how many; the size of each (objects in its final state and how
/// many of them are put away, each drawn from its range, inclusive, per demonstration); whether
/// together they must show every category; and how many of their placements are slips
/// (slips.rs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct DemoShape {
    count: usize,
    objects: (usize, usize),
    put_away: (usize, usize),
    every_category: bool,
    slips: usize,
}

/// Spec §5: two demonstrations of seven objects, four of them put away; together the two show
/// every category; no slips.
const SPEC_DEMOS: DemoShape =
    DemoShape { count: DEMONSTRATIONS, objects: (7, 7), put_away: (4, 4), every_category: true, slips: 0 };

/// A count in `lo..=hi`. A fixed count draws nothing, so that the benchmark's fixed sizes leave
/// its draws, and so its cases, as they were before sizes could vary.
fn draw_count(rng: &mut Rng, (lo, hi): (usize, usize)) -> usize {
    if lo == hi { lo } else { lo + rng.below(hi - lo + 1) }
}

/// Rejection sampling: each attempt draws a fresh preference, demonstrations and scenarios. With
/// the builtin catalog a fair share of attempts succeed (the tests generate hundreds of cases);
/// a catalog that leaves no room gives up after [`CASE_TRIES`].
fn draw_case(rng: &mut Rng, home: &Home, id: String, design: Design, variant: &Variant) -> Result<Case, DrawError> {
    let discriminating = design.discriminating() && !variant.specials.is_empty();
    for _ in 0..CASE_TRIES {
        let Some(truth) = draw_preference(rng, home, variant) else { continue };
        let Some(demonstrations) = draw_demonstrations(rng, home, &truth, design.demos()) else { continue };
        let naive = naive_guess(home, &demonstrations);
        let scenario = (0..SCENARIO_TRIES).find_map(|_| draw_scenario(rng, home, &truth, &naive, discriminating));
        if let Some(scenario) = scenario {
            let (kind, label) = match design {
                Design::Benchmark(group) => (Some(group), None),
                Design::Households(group) => (None, Some(group.name().to_string())),
                Design::Robustness(group) => (None, Some(group.name().to_string())),
            };
            return Ok(Case {
                id,
                kind,
                label,
                gt_preference: Some(text::render(home, &truth)),
                demonstrations,
                scenarios: vec![scenario],
            });
        }
    }
    let group = match design {
        Design::Benchmark(group) => group.name(),
        Design::Households(group) => group.name(),
        Design::Robustness(group) => group.name(),
    };
    Err(DrawError { case: id, group: group.to_string() })
}

/// A complete preference of the variant's shape. Every category first gets its own half-shelf
/// (its "home"); the special categories then replace that rule, an exception keeping the home as
/// its usual place and a conditional as its first place. So the categories not named by a
/// special rule sit on distinct half-shelves, and no two homes collide, unless the variant has
/// the last two categories (plain ones: at most three are special) share one.
fn draw_preference(rng: &mut Rng, home: &Home, variant: &Variant) -> Option<Preference> {
    let mut cats: Vec<Category> = home.categories().collect();
    rng.shuffle(&mut cats);
    let k = variant.specials.len();
    if k > cats.len() {
        return None;
    }
    // An exception needs a category with attributes: one without swaps with a plain category
    // that has some (with the paper's catalog every category has one, so nothing moves).
    let has_attributes = |c: Category| !home.taxonomy().subcategories(c).is_empty();
    for i in 0..k {
        if variant.specials[i] == RuleKind::Except && !has_attributes(cats[i]) {
            let j = (k..cats.len()).find(|&j| has_attributes(cats[j]))?;
            cats.swap(i, j);
        }
    }
    let mut homes: Vec<Location> = home.places().collect();
    rng.shuffle(&mut homes);
    let mut pref = Preference::new();
    for (&c, &own) in cats.iter().zip(&homes) {
        pref.set(c, Rule::Specific(own));
    }
    let n = cats.len().min(homes.len());
    if cats.len() > homes.len() {
        // More categories than places: the rest share places, in turn.
        for (i, &c) in cats.iter().enumerate().skip(n) {
            pref.set(c, Rule::Specific(homes[i % n]));
        }
    }
    if variant.shared_home {
        pref.set(cats[cats.len() - 1], Rule::Specific(homes[n - 2]));
    }
    let mut places: Vec<GeneralLocation> = home.layout.groups().collect();
    if variant.specials.contains(&RuleKind::General) {
        rng.shuffle(&mut places);
    }
    // General rules in one case take different general locations.
    let mut places = places.into_iter();
    // Overflow never lands on a conditional's first place, so that one conditional does not
    // trip the other.
    let firsts: Vec<Location> = variant
        .specials
        .iter()
        .zip(homes.iter().copied())
        .filter(|(kind, _)| **kind == RuleKind::IfSpace)
        .map(|(_, l)| l)
        .collect();
    let spill: Vec<Location> = home.places().filter(|l| !firsts.contains(l)).collect();
    for (i, (&kind, (&c, &own))) in variant.specials.iter().zip(cats.iter().zip(&homes)).enumerate() {
        let rule = match kind {
            RuleKind::Specific => Rule::Specific(own),
            RuleKind::General => Rule::General(places.next()?),
            RuleKind::Together => Rule::Together,
            // A plain category, whose rule is specific; several next-to rules take turns. When
            // every category is special, one whose own rule is not next-to.
            RuleKind::NextTo if cats.len() > k => Rule::NextTo(cats[k + i % (cats.len() - k)]),
            RuleKind::NextTo => {
                let others: Vec<Category> =
                    (0..k).filter(|&j| j != i && variant.specials[j] != RuleKind::NextTo).map(|j| cats[j]).collect();
                if others.is_empty() {
                    return None;
                }
                Rule::NextTo(*rng.pick(&others))
            }
            RuleKind::Except => {
                let attribute = *rng.pick(&home.taxonomy().subcategories(c));
                let others: Vec<Location> = home.places().filter(|&l| l != own).collect();
                Rule::Except { usual: own, attribute, other: *rng.pick(&others) }
            }
            RuleKind::IfSpace => {
                let limit = 1 + rng.below(3) as u8;
                Rule::IfSpace { limit, first: own, otherwise: *rng.pick(&spill) }
            }
        };
        pref.set(c, rule);
    }
    Some(pref)
}

/// The categories whose rule is not a plain specific location.
fn special_rules(truth: &Preference) -> Vec<(Category, Rule)> {
    truth.rules().filter(|(_, r)| !matches!(r, Rule::Specific(_))).collect()
}

fn draw_demonstrations(rng: &mut Rng, home: &Home, truth: &Preference, shape: DemoShape) -> Option<Vec<Demonstration>> {
    (0..DEMO_TRIES).find_map(|_| {
        let demos =
            (0..shape.count).map(|i| draw_demonstration(rng, home, truth, shape, i)).collect::<Option<Vec<_>>>()?;
        if !shows_enough(home, truth, &demos, shape.every_category) {
            return None;
        }
        slips::slip(rng, home, truth, &demos, shape.slips)
    })
}

/// One demonstration (spec §4): the preference fills a fridge with the shape's objects (seven
/// in the spec) one by one, then whole half-shelves holding the objects to put away (four) are
/// emptied, and the person puts those back, in an order in which each placement satisfies the
/// preference.
fn draw_demonstration(
    rng: &mut Rng,
    home: &Home,
    truth: &Preference,
    shape: DemoShape,
    index: usize,
) -> Option<Demonstration> {
    // The shape's sizes are for the paper's five categories: a larger taxonomy gets as many
    // objects per category (the spec's seven for five; with five categories nothing changes).
    let drawn = draw_count(rng, shape.objects);
    let size = (drawn * home.taxonomy().len()).div_ceil(5).max(drawn);
    let put_away_count = draw_count(rng, shape.put_away);
    let mut picker = Picker::fitting(home, truth);
    // One object of each special category per demonstration, so that its rule shows; an
    // exception's attribute shows in the first demonstration and the rest of its category in
    // the second (a lone demonstration shows both).
    for (c, rule) in special_rules(truth) {
        match rule {
            Rule::Except { attribute, .. } if shape.count == 1 => {
                picker.pick(rng, home, |o| o.category == c && o.subcategory == Some(attribute))?;
                picker.pick(rng, home, |o| o.category == c && o.subcategory != Some(attribute))?
            }
            Rule::Except { attribute, .. } => {
                picker.pick(rng, home, |o| o.category == c && (o.subcategory == Some(attribute)) == (index == 0))?
            }
            _ => picker.pick(rng, home, |o| o.category == c)?,
        };
    }
    while picker.taken.len() < size {
        picker.pick(rng, home, |_| true)?;
    }
    let mut objects = picker.taken;
    rng.shuffle(&mut objects);
    let mut full = FridgeState::new();
    for &object in &objects {
        place(rng, home, truth, &mut full, object, Steer::Free)?;
    }

    let emptied = pick_emptied(rng, home, &full, put_away_count)?;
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
    let mut search = Search::new(home, truth, &ids, spots, None);
    search.run(&initial).then(|| Demonstration {
        objects_to_put_away: search.steps.iter().map(|&(i, _)| ids[i]).collect(),
        initial,
        final_state: full,
    })
}

/// A random set of occupied half-shelves holding exactly `count` objects, to put away.
fn pick_emptied(rng: &mut Rng, home: &Home, state: &FridgeState, count: usize) -> Option<LocationSet> {
    let occupied: Vec<Location> = home.places().filter(|&l| state.count(l) > 0).collect();
    if occupied.len() > 16 {
        return None;
    }
    let choices: Vec<LocationSet> = (1u32..1 << occupied.len())
        .map(|mask| occupied.iter().enumerate().filter(|(i, _)| mask >> i & 1 == 1).map(|(_, &l)| l).collect())
        .filter(|set: &LocationSet| set.iter().map(|l| state.count(l)).sum::<usize>() == count)
        .collect();
    (!choices.is_empty()).then(|| *rng.pick(&choices))
}

/// Whether the demonstrations give a learner something to go on: every category shows (so the
/// naive guess is defined for each) when `every_category` asks it, each special category at
/// least twice, and an exception both with and without its attribute.
fn shows_enough(home: &Home, truth: &Preference, demos: &[Demonstration], every_category: bool) -> bool {
    let shown: Vec<&ObjectInfo> =
        demos.iter().flat_map(|d| d.final_state.items().map(|(_, it)| home.get(it.object))).collect();
    let count = |keep: &dyn Fn(&ObjectInfo) -> bool| shown.iter().filter(|o| keep(o)).count();
    (!every_category || home.categories().all(|c| count(&|o| o.category == c) > 0))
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

/// What a scenario holds before it is laid out: the objects already in the fridge, in the
/// order they are placed (steered ones first), and the objects to put away.
struct Recipe {
    initial: Vec<(ObjectId, Steer)>,
    put_away: Vec<ObjectId>,
}

/// A scenario: a fridge holding four objects, laid out by the preference (steered where the
/// recipe says), and six objects to put away; accepted once it has a witness and, when it must
/// be `discriminating`, defeats the naive guess.
fn draw_scenario(
    rng: &mut Rng,
    home: &Home,
    truth: &Preference,
    naive: &[LocationSet],
    discriminating: bool,
) -> Option<Scenario> {
    let recipe = recipe(rng, home, truth, naive, discriminating)?;
    let mut initial = FridgeState::new();
    for (object, steer) in recipe.initial {
        place(rng, home, truth, &mut initial, object, steer)?;
    }
    let scenario = Scenario { objects_to_put_away: recipe.put_away, initial };
    find_witness(home, truth, &scenario)?;
    if discriminating && !naive_fails(home, truth, naive, &scenario) {
        return None;
    }
    Some(scenario)
}

/// Chooses the scenario's objects: when it must be `discriminating`, so that one special
/// category is likely to defeat the naive guess (the final word is `naive_fails`); the rest, or
/// all, are random objects.
fn recipe(
    rng: &mut Rng,
    home: &Home,
    truth: &Preference,
    naive: &[LocationSet],
    discriminating: bool,
) -> Option<Recipe> {
    let mut picker = Picker::fitting(home, truth);
    let mut initial = Vec::new();
    let mut put_away = Vec::new();
    // A category that must not appear beyond what the recipe places (a next-to rule's neighbour).
    let mut banned = None;
    let specials = if discriminating { special_rules(truth) } else { Vec::new() };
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
                    initial.push((picker.pick(rng, home, of_c)?, Steer::Prefer(crowded)));
                }
                for _ in 0..2 {
                    put_away.push(picker.pick(rng, home, of_c)?);
                }
            }
            Rule::Together => {
                // The category already stands away from where the demonstrations showed it, so
                // its new objects must join it there.
                let spot = pick_location(rng, minus(home.all_places(), guess))?;
                for _ in 0..1 + rng.below(2) {
                    initial.push((picker.pick(rng, home, of_c)?, Steer::Prefer(spot)));
                }
                for _ in 0..1 + rng.below(2) {
                    put_away.push(picker.pick(rng, home, of_c)?);
                }
            }
            Rule::NextTo(d) => {
                // Someone left the neighbour category off its own half-shelf: the category must
                // follow it there, not go where the demonstrations showed it (next to the
                // neighbour at home). No other object of the neighbour may show up, or home
                // would be next to it again.
                let Some(Rule::Specific(its_own)) = truth.rule(d) else { return None };
                let spot = pick_location(rng, minus(minus(home.all_places(), guess), LocationSet::single(its_own)))?;
                for _ in 0..1 + rng.below(2) {
                    initial.push((picker.pick(rng, home, |o| o.category == d)?, Steer::Force(spot)));
                }
                if rng.chance(0.5) {
                    initial.push((picker.pick(rng, home, of_c)?, Steer::Free));
                }
                for _ in 0..1 + rng.below(2) {
                    put_away.push(picker.pick(rng, home, of_c)?);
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
                    put_away.push(picker.pick(rng, home, misplaced)?);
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
                    initial.push((picker.pick(rng, home, of_c)?, Steer::Free));
                }
                for _ in 0..after {
                    put_away.push(picker.pick(rng, home, of_c)?);
                }
            }
        }
    }
    if initial.len() > SCENARIO_INITIAL || put_away.len() > SCENARIO_PUT_AWAY {
        return None;
    }
    let other = |o: &ObjectInfo| Some(o.category) != banned;
    while initial.len() < SCENARIO_INITIAL {
        initial.push((picker.pick(rng, home, other)?, Steer::Free));
    }
    while put_away.len() < SCENARIO_PUT_AWAY {
        put_away.push(picker.pick(rng, home, other)?);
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

/// Draws distinct objects from the catalog; made [`Picker::fitting`] a preference, only objects
/// that fit under some place its rule could send them to.
#[derive(Default)]
pub(super) struct Picker {
    taken: Vec<ObjectId>,
    unfit: Vec<ObjectId>,
}

impl Picker {
    /// A picker that leaves out the objects too tall for every place `truth` could send them
    /// to (with the paper's catalog every object fits every shelf, so none is left out).
    pub(super) fn fitting(home: &Home, truth: &Preference) -> Picker {
        let unfit = home
            .ids()
            .filter(|&o| {
                let info = home.get(o);
                truth.rule(info.category).is_some_and(|rule| {
                    let reach = rule.reachable(home, Some(info.subcategory));
                    !reach.iter().any(|l| info.height <= home.layout.place(l).height + 1e-9)
                })
            })
            .collect();
        Picker { taken: Vec::new(), unfit }
    }

    pub(super) fn pick(&mut self, rng: &mut Rng, home: &Home, keep: impl Fn(&ObjectInfo) -> bool) -> Option<ObjectId> {
        self.pick_where(rng, home, |id| keep(home.get(id)))
    }

    pub(super) fn pick_where(
        &mut self,
        rng: &mut Rng,
        home: &Home,
        keep: impl Fn(ObjectId) -> bool,
    ) -> Option<ObjectId> {
        let options: Vec<ObjectId> =
            home.ids().filter(|id| !self.taken.contains(id) && !self.unfit.contains(id) && keep(*id)).collect();
        if options.is_empty() {
            return None;
        }
        let id = *rng.pick(&options);
        self.taken.push(id);
        Some(id)
    }
}
