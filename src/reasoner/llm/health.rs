//! How a run's language model fared, in one line: what it cost in calls, what had to be repaired
//! (re-asks, retries, a less exact request form), and what the engine had to do in its place
//! (candidates dropped, categories completed, whole cases where it stood in, likelihoods and
//! rewards the model's answers could not give). `learn` and `bench` print it after the results,
//! and `bench` keeps it per method in `results.json`, so that a researcher sees a failing model in
//! the run itself, not only in the log.

use std::collections::BTreeSet;
use std::sync::atomic::{AtomicU64, Ordering};

use serde::Serialize;

/// What one reasoner's cases came to (they add up over a run's reasoners).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Health {
    pub calls: u64,
    pub retries: u64,
    pub cache_hits: u64,
    /// Answers sent back to the model with the problem, to be said again.
    pub reasks: u64,
    /// Cases whose candidates were all unusable: the engine's own were used.
    pub fallbacks: u64,
    /// The model's candidates dropped because they contradict the demonstrations.
    pub contradicted: u64,
    /// Free-text candidates dropped because the model gave no usable plan for them.
    pub unplannable: u64,
    /// Categories the engine filled in the model's candidates.
    pub completed: u64,
    /// Likelihoods the model's answers could not give, and so carried no evidence.
    pub likelihoods_unestimated: u64,
    /// Plan rewards under a free-text candidate the model's answers could not give (taken as ½).
    pub rewards_unestimated: u64,
    /// (said, true) pairs the model's P(yes) was calibrated on (`calibration`).
    pub calibration_pairs: u64,
    /// Parts of the request the server did not take, and what was sent instead.
    pub downgrades: BTreeSet<String>,
}

impl std::ops::AddAssign for Health {
    fn add_assign(&mut self, o: Health) {
        self.calls += o.calls;
        self.retries += o.retries;
        self.cache_hits += o.cache_hits;
        self.reasks += o.reasks;
        self.fallbacks += o.fallbacks;
        self.contradicted += o.contradicted;
        self.unplannable += o.unplannable;
        self.completed += o.completed;
        self.likelihoods_unestimated += o.likelihoods_unestimated;
        self.rewards_unestimated += o.rewards_unestimated;
        self.calibration_pairs += o.calibration_pairs;
        self.downgrades.extend(o.downgrades);
    }
}

impl std::fmt::Display for Health {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = |count: u64, what: &str| crate::words::count(count as usize, what);
        write!(
            f,
            "llm health: {} ({} from the cache), {}, {}; candidates: {} contradicting the demonstrations, {} without a plan, {} completed by the engine; {} where the engine stood in; {} and {} not estimated; P(yes) calibrated on {}",
            n(self.calls, "call"),
            self.cache_hits,
            n(self.retries, "retry"),
            n(self.reasks, "re-ask"),
            self.contradicted,
            self.unplannable,
            n(self.completed, "category"),
            n(self.fallbacks, "case"),
            n(self.likelihoods_unestimated, "likelihood"),
            n(self.rewards_unestimated, "reward"),
            n(self.calibration_pairs, "pair"),
        )?;
        if !self.downgrades.is_empty() {
            write!(f, "; {}", self.downgrades.iter().cloned().collect::<Vec<_>>().join(", "))?;
        }
        Ok(())
    }
}

/// The reasoner's own counts, as its roles run (the client counts the rest).
#[derive(Debug, Default)]
pub(crate) struct Tally {
    pub fallbacks: AtomicU64,
    pub contradicted: AtomicU64,
    pub unplannable: AtomicU64,
    pub completed: AtomicU64,
    pub likelihoods_unestimated: AtomicU64,
    pub rewards_unestimated: AtomicU64,
    pub calibration_pairs: AtomicU64,
}

impl Tally {
    pub fn add(counter: &AtomicU64, n: usize) {
        counter.fetch_add(n as u64, Ordering::Relaxed);
    }

    pub fn read(counter: &AtomicU64) -> u64 {
        counter.load(Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn healths_add_up_and_say_every_count() {
        let mut a = Health { calls: 3, reasks: 1, completed: 4, ..Health::default() };
        a += Health {
            calls: 2,
            cache_hits: 2,
            fallbacks: 1,
            likelihoods_unestimated: 2,
            downgrades: BTreeSet::from(["logprobs off".to_string()]),
            ..Health::default()
        };
        assert_eq!((a.calls, a.cache_hits, a.fallbacks, a.completed), (5, 2, 1, 4));
        let line = a.to_string();
        for words in [
            "5 calls (2 from the cache)",
            "1 re-ask",
            "4 categories completed",
            "1 case where the engine stood in",
            "2 likelihoods",
            "logprobs off",
        ] {
            assert!(line.contains(words), "{words}: {line}");
        }
    }
}
