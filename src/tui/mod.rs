//! The operator console. `run` owns the terminal: one loop over key events, the results of
//! background work and a tick, redrawing only when something changed. The state and its update
//! live in `app` (the robot's closed loop in `robot`, what follows a finished plan in `next`
//! and `series`), the keys in `keys`, the drawing in `view`, the colours in `theme`; the
//! `Worker` runs the effects' work, the `Runner` starts it. `--plain` (or no terminal) runs the
//! same state machine line by line, for screen readers and logs.

pub mod ahead;
pub mod app;
mod cancel;
pub mod config;
pub mod editor;
pub mod journal;
pub mod keys;
pub mod leaving;
pub mod next;
pub mod picker;
pub mod places;
mod plain;
pub mod robot;
pub mod screen;
pub mod scroll;
pub mod series;
pub mod theme;
pub mod view;

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::{Context as _, Result};
use crossterm::event::{Event, EventStream, KeyEventKind};
use futures::StreamExt;
use futures::future::BoxFuture;
use tokio::sync::mpsc;

use crate::bridge::RobotBridge;
use crate::bridge::link::Fridge;
use crate::dataset::Case;
use crate::fridge::Home;
use crate::learner::{LearnerConfig, Session};
use crate::reasoner::chosen::Chosen;
use crate::reasoner::{Context, Reasoner};
use crate::world::{World, default_planner};
use app::{Action, App, Effect, PlanView};
use robot::Control;
use theme::Theme;

/// The operator pressed Ctrl-C: the program ends as an interrupted one does (status 130).
#[derive(Debug, thiserror::Error)]
#[error("interrupted (Ctrl-C)")]
pub struct Interrupted;

/// Ends the program with status 130 if `result` is an interrupt, once everything the console
/// holds (its terminal, its log) is put back; else hands `result` back.
pub fn exit_if_interrupted(result: Result<()>) -> Result<()> {
    if result.as_ref().is_err_and(|e| e.is::<Interrupted>()) {
        std::process::exit(130);
    }
    result
}

/// How the console is started.
pub struct Options {
    /// The case's file (or the bundled set), at the case: the journal names the case by it,
    /// and `n` goes on to the next one.
    pub series: series::Series,
    /// The run's catalog (`--catalog`, or the builtin one): the case's objects are named in it.
    pub home: &'static Home,
    pub scenario: usize,
    pub reasoner: Chosen,
    pub learner: LearnerConfig,
    pub theme: Theme,
    pub plain: bool,
    /// Where answers are written as they are given.
    pub journal: PathBuf,
    /// Answers to replay first (from `--resume`), each with the question it was for.
    pub replay: Vec<journal::Recorded>,
    /// The engine's settings, written to the journal so that a resume asks the same questions.
    pub engine_settings: Vec<(String, String)>,
    /// The simulated robot's time per placement.
    pub robot_step: Duration,
    /// The robot the plan goes to (`--robot`): the simulator, or a bridge's address.
    pub robot: crate::bridge::link::Target,
    /// What the robot had finished before (from `--resume`): never sent again.
    pub placed: Vec<crate::world::Placement>,
    /// A plan the console before left running at the robot (from `--resume`): its id and
    /// placements, followed once the answers are replayed.
    pub running: Option<(String, Vec<crate::world::Placement>)>,
}

const TICK: Duration = Duration::from_millis(250);

