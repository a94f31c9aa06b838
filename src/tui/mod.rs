//! The operator console. `run` owns the terminal: one loop over key events, the results of
//! background work and a tick, redrawing only when something changed. The state and its update
//! live in `app`, the keys in `keys`, the drawing in `view`, the colours in `theme`. `--plain`
//! (or no terminal) runs the same state machine line by line, for screen readers and logs.

pub mod ahead;
pub mod app;
pub mod config;
pub mod editor;
pub mod journal;
pub mod keys;
pub mod picker;
pub mod screen;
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
use tokio_util::sync::CancellationToken;

use crate::dataset::Case;
use crate::fridge::Catalog;
use crate::learner::{LearnerConfig, Session};
use crate::reasoner::chosen::Chosen;
use crate::reasoner::{Context, Reasoner};
use crate::world::{Fridge2D, World, refine};
use app::{Action, App, Effect, PlanView};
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
    pub case: Case,
    /// The run's catalog (`--catalog`, or the builtin one): the case's objects are named in it.
    pub catalog: &'static Catalog,
    /// How to name the case in the journal (FILE:ID, or the bundled set).
    pub case_spec: String,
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
}

const TICK: Duration = Duration::from_millis(250);

pub async fn run(opts: Options) -> Result<()> {
    let catalog = opts.catalog;
    let scenario = opts.case.scenarios.get(opts.scenario).context("the case has no such scenario")?;
    let world = World::from_state(Fridge2D::benchmark(), catalog, &scenario.initial)
        .with_context(|| format!("case {}: scenario {}", opts.case.id, opts.scenario))?;
    let mut app = App::new(opts.case.clone(), opts.scenario, catalog, world);
    let journal = journal::Target::new(
        opts.journal.clone(),
        &opts.case_spec,
        (&opts.case, catalog),
        opts.scenario,
        opts.engine_settings.clone(),
    );
    if !opts.replay.is_empty() {
        journal.same_case().map_err(anyhow::Error::msg)?;
    }
    app.ahead.replay(opts.replay.clone());
    // Said before the first question, not after the first answer is lost.
    if let Err(e) = journal.check() {
        app::update(&mut app, Action::JournalFailed(e));
    }
    let worker =
        Worker::new(opts.reasoner.clone(), opts.learner, catalog, opts.case.clone(), opts.scenario, opts.robot_step)
            .with_robot(opts.robot.clone());
    if opts.plain {
        plain(&mut app, &worker, &journal).await
    } else {
        console(&mut app, &worker, &journal, &opts.theme).await
    }
}

/// Runs the effects' work. Every piece of work owns what it needs, so it can run as a task.
#[derive(Clone)]
pub struct Worker {
    reasoner: Chosen,
    learner: LearnerConfig,
    catalog: &'static Catalog,
    case: Case,
    scenario: usize,
    robot_step: Duration,
    robot: crate::bridge::link::Target,
    /// Cancels the engine work in progress; replaced by a fresh one each time it is used.
    cancel: Arc<Mutex<CancellationToken>>,
}

/// What a piece of engine work reports when the operator cancelled it.
const CANCELLED: &str = "cancelled by the operator";

impl Worker {
    pub fn new(
        reasoner: Chosen,
        learner: LearnerConfig,
        catalog: &'static Catalog,
        case: Case,
        scenario: usize,
        robot_step: Duration,
    ) -> Worker {
        let robot = crate::bridge::link::Target::Sim;
        Worker { reasoner, learner, catalog, case, scenario, robot_step, robot, cancel: Arc::default() }
    }

    /// The same worker, sending plans to `robot`.
    pub fn with_robot(self, robot: crate::bridge::link::Target) -> Worker {
        Worker { robot, ..self }
    }

    /// Stops the engine work in progress (its requests are dropped); later work runs as usual.
    pub fn cancel(&self) {
        if let Ok(mut token) = self.cancel.lock() {
            token.cancel();
            *token = CancellationToken::new();
        }
    }

