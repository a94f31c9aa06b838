//! The console's keys, declared once: the table below both handles key presses and is what the
//! help overlay and the status line show, so help never drifts from the real bindings. Each
//! binding's `active` test describes the screen; what covers it (the help overlay, a terminal
//! too small to show it) is judged apart, by `reaches`, so that help can say what acts on the
//! screen under it. The machinery (`Binding`, `find`, `offered_in`, `hints_in`, `each_key`)
//! serves any screen's table: the case editor declares its own with it (`editor::keys`).

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

use super::app::{App, Leaving, Phase};
use super::command::{Choice, Command, RobotCommand};
use super::focus::Step;
use super::scroll::Move;

/// One key of a screen whose state is `S`, meaning command `C` while `active` says so.
pub struct Binding<S: 'static, C: 'static> {
    /// The key as `find` sees it: letters in lower case, Ctrl-C as `CTRL_C`.
    pub key: KeyCode,
    /// How the key is written in help ("y", "Esc", "Ctrl-C").
    pub label: &'static str,
    pub command: C,
    /// One word for the status line.
    pub hint: &'static str,
    pub does: &'static str,
    /// Whether the key does something now.
    pub active: fn(&S) -> bool,
}

/// Ctrl-C in a table: it always interrupts, so status lines leave it out.
pub const CTRL_C: KeyCode = KeyCode::Char('\u{3}');

/// Keys that act on what is on screen do nothing while a box hides it (the error, the quit
/// box). Help is not one of these: it lists what acts under it (see `reaches`).
fn visible(app: &App) -> bool {
    app.error.is_none() && app.leaving.is_none() && app.found.is_none()
}
/// The box that asks about the unfinished journal found at start takes only its own keys.
fn journal_found(app: &App) -> bool {
    app.found.is_some() && app.leaving.is_none()
}
/// The box that asks what becomes of the robot takes only its own keys.
fn confirming(app: &App) -> bool {
    app.asking_to_quit()
}
/// The box's choices while the robot works: cancel needs a plan at the robot, leaving it
/// running a robot that outlives the console.
fn can_cancel_and_quit(app: &App) -> bool {
    app.asking_to_quit() && matches!(app.phase, Phase::Executing)
}
fn can_estop_and_quit(app: &App) -> bool {
    (app.asking_to_quit() && app.robot_busy()) || app.leaving == Some(Leaving::AfterCancel)
}
fn can_leave_running(app: &App) -> bool {
    app.asking_to_quit() && app.robot_busy() && app.robot.remote
}
/// The robot's plan ended under the box: nothing is left to decide.
fn can_quit_now(app: &App) -> bool {
    app.asking_to_quit() && !app.robot_busy()
}
/// Answers are taken while a question waits, and queued while the engine works towards one.
fn asking(app: &App) -> bool {
    matches!(app.phase, Phase::Asking(_) | Phase::Thinking(_) | Phase::Preparing) && visible(app)
}
/// Undo takes back the last answer given, or the last one typed ahead.
fn can_undo(app: &App) -> bool {
    let given = !app.transcript.is_empty() && matches!(app.phase, Phase::Asking(_) | Phase::PlanShown(_));
    let typed = app.ahead.typed_last() && matches!(app.phase, Phase::Thinking(_) | Phase::Preparing);
    (given || typed) && visible(app)
}
fn plan_shown(app: &App) -> bool {
    matches!(app.phase, Phase::PlanShown(_))
        && app.plan.as_ref().is_some_and(|p| !p.placements.is_empty())
        && visible(app)
}
/// The engine is working towards a question or a plan.
fn working(app: &App) -> bool {
    matches!(app.phase, Phase::Preparing | Phase::Thinking(_) | Phase::Planning(_)) && visible(app)
}
/// Preparing failed (or was cancelled): there is no session yet to go on with.
fn prepare_failed(app: &App) -> bool {
    matches!(app.phase, Phase::Failed | Phase::Cancelled) && app.session.is_none() && visible(app)
}
/// Planning failed (or was cancelled): the engine has stopped asking, and there is no plan.
fn plan_missing(app: &App) -> bool {
    matches!(app.phase, Phase::PlanShown(_)) && app.plan.is_none() && app.session.is_some() && visible(app)
}
/// The robot is carrying out a plan.
fn executing(app: &App) -> bool {
    matches!(app.phase, Phase::Executing) && visible(app)
}
/// The emergency stop works whenever the robot has a plan, over any box on screen, and needs
/// no confirmation.
fn can_estop(app: &App) -> bool {
    // Under the box that asks what becomes of the robot, its own `e` stops it.
    !app.robot.estopped
        && !can_estop_and_quit(app)
        && matches!(app.phase, Phase::Executing | Phase::Replanning | Phase::ActionFailed { .. } | Phase::Halted)
}
fn estopped(app: &App) -> bool {
    app.robot.estopped && matches!(app.phase, Phase::Halted) && visible(app)
}
/// An action failed: the operator chooses what happens to it.
fn action_failed(app: &App) -> bool {
    matches!(app.phase, Phase::ActionFailed { .. }) && visible(app)
}
/// The robot stopped before the plan's end and may go on.
fn halted(app: &App) -> bool {
    matches!(app.phase, Phase::Halted) && !app.robot.estopped && !app.rest().is_empty() && visible(app)
}
/// The plan finished and a scenario or case comes after this one.
fn can_go_on(app: &App) -> bool {
    app.upcoming().is_some() && visible(app)
}
fn always(_: &App) -> bool {
    true
}
fn unless_confirming(app: &App) -> bool {
    app.leaving.is_none() && app.found.is_none()
}
/// `q` quits unless the quit box is open (under the journal's box too: it keeps the journal).
fn can_quit(app: &App) -> bool {
    app.leaving.is_none()
}
/// Tab has another pane on screen to give the focus to.
fn can_focus(app: &App) -> bool {
    app.panes.can_cycle() && visible(app)
}
/// The focused pane holds rows above those it shows (older lines, in the log), or below.
fn can_scroll_up(app: &App) -> bool {
    app.panes.can_move(Move::Up) && visible(app)
}
fn can_scroll_down(app: &App) -> bool {
    app.panes.can_move(Move::Down) && visible(app)
}
fn overlay(app: &App) -> bool {
    (app.help || app.error.is_some()) && app.leaving.is_none()
}

