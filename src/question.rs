//! Yes/no questions about categories and attributes, in words a person can answer without
//! having seen the robot's candidates: the structured form, its text, a parser for that text,
//! and what the truthful answer is under a rule. The learner's answer model and the simulated
//! user both read meaning from here; only the text passes between them.

use crate::fridge::layout::normalize;
use crate::fridge::{Category, GeneralLocation, Home, Location, Region, Subcategory};
use crate::preference::{Preference, Rule, RuleKind};

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Query {
    /// Do all the category's objects, whatever else is in the fridge, end up within the region?
    Within {
        category: Category,
        region: Region,
    },
    /// Is the whole general location fine (any spot on it) for the category?
    AnySpot {
        category: Category,
        general: GeneralLocation,
    },
    /// Are objects with the attribute kept apart from the rest of their category?
    Apart {
        attribute: Subcategory,
    },
    /// Do objects with the attribute always go to this half-shelf?
    AttributeAt {
        attribute: Subcategory,
        location: Location,
    },
    /// Do the category's objects without the attribute always go to this half-shelf?
    OthersAt {
        attribute: Subcategory,
        location: Location,
    },
    /// Does the category go next to its own kind wherever that already is?
    Together {
        category: Category,
    },
    /// Does the category go next to another category wherever that already is?
    NextTo {
        category: Category,
        other: Category,
    },
    /// Does the category move elsewhere when this half-shelf gets full?
    Overflow {
        category: Category,
        location: Location,
    },
    /// Once this half-shelf holds `count` or more objects, does the category go elsewhere?
    FullAt {
        category: Category,
        location: Location,
        count: u8,
    },
    /// Once this half-shelf holds `count` or more objects, does the category go to `other`?
    FullTo {
        category: Category,
        location: Location,
        count: u8,
        other: Location,
    },
    /// Once this half-shelf holds `count` or more objects, does the category go within `general`?
    FullWithin {
        category: Category,
        location: Location,
        count: u8,
        general: GeneralLocation,
    },
    /// When `location` is full, does the category go to `other`?
    OverflowTo {
        category: Category,
        location: Location,
        other: Location,
    },
    OverflowWithin {
        category: Category,
        location: Location,
        general: GeneralLocation,
    },
}

impl Query {
    pub fn category(&self) -> Category {
        match *self {
            Query::Within { category, .. }
            | Query::AnySpot { category, .. }
            | Query::Together { category }
            | Query::NextTo { category, .. }
            | Query::Overflow { category, .. }
            | Query::FullAt { category, .. }
            | Query::FullTo { category, .. }
            | Query::FullWithin { category, .. }
            | Query::OverflowTo { category, .. }
            | Query::OverflowWithin { category, .. } => category,
            Query::Apart { attribute } | Query::AttributeAt { attribute, .. } | Query::OthersAt { attribute, .. } => {
                attribute.category()
            }
        }
    }

    /// The answer of a person who holds `rule` for the question's category, as they would give
    /// it reading the question's words (`tests/question_meaning.rs` checks this against the
    /// rule's behaviour in sample fridges). Rules that behave alike get the same answers.
    pub fn truth(&self, home: &Home, rule: &Rule) -> bool {
        self.truth_of_canonical(home, rule.canonical(home, self.category()))
    }

