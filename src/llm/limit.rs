//! A bound on requests in flight, and a way to stop them. The client takes a permit for each
//! HTTP request (not for the waits between retries), so callers can start as many calls at once
//! as they like (`join_all`, spawned tasks, a dependency graph) and at most `max` are ever sent
//! together. Cancelling the token ends every waiting and running request with
//! `LlmError::Cancelled`, and the dropped request closes its connection; dropping a call's future
//! does the same for that call alone.

use std::future::Future;
use std::sync::Arc;

use tokio::sync::Semaphore;
pub use tokio_util::sync::CancellationToken;

use super::{LlmError, Role};

#[derive(Clone, Debug)]
pub struct Limiter {
    permits: Arc<Semaphore>,
    max: usize,
    cancel: CancellationToken,
}

impl Limiter {
    pub fn new(max: usize) -> Limiter {
        let max = max.max(1);
        Limiter { permits: Arc::new(Semaphore::new(max)), max, cancel: CancellationToken::new() }
    }

    /// The same bound, stopped by another token: one per piece of work that can be cancelled on
    /// its own (a preparation, a question), while the bound stays shared.
    pub fn with_token(&self, cancel: CancellationToken) -> Limiter {
        Limiter { cancel, ..self.clone() }
    }

    pub fn token(&self) -> &CancellationToken {
        &self.cancel
    }

    pub fn cancel(&self) {
        self.cancel.cancel();
    }

    pub fn max(&self) -> usize {
        self.max
    }

    /// Requests holding a permit now.
    pub fn in_flight(&self) -> usize {
        self.max - self.permits.available_permits()
    }

    /// Runs `work` once a permit is free, unless cancelled first or meanwhile.
    pub async fn run<T>(&self, role: Role, work: impl Future<Output = Result<T, LlmError>>) -> Result<T, LlmError> {
        let permit = tokio::select! {
            biased;
            _ = self.cancel.cancelled() => return Err(LlmError::Cancelled { role }),
            permit = self.permits.acquire() => permit.expect("the semaphore is never closed"),
        };
        let result = self.unless_cancelled(role, work).await;
        drop(permit);
        result
    }

    /// Runs `work` without a permit (a wait between retries), unless cancelled.
    pub async fn unless_cancelled<T>(
        &self,
        role: Role,
        work: impl Future<Output = Result<T, LlmError>>,
    ) -> Result<T, LlmError> {
        tokio::select! {
            biased;
            _ = self.cancel.cancelled() => Err(LlmError::Cancelled { role }),
            result = work => result,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[tokio::test(start_paused = true)]
    async fn no_more_than_max_run_at_once_and_cancelling_stops_the_rest() {
        let limiter = Limiter::new(3);
        let now = Arc::new(AtomicUsize::new(0));
        let peak = Arc::new(AtomicUsize::new(0));
        let work = |i: u64| {
            let (now, peak, limiter) = (now.clone(), peak.clone(), limiter.clone());
            async move {
                limiter
                    .run(Role::Score, async {
                        let n = now.fetch_add(1, Ordering::SeqCst) + 1;
                        peak.fetch_max(n, Ordering::SeqCst);
                        tokio::time::sleep(std::time::Duration::from_millis(10 + i)).await;
                        now.fetch_sub(1, Ordering::SeqCst);
                        Ok(i)
                    })
                    .await
            }
        };
        let done = futures::future::join_all((0..10).map(work)).await;
        assert!(done.iter().all(Result::is_ok));
        assert_eq!(peak.load(Ordering::SeqCst), 3);

        let slow = tokio::spawn(work(10_000));
        tokio::task::yield_now().await;
        assert_eq!(limiter.in_flight(), 1);
        limiter.cancel();
        assert_eq!(slow.await.unwrap(), Err(LlmError::Cancelled { role: Role::Score }));
        assert_eq!(limiter.in_flight(), 0);
        let fresh = limiter.with_token(CancellationToken::new());
        assert_eq!(fresh.run(Role::Plan, async { Ok(1) }).await, Ok(1));
        assert!(limiter.run(Role::Plan, async { Ok(1) }).await.is_err());
    }
}
