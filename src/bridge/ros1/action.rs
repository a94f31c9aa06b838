//! The client side of the robot's `put_away` action (`apricot_stretch/PutAway`) over actionlib's
//! plain topics: it publishes `<action>/goal` and `<action>/cancel` and follows `<action>/result`,
//! `/feedback` and `/status`, each result and stage matched to its goal by the goal's id. Owns the
//! protocol's steps (waiting for the server, sending, cancelling, following one goal to its end);
//! what a result means for a plan is the peer's (`super`).

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant, SystemTime};

use roslibrust::codegen::integral_types::Time;
use roslibrust::ros1::{NodeHandle, Publisher, Subscriber};
use tokio::sync::broadcast;

use super::types::actionlib_msgs::{GoalID, GoalStatus, GoalStatusArray};
use super::types::apricot_stretch::{
    PutAwayActionFeedback, PutAwayActionGoal, PutAwayActionResult, PutAwayGoal, PutAwayResult,
};
use super::types::std_msgs::Header;
use crate::bridge::PlanAction;

/// How long the server has to show itself (its status, and its subscriptions to goals and
/// cancels) when the peer connects.
const SERVER_WAIT: Duration = Duration::from_secs(5);
/// How long a goal sent may go unseen in the server's status before it counts as not taken.
const ACCEPT_WAIT: Duration = Duration::from_secs(5);
/// A server that published no status for this long is gone (actionlib publishes it 5 times a
/// second).
const SILENCE: Duration = Duration::from_secs(3);
/// The longest one goal may take, all its stages together.
pub(super) const GOAL_TIMEOUT: Duration = Duration::from_secs(60);
/// How long a result may come after the status said its goal ended (the two travel apart).
const RESULT_GRACE: Duration = Duration::from_secs(2);
/// How often a goal being followed looks whether its server still speaks.
const LOOK: Duration = Duration::from_millis(250);

/// What the server said about a goal, as the topics bring it.
#[derive(Clone, Debug)]
enum Update {
    /// The stages under way (feedback).
    Stage { goal: String, stage: String },
    /// The goals the server tracks: each one's id, state and words (status).
    Tracked { goals: Vec<(String, u8, String)> },
    /// The goal ended (result).
    Ended { goal: String, state: u8, text: String, result: PutAwayResult },
}

/// How a goal ended on the robot.
#[derive(Debug)]
pub(super) struct Ended {
    /// actionlib's terminal state (`GoalStatus::SUCCEEDED`, `PREEMPTED`, `ABORTED`, …).
    pub state: u8,
    /// The server's words for the state.
    pub text: String,
    /// None when the server's status said the goal ended but its result never came (after
    /// `RESULT_GRACE`): the result topic is not to be trusted any more.
    pub result: Option<PutAwayResult>,
}

/// A goal the peer stopped following before it ended, and the stage it was in (if it said).
#[derive(Debug)]
pub(super) struct Unfinished {
    pub stage: Option<String>,
    pub why: String,
}

/// One action server's topics, as one node sees them.
pub(super) struct ActionClient {
    /// The action's name, e.g. `/fake_stretch/put_away`.
    pub name: String,
    /// This node's name, the start of every goal id it makes.
    node: String,
    goals: Publisher<PutAwayActionGoal>,
    cancels: Publisher<GoalID>,
    updates: broadcast::Sender<Update>,
    /// When the server's status was last heard.
    heard: Arc<Mutex<Option<Instant>>>,
    sent: AtomicU64,
    /// Reads the three topics into `updates`; ends with the client.
    reader: tokio::task::JoinHandle<()>,
}

impl Drop for ActionClient {
    fn drop(&mut self) {
        self.reader.abort();
    }
}

/// The ROS time of `t` (zero before the epoch or past 2038, which actionlib reads as "now").
fn ros_time(t: SystemTime) -> Time {
    Time::try_from(t).unwrap_or_default()
}

