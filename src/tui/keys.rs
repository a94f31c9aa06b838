//! The console's keys, declared once: the table below both handles key presses and is what the
//! help overlay and the status line show, so help never drifts from the real bindings.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

use super::app::{App, Phase};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Command {
    Yes,
    No,
    Skip,
    Undo,
    Accept,
    Help,
    Close,
    Quit,
    /// Quit after all, while the robot works.
    QuitNow,
    /// Do not quit: the robot carries on.
    KeepWorking,
    ForceQuit,
}

pub struct Binding {
    pub key: char,
    /// How the key is written in help ("y", "Esc", "Ctrl-C").
    pub label: &'static str,
    pub command: Command,
    /// One word for the status line.
    pub hint: &'static str,
    pub does: &'static str,
    /// Whether the key does something now.
    pub active: fn(&App) -> bool,
}

/// Keys that act on what is on screen do nothing while an overlay hides it.
fn visible(app: &App) -> bool {
    !app.help && app.error.is_none() && !app.confirm_quit
}
/// The box that asks whether to quit while the robot works takes only its own keys.
fn confirming(app: &App) -> bool {
    app.confirm_quit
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
fn always(_: &App) -> bool {
    true
}
fn unless_confirming(app: &App) -> bool {
    !app.confirm_quit
}
fn overlay(app: &App) -> bool {
    (app.help || app.error.is_some()) && !app.confirm_quit
}

/// Every key the console knows. `\u{1b}` stands for Esc and `\u{3}` for Ctrl-C.
pub const KEYS: &[Binding] = &[
    Binding { key: 'y', label: "y", command: Command::Yes, hint: "yes", does: "answer yes", active: asking },
    Binding { key: 'n', label: "n", command: Command::No, hint: "no", does: "answer no", active: asking },
    Binding { key: 's', label: "s", command: Command::Skip, hint: "skip", does: "skip the question", active: asking },
    Binding {
        key: 'u',
        label: "u",
        command: Command::Undo,
        hint: "undo",
        does: "undo the last answer",
        active: can_undo,
    },
    Binding {
        key: 'a',
        label: "a",
        command: Command::Accept,
        hint: "accept",
        does: "accept the plan and send it to the robot",
        active: plan_shown,
    },
    Binding {
        key: '?',
        label: "?",
        command: Command::Help,
        hint: "help",
        does: "show or hide this help",
        active: unless_confirming,
    },
    Binding {
        key: '\u{1b}',
        label: "Esc",
        command: Command::Close,
        hint: "close",
        does: "close help or an error message",
        active: overlay,
    },
    Binding {
        key: 'q',
        label: "q",
        command: Command::Quit,
        hint: "quit",
        does: "quit (asks first while the robot works)",
        active: unless_confirming,
    },
    Binding {
        key: '\u{3}',
        label: "Ctrl-C",
        command: Command::ForceQuit,
        hint: "quit",
        does: "quit at once, restoring the terminal",
        active: always,
    },
    Binding {
        key: 'y',
        label: "y",
        command: Command::QuitNow,
        hint: "quit now",
        does: "quit after all (when q asks)",
        active: confirming,
    },
    Binding {
        key: 'n',
        label: "n",
        command: Command::KeepWorking,
        hint: "keep working",
        does: "do not quit (when q asks)",
        active: confirming,
    },
    Binding {
        key: '\u{1b}',
        label: "Esc",
        command: Command::KeepWorking,
        hint: "keep working",
        does: "do not quit (when q asks)",
        active: confirming,
    },
];

/// The command a key press means now, if any.
pub fn command_for(app: &App, key: KeyEvent) -> Option<Command> {
    let ch = match key.code {
        KeyCode::Char('c') if key.modifiers.contains(KeyModifiers::CONTROL) => '\u{3}',
        KeyCode::Char(c) => c.to_ascii_lowercase(),
        KeyCode::Esc => '\u{1b}',
        _ => return None,
    };
    KEYS.iter().find(|b| b.key == ch && (b.active)(app)).map(|b| b.command)
}

/// The keys that do something now and pass `keep`, with the labels of keys for the same command
/// joined ("n/Esc"), each with its command and hint.
fn grouped(app: &App, keep: impl Fn(&Binding) -> bool) -> Vec<(Command, String, &'static str)> {
    let mut entries: Vec<(Command, Vec<&str>, &'static str)> = Vec::new();
    for b in KEYS.iter().filter(|b| keep(b) && (b.active)(app)) {
        match entries.iter_mut().find(|(c, ..)| *c == b.command) {
            Some((_, labels, _)) => labels.push(b.label),
            None => entries.push((b.command, vec![b.label], b.hint)),
        }
    }
    entries.into_iter().map(|(c, labels, hint)| (c, labels.join("/"), hint)).collect()
}

/// The keys for `commands` that do something now, in that order, as "[y] yes  [n/Esc] no".
pub fn offered(app: &App, commands: &[Command]) -> String {
    let mut keys = grouped(app, |b| commands.contains(&b.command));
    keys.sort_by_key(|(c, ..)| commands.iter().position(|x| x == c));
    keys.iter().map(|(_, k, hint)| format!("[{k}] {hint}")).collect::<Vec<_>>().join("  ")
}

/// The keys that do something now, as "[y/n/s/?/q]" for the line-by-line console's prompt.
pub fn prompt(app: &App) -> String {
    let keys: Vec<String> = hints(app).into_iter().map(|(k, _)| k).collect();
    format!("[{}]", keys.join("/"))
}

/// The keys that do something now, as ("y", "yes") pairs for the status line.
pub fn hints(app: &App) -> Vec<(String, &'static str)> {
    grouped(app, |b| b.command != Command::ForceQuit).into_iter().map(|(_, k, hint)| (k, hint)).collect()
}
