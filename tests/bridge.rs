//! The robot bridge as another program sees it: protocol v1 over loopback HTTP. `contract`
//! holds what every bridge must do (a plan runs, an action fails, the world is stale, e-stop
//! mid-action, a restart or a dropped connection mid-plan, a missing or wrong token, a resubmitted
//! plan, a plan conflict), run against the simulator; `wire` checks the HTTP details
//! (problem+json, ETag, Last-Event-ID, the OpenAPI file, the binary, a malformed or silent peer).
//! With the `ros1` feature the contract runs against the ROS 1 peer too, each test before a fake
//! Stretch of its own (skipped with a note when no roscore runs, except under CI).

#[path = "common/bridge_rig.rs"]
mod rig;

use apricot::bridge::sim::{Disturbance, Fault, Put, Script};
use apricot::bridge::{BridgeError, COUNTER, Event, EventKind, PlanState, RobotBridge};
use rig::{Rig, TOKEN, all_events, finished, plan_for, request, until};

/// The kinds of `events`, as their SSE names.
fn kinds(events: &[Event]) -> Vec<&'static str> {
    events.iter().map(|e| e.kind.name()).collect()
}

/// Ids count from 1 with no gap and no repeat.
fn assert_numbered(events: &[Event]) {
    let ids: Vec<u64> = events.iter().map(|e| e.id).collect();
    assert_eq!(ids, (1..=events.len() as u64).collect::<Vec<_>>(), "{events:#?}");
}

/// How many times each action was started.
fn starts(events: &[Event], n: usize) -> Vec<usize> {
    let mut count = vec![0; n];
    for e in events {
        if let EventKind::ActionStarted { action, .. } = e.kind {
            count[action] += 1;
        }
    }
    count
}

fn finish_of(events: &[Event]) -> (PlanState, Option<String>) {
    match &events.last().expect("events").kind {
        EventKind::PlanFinished { state, reason } => (*state, reason.clone()),
        other => panic!("the last event is {other:?}"),
    }
}

/// The tests every bridge passes, each a function of the rig it runs on.
mod contract {
    use super::*;

    /// A client with the token, the world as it is, and a plan that puts every counter object away.
    async fn begin(
        rig: &impl Rig,
    ) -> (apricot::bridge::client::HttpBridge, apricot::bridge::WorldView, Vec<apricot::bridge::PlanAction>) {
        let bridge = rig.client(Some(TOKEN));
        let world = bridge.world().await.unwrap();
        let actions = plan_for(&world);
        (bridge, world, actions)
    }

    pub async fn a_plan_runs_and_the_world_shows_it(rig: &mut impl Rig) {
        let bridge = rig.client(Some(TOKEN));
        let world = bridge.world().await.unwrap();
        assert_eq!(world.objects.iter().filter(|o| o.location == COUNTER).count(), 6, "{world:?}");
        let actions = plan_for(&world);
        let submitted = bridge.submit(request("all", &world, actions.clone())).await.unwrap();
        assert!(submitted.created);
        let events = all_events(&bridge, "all").await;
        assert_numbered(&events);
        assert_eq!(starts(&events, 6), vec![1; 6]);
        assert_eq!(finish_of(&events), (PlanState::Succeeded, None));
        assert_eq!(kinds(&events[..4]), ["action_started", "action_succeeded", "world_changed", "action_started"]);
        let status = bridge.plan("all".into()).await.unwrap();
        assert_eq!(status.state, PlanState::Succeeded);
        let after = bridge.world().await.unwrap();
        assert!(after.revision > world.revision);
        for a in &actions {
            let seen: Vec<_> = after.objects.iter().filter(|o| o.name == a.object).collect();
            assert_eq!(seen.len(), 1, "{} once", a.object);
            assert_eq!(seen[0].location, a.location);
            let p = seen[0].pose.unwrap();
            assert!((p.x - a.pose.x).abs() < 1e-6 && (p.y - a.pose.y).abs() < 1e-6, "{p:?} vs {:?}", a.pose);
        }
    }

    pub async fn a_failed_action_ends_the_plan_and_can_be_retried(rig: &mut impl Rig) {
        let (bridge, world, actions) = begin(rig).await;
        let second = actions[1].object.clone();
        rig.script(&Script { faults: vec![Fault::GraspFailure { object: second.clone() }], ..Script::default() }).await;
        bridge.submit(request("p1", &world, actions.clone())).await.unwrap();
        let events = all_events(&bridge, "p1").await;
        assert_numbered(&events);
        let failed = events.iter().find_map(|e| match &e.kind {
            EventKind::ActionFailed { action, failure, .. } => Some((*action, failure.reason.clone())),
            _ => None,
        });
        assert_eq!(failed, Some((1, "grasp-failed".to_string())));
        assert_eq!(finish_of(&events), (PlanState::Failed, Some("action-failed".into())));
        let status = bridge.plan("p1".into()).await.unwrap();
        let states: Vec<_> = status.actions.iter().map(|a| format!("{:?}", a.state)).collect();
        assert_eq!(states, ["Succeeded", "Failed", "NotRun", "NotRun", "NotRun", "NotRun"]);
        // The object is still on the counter; the rest is sent again for the world as it is.
        let now = bridge.world().await.unwrap();
        assert!(now.objects.iter().any(|o| o.name == second && o.location == COUNTER));
        let rest = plan_for(&now);
        assert_eq!(rest.len(), 5);
        bridge.submit(request("p2", &now, rest)).await.unwrap();
        assert_eq!(finish_of(&all_events(&bridge, "p2").await).0, PlanState::Succeeded);
    }

    pub async fn a_dropped_object_is_back_on_the_counter(rig: &mut impl Rig) {
        let (bridge, world, actions) = begin(rig).await;
        let first = actions[0].object.clone();
        rig.script(&Script { faults: vec![Fault::Drop { object: first.clone() }], ..Script::default() }).await;
        bridge.submit(request("drop", &world, actions)).await.unwrap();
        let events = all_events(&bridge, "drop").await;
        assert!(
            events
                .iter()
                .any(|e| matches!(&e.kind, EventKind::ActionFailed { failure, .. } if failure.reason == "dropped"))
        );
        let now = bridge.world().await.unwrap();
        assert!(now.objects.iter().any(|o| o.name == first && o.location == COUNTER));
    }

    pub async fn a_plan_for_a_stale_world_is_refused(rig: &mut impl Rig) {
        let (bridge, world, actions) = begin(rig).await;
        rig.disturb(&Disturbance {
            add: vec![Put { object: "lettuce".into(), location: "left side of top shelf".into() }],
            ..Disturbance::default()
        })
        .await;
        let e = bridge.submit(request("old", &world, actions)).await.unwrap_err();
        assert_eq!(e, BridgeError::StaleWorld { planned: world.revision, current: world.revision + 1 });
        let now = bridge.world().await.unwrap();
        assert!(now.objects.iter().any(|o| o.name == "lettuce" && o.location == "left side of top shelf"));
        bridge.submit(request("new", &now, plan_for(&now))).await.unwrap();
        assert_eq!(finish_of(&all_events(&bridge, "new").await).0, PlanState::Succeeded);
    }

