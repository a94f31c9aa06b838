//! Drawing the case editor: a pure function of its state, one function per panel: the three
//! fridges as tabs, the catalog with its filter, the shelf map (drawn as the console draws it,
//! with the place being chosen and where the object would stand), the fridge's list of
//! objects, what the editor said last and the keys; then the box open over them, if any.

use ratatui::Frame;
use ratatui::layout::{Constraint, Direction, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

use super::command::Command;
use super::doc::{Part, Row};
use super::keys::KEYS;
use super::state::{Editor, Focus, Modal, Said};
use crate::fridge::ObjectId;
use crate::tui::keys::{each_key, hints_in, hints_when_too_small, offered_in};
use crate::tui::places;
use crate::tui::screen;
use crate::tui::theme::Theme;
use crate::tui::view::fit::{self, Overflow};
use crate::tui::view::shelf::{brief, legend, shelves};
use crate::tui::view::{cramped_keys, help, message_box, short, show, too_small};
use crate::world::Placement;

pub fn draw(frame: &mut Frame, e: &Editor, theme: &Theme) {
    let area = frame.area();
    if screen::too_small(area.width, area.height) {
        too_small(frame, area, cramped_status(e, theme), "", theme);
        return;
    }
    let rows = Layout::default()
        .direction(Direction::Vertical)
        .constraints([Constraint::Length(1), Constraint::Min(8), Constraint::Length(1), Constraint::Length(1)])
        .split(area);
    let main = Layout::default()
        .direction(Direction::Horizontal)
        .constraints([Constraint::Percentage(34), Constraint::Percentage(66)])
        .split(rows[1]);
    // Two lines for each row of places, a line for the legend or the preview (two at 80
    // columns) and one to spare, the borders.
    let map_height = 2 * places::depth(&e.home.layout) as u16 + 5;
    let right = Layout::default()
        .direction(Direction::Vertical)
        .constraints([Constraint::Length(map_height), Constraint::Min(4)])
        .split(main[1]);
    tabs(frame, rows[0], e, theme);
    home(frame, main[0], e, theme);
    map(frame, right[0], e, theme);
    list(frame, right[1], e, theme);
    said(frame, rows[2], e, theme);
    status(frame, rows[3], e, theme);
    match &e.modal {
        None => {}
        Some(Modal::Help) => {
            // The keys of what the help covers, as if it were closed: those that act there.
            let mut under = e.clone();
            under.modal = None;
            let rows = each_key(KEYS, &under, |_| true).into_iter().filter(|r| r.now()).collect();
            help(frame, area, "Keys (? or Esc to close)", &[(None, rows)], theme);
        }
        Some(Modal::Quit) => {
            let kept = super::autosave::path(std::path::Path::new(&e.file));
            let text = format!(
                "Case {} has changes that are not saved to {}; quitting without saving loses them (and its \
                 autosave, {}). Ctrl-C again quits keeping them there, for the editor to offer next time.",
                e.doc.id,
                e.file,
                kept.display()
            );
            boxed(frame, area, "Quit without saving?", text, &[Command::QuitAnyway, Command::KeepEditing], e, theme);
        }
        Some(Modal::Restore) => {
            let (title, text) = match &e.found {
                Some(super::autosave::Found { path, kept: Ok(kept) }) => {
                    let parts: Vec<String> = Part::ALL.iter().map(|&p| kept.doc.summary(p)).collect();
                    let text = format!(
                        "An unsaved case for {} was kept in {}: case {} · {}. Restore it, or start empty?",
                        e.file,
                        path.display(),
                        kept.doc.id,
                        parts.join(" · ")
                    );
                    ("Restore the unsaved case?", text)
                }
                Some(super::autosave::Found { kept: Err(why), .. }) => (
                    "An autosave that does not read",
                    format!(
                        "An unsaved case for {} was kept, but it does not read: {why}. Discard it and start empty, or \
                         quit and keep it?",
                        e.file
                    ),
                ),
                None => ("Restore", String::new()),
            };
            boxed(frame, area, title, text, &[Command::Restore, Command::Discard, Command::Quit], e, theme);
        }
        Some(Modal::Saved) => {
            let text =
                format!("Case {} is saved to {} and reads back the same with the project's loader.", e.doc.id, e.file);
            boxed(frame, area, "Saved", text, &[Command::Learn, Command::KeepEditing, Command::Quit], e, theme);
        }
        Some(Modal::Id { text, problem }) => {
            let mut lines = vec![Line::from(vec![
                Span::styled("case id: ", theme.dim()),
                Span::styled(format!("{text}▏"), theme.accent()),
            ])];
            if let Some(p) = problem {
                lines.push(Line::from(Span::styled(format!("✗ {p}"), theme.error())));
            }
            lines.push(Line::from(""));
            lines.push(Line::from(Span::styled(
                offered_in(KEYS, e, &[Command::SetId, Command::Erase, Command::Back]),
                theme.accent(),
            )));
            message_box(frame, area, "Case id", &lines, theme);
        }
    }
}

/// The editor's one line when the terminal is too small: the case, that no robot is at work,
/// the box that waits (if any), and the keys that still act.
fn cramped_status(e: &Editor, theme: &Theme) -> Vec<Span<'static>> {
    let unsaved = if e.unsaved() { " · unsaved" } else { "" };
    let mut spans = vec![
        Span::styled(format!(" ✎ case {}{unsaved} ", e.doc.id), theme.accent().add_modifier(Modifier::REVERSED)),
        Span::styled("no robot at work", theme.dim()),
    ];
    spans.extend(cramped_keys(hints_when_too_small(KEYS, e), theme));
    if e.modal.is_some() {
        spans.push(Span::styled("a box waits: make the window larger", theme.error()));
    }
    spans
}

