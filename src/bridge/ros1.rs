//! The ROS 1 peer: a `plans::Robot` that takes each action by calling a Stretch-like robot's ROS 1
//! services over native TCPROS (roslibrust): `move` to the place, `pick` the object from the
//! counter, `place` it with its foot at x, y, z; `get_world` says what the robot sees. Their types
//! are `ros/apricot_stretch/srv/*.srv`; `scripts/fake_stretch.py` offers them (and `control`,
//! the fake robot's test hooks, which this peer passes on as `Scripted`). The emergency stop
//! calls the robot's own stop (`std_srvs/Trigger`, the Stretch driver's `stop_the_robot` by
//! default) while the executor drops the skill call in flight. Owns the ROS side only: the plans'
//! rules are `plans::Executor`'s.

use std::sync::Arc;
use std::time::Duration;

use futures::future::BoxFuture;
use roslibrust::ros1::{NodeHandle, ServiceClient};

use super::plans::Robot;
use super::sim::{Disturbance, Script, Scripted};
use super::{COUNTER, Failure, PlanAction, Pose, WorldObject};
use crate::fridge::Layout;
use crate::world::fridge3d::Fridge3D;

/// The service types of `ros/apricot_stretch` (generated at build time).
#[allow(clippy::all, missing_docs, non_snake_case, non_camel_case_types, dead_code)]
mod types {
    roslibrust::generate_ros_types!("ros/apricot_stretch", "ros/vendor/std_srvs");
}

use types::apricot_stretch::{
    Control, ControlRequest, GetWorld, GetWorldRequest, Move, MoveRequest, Pick, PickRequest, Place, PlaceRequest,
};
use types::std_srvs::{Trigger, TriggerRequest};

/// The longest a ROS call may take before the peer says the robot did not answer.
const CALL_TIMEOUT: Duration = Duration::from_secs(30);
/// The longest the robot's stop may take to answer.
const STOP_TIMEOUT: Duration = Duration::from_secs(2);
/// The robot's stop service unless told otherwise (relative to the namespace): the Stretch
/// driver's name.
pub const DEFAULT_STOP: &str = "stop_the_robot";

/// The failure a skill's status code stands for (the codes of `Move.srv`).
fn failure(skill: &str, status: i32, message: String) -> Failure {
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
    let message = if message.is_empty() { format!("{skill} answered status {status}") } else { message };
    Failure::new(reason, message)
}

/// A robot behind ROS 1 services under one namespace (e.g. `/fake_stretch`).
pub struct Ros1Robot {
    fridge: Fridge3D,
    /// The layout whose places the robot's services name.
    layout: Arc<Layout>,
    ns: String,
    // Kept so that the node stays registered with the master while the clients live.
    _node: NodeHandle,
    moves: ServiceClient<Move>,
    picks: ServiceClient<Pick>,
    places: ServiceClient<Place>,
    worlds: ServiceClient<GetWorld>,
    /// The robot's own stop, and its name.
    stop: ServiceClient<Trigger>,
    stop_name: String,
    control: Option<ServiceClient<Control>>,
}

async fn timed<T, E: std::fmt::Display>(
    what: &str,
    call: impl std::future::Future<Output = Result<T, E>>,
) -> Result<T, String> {
    match tokio::time::timeout(CALL_TIMEOUT, call).await {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(format!("{what}: {e}")),
        Err(_) => Err(format!("{what}: no answer within {CALL_TIMEOUT:?}")),
    }
}

impl Ros1Robot {
    /// Connects to the ROS master at `master` as node `node` and to the robot's services under
    /// `ns` and its stop `stop` (a name relative to `ns` unless it starts with `/`), for a fridge
    /// with `layout`'s places; says which service is missing (a robot without a stop is refused).
    pub async fn connect(
        master: &str,
        node: &str,
        ns: &str,
        stop: &str,
        fridge: Fridge3D,
        layout: Arc<Layout>,
    ) -> Result<Ros1Robot, String> {
        let nh = timed(&format!("ROS master {master}"), NodeHandle::new(master, node)).await?;
        let ns = ns.trim_end_matches('/').to_string();
        let name = |s: &str| format!("{ns}/{s}");
        let moves = timed(&name("move"), nh.service_client::<Move>(&name("move"))).await?;
        let picks = timed(&name("pick"), nh.service_client::<Pick>(&name("pick"))).await?;
        let places = timed(&name("place"), nh.service_client::<Place>(&name("place"))).await?;
        let worlds = timed(&name("get_world"), nh.service_client::<GetWorld>(&name("get_world"))).await?;
        let stop_name = if stop.starts_with('/') { stop.to_string() } else { name(stop) };
        let stop = timed(&format!("the robot's stop {stop_name}"), nh.service_client::<Trigger>(&stop_name)).await?;
        let control = nh.service_client::<Control>(&name("control")).await.ok();
        Ok(Ros1Robot { fridge, layout, ns, _node: nh, moves, picks, places, worlds, stop, stop_name, control })
    }

