//! The ROS 1 peer: a `plans::Robot` that puts each object away as one goal of a Stretch-like
//! robot's `put_away` action (actionlib over native TCPROS, roslibrust: move to the place, pick
//! the object from the counter, place it with its foot at x, y, z; the stage as feedback) and
//! reads what the robot sees from its `get_world` service. The types are `ros/apricot_stretch`'s
//! (`types`); `scripts/fake_stretch.py` offers them (and `control`, the fake robot's test hooks,
//! which this peer passes on as `Scripted`). The robot must offer the action: the peer does not
//! fall back to the move, pick and place services, and says so when it connects.
//!
//! Preempting: when the goal in flight is given up (the executor drops `act` on an emergency
//! stop, or it timed out) or `halt` is called, the peer cancels the goal and calls the robot's own
//! stop (`std_srvs/Trigger`, the Stretch driver's `stop_the_robot` by default). The link
//! reconnects by itself (`reconnect`) and reports its state (`Robot::link`). Owns the ROS side
//! only: the plans' rules are `plans::Executor`'s.

mod action;
mod connection;
mod reconnect;
mod types;

use std::sync::{Arc, Mutex};
use std::time::Duration;

use futures::future::BoxFuture;

use self::action::Ended;
use self::connection::{Connection, Target};
use self::reconnect::Linked;
use self::types::actionlib_msgs::GoalStatus;
use self::types::apricot_stretch::{ControlRequest, GetWorldRequest};
use self::types::std_srvs::TriggerRequest;
use super::plans::Robot;
use super::robot_link::LinkState;
use super::sim::{Disturbance, Script, Scripted};
use super::{COUNTER, Failure, PlanAction, Pose, WorldObject};
use crate::fridge::Layout;
use crate::world::fridge3d::Fridge3D;

/// The longest a ROS service call may take before the peer says the robot did not answer.
const CALL_TIMEOUT: Duration = Duration::from_secs(30);
/// The longest the robot's stop may take to answer.
const STOP_TIMEOUT: Duration = Duration::from_secs(2);
/// The robot's stop service unless told otherwise (relative to the namespace): the Stretch
/// driver's name.
pub const DEFAULT_STOP: &str = "stop_the_robot";

/// The failure a stage's status code stands for (the codes of `Move.srv`).
fn failure(stage: &str, status: i32, message: String) -> Failure {
    let reason = match status {
        1 => "not-on-counter",
        2 => "no-room",
        3 => "grasp-failed",
        4 => "dropped",
        5 => "bad-pose",
        6 => "bad-location",
        7 => "unknown-object",
        9 => "estopped",
        _ => "robot-error",
    };
    let message = if message.is_empty() { format!("{stage} answered status {status}") } else { message };
    Failure::new(reason, message)
}

/// What a goal's end means for the action: done, or the failure (a cancelled goal was stopped).
fn outcome(name: &str, ended: Ended) -> Result<(), Failure> {
    let Some(result) = ended.result else {
        // Only the status came: its state says enough to succeed or to have been cancelled.
        let said = if ended.text.is_empty() { "no reason given".to_string() } else { ended.text };
        return match ended.state {
            GoalStatus::SUCCEEDED => Ok(()),
            GoalStatus::PREEMPTED | GoalStatus::RECALLED => {
                Err(Failure::new("estopped", format!("{name}: the goal was cancelled: {said}")))
            }
            state => Err(Failure::new(
                "robot-error",
                format!("{name}: the goal ended in state {state} and its result never came: {said}"),
            )),
        };
    };
    let stage = if result.stage.is_empty() { "put_away" } else { result.stage.as_str() };
    match ended.state {
        GoalStatus::SUCCEEDED if result.status == 0 => Ok(()),
        GoalStatus::PREEMPTED | GoalStatus::RECALLED => {
            let said = if result.message.is_empty() { ended.text } else { result.message };
            Err(Failure::new("estopped", format!("{name}: the goal was cancelled during {stage}: {said}")))
        }
        _ if result.status != 0 => Err(failure(stage, result.status, result.message)),
        state => {
            let said = if ended.text.is_empty() { "no reason given".to_string() } else { ended.text };
            Err(Failure::new("robot-error", format!("{name}: the goal ended in state {state}: {said}")))
        }
    }
}

/// Whether a call's error means the connection is gone (not the robot refusing a request).
fn connection_failed(e: &roslibrust::Error) -> bool {
    !matches!(e, roslibrust::Error::ServerError(_))
}

/// The goal in flight: its id and the connection it went out on.
struct InFlight {
    conn: Arc<Connection>,
    goal: String,
}

type Slot = Arc<Mutex<Option<InFlight>>>;

fn take(slot: &Slot, goal: Option<&str>) -> Option<InFlight> {
    let mut held = slot.lock().unwrap_or_else(|p| p.into_inner());
    if goal.is_none_or(|g| held.as_ref().is_some_and(|f| f.goal == g)) { held.take() } else { None }
}

