//! The console's engine room, shared by the full-screen loop, the line console and the tests
//! that drive the console without a terminal: `Worker` does each effect's work (the engine, the
//! planner, the robot, the journal), `Runner` starts it and hands its results back tagged with
//! their run (so that a cancel drops what an aborted run still sends), `settle` runs effects to
//! the end without a loop, and the interrupt a Ctrl-C ends a program with.

use super::app::{Action, App, Effect, PlanView};
use super::robot::Control;
use super::{app, journal, series};
use crate::bridge::RobotBridge;
use crate::bridge::link::Fridge;
use crate::dataset::Case;
use crate::fridge::Home;
use crate::learner::{LearnerConfig, Session};
use crate::reasoner::chosen::Chosen;
use crate::reasoner::{Context, Reasoner};
use crate::world::{World, default_planner};
use anyhow::Result;
use futures::future::BoxFuture;
use std::sync::{Arc, Mutex};
use std::time::Duration;
use tokio::sync::mpsc;

/// The operator pressed Ctrl-C: the program ends as an interrupted one does (status 130).
#[derive(Debug, thiserror::Error)]
#[error("interrupted (Ctrl-C)")]
pub struct Interrupted;

/// Runs the effects' work. Every piece of work owns what it needs, so it can run as a task.
#[derive(Clone)]
pub struct Worker {
    reasoner: Chosen,
    learner: LearnerConfig,
    home: &'static Home,
    case: Case,
    scenario: usize,
    robot_step: Duration,
    robot: crate::bridge::link::Target,
    /// The bridge, once connected (the simulator in process lives as long as its case).
    bridge: Arc<Mutex<Option<Arc<dyn RobotBridge>>>>,
    /// The bridge was given (`with_bridge`): it is kept for the next case, as a URL's is.
    lent: bool,
    /// The id of the plan the robot was last given, for cancel.
    current: Arc<Mutex<Option<String>>>,
    /// Where the bridge's client says it is trying again (the runner's channel).
    retries: Option<mpsc::UnboundedSender<Action>>,
}

impl Worker {
    pub fn new(
        reasoner: Chosen,
        learner: LearnerConfig,
        home: &'static Home,
        case: Case,
        scenario: usize,
        robot_step: Duration,
    ) -> Worker {
        let robot = crate::bridge::link::Target::Sim;
        Worker {
            reasoner,
            learner,
            home,
            case,
            scenario,
            robot_step,
            robot,
            bridge: Arc::default(),
            lent: false,
            current: Arc::default(),
            retries: None,
        }
    }

    /// Whether a new case starts the robot again: the simulator this worker started does (from
    /// the new case's fridge); a bridge's robot keeps its own world.
    pub fn restarts_robot(&self) -> bool {
        matches!(self.robot, crate::bridge::link::Target::Sim) && !self.lent
    }

    /// The same engine and robot, working on `scenario` of `case`.
    pub fn for_case(&self, case: Case, scenario: usize) -> Worker {
        let bridge = if self.restarts_robot() { Arc::default() } else { self.bridge.clone() };
        Worker { case, scenario, bridge, current: Arc::default(), ..self.clone() }
    }

    /// The same worker, sending plans to `robot`.
    pub fn with_robot(self, robot: crate::bridge::link::Target) -> Worker {
        Worker { robot, bridge: Arc::default(), lent: false, ..self }
    }

    /// The same worker, sending plans to `bridge` (any `RobotBridge`: tests give their own).
    pub fn with_bridge(self, bridge: Arc<dyn RobotBridge>) -> Worker {
        Worker { bridge: Arc::new(Mutex::new(Some(bridge))), lent: true, ..self }
    }

    /// The bridge if it is connected already.
    pub(super) fn connected(&self) -> Option<Arc<dyn RobotBridge>> {
        self.bridge.lock().ok().and_then(|held| held.clone())
    }

    /// The bridge for a control or a look at the world: a bridge at a URL connects now, but
    /// a simulator starts only with a plan (from the fridge the console expects), never empty.
    pub(super) fn bridge_for_control(&self) -> Result<Arc<dyn RobotBridge>, String> {
        match (self.connected(), &self.robot) {
            (Some(b), _) => Ok(b),
            (None, crate::bridge::link::Target::Sim) => Err("the simulator has had no plan yet".into()),
            (None, _) => self.bridge(&Fridge::default()),
        }
    }