    pub async fn a_person_who_changes_the_fridge_mid_plan_stops_it(rig: &mut impl Rig) {
        let bridge = rig.client(Some(TOKEN));
        let world = bridge.world().await.unwrap();
        let script = Script {
            disturbances: vec![Disturbance {
                after_actions: 1,
                remove: vec!["mango".into()],
                ..Disturbance::default()
            }],
            ..Script::default()
        };
        rig.script(&script).await;
        bridge.submit(request("moved", &world, plan_for(&world))).await.unwrap();
        let events = all_events(&bridge, "moved").await;
        assert_eq!(kinds(&events), ["action_started", "action_succeeded", "world_changed", "plan_finished"]);
        let EventKind::WorldChanged { changes, by_robot, .. } = &events[2].kind else { unreachable!() };
        assert!(!by_robot);
        assert!(changes.iter().any(|c| c == "removed mango from the left side of bottom shelf"), "{changes:?}");
        assert_eq!(finish_of(&events), (PlanState::Cancelled, Some("world-changed".into())));
    }

    /// Plan `id` submitted with every action held at its start, its stream past the first
    /// `action_started` (and nothing else).
    async fn held_at_first_action(
        rig: &impl Rig,
        id: &str,
    ) -> (apricot::bridge::client::HttpBridge, apricot::bridge::Events) {
        let (bridge, world, actions) = begin(rig).await;
        rig.hold(true).await;
        bridge.submit(request(id, &world, actions)).await.unwrap();
        let mut events = bridge.events(id.into(), 0).await.unwrap();
        let first = until(&mut events, |e| e.kind.name() == "action_started").await;
        assert_eq!(first.len(), 1);
        (bridge, events)
    }

    /// The e-stop preempts the action in motion: the robot is still held in that action (it
    /// would never end by itself), yet it fails `estopped` and the plan ends, and nothing of it
    /// is ever reported as succeeded.
    pub async fn an_estop_mid_action_halts_it(rig: &mut impl Rig) {
        let (bridge, mut events) = held_at_first_action(rig, "stopped").await;
        let first = bridge.plan("stopped".into()).await.unwrap().actions[0].object.clone();
        bridge.estop().await.unwrap();
        let rest = until(&mut events, finished).await;
        assert_eq!(kinds(&rest), ["action_failed", "plan_finished"], "{rest:#?}");
        assert!(
            matches!(&rest[0].kind, EventKind::ActionFailed { action: 0, failure, .. } if failure.reason == "estopped"),
            "{rest:#?}"
        );
        assert_eq!(finish_of(&rest), (PlanState::Cancelled, Some("estop".into())));
        rig.hold(false).await;
        // Released, the halted action still never completes: its object is on the counter.
        let now = bridge.world().await.unwrap();
        assert!(now.objects.iter().any(|o| o.name == first && o.location == COUNTER), "{now:?}");
        let status = bridge.plan("stopped".into()).await.unwrap();
        let states: Vec<_> = status.actions.iter().map(|a| format!("{:?}", a.state)).collect();
        assert_eq!(states, ["Failed", "NotRun", "NotRun", "NotRun", "NotRun", "NotRun"]);
        assert_eq!(status.actions[0].reason.as_deref(), Some("estopped"));
        assert_eq!(bridge.submit(request("after", &now, plan_for(&now))).await.unwrap_err(), BridgeError::Estopped);
        bridge.reset().await.unwrap();
        bridge.submit(request("after", &now, plan_for(&now))).await.unwrap();
        let after = all_events(&bridge, "after").await;
        assert_eq!(starts(&after, 6), vec![1; 6]);
        assert_eq!(finish_of(&after).0, PlanState::Succeeded);
    }

    /// Perception a few millimetres off on every look (5 mm, drawn anew each time): a whole plan
    /// runs, every change is the robot's own, and looking again does not make a new revision.
    pub async fn plans_run_cleanly_with_pose_noise(rig: &mut impl Rig) {
        rig.script(&Script { pose_noise: Some(0.005), ..Script::default() }).await;
        let bridge = rig.client(Some(TOKEN));
        let caps = bridge.capabilities().await.unwrap();
        assert!(caps.pose_tolerance >= 0.01, "{caps:?}");
        let world = bridge.world().await.unwrap();
        for _ in 0..5 {
            assert_eq!(bridge.world().await.unwrap().revision, world.revision, "noise alone is no change");
        }
        bridge.submit(request("noisy", &world, plan_for(&world))).await.unwrap();
        let events = all_events(&bridge, "noisy").await;
        assert_eq!(starts(&events, 6), vec![1; 6]);
        assert_eq!(finish_of(&events), (PlanState::Succeeded, None), "{events:#?}");
        for e in &events {
            if let EventKind::WorldChanged { by_robot, changes, .. } = &e.kind {
                assert!(*by_robot, "{changes:?}");
                assert_eq!(changes.len(), 1, "only the robot's own move: {changes:?}");
            }
        }
        let after = bridge.world().await.unwrap();
        assert!(after.objects.iter().all(|o| o.location != COUNTER), "{after:?}");
        assert_eq!(bridge.world().await.unwrap().revision, after.revision);
    }

    pub async fn a_cancelled_plan_ends_after_the_running_action(rig: &mut impl Rig) {
        let (bridge, mut events) = held_at_first_action(rig, "c").await;
        bridge.cancel("c".into()).await.unwrap();
        rig.hold(false).await;
        assert_eq!(finish_of(&until(&mut events, finished).await), (PlanState::Cancelled, Some("cancelled".into())));
        let status = bridge.plan("c".into()).await.unwrap();
        assert_eq!(status.actions.iter().filter(|a| format!("{:?}", a.state) == "Succeeded").count(), 1);
    }

    /// A connection that drops (`restart`: the server goes away and comes back) while an action
    /// runs: the stream resumes where it was, no event is lost or repeated, no action runs twice.
    pub async fn the_stream_resumes_after_a_break_mid_plan(rig: &mut impl Rig, restart: bool) {
        let (bridge, world, actions) = begin(rig).await;
        rig.hold(true).await;
        bridge.submit(request("resumed", &world, actions.clone())).await.unwrap();
        let mut events = bridge.events("resumed".into(), 0).await.unwrap();
        let mut seen = until(&mut events, |e| e.kind.name() == "action_started").await;
        if restart {
            rig.restart().await;
        } else {
            rig.cut();
        }
        // The plan is sent again after the break too, as a console that lost its answer would.
        assert!(!bridge.submit(request("resumed", &world, actions)).await.unwrap().created);
        rig.hold(false).await;
        seen.extend(until(&mut events, finished).await);
        assert_numbered(&seen);
        assert_eq!(starts(&seen, 6), vec![1; 6]);
        assert_eq!(finish_of(&seen).0, PlanState::Succeeded);
        let now = bridge.world().await.unwrap();
        assert!(now.objects.iter().all(|o| o.location != COUNTER), "{now:?}");
        assert_eq!(now.objects.len(), world.objects.len());
    }

