//! The preference language as text: canonical sentences (spec §3) rendered from rules in the
//! words of a home's layout and taxonomy, and a parser that reads them back, plus the variants
//! people naturally write.

use super::rule::{Preference, Rule};
use crate::fridge::layout::normalize;
use crate::fridge::{Category, Home, Region};
use crate::words;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("cannot read the clause '{clause}': {reason}")]
pub struct ParseError {
    pub clause: String,
    pub reason: String,
}

const REGARDLESS: &str = "regardless of which shelf they are on";

/// Which words a sentence uses: the spec's canonical ones (`on the left side of top shelf`,
/// `fewer than 1 objects`), which the datasets and the prompts hold, or the same said as a
/// person says it (`on the left side of the top shelf`, `if it is empty`), for the console and
/// the transcripts. [`parse`] reads both.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Wording {
    Canonical,
    Spoken,
}

/// The canonical clause for one category, e.g. `fruits on the top shelf`.
pub fn render_clause(home: &Home, c: Category, rule: &Rule) -> String {
    clause(home, c, rule, Wording::Canonical)
}

/// The clause as a person says it, e.g. `fruits on the left side of the top shelf`.
pub fn spoken_clause(home: &Home, c: Category, rule: &Rule) -> String {
    clause(home, c, rule, Wording::Spoken)
}

fn clause(home: &Home, c: Category, rule: &Rule, wording: Wording) -> String {
    let c = home.category_name(c);
    let spoken = wording == Wording::Spoken;
    let at = |l| if spoken { home.place_words(l) } else { home.place_name(l).to_string() };
    match *rule {
        Rule::Specific(l) => format!("{c} on the {}", at(l)),
        Rule::General(g) if spoken => format!("{c} on the {}", home.group_words(g)),
        Rule::General(g) => format!("{c} on the {}", home.group_name(g)),
        Rule::Together => format!("{c} together next to existing {c} {REGARDLESS}"),
        Rule::NextTo(d) => format!("{c} next to {} {REGARDLESS}", home.category_name(d)),
        Rule::Except { usual, attribute, other } => {
            format!("{c} on the {} but {} on the {}", at(usual), home.attribute_name(attribute), at(other))
        }
        Rule::IfSpace { limit, first, otherwise } => {
            let condition = match (spoken, limit) {
                (true, 1) => "if it is empty".to_string(),
                (true, _) => format!("if it holds fewer than {}", words::count(limit as usize, "object")),
                (false, _) => format!("if it holds fewer than {limit} objects"),
            };
            format!("{c} on the {} {condition} otherwise on the {}", at(first), at(otherwise))
        }
    }
}

/// The whole sentence: `I want ` + clauses joined by `, ` + `.`
pub fn render(home: &Home, p: &Preference) -> String {
    sentence(home, p, Wording::Canonical)
}

/// The whole sentence as a person says it.
pub fn spoken(home: &Home, p: &Preference) -> String {
    sentence(home, p, Wording::Spoken)
}

fn sentence(home: &Home, p: &Preference, wording: Wording) -> String {
    let clauses: Vec<String> = p.rules().map(|(c, r)| clause(home, c, &r, wording)).collect();
    format!("I want {}.", clauses.join(", "))
}

/// Reads a preference sentence. Every clause must be readable and no category may appear twice;
/// the result may be partial if the sentence leaves categories out (check `is_complete`).
pub fn parse(home: &Home, sentence: &str) -> Result<Preference, ParseError> {
    let mut body = sentence.trim().trim_end_matches('.').trim();
    for prefix in ["I want", "i want", "I would like", "i would like"] {
        if let Some(rest) = body.strip_prefix(prefix) {
            body = rest.trim();
            break;
        }
    }
    let mut pref = Preference::new();
    for raw in body.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let clause = raw.strip_prefix("and ").unwrap_or(raw);
        let (c, rule) = parse_clause(home, clause)?;
        if pref.rule(c).is_some() {
            let reason = format!("{} already has a rule", home.category_name(c));
            return Err(ParseError { clause: raw.to_string(), reason });
        }
        pref.set(c, rule);
    }
    if pref.rules().next().is_none() {
        return Err(ParseError { clause: sentence.to_string(), reason: "no clause found".into() });
    }
    Ok(pref)
}