    /// The bridge, connected the first time it is needed: a simulator starts before `start`.
    pub(super) fn bridge(&self, start: &Fridge) -> Result<Arc<dyn RobotBridge>, String> {
        let mut held =
            self.bridge.lock().map_err(|_| "the robot's connection was lost (a task panicked)".to_string())?;
        if let Some(b) = held.as_ref() {
            return Ok(b.clone());
        }
        let on_retry = self.retries.clone().map(|tx| {
            let tell: crate::bridge::client::OnRetry =
                Arc::new(move |n, e| drop(tx.send(Action::RobotRetrying(n, e.to_string()))));
            tell
        });
        let b = self.robot.connect(self.home, &start.scenario(), self.robot_step, on_retry)?;
        *held = Some(b.clone());
        Ok(b)
    }

    /// The result of one piece of engine work; `None` for the robot and the journal, which the
    /// loop handles itself. Cancelling is the runner's (it aborts the task this runs in).
    pub async fn perform(&self, effect: Effect) -> Option<Action> {
        let work: BoxFuture<'_, Action> = match effect {
            Effect::Prepare => Box::pin(self.prepare()),
            Effect::Answer { session, question, answer } => Box::pin(self.answer(*session, question, answer)),
            Effect::Plan { session, placed } => Box::pin(self.plan(*session, placed)),
            Effect::Replan { session, remaining } => Box::pin(self.replan(*session, remaining)),
            Effect::Execute { .. }
            | Effect::Adopt { .. }
            | Effect::Robot(_)
            | Effect::CheckRobot
            | Effect::Journal
            | Effect::Cancel
            | Effect::Begin { .. } => {
                return None;
            }
        };
        Some(work.await)
    }

    /// The case's demonstrations and scenario, as every engine call needs them.
    pub(super) fn ctx(&self) -> Context<'_> {
        Context {
            home: self.home,
            demonstrations: &self.case.demonstrations,
            scenario: &self.case.scenarios[self.scenario],
        }
    }

    pub(super) async fn prepare(&self) -> Action {
        Action::Prepared(Session::prepare(&self.reasoner, self.ctx(), self.learner).await.map_err(|e| e.to_string()))
    }

    pub(super) async fn answer(
        &self,
        mut session: Session,
        q: usize,
        answer: Option<crate::learner::Answer>,
    ) -> Action {
        Action::Answered(
            session.answer(&self.reasoner, self.ctx(), q, answer).await.map(|()| session).map_err(|e| e.to_string()),
        )
    }

    /// The plan for the scenario; with placements the robot already finished (a resumed
    /// session), the plan for the rest, in the fridge that holds them.
    pub(super) async fn plan(&self, session: Session, placed: Vec<crate::world::Placement>) -> Action {
        let ctx = self.ctx();
        let preference = session.outcome().preference;
        let result = async {
            let mut world = World::from_state(ctx.home, &ctx.scenario.initial).map_err(|e| e.to_string())?;
            if placed.is_empty() {
                let r = default_planner::plan(&self.reasoner, ctx, &preference, &world, default_planner::BUDGET)
                    .await
                    .map_err(|e| e.to_string())?;
                return Ok(r.into());
            }
            world.placed.extend(placed.iter().copied());
            let rest: Vec<_> = ctx
                .scenario
                .objects_to_put_away
                .iter()
                .copied()
                .filter(|&o| !placed.iter().any(|p| p.object == o))
                .collect();
            self.plan_in(&preference, &world, &rest).await
        };
        Action::Planned(result.await)
    }

    /// The plan for `remaining` in `world`, by the planner the console always uses
    /// (`world::default_planner`).
    pub(super) async fn plan_in(
        &self,
        preference: &crate::reasoner::Candidate,
        world: &World,
        remaining: &[crate::fridge::ObjectId],
    ) -> Result<PlanView, String> {
        let (_, r) = crate::world::replan::replan(
            &self.reasoner,
            self.home,
            &self.case.demonstrations,
            preference,
            &world.state(),
            remaining,
            default_planner::BUDGET,
        )
        .await
        .map_err(|e| e.to_string())?;
        Ok(r.into())
    }

    /// The rest made again from the world as the robot sees it now: those of `remaining` still
    /// on its counter, in the fridge it shows.
    pub(super) async fn replan(&self, session: Session, remaining: Vec<crate::fridge::ObjectId>) -> Action {
        let result = async {
            let bridge = self.bridge_for_control()?;
            let fridge = crate::world::fridge3d::Fridge3D::for_layout(&self.home.layout).map_err(|e| e.to_string())?;
            let view = bridge.world().await.map_err(|e| e.to_string())?;
            let tolerance = crate::bridge::link::pose_tolerance(bridge.as_ref()).await?;
            let seen = Fridge::observed(&view, &fridge, self.home, tolerance)?;
            let left: Vec<_> = remaining.into_iter().filter(|o| seen.counter.contains(o)).collect();
            let world = World { fridge: self.home.layout.clone(), placed: seen.placed.clone() };
            let plan = self.plan_in(&session.outcome().preference, &world, &left).await?;
            Ok((seen, plan))
        };
        Action::Replanned(result.await)
    }

    /// Part of the plan to the robot through its bridge (`bridge::link`), reported as it
    /// happens until its end.
    pub(super) async fn execute(
        &self,
        send: Vec<crate::world::Placement>,
        expected: Fridge,
        attempt: u64,
        tx: mpsc::UnboundedSender<Action>,
    ) {
        use crate::bridge::link::{Outcome, Progress, execute};
        let report = |p: Progress| {
            if let (Progress::Submitted(id), Ok(mut current)) = (&p, self.current.lock()) {
                *current = Some(id.clone());
            }
            tx.send(Action::Robot(p)).is_ok()
        };
        match self.bridge(&expected) {
            Ok(bridge) => execute(&*bridge, self.home, &expected, &send, attempt, report).await,
            Err(e) => drop(report(Progress::Finished(Outcome::Lost(e)))),
        }
    }

    /// Follows plan `id`, which an earlier console left running (`bridge::link::adopt`).
    pub(super) async fn adopt(
        &self,
        id: String,
        sent: Vec<crate::world::Placement>,
        expected: Fridge,
        tx: mpsc::UnboundedSender<Action>,
    ) {
        use crate::bridge::link::{Outcome, Progress, adopt};
        if let Ok(mut current) = self.current.lock() {
            *current = Some(id.clone());
        }
        let report = |p: Progress| tx.send(Action::Robot(p)).is_ok();
        match self.bridge(&expected) {
            Ok(bridge) => adopt(&*bridge, self.home, &expected, &sent, &id, report).await,
            Err(e) => drop(report(Progress::Finished(Outcome::Lost(e)))),
        }
    }

    /// Whether the bridge answers and takes the token (the simulator always does).
    pub(super) async fn check_robot(&self) -> Option<Action> {
        let crate::bridge::link::Target::Url(url) = &self.robot else { return None };
        let token = crate::bridge::command::token_from_env();
        Some(Action::RobotChecked(crate::bridge::link::check(url, token).await))
    }

    /// Cancel, e-stop or reset, sent to the bridge.
    pub(super) async fn control(&self, control: Control) -> Action {
        let result = async {
            let bridge = self.bridge_for_control()?;
            let say = |e: crate::bridge::BridgeError| e.to_string();
            match control {
                Control::Cancel => {
                    let id = self.current.lock().ok().and_then(|c| c.clone()).ok_or("no plan was sent yet")?;
                    bridge.cancel(id).await.map(drop).map_err(say)
                }
                Control::Estop => bridge.estop().await.map_err(say),
                Control::Reset => bridge.reset().await.map_err(say),
            }
        };
        Action::RobotControlled(control, result.await)
    }
}

