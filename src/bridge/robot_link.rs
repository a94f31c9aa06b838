//! The state of a bridge's link to its robot, as `GET /v1/health` reports it: up, down (why, and
//! since when) or reconnecting (which try). `LinkWatch` is where a robot keeps it as it changes;
//! the simulator's link is always up. Owns the states and their words, not how a robot connects.

use std::sync::{Mutex, MutexGuard};
use std::time::SystemTime;

use serde::{Deserialize, Serialize};

/// The link to the robot now. `since` is when it went down (RFC 3339, UTC).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "state", rename_all = "snake_case")]
pub enum LinkState {
    Up,
    /// Lost, and not tried again yet.
    Down {
        reason: String,
        since: String,
    },
    /// Lost, and being tried again: `attempt` counts the tries since it went down, from 1.
    Reconnecting {
        attempt: u32,
        reason: String,
        since: String,
    },
}

impl LinkState {
    /// In words: `up`, `down since …: why`, `reconnecting (try N) since …: why`.
    pub fn summary(&self) -> String {
        match self {
            LinkState::Up => "up".into(),
            LinkState::Down { reason, since } => format!("down since {since}: {reason}"),
            LinkState::Reconnecting { attempt, reason, since } => {
                format!("reconnecting (try {attempt}) since {since}: {reason}")
            }
        }
    }

    pub fn is_up(&self) -> bool {
        matches!(self, LinkState::Up)
    }
}

/// A link's state as it changes, shared by whoever connects and whoever reports.
#[derive(Debug)]
pub struct LinkWatch {
    state: Mutex<LinkState>,
}

impl LinkWatch {
    /// A link just made.
    pub fn up() -> LinkWatch {
        LinkWatch { state: Mutex::new(LinkState::Up) }
    }

    /// A link that has not been made yet: down since now, for `reason`.
    pub fn down(reason: &str) -> LinkWatch {
        LinkWatch { state: Mutex::new(LinkState::Down { reason: reason.into(), since: rfc3339(SystemTime::now()) }) }
    }

    fn lock(&self) -> MutexGuard<'_, LinkState> {
        // Every change is one assignment: a panic elsewhere leaves a whole state.
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    pub fn get(&self) -> LinkState {
        self.lock().clone()
    }

    pub fn set_up(&self) {
        *self.lock() = LinkState::Up;
    }

    /// The link was lost for `reason` (a link already down keeps when it went down).
    pub fn lost(&self, reason: &str) {
        let mut state = self.lock();
        let since = match &*state {
            LinkState::Up => rfc3339(SystemTime::now()),
            LinkState::Down { since, .. } | LinkState::Reconnecting { since, .. } => since.clone(),
        };
        *state = LinkState::Down { reason: reason.into(), since };
    }

    /// A new try begins; its number. A link that is up is left up (and counts as try 1).
    pub fn trying(&self) -> u32 {
        let mut state = self.lock();
        let (attempt, reason, since) = match &*state {
            LinkState::Up => return 1,
            LinkState::Down { reason, since } => (1, reason.clone(), since.clone()),
            LinkState::Reconnecting { attempt, reason, since } => (attempt + 1, reason.clone(), since.clone()),
        };
        *state = LinkState::Reconnecting { attempt, reason, since };
        attempt
    }

    /// The try under way failed for `reason`; the link stays reconnecting, with that reason.
    pub fn try_failed(&self, reason: &str) {
        if let LinkState::Reconnecting { reason: why, .. } = &mut *self.lock() {
            *why = reason.into();
        }
    }
}

/// `t` as an RFC 3339 timestamp in UTC, to the second (`1970-01-01T00:00:00Z` before the epoch).
pub fn rfc3339(t: SystemTime) -> String {
    let secs = t.duration_since(SystemTime::UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let (days, rest) = (secs / 86_400, secs % 86_400);
    let (year, month, day) = civil(days);
    format!("{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z", rest / 3600, rest % 3600 / 60, rest % 60)
}

/// The Gregorian (year, month, day) of `days` after 1970-01-01: the days are counted in 400-year
/// eras of 146 097 days, each from 1 March, so that a leap day ends its year.
fn civil(days: u64) -> (u64, u64, u64) {
    let z = days + 719_468; // days since 0000-03-01
    let era = z / 146_097;
    let day_of_era = z % 146_097;
    let year_of_era = (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let month_from_march = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * month_from_march + 2) / 5 + 1;
    let month = if month_from_march < 10 { month_from_march + 3 } else { month_from_march - 9 };
    let year = year_of_era + era * 400 + u64::from(month <= 2);
    (year, month, day)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn timestamps_are_rfc3339_utc() {
        let at = |s: u64| rfc3339(SystemTime::UNIX_EPOCH + Duration::from_secs(s));
        assert_eq!(at(0), "1970-01-01T00:00:00Z");
        assert_eq!(at(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(at(951_868_799), "2000-02-29T23:59:59Z");
        assert_eq!(at(1_798_761_600), "2027-01-01T00:00:00Z");
    }

    #[test]
    fn a_link_goes_down_reconnects_and_keeps_when_it_went_down() {
        let link = LinkWatch::down("not connected yet");
        assert!(matches!(link.get(), LinkState::Down { .. }));
        assert_eq!(link.trying(), 1);
        link.try_failed("connection refused");
        assert_eq!(link.trying(), 2);
        let LinkState::Reconnecting { attempt, reason, since } = link.get() else { panic!("{:?}", link.get()) };
        assert_eq!((attempt, reason.as_str()), (2, "connection refused"));
        assert!(link.get().summary().starts_with("reconnecting (try 2) since "), "{}", link.get().summary());
        link.set_up();
        assert_eq!(link.get().summary(), "up");
        link.lost("broken pipe");
        let LinkState::Down { reason, since: later } = link.get() else { panic!("{:?}", link.get()) };
        assert_eq!(reason, "broken pipe");
        assert!(later >= since);
        link.lost("still broken");
        assert!(matches!(link.get(), LinkState::Down { since, .. } if since == later));
    }
}
