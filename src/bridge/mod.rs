//! The robot bridge: how an accepted plan reaches a robot, and how the robot's progress and the
//! world it sees come back. `RobotBridge` is the one interface the console drives (submit a plan,
//! stream its events, cancel, emergency-stop, read the world); protocol v1
//! (`docs/bridge.openapi.yaml`) carries it over HTTP with server-sent events.
//!
//! Implementations: `plans::Executor` keeps the plans (ids, states, events, cancel, e-stop, the
//! world's revision) over any `plans::Robot` — the simulator (`sim`) or the ROS 1 peer (`ros1`);
//! `server` serves any bridge over HTTP; `client` is the HTTP bridge the console uses for a
//! remote robot. Places are the home's layout's, by name; poses come from the 3D fridge model,
//! which gives each place its box (`pose`). This is a face: it calls down into the world model
//! and the fridge, and nothing below it imports it.

pub mod bench;
pub mod client;
pub mod command;
pub mod journal;
pub mod link;
pub mod plans;
pub mod pose;
#[cfg(feature = "ros1")]
pub mod ros1;
pub mod server;
pub mod sim;
pub mod sse;

use futures::future::BoxFuture;
use futures::stream::BoxStream;
use serde::{Deserialize, Serialize};

/// The protocol's version, as the paths (`/v1/...`) and `capabilities` name it.
pub const PROTOCOL: &str = "1";
/// Where `apricot bridge serve` listens unless told otherwise.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";
/// The environment variable that holds the bearer token, for the server and its clients.
pub const TOKEN_VAR: &str = "APRICOT_BRIDGE_TOKEN";
/// Where an object waiting to be put away is, in `WorldObject::location`.
pub const COUNTER: &str = "counter";
/// The one kind of action protocol v1 knows.
pub const PICK_AND_PLACE: &str = "pick_and_place";
/// How far (metres, on each axis) a pose the robot reports may be from another and still be
/// the same, unless the robot says otherwise (`Capabilities::pose_tolerance`): real perception
/// reports an object a few millimetres off after every place.
pub const DEFAULT_POSE_TOLERANCE: f64 = 0.03;

/// A point in the fridge's frame, in metres (see `world::fridge3d`): for an object, its foot, the
/// centre of its bottom face.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// One object the robot sees: in the fridge (a place's name and its pose) or on the counter
/// (`location` is `counter`, no pose).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorldObject {
    pub name: String,
    pub location: String,
    #[serde(default)]
    pub pose: Option<Pose>,
}

/// The world as the robot sees it now; `revision` grows whenever what it sees changes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorldView {
    pub revision: u64,
    pub objects: Vec<WorldObject>,
}

/// One action of a plan: take `object` from the counter and put it at `pose` on `location`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanAction {
    pub kind: String,
    pub object: String,
    pub location: String,
    pub pose: Pose,
}

/// A plan as the client sends it: its own id (sending the same id again never runs it twice) and
/// the world revision it was made for.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanRequest {
    pub id: String,
    pub world_revision: u64,
    pub actions: Vec<PlanAction>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanState {
    Queued,
    Running,
    Succeeded,
    Failed,
    Cancelled,
    /// It was running when the bridge stopped (a crash, a restart): the bridge, started again
    /// on its state folder, ended it without running any more of it.
    Aborted,
}

impl PlanState {
    pub fn finished(self) -> bool {
        matches!(self, PlanState::Succeeded | PlanState::Failed | PlanState::Cancelled | PlanState::Aborted)
    }

