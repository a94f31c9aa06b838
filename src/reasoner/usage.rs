//! What the reasoning roles cost: per role, the calls made, the prompt and completion tokens
//! (zero for the embedded engine) and the wall time spent. Every back end keeps a `Meter` and
//! reports it through `Reasoner::usage`; the faces print it and the benchmark writes it.

use std::collections::BTreeMap;
use std::fmt;
use std::sync::Mutex;
use std::time::Duration;

use serde::Serialize;

/// The reasoning roles of the paper, as the meter and errors name them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    Propose,
    Plan,
    Score,
    Questions,
    Likelihood,
    /// Reading a plain-language preference into the rule language.
    Read,
    /// A language model playing the person (the paper's simulated user).
    User,
}

impl Role {
    pub const ALL: [Role; 7] =
        [Role::Propose, Role::Plan, Role::Score, Role::Questions, Role::Likelihood, Role::Read, Role::User];

    pub fn name(self) -> &'static str {
        match self {
            Role::Propose => "propose",
            Role::Plan => "plan",
            Role::Score => "score",
            Role::Questions => "questions",
            Role::Likelihood => "likelihood",
            Role::Read => "read",
            Role::User => "user",
        }
    }
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One role's cost.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct RoleUsage {
    pub calls: u64,
    pub prompt_tokens: u64,
    pub completion_tokens: u64,
    pub seconds: f64,
}

impl RoleUsage {
    fn add(&mut self, other: &RoleUsage) {
        self.calls += other.calls;
        self.prompt_tokens += other.prompt_tokens;
        self.completion_tokens += other.completion_tokens;
        self.seconds += other.seconds;
    }
}

/// The cost of every role so far.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Usage {
    pub roles: BTreeMap<Role, RoleUsage>,
}

impl Usage {
    pub fn total(&self) -> RoleUsage {
        let mut t = RoleUsage::default();
        self.roles.values().for_each(|r| t.add(r));
        t
    }

    /// What was spent since `earlier` (a snapshot of the same meter).
    pub fn since(&self, earlier: &Usage) -> Usage {
        let mut out = self.clone();
        for (role, before) in &earlier.roles {
            if let Some(now) = out.roles.get_mut(role) {
                now.calls = now.calls.saturating_sub(before.calls);
                now.prompt_tokens = now.prompt_tokens.saturating_sub(before.prompt_tokens);
                now.completion_tokens = now.completion_tokens.saturating_sub(before.completion_tokens);
                now.seconds = (now.seconds - before.seconds).max(0.0);
            }
        }
        out.roles.retain(|_, r| r.calls > 0);
        out
    }

    pub fn merge(&mut self, other: &Usage) {
        for (role, r) in &other.roles {
            self.roles.entry(*role).or_default().add(r);
        }
    }
}

impl fmt::Display for Usage {
    /// One line: `propose 1 call, score 12 calls 0.3 ms, …` (tokens only when there are any).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = self
            .roles
            .iter()
            .filter(|(_, r)| r.calls > 0)
            .map(|(role, r)| {
                let tokens = r.prompt_tokens + r.completion_tokens;
                let tokens = if tokens > 0 { format!(", {tokens} tokens") } else { String::new() };
                format!("{role} {}{tokens}, {}", crate::words::count(r.calls as usize, "call"), seconds(r.seconds))
            })
            .collect();
        if parts.is_empty() { f.write_str("no calls") } else { f.write_str(&parts.join("; ")) }
    }
}

fn seconds(s: f64) -> String {
    if s < 1.0 { format!("{:.1} ms", s * 1000.0) } else { format!("{s:.1} s") }
}

/// A back end's running meter, shared by its concurrent calls.
#[derive(Debug, Default)]
pub struct Meter(Mutex<Usage>);

impl Meter {
    pub fn record(&self, role: Role, calls: u64, elapsed: Duration, prompt_tokens: u64, completion_tokens: u64) {
        let mut usage = self.0.lock().unwrap_or_else(|e| e.into_inner());
        let r = usage.roles.entry(role).or_default();
        r.calls += calls;
        r.prompt_tokens += prompt_tokens;
        r.completion_tokens += completion_tokens;
        r.seconds += elapsed.as_secs_f64();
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
        assert_eq!(spent.roles[&Role::Score].calls, 2);
        assert_eq!(spent.total().calls, 3);
        assert_eq!(spent.total().prompt_tokens, 100);
        let line = spent.to_string();
        assert!(line.contains("propose 1 call, 120 tokens") && line.contains("score 2 calls"), "{line}");
    }
}
