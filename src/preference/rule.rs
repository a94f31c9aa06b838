//! The preference language's meaning: one rule per category, and which places a rule allows
//! for an object given the fridge as it is at that moment (spec §3). Places, general locations,
//! categories and attributes are the home's (`crate::fridge::Home`).

use crate::fridge::taxonomy::MAX_CATEGORIES;
use crate::fridge::{Category, FridgeState, GeneralLocation, Home, Location, LocationSet, ObjectId, Subcategory};

/// How one category's objects should be placed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Rule {
    /// Always at this half-shelf.
    Specific(Location),
    /// Anywhere within this general location.
    General(GeneralLocation),
    /// Next to objects of the same category already in the fridge, wherever they are.
    Together,
    /// Next to objects of another category already in the fridge, wherever they are.
    NextTo(Category),
    /// At `usual`, except objects with `attribute`, which go to `other`.
    Except { usual: Location, attribute: Subcategory, other: Location },
    /// At `first` while it holds fewer than `limit` objects (of any category), else at `otherwise`.
    IfSpace { limit: u8, first: Location, otherwise: Location },
}

/// The kinds of rule, used for priors and for grouping in reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum RuleKind {
    Specific,
    General,
    Together,
    NextTo,
    Except,
    IfSpace,
}

impl RuleKind {
    pub const ALL: [RuleKind; 6] = [
        RuleKind::Specific,
        RuleKind::General,
        RuleKind::Together,
        RuleKind::NextTo,
        RuleKind::Except,
        RuleKind::IfSpace,
    ];
}

impl Rule {
    pub fn kind(&self) -> RuleKind {
        match self {
            Rule::Specific(_) => RuleKind::Specific,
            Rule::General(_) => RuleKind::General,
            Rule::Together => RuleKind::Together,
            Rule::NextTo(_) => RuleKind::NextTo,
            Rule::Except { .. } => RuleKind::Except,
            Rule::IfSpace { .. } => RuleKind::IfSpace,
        }
    }

    /// The half-shelves where placing `object` (of this rule's category `own`) satisfies the rule,
    /// judged against `state` as it is just before the placement.
    pub fn allowed(&self, home: &Home, own: Category, object: ObjectId, state: &FridgeState) -> LocationSet {
        let near = |c: Category| {
            let there = state.locations_of(home, c);
            if there.is_empty() { home.all_places() } else { there }
        };
        match *self {
            Rule::Specific(l) => LocationSet::single(l),
            Rule::General(g) => home.layout.group(g).members,
            Rule::Together => near(own),
            Rule::NextTo(d) => near(d),
            Rule::Except { usual, attribute, other } => {
                if home.get(object).subcategory == Some(attribute) {
                    LocationSet::single(other)
                } else {
                    LocationSet::single(usual)
                }
            }
            Rule::IfSpace { limit, first, otherwise } => {
                if state.count(first) < limit as usize {
                    LocationSet::single(first)
                } else {
                    LocationSet::single(otherwise)
                }
            }
        }
    }

    /// The one form of the rules that behave alike with this catalog's objects: an exception
    /// for an attribute no object of the category has is its usual place, one for an attribute
    /// every object has is its other place, and when two attributes split the category between
    /// them ("condiments on X but savory on Y" is "condiments on Y but sweet on X") the
    /// exception names the first of them.
    pub fn canonical(self, home: &Home, own: Category) -> Rule {
        let Rule::Except { usual, attribute, other } = self else { return self };
        let split = home.catalog.split(own, attribute);
        match split.complement {
            _ if !split.with => Rule::Specific(usual),
            _ if !split.without => Rule::Specific(other),
            // Attributes are declared in order: the first of the two comes first.
            Some(b) if b.index < attribute.index => Rule::Except { usual: other, attribute: b, other: usual },
            _ => self,
        }
    }

    /// The places the rule names as where its objects go: a specific place, an exception's
    /// two, a conditional's first. General, together and next-to rules name none. A question
    /// about one place ([`crate::question::Query::anchor`]) can only be true under rules that
    /// name it, which lets a batch of questions skip every other rule.
    pub fn anchors(&self) -> [Option<Location>; 2] {
        match *self {
            Rule::Specific(l) => [Some(l), None],
            Rule::Except { usual, other, .. } => [Some(usual), Some(other).filter(|&o| o != usual)],
            Rule::IfSpace { first, .. } => [Some(first), None],
            Rule::General(_) | Rule::Together | Rule::NextTo(_) => [None, None],
        }
    }

    /// Where the rule could ever send an object of its category, whatever the fridge holds.
    /// `subcategory` narrows it to one object's attribute (`Some(None)`: an object without one);
    /// `None` means any object of the category.
    pub fn reachable(&self, home: &Home, subcategory: Option<Option<Subcategory>>) -> LocationSet {
        match *self {
            Rule::Specific(l) => LocationSet::single(l),
            Rule::General(g) => home.layout.group(g).members,
            Rule::Except { usual, attribute, other } => match subcategory {
                None => [usual, other].into_iter().collect(),
                Some(s) => LocationSet::single(if s == Some(attribute) { other } else { usual }),
            },
            Rule::IfSpace { first, otherwise, .. } => [first, otherwise].into_iter().collect(),
            Rule::Together | Rule::NextTo(_) => home.all_places(),
        }
    }

    /// Whether the rule is well formed for its category (an exception names an attribute of
    /// that category and two different places; a conditional names two places and a limit ≥ 1;
    /// a next-to rule names another category).
    pub fn is_valid_for(&self, own: Category) -> bool {
        match *self {
            Rule::Except { usual, attribute, other } => usual != other && attribute.category() == own,
            Rule::IfSpace { limit, first, otherwise } => limit >= 1 && first != otherwise,
            Rule::NextTo(d) => d != own,
            _ => true,
        }
    }
}

/// A preference: a rule for each category it covers. A complete preference covers every
/// category of its home; a partial one (a hypothesis about a single category, say) covers fewer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Preference {
    rules: [Option<Rule>; MAX_CATEGORIES],
}

impl Default for Preference {
    fn default() -> Preference {
        Preference { rules: [None; MAX_CATEGORIES] }
    }
}

impl Preference {
    pub fn new() -> Preference {
        Preference::default()
    }

    pub fn single(c: Category, rule: Rule) -> Preference {
        let mut p = Preference::new();
        p.set(c, rule);
        p
    }

    pub fn set(&mut self, c: Category, rule: Rule) {
        self.rules[c.index()] = Some(rule);
    }

    pub fn with(mut self, c: Category, rule: Rule) -> Preference {
        self.set(c, rule);
        self
    }

    pub fn rule(&self, c: Category) -> Option<Rule> {
        self.rules[c.index()]
    }

    /// Whether every category of `home` has a rule.
    pub fn is_complete(&self, home: &Home) -> bool {
        home.categories().all(|c| self.rule(c).is_some())
    }

    /// The covered categories with their rules, in canonical category order.
    pub fn rules(&self) -> impl Iterator<Item = (Category, Rule)> + '_ {
        self.rules.iter().enumerate().filter_map(|(i, r)| r.map(|r| (Category(i as u8), r)))
    }

    /// Combines two preferences; rules of `other` win where both speak.
    pub fn merged(mut self, other: &Preference) -> Preference {
        for (c, r) in other.rules() {
            self.set(c, r);
        }
        self
    }
}

/// The attribute that every object of `own` without `attribute` has, when there is one: the two
/// then split the category between them (with the builtin catalog, sweet and savory condiments).
pub fn complement(home: &Home, own: Category, attribute: Subcategory) -> Option<Subcategory> {
    home.catalog.split(own, attribute).complement
}