    /// [`Query::truth`] for a rule already in its canonical form ([`Rule::canonical`] for the
    /// question's category): what a batch of questions about one category works out once.
    pub fn truth_of_canonical(&self, home: &Home, rule: Rule) -> bool {
        let own = self.category();
        // Two attributes that split the category: what is not one is the other.
        let complement = |a: Subcategory| crate::preference::rule::complement(home, own, a);
        let within = |g: GeneralLocation| home.layout.group(g).members;
        match (*self, rule) {
            (Query::Within { region, .. }, r) => r.reachable(home, None).is_subset(home.members(region)),
            (Query::AnySpot { general, .. }, Rule::General(g)) => g == general,
            (Query::Apart { attribute }, Rule::Except { attribute: a, .. }) => {
                a == attribute || complement(attribute) == Some(a)
            }
            (Query::AttributeAt { attribute, location }, r) => match r {
                Rule::Specific(l) => l == location,
                Rule::Except { usual, attribute: a, other } => location == if a == attribute { other } else { usual },
                _ => false,
            },
            (Query::OthersAt { attribute, location }, r) => match r {
                Rule::Specific(l) => l == location,
                Rule::Except { usual, attribute: a, .. } if a == attribute => usual == location,
                Rule::Except { attribute: a, other, .. } if complement(attribute) == Some(a) => other == location,
                _ => false,
            },
            (Query::Together { .. }, Rule::Together) => true,
            (Query::NextTo { other, .. }, Rule::NextTo(d)) => d == other,
            (Query::Overflow { location, .. }, Rule::IfSpace { first, .. }) => first == location,
            (Query::FullAt { location, count, .. }, Rule::IfSpace { limit, first, .. }) => {
                first == location && limit <= count
            }
            (Query::FullTo { location, count, other, .. }, Rule::IfSpace { limit, first, otherwise }) => {
                first == location && limit <= count && otherwise == other
            }
            (Query::FullWithin { location, count, general, .. }, Rule::IfSpace { limit, first, otherwise }) => {
                first == location && limit <= count && within(general).contains(otherwise)
            }
            (Query::OverflowTo { location, other, .. }, Rule::IfSpace { first, otherwise, .. }) => {
                first == location && otherwise == other
            }
            (Query::OverflowWithin { location, general, .. }, Rule::IfSpace { first, otherwise, .. }) => {
                first == location && within(general).contains(otherwise)
            }
            _ => false,
        }
    }

    /// The place the question is about and the kinds of rule that can make its answer yes:
    /// only a rule of one of those kinds that names the place ([`Rule::anchors`]) can. `None`
    /// when any rule may.
    pub fn anchor(&self) -> Option<(Location, &'static [RuleKind])> {
        const PLACED: &[RuleKind] = &[RuleKind::Specific, RuleKind::Except];
        const CONDITIONAL: &[RuleKind] = &[RuleKind::IfSpace];
        match *self {
            Query::AttributeAt { location, .. } | Query::OthersAt { location, .. } => Some((location, PLACED)),
            Query::Overflow { location, .. }
            | Query::FullAt { location, .. }
            | Query::FullTo { location, .. }
            | Query::FullWithin { location, .. }
            | Query::OverflowTo { location, .. }
            | Query::OverflowWithin { location, .. } => Some((location, CONDITIONAL)),
            Query::Within { .. }
            | Query::AnySpot { .. }
            | Query::Apart { .. }
            | Query::Together { .. }
            | Query::NextTo { .. } => None,
        }
    }

    /// The truthful answer under a preference; `None` if it has no rule for the category.
    pub fn truth_for(&self, home: &Home, pref: &Preference) -> Option<bool> {
        pref.rule(self.category()).map(|r| self.truth(home, &r))
    }

    /// Every question the language can ask about a category of `home`.
    pub fn all_for(home: &Home, c: Category) -> Vec<Query> {
        let places = || home.places();
        let groups = || home.layout.groups();
        let mut qs: Vec<Query> = home.layout.regions().map(|region| Query::Within { category: c, region }).collect();
        qs.extend(groups().map(|general| Query::AnySpot { category: c, general }));
        for attribute in home.taxonomy().subcategories(c) {
            qs.push(Query::Apart { attribute });
            qs.extend(places().map(|location| Query::AttributeAt { attribute, location }));
            qs.extend(places().map(|location| Query::OthersAt { attribute, location }));
        }
        qs.push(Query::Together { category: c });
        qs.extend(home.categories().filter(|&d| d != c).map(|other| Query::NextTo { category: c, other }));
        for location in places() {
            qs.push(Query::Overflow { category: c, location });
            qs.extend((1..=3).map(|count| Query::FullAt { category: c, location, count }));
            qs.extend(places().filter(|&o| o != location).map(|other| Query::OverflowTo {
                category: c,
                location,
                other,
            }));
            // "Once it holds three or more" is "when it is full" for every limit the language
            // has (1–3): those are the questions just above and below.
            for count in 1..=2 {
                qs.extend(places().filter(|&o| o != location).map(|other| Query::FullTo {
                    category: c,
                    location,
                    count,
                    other,
                }));
                qs.extend(groups().map(|general| Query::FullWithin { category: c, location, count, general }));
            }
            qs.extend(groups().map(|general| Query::OverflowWithin { category: c, location, general }));
        }
        qs
    }

