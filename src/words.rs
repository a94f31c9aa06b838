//! Counts in English messages: `1 scenario`, `2 scenarios`, `1 hypothesis`, `3 hypotheses`.
//! Every message of the command line, the benchmarks and the datasets that prints how many of
//! something there are says it through [`count`]. Knows nothing else in the crate.

/// `n` and the noun, plural unless `n` is 1 (in a phrase such as `search node`, the last word).
pub fn count(n: usize, noun: &str) -> String {
    if n == 1 { format!("1 {noun}") } else { format!("{n} {}", plural(noun)) }
}

/// The regular English plural, and the `-is` → `-es` of words like `hypothesis`.
fn plural(noun: &str) -> String {
    let mut last = noun.chars().rev();
    let consonant_y = last.next() == Some('y') && last.next().is_some_and(|c| !"aeiou".contains(c));
    if let Some(stem) = noun.strip_suffix("is") {
        format!("{stem}es")
    } else if let Some(stem) = noun.strip_suffix('y').filter(|_| consonant_y) {
        format!("{stem}ies")
    } else if ["s", "x", "z", "ch", "sh"].iter().any(|end| noun.ends_with(end)) {
        format!("{noun}es")
    } else {
        format!("{noun}s")
    }
}

#[cfg(test)]
mod tests {
    use super::count;

    #[test]
    fn one_is_singular_and_every_other_count_plural() {
        assert_eq!(count(1, "scenario"), "1 scenario");
        assert_eq!(count(0, "scenario"), "0 scenarios");
        assert_eq!(count(2, "search node"), "2 search nodes");
        assert_eq!(count(1, "hypothesis"), "1 hypothesis");
        assert_eq!(count(7, "hypothesis"), "7 hypotheses");
        assert_eq!(count(3, "category"), "3 categories");
        assert_eq!(count(3, "day"), "3 days");
        assert_eq!(count(2, "box"), "2 boxes");
        assert_eq!(count(2, "match"), "2 matches");
    }
}
