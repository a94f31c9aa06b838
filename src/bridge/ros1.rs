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
use super::{COUNTER, Failure, LinkState, PlanAction, Pose, RobotLink, WorldObject};
use crate::fridge::Layout;
use crate::world::fridge3d::Fridge3D;

/// The service types of `ros/apricot_stretch` (generated at build time).
#[allow(clippy::all, missing_docs, non_snake_case, non_camel_case_types, dead_code)]
mod types {
    roslibrust::generate_ros_types!("ros/apricot_stretch", "ros/vendor/std_srvs");
}

use types::apricot_stretch::{
    Control, ControlRequest, GetWorld, GetWorldRequest, GetWorldResponse, Move, MoveRequest, Pick, PickRequest, Place,
    PlaceRequest,
};
use types::std_srvs::{Trigger, TriggerRequest};

/// Each service type of `ros/apricot_stretch` by its ROS name, with the checksum the peer sends:
/// a robot whose types catkin built from the same files has the same (`tests/bridge.rs` holds
/// them against a catkin build).
pub fn service_checksums() -> Vec<(&'static str, &'static str)> {
    use roslibrust::RosServiceType;
    fn of<T: RosServiceType>() -> (&'static str, &'static str) {
        (T::ROS_SERVICE_NAME, T::MD5SUM)
    }
    vec![of::<Control>(), of::<GetWorld>(), of::<Move>(), of::<Pick>(), of::<Place>()]
}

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

/// Where the robot is: what the peer needs to connect again after the robot's node or the ROS
/// master restarts.
struct Address {
    master: String,
    node: String,
    ns: String,
    /// The robot's stop, by its full name.
    stop_name: String,
}

impl Address {
    fn name(&self, service: &str) -> String {
        format!("{}/{service}", self.ns)
    }
}

/// The robot's services as one connection found them; replaced whole when one of them breaks.
struct Services {
    // Kept so that the node stays registered with the master while the clients live.
    _node: NodeHandle,
    moves: ServiceClient<Move>,
    picks: ServiceClient<Pick>,
    places: ServiceClient<Place>,
    worlds: ServiceClient<GetWorld>,
    stop: ServiceClient<Trigger>,
    control: Option<ServiceClient<Control>>,
}

/// Registers with the master and looks up every service; says which one is missing (a robot
/// without a stop is refused).
async fn open(a: &Address) -> Result<Services, String> {
    let nh = timed(&format!("ROS master {}", a.master), NodeHandle::new(&a.master, &a.node)).await?;
    let moves = timed(&a.name("move"), nh.service_client::<Move>(&a.name("move"))).await?;
    let picks = timed(&a.name("pick"), nh.service_client::<Pick>(&a.name("pick"))).await?;
    let places = timed(&a.name("place"), nh.service_client::<Place>(&a.name("place"))).await?;
    let worlds = timed(&a.name("get_world"), nh.service_client::<GetWorld>(&a.name("get_world"))).await?;
    let stop_name = &a.stop_name;
    let stop = timed(&format!("the robot's stop {stop_name}"), nh.service_client::<Trigger>(stop_name)).await?;
    let control = nh.service_client::<Control>(&a.name("control")).await.ok();
    Ok(Services { _node: nh, moves, picks, places, worlds, stop, control })
}

/// The link as the peer keeps it: the services while they answer, else how many times it has
/// tried to connect again and what the last try said.
struct Link {
    services: Option<Arc<Services>>,
    tries: u32,
    summary: String,
}