/// Every key the console knows.
pub const KEYS: &[Binding<App, Command>] = &[
    Binding {
        key: KeyCode::Char('e'),
        label: "e",
        command: Command::Leave(Choice::Estop),
        hint: "e-stop now, then quit",
        does: "when quitting: the emergency stop now, then quit",
        active: can_estop_and_quit,
    },
    Binding {
        key: KeyCode::Char('e'),
        label: "e",
        command: Command::Robot(RobotCommand::Estop),
        hint: "E-STOP",
        does: "emergency stop, at once (no confirmation)",
        active: can_estop,
    },
    Binding {
        key: KeyCode::Char('y'),
        label: "y",
        command: Command::Yes,
        hint: "yes",
        does: "answer yes",
        active: asking,
    },
    Binding {
        key: KeyCode::Char('n'),
        label: "n",
        command: Command::No,
        hint: "no",
        does: "answer no",
        active: asking,
    },
    Binding {
        key: KeyCode::Char('s'),
        label: "s",
        command: Command::Skip,
        hint: "skip",
        does: "skip the question",
        active: asking,
    },
    Binding {
        key: KeyCode::Char('u'),
        label: "u",
        command: Command::Undo,
        hint: "undo",
        does: "undo the last answer",
        active: can_undo,
    },
    Binding {
        key: KeyCode::Char('a'),
        label: "a",
        command: Command::Accept,
        hint: "accept",
        does: "accept the plan and send it to the robot",
        active: plan_shown,
    },
    Binding {
        key: KeyCode::Char('c'),
        label: "c",
        command: Command::Cancel,
        hint: "cancel",
        does: "cancel the engine's work in progress",
        active: working,
    },
    Binding {
        key: KeyCode::Char('r'),
        label: "r",
        command: Command::Retry,
        hint: "retry",
        does: "prepare again after it failed or was cancelled",
        active: prepare_failed,
    },
    Binding {
        key: KeyCode::Char('r'),
        label: "r",
        command: Command::Retry,
        hint: "plan again",
        does: "plan again after it failed or was cancelled",
        active: plan_missing,
    },
    Binding {
        key: KeyCode::Char('c'),
        label: "c",
        command: Command::Robot(RobotCommand::Cancel),
        hint: "cancel plan",
        does: "cancel the robot's plan after this action",
        active: executing,
    },
    Binding {
        key: KeyCode::Char('r'),
        label: "r",
        command: Command::Robot(RobotCommand::Retry),
        hint: "retry it",
        does: "after a failed action: try it again",
        active: action_failed,
    },
    Binding {
        key: KeyCode::Char('p'),
        label: "p",
        command: Command::Robot(RobotCommand::Replan),
        hint: "replan",
        does: "after a failed action: replan the rest",
        active: action_failed,
    },
    Binding {
        key: KeyCode::Char('s'),
        label: "s",
        command: Command::Robot(RobotCommand::Skip),
        hint: "skip it",
        does: "after a failed action: skip that object",
        active: action_failed,
    },
    Binding {
        key: KeyCode::Char('a'),
        label: "a",
        command: Command::Robot(RobotCommand::Continue),
        hint: "send the rest",
        does: "after a stop: send the rest of the plan",
        active: halted,
    },
    Binding {
        key: KeyCode::Char('o'),
        label: "o",
        command: Command::Robot(RobotCommand::Reset),
        hint: "reset stop",
        does: "reset the emergency stop",
        active: estopped,
    },
    Binding {
        key: KeyCode::Char('n'),
        label: "n",
        command: Command::Next,
        hint: "next",
        does: "after a plan: the next scenario or case",
        active: can_go_on,
    },
    Binding {
        key: KeyCode::Char('?'),
        label: "?",
        command: Command::Help,
        hint: "help",
        does: "show or hide this help",
        active: unless_confirming,
    },
    Binding {
        key: KeyCode::Esc,
        label: "Esc",
        command: Command::Close,
        hint: "close",
        does: "close help or an error message",
        active: overlay,
    },
    Binding {
        key: KeyCode::Char('f'),
        label: "f",
        command: Command::StartAfresh,
        hint: "start afresh (writes over it)",
        does: "start afresh: this session writes over the unfinished journal",
        active: journal_found,
    },
    Binding {
        key: KeyCode::Char('q'),
        label: "q",
        command: Command::Quit,
        hint: "quit, keeping it",
        does: "quit, keeping the unfinished journal",
        active: journal_found,
    },
    Binding {
        key: KeyCode::Char('q'),
        label: "q",
        command: Command::Quit,
        hint: "quit",
        does: "quit (asks what becomes of a working robot)",
        active: can_quit,
    },
    Binding {
        key: CTRL_C,
        label: "Ctrl-C",
        command: Command::ForceQuit,
        hint: "quit",
        does: "quit at once (asks what becomes of a working robot)",
        active: always,
    },
    // Keys that do the same either way share their `does`: help lists them on one row. Those
    // without a hint are left off the status line, which has no room for every one.
    Binding {
        key: KeyCode::Tab,
        label: "Tab",
        command: Command::Focus(Step::Next),
        hint: "focus",
        does: "move the focus: candidates, plan, log",
        active: can_focus,
    },
    Binding {
        key: KeyCode::BackTab,
        label: "Shift-Tab",
        command: Command::Focus(Step::Back),
        hint: "",
        does: "move the focus: candidates, plan, log",
        active: can_focus,
    },
    Binding {
        key: KeyCode::Up,
        label: "↑",
        command: Command::Scroll(Move::Up),
        hint: "scroll",
        does: "scroll the focused pane a row",
        active: can_scroll_up,
    },
    Binding {
        key: KeyCode::Down,
        label: "↓",
        command: Command::Scroll(Move::Down),
        hint: "scroll",
        does: "scroll the focused pane a row",
        active: can_scroll_down,
    },
    Binding {
        key: KeyCode::PageUp,
        label: "PgUp",
        command: Command::Scroll(Move::PageUp),
        hint: "",
        does: "scroll the focused pane a page",
        active: can_scroll_up,
    },
    Binding {
        key: KeyCode::PageDown,
        label: "PgDn",
        command: Command::Scroll(Move::PageDown),
        hint: "",
        does: "scroll the focused pane a page",
        active: can_scroll_down,
    },
    Binding {
        key: KeyCode::Char('c'),
        label: "c",
        command: Command::Leave(Choice::Cancel),
        hint: "cancel after this action, then quit",
        does: "when quitting: cancel after this action, then quit",
        active: can_cancel_and_quit,
    },
    Binding {
        key: KeyCode::Char('l'),
        label: "l",
        command: Command::Leave(Choice::Running),
        hint: "leave it running",
        does: "when quitting: leave the plan running (--resume follows it)",
        active: can_leave_running,
    },
    Binding {
        key: KeyCode::Char('y'),
        label: "y",
        command: Command::QuitNow,
        hint: "quit now",
        does: "when quitting: quit (the robot's plan has ended)",
        active: can_quit_now,
    },
    // So that `q` quits where `y` is not taken (a terminal too small to show the box).
    Binding {
        key: KeyCode::Char('q'),
        label: "q",
        command: Command::QuitNow,
        hint: "quit now",
        does: "when quitting: quit (the robot's plan has ended)",
        active: can_quit_now,
    },
    Binding {
        key: KeyCode::Char('n'),
        label: "n",
        command: Command::KeepWorking,
        hint: "keep working",
        does: "when quitting: do not quit; the robot carries on",
        active: confirming,
    },
    Binding {
        key: KeyCode::Esc,
        label: "Esc",
        command: Command::KeepWorking,
        hint: "keep working",
        does: "when quitting: do not quit; the robot carries on",
        active: confirming,
    },
];

