//! Drawing the console: a pure function of the state (`draw`), one function per panel. The
//! layout fits 80×24 and shows everything at 120×40; smaller terminals get one status line (the
//! robot's state and the keys that still act) and a message instead.

pub mod fit;
mod known;
mod pane;
mod panels;
pub(in crate::tui) mod shelf;

use ratatui::Frame;
use ratatui::layout::{Constraint, Direction, Layout, Rect};
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph};

use super::app::{App, Leaving, Phase};
use super::command::{Choice, Command};
use super::focus::{Extents, Pane};
use super::keys::{self, HelpRow};
use super::places;
use super::robot::Link;
use super::screen::{self, MIN_HEIGHT, MIN_WIDTH};
use super::theme::Theme;
use fit::Overflow;
use pane::SPINNER;
pub(in crate::tui) use pane::{short, show};

/// The log's share of the rows left over by the question, the map and the status line: two
/// fifths, at least its borders and a line, never leaving the top panels fewer than 5 rows.
fn log_height(free: u16) -> u16 {
    (free * 2 / 5).min(free.saturating_sub(5)).max(3)
}

/// Draws the console; returns what the panes that scroll held (none, on a terminal too small),
/// which their keys are judged against.
pub fn draw(frame: &mut Frame, app: &App, theme: &Theme) -> Extents {
    let mut drawn = Extents::default();
    let area = frame.area();
    if screen::too_small(area.width, area.height) {
        too_small(frame, area, cramped_status(app, theme), " (or run with --plain)", theme);
        return drawn;
    }
    let tall = area.height >= 36;
    // The question panel is as tall as the question and its keys need: they always show.
    let (question_title, question) = panels::question(app, theme, area.width.saturating_sub(2) as usize);
    // The shelf map: two lines for each row of places (its objects, its floor), its borders and
    // the legend's two lines (four when tall); never more than half the screen.
    let rows_of_places = places::depth(&app.home.layout) as u16;
    let map_height = (2 * rows_of_places + if tall { 6 } else { 4 }).min(area.height / 2);
    let question_height = (question.len() as u16 + 2).max(4);
    let free = area.height.saturating_sub(question_height + map_height + 1);
    let rows = Layout::default()
        .direction(Direction::Vertical)
        .constraints([
            Constraint::Min(5),
            Constraint::Length(question_height),
            Constraint::Length(map_height),
            Constraint::Length(log_height(free)),
            Constraint::Length(1),
        ])
        .split(area);
    let top = Layout::default()
        .direction(Direction::Horizontal)
        .constraints([Constraint::Percentage(42), Constraint::Percentage(58)])
        .split(rows[0]);
    let bottom = Layout::default()
        .direction(Direction::Horizontal)
        .constraints([Constraint::Percentage(62), Constraint::Percentage(38)])
        .split(rows[2]);
    panels::demonstrations(frame, top[0], app, theme);
    drawn.set(Pane::Candidates, panels::candidates(frame, top[1], app, theme));
    show(frame, rows[1], &question_title, question, Overflow::Wrap, theme);
    shelf::map(frame, bottom[0], app, theme);
    drawn.set(Pane::Plan, Some(shelf::plan_list(frame, bottom[1], app, theme)));
    drawn.set(Pane::Log, Some(panels::log(frame, rows[3], app, theme)));
    status(frame, rows[4], app, theme);
    if app.leaving.is_some() {
        leaving(frame, area, app, theme);
    } else if app.help {
        let sections: Vec<_> = keys::help(app).into_iter().map(|(g, rows)| (Some(g.name()), rows)).collect();
        help(frame, area, &format!("Keys now: {} (? or Esc to close)", stage(app).0), &sections, theme);
    } else if let Some(found) = &app.found {
        journal_found(frame, area, app, found, theme);
    } else if let Some(e) = &app.error {
        error(frame, area, e, theme);
    }
    drawn
}

