//! The console's state and the only place it changes: `update(state, action)`. Slow work
//! (preparing the learner, answering, planning, the robot) is described as an `Effect` that the
//! loop runs as a task; its result comes back as another `Action`. The robot's closed loop
//! (progress, failures, replanning, stops) is `robot_loop`'s part of the update (`cancel`,
//! `leaving` and `next` hold other parts); none of them is imported here, so the state's files
//! import one way. Nothing here draws.

use std::time::Duration;

use crate::dataset::{Case, Scenario};
use crate::fridge::{Home, ObjectId};
use crate::learner::{Answer, Session, StopReason};
use crate::world::against::Against;
use crate::world::default_planner::{Made, Planned};
use crate::world::{Placement, World};

use super::ahead::Ahead;
use super::command::Command;
use super::focus::{Extents, Panes};
use super::journal::Exchange;
use super::robot::{Control, Robot};
use super::series::Series;
use crate::bridge::link::{Fridge, Progress};

/// An answer the engine gave less than this chance is pointed out in the log, with the way to
/// take it back: a slip is the likeliest reason (one in a few dozen answers on the shipped sets).
const SURPRISE: f64 = 0.1;

/// Where the console is in its work.
#[derive(Clone, Debug, PartialEq)]
pub enum Phase {
    /// The engine is reading the demonstrations and building its candidates.
    Preparing,
    /// A question waits for the operator's answer.
    Asking(usize),
    /// The answer to question `0` is being taken into account.
    Thinking(usize),
    /// The engine has stopped asking; the plan is being grounded.
    Planning(StopReason),
    /// The plan is on the map, waiting to be accepted.
    PlanShown(StopReason),
    /// The robot is putting objects away (`App::robot` says how far it got).
    Executing,
    /// The fridge changed under the plan (or the operator asked): the rest is being planned
    /// again from the world as the robot sees it.
    Replanning,
    /// The robot could not place `object` (`message` says why): retry, replan or skip.
    ActionFailed { object: ObjectId, message: String },
    /// The robot stopped before the plan's end (cancelled, emergency-stopped, or the bridge did
    /// not answer): it waits for the operator.
    Halted,
    /// Every placement is done.
    Done,
    /// The work cannot go on (the engine could not prepare, the robot failed): only quitting.
    Failed,
    /// The operator cancelled preparing: there is no session; `r` prepares again.
    Cancelled,
}

/// Quitting while the robot works: the robot is never left without the operator saying so.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Leaving {
    /// The box asks: cancel after the action under way, e-stop now, or leave it running.
    Asking,
    /// The plan is cancelled after the action under way; the console quits when it ends.
    AfterCancel,
    /// The emergency stop was sent; the console quits when the plan has ended.
    AfterEstop,
}

/// Whether the engine stopped because it was sure enough (not at a limit, nor out of questions
/// with the plan still in doubt).
pub fn confident(reason: &StopReason) -> bool {
    matches!(reason, StopReason::Confident { .. })
}

/// A finished plan: positions for what fits, and the rest; who made it and which placements go
/// against the preference, and why.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlanView {
    pub placements: Vec<Placement>,
    pub unplaced: Vec<ObjectId>,
    /// Which planner made it; `None` for a plan followed from an earlier console.
    pub made: Option<Made>,
    pub against: Vec<Against>,
}

impl From<Planned> for PlanView {
    fn from(p: Planned) -> PlanView {
        PlanView { placements: p.placements, unplaced: p.unplaced, made: Some(p.made), against: p.against }
    }
}

