//! Yes/no questions about categories and attributes, in words a person can answer without
//! having seen the robot's candidates: the structured form, its text, a parser for that text,
//! and what the truthful answer is under a rule. The learner's answer model and the simulated
//! user both read meaning from here; only the text passes between them.

use std::fmt;

use crate::fridge::location::normalize;
use crate::fridge::{Catalog, Category, GeneralLocation, Location, Region, Subcategory};
use crate::preference::{Preference, Rule};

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
    pub fn truth(&self, catalog: &Catalog, rule: &Rule) -> bool {
        let own = self.category();
        // Two attributes that split the category: what is not one is the other.
        let complement = |a: Subcategory| crate::preference::rule::complement(catalog, own, a);
        match (*self, rule.canonical(catalog, own)) {
            (Query::Within { region, .. }, r) => r.reachable(None).is_subset(region.members()),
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
                first == location && limit <= count && general.members().contains(otherwise)
            }
            (Query::OverflowTo { location, other, .. }, Rule::IfSpace { first, otherwise, .. }) => {
                first == location && otherwise == other
            }
            (Query::OverflowWithin { location, general, .. }, Rule::IfSpace { first, otherwise, .. }) => {
                first == location && general.members().contains(otherwise)
            }
            _ => false,
        }
    }

    /// The truthful answer under a preference; `None` if it has no rule for the category.
    pub fn truth_for(&self, catalog: &Catalog, pref: &Preference) -> Option<bool> {
        pref.rule(self.category()).map(|r| self.truth(catalog, &r))
    }

    /// Every question the language can ask about a category.
    pub fn all_for(c: Category) -> Vec<Query> {
        let mut qs: Vec<Query> = Region::all().map(|region| Query::Within { category: c, region }).collect();
        qs.extend(GeneralLocation::ALL.into_iter().map(|general| Query::AnySpot { category: c, general }));
        for &attribute in c.subcategories() {
            qs.push(Query::Apart { attribute });
            qs.extend(Location::ALL.into_iter().map(|location| Query::AttributeAt { attribute, location }));
            qs.extend(Location::ALL.into_iter().map(|location| Query::OthersAt { attribute, location }));
        }
        qs.push(Query::Together { category: c });
        qs.extend(Category::ALL.into_iter().filter(|&d| d != c).map(|other| Query::NextTo { category: c, other }));
        for location in Location::ALL {
            qs.push(Query::Overflow { category: c, location });
            qs.extend((1..=3).map(|count| Query::FullAt { category: c, location, count }));
            qs.extend(Location::ALL.into_iter().filter(|&o| o != location).map(|other| Query::OverflowTo {
                category: c,
                location,
                other,
            }));
            // "Once it holds three or more" is "when it is full" for every limit the language
            // has (1–3): those are the questions just above and below.
            for count in 1..=2 {
                qs.extend(Location::ALL.into_iter().filter(|&o| o != location).map(|other| Query::FullTo {
                    category: c,
                    location,
                    count,
                    other,
                }));
                qs.extend(GeneralLocation::ALL.into_iter().map(|general| Query::FullWithin {
                    category: c,
                    location,
                    count,
                    general,
                }));
            }
            qs.extend(GeneralLocation::ALL.into_iter().map(|general| Query::OverflowWithin {
                category: c,
                location,
                general,
            }));
        }
        qs
    }

    /// Reads a question written by `Display` (case, spacing and `the` do not matter).
    pub fn parse(text: &str) -> Option<Query> {
        let key = |t: &str| normalize(&t.replace([',', '?'], " "));
        let t = key(text);
        Query::all_for_every_category().into_iter().find(|q| key(&q.to_string()) == t)
    }

    fn all_for_every_category() -> Vec<Query> {
        Category::ALL.into_iter().flat_map(Query::all_for).collect()
    }
}