/// The keys that act while the terminal is too small to show the screen: the emergency stop
/// and quitting. Every other key would act on a screen the operator cannot see.
pub const WHEN_TOO_SMALL: [KeyCode; 3] = [KeyCode::Char('e'), KeyCode::Char('q'), CTRL_C];

/// The part of the console a key belongs to: help lists the keys under these headings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    Answering,
    Plan,
    Robot,
    View,
}

impl Group {
    pub const ALL: [Group; 4] = [Group::Answering, Group::Plan, Group::Robot, Group::View];

    pub fn name(self) -> &'static str {
        match self {
            Group::Answering => "Answering",
            Group::Plan => "Plan",
            Group::Robot => "Robot",
            Group::View => "View",
        }
    }

    /// The group of `c`; `None` for the quit box's own keys, which that box lists (help never
    /// shows over it).
    pub fn of(c: Command) -> Option<Group> {
        match c {
            Command::Yes | Command::No | Command::Skip | Command::Undo => Some(Group::Answering),
            Command::Accept | Command::Cancel | Command::Retry | Command::Next => Some(Group::Plan),
            Command::Robot(_) => Some(Group::Robot),
            Command::Help
            | Command::Close
            | Command::Quit
            | Command::ForceQuit
            | Command::Scroll(_)
            | Command::Focus(_) => Some(Group::View),
            Command::QuitNow | Command::KeepWorking | Command::Leave(_) | Command::StartAfresh => None,
        }
    }
}