#[derive(Clone, Debug)]
pub enum Action {
    Command(Command),
    Prepared(Result<Session, String>),
    Answered(Result<Session, String>),
    Planned(Result<PlanView, String>),
    /// What the robot did with the plan last sent.
    Robot(Progress),
    /// The rest of the plan, made again: the fridge as the robot saw it, and the new plan.
    Replanned(Result<(Fridge, PlanView), String>),
    /// The robot's answer to a control (cancel, e-stop, reset).
    RobotControlled(Control, Result<(), String>),
    /// What the bridge said when the console first asked it.
    RobotChecked(Result<crate::bridge::link::Checked, crate::bridge::link::Unusable>),
    /// The bridge did not answer: the client tries again (its try, and why).
    RobotRetrying(u32, String),
    /// The journal could not be written: the session goes on, but says so (once).
    JournalFailed(String),
    /// The journal was written again after it had failed.
    JournalSaved,
    /// At start, the journal holds an earlier session that did not finish: a box asks before
    /// this one writes over it.
    JournalFound(super::journal::Unfinished),
    /// A piece of background work died without an answer (it panicked).
    WorkFailed(String),
    /// The loop now works on the case `Effect::Begin` named: its journal (if any) is written
    /// afresh there, and `simulator` says whether the robot is a simulator started again.
    Began {
        journal: Option<std::path::PathBuf>,
        simulator: bool,
    },
    /// How long a piece of engine work took (sent just before its result).
    EngineTime(Duration),
    /// `action`, sent by engine work started in run `run` of the runner: the runner takes it
    /// only while that run lasts (a cancel ends it), and `update` takes what it holds.
    Engine {
        run: u64,
        action: Box<Action>,
    },
    /// What the language model has cost so far (sent before a result, by an LLM back end only).
    ModelUsage(crate::usage::Usage),
    /// The screen was drawn at this size, its panes holding `panes`: keys are judged against
    /// what was drawn.
    Drawn {
        width: u16,
        height: u16,
        panes: Extents,
    },
    Tick,
}

/// Work the loop must start for the state to move on.
#[derive(Clone, Debug)]
pub enum Effect {
    Prepare,
    Answer {
        session: Box<Session>,
        question: usize,
        answer: Option<Answer>,
    },
    /// Plan where the objects go; those the robot already `placed` (a resumed session) stay
    /// where they are.
    Plan {
        session: Box<Session>,
        placed: Vec<Placement>,
    },
    /// Send `send` to the robot, for a fridge the console believes is `expected`, as its
    /// `attempt`-th plan.
    Execute {
        send: Vec<Placement>,
        expected: Fridge,
        attempt: u64,
    },
    /// Plan `remaining` again from the world as the robot sees it.
    Replan {
        session: Box<Session>,
        remaining: Vec<ObjectId>,
    },
    /// Cancel the plan, stop the robot, or reset the stop.
    Robot(Control),
    /// Ask the bridge whether it answers and takes the token (at start).
    CheckRobot,
    /// Follow plan `id`, left running by an earlier console, whose placements are `sent`, for
    /// a fridge the console believes is `expected`.
    Adopt {
        id: String,
        sent: Vec<Placement>,
        expected: Fridge,
    },
    /// Write the answers so far to the session journal.
    Journal,
    /// Abort the engine's work in progress; whatever it still sends is dropped (the state has
    /// already gone back to where the operator can act).
    Cancel,
    /// A new session on `scenario` of the series' case: the worker and the journal follow it
    /// (the loop answers with `Action::Began`).
    Begin {
        series: Series,
        scenario: usize,
    },
}