    pub fn name(self) -> &'static str {
        match self {
            PlanState::Queued => "queued",
            PlanState::Running => "running",
            PlanState::Succeeded => "succeeded",
            PlanState::Failed => "failed",
            PlanState::Cancelled => "cancelled",
            PlanState::Aborted => "aborted",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionState {
    Pending,
    Running,
    Succeeded,
    Failed,
    /// The plan ended (cancelled, stopped, or an earlier action failed) before it started.
    NotRun,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActionStatus {
    pub object: String,
    pub location: String,
    pub state: ActionState,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// A plan's state and each of its actions'.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanStatus {
    pub id: String,
    pub state: PlanState,
    pub world_revision: u64,
    pub actions: Vec<ActionStatus>,
    /// Why a plan ended other than by succeeding (`cancelled`, `estop`, `world-changed`,
    /// `action-failed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// Why the robot could not take an action, in a word a program can act on (`not-on-counter`,
/// `no-room`, `grasp-failed`, `dropped`, `unknown-object`, `bad-location`, `bad-pose`,
/// `robot-error`) and in words for the operator.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    pub reason: String,
    pub message: String,
}

impl Failure {
    pub fn new(reason: &str, message: impl Into<String>) -> Failure {
        Failure { reason: reason.into(), message: message.into() }
    }
}

/// What happened, in the order it happened; `id` counts a plan's events from 1, so that a stream
/// resumed after event n (`Last-Event-ID: n`) starts at n + 1.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Event {
    pub id: u64,
    pub plan: String,
    #[serde(flatten)]
    pub kind: EventKind,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum EventKind {
    ActionStarted {
        action: usize,
        object: String,
    },
    ActionSucceeded {
        action: usize,
        object: String,
    },
    ActionFailed {
        action: usize,
        object: String,
        #[serde(flatten)]
        failure: Failure,
    },
    /// What the robot sees changed: by its own action, or by someone else (`changes` says what,
    /// `by_robot` whether the plan's own action explains all of it).
    WorldChanged {
        world_revision: u64,
        changes: Vec<String>,
        by_robot: bool,
    },
    PlanFinished {
        state: PlanState,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        reason: Option<String>,
    },
}

impl EventKind {
    /// The SSE `event:` name.
    pub fn name(&self) -> &'static str {
        match self {
            EventKind::ActionStarted { .. } => "action_started",
            EventKind::ActionSucceeded { .. } => "action_succeeded",
            EventKind::ActionFailed { .. } => "action_failed",
            EventKind::WorldChanged { .. } => "world_changed",
            EventKind::PlanFinished { .. } => "plan_finished",
        }
    }
}

/// Whether a robot behind a connection (the ROS 1 peer) can be reached: `up`, or `down` while
/// the peer tries to connect again.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LinkState {
    Up,
    Down,
}

/// The robot's link as health reports it: its state, what the last try said, and how many tries
/// to connect again have failed since it went down.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotLink {
    pub state: LinkState,
    pub summary: String,
    pub tries: u32,
}

/// What a bridge can do and the fridge it works in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Capabilities {
    pub protocol: String,
    /// `sim` or `ros1`.
    pub robot: String,
    pub skills: Vec<String>,
    pub actions: Vec<String>,
    pub fridge: FridgeModel,
    /// How far (metres, on each axis) two poses of one object may differ and be the same place
    /// (`changes`); a bridge that does not say has `DEFAULT_POSE_TOLERANCE`.
    #[serde(default = "default_pose_tolerance")]
    pub pose_tolerance: f64,
}

fn default_pose_tolerance() -> f64 {
    DEFAULT_POSE_TOLERANCE
}

/// The 3D fridge model and its frame, as a client needs it to compute poses: the box of every
/// place of the layout (`half_shelves` is protocol v1's name for them, whatever the places are).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FridgeModel {
    pub frame: String,
    pub units: String,
    pub axes: String,
    pub width: f64,
    pub depth: f64,
    pub half_shelves: Vec<HalfShelf>,
}

/// One place (by its layout name) and its box.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HalfShelf {
    pub location: String,
    pub min: Pose,
    pub max: Pose,
}

/// What a submission did: `created` is false when a plan with that id already existed (it is
/// returned as it is, and not run again).
#[derive(Clone, Debug, PartialEq)]
pub struct Submitted {
    pub status: PlanStatus,
    pub created: bool,
}

/// Everything that can go wrong between a client and a robot. The first group are the
/// protocol's problems (`name` is the end of the problem+json `type`); the rest happen on the
/// client's side of the wire.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BridgeError {
    #[error("the bridge refused the token (set {TOKEN_VAR} to the bridge's token)")]
    Unauthorized,
    #[error("{0}")]
    NotFound(String),
    #[error("{0}")]
    BadRequest(String),
    /// The body is over the bridge's limit.
    #[error("{0}")]
    TooLarge(String),
    /// The body is not JSON (its content type).
    #[error("{0}")]
    NotJson(String),
    /// The endpoint does not take that method; `allow` lists the ones it takes.
    #[error("this endpoint does not take that method (it takes {allow})")]
    MethodNotAllowed { allow: String },
    /// A plan that reads but cannot be run in this world and fridge: action `action` (its
    /// index) names an object, a place or a pose that is not there.
    #[error("actions[{action}]: {message}")]
    InvalidPlan { action: usize, message: String },
    #[error(
        "the world changed since the plan was made: it was made for revision {planned}, the robot sees revision {current}"
    )]
    StaleWorld { planned: u64, current: u64 },
    #[error("plan {running} is still running: cancel it or wait for it to finish")]
    PlanConflict { running: String },
    #[error("plan id {0} is taken by a different plan")]
    PlanIdTaken(String),
    #[error("the robot is emergency-stopped: reset the stop first")]
    Estopped,
    #[error("the robot did not answer: {0}")]
    Robot(String),
    #[error("cannot reach the bridge at {0}")]
    Unreachable(String),
    #[error("the bridge did not answer within {0}")]
    Timeout(String),
    #[error("the bridge sent what protocol v1 does not allow: {0}")]
    Protocol(String),
}