    pub async fn a_missing_or_wrong_token_is_refused(rig: &mut impl Rig) {
        for token in [None, Some("wrong")] {
            let bridge = rig.client(token);
            assert_eq!(bridge.world().await.unwrap_err(), BridgeError::Unauthorized, "{token:?}");
            assert_eq!(bridge.estop().await.unwrap_err(), BridgeError::Unauthorized);
            bridge.health().await.unwrap();
        }
        // Nothing was stopped by the refused call.
        let bridge = rig.client(Some(TOKEN));
        let world = bridge.world().await.unwrap();
        bridge.submit(request("ok", &world, plan_for(&world))).await.unwrap();
    }

    pub async fn a_plan_sent_twice_runs_once(rig: &mut impl Rig) {
        let bridge = rig.client(Some(TOKEN));
        let world = bridge.world().await.unwrap();
        let plan = request("twice", &world, plan_for(&world));
        assert!(bridge.submit(plan.clone()).await.unwrap().created);
        let again = bridge.submit(plan.clone()).await.unwrap();
        assert!(!again.created);
        assert_eq!(again.status.id, "twice");
        let events = all_events(&bridge, "twice").await;
        assert_eq!(starts(&events, 6), vec![1; 6]);
        // After it finished, too: the same plan, not run again.
        let late = bridge.submit(plan.clone()).await.unwrap();
        assert!(!late.created && late.status.state == PlanState::Succeeded);
        let mut other = plan;
        other.actions.pop();
        assert_eq!(bridge.submit(other).await.unwrap_err(), BridgeError::PlanIdTaken("twice".into()));
    }

    pub async fn a_second_plan_while_one_runs_is_a_conflict(rig: &mut impl Rig) {
        let bridge = rig.client(Some(TOKEN));
        let world = bridge.world().await.unwrap();
        rig.hold(true).await;
        bridge.submit(request("first", &world, plan_for(&world))).await.unwrap();
        let e = bridge.submit(request("second", &world, plan_for(&world))).await.unwrap_err();
        assert_eq!(e, BridgeError::PlanConflict { running: "first".into() });
        assert!(e.to_string().contains("plan first is still running"), "{e}");
        rig.hold(false).await;
        assert_eq!(finish_of(&all_events(&bridge, "first").await).0, PlanState::Succeeded);
        assert!(matches!(bridge.plan("second".into()).await.unwrap_err(), BridgeError::NotFound(_)));
    }
}

/// Runs each contract test against a fresh rig made by `$make` (None: skipped, said why).
macro_rules! contract_on {
    (@cases $make:expr; $($name:ident),*) => {
        $(
            #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
            async fn $name() {
                let Some(mut rig) = $make else { return };
                contract::$name(&mut rig).await;
            }
        )*
    };
    ($module:ident, $make:expr) => {
        mod $module {
            use super::*;

            contract_on!(@cases $make;
                a_plan_runs_and_the_world_shows_it,
                a_failed_action_ends_the_plan_and_can_be_retried,
                a_dropped_object_is_back_on_the_counter,
                a_plan_for_a_stale_world_is_refused,
                a_person_who_changes_the_fridge_mid_plan_stops_it,
                an_estop_mid_action_halts_it,
                a_cancelled_plan_ends_after_the_running_action,
                plans_run_cleanly_with_pose_noise,
                a_missing_or_wrong_token_is_refused,
                a_plan_sent_twice_runs_once,
                a_second_plan_while_one_runs_is_a_conflict
            );

            #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
            async fn the_stream_resumes_after_a_dropped_connection_mid_plan() {
                let Some(mut rig) = $make else { return };
                contract::the_stream_resumes_after_a_break_mid_plan(&mut rig, false).await;
            }

            #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
            async fn the_stream_resumes_after_a_bridge_restart_mid_plan() {
                let Some(mut rig) = $make else { return };
                contract::the_stream_resumes_after_a_break_mid_plan(&mut rig, true).await;
            }
        }
    };
}

contract_on!(sim, Some(rig::SimRig::start().await));
#[cfg(feature = "ros1")]
contract_on!(ros1, rig::ros_rig().await);

/// The ROS 1 peer's halt reaches the robot: a skill held in motion on the fake Stretch ends
/// `estopped` when the peer calls the robot's stop, though nothing else releases it.
#[cfg(feature = "ros1")]
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_ros1_halt_calls_the_robots_stop_and_preempts_the_skill() {
    use apricot::bridge::plans::Robot;
    use apricot::bridge::ros1::Ros1Control;
    use apricot::bridge::sim::Scripted;
    let Some((robot, _guard)) = rig::ros_robot().await else { return };
    let world = robot.observe().await.unwrap();
    let view = apricot::bridge::WorldView { revision: 1, objects: world };
    let action = plan_for(&view).remove(0);
    Ros1Control(robot.clone()).hold(true).await.unwrap();
    let acting = {
        let (robot, action) = (robot.clone(), action.clone());
        tokio::spawn(async move { robot.act(&action).await })
    };
    // The skill is in flight and held; only the robot's stop can end it.
    tokio::time::sleep(std::time::Duration::from_millis(300)).await;
    assert!(!acting.is_finished());
    robot.halt().await.unwrap();
    let failure = tokio::time::timeout(std::time::Duration::from_secs(30), acting).await.unwrap().unwrap().unwrap_err();
    assert_eq!(failure.reason, "estopped", "{failure:?}");
    let now = robot.observe().await.unwrap();
    assert!(now.iter().any(|o| o.name == action.object && o.location == COUNTER), "{now:?}");
}

/// The peer's health (`GET /v1/health`) on `served`.
#[cfg(feature = "ros1")]
async fn health_of(served: &rig::Served) -> serde_json::Value {
    let r = reqwest::get(format!("{}/v1/health", served.url())).await.unwrap();
    serde_json::from_slice(&r.bytes().await.unwrap()).unwrap()
}

/// The world as `robot` sees it, once it answers again (up to 20 s: the peer connects again at
/// the next call after the link broke).
#[cfg(feature = "ros1")]
async fn seen_again(robot: &std::sync::Arc<apricot::bridge::ros1::Ros1Robot>) -> Vec<apricot::bridge::WorldObject> {
    use apricot::bridge::plans::Robot;
    let mut last = String::new();
    for _ in 0..80 {
        match robot.observe().await {
            Ok(world) => return world,
            Err(e) => last = e,
        }
        tokio::time::sleep(std::time::Duration::from_millis(250)).await;
    }
    panic!("the peer never reached the robot again: {last}");
}