pub async fn run(opts: Options) -> Result<()> {
    let home = opts.home;
    let case = opts.series.cases.get(opts.series.index).context("the case file has no cases")?.clone();
    let scenario = case.scenarios.get(opts.scenario).context("the case has no such scenario")?;
    let world = World::from_state(home, &scenario.initial)
        .with_context(|| format!("case {}: scenario {}", case.id, opts.scenario))?;
    let mut app = App::new(case.clone(), opts.scenario, home, world);
    app.series = opts.series.clone();
    app.robot.placed = opts.placed.clone();
    app.robot.remote = matches!(opts.robot, crate::bridge::link::Target::Url(_));
    // A simulator dies with its console: what it was doing is not there to follow.
    app.robot.adopt = opts.running.clone().filter(|_| app.robot.remote);
    if !app.robot.remote {
        app.robot.link = robot::Link::Simulator;
    }
    let journal =
        journal::Target::new(opts.journal.clone(), (&opts.series, home), opts.scenario, opts.engine_settings.clone());
    if !opts.replay.is_empty() {
        journal.same_case().map_err(anyhow::Error::msg)?;
    }
    app.ahead.replay(opts.replay.clone());
    // An earlier session's journal is not written over unasked (a resume takes it up).
    let resuming = !opts.replay.is_empty() || !opts.placed.is_empty() || opts.running.is_some();
    if let Some(found) = journal::unfinished(&opts.journal).filter(|_| !resuming) {
        app::update(&mut app, Action::JournalFound(found));
    }
    // Said before the first question, not after the first answer is lost.
    if let Err(e) = journal.check() {
        app::update(&mut app, Action::JournalFailed(e));
    }
    let worker = Worker::new(opts.reasoner.clone(), opts.learner, home, case, opts.scenario, opts.robot_step)
        .with_robot(opts.robot.clone());
    let mut runner = Runner::new(worker, Some(journal));
    // The bridge is asked at once, while the engine prepares: a wrong address or token is said
    // before the first question, not after the plan is accepted.
    runner.start(vec![Effect::CheckRobot], &app);
    let result = if opts.plain {
        plain::run(&mut app, &mut runner).await
    } else {
        console(&mut app, &mut runner, &opts.theme).await
    };
    if let Some(found) = &app.found {
        eprintln!("the unfinished session in {} is kept: `apricot tui --resume` brings it back", found.path.display());
    }
    result
}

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
    fn connected(&self) -> Option<Arc<dyn RobotBridge>> {
        self.bridge.lock().ok().and_then(|held| held.clone())
    }

    /// The bridge for a control or a look at the world: a bridge at a URL connects now, but
    /// a simulator starts only with a plan (from the fridge the console expects), never empty.
    fn bridge_for_control(&self) -> Result<Arc<dyn RobotBridge>, String> {
        match (self.connected(), &self.robot) {
            (Some(b), _) => Ok(b),
            (None, crate::bridge::link::Target::Sim) => Err("the simulator has had no plan yet".into()),
            (None, _) => self.bridge(&Fridge::default()),
        }
    }

    /// The bridge, connected the first time it is needed: a simulator starts before `start`.
    fn bridge(&self, start: &Fridge) -> Result<Arc<dyn RobotBridge>, String> {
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
    fn ctx(&self) -> Context<'_> {
        Context {
            home: self.home,
            demonstrations: &self.case.demonstrations,
            scenario: &self.case.scenarios[self.scenario],
        }
    }

    async fn prepare(&self) -> Action {
        Action::Prepared(Session::prepare(&self.reasoner, self.ctx(), self.learner).await.map_err(|e| e.to_string()))
    }

    async fn answer(&self, mut session: Session, q: usize, answer: Option<crate::learner::Answer>) -> Action {
        Action::Answered(
            session.answer(&self.reasoner, self.ctx(), q, answer).await.map(|()| session).map_err(|e| e.to_string()),
        )
    }

    /// The plan for the scenario; with placements the robot already finished (a resumed
    /// session), the plan for the rest, in the fridge that holds them.
    async fn plan(&self, session: Session, placed: Vec<crate::world::Placement>) -> Action {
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
    async fn plan_in(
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
    async fn replan(&self, session: Session, remaining: Vec<crate::fridge::ObjectId>) -> Action {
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
    async fn execute(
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
    async fn adopt(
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
    async fn check_robot(&self) -> Option<Action> {
        let crate::bridge::link::Target::Url(url) = &self.robot else { return None };
        let token = crate::bridge::command::token_from_env();
        Some(Action::RobotChecked(crate::bridge::link::check(url, token).await))
    }

    /// Cancel, e-stop or reset, sent to the bridge.
    async fn control(&self, control: Control) -> Action {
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
    tx: mpsc::UnboundedSender<Action>,
    rx: mpsc::UnboundedReceiver<Action>,
    /// The run of engine work now: its results are taken, an earlier run's dropped.
    run: u64,
    /// The engine tasks of this run, aborted by a cancel.
    engine: Vec<tokio::task::AbortHandle>,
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
    fn begin(&mut self, series: &series::Series, scenario: usize) {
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
    fn ready(&mut self) -> Option<Action> {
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

async fn console(app: &mut App, runner: &mut Runner, theme: &Theme) -> Result<()> {
    let mut terminal = ratatui::init();
    runner.start(vec![Effect::Prepare], app);
    let mut events = EventStream::new();
    let mut ticks = tokio::time::interval(TICK);
    // The tick only turns the spinner: after an idle spell it must not fire the missed ones.
    ticks.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    let result: Result<()> = async {
        let mut dirty = true;
        let mut logged = 0;
        loop {
            while dirty {
                let mut log = scroll::Extent::default();
                let area = terminal.draw(|f| log = view::draw(f, app, theme))?.area;
                // Keys are judged against the screen drawn; drawn again if that changed which
                // keys act (the status line, the question panel and the log's title offer them).
                let before = keys::hints(app);
                runner.apply(app, Action::Drawn { width: area.width, height: area.height, log });
                dirty = keys::hints(app) != before;
            }
            if app.quit {
                return if app.interrupted { Err(Interrupted.into()) } else { Ok(()) };
            }
            let action = tokio::select! {
                Some(event) = events.next() => match event? {
                    Event::Key(k) if k.kind == KeyEventKind::Press => keys::command_for(app, k).map(Action::Command),
                    Event::Resize(..) => { dirty = true; None }
                    _ => None,
                },
                Some(a) = runner.next() => Some(a),
                _ = ticks.tick(), if app.busy() => Some(Action::Tick),
            };
            if let Some(a) = action {
                runner.apply(app, a);
                logged = trace_new_lines(app, logged);
                dirty = true;
            }
        }
    }
    .await;
    ratatui::restore();
    result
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
