//! The people who answer the robot's questions: a person at the terminal, and simulated users
//! for benchmarks. A simulated user knows only the ground-truth preference and reads only the
//! question's text; it never sees the learner's candidates. `literal` is a simulated person with
//! a reading of the questions' words of its own.

pub mod literal;
pub mod llm;

use std::io::{BufRead, Write};

use crate::fridge::Home;
use crate::joined;
use crate::learner::Answer;
use crate::preference::Preference;
use crate::question::Query;
use crate::rng::Rng;

/// What a user says to a question: an answer, or nothing (skipped / not understood); or
/// [`Gone`] when they can no longer answer at all (their input ended), so nothing more is asked.
pub trait User {
    fn answer(&mut self, question: &str) -> Result<Option<Answer>, Gone>;
}

/// The user can no longer answer: their input ended or cannot be read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Gone;

/// Answers truthfully from the ground truth; questions it cannot read are skipped. With
/// `flip > 0` each answer is flipped with that probability (seeded).
pub struct SimulatedUser {
    truth: Preference,
    /// The objects the person owns: whether two attributes split a category depends on them.
    home: Home,
    flip: f64,
    rng: Rng,
}

impl SimulatedUser {
    /// A person who owns the objects of `catalog` (the run's catalog) and never slips.
    pub fn oracle(truth: Preference, home: &Home) -> SimulatedUser {
        SimulatedUser::noisy(truth, home, 0.0, 0)
    }

    pub fn noisy(truth: Preference, home: &Home, flip: f64, seed: u64) -> SimulatedUser {
        SimulatedUser { truth, home: home.clone(), flip, rng: Rng::new(seed) }
    }
}

impl SimulatedUser {
    /// The truthful answer to one question, or to each part of a joined one.
    fn truthful(&self, question: &str) -> Option<bool> {
        if let Some((mode, parts)) = joined::split(question) {
            let answers: Option<Vec<bool>> = parts.iter().map(|p| self.truthful(p)).collect();
            return answers.map(|a| joined::combine(mode, a));
        }
        Query::parse(&self.home, question).and_then(|q| q.truth_for(&self.home, &self.truth))
    }
}

impl User for SimulatedUser {
    fn answer(&mut self, question: &str) -> Result<Option<Answer>, Gone> {
        let Some(truthful) = self.truthful(question) else { return Ok(None) };
        let said = truthful != self.rng.chance(self.flip);
        Ok(Some(if said { Answer::Yes } else { Answer::No }))
    }
}

/// Answers every question by a fair coin: a user who tells the learner nothing.
pub struct CoinFlipUser(pub Rng);

impl User for CoinFlipUser {
    fn answer(&mut self, _question: &str) -> Result<Option<Answer>, Gone> {
        Ok(Some(if self.0.chance(0.5) { Answer::Yes } else { Answer::No }))
    }
}

/// A person at a terminal: prints the question, reads `y`, `n` or `s` (skip). The end of the
/// input (or an input that cannot be read) means the person is gone.
pub struct TerminalUser<R, W> {
    input: R,
    output: W,
}

impl<R: BufRead, W: Write> TerminalUser<R, W> {
    pub fn new(input: R, output: W) -> Self {
        TerminalUser { input, output }
    }
}

impl<R: BufRead, W: Write> User for TerminalUser<R, W> {
    fn answer(&mut self, question: &str) -> Result<Option<Answer>, Gone> {
        loop {
            let _ = write!(self.output, "{question} [y/n/s] ");
            let _ = self.output.flush();
            let mut line = String::new();
            match self.input.read_line(&mut line) {
                Ok(0) | Err(_) => {
                    // The prompt's line is ended, so what follows starts on a line of its own.
                    let _ = writeln!(self.output);
                    return Err(Gone);
                }
                Ok(_) => {}
            }
            match line.trim().to_lowercase().as_str() {
                "y" | "yes" => return Ok(Some(Answer::Yes)),
                "n" | "no" => return Ok(Some(Answer::No)),
                "s" | "skip" => return Ok(None),
                _ => {
                    let _ = writeln!(self.output, "please answer y (yes), n (no) or s (skip)");
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::testing::*;
    use crate::preference::Rule;

    #[test]
    fn oracle_answers_from_the_text_alone() {
        let home = Home::paper();
        let truth = Preference::single(FRUITS, Rule::Specific(TOP_LEFT));
        let mut user = SimulatedUser::oracle(truth, Home::paper());
        assert_eq!(user.answer("Do your fruits always go on the left side of top shelf?"), Ok(None));
        let q = Query::Within { category: FRUITS, region: crate::fridge::Region::Specific(TOP_LEFT) };
        assert_eq!(user.answer(&q.text(home)), Ok(Some(Answer::Yes)));
        assert_eq!(user.answer("What is your name?"), Ok(None));
    }

    #[test]
    fn terminal_user_reads_keys_and_reprompts() {
        let input = std::io::Cursor::new(b"maybe\ny\n".to_vec());
        let mut out = Vec::new();
        let mut user = TerminalUser::new(input, &mut out);
        assert_eq!(user.answer("Q?"), Ok(Some(Answer::Yes)));
        assert!(String::from_utf8(out).unwrap().contains("please answer"));
    }

    #[test]
    fn the_end_of_the_input_means_the_person_is_gone_not_a_skip() {
        let mut out = Vec::new();
        let mut user = TerminalUser::new(std::io::Cursor::new(b"s\nmaybe\n".to_vec()), &mut out);
        assert_eq!(user.answer("Q1?"), Ok(None));
        assert_eq!(user.answer("Q2?"), Err(Gone));
        assert_eq!(user.answer("Q3?"), Err(Gone));
    }
}
