//! What reasoning costs, per role (the paper's roles, plus reading a sentence into the rule
//! language and role-playing the person): calls made, answers served from a cache, retries,
//! prompt and completion tokens (from a server's `usage`, or estimated from the text's length
//! when it sends none, and then marked), and time spent. Every back end reports it, the embedded
//! engine (no tokens) and the language model alike. Usages add up (`+`, `+=`, `sum`) and print
//! as a table, or as one line for a status bar.

use std::collections::BTreeMap;
use std::fmt;
use std::iter::Sum;
use std::ops::{Add, AddAssign};
use std::time::Duration;

/// What a reasoning call is for: the paper's roles, plus reading a sentence into the rule
/// language and role-playing the person (the simulated user). Usage is counted per role, an
/// LLM back end can give each role its own model, and an error names its role.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// Candidate preferences from the demonstrations.
    Propose,
    /// A semantic plan for a scenario under one preference.
    Plan,
    /// Whether each placement of a plan satisfies a preference.
    Score,
    /// Yes/no questions that tell two candidates apart.
    Questions,
    /// Would a person holding a preference answer yes.
    Likelihood,
    /// A preference sentence read into the rule language.
    Read,
    /// The simulated user: a person holding a preference answers a question.
    User,
    /// The paper's LLM baselines (`llm-qa`, `cand-llm-qa`): the interview's next question, and
    /// the preference the model settles on at its end.
    Interview,
}

impl Role {
    pub const ALL: [Role; 8] = [
        Role::Propose,
        Role::Plan,
        Role::Score,
        Role::Questions,
        Role::Likelihood,
        Role::Read,
        Role::User,
        Role::Interview,
    ];

    /// The name used in config files (`[roles.NAME]`), prompt file names, errors and reports.
    pub fn name(self) -> &'static str {
        match self {
            Role::Propose => "propose",
            Role::Plan => "plan",
            Role::Score => "score",
            Role::Questions => "questions",
            Role::Likelihood => "likelihood",
            Role::Read => "read",
            Role::User => "user",
            Role::Interview => "interview",
        }
    }
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct RoleUsage {
    /// Answers the server sent (a retry is another call).
    pub calls: u64,
    pub retries: u64,
    pub cache_hits: u64,
    pub prompt_tokens: u64,
    pub completion_tokens: u64,
    /// Calls whose tokens were estimated because the server reported none.
    pub estimated: u64,
    /// Time from sending each call to its answer, summed: calls in flight together overlap, so
    /// this can exceed the wall time that passed. Written in seconds.
    #[serde(rename = "seconds", serialize_with = "as_seconds")]
    pub time: Duration,
}

impl RoleUsage {
    pub fn tokens(&self) -> u64 {
        self.prompt_tokens + self.completion_tokens
    }
}

impl AddAssign for RoleUsage {
    fn add_assign(&mut self, o: RoleUsage) {
        self.calls += o.calls;
        self.retries += o.retries;
        self.cache_hits += o.cache_hits;
        self.prompt_tokens += o.prompt_tokens;
        self.completion_tokens += o.completion_tokens;
        self.estimated += o.estimated;
        self.time += o.time;
    }
}

/// Usage per role.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Usage {
    pub roles: BTreeMap<Role, RoleUsage>,
}

impl Usage {
    pub fn role(&self, role: Role) -> RoleUsage {
        self.roles.get(&role).copied().unwrap_or_default()
    }

    pub fn record(&mut self, role: Role, usage: RoleUsage) {
        *self.roles.entry(role).or_default() += usage;
    }

    /// What was spent since `earlier`, a snapshot of the same meter.
    pub fn since(&self, earlier: &Usage) -> Usage {
        let mut out = Usage::default();
        for (role, now) in &self.roles {
            let before = earlier.role(*role);
            let spent = RoleUsage {
                calls: now.calls.saturating_sub(before.calls),
                retries: now.retries.saturating_sub(before.retries),
                cache_hits: now.cache_hits.saturating_sub(before.cache_hits),
                prompt_tokens: now.prompt_tokens.saturating_sub(before.prompt_tokens),
                completion_tokens: now.completion_tokens.saturating_sub(before.completion_tokens),
                estimated: now.estimated.saturating_sub(before.estimated),
                time: now.time.saturating_sub(before.time),
            };
            if spent.calls + spent.cache_hits > 0 {
                out.record(*role, spent);
            }
        }
        out
    }