#[derive(Clone)]
pub struct App {
    pub case: Case,
    pub scenario: usize,
    pub home: &'static Home,
    pub world: World,
    pub session: Option<Session>,
    pub phase: Phase,
    pub transcript: Vec<Exchange>,
    pub plan: Option<PlanView>,
    /// Answers waiting for their questions (typed ahead, or replayed from the journal).
    pub ahead: Ahead,
    pub log: Vec<String>,
    /// Where the views of the panes that scroll stand (the log following its newest lines
    /// unless scrolled back), and which has the focus.
    pub panes: Panes,
    /// The error box's text: the errors since it was last closed, a line each.
    pub error: Option<String>,
    pub help: bool,
    /// The terminal was last drawn below the console's minimum size: the screen is one status
    /// line, and only the keys that need no screen act (`keys::WHEN_TOO_SMALL`).
    pub cramped: bool,
    /// `q` or Ctrl-C was pressed while the robot works: what becomes of the robot before the
    /// console quits (a box asks, with its own keys, then the console waits for the robot).
    pub leaving: Option<Leaving>,
    /// The journal cannot be written: the operator's answers are not being saved.
    pub unsaved: bool,
    /// An earlier session's unfinished journal, found at start: nothing writes over it, and a
    /// box takes only its own keys, until the operator says (`f` starts afresh, `q` quits).
    pub found: Option<super::journal::Unfinished>,
    pub quit: bool,
    /// Quit with Ctrl-C: the program ends as an interrupted one.
    pub interrupted: bool,
    /// Ticks while work is in progress: they turn the spinner.
    pub ticks: u64,
    /// The time the engine has worked so far (preparing, answering, planning): what the
    /// status line shows, never the operator's own thinking time.
    pub engine_time: Duration,
    /// The language model's calls, tokens and time per role so far; `None` on the embedded
    /// engine, which calls no model.
    pub model_usage: Option<crate::usage::Usage>,
    /// What the robot has done, and how it stands.
    pub robot: Robot,
    /// The file's cases (or the bundled set's), for what `n` starts after the plan.
    pub series: Series,
}

impl App {
    /// The session on `scenario` of `case`, alone in its series (`run` sets the file's).
    pub fn new(case: Case, scenario: usize, home: &'static Home, world: World) -> App {
        App {
            series: Series::single(case.clone()),
            case,
            scenario,
            home,
            world,
            session: None,
            phase: Phase::Preparing,
            transcript: Vec::new(),
            plan: None,
            ahead: Ahead::default(),
            log: vec!["reading the demonstrations".into()],
            panes: Panes::default(),
            error: None,
            help: false,
            cramped: false,
            leaving: None,
            unsaved: false,
            found: None,
            quit: false,
            interrupted: false,
            ticks: 0,
            engine_time: Duration::ZERO,
            model_usage: None,
            robot: Robot::default(),
        }
    }

    pub fn scenario(&self) -> &Scenario {
        &self.case.scenarios[self.scenario]
    }

    /// The demonstrated placements the learner's most probable preference takes for slips, as
    /// (demonstration, object): the demonstrations panel marks them. None before the engine
    /// has proposed candidates.
    pub fn suspected_slips(&self) -> Vec<(usize, ObjectId)> {
        let Some(crate::reasoner::Candidate::Rules(pref)) = self.session.as_ref().map(|s| s.map_preference()) else {
            return Vec::new();
        };
        crate::reasoner::evidence::slips(self.home, &pref, &self.case.demonstrations)
            .into_iter()
            .filter_map(|s| {
                let d = self.case.demonstrations.get(s.demonstration)?;
                Some((s.demonstration, *d.objects_to_put_away.get(s.step)?))
            })
            .collect()
    }

    pub fn asked(&self) -> usize {
        self.transcript.len()
    }

    /// Whether something is in progress (the spinner turns).
    pub fn busy(&self) -> bool {
        matches!(
            self.phase,
            Phase::Preparing | Phase::Thinking(_) | Phase::Planning(_) | Phase::Executing | Phase::Replanning
        )
    }

    /// Whether the robot has work under way (a plan running, or the rest being planned).
    pub fn robot_busy(&self) -> bool {
        matches!(self.phase, Phase::Executing | Phase::Replanning)
    }

    /// Whether the box that asks what becomes of the robot is open.
    pub fn asking_to_quit(&self) -> bool {
        self.leaving == Some(Leaving::Asking)
    }

    pub(super) fn say(&mut self, line: impl Into<String>) {
        self.log.push(line.into());
    }