impl ActionClient {
    /// Follows action `name` as node `node` of `nh`, once its server shows itself; says which
    /// topic it could not use, or that no server answers.
    pub async fn open(nh: &NodeHandle, node: &str, name: &str) -> Result<ActionClient, String> {
        let topic = |t: &str| format!("{name}/{t}");
        let subscribe_failed = |t: &str, e: roslibrust::ros1::NodeError| format!("subscribing to {}: {e}", topic(t));
        // Results and feedback first, so that they are connected once the status is heard.
        let results: Subscriber<PutAwayActionResult> =
            nh.subscribe(&topic("result"), 16).await.map_err(|e| subscribe_failed("result", e))?;
        let feedback: Subscriber<PutAwayActionFeedback> =
            nh.subscribe(&topic("feedback"), 16).await.map_err(|e| subscribe_failed("feedback", e))?;
        let status: Subscriber<GoalStatusArray> =
            nh.subscribe(&topic("status"), 4).await.map_err(|e| subscribe_failed("status", e))?;
        let advertise_failed = |t: &str, e: roslibrust::ros1::NodeError| format!("advertising {}: {e}", topic(t));
        let goals = nh.advertise(&topic("goal"), 8, false).await.map_err(|e| advertise_failed("goal", e))?;
        let cancels = nh.advertise(&topic("cancel"), 8, false).await.map_err(|e| advertise_failed("cancel", e))?;
        let updates = broadcast::channel(64).0;
        let heard = Arc::new(Mutex::new(None));
        let reader = tokio::spawn(read(name.to_string(), results, feedback, status, updates.clone(), heard.clone()));
        let client = ActionClient {
            name: name.into(),
            node: node.trim_start_matches('/').replace('/', "_"),
            goals,
            cancels,
            updates,
            heard,
            sent: AtomicU64::new(0),
            reader,
        };
        let start = Instant::now();
        while !client.ready() {
            if start.elapsed() > SERVER_WAIT {
                return Err(format!(
                    "no action server answers on {name} within {SERVER_WAIT:?} (its status unheard, or goal and \
                     cancel unsubscribed): this peer puts objects away only through that action \
                     (apricot_stretch/PutAway); a robot with only the move, pick and place services is not enough"
                ));
            }
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
        Ok(client)
    }

    /// Whether the server is heard and takes goals and cancels.
    fn ready(&self) -> bool {
        self.silent_for().is_some_and(|d| d < SILENCE)
            && self.goals.has_connected_clients()
            && self.cancels.has_connected_clients()
    }

    /// Why the server counts as gone (its status unheard for longer than `SILENCE`), if it does.
    pub fn gone(&self) -> Option<String> {
        let silent = self.silent_for().is_none_or(|d| d > SILENCE);
        silent.then(|| format!("the action server on {} went silent", self.name))
    }

    /// How long since the server's status was heard (None: never).
    fn silent_for(&self) -> Option<Duration> {
        self.heard.lock().unwrap_or_else(|p| p.into_inner()).map(|t| t.elapsed())
    }

    /// `action` as a new goal with an id of its own (not sent yet), and a receiver that follows
    /// it from before it is sent.
    pub fn goal(&self, action: &PlanAction) -> (Goal, Following) {
        let n = self.sent.fetch_add(1, Ordering::Relaxed) + 1;
        let stamp = ros_time(SystemTime::now());
        let id = format!("{}-{n}-{}.{:09}", self.node, stamp.secs, stamp.nsecs);
        let message = PutAwayActionGoal {
            header: Header { seq: 0, stamp: stamp.clone(), frame_id: String::new() },
            goal_id: GoalID { stamp, id: id.clone() },
            goal: PutAwayGoal {
                object: action.object.clone(),
                location: action.location.clone(),
                x: action.pose.x,
                y: action.pose.y,
                z: action.pose.z,
            },
        };
        (Goal { id, message }, Following { updates: self.updates.subscribe() })
    }

    /// Sends `goal`. A server that takes no goals is an error (the goal would be lost unseen).
    pub async fn send(&self, goal: &Goal) -> Result<(), String> {
        if !self.goals.has_connected_clients() {
            return Err(format!("no action server subscribes to {}/goal", self.name));
        }
        self.goals.publish(&goal.message).await.map_err(|e| format!("publishing {}/goal: {e}", self.name))
    }

    /// Asks the server to cancel goal `id` (it ends PREEMPTED where it is).
    pub async fn cancel(&self, id: &str) -> Result<(), String> {
        let message = GoalID { stamp: Time::default(), id: id.into() };
        self.cancels.publish(&message).await.map_err(|e| format!("publishing {}/cancel: {e}", self.name))
    }

    /// Follows goal `id` until its result comes: how it ended, or why the peer stopped following
    /// it (the server went silent, never took it, or it took longer than `GOAL_TIMEOUT`).
    pub async fn follow(&self, id: &str, mut following: Following) -> Result<Ended, Unfinished> {
        let start = Instant::now();
        let mut stage = None;
        let mut taken = false;
        // When the status first said the goal ended, its state and words.
        let mut over: Option<(Instant, u8, String)> = None;
        let mut look = tokio::time::interval(LOOK);
        loop {
            let update = tokio::select! {
                u = following.updates.recv() => u,
                _ = look.tick() => {
                    let unfinished = |why: String| Unfinished { stage: stage.clone(), why };
                    if let Some((at, state, text)) = &over
                        && at.elapsed() > RESULT_GRACE
                    {
                        return Ok(Ended { state: *state, text: text.clone(), result: None });
                    }
                    if let Some(why) = self.gone() {
                        return Err(unfinished(why));
                    }
                    if !taken && start.elapsed() > ACCEPT_WAIT {
                        return Err(unfinished(format!("{} did not take the goal within {ACCEPT_WAIT:?}", self.name)));
                    }
                    if start.elapsed() > GOAL_TIMEOUT {
                        let what = stage.clone().unwrap_or_else(|| "first".into());
                        return Err(unfinished(format!(
                            "{}: the goal's {what} stage did not finish within {GOAL_TIMEOUT:?}",
                            self.name
                        )));
                    }
                    continue;
                }
            };
            match update {
                Ok(Update::Stage { goal, stage: now }) if goal == id => {
                    taken = true;
                    stage = Some(now);
                }
                Ok(Update::Tracked { goals }) => {
                    let Some((_, state, text)) = goals.into_iter().find(|(g, ..)| g == id) else { continue };
                    taken = true;
                    if over.is_none() && terminal(state) {
                        over = Some((Instant::now(), state, text));
                    }
                }
                Ok(Update::Ended { goal, state, text, result }) if goal == id => {
                    return Ok(Ended { state, text, result: Some(result) });
                }
                Ok(_) | Err(broadcast::error::RecvError::Lagged(_)) => {}
                Err(broadcast::error::RecvError::Closed) => {
                    let why = format!("the topics of {} closed", self.name);
                    return Err(Unfinished { stage, why });
                }
            }
        }
    }
}

/// A goal to send, and its id.
pub(super) struct Goal {
    pub id: String,
    message: PutAwayActionGoal,
}

/// A goal's updates, from before it was sent.
pub(super) struct Following {
    updates: broadcast::Receiver<Update>,
}

/// Reads the server's result, feedback and status into `updates` (each message that does not
/// read is said, naming its topic, and skipped) and notes when the status was heard.
async fn read(
    name: String,
    mut results: Subscriber<PutAwayActionResult>,
    mut feedback: Subscriber<PutAwayActionFeedback>,
    mut status: Subscriber<GoalStatusArray>,
    updates: broadcast::Sender<Update>,
    heard: Arc<Mutex<Option<Instant>>>,
) {
    loop {
        let update = tokio::select! {
            Some(r) = results.next() => r.map(|r| ended(r.status, r.result)).map_err(|e| ("result", e.to_string())),
            Some(f) = feedback.next() => f
                .map(|f| Update::Stage { goal: f.status.goal_id.id, stage: f.feedback.stage })
                .map_err(|e| ("feedback", e.to_string())),
            Some(s) = status.next() => s
                .map(|s| {
                    *heard.lock().unwrap_or_else(|p| p.into_inner()) = Some(Instant::now());
                    let goals = s.status_list.into_iter().map(|g| (g.goal_id.id, g.status, g.text)).collect();
                    Update::Tracked { goals }
                })
                .map_err(|e| ("status", e.to_string())),
            else => return,
        };
        match update {
            // No one following is no error: the update is for no one.
            Ok(u) => drop(updates.send(u)),
            Err((topic, e)) => tracing::warn!("{name}/{topic}: a message that does not read: {e}"),
        }
    }
}

/// Whether actionlib's goal `state` is one a goal ends in.
fn terminal(state: u8) -> bool {
    matches!(
        state,
        GoalStatus::PREEMPTED
            | GoalStatus::SUCCEEDED
            | GoalStatus::ABORTED
            | GoalStatus::REJECTED
            | GoalStatus::RECALLED
    )
}

fn ended(status: GoalStatus, result: PutAwayResult) -> Update {
    Update::Ended { goal: status.goal_id.id, state: status.status, text: status.text, result }
}