    /// One line, for a status bar: `propose 1 call, 320 tokens, 1.2 s; score 12 calls, 0.3 ms`.
    pub fn summary(&self) -> String {
        let parts: Vec<String> = self
            .roles
            .iter()
            .filter(|(_, r)| r.calls + r.cache_hits > 0)
            .map(|(role, r)| {
                let tokens = if r.tokens() > 0 { format!(", {} tokens", r.tokens()) } else { String::new() };
                let cached = if r.cache_hits > 0 { format!(" ({} cached)", r.cache_hits) } else { String::new() };
                let t = r.time.as_secs_f64();
                let time = if t < 1.0 { format!("{:.1} ms", t * 1000.0) } else { format!("{t:.1} s") };
                format!("{role} {}{cached}{tokens}, {time}", crate::words::count(r.calls as usize, "call"))
            })
            .collect();
        if parts.is_empty() { "no calls".into() } else { parts.join("; ") }
    }

    /// Every role together.
    pub fn total(&self) -> RoleUsage {
        self.roles.values().fold(RoleUsage::default(), |mut t, u| {
            t += *u;
            t
        })
    }
}

impl AddAssign for Usage {
    fn add_assign(&mut self, o: Usage) {
        for (role, u) in o.roles {
            self.record(role, u);
        }
    }
}

impl Add for Usage {
    type Output = Usage;
    fn add(mut self, o: Usage) -> Usage {
        self += o;
        self
    }
}

impl Sum for Usage {
    fn sum<I: Iterator<Item = Usage>>(iter: I) -> Usage {
        iter.fold(Usage::default(), Add::add)
    }
}

fn as_seconds<S: serde::Serializer>(d: &Duration, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_f64(d.as_secs_f64())
}

/// Tokens in a text when the server does not say: about four characters a token for English
/// (the rule of thumb OpenAI gives), at least one for a non-empty text.
pub fn estimate_tokens(text: &str) -> u64 {
    let chars = text.chars().count() as u64;
    chars.div_ceil(4)
}

impl fmt::Display for Usage {
    /// One line per role that was used, then the total; `~` marks estimated token counts.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{:<11} {:>6} {:>6} {:>7} {:>10} {:>10} {:>9}",
            "role", "calls", "cached", "retries", "prompt", "completion", "time s"
        )?;
        let line = |f: &mut fmt::Formatter<'_>, name: &str, u: &RoleUsage| {
            let mark = if u.estimated > 0 { "~" } else { "" };
            writeln!(
                f,
                "{name:<11} {:>6} {:>6} {:>7} {:>10} {:>10} {:>9.1}",
                u.calls,
                u.cache_hits,
                u.retries,
                format!("{mark}{}", u.prompt_tokens),
                format!("{mark}{}", u.completion_tokens),
                u.time.as_secs_f64()
            )
        };
        for (role, u) in &self.roles {
            line(f, role.name(), u)?;
        }
        line(f, "total", &self.total())?;
        if self.total().estimated > 0 {
            writeln!(f, "~ estimated: the server reported no token counts for some calls")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn some(calls: u64, tokens: u64, estimated: u64) -> RoleUsage {
        RoleUsage {
            calls,
            prompt_tokens: tokens,
            completion_tokens: 1,
            estimated,
            time: Duration::from_millis(500),
            ..RoleUsage::default()
        }
    }

    #[test]
    fn usages_sum_per_role_and_in_total() {
        let mut a = Usage::default();
        a.record(Role::Score, some(2, 100, 0));
        let mut b = Usage::default();
        b.record(Role::Score, some(1, 10, 0));
        b.record(Role::Propose, some(1, 1000, 1));
        let s: Usage = [a.clone(), b.clone()].into_iter().sum();
        assert_eq!(s.role(Role::Score).calls, 3);
        assert_eq!(s.role(Role::Score).prompt_tokens, 110);
        assert_eq!(s.role(Role::Plan), RoleUsage::default());
        assert_eq!(s.total().calls, 4);
        assert_eq!(s.total().tokens(), 1113);
        assert_eq!(s.total().time, Duration::from_millis(1500));
        assert_eq!(a + b, s);
    }

    #[test]
    fn the_table_marks_estimates() {
        let mut u = Usage::default();
        u.record(Role::Propose, some(1, 1000, 1));
        u.record(Role::Score, some(2, 100, 0));
        let text = u.to_string();
        assert!(text.lines().any(|l| l.starts_with("propose") && l.contains("~1000")), "{text}");
        assert!(text.lines().any(|l| l.starts_with("score") && l.contains(" 100 ")), "{text}");
        assert!(text.lines().any(|l| l.starts_with("total") && l.contains(" 3 ")), "{text}");
        assert!(text.contains("~ estimated"), "{text}");
        assert_eq!(estimate_tokens("abcdefgh"), 2);
        assert_eq!(estimate_tokens("abc"), 1);
        assert_eq!(estimate_tokens(""), 0);
    }
}