/// Cancels the goal in flight and stops the robot: what giving up a goal means. Said, not
/// returned, when either fails (the caller is going away).
async fn preempt(flight: InFlight, stop: &str) {
    if let Err(e) = flight.conn.action.cancel(&flight.goal).await {
        tracing::warn!("cancelling goal {}: {e}", flight.goal);
    }
    if let Err(e) = call_stop(&flight.conn, stop).await {
        tracing::warn!("stopping the robot after giving up goal {}: {e}", flight.goal);
    }
}

async fn call_stop(conn: &Connection, stop: &str) -> Result<(), String> {
    match tokio::time::timeout(STOP_TIMEOUT, conn.stop.call(&TriggerRequest {})).await {
        Ok(Ok(answer)) if answer.success => Ok(()),
        Ok(Ok(answer)) => Err(format!("{stop} refused: {}", answer.message)),
        Ok(Err(e)) => Err(format!("{stop}: {e}")),
        Err(_) => Err(format!("{stop}: no answer within {STOP_TIMEOUT:?}")),
    }
}

/// Gives up the goal it watches when dropped before `finished`: cancels it and stops the robot
/// (unless `halt` did so already).
struct Watch {
    slot: Slot,
    goal: String,
    stop: String,
    finished: bool,
}

impl Drop for Watch {
    fn drop(&mut self) {
        if self.finished {
            return;
        }
        let Some(flight) = take(&self.slot, Some(&self.goal)) else { return };
        let stop = self.stop.clone();
        match tokio::runtime::Handle::try_current() {
            Ok(rt) => drop(rt.spawn(async move { preempt(flight, &stop).await })),
            Err(_) => tracing::error!("goal {} given up outside the runtime: not cancelled", self.goal),
        }
    }
}

/// A robot behind ROS 1 under one namespace (e.g. `/fake_stretch`).
pub struct Ros1Robot {
    fridge: Fridge3D,
    /// The layout whose places the robot's world and goals name.
    layout: Arc<Layout>,
    link: Arc<Linked>,
    flight: Slot,
}

impl Ros1Robot {
    /// Connects to the ROS master at `master` as node `node` and to the robot under `ns`: its
    /// `put_away` action, `get_world`, and its stop `stop` (relative to `ns` unless it starts
    /// with `/`), for a fridge with `layout`'s places; says what is missing (a robot without a
    /// stop or without the action is refused).
    pub async fn connect(
        master: &str,
        node: &str,
        ns: &str,
        stop: &str,
        fridge: Fridge3D,
        layout: Arc<Layout>,
    ) -> Result<Ros1Robot, String> {
        let link = Linked::open(Target::new(master, node, ns, stop)).await?;
        Ok(Ros1Robot { fridge, layout, link, flight: Arc::default() })
    }

    fn target(&self) -> &Target {
        &self.link.target
    }

    /// Whether the robot offers the fake robot's test controls.
    pub async fn scriptable(&self) -> bool {
        self.link.get().await.is_ok_and(|c| c.control.is_some())
    }

    /// Calls service `name` through the link's connection with `call`: a call whose connection
    /// failed (or got no answer) drops the link, to be made again on the next call.
    async fn call<T>(
        &self,
        name: &str,
        call: impl AsyncFnOnce(&Connection) -> Option<Result<T, roslibrust::Error>>,
    ) -> Result<T, String> {
        let what = self.target().name(name);
        let conn = self.link.get().await.map_err(|e| format!("{what}: {e}"))?;
        let answer = tokio::time::timeout(CALL_TIMEOUT, call(&conn)).await;
        let (why, lost) = match answer {
            Ok(Some(Ok(v))) => return Ok(v),
            Ok(None) => return Err(format!("{what} is not offered")),
            Ok(Some(Err(e))) => (e.to_string(), connection_failed(&e)),
            Err(_) => (format!("no answer within {CALL_TIMEOUT:?}"), true),
        };
        if lost {
            self.link.lost(&conn, &format!("{what}: {why}")).await;
        }
        Err(format!("{what}: {why}"))
    }

    async fn command(&self, command: &str, argument: String) -> Result<String, String> {
        let request = ControlRequest { command: command.into(), argument };
        let call = async |c: &Connection| match &c.control {
            Some(control) => Some(control.call(&request).await),
            None => None,
        };
        let answer = self.call("control", call).await?;
        if answer.status == 0 { Ok(answer.message) } else { Err(answer.message) }
    }