/// Whether binding `b` reaches the screen through what covers it. While the terminal is too
/// small only `WHEN_TOO_SMALL` does; while help shows, only help's own keys, quitting (and the
/// box it opens over help) and the emergency stop: the rest (scrolling and moving the focus
/// too) act on the screen under help, which help lists but the operator cannot see.
fn reaches(app: &App, b: &Binding<App, Command>) -> bool {
    let over_help = (matches!(Group::of(b.command), Some(Group::View) | None)
        && !matches!(b.command, Command::Scroll(_) | Command::Focus(_)))
        || b.command == Command::Robot(RobotCommand::Estop);
    (!app.cramped || WHEN_TOO_SMALL.contains(&b.key)) && (!app.help || over_help)
}

/// The command a key press means now, if any.
pub fn command_for(app: &App, key: KeyEvent) -> Option<Command> {
    find_where(KEYS, app, key, |b| reaches(app, b))
}

/// A key press as tables name keys: letters in lower case, Ctrl-C as `CTRL_C`.
pub fn code(key: KeyEvent) -> KeyCode {
    match key.code {
        KeyCode::Char('c') if key.modifiers.contains(KeyModifiers::CONTROL) => CTRL_C,
        KeyCode::Char(c) => KeyCode::Char(c.to_ascii_lowercase()),
        other => other,
    }
}

