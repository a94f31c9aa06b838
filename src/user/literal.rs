//! A simulated person who reads each question's words literally, with a reading of their own
//! (not `question.rs`'s), and answers from how their rule behaves in sample fridges: which
//! half-shelves it allows for each of their objects, in an empty fridge, with one to three
//! objects on a half-shelf, and with their own or another category somewhere. If the engine's
//! idea of a true answer ever differs from what a person holding the rule would say, this user
//! exposes it (`tests/question_meaning.rs` compares the two for every rule and question).

use super::{Gone, User};
use crate::fridge::Subcategory;
use crate::fridge::{Category, FridgeState, Home, Item, Location, LocationSet, ObjectId};
use crate::learner::Answer;
use crate::preference::{Preference, Rule};

pub struct LiteralUser {
    truth: Preference,
    home: Home,
}

impl LiteralUser {
    pub fn new(truth: Preference, home: &Home) -> LiteralUser {
        LiteralUser { truth, home: home.clone() }
    }
}

impl LiteralUser {
    /// This person's answer to one question, or to each part of a joined one ("Are all of these
    /// so? (1) … (2) …").
    fn says(&self, question: &str) -> Option<bool> {
        if let Some((mode, parts)) = crate::joined::split(question) {
            let answers: Option<Vec<bool>> = parts.iter().map(|p| self.says(p)).collect();
            return answers.map(|a| crate::joined::combine(mode, a));
        }
        let meaning = Meaning::read(&self.home, question)?;
        let rule = self.truth.rule(meaning.category())?;
        Some(meaning.holds(&Behaviour::of(&self.home, meaning.category(), &rule)))
    }
}

impl User for LiteralUser {
    fn answer(&mut self, question: &str) -> Result<Option<Answer>, Gone> {
        Ok(self.says(question).map(|yes| if yes { Answer::Yes } else { Answer::No }))
    }
}

/// What a rule does: the half-shelves it allows for each object of its category in each sample
/// fridge.
pub struct Behaviour {
    category: Category,
    objects: Vec<(ObjectId, Option<Subcategory>)>,
    states: Vec<FridgeState>,
    /// `allowed[s][o]`: for sample state s and object o.
    allowed: Vec<Vec<LocationSet>>,
    home: Home,
}

impl Behaviour {
    pub fn of(home: &Home, category: Category, rule: &Rule) -> Behaviour {
        let objects: Vec<(ObjectId, Option<Subcategory>)> =
            home.ids().filter(|&o| home.category(o) == category).map(|o| (o, home.get(o).subcategory)).collect();
        let states = sample_states(home, category);
        let allowed =
            states.iter().map(|s| objects.iter().map(|&(o, _)| rule.allowed(home, category, o, s)).collect()).collect();
        Behaviour { category, objects, states, allowed, home: home.clone() }
    }

    /// Whether `test(state, subcategory, allowed)` holds for every object in every sample state.
    fn always(&self, test: impl Fn(&FridgeState, Option<Subcategory>, LocationSet) -> bool) -> bool {
        self.states
            .iter()
            .zip(&self.allowed)
            .all(|(s, row)| self.objects.iter().zip(row).all(|(o, a)| test(s, o.1, *a)))
    }

    fn in_empty_fridge(&self, test: impl Fn(LocationSet) -> bool) -> bool {
        self.allowed[0].iter().all(|a| test(*a))
    }
}

/// An empty fridge; each half-shelf holding one to three objects of each other category; each
/// half-shelf holding one to three of the category's own objects.
fn sample_states(home: &Home, own: Category) -> Vec<FridgeState> {
    let _ = own;
    let mut states = vec![FridgeState::new()];
    for c in home.categories() {
        let Some(object) = home.ids().find(|&o| home.category(o) == c) else { continue };
        for l in home.places() {
            for k in 1..=3 {
                let mut s = FridgeState::new();
                (0..k).for_each(|_| s.add(l, Item { object, position: None }));
                states.push(s);
            }
        }
    }
    states
}

/// A question as this person understands it.
#[derive(Clone, Copy)]
enum Meaning {
    /// Every object, whatever is in the fridge, goes somewhere within the region.
    AlwaysWithin(Category, LocationSet),
    /// Every spot of the general location is fine, whatever is in the fridge.
    AnySpot(Category, LocationSet),
    /// Objects with the attribute never share a place with the category's others.
    Apart(Subcategory),
    /// Objects with the attribute always go to this one place.
    AttributeAt(Subcategory, Location),
    /// The category's objects without the attribute always go to this one place.
    OthersAt(Subcategory, Location),
    /// Wherever the category's own objects already are, new ones join them there.
    JoinOwn(Category),
    /// Wherever the other category is, the objects go there.
    Follow(Category, Category),
    /// Normally this place, moving elsewhere only once it holds something (`only_full`); with a
    /// count, once it holds that many or more; with a destination, that is where they go.
    Overflow { category: Category, at: Location, count: Option<usize>, to: Option<LocationSet> },
}

impl Meaning {
    fn category(&self) -> Category {
        match *self {
            Meaning::AlwaysWithin(c, _)
            | Meaning::AnySpot(c, _)
            | Meaning::JoinOwn(c)
            | Meaning::Follow(c, _)
            | Meaning::Overflow { category: c, .. } => c,
            Meaning::Apart(a) | Meaning::AttributeAt(a, _) | Meaning::OthersAt(a, _) => a.category(),
        }
    }