/// When the robot's node restarts, the peer's link goes down (health says so, and what the last
/// try said), then comes back by itself: the world is read and an action taken, with no restart
/// of the bridge.
#[cfg(feature = "ros1")]
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_ros1_peer_connects_again_when_the_robots_node_restarts() {
    use apricot::bridge::plans::{Executor, Robot};
    use apricot::bridge::ros1::Ros1Control;
    if !rig::roscore_up() {
        return;
    }
    let ns = rig::unique("fake_stretch");
    let fake = rig::fake_stretch(rig::MASTER, &ns);
    let robot = rig::ros_peer(rig::MASTER, &ns).await;
    let served = rig::Served::new(
        std::sync::Arc::new(Executor::new(robot.clone())),
        std::sync::Arc::new(Ros1Control(robot.clone())),
        None,
    )
    .await;
    let h = health_of(&served).await;
    assert_eq!((h["robot"].as_str(), h["link"]["state"].as_str()), (Some("ok"), Some("up")), "{h}");
    drop(fake);
    assert!(robot.observe().await.is_err(), "the robot's node is gone");
    let h = health_of(&served).await;
    assert_eq!(h["link"]["state"].as_str(), Some("down"), "{h}");
    assert!(h["robot"].as_str().unwrap().starts_with("unavailable"), "{h}");
    assert!(h["link"]["summary"].as_str().unwrap().contains(&ns), "{h}");
    assert!(h["link"]["tries"].as_u64().unwrap() >= 1, "{h}");
    let _fake = rig::fake_stretch(rig::MASTER, &ns);
    // Callers who find the link down at once make one connection between them, and all see.
    let looks = futures::future::join_all((0..4).map(|_| robot.observe())).await;
    assert!(looks.iter().all(Result::is_ok), "{looks:?}");
    let world = seen_again(&robot).await;
    let view = apricot::bridge::WorldView { revision: 1, objects: world };
    robot.act(&plan_for(&view).remove(0)).await.unwrap();
    let h = health_of(&served).await;
    assert_eq!((h["robot"].as_str(), h["link"]["state"].as_str()), (Some("ok"), Some("up")), "{h}");
}

/// The service types catkin builds from `ros/apricot_stretch` (`.ci/run` builds the package into
/// `APRICOT_CATKIN_DEVEL`) have the checksums the peer sends, so a robot node built with catkin
/// and the bridge agree on the wire.
#[cfg(feature = "ros1")]
#[test]
fn catkins_service_types_match_the_peers() {
    let Ok(devel) = std::env::var("APRICOT_CATKIN_DEVEL") else {
        assert!(std::env::var("CI").map_or(true, |v| v != "true"), "CI must build ros/apricot_stretch (.ci/run)");
        eprintln!("note: APRICOT_CATKIN_DEVEL is not set; catkin's build of ros/apricot_stretch is not checked");
        return;
    };
    let ours = apricot::bridge::ros1::service_checksums();
    let names: Vec<&str> = ours.iter().map(|(name, _)| name.rsplit('/').next().unwrap()).collect();
    let script = format!(
        "import apricot_stretch.srv as s\nfor n in {names:?}:\n    t = getattr(s, n)\n    print(t._type, t._md5sum)"
    );
    let out = std::process::Command::new("/usr/bin/python3")
        .args(["-c", &script])
        .env("PYTHONPATH", format!("{devel}/lib/python3/dist-packages"))
        .output()
        .expect("/usr/bin/python3");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let theirs: Vec<(String, String)> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_once(' ').map(|(a, b)| (a.to_string(), b.to_string())))
        .collect();
    let ours: Vec<(String, String)> = ours.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
    assert_eq!(theirs, ours);
}

