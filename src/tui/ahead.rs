//! Answers waiting for their questions: those the operator typed while the engine was still
//! working, and those read back from the journal on `--resume`. Both are given, in order, as the
//! questions come; what cannot be given is said, never dropped silently. Knows nothing of the
//! screen or the engine.

use std::collections::VecDeque;

use crate::learner::Answer;

/// One waiting answer.
#[derive(Clone, Debug, PartialEq)]
struct Waiting {
    answer: Option<Answer>,
    /// The question the journal recorded it for (empty when an old journal did not record it);
    /// `None` when it was typed ahead.
    recorded: Option<String>,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Ahead {
    queue: VecDeque<Waiting>,
}

impl Ahead {
    /// Answers from the journal, each with the question it was for, to be replayed first.
    pub fn replay(&mut self, answers: impl IntoIterator<Item = (String, Option<Answer>)>) {
        self.queue.extend(answers.into_iter().map(|(q, answer)| Waiting { answer, recorded: Some(q) }));
    }

    /// An answer typed before its question was on screen.
    pub fn type_ahead(&mut self, answer: Option<Answer>) {
        self.queue.push_back(Waiting { answer, recorded: None });
    }

    /// Takes back the last answer typed ahead, if it has not been given yet.
    pub fn take_back(&mut self) -> Option<Option<Answer>> {
        match self.queue.back() {
            Some(w) if w.recorded.is_none() => self.queue.pop_back().map(|w| w.answer),
            _ => None,
        }
    }

    /// How many answers wait.
    pub fn len(&self) -> usize {
        self.queue.len()
    }

    pub fn is_empty(&self) -> bool {
        self.queue.is_empty()
    }

    /// Whether answers from the journal are still to be replayed (the journal must not be
    /// rewritten until they are).
    pub fn replaying(&self) -> bool {
        self.queue.iter().any(|w| w.recorded.is_some())
    }

    /// Whether the last waiting answer was typed ahead (and so can be taken back).
    pub fn typed_last(&self) -> bool {
        self.queue.back().is_some_and(|w| w.recorded.is_none())
    }

    /// The answer for the question `asked`, if one waits. A journal answer recorded for another
    /// question stops the replay: everything waiting is dropped, and `Err` says what.
    pub fn next_for(&mut self, asked: &str) -> Result<Option<Option<Answer>>, Vec<String>> {
        match self.queue.front() {
            None => Ok(None),
            Some(Waiting { recorded: Some(q), .. }) if !q.is_empty() && q != asked => {
                let why = format!("the journal's next question was \"{q}\", the engine now asks \"{asked}\"");
                Err(self.drop_all(&why))
            }
            Some(_) => Ok(self.queue.pop_front().map(|w| w.answer)),
        }
    }

    /// Drops every waiting answer, with a line for the log per kind saying how many and `why`.
    pub fn drop_all(&mut self, why: &str) -> Vec<String> {
        let replayed = self.queue.iter().filter(|w| w.recorded.is_some()).count();
        let typed = self.queue.len() - replayed;
        self.queue.clear();
        let mut lines = Vec::new();
        if replayed > 0 {
            lines.push(format!("warning: resume stopped: {why}; {replayed} answers not replayed"));
        }
        if typed > 0 {
            lines.push(format!("warning: {typed} answers typed ahead were not used: {why}"));
        }
        lines
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn journal_answers_come_first_then_typed_ones_and_a_different_question_stops_the_replay() {
        let mut ahead = Ahead::default();
        ahead.replay([("q1".to_string(), Some(Answer::Yes)), ("q2".to_string(), None)]);
        ahead.type_ahead(Some(Answer::No));
        assert!(ahead.replaying() && ahead.typed_last());
        assert_eq!(ahead.next_for("q1"), Ok(Some(Some(Answer::Yes))));
        let said = ahead.next_for("q3").unwrap_err();
        assert_eq!(said.len(), 2, "{said:?}");
        assert!(said[0].contains("1 answers not replayed") && said[1].contains("1 answers typed ahead"));
        assert!(ahead.is_empty());
        ahead.type_ahead(None);
        assert_eq!(ahead.take_back(), Some(None));
        assert_eq!(ahead.next_for("q4"), Ok(None));
    }
}