/// A robot behind ROS 1 services under one namespace (e.g. `/fake_stretch`). When a call finds
/// the connection broken (the robot's node or the master restarted), the link is dropped and the
/// next call connects again; `get_world`, which changes nothing, is tried once more at once.
pub struct Ros1Robot {
    fridge: Fridge3D,
    /// The layout whose places the robot's services name.
    layout: Arc<Layout>,
    address: Address,
    /// Whether the robot offered the fake robot's test controls when the peer first connected.
    scriptable: bool,
    link: std::sync::Mutex<Link>,
    /// Held while connecting again, so that callers who find the link down at once make one
    /// connection between them, not one each.
    connecting: tokio::sync::Mutex<()>,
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

/// The longest one try to connect again may take.
const RECONNECT_TIMEOUT: Duration = Duration::from_secs(3);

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
        let ns = ns.trim_end_matches('/').to_string();
        let stop_name = if stop.starts_with('/') { stop.to_string() } else { format!("{ns}/{stop}") };
        let address = Address { master: master.into(), node: node.into(), ns, stop_name };
        let services = open(&address).await?;
        let scriptable = services.control.is_some();
        let link = Link { services: Some(Arc::new(services)), tries: 0, summary: String::new() };
        let (link, connecting) = (std::sync::Mutex::new(link), tokio::sync::Mutex::new(()));
        Ok(Ros1Robot { fridge, layout, address, scriptable, link, connecting })
    }

    /// Whether the robot offers the fake robot's test controls.
    pub fn scriptable(&self) -> bool {
        self.scriptable
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Link> {
        self.link.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// The services, connecting again first when the link is down (one try, at most
    /// `RECONNECT_TIMEOUT`; a caller who finds another connecting waits for its try).
    async fn services(&self) -> Result<Arc<Services>, String> {
        if let Some(s) = self.lock().services.clone() {
            return Ok(s);
        }
        let _one = self.connecting.lock().await;
        if let Some(s) = self.lock().services.clone() {
            return Ok(s);
        }
        let tried = match tokio::time::timeout(RECONNECT_TIMEOUT, open(&self.address)).await {
            Ok(result) => result,
            Err(_) => Err(format!("no answer within {RECONNECT_TIMEOUT:?}")),
        };
        let mut link = self.lock();
        match tried {
            Ok(fresh) => {
                let services = Arc::new(fresh);
                link.services = Some(services.clone());
                link.tries = 0;
                Ok(services)
            }
            Err(e) => {
                link.tries += 1;
                link.summary = format!("{} is unreachable (try {}): {e}", self.address.ns, link.tries);
                Err(link.summary.clone())
            }
        }
    }

    /// Drops `broken` (if it is still the link) after a call through it failed with `error`, so
    /// that the next call connects again.
    fn broke(&self, broken: &Arc<Services>, error: &str) {
        let mut link = self.lock();
        if link.services.as_ref().is_some_and(|s| Arc::ptr_eq(s, broken)) {
            link.services = None;
            link.summary = format!("{} stopped answering: {error}", self.address.ns);
        }
    }

    /// `call` on the current services; a failure drops the link.
    async fn through<T>(&self, call: impl AsyncFnOnce(&Services) -> Result<T, String>) -> Result<T, String> {
        let services = self.services().await?;
        let answer = call(&services).await;
        if let Err(e) = &answer {
            self.broke(&services, e);
        }
        answer
    }

    async fn skill<T>(&self, name: &str, call: impl AsyncFnOnce(&Services) -> Result<T, String>) -> Result<T, Failure> {
        self.through(call).await.map_err(|e| Failure::new("robot-error", format!("{}/{name}: {e}", self.address.ns)))
    }

    async fn look(&self) -> Result<GetWorldResponse, String> {
        let what = self.address.name("get_world");
        self.through(async |s: &Services| timed(&what, s.worlds.call(&GetWorldRequest {})).await).await
    }

    async fn command(&self, command: &str, argument: String) -> Result<String, String> {
        let what = self.address.name("control");
        if !self.scriptable {
            return Err(format!("{what} is not offered"));
        }
        let request = ControlRequest { command: command.into(), argument };
        let answer = self
            .through(async |s: &Services| {
                let control = s.control.as_ref().ok_or_else(|| format!("{what} is not offered"))?;
                timed(&what, control.call(&request)).await
            })
            .await?;
        if answer.status == 0 { Ok(answer.message) } else { Err(answer.message) }
    }
}

impl Robot for std::sync::Arc<Ros1Robot> {
    fn kind(&self) -> &'static str {
        "ros1"
    }

    fn skills(&self) -> Vec<String> {
        ["move", "pick", "place", "get_world"].map(|s| self.address.name(s)).to_vec()
    }

    fn fridge(&self) -> &Fridge3D {
        &self.fridge
    }

    fn layout(&self) -> &Layout {
        &self.layout
    }

    fn link(&self) -> Option<RobotLink> {
        let link = self.lock();
        Some(match link.services {
            Some(_) => RobotLink { state: LinkState::Up, summary: format!("{} answers", self.address.ns), tries: 0 },
            None => RobotLink { state: LinkState::Down, summary: link.summary.clone(), tries: link.tries },
        })
    }

    fn observe(&self) -> BoxFuture<'_, Result<Vec<WorldObject>, String>> {
        Box::pin(async move {
            // Looking changes nothing, so a link found broken is tried again at once.
            let w = match self.look().await {
                Ok(w) => w,
                Err(_) => self.look().await?,
            };
            let n = w.names.len();
            if [w.locations.len(), w.x.len(), w.y.len(), w.z.len()].iter().any(|&l| l != n) {
                return Err(format!(
                    "{}: names, locations, x, y and z differ in length",
                    self.address.name("get_world")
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
        Box::pin(async move {
            let request = MoveRequest { location: action.location.clone() };
            let moved = self.skill("move", async |s: &Services| timed("move", s.moves.call(&request)).await).await?;
            if moved.status != 0 {
                return Err(failure("move", moved.status, moved.message));
            }
            let request = PickRequest { object: action.object.clone() };
            let picked = self.skill("pick", async |s: &Services| timed("pick", s.picks.call(&request)).await).await?;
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
            let placed =
                self.skill("place", async |s: &Services| timed("place", s.places.call(&request)).await).await?;
            if placed.status != 0 {
                return Err(failure("place", placed.status, placed.message));
            }
            Ok(())
        })
    }

    fn halt(&self) -> BoxFuture<'_, Result<(), String>> {
        Box::pin(async move {
            let name = &self.address.stop_name;
            let stopping = self.through(async |s: &Services| match s.stop.call(&TriggerRequest {}).await {
                Ok(answer) if answer.success => Ok(Ok(())),
                Ok(answer) => Ok(Err(format!("{name} refused: {}", answer.message))),
                Err(e) => Err(format!("{name}: {e}")),
            });
            match tokio::time::timeout(STOP_TIMEOUT, stopping).await {
                Ok(answer) => answer?,
                Err(_) => Err(format!("{name}: no answer within {STOP_TIMEOUT:?}")),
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
            serde_json::from_str(&problems).map_err(|e| format!("{}/control disturb: {e}", self.0.address.ns))
        })
    }

    fn hold(&self, on: bool) -> BoxFuture<'_, Result<(), String>> {
        Box::pin(async move { self.0.command("hold", on.to_string()).await.map(drop) })
    }
}