    /// Says an error in the log and in the error box; one already on screen stays in the box,
    /// above it (a line each), until the operator closes the box.
    pub(super) fn fail(&mut self, what: &str, message: String) {
        self.say(format!("error: {what}: {message}"));
        let error = format!("{what}: {message}");
        self.error = Some(match self.error.take() {
            Some(shown) => format!("{shown}\n{error}"),
            None => error,
        });
    }

    /// The journal is written after each change, except while it is being replayed.
    pub(super) fn journal(&self) -> Vec<Effect> {
        if self.ahead.replaying() { Vec::new() } else { vec![Effect::Journal] }
    }

    /// Drops the answers that wait, saying so.
    pub(super) fn refuse_waiting(&mut self, why: &str) {
        for line in self.ahead.drop_all(why) {
            self.say(line);
        }
    }

    /// Gives answer `answer` to question `q`: the engine takes it in while the console thinks.
    fn answer(&mut self, q: usize, answer: Option<Answer>) -> Vec<Effect> {
        let Some(session) = &self.session else { return Vec::new() };
        let question = session.questions[q].question.text.clone();
        let chance = answer.map(|a| a.chance(session.p_yes(q)));
        let mut effects = vec![Effect::Answer { session: Box::new(session.clone()), question: q, answer }];
        // The answer before the question, so that a long question cut off by the log's width
        // does not hide it.
        self.say(format!("Q{} {}: {question}", self.asked() + 1, answer.map_or("skipped", |a| a.word())));
        if let Some(c) = chance.filter(|c| *c < SURPRISE) {
            self.say(format!(
                "  the engine gave that answer a {:.0}% chance: if it was a slip, u takes it back",
                c * 100.0
            ));
        }
        self.transcript.push(Exchange { question, answer });
        self.phase = Phase::Thinking(q);
        effects.extend(self.journal());
        effects
    }

    /// After the session changed: the next question (answered at once if an answer waits for
    /// it), or stop and plan.
    fn next_step(&mut self) -> Vec<Effect> {
        let Some(session) = self.session.as_mut() else { return Vec::new() };
        match session.next_question() {
            Some(q) => {
                let asked = session.questions[q].question.text.clone();
                self.phase = Phase::Asking(q);
                match self.ahead.next_for(&asked) {
                    Ok(Some(answer)) => self.answer(q, answer),
                    Ok(None) => Vec::new(),
                    Err(lines) => {
                        lines.into_iter().for_each(|l| self.say(l));
                        Vec::new()
                    }
                }
            }
            None => {
                let reason = session.stop_reason().unwrap_or(StopReason::NothingToAsk { expected_disadvantage: 0.0 });
                if let Some((id, sent)) = self.robot.adopt.take() {
                    self.say(format!("stopped: {reason}"));
                    self.refuse_waiting("the engine stopped asking");
                    return self.adopt(id, sent);
                }
                let effect = Effect::Plan { session: Box::new(session.clone()), placed: self.robot.placed.clone() };
                let stopped = if confident(&reason) { "stopped" } else { "warning: stopped before being sure" };
                self.say(format!("{stopped}: {reason}"));
                self.refuse_waiting("the engine stopped asking");
                self.phase = Phase::Planning(reason);
                vec![effect]
            }
        }
    }
}