/// What the engine is doing, in a word, with a spinner while it works.
fn stage(app: &App) -> (String, bool) {
    match &app.phase {
        Phase::Preparing => ("preparing".into(), true),
        Phase::Asking(_) => ("asking".into(), false),
        Phase::Thinking(_) => ("updating beliefs".into(), true),
        Phase::Planning(_) => ("planning".into(), true),
        Phase::PlanShown(_) => ("plan ready".into(), false),
        Phase::Executing => match &app.robot.connecting {
            Some((n, _)) => (format!("connecting (try {n})"), true),
            None => (format!("robot working ({} done)", app.placed_count()), true),
        },
        Phase::Replanning => ("replanning".into(), true),
        Phase::ActionFailed { .. } => ("action failed".into(), false),
        Phase::Halted if app.robot.estopped => ("E-STOPPED".into(), false),
        Phase::Halted => ("robot stopped".into(), false),
        Phase::Done => ("done".into(), false),
        Phase::Failed => ("stopped by an error".into(), false),
        Phase::Cancelled => ("cancelled".into(), false),
    }
}

fn status(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let (word, busy) = stage(app);
    let spin = if busy { SPINNER[(app.ticks % 4) as usize] } else { " " };
    let mut spans = vec![
        Span::styled(format!(" {spin} {word} "), theme.accent().add_modifier(Modifier::REVERSED)),
        Span::styled(format!(" {} asked · engine {} ", app.asked(), duration(app.engine_time)), theme.text()),
    ];
    if let Some(usage) = &app.model_usage {
        let total = usage.total();
        spans.push(Span::styled(
            format!("· model {}, {} tokens ", crate::words::count(total.calls as usize, "call"), total.tokens()),
            theme.text(),
        ));
    }
    if app.unsaved {
        spans.push(Span::styled(" ⚠ answers not saved ", theme.error()));
    }
    if let Some((text, ok)) = badge(&app.robot.link) {
        spans.push(Span::styled(format!(" {text} "), if ok { theme.dim() } else { theme.error() }));
    }
    for (key, hint) in keys::hints(app) {
        spans.push(Span::styled(format!(" {key}"), theme.accent()));
        spans.push(Span::styled(format!(" {hint}"), theme.dim()));
    }
    let lines = fit::fit(vec![Line::from(spans)], area.width as usize, area.height as usize, Overflow::Cut);
    frame.render_widget(Paragraph::new(lines), area);
}

/// The robot link's badge for the status line, and whether all is well.
fn badge(link: &Link) -> Option<(String, bool)> {
    match link {
        Link::Unknown => None,
        Link::Simulator => Some(("robot: simulator".into(), true)),
        Link::Up { estopped: true, .. } => Some(("robot ⚠ e-stop latched".into(), false)),
        Link::Up { robot, robot_ok: true, .. } => Some((format!("robot ✓ {robot}"), true)),
        Link::Up { robot, .. } => Some((format!("robot ⚠ {robot} not answering"), false)),
        Link::Down(cause) => Some((format!("robot ✗ {cause}"), false)),
    }
}

/// A duration as the operator reads it: milliseconds below a second, else tenths of seconds.
fn duration(d: std::time::Duration) -> String {
    if d.as_millis() < 1000 { format!("{} ms", d.as_millis()) } else { format!("{:.1} s", d.as_secs_f64()) }
}

pub(in crate::tui) fn centred(area: Rect, width: u16, height: u16) -> Rect {
    let w = width.min(area.width);
    let h = height.min(area.height);
    Rect { x: area.x + (area.width - w) / 2, y: area.y + (area.height - h) / 2, width: w, height: h }
}