    /// Reads a question written by [`Query::text`] (case, spacing and `the` do not matter).
    pub fn parse(home: &Home, text: &str) -> Option<Query> {
        let key = |t: &str| normalize(&t.replace([',', '?'], " "));
        let t = key(text);
        home.categories().flat_map(|c| Query::all_for(home, c)).find(|q| key(&q.text(home)) == t)
    }

    /// The question in words, naming the home's places and categories.
    pub fn text(&self, home: &Home) -> String {
        let tax = home.taxonomy();
        let cat = |c: Category| tax.name(c);
        let at = |l: Location| home.place_words(l);
        let group = |g: GeneralLocation| home.group_words(g);
        let attr = |a: Subcategory| tax.attribute_name(a);
        match *self {
            Query::Within { category, region } => format!(
                "Do all of your {} always go on the {}, whatever else is in the fridge?",
                cat(category),
                home.region_words(region)
            ),
            Query::AnySpot { category, general } => {
                format!("Is any spot on the {} fine for your {}?", group(general), cat(category))
            }
            Query::Apart { attribute } => format!(
                "Do you keep {} in a different place from your other {}?",
                attr(attribute),
                cat(attribute.category())
            ),
            Query::AttributeAt { attribute, location } => {
                let does = if tax.attribute(attribute).is_mass() { "Does" } else { "Do" };
                format!("{does} your {} always go on the {}?", attr(attribute), at(location))
            }
            Query::OthersAt { attribute, location } => format!(
                "Apart from {}, do your {} always go on the {}?",
                attr(attribute),
                cat(attribute.category()),
                at(location)
            ),
            Query::Together { category } => {
                let c = cat(category);
                format!("Do you put {c} next to the {c} already in the fridge, whichever shelf they are on?")
            }
            Query::NextTo { category, other } => {
                format!("Do you put {} next to the {}, whichever shelf those are on?", cat(category), cat(other))
            }
            Query::Overflow { category, location } => format!(
                "Do your {} normally go on the {}, and move elsewhere only when it is full?",
                cat(category),
                at(location)
            ),
            Query::FullAt { category, location, count } => format!(
                "Do your {} normally go on the {}, but somewhere else once it holds {} or more objects?",
                cat(category),
                at(location),
                count_word(count)
            ),
            Query::FullTo { category, location, count, other } => format!(
                "Do your {} normally go on the {}, but on the {} once it holds {} or more objects?",
                cat(category),
                at(location),
                at(other),
                count_word(count)
            ),
            Query::FullWithin { category, location, count, general } => format!(
                "Do your {} normally go on the {}, but somewhere on the {} once it holds {} or more objects?",
                cat(category),
                at(location),
                group(general),
                count_word(count)
            ),
            Query::OverflowTo { category, location, other } => format!(
                "Do your {} normally go on the {}, and on the {} when it is full?",
                cat(category),
                at(location),
                at(other)
            ),
            Query::OverflowWithin { category, location, general } => format!(
                "Do your {} normally go on the {}, and somewhere on the {} when it is full?",
                cat(category),
                at(location),
                group(general)
            ),
        }
    }
}