/// Starts the effects' work and hands its results back: the console's loops and tests that
/// drive the console without a terminal share it. Engine work runs in tasks of the current
/// *run*; a cancel aborts them and starts a new run, and what they still send (work that had
/// no await left to stop at finishes its step) is dropped, tagged with its run
/// (`Action::Engine`).
pub struct Runner {
    pub worker: Worker,
    journal: Option<journal::Target>,
    pub(super) tx: mpsc::UnboundedSender<Action>,
    rx: mpsc::UnboundedReceiver<Action>,
    /// The run of engine work now: its results are taken, an earlier run's dropped.
    run: u64,
    /// The engine tasks of this run, aborted by a cancel.
    pub(super) engine: Vec<tokio::task::AbortHandle>,
}

/// `action`, sent by engine work of run `run`.
pub(super) fn of_run(run: u64, action: Action) -> Action {
    Action::Engine { run, action: Box::new(action) }
}

impl Runner {
    /// `journal`: where the session is written (None: nowhere, for tests).
    pub fn new(worker: Worker, journal: Option<journal::Target>) -> Runner {
        let (tx, rx) = mpsc::unbounded_channel();
        let worker = Worker { retries: Some(tx.clone()), ..worker };
        Runner { worker, journal, tx, rx, run: 0, engine: Vec::new() }
    }