/// Reads one clause such as `dairy products on the top shelf`.
pub fn parse_clause(home: &Home, clause: &str) -> Result<(Category, Rule), ParseError> {
    let fail = |reason: &str| ParseError { clause: clause.trim().to_string(), reason: reason.to_string() };
    let t = normalize(clause);
    let t = t.strip_suffix(REGARDLESS).map(str::trim).unwrap_or(&t).to_string();
    let tax = home.taxonomy();
    let category = |s: &str| tax.parse(s).ok_or_else(|| fail(&format!("unknown category '{s}'")));
    let place = |s: &str| {
        let s = s.trim();
        let s = s.strip_prefix("on ").or_else(|| s.strip_prefix("in ")).unwrap_or(s);
        home.layout.find(s).ok_or_else(|| fail(&format!("'{s}' is not a specific location")))
    };

    if let Some((c, rest)) = t.split_once(" together") {
        // `{c} together next to existing {c}` (canonical, `regardless …` already stripped) or
        // plain `{c} together`; any other wording with "together" is not ours to guess.
        let c = category(c)?;
        let rest = rest.trim();
        let same = match rest.strip_prefix("next to ") {
            Some(d) => category(d.trim_start_matches("existing ").trim())? == c,
            None => rest.is_empty(),
        };
        if !same {
            let c = tax.name(c);
            return Err(fail(&format!("expected '{c} together next to existing {c}'")));
        }
        return Ok((c, Rule::Together));
    }
    if let Some((c, d)) = t.split_once(" next to ") {
        let (c, d) = (category(c)?, category(d.trim_start_matches("existing ").trim())?);
        let rule = if c == d { Rule::Together } else { Rule::NextTo(d) };
        return Ok((c, rule));
    }
    let Some((c, rest)) = t.split_once(" on ").or_else(|| t.split_once(" in ")) else {
        return Err(fail("expected '<category> on <location>'"));
    };
    let c = category(c)?;
    if let Some((first, otherwise)) = rest.split_once(" if it is empty otherwise ") {
        let rule = Rule::IfSpace { limit: 1, first: place(first)?, otherwise: place(otherwise)? };
        return valid(c, rule).ok_or_else(|| fail("the two places of a conditional must differ"));
    }
    if let Some((first, cond)) = rest.split_once(" if it holds ").or_else(|| rest.split_once(" if it has ")) {
        let (count, otherwise) =
            cond.split_once(" otherwise ").ok_or_else(|| fail("a conditional needs 'otherwise on <location>'"))?;
        let count = count.trim_start_matches("fewer than ").trim_start_matches("less than ");
        let number = count.split_whitespace().next().unwrap_or("");
        let limit = parse_count(number).ok_or_else(|| fail(&format!("'{number}' is not a count")))?;
        let rule = Rule::IfSpace { limit, first: place(first)?, otherwise: place(otherwise)? };
        return valid(c, rule).ok_or_else(|| fail("the two places of a conditional must differ"));
    }
    if let Some((usual, exception)) = rest.split_once(" but ") {
        let (attr, other) = exception
            .split_once(" on ")
            .or_else(|| exception.split_once(" in "))
            .ok_or_else(|| fail("an exception needs '<attribute> on <location>'"))?;
        let attribute = tax.parse_attribute(attr).ok_or_else(|| fail(&format!("unknown attribute '{attr}'")))?;
        if attribute.category() != c {
            return Err(fail(&format!("{} are not {}", tax.attribute_name(attribute), tax.name(c))));
        }
        let rule = Rule::Except { usual: place(usual)?, attribute, other: place(&format!("on {other}"))? };
        return valid(c, rule).ok_or_else(|| fail("the two places of an exception must differ"));
    }
    match home.layout.find_region(rest) {
        Some(Region::Specific(l)) => Ok((c, Rule::Specific(l))),
        Some(Region::General(g)) => Ok((c, Rule::General(g))),
        None => Err(fail(&format!("'{rest}' is not a location"))),
    }
}

fn valid(c: Category, rule: Rule) -> Option<(Category, Rule)> {
    rule.is_valid_for(c).then_some((c, rule))
}