/// A box with `text` and the keys for `commands`.
fn boxed(frame: &mut Frame, area: Rect, title: &str, text: String, commands: &[Command], e: &Editor, theme: &Theme) {
    let lines = [
        Line::from(Span::styled(text, theme.text())),
        Line::from(""),
        Line::from(Span::styled(offered_in(KEYS, e, commands), theme.accent())),
    ];
    message_box(frame, area, title, &lines, theme);
}

/// The three fridges, the one being edited standing out, then the case and its file.
fn tabs(frame: &mut Frame, area: Rect, e: &Editor, theme: &Theme) {
    let mut spans = Vec::new();
    for part in Part::ALL {
        let style = if part == e.part { theme.accent().add_modifier(Modifier::REVERSED) } else { theme.text() };
        spans.push(Span::styled(format!(" {} ", part.name()), style));
        spans.push(Span::styled("│", theme.dim()));
    }
    let unsaved = if e.unsaved() { " · unsaved" } else { "" };
    spans.push(Span::styled(format!(" ✎ case {}{unsaved}", e.doc.id), theme.accent()));
    if e.autosave_failed {
        spans.push(Span::styled(" ⚠ not autosaved", theme.error()));
    }
    spans.push(Span::styled(format!(" → {}", e.file), theme.dim()));
    let lines = fit::fit(vec![Line::from(spans)], area.width as usize, 1, Overflow::Cut);
    frame.render_widget(Paragraph::new(lines), area);
}

/// The first of `len` lines to show in `room` so that line `at` shows.
fn scrolled(at: usize, room: usize) -> usize {
    at.saturating_sub(room.saturating_sub(1))
}

fn home(frame: &mut Frame, area: Rect, e: &Editor, theme: &Theme) {
    let focused = e.focus == Focus::Home;
    let title = if focused { "Catalog: type to filter" } else { "Catalog (a adds)" };
    let cursor = if focused { "▏" } else { "" };
    let mut lines = vec![Line::from(vec![
        Span::styled("filter: ", theme.dim()),
        Span::styled(format!("{}{cursor}", e.filter), theme.accent()),
    ])];
    let matches = e.matches();
    if matches.is_empty() {
        lines.push(Line::from(Span::styled(format!("nothing matches '{}'", e.filter), theme.error())));
    }
    let room = (area.height as usize).saturating_sub(3);
    for (i, &o) in matches.iter().enumerate().skip(scrolled(e.chosen, room)).take(room) {
        let info = e.home.get(o);
        let chosen = focused && i == e.chosen;
        let style = theme.category(info.category);
        let kind = info.subcategory.map_or(brief(e.home, info.category), |s| e.home.attribute_name(s));
        lines.push(Line::from(vec![
            Span::styled(if chosen { "▶ " } else { "  " }, theme.accent()),
            Span::styled(info.name.clone(), if chosen { style.add_modifier(Modifier::REVERSED) } else { style }),
            Span::styled(format!(" · {kind}"), theme.dim()),
        ]));
    }
    show(frame, area, title, lines, Overflow::Cut, theme);
}

fn map(frame: &mut Frame, area: Rect, e: &Editor, theme: &Theme) {
    let width = area.width.saturating_sub(2) as usize;
    let sheet = e.sheet();
    let mut painted: Vec<(Placement, Style)> = sheet
        .world
        .placed
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let style = theme.category(e.home.category(p.object));
            (*p, if sheet.marked.contains(&i) { style.add_modifier(Modifier::REVERSED) } else { style })
        })
        .collect();
    let preview = e.preview();
    let marked = preview.as_ref().map(|_| e.target);
    if let Some((object, Ok(rect))) = &preview {
        let ghost = theme.accent().add_modifier(Modifier::UNDERLINED | Modifier::BOLD);
        painted.push((Placement { object: *object, location: e.target, rect: *rect }, ghost));
    }
    let mut lines = shelves(e.home, &painted, marked, width, false, theme);
    let title = match &preview {
        Some((object, _)) => format!("Where does {} go? ({})", e.home.name(*object), e.part.name()),
        None if e.part.is_demonstration() => format!("{}: the fridge after", e.part.name()),
        None => format!("{}: the fridge now", e.part.name()),
    };
    match &preview {
        Some((_, Ok(rect))) => {
            let place = e.home.place_words(e.target);
            lines.push(Line::from(Span::styled(format!("→ the {place} at x = {}", rect.x), theme.accent())))
        }
        Some((_, Err(why))) => lines.push(Line::from(Span::styled(format!("✗ {why}"), theme.error()))),
        None => {
            let room = (area.height.saturating_sub(2) as usize).saturating_sub(lines.len());
            let styles: &[(&str, Modifier)] =
                if e.part.is_demonstration() { &[("put away", Modifier::REVERSED)] } else { &[] };
            lines.extend(legend(e.home, width, room, styles, theme));
        }
    }
    show(frame, area, &title, lines, Overflow::Wrap, theme);
}