/// Small counts in words, as a person would say them.
fn count_word(n: u8) -> String {
    match n {
        1 => "one".into(),
        2 => "two".into(),
        3 => "three".into(),
        n => n.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::testing::*;
    use crate::preference::all_rules;

    #[test]
    fn every_question_parses_back_from_its_text() {
        let home = Home::paper();
        for c in home.categories() {
            for q in Query::all_for(home, c) {
                assert_eq!(Query::parse(home, &q.text(home)), Some(q), "{}", q.text(home));
            }
        }
        assert_eq!(Query::parse(home, "Do you like pizza?"), None);
    }

    #[test]
    fn every_pair_of_behaviourally_different_rules_is_separated_by_some_question() {
        let home = Home::paper();
        for c in home.categories() {
            let rules = all_rules(home, c);
            let qs = Query::all_for(home, c);
            for (i, a) in rules.iter().enumerate() {
                for b in &rules[i + 1..] {
                    let same = a.canonical(home, c) == b.canonical(home, c);
                    let separated = qs.iter().any(|q| q.truth(home, a) != q.truth(home, b));
                    assert_eq!(separated, !same, "{c:?}: {a:?} vs {b:?}");
                }
            }
        }
    }

    /// The batch likelihoods skip, for a question about one place, every rule of another kind
    /// or naming another place: sound only if no such rule can make it true.
    #[test]
    fn a_question_about_one_place_is_true_only_under_rules_naming_it_or_none() {
        for name in Home::bundled_names() {
            let home = Home::bundled(name).unwrap();
            for c in home.categories() {
                let rules: Vec<Rule> = all_rules(home, c).into_iter().map(|r| r.canonical(home, c)).collect();
                for q in Query::all_for(home, c) {
                    let Some((at, kinds)) = q.anchor() else { continue };
                    for r in rules.iter().filter(|r| q.truth_of_canonical(home, **r)) {
                        let named = kinds.contains(&r.kind()) && r.anchors().contains(&Some(at));
                        assert!(named, "{name}: {q:?} true under {r:?}");
                    }
                }
            }
        }
    }

    /// Agreement and plurals: "Does your milk", "Do your heavy fruits", counts in words.
    #[test]
    fn every_question_is_grammatical() {
        let home = Home::paper();
        for c in home.categories() {
            for q in Query::all_for(home, c) {
                let text = q.text(home);
                for mass in ["milk", "cheese", "juice"] {
                    assert!(!text.contains(&format!("Do your {mass} always")), "{text}");
                }
                assert!(!text.contains("1 or more objects") && !text.contains(" 1 objects"), "{text}");
                assert!(!text.contains("other than"), "{text}");
                assert!(text.ends_with('?') && text.starts_with(char::is_uppercase), "{text}");
                assert!(!text.contains("  "), "{text}");
            }
        }
    }

    #[test]
    fn answers_follow_the_rule() {
        let rule = Rule::Except { usual: TOP_LEFT, attribute: HEAVY_FRUITS, other: BOTTOM_RIGHT };
        let home = Home::paper();
        assert!(Query::Apart { attribute: HEAVY_FRUITS }.truth(home, &rule));
        assert!(Query::AttributeAt { attribute: HEAVY_FRUITS, location: BOTTOM_RIGHT }.truth(home, &rule));
        assert!(!Query::Within { category: FRUITS, region: Region::Specific(TOP_LEFT) }.truth(home, &rule));
        let cond = Rule::IfSpace { limit: 2, first: MIDDLE_LEFT, otherwise: TOP_RIGHT };
        let full = |count| Query::FullAt { category: FRUITS, location: MIDDLE_LEFT, count };
        assert!(!full(1).truth(home, &cond));
        assert!(full(2).truth(home, &cond) && full(3).truth(home, &cond));
        // Sweet and savory split the condiments: keeping savory ones apart is keeping sweet ones apart.
        let savory = Rule::Except { usual: TOP_LEFT, attribute: SAVORY_CONDIMENTS, other: BOTTOM_RIGHT };
        assert!(Query::Apart { attribute: SWEET_CONDIMENTS }.truth(home, &savory));
        let others = Query::OthersAt { attribute: SWEET_CONDIMENTS, location: BOTTOM_RIGHT };
        assert!(others.truth(home, &savory));
    }
}
