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
    /// The question each answer was for, so that a replay can check it is asked the same.
    #[serde(default)]
    pub questions: Vec<String>,
    /// The engine's settings (`--epsilon` and the like), so that a resume asks the same.
    #[serde(default)]
    pub engine: Vec<(String, String)>,
}

pub fn write(
    path: &Path,
    case: &str,
    scenario: usize,
    engine: &[(String, String)],
    transcript: &[Exchange],
) -> Result<(), String> {
    let journal = Journal {
        case: case.to_string(),
        scenario,
        answers: transcript.iter().map(|e| e.answer.map_or("skip", |a| a.word()).to_string()).collect(),
        questions: transcript.iter().map(|e| e.question.clone()).collect(),
        engine: engine.to_vec(),
    };
    let text = serde_json::to_string_pretty(&journal).map_err(|e| format!("journal: {e}"))?;
    let tmp = write_temporary(path, &text)?;
    std::fs::rename(&tmp, path).map_err(|e| format!("journal {}: cannot replace it: {e}", path.display()))
}

/// Writes `text` to the temporary file beside `path` (its folder made if need be); returns it.
fn write_temporary(path: &Path, text: &str) -> Result<std::path::PathBuf, String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("journal {}: cannot make its folder {}: {e}", path.display(), dir.display()))?;
    }
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text)
        .map_err(|e| format!("journal {}: cannot write {}: {e}", path.display(), tmp.display()))?;
    Ok(tmp)
}

/// Whether a journal can be written at `path`, tried before the first question (with the
/// temporary file a write uses, so an existing journal is left as it is).
pub fn check(path: &Path) -> Result<(), String> {
    let tmp = write_temporary(path, "")?;
    std::fs::remove_file(&tmp).map_err(|e| format!("journal {}: cannot remove {}: {e}", path.display(), tmp.display()))
}

/// A recorded answer with the question it was for (empty if the journal did not record it).
pub type Recorded = (String, Option<Answer>);

/// The journal and its answers.
pub fn read(path: &Path) -> Result<(Journal, Vec<Recorded>), String> {
    let text =
        std::fs::read_to_string(path).map_err(|e| format!("journal {}: {e} (nothing to resume)", path.display()))?;
    let journal: Journal = serde_json::from_str(&text).map_err(|e| format!("journal {}: {e}", path.display()))?;
    let answers = journal
        .answers
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let answer = match a.as_str() {
                "yes" => Some(Answer::Yes),
                "no" => Some(Answer::No),
                "skip" => None,
                other => {
                    return Err(format!(
                        "journal {}: answer {}: '{other}' is not yes, no or skip",
                        path.display(),
                        i + 1
                    ));
                }
            };
            Ok((journal.questions.get(i).cloned().unwrap_or_default(), answer))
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
        let engine = vec![("epsilon".to_string(), "0.03".to_string())];
        write(&path, "cases.json:7", 0, &engine, &t).unwrap();
        let (j, answers) = read(&path).unwrap();
        assert_eq!((j.case.as_str(), j.engine), ("cases.json:7", engine));
        assert_eq!(answers, vec![("q1".to_string(), Some(Answer::Yes)), ("q2".to_string(), None)]);
        std::fs::write(&path, r#"{"case": "", "scenario": 0, "answers": ["maybe"]}"#).unwrap();
        assert!(read(&path).unwrap_err().contains("'maybe'"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
