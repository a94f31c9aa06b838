//! A back end's running meter: the calls each role made, shared by its concurrent calls, and
//! reported through `Reasoner::usage` (the types are `crate::usage`'s, shared with the language
//! model client).

use std::sync::Mutex;
use std::time::Duration;

pub use crate::usage::{Role, RoleUsage, Usage};

#[derive(Debug, Default)]
pub struct Meter(Mutex<Usage>);

impl Meter {
    /// `calls` answers given by `role` in `elapsed`, with the tokens they took (none for the
    /// embedded engine).
    pub fn record(&self, role: Role, calls: u64, elapsed: Duration, prompt_tokens: u64, completion_tokens: u64) {
        let mut usage = self.0.lock().unwrap_or_else(|e| e.into_inner());
        usage
            .record(role, RoleUsage { calls, prompt_tokens, completion_tokens, time: elapsed, ..RoleUsage::default() });
    }

    pub fn snapshot(&self) -> Usage {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
}

/// A copy starts its own count: a cloned reasoner is a new back end.
impl Clone for Meter {
    fn clone(&self) -> Meter {
        Meter::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_meter_counts_per_role_and_reports_what_was_spent_since_a_snapshot() {
        let m = Meter::default();
        m.record(Role::Score, 3, Duration::from_millis(2), 0, 0);
        let before = m.snapshot();
        m.record(Role::Score, 2, Duration::from_millis(1), 0, 0);
        m.record(Role::Propose, 1, Duration::from_millis(5), 100, 20);
        let spent = m.snapshot().since(&before);
        assert_eq!(spent.role(Role::Score).calls, 2);
        assert_eq!(spent.total().calls, 3);
        assert_eq!(spent.total().prompt_tokens, 100);
        let line = spent.summary();
        assert!(line.contains("propose 1 call, 120 tokens") && line.contains("score 2 calls"), "{line}");
    }
}
