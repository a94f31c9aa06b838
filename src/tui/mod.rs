//! The operator console. `run` owns the terminal: one loop over key events, the results of
//! background work and a tick, redrawing only when something changed. The state and its update
//! live in `app` (the robot's closed loop in `robot_loop`, what follows a finished plan in
//! `next` and `series`), what the keys mean in `command`, which key means it when in `keys`,
//! which pane they scroll in `focus` and `scroll`, the drawing in `view`, the colours in
//! `theme`; the `Worker` runs the effects' work, the `Runner` starts it. `--plain` (or no
//! terminal) runs the same state machine line by line, for screen readers and logs.

pub mod ahead;
pub mod app;
mod cancel;
pub mod command;
pub mod config;
pub mod editor;
pub mod focus;
pub mod journal;
pub mod keys;
pub mod leaving;
pub mod next;
pub mod picker;
pub mod places;
mod plain;
pub mod robot;
mod robot_loop;
mod runner;
pub mod screen;
pub mod scroll;
pub mod series;
pub mod theme;
pub mod view;

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context as _, Result};
use crossterm::event::{Event, EventStream, KeyEventKind};
use futures::StreamExt;

use crate::fridge::Home;
use crate::learner::LearnerConfig;
use crate::reasoner::chosen::Chosen;
use crate::world::World;
use app::{Action, App, Effect};
use runner::trace_new_lines;
pub use runner::{Interrupted, Runner, Worker, settle};
use theme::Theme;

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
                let mut panes = focus::Extents::default();
                let area = terminal.draw(|f| panes = view::draw(f, app, theme))?.area;
                // Keys are judged against the screen drawn; drawn again if that changed which
                // keys act (the status line and the question panel offer them) or where a
                // pane's view stands (a log scrolled to its end follows its newest line again).
                let before = (keys::hints(app), app.panes.clone());
                runner.apply(app, Action::Drawn { width: area.width, height: area.height, panes });
                dirty = (keys::hints(app), app.panes.clone()) != before;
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
