//! A robot bridge on loopback for the bridge's tests (tests/bridge.rs includes it with `#[path]`,
//! the console's loop as `common::bridge_rig` of tests/suite.rs): the simulator
//! served over HTTP behind a proxy that can cut every open connection, a way to restart the
//! server, plans made from the bundled case's scenario, and event helpers.

#![allow(dead_code)]

use std::net::SocketAddr;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use apricot::bridge::client::{HttpBridge, Patience};
use apricot::bridge::sim::{Disturbance, Script, Scripted, simulator};
use apricot::bridge::{Event, Events, PlanAction, PlanRequest, RobotBridge, WorldView, plan_actions, server};
use apricot::dataset::Scenario;
use apricot::fridge::Home;
use apricot::world::fridge3d::Fridge3D;
use apricot::world::{Placement, World};
use futures::StreamExt;
use tokio::net::{TcpListener, TcpStream};
use tokio::task::JoinHandle;

pub const TOKEN: &str = "test-token-7f3a";

/// The bundled dataset's first case's scenario: four objects in the fridge, six on the counter.
pub fn scenario() -> Scenario {
    let text = include_str!("../../assets/benchmark-seed1.json");
    let cases = apricot::dataset::format::parse("benchmark-seed1.json", text, Home::paper()).unwrap();
    cases[0].scenarios[0].clone()
}

/// Actions that put every counter object of `world` somewhere it fits (the first half-shelf
/// with room, flush left), as the planner's placements would be sent.
pub fn plan_for(world: &WorldView) -> Vec<PlanAction> {
    let home = Home::paper();
    let fridge = Fridge3D::builtin().unwrap();
    let mut model = World::empty(&Home::paper().layout);
    let mut on_counter = Vec::new();
    for o in &world.objects {
        let id = home.id(&o.name).unwrap();
        match home.layout.find(&o.location) {
            Some(location) => {
                let pose = o.pose.unwrap();
                let tolerance = apricot::bridge::DEFAULT_POSE_TOLERANCE;
                let rect = apricot::bridge::pose::rect_near(&fridge, home, id, location, pose, tolerance).unwrap();
                model.placed.push(Placement { object: id, location, rect });
            }
            None => on_counter.push(id),
        }
    }
    let mut placements = Vec::new();
    for id in on_counter {
        let info = home.get(id);
        let spot = home.places().find_map(|l| model.flush(l, info.width, info.height).ok().map(|r| (l, r)));
        let (location, rect) = spot.expect("room for every object of the scenario");
        let p = Placement { object: id, location, rect };
        model.placed.push(p);
        placements.push(p);
    }
    plan_actions(&fridge, home, &placements)
}

pub fn request(id: &str, world: &WorldView, actions: Vec<PlanAction>) -> PlanRequest {
    PlanRequest { id: id.into(), world_revision: world.revision, actions }
}

/// Takes events from `events` up to and including the first that `stop` accepts.
pub async fn until(events: &mut Events, stop: impl Fn(&Event) -> bool) -> Vec<Event> {
    let mut out = Vec::new();
    // A guard against a hang, not a measurement: the events come in milliseconds.
    let taking = async {
        while let Some(e) = events.next().await {
            let e = e.expect("an event");
            let last = stop(&e);
            out.push(e);
            if last {
                break;
            }
        }
    };
    tokio::time::timeout(Duration::from_secs(60), taking).await.expect("the events came");
    out
}

pub fn finished(e: &Event) -> bool {
    e.kind.name() == "plan_finished"
}

/// Every event of a plan until it finishes.
pub async fn all_events(bridge: &impl RobotBridge, id: &str) -> Vec<Event> {
    let mut events = bridge.events(id.into(), 0).await.unwrap();
    until(&mut events, finished).await
}

/// A loopback TCP proxy that can cut every open connection at once.
pub struct Proxy {
    pub addr: SocketAddr,
    upstream: Arc<Mutex<SocketAddr>>,
    open: Arc<Mutex<Vec<JoinHandle<()>>>>,
    accept: JoinHandle<()>,
}