/// The one place the state changes. Returns the work to start.
pub fn update(app: &mut App, action: Action) -> Vec<Effect> {
    match action {
        Action::Tick => {
            app.ticks += 1;
            Vec::new()
        }
        Action::Drawn { width, height, panes } => {
            app.cramped = super::screen::too_small(width, height);
            app.panes.drawn(panes);
            Vec::new()
        }
        Action::Engine { action, .. } => update(app, *action),
        Action::EngineTime(took) => {
            app.engine_time += took;
            Vec::new()
        }
        Action::ModelUsage(usage) => {
            app.model_usage = Some(usage);
            Vec::new()
        }
        Action::Prepared(Ok(session)) => {
            if let Some(usage) = &app.model_usage {
                app.say(format!("model: {}", usage.summary()));
            }
            let hypotheses: usize = session.factors.iter().map(|f| f.hypotheses.len()).sum();
            app.say(format!(
                "{}, {}, {}",
                crate::words::count(hypotheses, "candidate"),
                crate::words::count(session.questions.len(), "question"),
                crate::words::count(session.plans.len(), "plan")
            ));
            // On a language model, whose candidates they are (the engine's, standing in, says so).
            if let Some(line) = session.provenance().summary() {
                app.say(line);
            }
            app.session = Some(session);
            app.next_step()
        }
        Action::Prepared(Err(e)) => {
            app.phase = Phase::Failed;
            app.fail("preparing", e);
            app.refuse_waiting("the engine could not prepare");
            Vec::new()
        }
        Action::WorkFailed(e) => {
            // Back to the last place the operator can act from.
            match app.phase {
                Phase::Thinking(q) => {
                    app.transcript.pop();
                    app.phase = Phase::Asking(q);
                }
                Phase::Planning(r) => app.phase = Phase::PlanShown(r),
                Phase::Preparing => app.phase = Phase::Failed,
                Phase::Executing | Phase::Replanning => app.phase = Phase::Halted,
                _ => {}
            }
            app.fail("background work", e);
            let effects = app.journal();
            app.refuse_waiting("the work before them failed");
            effects
        }
        Action::Answered(Ok(session)) => {
            // An error on screen stays until the operator closes it.
            app.session = Some(session);
            app.next_step()
        }
        Action::Answered(Err(e)) => {
            // The session was not changed: ask the same question again.
            if let Phase::Thinking(q) = app.phase {
                app.transcript.pop();
                app.phase = Phase::Asking(q);
            }
            app.fail("taking the answer", e);
            let effects = app.journal();
            app.refuse_waiting("the answer before them failed");
            effects
        }
        Action::Planned(Ok(mut plan)) => {
            let reason = match &app.phase {
                Phase::Planning(r) => *r,
                _ => return Vec::new(),
            };
            app.say(format!("plan: {} placements, {} did not fit", plan.placements.len(), plan.unplaced.len()));
            if let Some(made) = &plan.made {
                app.say(format!("plan: {}", made.said()));
            }
            for a in &plan.against {
                let (o, l) = (app.home.name(a.placement.object), app.home.place_words(a.placement.location));
                app.say(format!("plan: {o} on the {l}, not where the preference wants it: {}", a.detail(app.home)));
            }
            if !app.robot.placed.is_empty() {
                let names: Vec<&str> = app.robot.placed.iter().map(|p| app.home.name(p.object)).collect();
                app.say(format!("already placed before the resume, not sent again: {}", names.join(", ")));
                plan.placements.splice(0..0, app.robot.placed.iter().copied());
            }
            app.plan = Some(plan);
            app.phase = Phase::PlanShown(reason);
            Vec::new()
        }
        Action::Planned(Err(e)) => {
            // No plan to accept; the operator can still undo the last answer and try again.
            if let Phase::Planning(r) = app.phase {
                app.phase = Phase::PlanShown(r);
            }
            app.fail("planning", e);
            Vec::new()
        }
        Action::Robot(progress) => app.robot_progress(progress),
        Action::Replanned(result) => app.replanned(result),
        Action::RobotControlled(control, result) => app.controlled(control, result),
        Action::RobotChecked(result) => app.checked(result),
        Action::RobotRetrying(n, why) => {
            app.robot.connecting = Some((n, why));
            Vec::new()
        }
        Action::JournalFailed(e) => {
            if !app.unsaved {
                app.say(format!("warning: {e}; answers are not being saved"));
            }
            app.unsaved = true;
            Vec::new()
        }
        Action::Began { journal, simulator } => {
            if let Some(path) = journal {
                app.say(format!("journal: started afresh for this case in {}", path.display()));
            }
            app.say(match simulator {
                true => "robot: the simulator starts again, from this case's fridge",
                false => "robot: the same bridge; the fridge is read from the robot before the plan is sent",
            });
            Vec::new()
        }
        Action::JournalFound(found) => {
            app.say(format!(
                "warning: the journal {} holds a session that did not finish ({}); it is kept until you say: f starts \
                 afresh (this session writes over it from its first answer), q quits and keeps it (then `apricot tui \
                 --resume` brings it back)",
                found.path.display(),
                found.summary
            ));
            app.found = Some(found);
            Vec::new()
        }
        Action::JournalSaved => {
            if app.unsaved {
                app.say("the journal is written again: answers are being saved");
            }
            app.unsaved = false;
            Vec::new()
        }
        Action::Command(c) => command(app, c),
    }
}

