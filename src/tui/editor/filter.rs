//! The case editor's catalog filter: which objects a typed text means, best first. Each word
//! typed must match the object's name, its category or its subcategory; matches at the start of
//! the name rank first and letters merely in order (a fuzzy match: `whmk` for `whole milk`) last.
//! Knows the catalog only.

use crate::fridge::{Home, ObjectId, ObjectInfo};

/// The objects of `home`'s catalog that `query` matches, best first (catalog order among equals); an
/// empty query lists every object.
pub fn matching(home: &Home, query: &str) -> Vec<ObjectId> {
    let words: Vec<String> = query.split_whitespace().map(str::to_lowercase).collect();
    let mut scored: Vec<(u32, ObjectId)> = home
        .ids()
        .filter_map(|id| {
            let info = home.get(id);
            let scores: Option<Vec<u32>> = words.iter().map(|w| score(home, w, info)).collect();
            scores.map(|s| (s.iter().sum(), id))
        })
        .collect();
    scored.sort_by_key(|&(s, id)| (s, id));
    scored.into_iter().map(|(_, id)| id).collect()
}

/// How well one typed word matches an object (lower is better), if at all.
fn score(home: &Home, word: &str, info: &ObjectInfo) -> Option<u32> {
    let name = info.name.to_lowercase();
    let kinds = [Some(home.category_name(info.category)), info.subcategory.map(|s| home.attribute_name(s))];
    if name.starts_with(word) {
        Some(0)
    } else if name.split_whitespace().any(|w| w.starts_with(word)) {
        Some(1)
    } else if name.contains(word) {
        Some(2)
    } else if kinds.iter().flatten().any(|k| k.split_whitespace().any(|w| w.starts_with(word))) {
        Some(3)
    } else if in_order(word, &name) {
        Some(4)
    } else {
        None
    }
}

/// Whether the letters of `word` appear in `text` in the same order.
fn in_order(word: &str, text: &str) -> bool {
    let mut rest = text.chars();
    word.chars().all(|c| rest.any(|t| t == c))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(query: &str) -> Vec<String> {
        let home = Home::paper();
        matching(home, query).into_iter().map(|id| home.name(id).to_string()).collect()
    }

    #[test]
    fn names_come_first_then_categories_then_letters_in_order() {
        assert_eq!(names("").len(), Home::paper().catalog.len());
        let milk = names("milk");
        // "milk" starts a word of these names; almond milk is first in the catalog.
        assert_eq!(milk[..2], ["almond milk", "oat milk"]);
        assert!(milk.contains(&"strawberry milk".to_string()) && milk.contains(&"whole milk".to_string()));
        assert_eq!(names("wat")[..2], ["watermelon", "sparkling water"]);
        // A category or subcategory word lists its objects.
        assert!(names("dairy").contains(&"butter".to_string()));
        assert!(names("savory").iter().all(|n| n != "nutella") && names("savory").contains(&"ketchup".to_string()));
        // Letters in order, as a last resort; every word must match.
        assert_eq!(names("whmk"), ["whole milk"]);
        assert_eq!(names("dairy chee"), ["cheese block", "sliced cheese", "string cheese"]);
        assert!(names("zzz").is_empty());
        assert_eq!(names("KETCH"), ["ketchup"], "case does not matter");
    }
}