impl Proxy {
    pub async fn start(upstream: SocketAddr) -> Proxy {
        let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
        let addr = listener.local_addr().unwrap();
        let upstream = Arc::new(Mutex::new(upstream));
        let open: Arc<Mutex<Vec<JoinHandle<()>>>> = Arc::default();
        let (to, conns) = (upstream.clone(), open.clone());
        let accept = tokio::spawn(async move {
            while let Ok((mut inbound, _)) = listener.accept().await {
                let target = *to.lock().unwrap();
                let pipe = tokio::spawn(async move {
                    if let Ok(mut outbound) = TcpStream::connect(target).await {
                        let _ = tokio::io::copy_bidirectional(&mut inbound, &mut outbound).await;
                    }
                });
                conns.lock().unwrap().push(pipe);
            }
        });
        Proxy { addr, upstream, open, accept }
    }

    /// Drops every open connection, as a network that fails does.
    pub fn cut(&self) {
        for c in self.open.lock().unwrap().drain(..) {
            c.abort();
        }
    }

    pub fn point_at(&self, upstream: SocketAddr) {
        *self.upstream.lock().unwrap() = upstream;
    }
}

impl Drop for Proxy {
    fn drop(&mut self) {
        self.cut();
        self.accept.abort();
    }
}

/// A bridge under test, reached over HTTP as another program would reach it.
pub trait Rig {
    /// A client of the bridge with `token` (None: none sent).
    fn client(&self, token: Option<&str>) -> HttpBridge;
    /// Adds faults and disturbances to the robot's script.
    async fn script(&self, script: &Script);
    /// Holds every action at its start, or lets them go.
    async fn hold(&self, on: bool);
    /// A person changes the fridge now.
    async fn disturb(&self, d: &Disturbance);
    /// Drops every open connection.
    fn cut(&self);
    /// Stops the bridge's server and starts it again; the robot and its plans stay.
    async fn restart(&mut self);
}

pub fn patient() -> Patience {
    Patience { timeout: Duration::from_secs(10), attempts: 40, backoff: Duration::from_millis(20) }
}

/// A bridge served by `apricot::bridge::server` on loopback, behind a proxy.
pub struct Served {
    pub bridge: Arc<dyn RobotBridge>,
    scripted: Arc<dyn Scripted>,
    server: Option<server::Running>,
    pub proxy: Proxy,
    http: reqwest::Client,
    /// The robot's own process, ended with the rig.
    _robot: Option<ChildGuard>,
}

/// The simulator served.
pub type SimRig = Served;

pub struct ChildGuard(pub std::process::Child);

impl Drop for ChildGuard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

impl Served {
    pub async fn new(bridge: Arc<dyn RobotBridge>, scripted: Arc<dyn Scripted>, robot: Option<ChildGuard>) -> Served {
        let server = Self::serve(&bridge, &scripted).await;
        let proxy = Proxy::start(server.addr).await;
        Served { bridge, scripted, server: Some(server), proxy, http: reqwest::Client::new(), _robot: robot }
    }

    /// The simulator before the bundled case's first scenario, no time per action.
    pub async fn start() -> Served {
        let (bridge, control) = simulator(Home::paper(), &scenario(), Duration::ZERO).unwrap();
        Served::new(Arc::new(bridge), Arc::new(control), None).await
    }

    async fn serve(bridge: &Arc<dyn RobotBridge>, scripted: &Arc<dyn Scripted>) -> server::Running {
        let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
        server::start(listener, bridge.clone(), TOKEN, Some(scripted.clone())).unwrap()
    }

    pub fn url(&self) -> String {
        format!("http://{}", self.proxy.addr)
    }

    /// A POST to a simulator endpoint, which must succeed. Right after a `cut` the rig's own
    /// pooled connection is dead too: a request that could not be sent goes once more.
    async fn sim(&self, path: &str, body: String) {
        let send = || {
            self.http
                .post(format!("{}{path}", self.url()))
                .bearer_auth(TOKEN)
                .header("content-type", "application/json")
                .body(body.clone())
                .send()
        };
        let r = match send().await {
            Ok(r) => r,
            Err(e) if e.is_request() => send().await.unwrap(),
            Err(e) => panic!("{path}: {e}"),
        };
        assert!(r.status().is_success(), "{path}: {}", r.text().await.unwrap());
    }
}

impl Rig for Served {
    fn client(&self, token: Option<&str>) -> HttpBridge {
        HttpBridge::new(&self.url(), token.map(String::from), patient()).unwrap()
    }