impl BridgeError {
    /// The problem's name: the last part of its `type`.
    pub fn name(&self) -> &'static str {
        match self {
            BridgeError::Unauthorized => "unauthorized",
            BridgeError::NotFound(_) => "not-found",
            BridgeError::BadRequest(_) => "bad-request",
            BridgeError::TooLarge(_) => "too-large",
            BridgeError::NotJson(_) => "not-json",
            BridgeError::MethodNotAllowed { .. } => "method-not-allowed",
            BridgeError::InvalidPlan { .. } => "invalid-plan",
            BridgeError::StaleWorld { .. } => "stale-world",
            BridgeError::PlanConflict { .. } => "plan-conflict",
            BridgeError::PlanIdTaken(_) => "plan-id-taken",
            BridgeError::Estopped => "estopped",
            BridgeError::Robot(_) => "robot-unavailable",
            BridgeError::Unreachable(_) => "unreachable",
            BridgeError::Timeout(_) => "timeout",
            BridgeError::Protocol(_) => "protocol",
        }
    }

    pub fn status(&self) -> u16 {
        match self {
            BridgeError::Unauthorized => 401,
            BridgeError::NotFound(_) => 404,
            BridgeError::BadRequest(_) => 400,
            BridgeError::TooLarge(_) => 413,
            BridgeError::NotJson(_) => 415,
            BridgeError::MethodNotAllowed { .. } => 405,
            BridgeError::InvalidPlan { .. } => 422,
            BridgeError::StaleWorld { .. }
            | BridgeError::PlanConflict { .. }
            | BridgeError::PlanIdTaken(_)
            | BridgeError::Estopped => 409,
            BridgeError::Robot(_) | BridgeError::Unreachable(_) | BridgeError::Protocol(_) => 502,
            BridgeError::Timeout(_) => 504,
        }
    }

    /// Whether the bridge may answer if asked again (the connection, not the request, failed).
    pub fn transient(&self) -> bool {
        matches!(self, BridgeError::Unreachable(_) | BridgeError::Timeout(_))
    }
}

/// The `type` of a problem+json answer: a URN that ends in the problem's name.
pub fn problem_type(name: &str) -> String {
    format!("urn:apricot:bridge:problem:{name}")
}

/// A plan's events as they come; the stream ends after `plan_finished`.
pub type Events = BoxStream<'static, Result<Event, BridgeError>>;

/// A robot behind the protocol, in process or across the wire.
pub trait RobotBridge: Send + Sync {
    fn capabilities(&self) -> BoxFuture<'_, Result<Capabilities, BridgeError>>;
    fn world(&self) -> BoxFuture<'_, Result<WorldView, BridgeError>>;
    fn submit(&self, plan: PlanRequest) -> BoxFuture<'_, Result<Submitted, BridgeError>>;
    fn plan(&self, id: String) -> BoxFuture<'_, Result<PlanStatus, BridgeError>>;
    /// The plan's events after event `after` (0: from the first).
    fn events(&self, id: String, after: u64) -> BoxFuture<'_, Result<Events, BridgeError>>;
    fn cancel(&self, id: String) -> BoxFuture<'_, Result<PlanStatus, BridgeError>>;
    fn estop(&self) -> BoxFuture<'_, Result<(), BridgeError>>;
    fn reset(&self) -> BoxFuture<'_, Result<(), BridgeError>>;
    /// Whether the emergency stop is latched.
    fn estopped(&self) -> BoxFuture<'_, Result<bool, BridgeError>>;
    /// The plans the bridge knows, in the order they were accepted; only those in `state` when
    /// given (`running`: the plan under way, if any).
    fn plans(&self, state: Option<PlanState>) -> BoxFuture<'_, Result<Vec<PlanStatus>, BridgeError>>;
    /// The robot's link, for a robot behind a connection that can break and be made again.
    fn link(&self) -> Option<RobotLink> {
        None
    }
}