    /// Starts each effect as a task that reports back (a task that dies reports that too); the
    /// journal is written at once, and a new case is taken on at once.
    pub fn start(&mut self, effects: Vec<Effect>, app: &App) {
        for effect in effects {
            let (w, tx) = (self.worker.clone(), self.tx.clone());
            match effect {
                Effect::Prepare | Effect::Answer { .. } | Effect::Plan { .. } | Effect::Replan { .. } => {
                    let (report, run) = (tx.clone(), self.run);
                    let task = tokio::spawn(async move {
                        let began = std::time::Instant::now();
                        if let Some(a) = w.perform(effect).await {
                            let _ = report.send(of_run(run, Action::EngineTime(began.elapsed())));
                            if let Some(llm) = w.reasoner.llm() {
                                let _ = report.send(of_run(run, Action::ModelUsage(llm.usage())));
                            }
                            let _ = report.send(of_run(run, a));
                        }
                    });
                    self.engine.retain(|t| !t.is_finished());
                    self.engine.push(task.abort_handle());
                    tokio::spawn(async move {
                        match task.await {
                            Err(e) if !e.is_cancelled() => {
                                drop(tx.send(of_run(run, Action::WorkFailed(e.to_string()))))
                            }
                            _ => {}
                        }
                    });
                }
                Effect::Cancel => {
                    self.run += 1;
                    self.engine.drain(..).for_each(|t| t.abort());
                }
                Effect::Begin { series, scenario } => self.begin(&series, scenario),
                Effect::Execute { send, expected, attempt } => {
                    // Connected now, so that a control sent next (an e-stop) finds this robot.
                    // A failure is the task's to report.
                    let _ = w.bridge(&expected);
                    tokio::spawn(async move { w.execute(send, expected, attempt, tx).await });
                }
                Effect::Robot(control) => {
                    tokio::spawn(async move { drop(tx.send(w.control(control).await)) });
                }
                Effect::Adopt { id, sent, expected } => {
                    let _ = w.bridge(&expected);
                    tokio::spawn(async move { w.adopt(id, sent, expected, tx).await });
                }
                Effect::CheckRobot => {
                    tokio::spawn(async move {
                        if let Some(a) = w.check_robot().await {
                            drop(tx.send(a));
                        }
                    });
                }
                Effect::Journal => {
                    // An earlier session's journal stays as it is until the operator says.
                    let Some(journal) = self.journal.as_ref().filter(|_| app.found.is_none()) else { continue };
                    let (placed, running) = (journal::placed(app.home, &app.robot.placed), app.robot.running(app.home));
                    let written = match app.phase {
                        app::Phase::Done => journal.write_finished(&app.transcript, placed),
                        _ => journal.write(&app.transcript, placed, running),
                    };
                    match written {
                        Err(e) => drop(self.tx.send(Action::JournalFailed(e))),
                        Ok(()) if app.unsaved => drop(self.tx.send(Action::JournalSaved)),
                        Ok(()) => {}
                    }
                }
            }
        }
    }

    /// The worker and the journal follow `scenario` of the series' case: the same engine,
    /// robot and journal file, the journal written afresh.
    pub(super) fn begin(&mut self, series: &series::Series, scenario: usize) {
        let Some(case) = series.cases.get(series.index) else { return };
        self.worker = self.worker.for_case(case.clone(), scenario);
        let journal = self.journal.take().map(|j| j.afresh((series, self.worker.home), scenario));
        let began = Action::Began {
            journal: journal.as_ref().map(|j| j.path.clone()),
            simulator: self.worker.restarts_robot(),
        };
        self.journal = journal;
        drop(self.tx.send(began));
    }

    /// Applies `action` and starts the work it leads to; what engine work of a cancelled run
    /// sends is dropped.
    pub fn apply(&mut self, app: &mut App, action: Action) {
        let action = match action {
            Action::Engine { run, action } if run == self.run => *action,
            Action::Engine { .. } => return,
            other => other,
        };
        let effects = app::update(app, action);
        self.start(effects, app);
    }

    /// The next result of background work (None: no work can report any more).
    pub async fn next(&mut self) -> Option<Action> {
        self.rx.recv().await
    }

    /// A result already back, if any.
    pub(super) fn ready(&mut self) -> Option<Action> {
        self.rx.try_recv().ok()
    }

    /// Applies results as they come until `done` holds for the state.
    pub async fn until(&mut self, app: &mut App, done: impl Fn(&App) -> bool) {
        while !done(app) {
            let Some(a) = self.next().await else { return };
            self.apply(app, a);
        }
    }
}

/// Runs `effects` and everything they lead to, one after another, until the state is still
/// (the robot and the journal aside): for tests and benchmarks that need a state without a loop.
pub async fn settle(app: &mut App, worker: &Worker, effects: Vec<Effect>) {
    let mut queue = effects;
    while let Some(effect) = queue.pop() {
        if let Some(action) = worker.perform(effect).await {
            queue.extend(app::update(app, action));
        }
    }
}

/// Sends the log lines from `from` on to the log file; returns how many are now logged.
pub(super) fn trace_new_lines(app: &App, from: usize) -> usize {
    for line in &app.log[from.min(app.log.len())..] {
        if line.starts_with("error") {
            tracing::error!("{line}");
        } else {
            tracing::info!("{line}");
        }
    }
    app.log.len()
}