/// The command of the first binding of `table` for `key` that is active in `state`.
pub fn find<S, C: Copy>(table: &[Binding<S, C>], state: &S, key: KeyEvent) -> Option<C> {
    find_where(table, state, key, |_| true)
}

/// The command a key press means on a screen with a line that letters are typed into (the
/// editor's catalog, the picker's filter): a binding of `table`, else `typed` with the
/// character when `typing` holds (Ctrl held down types nothing). While the terminal is too
/// small (`cramped`) only `WHEN_TOO_SMALL` act, and nothing is typed.
pub fn typed_or_bound<S, C: Copy>(
    table: &[Binding<S, C>],
    state: &S,
    key: KeyEvent,
    (cramped, typing): (bool, bool),
    typed: C,
) -> Option<(C, Option<char>)> {
    if cramped {
        return find_where(table, state, key, |b| WHEN_TOO_SMALL.contains(&b.key)).map(|c| (c, None));
    }
    if let Some(c) = find(table, state, key) {
        return Some((c, None));
    }
    match key.code {
        KeyCode::Char(c) if typing && !key.modifiers.contains(KeyModifiers::CONTROL) && !c.is_control() => {
            Some((typed, Some(c)))
        }
        _ => None,
    }
}

/// `find` among the bindings that pass `keep`.
pub fn find_where<S, C: Copy>(
    table: &[Binding<S, C>],
    state: &S,
    key: KeyEvent,
    keep: impl Fn(&Binding<S, C>) -> bool,
) -> Option<C> {
    let code = code(key);
    table.iter().find(|b| b.key == code && keep(b) && (b.active)(state)).map(|b| b.command)
}

/// The keys of `table` that do something now and pass `keep`, with the labels of keys for the
/// same command, or with the same hint, joined ("n/Esc", "↑/↓ choose"), each with its
/// (first) command and hint.
fn grouped<S, C: Copy + PartialEq>(
    table: &[Binding<S, C>],
    state: &S,
    keep: impl Fn(&Binding<S, C>) -> bool,
) -> Vec<(C, String, &'static str)> {
    let mut entries: Vec<(C, Vec<&str>, &'static str)> = Vec::new();
    for b in table.iter().filter(|b| keep(b) && (b.active)(state)) {
        match entries.iter_mut().find(|(c, _, hint)| *c == b.command || (!hint.is_empty() && *hint == b.hint)) {
            Some((_, labels, _)) if !labels.contains(&b.label) => labels.push(b.label),
            Some(_) => {}
            None => entries.push((b.command, vec![b.label], b.hint)),
        }
    }
    entries.into_iter().map(|(c, labels, hint)| (c, labels.join("/"), hint)).collect()
}

/// The keys for `commands` that do something now, in that order, as "[y] yes  [n/Esc] no".
pub fn offered(app: &App, commands: &[Command]) -> String {
    offered_where(KEYS, app, commands, |b| reaches(app, b))
}

/// `offered` for any screen's table.
pub fn offered_in<S, C: Copy + PartialEq>(table: &[Binding<S, C>], state: &S, commands: &[C]) -> String {
    offered_where(table, state, commands, |_| true)
}

fn offered_where<S, C: Copy + PartialEq>(
    table: &[Binding<S, C>],
    state: &S,
    commands: &[C],
    keep: impl Fn(&Binding<S, C>) -> bool,
) -> String {
    let mut keys = grouped(table, state, |b| commands.contains(&b.command) && keep(b));
    keys.sort_by_key(|(c, ..)| commands.iter().position(|x| x == c));
    keys.iter().map(|(_, k, hint)| format!("[{k}] {hint}")).collect::<Vec<_>>().join("  ")
}

/// The keys that do something now, as "[y/n/s/?/q]" for the line-by-line console's prompt.
pub fn prompt(app: &App) -> String {
    let keys: Vec<String> = hints(app).into_iter().map(|(k, _)| k).collect();
    format!("[{}]", keys.join("/"))
}

/// The keys that do something now, as ("y", "yes") pairs for the status line (those with a
/// hint: Shift-Tab, PgUp and PgDn are in help).
pub fn hints(app: &App) -> Vec<(String, &'static str)> {
    hints_where(KEYS, app, |b| reaches(app, b) && !b.hint.is_empty())
}

/// `hints` for any screen's table: every active key but Ctrl-C, which always interrupts.
pub fn hints_in<S, C: Copy + PartialEq>(table: &[Binding<S, C>], state: &S) -> Vec<(String, &'static str)> {
    hints_where(table, state, |_| true)
}

/// `hints_in` among the bindings that pass `keep`.
pub fn hints_where<S, C: Copy + PartialEq>(
    table: &[Binding<S, C>],
    state: &S,
    keep: impl Fn(&Binding<S, C>) -> bool,
) -> Vec<(String, &'static str)> {
    grouped(table, state, |b| b.key != CTRL_C && keep(b)).into_iter().map(|(_, k, hint)| (k, hint)).collect()
}

/// The keys of `table` that act in `state` on a terminal too small to show it (`WHEN_TOO_SMALL`:
/// these reach through help as well), as `hints_in` gives them.
pub fn hints_when_too_small<S, C: Copy + PartialEq>(table: &[Binding<S, C>], state: &S) -> Vec<(String, &'static str)> {
    hints_where(table, state, |b| WHEN_TOO_SMALL.contains(&b.key))
}

/// A key on a row of a help overlay: its label, what it means, and whether it acts now.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct HelpKey<C> {
    pub label: &'static str,
    pub command: C,
    pub now: bool,
}