    /// The result of one piece of engine work; `None` for the robot and the journal, which the
    /// loop handles itself.
    pub async fn perform(&self, effect: Effect) -> Option<Action> {
        let token = self.cancel.lock().map(|t| t.clone()).unwrap_or_default();
        let (work, cancelled): (BoxFuture<'_, Action>, Action) = match effect {
            Effect::Prepare => (Box::pin(self.prepare()), Action::Prepared(Err(CANCELLED.into()))),
            Effect::Answer { session, question, answer } => {
                (Box::pin(self.answer(*session, question, answer)), Action::Answered(Err(CANCELLED.into())))
            }
            Effect::Plan { session } => (Box::pin(self.plan(*session)), Action::Planned(Err(CANCELLED.into()))),
            Effect::Execute { .. } | Effect::Journal | Effect::Cancel => return None,
        };
        Some(tokio::select! {
            done = work => done,
            () = token.cancelled() => cancelled,
        })
    }

    /// The case's demonstrations and scenario, as every engine call needs them.
    fn ctx(&self) -> Context<'_> {
        Context {
            catalog: self.catalog,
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

    async fn plan(&self, session: Session) -> Action {
        let ctx = self.ctx();
        let preference = session.outcome().preference;
        let result = async {
            let world = World::from_state(Fridge2D::benchmark(), ctx.catalog, &ctx.scenario.initial)
                .map_err(|e| e.to_string())?;
            let r = refine::plan_and_ground(&self.reasoner, ctx, &preference, &world, refine::ATTEMPTS)
                .await
                .map_err(|e| e.to_string())?;
            Ok(PlanView { placements: r.grounded.placements, unplaced: r.grounded.unplaced })
        };
        Action::Planned(result.await)
    }

    /// The plan to the robot through its bridge (`bridge::link`), each placement reported as it
    /// is done, then the end: every placement, or why not.
    async fn execute(&self, plan: PlanView, tx: mpsc::UnboundedSender<Action>) {
        use crate::bridge::link::{Progress, execute};
        let send = |p: Progress| {
            tx.send(match p {
                Progress::Placed(i) => Action::RobotStep(i),
                Progress::Finished(end) => Action::RobotFinished(end),
            })
            .is_ok()
        };
        match self.robot.connect(self.catalog, &self.case.scenarios[self.scenario], self.robot_step) {
            Ok(bridge) => execute(&*bridge, self.catalog, &plan.placements, send).await,
            Err(e) => drop(send(Progress::Finished(Err(e)))),
        }
    }
}

/// Starts each effect as a task that reports back on `tx` (a task that dies reports that too);
/// the journal is written at once.
fn start(
    effects: Vec<Effect>,
    app: &App,
    worker: &Worker,
    journal: &journal::Target,
    tx: &mpsc::UnboundedSender<Action>,
) {
    for effect in effects {
        let (w, tx) = (worker.clone(), tx.clone());
        match effect {
            Effect::Prepare | Effect::Answer { .. } | Effect::Plan { .. } => {
                let report = tx.clone();
                let task = tokio::spawn(async move {
                    let began = std::time::Instant::now();
                    if let Some(a) = w.perform(effect).await {
                        let _ = report.send(Action::EngineTime(began.elapsed()));
                        if let Some(llm) = w.reasoner.llm() {
                            let _ = report.send(Action::ModelUsage(llm.usage()));
                        }
                        let _ = report.send(a);
                    }
                });
                tokio::spawn(async move {
                    if let Err(e) = task.await {
                        let _ = tx.send(Action::WorkFailed(e.to_string()));
                    }
                });
            }
            Effect::Cancel => worker.cancel(),
            Effect::Execute { plan } => {
                tokio::spawn(async move { w.execute(plan, tx).await });
            }
            Effect::Journal => match journal.write(&app.transcript) {
                Err(e) => drop(tx.send(Action::JournalFailed(e))),
                Ok(()) if app.unsaved => drop(tx.send(Action::JournalSaved)),
                Ok(()) => {}
            },
        }
    }
}

async fn console(app: &mut App, worker: &Worker, journal: &journal::Target, theme: &Theme) -> Result<()> {
    let mut terminal = ratatui::init();
    let (tx, mut rx) = mpsc::unbounded_channel();
    start(vec![Effect::Prepare], app, worker, journal, &tx);
    let mut events = EventStream::new();
    let mut ticks = tokio::time::interval(TICK);
    // The tick only turns the spinner: after an idle spell it must not fire the missed ones.
    ticks.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    let result: Result<()> = async {
        let mut dirty = true;
        let mut logged = 0;
        loop {
            if dirty {
                terminal.draw(|f| view::draw(f, app, theme))?;
                dirty = false;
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
                Some(a) = rx.recv() => Some(a),
                _ = ticks.tick(), if app.busy() => Some(Action::Tick),
            };
            if let Some(a) = action {
                let effects = app::update(app, a);
                start(effects, app, worker, journal, &tx);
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
fn trace_new_lines(app: &App, from: usize) -> usize {
    for line in &app.log[from.min(app.log.len())..] {
        if line.starts_with("error") {
            tracing::error!("{line}");
        } else {
            tracing::info!("{line}");
        }
    }
    app.log.len()
}

/// The line-oriented console: the same states and keys, printed and read a line at a time.
async fn plain(app: &mut App, worker: &Worker, journal: &journal::Target) -> Result<()> {
    use tokio::io::{AsyncBufReadExt, BufReader};
    let (tx, mut rx) = mpsc::unbounded_channel();
    let mut input = BufReader::new(tokio::io::stdin()).lines();
    let mut printed = 0;
    start(vec![Effect::Prepare], app, worker, journal, &tx);
    loop {
        // What has already come back (a journal that failed, say) is taken in before anything
        // is printed or asked.
        while let Ok(a) = rx.try_recv() {
            let effects = app::update(app, a);
            start(effects, app, worker, journal, &tx);
        }
        for line in &app.log[printed..] {
            println!("{line}");
        }
        printed = trace_new_lines(app, printed);
        if app.quit || matches!(app.phase, app::Phase::Done) || app.error.is_some() {
            return app.error.clone().map_or(Ok(()), |e| Err(anyhow::anyhow!(e)));
        }
        // The robot's work is watched, not interrupted: input is read only when a question or
        // the plan waits.
        let waiting = matches!(app.phase, app::Phase::Asking(_) | app::Phase::PlanShown(_));
        let action = if waiting {
            if let (app::Phase::Asking(q), Some(s)) = (&app.phase, &app.session) {
                // What the candidates panel shows, in words: the asked category's leading groups.
                let f = s.questions[*q].factor;
                let top: Vec<String> =
                    s.candidates(f).iter().take(3).map(|(text, p)| format!("{:.0}% {text}", 100.0 * p)).collect();
                println!("candidates for {}: {}", s.factors[f].label, top.join("; "));
                println!("Q{}: {}  {}", app.asked() + 1, s.questions[*q].question.text, keys::prompt(app));
            } else {
                print_plan(app);
                match &app.plan {
                    Some(p) if p.placements.is_empty() => {
                        println!("nothing to send: no object of the plan fits {}", keys::prompt(app))
                    }
                    _ => println!("accept the plan? {}", keys::prompt(app)),
                }
            }
            let Some(line) = input.next_line().await? else { return Ok(()) };
            let key = line.trim().chars().next().unwrap_or(' ');
            let event = crossterm::event::KeyEvent::from(crossterm::event::KeyCode::Char(key));
            match keys::command_for(app, event) {
                Some(keys::Command::Help) => {
                    keys::KEYS.iter().for_each(|b| println!("  {:>7}  {}", b.label, b.does));
                    None
                }
                Some(c) => Some(Action::Command(c)),
                None => {
                    println!("'{}' does nothing now; ? lists the keys", line.trim());
                    None
                }
            }
        } else {
            rx.recv().await
        };
        if let Some(a) = action {
            let effects = app::update(app, a);
            start(effects, app, worker, journal, &tx);
        }
    }
}

fn print_plan(app: &App) {
    let Some(plan) = &app.plan else { return };
    for (i, p) in plan.placements.iter().enumerate() {
        println!("  {}. {} → {} (x = {:.3})", i + 1, app.catalog.name(p.object), p.location, p.rect.x);
    }
    for &o in &plan.unplaced {
        println!("  did not fit: {}", app.catalog.name(o));
    }
}
