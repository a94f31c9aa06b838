//! What can go wrong when asking a language model, as the operator should read it: each kind
//! says what failed and, where the operator can fix it, what to change (the key, the model name,
//! the URL, a config field). Messages quote at most a short excerpt of what the server or model
//! said, and never the API key: the client scrubs every server-derived text before it lands here.

use std::time::Duration;

use super::Role;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LlmError {
    /// The server could not be reached, the connection broke, or it failed (5xx) on every try.
    #[error("{role}: no usable answer from the language model at {url}: {detail}")]
    Transport { role: Role, url: String, detail: String },
    #[error("{role}: the language model at {url} did not answer within {} s ({})", after.as_secs_f64(), crate::words::count(*tries as usize, "try"))]
    Timeout { role: Role, url: String, after: Duration, tries: u32 },
    /// HTTP 429. `quota_exhausted`: the account has no credit left, and waiting will not help.
    #[error("{role}: {}", rate_limited_message(*quota_exhausted, *retry_after, *tries, detail))]
    RateLimited { role: Role, quota_exhausted: bool, retry_after: Option<Duration>, tries: u32, detail: String },
    /// The model answered, but not in a form the role can use, even after re-asking.
    #[error("{role}: the model's answer could not be used after {}: {problem}; it said: \"{excerpt}\"", crate::words::count(*asks as usize, "ask"))]
    InvalidOutput { role: Role, problem: String, excerpt: String, asks: u32 },
    /// The model declined (a refusal or a content filter).
    #[error("{role}: the model refused: {reason}")]
    Refused { role: Role, reason: String },
    /// Something the operator must change: the URL, the key, the model, a config field. `role`:
    /// the role whose request showed it (none for a config file or setting read before any request).
    #[error("{}{problem}; {fix}", role.map_or(String::new(), |r| format!("{r}: ")))]
    Configuration { role: Option<Role>, problem: String, fix: String },
    /// The caller cancelled the request (a key in the console, Ctrl-C) before it finished.
    #[error("{role}: cancelled")]
    Cancelled { role: Role },
}

/// The kinds, for callers that map them (the reasoner's error) or decide by kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    Transport,
    Timeout,
    RateLimited,
    InvalidOutput,
    Refused,
    Configuration,
    Cancelled,
}

impl LlmError {
    pub fn kind(&self) -> ErrorKind {
        match self {
            LlmError::Transport { .. } => ErrorKind::Transport,
            LlmError::Timeout { .. } => ErrorKind::Timeout,
            LlmError::RateLimited { .. } => ErrorKind::RateLimited,
            LlmError::InvalidOutput { .. } => ErrorKind::InvalidOutput,
            LlmError::Refused { .. } => ErrorKind::Refused,
            LlmError::Configuration { .. } => ErrorKind::Configuration,
            LlmError::Cancelled { .. } => ErrorKind::Cancelled,
        }
    }

    /// The role whose request failed (`None` for a configuration error, which is no one role's).
    pub fn role(&self) -> Option<Role> {
        match self {
            LlmError::Transport { role, .. }
            | LlmError::Timeout { role, .. }
            | LlmError::RateLimited { role, .. }
            | LlmError::InvalidOutput { role, .. }
            | LlmError::Refused { role, .. }
            | LlmError::Cancelled { role } => Some(*role),
            LlmError::Configuration { role, .. } => *role,
        }
    }

    pub(crate) fn configuration(problem: impl Into<String>, fix: impl Into<String>) -> LlmError {
        LlmError::Configuration { role: None, problem: problem.into(), fix: fix.into() }
    }

    /// The same error, said to be `role`'s where it is a configuration error of no role yet.
    pub(crate) fn of(self, role: Role) -> LlmError {
        match self {
            LlmError::Configuration { role: None, problem, fix } => {
                LlmError::Configuration { role: Some(role), problem, fix }
            }
            other => other,
        }
    }
}

fn rate_limited_message(quota_exhausted: bool, retry_after: Option<Duration>, tries: u32, detail: &str) -> String {
    if quota_exhausted {
        return format!(
            "the account's quota is used up (HTTP 429: {detail}); waiting will not help: add credit to the account or use another key"
        );
    }
    let wait = retry_after.map_or(String::new(), |d| format!(", and asks to wait {} s", d.as_secs_f64()));
    format!(
        "the server is rate limiting these requests (HTTP 429 after {}{wait}): wait and run again, or lower max_in_flight in the config file",
        crate::words::count(tries as usize, "try")
    )
}

/// At most `max` characters of `text` on one line, with `…` where it was cut: enough of a model's
/// or server's answer to recognise it in an error message.
pub fn excerpt(text: &str, max: usize) -> String {
    let flat = text.split_whitespace().collect::<Vec<_>>().join(" ");
    match flat.char_indices().nth(max) {
        Some((cut, _)) => format!("{}…", &flat[..cut]),
        None => flat,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn excerpts_are_short_single_lines_cut_at_a_character() {
        assert_eq!(excerpt("a\n  b\tc", 10), "a b c");
        assert_eq!(excerpt("ééééé", 3), "ééé…");
        assert_eq!(excerpt("", 3), "");
    }

    #[test]
    fn a_used_up_quota_is_said_plainly() {
        let e = LlmError::RateLimited {
            role: Role::Score,
            quota_exhausted: true,
            retry_after: None,
            tries: 1,
            detail: "insufficient_quota".into(),
        };
        let text = e.to_string();
        assert!(text.contains("quota is used up") && text.contains("add credit"), "{text}");
        let e = LlmError::RateLimited {
            role: Role::Score,
            quota_exhausted: false,
            retry_after: Some(Duration::from_secs(2)),
            tries: 3,
            detail: String::new(),
        };
        assert!(e.to_string().contains("after 3 tries, and asks to wait 2 s"), "{e}");
    }
}
