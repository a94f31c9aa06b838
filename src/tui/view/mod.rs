//! Drawing the console: a pure function of the state (`draw`), one function per panel. The
//! layout fits 80×24 and shows everything at 120×40; smaller terminals get a message instead.

mod panels;
mod shelf;

use ratatui::Frame;
use ratatui::layout::{Constraint, Direction, Layout, Rect};
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Clear, Paragraph, Wrap};

use super::app::{App, Phase};
use super::keys::{self, KEYS};
use super::theme::Theme;

/// The smallest terminal the console draws in.
pub const MIN_WIDTH: u16 = 80;
pub const MIN_HEIGHT: u16 = 24;

const SPINNER: [&str; 4] = ["|", "/", "-", "\\"];

pub fn draw(frame: &mut Frame, app: &App, theme: &Theme) {
    let area = frame.area();
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        too_small(frame, area, theme);
        return;
    }
    let tall = area.height >= 36;
    let rows = Layout::default()
        .direction(Direction::Vertical)
        .constraints([
            Constraint::Min(5),
            Constraint::Length(4),
            Constraint::Length(if tall { 12 } else { 10 }),
            Constraint::Length(if tall { 7 } else { 3 }),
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
    panels::candidates(frame, top[1], app, theme);
    panels::question(frame, rows[1], app, theme);
    shelf::map(frame, bottom[0], app, theme);
    shelf::plan_list(frame, bottom[1], app, theme);
    panels::log(frame, rows[3], app, theme);
    status(frame, rows[4], app, theme);
    if app.help {
        help(frame, area, app, theme);
    } else if let Some(e) = &app.error {
        error(frame, area, e, theme);
    }
}

/// A bordered block with a title, in the theme's colours.
fn panel<'a>(title: &'a str, theme: &Theme) -> Block<'a> {
    Block::default()
        .borders(Borders::ALL)
        .border_style(theme.border())
        .title(Span::styled(format!(" {title} "), theme.title()))
}

/// What the engine is doing, in a word, with a spinner while it works.
fn stage(app: &App) -> (String, bool) {
    match &app.phase {
        Phase::Preparing => ("preparing".into(), true),
        Phase::Asking(_) => ("asking".into(), false),
        Phase::Thinking(_) => ("updating beliefs".into(), true),
        Phase::Planning(_) => ("planning".into(), true),
        Phase::PlanShown(_) => ("plan ready".into(), false),
        Phase::Executing { done } => (format!("robot working ({done} done)"), true),
        Phase::Done => ("done".into(), false),
        Phase::Failed => ("stopped by an error".into(), false),
    }
}

fn status(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let (word, busy) = stage(app);
    let spin = if busy { SPINNER[(app.ticks % 4) as usize] } else { " " };
    let mut spans = vec![
        Span::styled(format!(" {spin} {word} "), theme.accent().add_modifier(Modifier::REVERSED)),
        Span::styled(format!(" {} asked · {:.1} s ", app.asked(), app.elapsed().as_secs_f64()), theme.text()),
    ];
    for (key, hint) in keys::hints(app) {
        spans.push(Span::styled(format!(" {key}"), theme.accent()));
        spans.push(Span::styled(format!(" {hint}"), theme.dim()));
    }
    frame.render_widget(Paragraph::new(Line::from(spans)), area);
}

fn centred(area: Rect, width: u16, height: u16) -> Rect {
    let w = width.min(area.width);
    let h = height.min(area.height);
    Rect { x: area.x + (area.width - w) / 2, y: area.y + (area.height - h) / 2, width: w, height: h }
}

fn help(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let lines: Vec<Line> = KEYS
        .iter()
        .map(|b| {
            let now = if (b.active)(app) { "" } else { "  (not now)" };
            Line::from(vec![
                Span::styled(format!(" {:>7}  ", b.label), theme.accent()),
                Span::styled(format!("{}{now}", b.does), theme.text()),
            ])
        })
        .collect();
    let rect = centred(area, 64, lines.len() as u16 + 2);
    frame.render_widget(Clear, rect);
    frame.render_widget(Paragraph::new(lines).block(panel("Keys (? or Esc to close)", theme)), rect);
}

fn error(frame: &mut Frame, area: Rect, message: &str, theme: &Theme) {
    let rect = centred(area, 70, 7);
    frame.render_widget(Clear, rect);
    let text = vec![
        Line::from(Span::styled(format!("✗ {message}"), theme.error())),
        Line::from(""),
        Line::from(Span::styled("Esc closes this; your answers so far are kept.", theme.dim())),
    ];
    frame.render_widget(Paragraph::new(text).wrap(Wrap { trim: true }).block(panel("Error", theme)), rect);
}

fn too_small(frame: &mut Frame, area: Rect, theme: &Theme) {
    let text = format!(
        "The terminal is {}×{}; the console needs at least {MIN_WIDTH}×{MIN_HEIGHT}. Make the window larger (or run with --plain).",
        area.width, area.height
    );
    frame.render_widget(Paragraph::new(text).style(theme.error()).wrap(Wrap { trim: true }), area);
}

#[cfg(test)]
mod tests;