    /// Puts `action`'s object away as one goal, and follows it to its end.
    async fn put_away(&self, action: &PlanAction) -> Result<(), Failure> {
        let robot_error = |e: String| Failure::new("robot-error", e);
        let conn =
            self.link.get().await.map_err(|e| robot_error(format!("{}: {e}", self.target().name("put_away"))))?;
        let name = conn.action.name.clone();
        let (sent, following) = conn.action.goal(action);
        let goal = sent.id.clone();
        // Watched from before it is sent: a goal given up at any point is cancelled.
        *self.flight.lock().unwrap_or_else(|p| p.into_inner()) =
            Some(InFlight { conn: conn.clone(), goal: goal.clone() });
        let mut watch =
            Watch { slot: self.flight.clone(), goal: goal.clone(), stop: self.target().stop.clone(), finished: false };
        if let Err(e) = conn.action.send(&sent).await {
            watch.finished = true;
            take(&self.flight, Some(&goal));
            self.link.lost(&conn, &e).await;
            return Err(robot_error(e));
        }
        match conn.action.follow(&goal, following).await {
            Ok(ended) => {
                watch.finished = true;
                take(&self.flight, Some(&goal));
                if ended.result.is_none() {
                    // A result topic that loses results is mended by connecting again.
                    self.link.lost(&conn, &format!("{name}/result: the result of goal {goal} never came")).await;
                }
                outcome(&name, ended)
            }
            Err(unfinished) => {
                // The watch cancels the goal and stops the robot as it goes.
                if let Some(why) = conn.action.gone() {
                    self.link.lost(&conn, &why).await;
                }
                let stage = unfinished.stage.as_deref().unwrap_or("no");
                let message = format!("{} (the goal was in its {stage} stage; it is cancelled)", unfinished.why);
                Err(robot_error(message))
            }
        }
    }
}

impl Robot for Arc<Ros1Robot> {
    fn kind(&self) -> &'static str {
        "ros1"
    }

    fn skills(&self) -> Vec<String> {
        let t = self.target();
        vec![format!("{} (action apricot_stretch/PutAway)", t.name("put_away")), t.name("get_world"), t.stop.clone()]
    }

    fn fridge(&self) -> &Fridge3D {
        &self.fridge
    }

    fn layout(&self) -> &Layout {
        &self.layout
    }

    fn observe(&self) -> BoxFuture<'_, Result<Vec<WorldObject>, String>> {
        Box::pin(async move {
            let w =
                self.call("get_world", async |c: &Connection| Some(c.worlds.call(&GetWorldRequest {}).await)).await?;
            let n = w.names.len();
            if [w.locations.len(), w.x.len(), w.y.len(), w.z.len()].iter().any(|&l| l != n) {
                return Err(format!(
                    "{}: names, locations, x, y and z differ in length",
                    self.target().name("get_world")
                ));
            }
            Ok((0..n)
                .map(|i| WorldObject {
                    name: w.names[i].clone(),
                    location: w.locations[i].clone(),
                    pose: (w.locations[i] != COUNTER).then_some(Pose { x: w.x[i], y: w.y[i], z: w.z[i] }),
                })
                .collect())
        })
    }

    fn act<'a>(&'a self, action: &'a PlanAction) -> BoxFuture<'a, Result<(), Failure>> {
        Box::pin(self.put_away(action))
    }

    fn halt(&self) -> BoxFuture<'_, Result<(), String>> {
        Box::pin(async move {
            let stop = &self.target().stop;
            let flight = take(&self.flight, None);
            let conn = match &flight {
                Some(f) => {
                    if let Err(e) = f.conn.action.cancel(&f.goal).await {
                        tracing::warn!("halt: cancelling goal {}: {e}", f.goal);
                    }
                    f.conn.clone()
                }
                None => match tokio::time::timeout(STOP_TIMEOUT, self.link.get()).await {
                    Ok(conn) => conn.map_err(|e| format!("{stop}: {e}"))?,
                    Err(_) => {
                        return Err(format!(
                            "{stop}: the link to the robot is down and not back within {STOP_TIMEOUT:?}"
                        ));
                    }
                },
            };
            let stopped = call_stop(&conn, stop).await;
            if stopped.is_err() && conn.action.gone().is_some() {
                self.link.lost(&conn, &format!("{stop}: the robot does not answer")).await;
            }
            stopped
        })
    }

    fn link(&self) -> LinkState {
        self.link.state.get()
    }
}

/// The fake robot's test controls, passed on to its `control` service.
pub struct Ros1Control(pub Arc<Ros1Robot>);

fn json(value: &impl serde::Serialize) -> String {
    serde_json::to_string(value).unwrap_or_default()
}

impl Ros1Control {
    /// What the fake robot was asked and how each goal ended, in order (`goal ID OBJECT`, `cancel
    /// ID`, `stop`, `preempted OBJECT at STAGE`, `aborted OBJECT at STAGE: STATUS`, `succeeded
    /// OBJECT`).
    pub async fn seen(&self) -> Result<Vec<String>, String> {
        let seen = self.0.command("seen", String::new()).await?;
        serde_json::from_str(&seen).map_err(|e| format!("{}/control seen: {e}", self.0.target().ns))
    }
}

impl Scripted for Ros1Control {
    fn script(&self, script: Script) -> BoxFuture<'_, Result<(), String>> {
        Box::pin(async move { self.0.command("script", json(&script)).await.map(drop) })
    }

    fn disturb(&self, d: Disturbance) -> BoxFuture<'_, Result<Vec<String>, String>> {
        Box::pin(async move {
            let problems = self.0.command("disturb", json(&d)).await?;
            serde_json::from_str(&problems).map_err(|e| format!("{}/control disturb: {e}", self.0.target().ns))
        })
    }

    fn hold(&self, on: bool) -> BoxFuture<'_, Result<(), String>> {
        Box::pin(async move { self.0.command("hold", on.to_string()).await.map(drop) })
    }
}
