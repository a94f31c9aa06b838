//! The console's closed loop against a robot bridge, as the console runs it (its state, its
//! worker, its keys) without a terminal: the simulator served over loopback HTTP (or a peer
//! that misbehaves), faults and people scripted, and what the operator would press pressed.
//! Each fault of the bridge's protocol is met here as the console meets it: a disturbance mid
//! plan (replanned), a restart or a dropped connection (nothing lost, nothing run twice), a
//! failed action (retry, replan, skip), a stale world, an emergency stop, a missing or wrong
//! token, malformed events, a bridge that never answers; and a resumed session.

use crate::common::bridge_rig as rig;

use std::sync::Arc;
use std::time::Duration;

use apricot::bridge::client::{HttpBridge, Patience};
use apricot::bridge::sim::{Disturbance, Fault, Put, Script};
use apricot::bridge::{
    BridgeError, COUNTER, Capabilities, Events, PlanRequest, PlanStatus, RobotBridge, Submitted, WorldView,
};
use apricot::dataset::Case;
use apricot::fridge::Home;
use apricot::learner::LearnerConfig;
use apricot::reasoner::embedded::Embedded;
use apricot::tui::app::{Action, App, Phase};
use apricot::tui::command::{Command, RobotCommand};
use apricot::tui::keys::command_for;
use apricot::tui::{Runner, Worker};
use futures::future::BoxFuture;
use rig::{Rig, TOKEN};

fn case() -> Case {
    let text = include_str!("../assets/benchmark-seed1.json");
    apricot::dataset::format::parse("benchmark-seed1.json", text, Home::paper()).unwrap().swap_remove(0)
}

/// The console with its plan on the map, its robot `bridge`.
async fn shown(bridge: Arc<dyn RobotBridge>) -> (App, Runner) {
    let app = apricot::bench::console::plan_shown(case(), Home::paper()).await.unwrap();
    (app, runner_for(bridge, None))
}

fn runner_for(bridge: Arc<dyn RobotBridge>, journal: Option<apricot::tui::journal::Target>) -> Runner {
    let worker =
        Worker::new(Embedded::default().into(), LearnerConfig::default(), Home::paper(), case(), 0, Duration::ZERO);
    Runner::new(worker.with_bridge(bridge), journal)
}

/// Takes the console's results in until `done` holds; a guard against a hang, not a measure.
async fn until(runner: &mut Runner, app: &mut App, what: &str, done: impl Fn(&App) -> bool) {
    let waiting = tokio::time::timeout(Duration::from_secs(60), runner.until(app, done));
    if waiting.await.is_err() {
        panic!("waited for {what}; phase {:?}, log:\n{}", app.phase, app.log.join("\n"));
    }
}

fn press(runner: &mut Runner, app: &mut App, c: Command) {
    runner.apply(app, Action::Command(c));
}

fn robot(c: RobotCommand) -> Command {
    Command::Robot(c)
}

fn key(c: char) -> crossterm::event::KeyEvent {
    crossterm::event::KeyEvent::from(crossterm::event::KeyCode::Char(c))
}

fn done(app: &App) -> bool {
    app.phase == Phase::Done
}

fn logged(app: &App, text: &str) -> bool {
    app.log.iter().any(|l| l.contains(text))
}

/// Every object the case puts away is in the robot's fridge exactly once (none on the counter
/// but `left`), and the console placed each at most once.
fn all_in_once(world: &WorldView, app: &App, left: &[&str]) {
    let home = app.home;
    for &o in &app.scenario().objects_to_put_away {
        let name = home.name(o);
        let seen: Vec<_> = world.objects.iter().filter(|w| w.name == name).collect();
        assert_eq!(seen.len(), 1, "{name} once: {world:?}");
        assert_eq!(seen[0].location == COUNTER, left.contains(&name), "{name}: {:?}", seen[0]);
    }
    let mut placed: Vec<_> = app.robot.placed.iter().map(|p| p.object).collect();
    placed.sort();
    placed.dedup();
    assert_eq!(placed.len(), app.robot.placed.len(), "placed twice: {:?}", app.log);
}