fn command(app: &mut App, c: Command) -> Vec<Effect> {
    match c {
        Command::Help => {
            app.help = !app.help;
            Vec::new()
        }
        Command::Scroll(m) => {
            app.panes.apply(m);
            Vec::new()
        }
        Command::Focus(step) => {
            app.panes.cycle(step);
            Vec::new()
        }
        // The box on top closes: an error under help stays, to be read once help is closed.
        Command::Close if app.help => {
            app.help = false;
            Vec::new()
        }
        Command::Close => {
            app.error = None;
            Vec::new()
        }
        Command::StartAfresh => {
            if let Some(found) = app.found.take() {
                app.say(format!(
                    "journal: this session writes over the unfinished one in {} from its first answer",
                    found.path.display()
                ));
            }
            Vec::new()
        }
        Command::Robot(c) => app.robot_command(c),
        Command::Next => app.go_on(),
        Command::Quit if app.robot_busy() => {
            app.leaving = Some(Leaving::Asking);
            Vec::new()
        }
        Command::Quit => {
            app.quit = true;
            Vec::new()
        }
        Command::Cancel => app.cancel(),
        Command::Retry => app.retry(),
        Command::ForceQuit | Command::QuitNow | Command::KeepWorking | Command::Leave(_) => app.leave(c),
        Command::Yes | Command::No | Command::Skip => {
            let answer = match c {
                Command::Yes => Some(Answer::Yes),
                Command::No => Some(Answer::No),
                _ => None,
            };
            match app.phase {
                Phase::Asking(q) => app.answer(q, answer),
                Phase::Preparing | Phase::Thinking(_) => {
                    app.ahead.type_ahead(answer);
                    let word = answer.map_or("skip", |a| a.word());
                    app.say(format!("typed ahead: {word} ({} waiting for their questions)", app.ahead.len()));
                    Vec::new()
                }
                _ => Vec::new(),
            }
        }
        Command::Undo if matches!(app.phase, Phase::Preparing | Phase::Thinking(_)) => {
            if app.ahead.take_back().is_some() {
                app.say(format!("taken back: the last answer typed ahead ({} waiting)", app.ahead.len()));
            }
            Vec::new()
        }
        Command::Undo => {
            let undoable = matches!(app.phase, Phase::Asking(_) | Phase::PlanShown(_));
            let Some(session) = app.session.as_mut().filter(|_| undoable) else { return Vec::new() };
            if session.undo().is_none() {
                return Vec::new();
            }
            let gone = app.transcript.pop();
            app.plan = None;
            if let Some(e) = gone {
                app.say(format!("undone: {}", e.question));
            }
            let mut effects = app.next_step();
            effects.extend(app.journal());
            effects
        }
        Command::Accept => {
            let (Phase::PlanShown(_), Some(plan)) = (&app.phase, &app.plan) else { return Vec::new() };
            if plan.placements.is_empty() {
                app.say("nothing to send: no object of the plan fits");
                return Vec::new();
            }
            app.say(format!("accepted: sending {} placements to the robot", app.rest().len()));
            app.send_rest()
        }
    }
}
