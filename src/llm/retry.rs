//! When and how long to wait before trying a request again: jittered exponential backoff, at
//! least what the server's `Retry-After` (or `x-ratelimit-reset-*`) asks, and longer steps for a
//! rate limit that gives no hint. Which failures are worth another try is the client's call
//! (timeouts, broken connections, 429 and 5xx); this module owns the waiting, through a `Sleep`
//! that tests replace so that no test waits on the wall clock.

use std::future::Future;
use std::pin::Pin;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use crate::rng::Rng;

/// A future that finishes after a duration. Production sleeps on tokio's timer; tests record the
/// durations asked for and return at once.
pub trait Sleep: Send + Sync {
    fn sleep(&self, d: Duration) -> Pin<Box<dyn Future<Output = ()> + Send>>;
}

pub struct TokioSleep;

impl Sleep for TokioSleep {
    fn sleep(&self, d: Duration) -> Pin<Box<dyn Future<Output = ()> + Send>> {
        Box::pin(tokio::time::sleep(d))
    }
}

/// Records every wait and does not wait: what a test asserts the spacing of retries with.
#[derive(Default)]
pub struct RecordedSleeps {
    waits: Mutex<Vec<Duration>>,
}

impl RecordedSleeps {
    pub fn waits(&self) -> Vec<Duration> {
        self.waits.lock().expect("no panic while holding the lock").clone()
    }
}

impl Sleep for RecordedSleeps {
    fn sleep(&self, d: Duration) -> Pin<Box<dyn Future<Output = ()> + Send>> {
        self.waits.lock().expect("no panic while holding the lock").push(d);
        Box::pin(std::future::ready(()))
    }
}

/// Exponential backoff with "equal jitter": the n-th wait is between half and all of
/// `base · 2^(n-1)` (capped at `cap`), so that clients that failed together do not retry together.
/// A rate limit without a hint steps from `rate_base` up to `rate_cap` instead: a quota that
/// refills per minute is not back after half a second.
#[derive(Clone)]
pub struct Backoff {
    pub base: Duration,
    pub cap: Duration,
    pub rate_base: Duration,
    pub rate_cap: Duration,
    rng: Arc<Mutex<Rng>>,
}

/// The first wait's ceiling after a 429 that says nothing of when to come back.
pub const RATE_LIMIT_BASE: Duration = Duration::from_secs(5);
pub const RATE_LIMIT_CAP: Duration = Duration::from_secs(60);

impl Backoff {
    pub fn new(base: Duration, cap: Duration, seed: u64) -> Backoff {
        Backoff {
            base,
            cap,
            rate_base: RATE_LIMIT_BASE,
            rate_cap: RATE_LIMIT_CAP,
            rng: Arc::new(Mutex::new(Rng::new(seed))),
        }
    }

    /// The same, with other steps for rate limits without a hint.
    pub fn with_rate_limits(self, base: Duration, cap: Duration) -> Backoff {
        Backoff { rate_base: base, rate_cap: cap, ..self }
    }

    /// Seeded from the clock and the process, so that two runs do not jitter alike.
    pub fn unseeded(base: Duration, cap: Duration) -> Backoff {
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
        Backoff::new(base, cap, nanos as u64 ^ u64::from(std::process::id()).rotate_left(32))
    }

    /// The wait after the `tries`-th failed try (1 for the first), never shorter than `retry_after`.
    pub fn delay(&self, tries: u32, retry_after: Option<Duration>) -> Duration {
        self.jittered(self.base, self.cap, tries, retry_after)
    }

    /// The wait after the `tries`-th 429 in a row that gave no `Retry-After`.
    pub fn rate_limited(&self, tries: u32) -> Duration {
        self.jittered(self.rate_base, self.rate_cap, tries, None)
    }

    fn jittered(&self, base: Duration, cap: Duration, tries: u32, at_least: Option<Duration>) -> Duration {
        let full = base.saturating_mul(1u32 << tries.saturating_sub(1).min(16)).min(cap);
        let u = self.rng.lock().expect("no panic while holding the lock").unit();
        let jittered = full / 2 + full.mul_f64(u / 2.0);
        at_least.map_or(jittered, |r| r.max(jittered))
    }
}

/// When the server says to come back: `Retry-After` in seconds (integer or decimal), OpenAI's
/// `retry-after-ms`, else the `x-ratelimit-reset-requests` / `-tokens` durations (`"1s"`,
/// `"6m0s"`, `"250ms"`): of those, the limit that is used up (`x-ratelimit-remaining-*: 0`), else
/// the later of the two. An HTTP date is not read: then the backoff alone decides.
pub fn retry_after(headers: &reqwest::header::HeaderMap) -> Option<Duration> {
    let text = |name: &str| headers.get(name)?.to_str().ok().map(str::trim);
    let number = |name: &str| text(name)?.parse::<f64>().ok().filter(|v| *v >= 0.0);
    let told = number("retry-after-ms")
        .map(|ms| ms / 1000.0)
        .or_else(|| number("retry-after"))
        .and_then(|s| Duration::try_from_secs_f64(s).ok());
    told.or_else(|| {
        let reset = |limit: &str| text(&format!("x-ratelimit-reset-{limit}")).and_then(go_duration);
        let used_up = |limit: &str| text(&format!("x-ratelimit-remaining-{limit}")) == Some("0");
        let limits = ["requests", "tokens"];
        let exhausted = limits.iter().filter(|l| used_up(l)).filter_map(|l| reset(l)).max();
        exhausted.or_else(|| limits.iter().filter_map(|l| reset(l)).max())
    })
}