/// A help overlay: `sections` of keys, each under its heading (if any); a key that does not
/// act now is dim and says so. As wide as its longest line, so that the mark always shows.
pub(in crate::tui) fn help<C>(
    frame: &mut Frame,
    area: Rect,
    title: &str,
    sections: &[(Option<&str>, Vec<HelpRow<C>>)],
    theme: &Theme,
) {
    let room = sections.iter().flat_map(|(_, rows)| rows).map(|r| fit::width(&r.label())).max().unwrap_or(0).max(7);
    let mut lines: Vec<Line> = Vec::new();
    for (heading, rows) in sections.iter().filter(|(_, rows)| !rows.is_empty()) {
        if let Some(heading) = heading {
            lines.push(Line::from(Span::styled(format!(" {heading}"), theme.title())));
        }
        for r in rows {
            let (key, text) = if r.now() { (theme.accent(), theme.text()) } else { (theme.dim(), theme.dim()) };
            lines.push(Line::from(vec![
                Span::styled(format!(" {:>room$}  ", r.label()), key),
                Span::styled(format!("{}{} ", r.does, r.mark()), text),
            ]));
        }
    }
    let width = lines.iter().map(Line::width).max().unwrap_or(0).max(fit::width(title) + 4) as u16 + 2;
    let rect = centred(area, width, lines.len() as u16 + 2);
    frame.render_widget(Clear, rect);
    show(frame, rect, title, lines, Overflow::Cut, theme);
}

/// A box over the middle of the screen, as tall as its text needs (while the screen has room).
pub(in crate::tui) fn message_box(frame: &mut Frame, area: Rect, title: &str, text: &[Line], theme: &Theme) {
    let room = 70.min(area.width).saturating_sub(2) as usize;
    let lines: Vec<Line> = text.iter().flat_map(|l| fit::wrap(l.clone(), room)).collect();
    let rect = centred(area, 70, lines.len() as u16 + 2);
    frame.render_widget(Clear, rect);
    show(frame, rect, title, lines, Overflow::Wrap, theme);
}

fn error(frame: &mut Frame, area: Rect, message: &str, theme: &Theme) {
    let mut text: Vec<Line> =
        message.lines().map(|e| Line::from(Span::styled(format!("✗ {e}"), theme.error()))).collect();
    text.push(Line::from(""));
    text.push(Line::from(Span::styled("Esc closes this; your answers so far are kept.", theme.dim())));
    message_box(frame, area, "Error", &text, theme);
}

/// Asks before the session writes over the unfinished journal an earlier one left.
fn journal_found(frame: &mut Frame, area: Rect, app: &App, found: &super::journal::Unfinished, theme: &Theme) {
    let path = found.path.display();
    let text = [
        Line::from(Span::styled(
            format!("{path} holds a session that did not finish: {}.", found.summary),
            theme.text(),
        )),
        Line::from(Span::styled(
            "This session would write over it with its first answer. To bring it back instead, quit and run \
             `apricot tui --resume`; to keep both, run this one with `--journal` and another file.",
            theme.dim(),
        )),
        Line::from(""),
        Line::from(Span::styled(keys::offered(app, &[Command::StartAfresh, Command::Quit]), theme.accent())),
    ];
    message_box(frame, area, "Unfinished session found", &text, theme);
}

