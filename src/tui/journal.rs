//! The session journal: the case and every answer, written as each is given (atomically, via a
//! temporary file), so that `apricot tui --resume` brings a session back after a crash or a
//! closed terminal with the same answers and so the same posterior.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::app::Exchange;
use crate::learner::Answer;

#[derive(Debug, PartialEq, Serialize, Deserialize)]
pub struct Journal {
    /// The case as given to `--case` (FILE:ID), or empty for the bundled one.
    pub case: String,
    pub scenario: usize,
    /// "yes", "no" or "skip", in the order given.
    pub answers: Vec<String>,
}

pub fn write(path: &Path, case: &str, scenario: usize, transcript: &[Exchange]) -> Result<(), String> {
    let journal = Journal {
        case: case.to_string(),
        scenario,
        answers: transcript.iter().map(|e| e.answer.map_or("skip", |a| a.word()).to_string()).collect(),
    };
    let fail = |e: std::io::Error| format!("journal {}: {e}", path.display());
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(fail)?;
    }
    let tmp = path.with_extension("json.tmp");
    let text = serde_json::to_string_pretty(&journal).map_err(|e| format!("journal: {e}"))?;
    std::fs::write(&tmp, text).map_err(fail)?;
    std::fs::rename(&tmp, path).map_err(fail)
}

pub fn read(path: &Path) -> Result<(Journal, Vec<Option<Answer>>), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("journal {}: {e} (nothing to resume)", path.display()))?;
    let journal: Journal = serde_json::from_str(&text).map_err(|e| format!("journal {}: {e}", path.display()))?;
    let answers = journal
        .answers
        .iter()
        .enumerate()
        .map(|(i, a)| match a.as_str() {
            "yes" => Ok(Some(Answer::Yes)),
            "no" => Ok(Some(Answer::No)),
            "skip" => Ok(None),
            other => Err(format!("journal {}: answer {}: '{other}' is not yes, no or skip", path.display(), i + 1)),
        })
        .collect::<Result<_, _>>()?;
    Ok((journal, answers))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_written_journal_reads_back_and_a_bad_one_is_named() {
        let dir = std::env::temp_dir().join(format!("apricot-journal-{}", std::process::id()));
        let path = dir.join("j.json");
        let t = vec![
            Exchange { question: "q1".into(), answer: Some(Answer::Yes) },
            Exchange { question: "q2".into(), answer: None },
        ];
        write(&path, "cases.json:7", 0, &t).unwrap();
        let (j, answers) = read(&path).unwrap();
        assert_eq!((j.case.as_str(), answers), ("cases.json:7", vec![Some(Answer::Yes), None]));
        std::fs::write(&path, r#"{"case": "", "scenario": 0, "answers": ["maybe"]}"#).unwrap();
        assert!(read(&path).unwrap_err().contains("'maybe'"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