/// The plan accepted, every action held at its start, and the robot at its first action.
async fn held_at_first_action(rig: &impl Rig, runner: &mut Runner, app: &mut App) {
    rig.hold(true).await;
    press(runner, app, Command::Accept);
    until(runner, app, "the first action", |a| a.robot.running.is_some()).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_person_who_changes_the_fridge_mid_plan_gets_the_rest_replanned() {
    let rig = rig::SimRig::start().await;
    let script = Script {
        disturbances: vec![Disturbance {
            after_actions: 2,
            remove: vec!["mango".into()],
            add: vec![Put { object: "lettuce".into(), location: "left side of bottom shelf".into() }],
        }],
        ..Script::default()
    };
    rig.script(&script).await;
    let (mut app, mut runner) = shown(Arc::new(rig.client(Some(TOKEN)))).await;
    press(&mut runner, &mut app, Command::Accept);
    until(&mut runner, &mut app, "the plan's end", done).await;
    assert!(logged(&app, "robot: the fridge changed: ") && logged(&app, "removed mango"), "{:?}", app.log);
    assert!(logged(&app, "replanning the 4 objects left"), "{:?}", app.log);
    assert!(logged(&app, "replanned: "), "{:?}", app.log);
    assert!(app.robot.attempts >= 2, "the rest went as a new plan");
    let world = rig.bridge.world().await.unwrap();
    assert!(!world.objects.iter().any(|o| o.name == "mango"), "{world:?}");
    all_in_once(&world, &app, &[]);
    // The map shows the fridge as the robot saw it: without the mango.
    let mango = Home::paper().id("mango").unwrap();
    assert!(app.world.placed.iter().all(|p| p.object != mango));
}

async fn break_mid_plan(restart: bool) {
    let mut rig = rig::SimRig::start().await;
    let (mut app, mut runner) = shown(Arc::new(rig.client(Some(TOKEN)))).await;
    held_at_first_action(&rig, &mut runner, &mut app).await;
    if restart {
        rig.restart().await;
    } else {
        rig.cut();
    }
    rig.hold(false).await;
    until(&mut runner, &mut app, "the plan's end", done).await;
    assert_eq!(app.robot.attempts, 1, "one plan, resumed, not sent again: {:?}", app.log);
    all_in_once(&rig.bridge.world().await.unwrap(), &app, &[]);
    assert_eq!(app.robot.placed.len(), app.scenario().objects_to_put_away.len());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_dropped_connection_mid_plan_loses_and_repeats_nothing() {
    break_mid_plan(false).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_bridge_restart_mid_plan_loses_and_repeats_nothing() {
    break_mid_plan(true).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_failed_action_is_retried_skipped_or_replanned_as_the_operator_chooses() {
    let rig = rig::SimRig::start().await;
    let (mut app, mut runner) = shown(Arc::new(rig.client(Some(TOKEN)))).await;
    let name = |i: usize| app.home.name(app.rest()[i].object).to_string();
    let (first, third, fifth) = (name(0), name(2), name(4));
    let faults = vec![
        Fault::GraspFailure { object: first.clone() },
        Fault::Drop { object: third.clone() },
        Fault::GraspFailure { object: fifth.clone() },
    ];
    rig.script(&Script { faults, ..Script::default() }).await;
    press(&mut runner, &mut app, Command::Accept);
    let failed = |a: &App| matches!(a.phase, Phase::ActionFailed { .. });
    until(&mut runner, &mut app, "the first failure", failed).await;
    assert!(logged(&app, &format!("could not place {first}: the gripper closed on nothing")), "{:?}", app.log);
    assert_eq!(command_for(&app, key('r')), Some(robot(RobotCommand::Retry)));
    press(&mut runner, &mut app, robot(RobotCommand::Retry));
    until(&mut runner, &mut app, "the second failure", failed).await;
    assert!(logged(&app, &format!("could not place {third}")) && logged(&app, "(dropped)"), "{:?}", app.log);
    assert_eq!(app.placed_count(), 2, "the retried one and the next are in");
    press(&mut runner, &mut app, robot(RobotCommand::Skip));
    until(&mut runner, &mut app, "the third failure", failed).await;
    press(&mut runner, &mut app, robot(RobotCommand::Replan));
    until(&mut runner, &mut app, "the plan's end", done).await;
    assert!(logged(&app, &format!("skipped {third}: it stays on the counter")), "{:?}", app.log);
    assert!(logged(&app, "replanned: ") && logged(&app, &fifth), "{:?}", app.log);
    all_in_once(&rig.bridge.world().await.unwrap(), &app, &[&third]);
    assert_eq!(app.robot.skipped.len(), 1);
}

/// A bridge that lets a person change the fridge just before the first plan reaches it, so that
/// the plan is for a world that has gone (409 stale-world).
struct Meddling {
    bridge: Arc<dyn RobotBridge>,
    control: apricot::bridge::sim::SimControl,
    once: std::sync::atomic::AtomicBool,
}

type Answer<'a, T> = BoxFuture<'a, Result<T, BridgeError>>;

impl RobotBridge for Meddling {
    fn capabilities(&self) -> Answer<'_, Capabilities> {
        self.bridge.capabilities()
    }
    fn world(&self) -> Answer<'_, WorldView> {
        self.bridge.world()
    }
    fn submit(&self, plan: PlanRequest) -> Answer<'_, Submitted> {
        if !self.once.swap(true, std::sync::atomic::Ordering::SeqCst) {
            let d = Disturbance { remove: vec!["mango".into()], ..Disturbance::default() };
            self.control.robot().disturb(&d).unwrap();
        }
        self.bridge.submit(plan)
    }
    fn plan(&self, id: String) -> Answer<'_, PlanStatus> {
        self.bridge.plan(id)
    }
    fn events(&self, id: String, after: u64) -> Answer<'_, Events> {
        self.bridge.events(id, after)
    }
    fn cancel(&self, id: String) -> Answer<'_, PlanStatus> {
        self.bridge.cancel(id)
    }
    fn estop(&self) -> Answer<'_, ()> {
        self.bridge.estop()
    }
    fn reset(&self) -> Answer<'_, ()> {
        self.bridge.reset()
    }

    fn estopped(&self) -> Answer<'_, bool> {
        self.bridge.estopped()
    }

    fn plans(&self, state: Option<apricot::bridge::PlanState>) -> Answer<'_, Vec<apricot::bridge::PlanStatus>> {
        self.bridge.plans(state)
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_stale_world_is_read_again_and_the_plan_made_for_it() {
    // Changed before the plan is accepted: the console sees it before sending anything.
    let rig = rig::SimRig::start().await;
    let (mut app, mut runner) = shown(Arc::new(rig.client(Some(TOKEN)))).await;
    rig.disturb(&Disturbance { remove: vec!["mango".into()], ..Disturbance::default() }).await;
    press(&mut runner, &mut app, Command::Accept);
    until(&mut runner, &mut app, "the plan's end", done).await;
    assert!(logged(&app, "robot: the fridge changed: removed mango"), "{:?}", app.log);
    let first = |start: &str| app.log.iter().position(|l| l.starts_with(start));
    assert!(first("replanned: ") < first("robot: placed"), "replanned before anything is sent: {:?}", app.log);
    all_in_once(&rig.bridge.world().await.unwrap(), &app, &[]);
    // Changed between the console's look and its plan reaching the robot: 409, looked at again.
    let (sim, control) = apricot::bridge::sim::simulator(Home::paper(), &rig::scenario(), Duration::ZERO).unwrap();
    let sim: Arc<dyn RobotBridge> = Arc::new(sim);
    let meddling = Meddling { bridge: sim.clone(), control, once: Default::default() };
    let (mut app, mut runner) = shown(Arc::new(meddling)).await;
    press(&mut runner, &mut app, Command::Accept);
    until(&mut runner, &mut app, "the plan's end", done).await;
    assert!(logged(&app, "robot: the fridge changed: removed mango") && logged(&app, "replanned: "), "{:?}", app.log);
    all_in_once(&sim.world().await.unwrap(), &app, &[]);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_estop_mid_action_halts_it_until_it_is_reset() {
    let rig = rig::SimRig::start().await;
    let (mut app, mut runner) = shown(Arc::new(rig.client(Some(TOKEN)))).await;
    held_at_first_action(&rig, &mut runner, &mut app).await;
    press(&mut runner, &mut app, robot(RobotCommand::Estop));
    until(&mut runner, &mut app, "the stop in force", |a| logged(a, "the emergency stop is in force")).await;
    // The action in motion is halted without being let go.
    until(&mut runner, &mut app, "the halt", |a| a.phase == Phase::Halted).await;
    rig.hold(false).await;
    assert!(app.robot.estopped && app.placed_count() == 0, "{:?}", app.log);
    assert!(logged(&app, "robot: the emergency stop halted it while it put away "), "{:?}", app.log);
    assert!(logged(&app, "robot: stopped (emergency-stopped) with 0 of "), "{:?}", app.log);
    let world = rig.bridge.world().await.unwrap();
    assert_eq!(
        world.objects.iter().filter(|o| o.location == COUNTER).count(),
        app.scenario().objects_to_put_away.len()
    );
    assert_eq!(command_for(&app, key('a')), None);
    press(&mut runner, &mut app, robot(RobotCommand::Reset));
    until(&mut runner, &mut app, "the reset", |a| !a.robot.estopped).await;
    press(&mut runner, &mut app, robot(RobotCommand::Continue));
    until(&mut runner, &mut app, "the plan's end", done).await;
    all_in_once(&rig.bridge.world().await.unwrap(), &app, &[]);
}

/// Accepts against `bridge`, which fails at once: the robot waits, the error is on screen
/// and the operator can close it and go on.
async fn refused(bridge: Arc<dyn RobotBridge>) -> String {
    let (mut app, mut runner) = shown(bridge).await;
    press(&mut runner, &mut app, Command::Accept);
    until(&mut runner, &mut app, "the halt", |a| a.phase == Phase::Halted).await;
    let error = app.error.clone().expect("the error is shown");
    assert!(error.contains("nothing placed is lost"), "{error}");
    press(&mut runner, &mut app, Command::Close);
    assert_eq!(command_for(&app, key('a')), Some(robot(RobotCommand::Continue)), "the operator can try again");
    assert_eq!(command_for(&app, key('q')), Some(Command::Quit));
    error
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_missing_or_wrong_token_is_said_and_the_operator_can_go_on() {
    let rig = rig::SimRig::start().await;
    for token in [None, Some("wrong")] {
        let e = refused(Arc::new(rig.client(token))).await;
        assert!(e.contains("refused the token (set APRICOT_BRIDGE_TOKEN"), "{token:?}: {e}");
    }
    assert!(rig.bridge.world().await.unwrap().objects.iter().any(|o| o.location == COUNTER), "nothing moved");
}

/// A peer on loopback that answers the world, its capabilities and a submission as a bridge
/// does, and the event stream with `events` (None: it never answers anything).
async fn peer(events: Option<&'static str>) -> String {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let (sim, _) = apricot::bridge::sim::simulator(Home::paper(), &rig::scenario(), Duration::ZERO).unwrap();
    let world = serde_json::to_string(&sim.world().await.unwrap()).unwrap();
    let capabilities = serde_json::to_string(&sim.capabilities().await.unwrap()).unwrap();
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let url = format!("http://{}", listener.local_addr().unwrap());
    tokio::spawn(async move {
        let mut held = Vec::new();
        while let Ok((mut s, _)) = listener.accept().await {
            let mut buf = vec![0u8; 65536];
            let n = s.read(&mut buf).await.unwrap_or(0);
            let request = String::from_utf8_lossy(&buf[..n]).to_string();
            let Some(events) = events else {
                held.push(s);
                continue;
            };
            let line = request.lines().next().unwrap_or("").to_string();
            let (kind, body) = if line.starts_with("GET /v1/world") {
                ("200 OK\r\ncontent-type: application/json", world.clone())
            } else if line.starts_with("GET /v1/capabilities") {
                ("200 OK\r\ncontent-type: application/json", capabilities.clone())
            } else if line.starts_with("POST /v1/plans ") {
                let status = r#"{"id":"p","state":"queued","world_revision":1,"actions":[]}"#;
                ("202 Accepted\r\ncontent-type: application/json", status.to_string())
            } else if line.contains("/events") {
                ("200 OK\r\ncontent-type: text/event-stream", events.to_string())
            } else {
                ("404 Not Found\r\ncontent-type: application/problem+json", "{}".to_string())
            };
            let reply = format!("HTTP/1.1 {kind}\r\ncontent-length: {}\r\nconnection: close\r\n\r\n{body}", body.len());
            let _ = s.write_all(reply.as_bytes()).await;
        }
    });
    url
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn malformed_event_data_is_said_naming_the_stream_and_the_operator_can_go_on() {
    let url = peer(Some("id: 1\nevent: action_started\ndata: {\"event\": \"action_started\", \"id\": \n\n")).await;
    let e = refused(Arc::new(HttpBridge::new(&url, Some(TOKEN.into()), rig::patient()).unwrap())).await;
    assert!(e.contains("/events") && e.contains("data does not read"), "{e}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_bridge_that_never_answers_times_out_and_the_operator_can_go_on() {
    let url = peer(None).await;
    let patience = Patience { timeout: Duration::from_millis(200), attempts: 3, backoff: Duration::from_millis(10) };
    let e = refused(Arc::new(HttpBridge::new(&url, Some(TOKEN.into()), patience).unwrap())).await;
    assert!(e.contains("did not answer within 200ms") && e.contains("GET /v1/world"), "{e}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_resumed_session_never_sends_a_placed_object_again() {
    let rig = rig::SimRig::start().await;
    let dir = std::env::temp_dir().join(format!("apricot-loop-resume-{}", std::process::id()));
    let path = dir.join("journal.json");
    let target = || {
        apricot::tui::journal::Target::new(
            path.clone(),
            (&apricot::tui::series::Series::single(case()), Home::paper()),
            0,
            Vec::new(),
        )
    };
    let app = apricot::bench::console::plan_shown(case(), Home::paper()).await.unwrap();
    let (mut app, mut runner) = (app, runner_for(Arc::new(rig.client(Some(TOKEN))), Some(target())));
    // The third action fails; the console is closed there, two objects in.
    let third = app.home.name(app.rest()[2].object).to_string();
    rig.script(&Script { faults: vec![Fault::GraspFailure { object: third.clone() }], ..Script::default() }).await;
    press(&mut runner, &mut app, Command::Accept);
    until(&mut runner, &mut app, "the failure", |a| matches!(a.phase, Phase::ActionFailed { .. })).await;
    let before = app.robot.placed.clone();
    drop((app, runner));
    let (journal, _) = apricot::tui::journal::read(&path).unwrap();
    let placed = journal.placements(&path, Home::paper()).unwrap();
    assert_eq!(placed, before, "the journal holds each finished action");
    // Resumed: the plan keeps them where they are and sends only the rest.
    let mut app = apricot::bench::console::resumed_plan_shown(case(), Home::paper(), placed.clone()).await.unwrap();
    let plan = app.plan.clone().unwrap();
    assert_eq!(&plan.placements[..2], &placed[..]);
    assert!(app.rest().iter().all(|p| placed.iter().all(|q| q.object != p.object)));
    assert!(logged(&app, "already placed before the resume, not sent again"), "{:?}", app.log);
    let mut runner = runner_for(Arc::new(rig.client(Some(TOKEN))), Some(target()));
    press(&mut runner, &mut app, Command::Accept);
    until(&mut runner, &mut app, "the plan's end", done).await;
    assert!(app.robot.sent.iter().all(|p| placed.iter().all(|q| q.object != p.object)), "{:?}", app.log);
    all_in_once(&rig.bridge.world().await.unwrap(), &app, &[]);
    let (journal, _) = apricot::tui::journal::read(&path).unwrap();
    assert_eq!(journal.placed.len(), app.scenario().objects_to_put_away.len());
    std::fs::remove_dir_all(&dir).ok();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn after_a_plan_through_a_bridge_n_starts_the_next_case_on_the_same_bridge_with_a_fresh_journal() {
    use apricot::tui::series::{Series, Source};
    let rig = rig::SimRig::start().await;
    let text = include_str!("../assets/benchmark-seed1.json");
    let cases = apricot::dataset::format::parse("benchmark-seed1.json", text, Home::paper()).unwrap();
    let series = Series::new(Source::Bundled, cases, 0);
    let dir = std::env::temp_dir().join(format!("apricot-next-{}", std::process::id()));
    let path = dir.join("journal.json");
    let journal = apricot::tui::journal::Target::new(path.clone(), (&series, Home::paper()), 0, Vec::new());
    let (mut app, _) = shown(Arc::new(rig.client(Some(TOKEN)))).await;
    app.series = series.clone();
    let mut runner = runner_for(Arc::new(rig.client(Some(TOKEN))), Some(journal));
    assert_eq!(command_for(&app, key('n')), None, "not before the plan has run");
    press(&mut runner, &mut app, Command::Accept);
    until(&mut runner, &mut app, "the plan's end", done).await;
    let first = std::fs::read_to_string(&path).unwrap();
    assert!(first.contains(&format!("\"bundled_id\": \"{}\"", series.cases[0].id)), "{first}");

    let next = command_for(&app, key('n')).expect("n is offered after the plan");
    press(&mut runner, &mut app, next);
    until(&mut runner, &mut app, "the next case's first question", |a| matches!(a.phase, Phase::Asking(_))).await;
    assert_eq!((app.case.id.as_str(), app.scenario), (series.cases[1].id.as_str(), 0));
    assert!(logged(&app, &format!("journal: started afresh for this case in {}", path.display())), "{:?}", app.log);
    assert!(logged(&app, "robot: the same bridge; the fridge is read from the robot"), "{:?}", app.log);
    // The journal names the new case, by its id in the bundled set, with nothing answered yet.
    let (j, answers) = apricot::tui::journal::read(&path).unwrap();
    assert_eq!((j.case.as_str(), j.bundled_id.as_deref()), ("", Some(series.cases[1].id.as_str())));
    assert!(answers.is_empty() && j.placed.is_empty(), "{j:?}");
    std::fs::remove_dir_all(&dir).ok();
}