/// A duration as OpenAI's rate-limit headers write it: `1h2m3.5s`, `6m0s`, `250ms`, or plain seconds.
fn go_duration(text: &str) -> Option<Duration> {
    if let Ok(secs) = text.parse::<f64>() {
        return Duration::try_from_secs_f64(secs).ok();
    }
    if text.is_empty() {
        return None;
    }
    let mut total = 0.0;
    let mut rest = text;
    while !rest.is_empty() {
        let digits = rest.find(|c: char| !(c.is_ascii_digit() || c == '.')).filter(|&n| n > 0)?;
        let value: f64 = rest[..digits].parse().ok()?;
        rest = &rest[digits..];
        let unit_len = rest.find(|c: char| c.is_ascii_digit() || c == '.').unwrap_or(rest.len());
        let scale = match &rest[..unit_len] {
            "h" => 3600.0,
            "m" => 60.0,
            "s" => 1.0,
            "ms" => 0.001,
            "us" | "µs" => 0.000_001,
            "ns" => 0.000_000_001,
            _ => return None,
        };
        total += value * scale;
        rest = &rest[unit_len..];
    }
    Duration::try_from_secs_f64(total).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn waits_grow_exponentially_within_their_jitter_and_respect_retry_after() {
        let b = Backoff::new(Duration::from_millis(500), Duration::from_secs(8), 7);
        for tries in 1..=8u32 {
            let full = (Duration::from_millis(500) * (1 << (tries - 1))).min(Duration::from_secs(8));
            for _ in 0..50 {
                let d = b.delay(tries, None);
                assert!(d >= full / 2 && d <= full, "try {tries}: {d:?}");
            }
        }
        assert!(b.delay(1, Some(Duration::from_secs(5))) >= Duration::from_secs(5));
        assert!(b.delay(40, None) <= Duration::from_secs(8));
    }

    #[test]
    fn retry_after_reads_seconds_and_milliseconds() {
        let mut h = reqwest::header::HeaderMap::new();
        assert_eq!(retry_after(&h), None);
        h.insert("retry-after", "2".parse().unwrap());
        assert_eq!(retry_after(&h), Some(Duration::from_secs(2)));
        h.insert("retry-after", "Wed, 21 Oct 2015 07:28:00 GMT".parse().unwrap());
        assert_eq!(retry_after(&h), None);
        h.insert("retry-after-ms", "1500".parse().unwrap());
        assert_eq!(retry_after(&h), Some(Duration::from_millis(1500)));
    }

    #[test]
    fn rate_limit_resets_are_read_preferring_the_used_up_limit() {
        let mut h = reqwest::header::HeaderMap::new();
        h.insert("x-ratelimit-reset-requests", "1m30s".parse().unwrap());
        h.insert("x-ratelimit-reset-tokens", "250ms".parse().unwrap());
        assert_eq!(retry_after(&h), Some(Duration::from_secs(90)), "neither used up: the later");
        h.insert("x-ratelimit-remaining-tokens", "0".parse().unwrap());
        assert_eq!(retry_after(&h), Some(Duration::from_millis(250)), "the tokens ran out");
        h.insert("retry-after", "7".parse().unwrap());
        assert_eq!(retry_after(&h), Some(Duration::from_secs(7)), "Retry-After comes first");
        assert_eq!(go_duration("1h2m3.5s"), Some(Duration::from_secs_f64(3723.5)));
        assert_eq!(go_duration("6m0s"), Some(Duration::from_secs(360)));
        assert_eq!(go_duration("20"), Some(Duration::from_secs(20)));
        for bad in ["", "s", "5x", "1.2.3s", "-1s"] {
            assert_eq!(go_duration(bad), None, "{bad}");
        }
    }

    #[test]
    fn a_rate_limit_without_a_hint_waits_longer_than_a_server_error() {
        let b = Backoff::new(Duration::from_millis(500), Duration::from_secs(8), 3);
        for tries in 1..=6u32 {
            let full = (RATE_LIMIT_BASE * (1 << (tries - 1))).min(RATE_LIMIT_CAP);
            let d = b.rate_limited(tries);
            assert!(d >= full / 2 && d <= full, "try {tries}: {d:?}");
            assert!(d > b.delay(tries, None));
        }
    }
}