/// One row of a help overlay: what its keys do (one key, or keys side by side in the table
/// that do the same either way: "↑/↓"), and for each whether it does that now.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct HelpRow<C> {
    pub keys: Vec<HelpKey<C>>,
    pub does: &'static str,
}

impl<C: Copy> HelpRow<C> {
    /// The first key's command: what the row is grouped by.
    pub fn command(&self) -> C {
        self.keys[0].command
    }
}

impl<C> HelpRow<C> {
    /// The keys as help writes them: "y", "↑/↓".
    pub fn label(&self) -> String {
        self.keys.iter().map(|k| k.label).collect::<Vec<_>>().join("/")
    }

    /// Whether a key of the row does something now.
    pub fn now(&self) -> bool {
        self.keys.iter().any(|k| k.now)
    }

    /// What follows the row's text when not all of its keys act now: "  (not now)", or the
    /// keys that do not ("  (↓ not now)") where another does.
    pub fn mark(&self) -> String {
        let idle: Vec<&str> = self.keys.iter().filter(|k| !k.now).map(|k| k.label).collect();
        match (self.now(), idle.is_empty()) {
            (_, true) => String::new(),
            (false, false) => "  (not now)".to_string(),
            (true, false) => format!("  ({} not now)", idle.join("/")),
        }
    }
}

/// Each key of `table` that passes `keep`, once, in the table's order: with what it does in
/// `state`, or, where it does nothing there, with its first meaning, not now. A key that does
/// the same as the key before it shares that key's row.
pub fn each_key<S, C: Copy>(
    table: &[Binding<S, C>],
    state: &S,
    keep: impl Fn(&Binding<S, C>) -> bool,
) -> Vec<HelpRow<C>> {
    let kept: Vec<&Binding<S, C>> = table.iter().filter(|b| keep(b)).collect();
    let mut rows: Vec<HelpRow<C>> = Vec::new();
    for (i, b) in kept.iter().enumerate() {
        if kept[..i].iter().any(|a| a.key == b.key) {
            continue;
        }
        let now = kept[i..].iter().find(|a| a.key == b.key && (a.active)(state));
        let shown = now.unwrap_or(b);
        let key = HelpKey { label: shown.label, command: shown.command, now: now.is_some() };
        match rows.last_mut() {
            Some(last) if last.does == shown.does => last.keys.push(key),
            _ => rows.push(HelpRow { keys: vec![key], does: shown.does }),
        }
    }
    rows
}

/// The console's help: each key once, under the group of what it does, judged against the
/// screen under the help (what acts there once help is closed; help's own keys act now).
pub fn help(app: &App) -> Vec<(Group, Vec<HelpRow<Command>>)> {
    let rows = each_key(KEYS, app, |b| Group::of(b.command).is_some());
    Group::ALL
        .into_iter()
        .map(|g| (g, rows.iter().filter(|r| Group::of(r.command()) == Some(g)).cloned().collect()))
        .collect()
}