    /// Reads the question's words; `None` for a question this person does not understand.
    fn read(home: &Home, question: &str) -> Option<Meaning> {
        let t =
            question.replace(['?', ','], " ").split_whitespace().map(str::to_lowercase).collect::<Vec<_>>().join(" ");
        let place = |s: &str| home.layout.find(s.trim());
        let region = |s: &str| home.layout.find_region(s.trim()).map(|r| home.members(r));
        let group = |s: &str| home.layout.find_group(s.trim()).map(|g| home.layout.group(g).members);
        let category = |s: &str| home.taxonomy().parse(s.trim());
        let attribute = |s: &str| home.taxonomy().parse_attribute(s.trim());
        if let Some(rest) = t.strip_prefix("do all of your ") {
            let (c, r) = rest.strip_suffix(" whatever else is in the fridge")?.split_once(" always go on the ")?;
            return Some(Meaning::AlwaysWithin(category(c)?, region(r)?));
        }
        if let Some(rest) = t.strip_prefix("is any spot on the ") {
            let (g, c) = rest.split_once(" fine for your ")?;
            return Some(Meaning::AnySpot(category(c)?, group(g)?));
        }
        if let Some(rest) = t.strip_prefix("do you keep ") {
            let (a, c) = rest.split_once(" in a different place from your other ")?;
            let a = attribute(a)?;
            return (category(c)? == a.category()).then_some(Meaning::Apart(a));
        }
        if let Some(rest) = t.strip_prefix("apart from ") {
            let (a, rest) = rest.split_once(" do your ")?;
            let (c, l) = rest.split_once(" always go on the ")?;
            let a = attribute(a)?;
            return (category(c)? == a.category()).then_some(Meaning::OthersAt(a, place(l)?));
        }
        if let Some(rest) = t.strip_prefix("do you put ") {
            let (c, rest) = rest.split_once(" next to the ")?;
            let c = category(c)?;
            if let Some(d) = rest.strip_suffix(" already in the fridge whichever shelf they are on") {
                return (category(d)? == c).then_some(Meaning::JoinOwn(c));
            }
            let d = category(rest.strip_suffix(" whichever shelf those are on")?)?;
            return (d != c).then_some(Meaning::Follow(c, d));
        }
        let rest = t.strip_prefix("do your ").or_else(|| t.strip_prefix("does your "))?;
        if let Some((c, rest)) = rest.split_once(" normally go on the ") {
            let c = category(c)?;
            if let Some(l) = rest.strip_suffix(" and move elsewhere only when it is full") {
                return Some(Meaning::Overflow { category: c, at: place(l)?, count: None, to: None });
            }
            let count = |n: &str| match n.strip_suffix(" or more objects")? {
                "one" => Some(1),
                "two" => Some(2),
                "three" => Some(3),
                w => w.parse().ok(),
            };
            if let Some((l, n)) = rest.split_once(" but somewhere else once it holds ") {
                return Some(Meaning::Overflow { category: c, at: place(l)?, count: Some(count(n)?), to: None });
            }
            // "somewhere on the G" or "on the O".
            let destination = |to: &str| match to.strip_prefix("somewhere on ") {
                Some(g) => group(g),
                None => Some(LocationSet::single(place(to.strip_prefix("on the ")?)?)),
            };
            if let Some((l, rest)) = rest.split_once(" but ") {
                let (to, n) = rest.split_once(" once it holds ")?;
                let (at, count, to) = (place(l)?, Some(count(n)?), Some(destination(to)?));
                return Some(Meaning::Overflow { category: c, at, count, to });
            }
            let (l, to) = rest.strip_suffix(" when it is full")?.split_once(" and ")?;
            return Some(Meaning::Overflow { category: c, at: place(l)?, count: None, to: Some(destination(to)?) });
        }
        let (a, l) = rest.split_once(" always go on the ")?;
        Some(Meaning::AttributeAt(attribute(a)?, place(l)?))
    }

    /// The answer of a person whose rule behaves as `b` does.
    fn holds(&self, b: &Behaviour) -> bool {
        let own = b.category;
        match *self {
            Meaning::AlwaysWithin(_, region) => b.always(|_, _, a| a.is_subset(region)),
            Meaning::AnySpot(_, spots) => b.always(|_, _, a| spots.is_subset(a)),
            Meaning::Apart(attr) => b.states.iter().zip(&b.allowed).all(|(_, row)| {
                let with = b.objects.iter().zip(row).filter(|(o, _)| o.1 == Some(attr));
                with.clone().all(|(_, a)| {
                    b.objects
                        .iter()
                        .zip(row)
                        .filter(|(o, _)| o.1 != Some(attr))
                        .all(|(_, x)| a.iter().all(|l| !x.contains(l)))
                })
            }),
            Meaning::AttributeAt(attr, l) => b.always(|_, sub, a| sub != Some(attr) || a == LocationSet::single(l)),
            Meaning::OthersAt(attr, l) => b.always(|_, sub, a| sub == Some(attr) || a == LocationSet::single(l)),
            Meaning::JoinOwn(_) => b.always(|s, _, a| {
                let there = s.locations_of(&b.home, own);
                there.is_empty() || a == there
            }),
            Meaning::Follow(_, d) => b.always(|s, _, a| {
                let there = s.locations_of(&b.home, d);
                there.is_empty() || a == there
            }),
            Meaning::Overflow { at, count, to, .. } => {
                let normally = b.in_empty_fridge(|a| a == LocationSet::single(at));
                let moves = b.states.iter().zip(&b.allowed).any(|(_, row)| row.iter().all(|a| !a.contains(at)));
                // Moving only when the place holds something, to where the question says.
                let only_when_full = b.always(|s, _, a| a.contains(at) || s.count(at) > 0);
                let destination = to.is_none_or(|to| b.always(|_, _, a| a.contains(at) || a.is_subset(to)));
                let from_count = count.is_none_or(|n| b.always(|s, _, a| s.count(at) < n || !a.contains(at)));
                normally && moves && only_when_full && destination && from_count
            }
        }
    }
}