/// The actions that carry out `placements` in order, each at its place's name in `home` and with
/// the object's foot in `fridge` as its pose.
pub fn plan_actions(
    fridge: &crate::world::fridge3d::Fridge3D,
    home: &crate::fridge::Home,
    placements: &[crate::world::Placement],
) -> Vec<PlanAction> {
    placements
        .iter()
        .map(|p| PlanAction {
            kind: PICK_AND_PLACE.into(),
            object: home.name(p.object).into(),
            location: home.place_name(p.location).into(),
            pose: pose::foot(fridge, &home.layout, p),
        })
        .collect()
}

/// Whether two poses are the same place to within `tolerance` metres on each axis.
pub fn same_pose(p: Pose, q: Pose, tolerance: f64) -> bool {
    (p.x - q.x).abs() <= tolerance && (p.y - q.y).abs() <= tolerance && (p.z - q.z).abs() <= tolerance
}

/// How the world went from `before` to `after`, in words ("added lettuce on the PLACE",
/// "removed pepsi from the PLACE", "moved …", each place by its name); empty when the same
/// objects stand in the same places, poses within `tolerance` metres being the same.
pub fn changes(before: &[WorldObject], after: &[WorldObject], tolerance: f64) -> Vec<String> {
    let same = |a: &WorldObject, b: &WorldObject| {
        a.name == b.name
            && a.location == b.location
            && match (a.pose, b.pose) {
                (Some(p), Some(q)) => same_pose(p, q, tolerance),
                (None, None) => true,
                _ => false,
            }
    };
    let mut gone: Vec<&WorldObject> = Vec::new();
    let mut added: Vec<&WorldObject> = after.iter().collect();
    for b in before {
        match added.iter().position(|a| same(a, b)) {
            Some(i) => {
                added.remove(i);
            }
            None => gone.push(b),
        }
    }
    let place =
        |o: &WorldObject| if o.location == COUNTER { "the counter".to_string() } else { format!("the {}", o.location) };
    let mut out = Vec::new();
    for g in gone {
        match added.iter().position(|a| a.name == g.name) {
            Some(i) => {
                let a = added.remove(i);
                out.push(if a.location == g.location {
                    format!("moved {} within {}", g.name, place(g))
                } else {
                    format!("moved {} from {} to {}", g.name, place(g), place(a))
                });
            }
            None => out.push(format!("removed {} from {}", g.name, place(g))),
        }
    }
    out.extend(added.into_iter().map(|a| format!("added {} on {}", a.name, place(a))));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(name: &str, location: &str, x: f64) -> WorldObject {
        WorldObject { name: name.into(), location: location.into(), pose: Some(Pose { x, y: 0.0, z: 0.25 }) }
    }

    #[test]
    fn changes_name_what_was_added_removed_and_moved() {
        let before = vec![at("carrot", "left side of middle shelf", 0.1), at("pepsi", "right side of top shelf", 0.4)];
        let mut after = before.clone();
        assert!(changes(&before, &after, 1e-3).is_empty());
        // Moved by less than the tolerance: the same; by more: moved.
        after[0].pose = Some(Pose { x: 0.104, y: 0.0, z: 0.25 });
        assert!(changes(&before, &after, 0.005).is_empty());
        assert_eq!(changes(&before, &after, 0.003), ["moved carrot within the left side of middle shelf"]);
        after[0].pose = before[0].pose;
        after.remove(1);
        after.push(at("lettuce", "left side of middle shelf", 0.2));
        after[0].pose = Some(Pose { x: 0.15, y: 0.0, z: 0.25 });
        assert_eq!(
            changes(&before, &after, DEFAULT_POSE_TOLERANCE),
            vec![
                "moved carrot within the left side of middle shelf",
                "removed pepsi from the right side of top shelf",
                "added lettuce on the left side of middle shelf"
            ]
        );
        let on_counter = WorldObject { name: "apple".into(), location: COUNTER.into(), pose: None };
        assert_eq!(
            changes(&[on_counter], &[at("apple", "left side of top shelf", 0.1)], DEFAULT_POSE_TOLERANCE),
            vec!["moved apple from the counter to the left side of top shelf"]
        );
    }

    #[test]
    fn events_read_back_with_their_names_as_the_tag() {
        let e = Event {
            id: 3,
            plan: "p".into(),
            kind: EventKind::ActionFailed {
                action: 1,
                object: "apple".into(),
                failure: Failure::new("no-room", "the place is full"),
            },
        };
        let text = serde_json::to_string(&e).unwrap();
        assert!(text.contains(r#""event":"action_failed""#) && text.contains(r#""reason":"no-room""#), "{text}");
        assert_eq!(serde_json::from_str::<Event>(&text).unwrap(), e);
    }
}