/// A ROS master of this test's own on a free port (`rosmaster --core`), answering.
#[cfg(feature = "ros1")]
fn own_master(port: u16) -> rig::ChildGuard {
    let child = std::process::Command::new("rosmaster")
        .args(["--core", "-p", &port.to_string()])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("rosmaster (Debian's ros-core)");
    let guard = rig::ChildGuard(child);
    let addr: std::net::SocketAddr = format!("127.0.0.1:{port}").parse().unwrap();
    for _ in 0..100 {
        if std::net::TcpStream::connect_timeout(&addr, std::time::Duration::from_millis(200)).is_ok() {
            return guard;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    panic!("rosmaster did not answer on port {port}");
}

/// When the ROS master restarts (and the robot's node with it, as a launch file respawns it),
/// the peer registers again and reaches the robot, with no restart of the bridge.
#[cfg(feature = "ros1")]
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_ros1_peer_connects_again_when_the_master_restarts() {
    use apricot::bridge::plans::Robot;
    if !rig::roscore_up() {
        return;
    }
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let master_at = format!("127.0.0.1:{port}");
    let ns = rig::unique("fake_stretch");
    let (master, fake) = (own_master(port), rig::fake_stretch(&master_at, &ns));
    let robot = rig::ros_peer(&master_at, &ns).await;
    let before = robot.observe().await.unwrap();
    drop((fake, master));
    assert!(robot.observe().await.is_err(), "the master and the robot are gone");
    assert_eq!(robot.link().unwrap().state, apricot::bridge::LinkState::Down);
    let _master = own_master(port);
    let _fake = rig::fake_stretch(&master_at, &ns);
    assert_eq!(seen_again(&robot).await, before, "the same robot, seen again");
    assert_eq!(robot.link().unwrap().state, apricot::bridge::LinkState::Up);
}

/// The HTTP details, on the simulator's server and on peers that misbehave.
mod wire {
    use super::*;
    use apricot::bridge::client::{HttpBridge, Patience};
    use std::io::{BufRead, BufReader};
    use std::time::Duration;
    use tokio::io::{AsyncReadExt, AsyncWriteExt};

    async fn raw(rig: &rig::SimRig, method: &str, path: &str, token: Option<&str>) -> reqwest::RequestBuilder {
        let r = reqwest::Client::new().request(method.parse().unwrap(), format!("{}{path}", rig.url()));
        match token {
            Some(t) => r.bearer_auth(t),
            None => r,
        }
    }

    /// (status, content type, body as JSON) of a request.
    async fn answer(r: reqwest::RequestBuilder) -> (u16, String, serde_json::Value) {
        let response = r.send().await.unwrap();
        let status = response.status().as_u16();
        let kind = response.headers().get("content-type").map(|v| v.to_str().unwrap().to_string()).unwrap_or_default();
        let body = response.bytes().await.unwrap();
        (status, kind, serde_json::from_slice(&body).unwrap_or(serde_json::Value::Null))
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn problems_are_rfc9457_and_their_type_ends_in_the_name() {
        let rig = rig::SimRig::start().await;
        let (status, kind, body) = answer(raw(&rig, "GET", "/v1/world", None).await).await;
        assert_eq!((status, kind.as_str()), (401, "application/problem+json"));
        assert!(body["type"].as_str().unwrap().ends_with(":unauthorized"), "{body}");
        assert_eq!(body["status"], 401);
        let (status, ..) = answer(raw(&rig, "GET", "/v1/health", None).await).await;
        assert_eq!(status, 200);
        let plan = r#"{"id": "x", "world_revision": 0, "actions": [{"kind": "pick_and_place", "object": "fanta"}]}"#;
        let r = raw(&rig, "POST", "/v1/plans", Some(TOKEN)).await.header("content-type", "application/json").body(plan);
        let (status, kind, body) = answer(r).await;
        assert_eq!((status, kind.as_str()), (400, "application/problem+json"));
        assert!(body["type"].as_str().unwrap().ends_with(":bad-request"), "{body}");
        assert!(body["detail"].as_str().unwrap().contains("missing field `location`"), "{body}");
        let r = raw(&rig, "POST", "/v1/plans", Some(TOKEN))
            .await
            .header("content-type", "application/json")
            .body(serde_json::to_string(&request("stale", &rig.bridge.world().await.unwrap(), vec![])).unwrap());
        let (_, _, body) = answer(r).await;
        assert!(body["detail"].as_str().unwrap().contains("actions: a plan needs at least one action"), "{body}");
        let world = rig.bridge.world().await.unwrap();
        let mut plan = request("stale", &world, plan_for(&world));
        plan.world_revision += 7;
        let r = raw(&rig, "POST", "/v1/plans", Some(TOKEN))
            .await
            .header("content-type", "application/json")
            .body(serde_json::to_string(&plan).unwrap());
        let (status, _, body) = answer(r).await;
        assert_eq!(status, 409);
        assert!(body["type"].as_str().unwrap().ends_with(":stale-world"), "{body}");
        assert_eq!(body["current_revision"], world.revision);
        let (status, _, body) = answer(raw(&rig, "GET", "/v1/plans/nope", Some(TOKEN)).await).await;
        assert_eq!(status, 404);
        assert!(body["detail"].as_str().unwrap().contains("no plan with id 'nope'"), "{body}");
    }

    /// A fresh simulator that has run plan `id` (every counter object put away) to its end: the
    /// rig, a client, and the plan's events.
    async fn finished_plan(id: &str) -> (rig::SimRig, HttpBridge, Vec<Event>) {
        let rig = rig::SimRig::start().await;
        let bridge = rig.client(Some(TOKEN));
        let world = bridge.world().await.unwrap();
        bridge.submit(request(id, &world, plan_for(&world))).await.unwrap();
        let events = all_events(&bridge, id).await;
        (rig, bridge, events)
    }

    /// A finished plan's stream resumed past its end is 204 (an EventSource stops there), and
    /// the client's stream for it ends at once.
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn a_finished_stream_resumed_past_its_end_is_204() {
        use futures::StreamExt;
        let (rig, bridge, events) = finished_plan("over").await;
        let last = events.len().to_string();
        let r = raw(&rig, "GET", "/v1/plans/over/events", Some(TOKEN)).await.header("last-event-id", last.as_str());
        assert_eq!(r.send().await.unwrap().status(), 204);
        let r = raw(&rig, "GET", "/v1/plans/over/events", Some(TOKEN)).await.header("last-event-id", "1");
        assert_eq!(r.send().await.unwrap().status(), 200, "events remain after 1");
        let mut rest = bridge.events("over".into(), events.len() as u64).await.unwrap();
        assert!(rest.next().await.is_none());
    }

    /// Each class of bad request has its status and a problem naming what was wrong.
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn bad_requests_get_their_own_status_codes() {
        let rig = rig::SimRig::start().await;
        let world = rig.bridge.world().await.unwrap();
        let post = |body: String, kind: &'static str| {
            let rig = &rig;
            async move {
                let r = raw(rig, "POST", "/v1/plans", Some(TOKEN)).await.header("content-type", kind).body(body);
                answer(r).await
            }
        };
        let name = |body: &serde_json::Value| body["type"].as_str().unwrap().rsplit(':').next().unwrap().to_string();
        let good = request("ok", &world, plan_for(&world));
        // 415: not JSON.
        let (status, kind, body) = post(serde_json::to_string(&good).unwrap(), "text/plain").await;
        assert_eq!((status, kind.as_str(), name(&body).as_str()), (415, "application/problem+json", "not-json"));
        // 413: over the body limit, and over the actions a plan may have.
        let big = "x".repeat(apricot::bridge::server::MAX_BODY + 1024);
        let (status, _, body) = post(format!("{{\"id\":\"{big}\"}}"), "application/json").await;
        assert_eq!((status, name(&body).as_str()), (413, "too-large"), "{body}");
        let mut long = good.clone();
        long.actions = vec![good.actions[0].clone(); apricot::bridge::plans::MAX_ACTIONS + 1];
        let (status, _, body) = post(serde_json::to_string(&long).unwrap(), "application/json").await;
        assert_eq!((status, name(&body).as_str()), (413, "too-large"), "{body}");
        // 400: an unknown field.
        let mut extra = serde_json::to_value(&good).unwrap();
        extra["priority"] = serde_json::json!(1);
        let (status, _, body) = post(extra.to_string(), "application/json").await;
        assert_eq!(status, 400, "{body}");
        assert!(body["detail"].as_str().unwrap().contains("unknown field `priority`"), "{body}");
        // 422: an object, a place or a pose that is not there, with the action's index.
        for (i, change) in [
            (1, Box::new(|a: &mut apricot::bridge::PlanAction| a.object = "unicorn".into()) as Box<dyn Fn(&mut _)>),
            (2, Box::new(|a: &mut apricot::bridge::PlanAction| a.location = "the attic".into())),
            (3, Box::new(|a: &mut apricot::bridge::PlanAction| a.pose.y += 0.2)),
        ] {
            let mut bad = good.clone();
            change(&mut bad.actions[i]);
            let (status, _, body) = post(serde_json::to_string(&bad).unwrap(), "application/json").await;
            assert_eq!((status, name(&body).as_str()), (422, "invalid-plan"), "{body}");
            assert_eq!(body["action_index"], i, "{body}");
            let e = rig.client(Some(TOKEN)).submit(bad).await.unwrap_err();
            assert!(matches!(e, BridgeError::InvalidPlan { action, .. } if action == i), "{e:?}");
        }
        // 405, with the methods the endpoint takes.
        let response = raw(&rig, "DELETE", "/v1/plans/ok", Some(TOKEN)).await.send().await.unwrap();
        assert_eq!(response.status(), 405);
        assert_eq!(response.headers()["allow"], "GET");
        let (status, _, body) = answer(raw(&rig, "PUT", "/v1/estop", Some(TOKEN)).await).await;
        assert_eq!((status, body["allow"].as_str()), (405, Some("GET, POST")), "{body}");
        // The scheme is matched without regard to case; nothing above ran a plan.
        let r = raw(&rig, "GET", "/v1/world", None).await.header("authorization", format!("bearer {TOKEN}"));
        assert_eq!(answer(r).await.0, 200);
        assert!(rig.bridge.plans(None).await.unwrap().is_empty());
        rig.client(Some(TOKEN)).submit(good).await.unwrap();
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn the_world_has_an_etag_that_changes_with_it() {
        let rig = rig::SimRig::start().await;
        let first = raw(&rig, "GET", "/v1/world", Some(TOKEN)).await.send().await.unwrap();
        let tag = first.headers()["etag"].to_str().unwrap().to_string();
        let again =
            raw(&rig, "GET", "/v1/world", Some(TOKEN)).await.header("if-none-match", &tag).send().await.unwrap();
        assert_eq!(again.status().as_u16(), 304);
        rig.disturb(&Disturbance { remove: vec!["mango".into()], ..Disturbance::default() }).await;
        let changed =
            raw(&rig, "GET", "/v1/world", Some(TOKEN)).await.header("if-none-match", &tag).send().await.unwrap();
        assert_eq!(changed.status().as_u16(), 200);
        assert_ne!(changed.headers()["etag"].to_str().unwrap(), tag);
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn last_event_id_resumes_after_that_event() {
        let (rig, _, all) = finished_plan("r").await;
        let text = raw(&rig, "GET", "/v1/plans/r/events", Some(TOKEN))
            .await
            .header("last-event-id", "3")
            .send()
            .await
            .unwrap()
            .text()
            .await
            .unwrap();
        let ids: Vec<&str> = text.lines().filter_map(|l| l.strip_prefix("id: ")).collect();
        let expected: Vec<String> = (4..=all.len()).map(|i| i.to_string()).collect();
        assert_eq!(ids, expected);
        assert!(text.contains("event: plan_finished\n"), "{text}");
        let (status, _, body) =
            answer(raw(&rig, "GET", "/v1/plans/r/events", Some(TOKEN)).await.header("last-event-id", "x")).await;
        assert_eq!(status, 400);
        assert!(body["detail"].as_str().unwrap().contains("Last-Event-ID"), "{body}");
    }

    /// The (method, path) pairs of docs/bridge.openapi.yaml's `paths`.
    fn documented() -> Vec<(String, String)> {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/bridge.openapi.yaml")).unwrap();
        let mut out = Vec::new();
        let mut path = None;
        let mut inside = false;
        for line in text.lines() {
            if !line.starts_with(' ') {
                inside = line == "paths:";
                continue;
            }
            if !inside {
                continue;
            }
            if let Some(p) = line.strip_prefix("  /").and_then(|p| p.strip_suffix(':')) {
                path = Some(format!("/{p}"));
            } else if let (Some(m), Some(p)) = (line.strip_prefix("    ").and_then(|m| m.strip_suffix(':')), &path)
                && ["get", "post", "put", "delete", "patch"].contains(&m)
            {
                out.push((m.to_string(), p.clone()));
            }
        }
        out
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn the_openapi_file_and_the_served_endpoints_agree() {
        let mut documented = documented();
        let mut served: Vec<(String, String)> =
            apricot::bridge::server::served_paths(true).into_iter().map(|(m, p)| (m.into(), p.into())).collect();
        documented.sort();
        served.sort();
        assert_eq!(documented, served);
        assert!(served.len() >= 12);
        // Each is really answered by its handler, not by the router's fallbacks.
        let rig = rig::SimRig::start().await;
        for (method, path) in &served {
            let path = path.replace("{id}", "nope");
            let r = raw(&rig, &method.to_uppercase(), &path, Some(TOKEN))
                .await
                .header("content-type", "application/json")
                .body("{}");
            let (status, _, body) = answer(r).await;
            let detail = body["detail"].as_str().unwrap_or("");
            assert!(
                !detail.contains("no such endpoint") && !detail.contains("does not take that method"),
                "{method} {path}: {status} {body}"
            );
        }
        let (status, _, body) = answer(raw(&rig, "GET", "/v1/nothing", Some(TOKEN)).await).await;
        assert_eq!(status, 404);
        assert!(body["detail"].as_str().unwrap().contains("no such endpoint"));
    }

    /// A peer on loopback that answers every connection with `reply` (None: never answers),
    /// and how many connections it took.
    async fn peer(reply: Option<&'static str>) -> (String, std::sync::Arc<std::sync::atomic::AtomicUsize>) {
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let addr = listener.local_addr().unwrap();
        let taken = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let count = taken.clone();
        tokio::spawn(async move {
            let mut held = Vec::new();
            while let Ok((mut s, _)) = listener.accept().await {
                count.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                let mut buf = [0u8; 4096];
                let _ = s.read(&mut buf).await;
                if let Some(r) = reply {
                    let _ = s.write_all(r.as_bytes()).await;
                }
                held.push(s);
            }
        });
        (format!("http://{addr}"), taken)
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn malformed_event_data_is_an_error_naming_the_stream() {
        let (url, _) = peer(Some(
            "HTTP/1.1 200 OK\r\ncontent-type: text/event-stream\r\ntransfer-encoding: chunked\r\n\r\n\
             25\r\nid: 1\nevent: action_started\ndata: {\n\n\r\n",
        ))
        .await;
        let bridge = HttpBridge::new(&url, Some(TOKEN.into()), rig::patient()).unwrap();
        let mut events = bridge.events("p".into(), 0).await.unwrap();
        use futures::StreamExt;
        let e = events.next().await.unwrap().unwrap_err();
        assert!(matches!(e, BridgeError::Protocol(_)), "{e:?}");
        let text = e.to_string();
        assert!(text.contains("GET /v1/plans/p/events") && text.contains("data does not read"), "{text}");
        assert!(events.next().await.is_none());
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn a_bridge_that_never_answers_times_out_with_a_clear_message() {
        let (url, taken) = peer(None).await;
        let patience =
            Patience { timeout: Duration::from_millis(200), attempts: 20, backoff: Duration::from_millis(10) };
        let bridge = HttpBridge::new(&url, Some(TOKEN.into()), patience).unwrap();
        let e = bridge.world().await.unwrap_err();
        assert!(matches!(e, BridgeError::Timeout(_)), "{e:?}");
        assert!(e.transient());
        let text = e.to_string();
        assert!(text.contains("did not answer within 200ms") && text.contains("GET /v1/world"), "{text}");
        // Asked once: a bridge that takes calls and says nothing is not asked 20 times.
        assert_eq!(taken.load(std::sync::atomic::Ordering::SeqCst), 1);
        let brief = Patience { attempts: 3, ..patience };
        let gone = HttpBridge::new("http://127.0.0.1:9", None, brief).unwrap();
        let e = gone.world().await.unwrap_err();
        assert!(e.to_string().contains("cannot reach the bridge at http://127.0.0.1:9"), "{e}");
    }

    struct Child(std::process::Child);

    impl Drop for Child {
        fn drop(&mut self) {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }

    fn serve(token: Option<&str>, args: &[&str]) -> std::process::Command {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_apricot"));
        c.args(["bridge", "serve"]).args(args).env_remove("APRICOT_BRIDGE_TOKEN");
        if let Some(t) = token {
            c.env("APRICOT_BRIDGE_TOKEN", t);
        }
        c
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn the_binary_serves_the_protocol_and_needs_a_token() {
        let out = serve(None, &["--sim", "--addr", "127.0.0.1:0"]).output().unwrap();
        assert!(!out.status.success());
        assert!(String::from_utf8_lossy(&out.stderr).contains("APRICOT_BRIDGE_TOKEN is not set"));
        let out = serve(Some(TOKEN), &["--sim", "--addr", "127.0.0.1:0", "--case", "nowhere.json:1"]).output().unwrap();
        assert!(!out.status.success());
        assert!(String::from_utf8_lossy(&out.stderr).contains("nowhere.json"));
        let child = serve(Some(TOKEN), &["--sim", "--addr", "127.0.0.1:0", "--step-ms", "0"])
            .stdout(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let mut child = Child(child);
        let mut line = String::new();
        BufReader::new(child.0.stdout.take().unwrap()).read_line(&mut line).unwrap();
        let url = line.trim().rsplit(' ').next().unwrap().to_string();
        assert!(url.starts_with("http://127.0.0.1:"), "{line}");
        let bridge = HttpBridge::new(&url, Some(TOKEN.into()), rig::patient()).unwrap();
        let world = bridge.world().await.unwrap();
        assert_eq!(world.objects.len(), 10);
        let caps = bridge.capabilities().await.unwrap();
        assert_eq!((caps.robot.as_str(), caps.fridge.half_shelves.len()), ("sim", 6));
        bridge.submit(request("cli", &world, plan_for(&world))).await.unwrap();
        assert_eq!(finish_of(&all_events(&bridge, "cli").await).0, PlanState::Succeeded);
        let stranger = HttpBridge::new(&url, None, rig::patient()).unwrap();
        assert_eq!(stranger.world().await.unwrap_err(), BridgeError::Unauthorized);
    }

    /// `bridge serve --state-dir DIR` started: its client and the process.
    fn durable(dir: &std::path::Path) -> (HttpBridge, Child, String) {
        let child = serve(Some(TOKEN), &["--sim", "--addr", "127.0.0.1:0", "--step-ms", "0", "--state-dir"])
            .arg(dir)
            .stdout(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let mut child = Child(child);
        let mut line = String::new();
        BufReader::new(child.0.stdout.take().unwrap()).read_line(&mut line).unwrap();
        let url = line.trim().rsplit(' ').next().unwrap().to_string();
        assert!(url.starts_with("http://127.0.0.1:"), "{line}");
        (HttpBridge::new(&url, Some(TOKEN.into()), rig::patient()).unwrap(), child, url)
    }

    async fn hold(url: &str, on: bool) {
        let r = reqwest::Client::new()
            .post(format!("{url}/v1/sim/hold"))
            .bearer_auth(TOKEN)
            .header("content-type", "application/json")
            .body(format!(r#"{{"hold":{on}}}"#))
            .send()
            .await
            .unwrap();
        assert!(r.status().is_success());
    }

    /// Killed (SIGKILL) mid-plan and started again on its state folder, the bridge reports the
    /// running plan as aborted, answers a finished plan sent again with 200 without running it,
    /// never gives a revision twice, and, killed again, keeps its e-stop latched.
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn a_bridge_killed_mid_plan_comes_back_with_its_state() {
        let dir = std::env::temp_dir().join(format!("apricot-bridge-state-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let (bridge, mut child, url) = durable(&dir);
        let world = bridge.world().await.unwrap();
        let actions = plan_for(&world);
        let done = request("done", &world, actions[..1].to_vec());
        bridge.submit(done.clone()).await.unwrap();
        let done_events = all_events(&bridge, "done").await;
        assert_eq!(finish_of(&done_events).0, PlanState::Succeeded);
        let now = bridge.world().await.unwrap();
        hold(&url, true).await;
        bridge.submit(request("running", &now, plan_for(&now))).await.unwrap();
        let mut events = bridge.events("running".into(), 0).await.unwrap();
        until(&mut events, |e| e.kind.name() == "action_started").await;
        let running = bridge.plans(Some(PlanState::Running)).await.unwrap();
        assert_eq!(running.iter().map(|p| p.id.as_str()).collect::<Vec<_>>(), ["running"]);
        let last_revision = bridge.world().await.unwrap().revision;
        child.0.kill().unwrap();
        child.0.wait().unwrap();

        let (bridge, mut child, _) = durable(&dir);
        let status = bridge.plan("running".into()).await.unwrap();
        assert_eq!((status.state, status.reason.as_deref()), (PlanState::Aborted, Some("bridge-restarted")));
        assert!(bridge.plans(Some(PlanState::Running)).await.unwrap().is_empty());
        let events = all_events(&bridge, "running").await;
        assert_numbered(&events);
        assert_eq!(kinds(&events), ["action_started", "plan_finished"]);
        // The finished plan sent again: the same plan, with its events, not run again.
        let again = bridge.submit(done.clone()).await.unwrap();
        assert!(!again.created && again.status.state == PlanState::Succeeded);
        assert_eq!(all_events(&bridge, "done").await, done_events);
        let mut other = done;
        other.actions[0].pose.x += 0.05;
        assert_eq!(bridge.submit(other).await.unwrap_err(), BridgeError::PlanIdTaken("done".into()));
        let revision = bridge.world().await.unwrap().revision;
        assert!(revision > last_revision, "revision {revision} after {last_revision}");
        assert!(!bridge.estopped().await.unwrap());
        bridge.estop().await.unwrap();
        child.0.kill().unwrap();
        child.0.wait().unwrap();

        let (bridge, _child, _) = durable(&dir);
        assert!(bridge.estopped().await.unwrap(), "the e-stop stays latched across a crash");
        let world = bridge.world().await.unwrap();
        assert!(world.revision > revision);
        assert_eq!(bridge.submit(request("new", &world, plan_for(&world))).await.unwrap_err(), BridgeError::Estopped);
        bridge.reset().await.unwrap();
        bridge.submit(request("new", &world, plan_for(&world))).await.unwrap();
        assert_eq!(finish_of(&all_events(&bridge, "new").await).0, PlanState::Succeeded);
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// SIGTERM halts the robot (the e-stop, journaled) and ends the bridge cleanly.
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn sigterm_halts_journals_and_exits() {
        let dir = std::env::temp_dir().join(format!("apricot-bridge-term-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let (bridge, mut child, _) = durable(&dir);
        assert!(!bridge.estopped().await.unwrap());
        let pid = child.0.id().to_string();
        assert!(std::process::Command::new("kill").args(["-TERM", &pid]).status().unwrap().success());
        let status = child.0.wait().unwrap();
        assert!(status.success(), "{status:?}");
        let (bridge, _child, _) = durable(&dir);
        assert!(bridge.estopped().await.unwrap(), "stopped by SIGTERM, it comes back stopped");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Health says whether the robot answers and whether the e-stop is latched, without a token.
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn health_reports_the_robot_and_the_estop() {
        let rig = rig::SimRig::start().await;
        let health = || async {
            let r = reqwest::get(format!("{}/v1/health", rig.url())).await.unwrap();
            assert_eq!(r.status(), 200);
            serde_json::from_slice::<serde_json::Value>(&r.bytes().await.unwrap()).unwrap()
        };
        let h = health().await;
        assert_eq!((h["robot"].as_str(), h["estopped"].as_bool()), (Some("ok"), Some(false)), "{h}");
        rig.client(Some(TOKEN)).estop().await.unwrap();
        assert_eq!(health().await["estopped"].as_bool(), Some(true));
        let (code, _, body) = answer(raw(&rig, "GET", "/v1/plans?state=sleeping", Some(TOKEN)).await).await;
        assert_eq!(code, 400, "{body}");
        assert!(body["detail"].as_str().unwrap().contains("'sleeping' is not a plan state"), "{body}");
    }

    #[test]
    fn the_bridge_bench_reports_latency_and_throughput() {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_apricot"))
            .args(["bench", "bridge", "--plans", "5"])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{text}");
        assert!(text.contains("5 plans of one action"), "{text}");
        for line in ["event latency", "submission (POST /v1/plans", "plans per second"] {
            assert!(text.contains(line), "{line}: {text}");
        }
        // Five e-stops, each reaching the robot and failing the action in motion.
        for line in ["e-stop → halt reaches the robot", "e-stop → client has the action_failed"] {
            let row = text.lines().find(|l| l.contains(line)).unwrap_or_else(|| panic!("{line}: {text}"));
            assert!(row.ends_with("(5 samples)"), "{row}");
        }
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_apricot"))
            .args(["bench", "bridge", "--plans", "0"])
            .output()
            .unwrap();
        assert!(!out.status.success());
        assert!(String::from_utf8_lossy(&out.stderr).contains("--plans"));
    }

    /// The console in plain mode, every question answered yes and the plan accepted, its robot
    /// the bridge at `url`: (success, what it printed, its errors).
    async fn console_against(url: String) -> (bool, String, String) {
        tokio::task::spawn_blocking(move || {
            static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
            let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let dir = std::env::temp_dir().join(format!("apricot-bridge-console-{}-{n}", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_apricot"))
                .args(["tui", "--plain", "--robot", &url])
                .env("APRICOT_BRIDGE_TOKEN", TOKEN)
                .env("XDG_STATE_HOME", &dir)
                .env("XDG_CONFIG_HOME", &dir)
                .env_remove("APRICOT_CONFIG")
                .stdin(std::process::Stdio::piped())
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap();
            use std::io::Write;
            // Yes to every question, accept, and retry whatever fails.
            let answers = "y\n".repeat(10) + "a\n" + &"r\n".repeat(10);
            child.stdin.take().unwrap().write_all(answers.as_bytes()).unwrap();
            let out = child.wait_with_output().unwrap();
            let _ = std::fs::remove_dir_all(&dir);
            (
                out.status.success(),
                String::from_utf8_lossy(&out.stdout).into(),
                String::from_utf8_lossy(&out.stderr).into(),
            )
        })
        .await
        .unwrap()
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn the_console_sends_its_plan_through_the_bridge_at_its_robot_address() {
        let rig = rig::SimRig::start().await;
        let (ok, out, err) = console_against(format!("{}/", rig.url())).await;
        assert!(ok, "{out}\n{err}");
        assert!(out.contains("robot: every placement done"), "{out}");
        let world = rig.bridge.world().await.unwrap();
        assert!(world.objects.iter().all(|o| o.location != COUNTER), "{world:?}");
        // A robot whose grasps each fail once: the console says which object and why, and the
        // operator's retry puts it away.
        let rig = rig::SimRig::start().await;
        let world = rig.bridge.world().await.unwrap();
        let faults = world
            .objects
            .iter()
            .filter(|o| o.location == COUNTER)
            .map(|o| Fault::GraspFailure { object: o.name.clone() })
            .collect();
        rig.script(&Script { faults, ..Script::default() }).await;
        let (ok, out, err) = console_against(rig.url()).await;
        assert!(ok, "{out}\n{err}");
        assert_eq!(
            out.matches("the gripper closed on nothing").count(),
            2 * 6,
            "said in the log and the prompt:\n{out}"
        );
        assert!(out.contains("(grasp-failed)") && out.contains("robot: every placement done"), "{out}");
        let world = rig.bridge.world().await.unwrap();
        assert!(world.objects.iter().all(|o| o.location != COUNTER), "{world:?}");
    }
}

/// A robot whose perception fails: the plan's events say what happened, blaming no action that
/// never ran.
mod blind {
    use super::*;
    use apricot::bridge::plans::{Executor, Robot};
    use apricot::bridge::sim::SimRobot;
    use apricot::bridge::{Failure, PlanAction, WorldObject};
    use apricot::fridge::Home;
    use apricot::world::fridge3d::Fridge3D;
    use futures::future::BoxFuture;
    use std::sync::Arc;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// The simulated robot, whose looks fail after the first `sees` of them.
    struct Blinded {
        robot: Arc<SimRobot>,
        looks: Arc<AtomicUsize>,
        sees: usize,
    }

    impl Robot for Blinded {
        fn kind(&self) -> &'static str {
            "sim"
        }
        fn skills(&self) -> Vec<String> {
            self.robot.skills()
        }
        fn fridge(&self) -> &Fridge3D {
            self.robot.fridge()
        }
        fn layout(&self) -> &apricot::fridge::Layout {
            self.robot.layout()
        }
        fn observe(&self) -> BoxFuture<'_, Result<Vec<WorldObject>, String>> {
            match self.looks.fetch_add(1, Ordering::SeqCst) < self.sees {
                true => self.robot.observe(),
                false => Box::pin(async { Err("the camera is unplugged".to_string()) }),
            }
        }
        fn act<'a>(&'a self, action: &'a PlanAction) -> BoxFuture<'a, Result<(), Failure>> {
            self.robot.act(action)
        }
        fn halt(&self) -> BoxFuture<'_, Result<(), String>> {
            self.robot.halt()
        }
    }

    #[tokio::test]
    async fn a_world_that_cannot_be_read_after_an_action_fails_the_plan_without_blaming_the_next() {
        let robot = SimRobot::new(Home::paper(), Fridge3D::builtin().unwrap(), &rig::scenario(), Default::default());
        // Two looks: the submission's and the one before action 0; the look after it fails.
        let looks = Arc::new(AtomicUsize::new(0));
        let bridge = Executor::new(Blinded { robot: Arc::new(robot.unwrap()), looks: looks.clone(), sees: 2 });
        let world = bridge.world().await.unwrap();
        looks.store(0, Ordering::SeqCst);
        let actions = plan_for(&world);
        assert!(actions.len() > 1);
        bridge.submit(request("blind", &world, actions)).await.unwrap();
        let events = all_events(&bridge, "blind").await;
        assert_eq!(kinds(&events), ["action_started", "action_succeeded", "plan_finished"], "{events:#?}");
        assert_eq!(finish_of(&events), (PlanState::Failed, Some("robot-error".into())));
        let status = bridge.plan("blind".into()).await.unwrap();
        assert_eq!(status.actions[0].state, apricot::bridge::ActionState::Succeeded);
        assert!(status.actions[1..].iter().all(|a| a.state == apricot::bridge::ActionState::NotRun), "{status:?}");
    }
}