    /// Whether the robot offers the fake robot's test controls.
    pub fn scriptable(&self) -> bool {
        self.control.is_some()
    }

    async fn skill<T>(
        &self,
        name: &str,
        call: impl std::future::Future<Output = Result<T, String>>,
    ) -> Result<T, Failure> {
        call.await.map_err(|e| Failure::new("robot-error", format!("{}/{name}: {e}", self.ns)))
    }

    async fn command(&self, command: &str, argument: String) -> Result<String, String> {
        let control = self.control.as_ref().ok_or_else(|| format!("{}/control is not offered", self.ns))?;
        let request = ControlRequest { command: command.into(), argument };
        let answer = timed(&format!("{}/control", self.ns), control.call(&request)).await?;
        if answer.status == 0 { Ok(answer.message) } else { Err(answer.message) }
    }
}

impl Robot for std::sync::Arc<Ros1Robot> {
    fn kind(&self) -> &'static str {
        "ros1"
    }

    fn skills(&self) -> Vec<String> {
        ["move", "pick", "place", "get_world"].map(|s| format!("{}/{s}", self.ns)).to_vec()
    }

    fn fridge(&self) -> &Fridge3D {
        &self.fridge
    }

    fn layout(&self) -> &Layout {
        &self.layout
    }

    fn observe(&self) -> BoxFuture<'_, Result<Vec<WorldObject>, String>> {
        Box::pin(async move {
            let w = timed(&format!("{}/get_world", self.ns), self.worlds.call(&GetWorldRequest {})).await?;
            let n = w.names.len();
            if [w.locations.len(), w.x.len(), w.y.len(), w.z.len()].iter().any(|&l| l != n) {
                return Err(format!("{}/get_world: names, locations, x, y and z differ in length", self.ns));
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
        Box::pin(async move {
            let moved = self
                .skill("move", timed("move", self.moves.call(&MoveRequest { location: action.location.clone() })))
                .await?;
            if moved.status != 0 {
                return Err(failure("move", moved.status, moved.message));
            }
            let picked = self
                .skill("pick", timed("pick", self.picks.call(&PickRequest { object: action.object.clone() })))
                .await?;
            if picked.status != 0 {
                return Err(failure("pick", picked.status, picked.message));
            }
            let request = PlaceRequest {
                object: action.object.clone(),
                location: action.location.clone(),
                x: action.pose.x,
                y: action.pose.y,
                z: action.pose.z,
            };
            let placed = self.skill("place", timed("place", self.places.call(&request))).await?;
            if placed.status != 0 {
                return Err(failure("place", placed.status, placed.message));
            }
            Ok(())
        })
    }

    fn halt(&self) -> BoxFuture<'_, Result<(), String>> {
        Box::pin(async move {
            let call = tokio::time::timeout(STOP_TIMEOUT, self.stop.call(&TriggerRequest {}));
            match call.await {
                Ok(Ok(answer)) if answer.success => Ok(()),
                Ok(Ok(answer)) => Err(format!("{} refused: {}", self.stop_name, answer.message)),
                Ok(Err(e)) => Err(format!("{}: {e}", self.stop_name)),
                Err(_) => Err(format!("{}: no answer within {STOP_TIMEOUT:?}", self.stop_name)),
            }
        })
    }
}

/// The fake robot's test controls, passed on to its `control` service.
pub struct Ros1Control(pub std::sync::Arc<Ros1Robot>);

fn json(value: &impl serde::Serialize) -> String {
    serde_json::to_string(value).unwrap_or_default()
}

impl Scripted for Ros1Control {
    fn script(&self, script: Script) -> BoxFuture<'_, Result<(), String>> {
        Box::pin(async move { self.0.command("script", json(&script)).await.map(drop) })
    }

    fn disturb(&self, d: Disturbance) -> BoxFuture<'_, Result<Vec<String>, String>> {
        Box::pin(async move {
            let problems = self.0.command("disturb", json(&d)).await?;
            serde_json::from_str(&problems).map_err(|e| format!("{}/control disturb: {e}", self.0.ns))
        })
    }

    fn hold(&self, on: bool) -> BoxFuture<'_, Result<(), String>> {
        Box::pin(async move { self.0.command("hold", on.to_string()).await.map(drop) })
    }
}