/// Asks what becomes of the robot when the console quits while it works, then says what the
/// console waits for; the robot's progress goes on under it.
fn leaving(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let total = app.plan.as_ref().map_or(0, |p| p.placements.len());
    let done = app.placed_count();
    let now = app.robot.running.map_or(String::new(), |o| format!("; now putting away {}", app.home.name(o)));
    let (title, said, keys): (&str, String, &[Command]) = match app.leaving {
        Some(Leaving::Asking) if app.robot_busy() => (
            "Quit while the robot works?",
            format!("The robot has placed {done} of {total}{now}. What becomes of it when the console quits?"),
            &[
                Command::Leave(Choice::Cancel),
                Command::Leave(Choice::Estop),
                Command::Leave(Choice::Running),
                Command::KeepWorking,
            ],
        ),
        Some(Leaving::Asking) => (
            "Quit?",
            format!("The robot's plan has ended with {done} of {total} placed."),
            &[Command::QuitNow, Command::KeepWorking],
        ),
        Some(Leaving::AfterCancel) => (
            "Quitting",
            format!(
                "The plan is cancelled after the action under way ({done} of {total} placed{now}); the console quits when it has ended."
            ),
            &[Command::Leave(Choice::Estop)],
        ),
        _ => (
            "Quitting",
            format!(
                "The emergency stop was sent ({done} of {total} placed); the console quits when the robot has stopped."
            ),
            &[],
        ),
    };
    let mut text = vec![Line::from(Span::styled(said, theme.text()))];
    if app.asking_to_quit() && app.robot_busy() && !app.robot.remote {
        text.push(Line::from(Span::styled("The simulated robot stops with the console.", theme.dim())));
    }
    for e in app.error.iter().flat_map(|e| e.lines()) {
        text.push(Line::from(Span::styled(format!("error: {e}"), theme.error())));
    }
    text.push(Line::from(""));
    text.push(Line::from(Span::styled(keys::offered(app, keys), theme.accent())));
    if !app.asking_to_quit() {
        text.push(Line::from(Span::styled("Ctrl-C quits without waiting.", theme.dim())));
    }
    message_box(frame, area, title, &text, theme);
}

/// What a terminal too small for a screen shows: the status, its `pieces` on one line (on more
/// where the width is too small for them, never split), then how large the window must be; `or`
/// is what else the operator can do (", or …").
pub(in crate::tui) fn too_small(frame: &mut Frame, area: Rect, pieces: Vec<Span<'static>>, or: &str, theme: &Theme) {
    let text = format!(
        "The terminal is {}×{}; this screen needs at least {MIN_WIDTH}×{MIN_HEIGHT}. Make the window larger{or}; until then no other key acts.",
        area.width, area.height
    );
    let (width, height) = (area.width as usize, area.height as usize);
    let mut lines = fit::pack(pieces, "  ", width);
    lines.push(Line::from(""));
    lines.push(Line::from(Span::styled(text, theme.dim())));
    frame.render_widget(Paragraph::new(fit::fit(lines, width, height, Overflow::Wrap)), area);
}

/// The console's status when the terminal is too small: the robot's state, the keys that still
/// act ("e = E-STOP"), and the box that waits (if any).
fn cramped_status(app: &App, theme: &Theme) -> Vec<Span<'static>> {
    let robot = match &app.phase {
        Phase::Halted if app.robot.estopped => "robot E-STOPPED".into(),
        Phase::Executing | Phase::Halted => stage(app).0,
        Phase::Replanning => "robot waits: replanning".into(),
        Phase::ActionFailed { .. } => "robot: an action failed".into(),
        Phase::Done => format!("robot done ({} placed)", app.placed_count()),
        _ => format!("{}; robot idle", stage(app).0),
    };
    let waits = match app.leaving {
        Some(Leaving::Asking) => Some("quit? make the window larger to choose"),
        Some(Leaving::AfterCancel) => Some("quitting after the action under way"),
        Some(Leaving::AfterEstop) => Some("quitting once the robot has stopped"),
        None if app.found.is_some() => Some("an unfinished session was found: make the window larger to choose"),
        None => app.error.as_ref().map(|_| "an error waits: make the window larger"),
    };
    let mut spans = vec![Span::styled(format!(" {robot} "), theme.accent().add_modifier(Modifier::REVERSED))];
    spans.extend(cramped_keys(keys::hints_when_too_small(keys::KEYS, app), theme));
    spans.extend(waits.map(|w| Span::styled(w, theme.error())));
    spans
}

/// The keys that act on a terminal too small for the screen, as "e = E-STOP".
pub(in crate::tui) fn cramped_keys(hints: Vec<(String, &'static str)>, theme: &Theme) -> Vec<Span<'static>> {
    hints.into_iter().map(|(key, hint)| Span::styled(format!("{key} = {hint}"), theme.accent())).collect()
}

#[cfg(test)]
pub(in crate::tui) mod tests;
