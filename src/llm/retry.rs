//! When and how long to wait before trying a request again: jittered exponential backoff, at
//! least what the server's `Retry-After` asks. Which failures are worth another try is the
//! client's call (timeouts, 429 and 5xx only); this module owns the waiting, through a `Sleep`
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
#[derive(Clone)]
pub struct Backoff {
    pub base: Duration,
    pub cap: Duration,
    rng: Arc<Mutex<Rng>>,
}

impl Backoff {
    pub fn new(base: Duration, cap: Duration, seed: u64) -> Backoff {
        Backoff { base, cap, rng: Arc::new(Mutex::new(Rng::new(seed))) }
    }

    /// Seeded from the clock and the process, so that two runs do not jitter alike.
    pub fn unseeded(base: Duration, cap: Duration) -> Backoff {
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
        Backoff::new(base, cap, nanos as u64 ^ u64::from(std::process::id()).rotate_left(32))
    }

    /// The wait after the `tries`-th failed try (1 for the first), never shorter than `retry_after`.
    pub fn delay(&self, tries: u32, retry_after: Option<Duration>) -> Duration {
        let full = self.base.saturating_mul(1u32 << tries.saturating_sub(1).min(16)).min(self.cap);
        let u = self.rng.lock().expect("no panic while holding the lock").unit();
        let jittered = full / 2 + full.mul_f64(u / 2.0);
        retry_after.map_or(jittered, |r| r.max(jittered))
    }
}

/// `Retry-After` in seconds (integer or decimal), or OpenAI's `retry-after-ms`. An HTTP date is
/// not read: then the backoff alone decides.
pub fn retry_after(headers: &reqwest::header::HeaderMap) -> Option<Duration> {
    let number = |name: &str| headers.get(name)?.to_str().ok()?.trim().parse::<f64>().ok().filter(|v| *v >= 0.0);
    number("retry-after-ms")
        .map(|ms| ms / 1000.0)
        .or_else(|| number("retry-after"))
        .and_then(|s| Duration::try_from_secs_f64(s).ok())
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
}
