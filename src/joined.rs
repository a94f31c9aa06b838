//! Questions about several categories at once, written as a person would read them: "Are all of
//! these so? (1) … (2) …" or "Is at least one of these so? (1) … (2) …", each part a question of
//! its own. One answer then settles several categories when, as usual, each has its plain place:
//! "all" joins questions expected to be answered yes, "at least one" questions expected no.
//! Only the words pass to the person; a reader splits them with `split` and answers each part.

/// How the parts' answers make the whole answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Join {
    /// Yes only if every part is yes.
    All,
    /// Yes if some part is yes.
    Any,
}

const ALL: &str = "Are all of these so?";
const ANY: &str = "Is at least one of these so?";

/// The words that open a joined question.
pub fn lead(mode: Join) -> &'static str {
    match mode {
        Join::All => ALL,
        Join::Any => ANY,
    }
}

/// The question joining `parts` (each a whole question, ending in `?`).
pub fn join(mode: Join, parts: &[String]) -> String {
    let lead = lead(mode);
    let items: Vec<String> = parts.iter().enumerate().map(|(i, p)| format!("({}) {p}", i + 1)).collect();
    format!("{lead} {}", items.join(" "))
}

/// The mode and parts of a joined question; `None` for any other text.
pub fn split(text: &str) -> Option<(Join, Vec<String>)> {
    let text = text.trim();
    let (mode, rest) =
        if let Some(rest) = text.strip_prefix(ALL) { (Join::All, rest) } else { (Join::Any, text.strip_prefix(ANY)?) };
    let mut rest = rest.trim().strip_prefix("(1) ")?;
    let mut parts = Vec::new();
    for n in 2.. {
        match rest.split_once(&format!(" ({n}) ")) {
            Some((part, next)) => {
                parts.push(part.trim().to_string());
                rest = next;
            }
            None => {
                parts.push(rest.trim().to_string());
                break;
            }
        }
    }
    (parts.len() >= 2 && parts.iter().all(|p| !p.is_empty())).then_some((mode, parts))
}

/// The whole answer from the parts' answers.
pub fn combine(mode: Join, answers: impl IntoIterator<Item = bool>) -> bool {
    let mut answers = answers.into_iter();
    match mode {
        Join::All => answers.all(|a| a),
        Join::Any => answers.any(|a| a),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joined_questions_split_back_into_their_parts() {
        let parts = vec!["Do your fruits go there?".to_string(), "Do your dairy products go here?".to_string()];
        for mode in [Join::All, Join::Any] {
            let text = join(mode, &parts);
            assert_eq!(split(&text), Some((mode, parts.clone())), "{text}");
        }
        let three: Vec<String> = (1..=3).map(|i| format!("Question {i}?")).collect();
        assert_eq!(split(&join(Join::Any, &three)), Some((Join::Any, three)));
        assert_eq!(split("Are all of these so? (1) Only one?"), None);
        assert_eq!(split("Do your fruits go there?"), None);
        assert!(combine(Join::Any, [false, true]) && !combine(Join::All, [false, true]));
    }
}