impl fmt::Display for Query {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Query::Within { category, region } => {
                write!(f, "Do all of your {category} always go on the {region}, whatever else is in the fridge?")
            }
            Query::AnySpot { category, general } => {
                write!(f, "Is any spot on the {} fine for your {category}?", general.name())
            }
            Query::Apart { attribute } => {
                write!(f, "Do you keep {attribute} in a different place from your other {}?", attribute.category())
            }
            Query::AttributeAt { attribute, location } => {
                write!(f, "{} your {attribute} always go on the {location}?", does(attribute))
            }
            Query::OthersAt { attribute, location } => {
                write!(f, "Apart from {attribute}, do your {} always go on the {location}?", attribute.category())
            }
            Query::Together { category } => write!(
                f,
                "Do you put {category} next to the {category} already in the fridge, whichever shelf they are on?"
            ),
            Query::NextTo { category, other } => {
                write!(f, "Do you put {category} next to the {other}, whichever shelf those are on?")
            }
            Query::Overflow { category, location } => {
                write!(f, "Do your {category} normally go on the {location}, and move elsewhere only when it is full?")
            }
            Query::FullAt { category, location, count } => write!(
                f,
                "Do your {category} normally go on the {location}, but somewhere else once it holds {} or more objects?",
                count_word(count)
            ),
            Query::FullTo { category, location, count, other } => write!(
                f,
                "Do your {category} normally go on the {location}, but on the {other} once it holds {} or more objects?",
                count_word(count)
            ),
            Query::FullWithin { category, location, count, general } => write!(
                f,
                "Do your {category} normally go on the {location}, but somewhere on the {} once it holds {} or more objects?",
                general.name(),
                count_word(count)
            ),
            Query::OverflowTo { category, location, other } => {
                write!(f, "Do your {category} normally go on the {location}, and on the {other} when it is full?")
            }
            Query::OverflowWithin { category, location, general } => write!(
                f,
                "Do your {category} normally go on the {location}, and somewhere on the {} when it is full?",
                general.name()
            ),
        }
    }
}

/// "Does" for an attribute that names a mass (milk, cheese, juice), "Do" for a plural.
fn does(attribute: Subcategory) -> &'static str {
    match attribute {
        Subcategory::Milk | Subcategory::Cheese | Subcategory::Juice => "Does",
        _ => "Do",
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
    use crate::preference::all_rules;

    #[test]
    fn every_question_parses_back_from_its_text() {
        for c in Category::ALL {
            for q in Query::all_for(c) {
                assert_eq!(Query::parse(&q.to_string()), Some(q), "{q}");
            }
        }
        assert_eq!(Query::parse("Do you like pizza?"), None);
    }

    #[test]
    fn every_pair_of_behaviourally_different_rules_is_separated_by_some_question() {
        let catalog = Catalog::builtin();
        for c in Category::ALL {
            let rules = all_rules(c);
            let qs = Query::all_for(c);
            for (i, a) in rules.iter().enumerate() {
                for b in &rules[i + 1..] {
                    let same = a.canonical(catalog, c) == b.canonical(catalog, c);
                    let separated = qs.iter().any(|q| q.truth(catalog, a) != q.truth(catalog, b));
                    assert_eq!(separated, !same, "{c}: {a:?} vs {b:?}");
                }
            }
        }
    }

    /// Agreement and plurals: "Does your milk", "Do your heavy fruits", counts in words.
    #[test]
    fn every_question_is_grammatical() {
        for c in Category::ALL {
            for q in Query::all_for(c) {
                let text = q.to_string();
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
        let rule = Rule::Except {
            usual: Location::TopLeft,
            attribute: Subcategory::HeavyFruits,
            other: Location::BottomRight,
        };
        let catalog = Catalog::builtin();
        assert!(Query::Apart { attribute: Subcategory::HeavyFruits }.truth(catalog, &rule));
        assert!(
            Query::AttributeAt { attribute: Subcategory::HeavyFruits, location: Location::BottomRight }
                .truth(catalog, &rule)
        );
        assert!(
            !Query::Within { category: Category::Fruits, region: Region::Specific(Location::TopLeft) }
                .truth(catalog, &rule)
        );
        let cond = Rule::IfSpace { limit: 2, first: Location::MiddleLeft, otherwise: Location::TopRight };
        let full = |count| Query::FullAt { category: Category::Fruits, location: Location::MiddleLeft, count };
        assert!(!full(1).truth(catalog, &cond));
        assert!(full(2).truth(catalog, &cond) && full(3).truth(catalog, &cond));
        // Sweet and savory split the condiments: keeping savory ones apart is keeping sweet ones apart.
        let savory = Rule::Except {
            usual: Location::TopLeft,
            attribute: Subcategory::SavoryCondiments,
            other: Location::BottomRight,
        };
        assert!(Query::Apart { attribute: Subcategory::SweetCondiments }.truth(catalog, &savory));
        let others = Query::OthersAt { attribute: Subcategory::SweetCondiments, location: Location::BottomRight };
        assert!(others.truth(catalog, &savory));
    }
}
