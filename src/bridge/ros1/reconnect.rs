//! The peer's link to the robot, kept up by itself: the connection lives behind a lock; a call
//! through it that fails (the robot's node or the master went away) drops it, and the next call
//! makes a new one, as does a task of its own that tries again with a backoff while the link is
//! down and notices a server gone silent while it is up. `LinkWatch` says which it is, for health.

use std::sync::{Arc, Weak};
use std::time::Duration;

use super::connection::{Connection, Target};
use crate::bridge::robot_link::LinkWatch;

/// The first wait before the link is tried again, doubled after each failed try up to `MAX_BACKOFF`.
const FIRST_BACKOFF: Duration = Duration::from_millis(250);
const MAX_BACKOFF: Duration = Duration::from_secs(5);

pub(super) struct Linked {
    pub target: Target,
    /// The connection, None while the link is down; held while a connection is being made, so
    /// that one is made at a time.
    current: tokio::sync::Mutex<Option<Arc<Connection>>>,
    pub state: LinkWatch,
}

impl Linked {
    /// The link to `target`, made once now (its error says what is missing), then kept up.
    pub async fn open(target: Target) -> Result<Arc<Linked>, String> {
        let first = Connection::open(&target).await?;
        let current = tokio::sync::Mutex::new(Some(Arc::new(first)));
        let linked = Arc::new(Linked { target, current, state: LinkWatch::up() });
        tokio::spawn(keep_up(Arc::downgrade(&linked)));
        Ok(linked)
    }

    /// The connection, made again first if the link is down (one try; its error says why and
    /// which try it was).
    pub async fn get(&self) -> Result<Arc<Connection>, String> {
        let mut current = self.current.lock().await;
        if let Some(c) = &*current {
            return Ok(c.clone());
        }
        let attempt = self.state.trying();
        match Connection::open(&self.target).await {
            Ok(c) => {
                let c = Arc::new(c);
                *current = Some(c.clone());
                self.state.set_up();
                tracing::info!("the link to the robot {} is up again (try {attempt})", self.target.ns);
                Ok(c)
            }
            Err(e) => {
                self.state.try_failed(&e);
                Err(format!("the link to the robot is down (reconnecting, try {attempt}): {e}"))
            }
        }
    }

    /// A call through `conn` failed for `reason`: the link is down, unless another connection
    /// has replaced that one already.
    pub async fn lost(&self, conn: &Arc<Connection>, reason: &str) {
        let mut current = self.current.lock().await;
        if current.as_ref().is_some_and(|c| Arc::ptr_eq(c, conn)) {
            *current = None;
            self.state.lost(reason);
            tracing::warn!("the link to the robot {} is down: {reason}", self.target.ns);
        }
    }

    /// The connection if the link is up, without waiting for a try under way.
    fn up(&self) -> Option<Arc<Connection>> {
        self.current.try_lock().ok().and_then(|c| c.clone())
    }
}

/// While the link lives: tries it again with a backoff while it is down, and drops it when its
/// action server went silent while it was up.
async fn keep_up(linked: Weak<Linked>) {
    let mut backoff = FIRST_BACKOFF;
    loop {
        tokio::time::sleep(backoff).await;
        let Some(linked) = linked.upgrade() else { return };
        if linked.state.get().is_up() {
            backoff = FIRST_BACKOFF;
            if let Some(conn) = linked.up()
                && let Some(why) = conn.action.gone()
            {
                linked.lost(&conn, &why).await;
            }
        } else if linked.get().await.is_ok() {
            backoff = FIRST_BACKOFF;
        } else {
            backoff = (backoff * 2).min(MAX_BACKOFF);
        }
    }
}