/// One row of the list: the object, and where it stands (the place's short name if `brief`).
fn row_line(e: &Editor, r: Row, chosen: bool, brief: bool, theme: &Theme) -> Line<'static> {
    let sheet = e.sheet();
    let object: ObjectId = sheet.object(r);
    let (number, at) = match r {
        Row::There(i) => (String::new(), Some(&sheet.world.placed[i])),
        Row::Away(k) => (format!("{}. ", k + 1), sheet.away(k).1),
    };
    let style = theme.category(e.home.category(object));
    let place = match at {
        Some(p) if brief => format!("→ {} at x = {}", short(e.home, p.location), p.rect.x),
        Some(p) => format!("→ {} at x = {}", e.home.place_words(p.location), p.rect.x),
        None => "(not placed)".into(),
    };
    Line::from(vec![
        Span::styled(if chosen { "▶ " } else { "  " }, theme.accent()),
        Span::styled(number, theme.accent()),
        Span::styled(
            e.home.name(object).to_string(),
            if chosen { style.add_modifier(Modifier::REVERSED) } else { style },
        ),
        Span::styled(format!(" {place}"), theme.dim()),
    ])
}

fn list(frame: &mut Frame, area: Rect, e: &Editor, theme: &Theme) {
    let part = e.part;
    let title = e.doc.summary(part);
    let (there, away) = if part.is_demonstration() {
        ("Already there", "Put away, in this order")
    } else {
        ("In the fridge", "To put away, in this order (not placed)")
    };
    let rows = e.rows();
    if rows.is_empty() {
        let hint = "Nothing here yet: a adds an object from the catalog.";
        return show(frame, area, &title, vec![Line::from(Span::styled(hint, theme.dim()))], Overflow::Wrap, theme);
    }
    // Short names for the places on every row if one row needs them.
    let room = area.width.saturating_sub(2) as usize;
    let brief = rows.iter().any(|&r| row_line(e, r, true, false, theme).width() > room);
    let mut lines = Vec::new();
    let mut at = 0;
    for (n, &r) in rows.iter().enumerate() {
        let first_of_kind = match r {
            Row::There(_) => n == 0,
            Row::Away(k) => k == 0,
        };
        if first_of_kind {
            let heading = if matches!(r, Row::There(_)) { there } else { away };
            lines.push(Line::from(Span::styled(heading, theme.title())));
        }
        let chosen = e.focus == Focus::List && n == e.selected;
        if chosen {
            at = lines.len();
        }
        lines.push(row_line(e, r, chosen, brief, theme));
    }
    let lines = lines.into_iter().skip(scrolled(at, area.height.saturating_sub(2) as usize)).collect();
    show(frame, area, &title, lines, Overflow::Cut, theme);
}

fn said(frame: &mut Frame, area: Rect, e: &Editor, theme: &Theme) {
    let line = match &e.said {
        Some(Said::Done(text)) => Line::from(Span::styled(format!(" ✓ {text}"), theme.text())),
        Some(Said::Refused(text) | Said::Failed(text)) => Line::from(Span::styled(format!(" ✗ {text}"), theme.error())),
        None if e.part.is_demonstration() => Line::from(Span::styled(
            format!(" {}: the fridge after the person put things away; p marks what they put away", e.part.name()),
            theme.dim(),
        )),
        None => Line::from(Span::styled(
            " The fridge to solve: what is in it now; on its map, p adds an object to put away",
            theme.dim(),
        )),
    };
    let lines = fit::fit(vec![line], area.width as usize, 1, Overflow::Cut);
    frame.render_widget(Paragraph::new(lines), area);
}

fn status(frame: &mut Frame, area: Rect, e: &Editor, theme: &Theme) {
    let mut spans = Vec::new();
    for (key, hint) in hints_in(KEYS, e).into_iter().filter(|(_, hint)| !hint.is_empty()) {
        spans.push(Span::styled(format!(" {key}"), theme.accent()));
        spans.push(Span::styled(format!(" {hint}"), theme.dim()));
    }
    let lines = fit::fit(vec![Line::from(spans)], area.width as usize, 1, Overflow::Cut);
    frame.render_widget(Paragraph::new(lines), area);
}