    async fn script(&self, script: &Script) {
        self.sim("/v1/sim/script", serde_json::to_string(script).unwrap()).await
    }

    async fn hold(&self, on: bool) {
        self.sim("/v1/sim/hold", format!(r#"{{"hold":{on}}}"#)).await
    }

    async fn disturb(&self, d: &Disturbance) {
        self.sim("/v1/sim/disturb", serde_json::to_string(d).unwrap()).await
    }

    fn cut(&self) {
        self.proxy.cut()
    }

    async fn restart(&mut self) {
        if let Some(s) = self.server.take() {
            s.stop().await;
        }
        self.proxy.cut();
        let server = Self::serve(&self.bridge, &self.scripted).await;
        self.proxy.point_at(server.addr);
        self.server = Some(server);
    }
}

/// The ROS 1 peer before a fake Stretch of its own (`scripts/fake_stretch.py` under a fresh
/// namespace), or None when no roscore answers on localhost:11311 — which fails under CI.
#[cfg(feature = "ros1")]
pub async fn ros_rig() -> Option<Served> {
    use apricot::bridge::plans::Executor;
    use apricot::bridge::ros1::Ros1Control;
    let (robot, guard) = ros_robot().await?;
    let control = Arc::new(Ros1Control(robot.clone()));
    Some(Served::new(Arc::new(Executor::new(robot)), control, Some(guard)).await)
}

/// The ROS master every ROS test but the master-restart one shares (`.ci/run` starts it).
#[cfg(feature = "ros1")]
pub const MASTER: &str = "127.0.0.1:11311";

/// A fake Stretch under `ns`, registered with the master at `master` (host:port) and ready.
#[cfg(feature = "ros1")]
pub fn fake_stretch(master: &str, ns: &str) -> ChildGuard {
    use std::io::BufRead;
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/fake_stretch.py");
    let mut child = std::process::Command::new("/usr/bin/python3")
        .args([script, "--ns", ns])
        .env("ROS_MASTER_URI", format!("http://{master}"))
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("/usr/bin/python3 with rospy (Debian's python3-rospy)");
    let mut line = String::new();
    std::io::BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
    let guard = ChildGuard(child);
    assert!(line.contains("ready"), "fake_stretch did not start: {line:?}");
    guard
}

/// A name no other test of this run uses (`what` then the process and a counter).
#[cfg(feature = "ros1")]
pub fn unique(what: &str) -> String {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    format!("/{what}_{}_{}", std::process::id(), NEXT.fetch_add(1, Ordering::Relaxed))
}

/// The ROS 1 peer's robot under `ns`, through the master at `master` (host:port).
#[cfg(feature = "ros1")]
pub async fn ros_peer(master: &str, ns: &str) -> Arc<apricot::bridge::ros1::Ros1Robot> {
    let robot = apricot::bridge::ros1::Ros1Robot::connect(
        &format!("http://{master}"),
        &unique("apricot_test"),
        ns,
        apricot::bridge::ros1::DEFAULT_STOP,
        Fridge3D::builtin().unwrap(),
        Home::paper().layout.clone(),
    )
    .await
    .unwrap();
    Arc::new(robot)
}

/// Whether a roscore answers on `MASTER`; without one (outside CI) the ROS tests are skipped.
#[cfg(feature = "ros1")]
pub fn roscore_up() -> bool {
    if std::net::TcpStream::connect_timeout(&MASTER.parse().unwrap(), Duration::from_secs(1)).is_ok() {
        return true;
    }
    assert!(std::env::var("CI").map_or(true, |v| v != "true"), "no roscore on {MASTER}: CI must start one (.ci/run)");
    eprintln!("note: no roscore on {MASTER}; the ROS 1 bridge tests are skipped (start roscore to run them)");
    false
}

/// The ROS 1 peer's robot before a fake Stretch of its own, and the fake's process; None as
/// for `ros_rig`.
#[cfg(feature = "ros1")]
pub async fn ros_robot() -> Option<(Arc<apricot::bridge::ros1::Ros1Robot>, ChildGuard)> {
    if !roscore_up() {
        return None;
    }
    let ns = unique("fake_stretch");
    let guard = fake_stretch(MASTER, &ns);
    Some((ros_peer(MASTER, &ns).await, guard))
}