fn parse_count(word: &str) -> Option<u8> {
    let n = match word {
        "one" => 1,
        "two" => 2,
        "three" => 3,
        "four" => 4,
        "five" => 5,
        w => w.parse().ok()?,
    };
    (n >= 1).then_some(n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::testing::*;

    #[test]
    fn every_rule_round_trips_through_its_canonical_clause() {
        let home = Home::paper();
        for c in home.categories() {
            for rule in crate::preference::all_rules(home, c) {
                let text = render_clause(home, c, &rule);
                assert_eq!(parse_clause(home, &text), Ok((c, rule)), "{text}");
                assert!(!text.contains(','), "{text}");
            }
        }
    }

    #[test]
    fn every_rule_round_trips_through_its_spoken_clause_which_reads_as_english() {
        let home = Home::paper();
        for c in home.categories() {
            for rule in crate::preference::all_rules(home, c) {
                let text = spoken_clause(home, c, &rule);
                assert_eq!(parse_clause(home, &text), Ok((c, rule)), "{text}");
                assert!(!text.contains(" of top") && !text.contains(" of fridge"), "{text}");
                assert!(!text.contains("than 1 objects"), "{text}");
            }
        }
        let empty = Rule::IfSpace { limit: 1, first: TOP_LEFT, otherwise: BOTTOM_RIGHT };
        assert_eq!(
            spoken_clause(home, FRUITS, &empty),
            "fruits on the left side of the top shelf if it is empty otherwise on the right side of the bottom shelf"
        );
        let two = Rule::IfSpace { limit: 2, first: TOP_LEFT, otherwise: BOTTOM_RIGHT };
        assert!(spoken_clause(home, FRUITS, &two).contains("if it holds fewer than 2 objects otherwise"));
        assert_eq!(render_clause(home, FRUITS, &Rule::General(LEFT_SIDE)), "fruits on the left side of fridge");
        assert_eq!(spoken_clause(home, FRUITS, &Rule::General(LEFT_SIDE)), "fruits on the left side of the fridge");
    }

    #[test]
    fn natural_variants_are_accepted() {
        let home = Home::paper();
        let cases = [
            ("dairy product on top shelf", DAIRY, Rule::General(TOP_SHELF)),
            ("drinks on the right side of the middle shelf", DRINKS, Rule::Specific(MIDDLE_RIGHT)),
            (
                "fruit on the left side of top shelf if it holds less than two objects otherwise on the right side of bottom shelf",
                FRUITS,
                Rule::IfSpace { limit: 2, first: TOP_LEFT, otherwise: BOTTOM_RIGHT },
            ),
            (
                "condiments on left side of bottom shelf but sweet condiment on right side of the top shelf",
                CONDIMENTS,
                Rule::Except { usual: BOTTOM_LEFT, attribute: SWEET_CONDIMENTS, other: TOP_RIGHT },
            ),
            ("vegetables together", VEGETABLES, Rule::Together),
        ];
        for (text, c, rule) in cases {
            assert_eq!(parse_clause(home, text), Ok((c, rule)), "{text}");
        }
    }

    #[test]
    fn errors_name_the_clause() {
        let home = Home::paper();
        let err = parse(home, "I want fruits on the top shelf, meat on the bottom shelf.").unwrap_err();
        assert_eq!(err.clause, "meat on the bottom shelf");
        assert!(err.to_string().contains("unknown category 'meat'"), "{err}");
        let err = parse(home, "I want fruits on the roof.").unwrap_err();
        assert!(err.to_string().contains("'roof' is not a location"), "{err}");
        let err = parse(home, "I want fruits on the top shelf but milk on the bottom shelf.").unwrap_err();
        assert!(err.to_string().contains("milk are not fruits"), "{err}");
        // "together" in other wording is not a together rule.
        for clause in
            ["fruits together with vegetables on the top shelf", "fruits together next to existing vegetables"]
        {
            let err = parse_clause(home, clause).unwrap_err();
            assert_eq!(err.clause, clause);
            assert!(err.to_string().contains("expected 'fruits together next to existing fruits'"), "{err}");
        }
        assert_eq!(parse_clause(home, "fruits kept together").unwrap_err().clause, "fruits kept together");
    }

    #[test]
    fn sentences_round_trip() {
        let home = Home::paper();
        let s = "I want fruits on the right side of middle shelf, dairy products on the left side of middle shelf, juice and soft drinks on the right side of bottom shelf, condiments on the left side of bottom shelf, vegetables on the left side of top shelf.";
        let p = parse(home, s).unwrap();
        assert!(p.is_complete(home));
        assert_eq!(parse(home, &render(home, &p)), Ok(p));
    }
}
