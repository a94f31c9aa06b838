//! The shelf map: the fridge's places drawn to scale in characters, a row per floor (the
//! highest first, see `tui::places`), the objects already in it, the planned placements at
//! their positions (reversed until the robot has placed them, then underlined; the one in
//! progress in the accent), coloured and filled by category with a legend, and the robot's
//! progress in the title; and the plan as a list (✓ placed, … in progress, ✗ failed, – skipped).

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};

use super::fit::{self, Overflow};
use super::{short, show};
use crate::fridge::{Category, Home, Location};
use crate::tui::app::{App, Phase};
use crate::tui::places;
use crate::tui::theme::Theme;
use crate::world::Placement;

/// How far the robot has got: placements before this index are in the fridge.
fn done(app: &App) -> usize {
    match app.phase {
        Phase::Done => usize::MAX,
        _ => app.placed_count(),
    }
}

/// The map's title: with the robot's progress once it has a plan.
fn title(app: &App) -> String {
    let total = app.plan.as_ref().map_or(0, |p| p.placements.len());
    let placed = app.placed_count().min(total);
    let now = app.robot.running.map(|o| format!(", placing {}", app.home.name(o)));
    match app.phase {
        Phase::Executing | Phase::Replanning | Phase::ActionFailed { .. } | Phase::Halted | Phase::Done => {
            format!("Shelf map: {placed} of {total} placed{}", now.unwrap_or_default())
        }
        _ => "Shelf map".to_string(),
    }
}

/// The categories' fills on the map and in the legend, by category index (cycling when there are
/// more categories), so that categories can be told apart without colour (the mono theme,
/// NO_COLOR).
const FILLS: [char; 5] = ['▒', '░', '≈', '▓', '#'];

fn fill(c: Category) -> char {
    FILLS[c.index() % FILLS.len()]
}

/// One character cell of a shelf row: its text and style.
type Cell = (char, Style);

/// Paints `name` over the cells of [from, to), padded with the object's fill; a name longer
/// than the object is cut with `…`, and an object too narrow for that shows only its fill.
fn paint(row: &mut [Cell], from: usize, to: usize, name: &str, style: Style, fill: char) {
    let to = to.min(row.len());
    let room = to.saturating_sub(from);
    let label = if room >= 3 { fit::cut(name, room) } else { String::new() };
    let mut letters = label.chars();
    for cell in row.iter_mut().take(to).skip(from) {
        *cell = (letters.next().unwrap_or(fill), style);
    }
}

pub fn map(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let inner_w = area.width.saturating_sub(2) as usize;
    let home = app.home;
    let planned: &[Placement] = app.plan.as_ref().map_or(&[], |p| &p.placements);
    let done = done(app);
    let mut painted: Vec<(Placement, Style)> =
        app.world.placed.iter().map(|p| (*p, theme.category(home.category(p.object)))).collect();
    painted.extend(planned.iter().enumerate().map(|(i, p)| {
        let base = theme.category(home.category(p.object));
        let style = if i < done {
            base.add_modifier(Modifier::UNDERLINED | Modifier::BOLD)
        } else if app.robot.running == Some(p.object) {
            theme.accent().add_modifier(Modifier::REVERSED | Modifier::BOLD)
        } else {
            base.add_modifier(Modifier::REVERSED)
        };
        (*p, style)
    }));
    let mut lines = shelves(home, &painted, None, inner_w, theme);
    // What did not fit comes first: it must show even when the legend is cut off.
    if let Some(plan) = app.plan.as_ref().filter(|p| !p.unplaced.is_empty()) {
        let names: Vec<&str> = plan.unplaced.iter().map(|&o| home.name(o)).collect();
        lines.push(Line::from(Span::styled(format!("⚠ did not fit: {}", names.join(", ")), theme.error())));
    }
    let room = (area.height.saturating_sub(2) as usize).saturating_sub(lines.len());
    lines.extend(legend(
        home,
        inner_w,
        room,
        &[("planned", Modifier::REVERSED), ("placed", Modifier::UNDERLINED)],
        theme,
    ));
    show(frame, area, &title(app), lines, Overflow::Wrap, theme);
}

/// The places drawn to scale in `width` cells, a row per floor (see `places::rows`), each over
/// its named floor: the `painted` objects in order (a later one over an earlier), each its name
/// over its category's fill in its own style, a dashed line between places side by side, and
/// the empty floor of place `marked` dotted in the accent (where the case editor is about to
/// put something).
pub(in crate::tui) fn shelves(
    home: &Home,
    painted: &[(Placement, Style)],
    marked: Option<Location>,
    width: usize,
    theme: &Theme,
) -> Vec<Line<'static>> {
    let layout = &home.layout;
    let (x0, _, x1, _) = layout.extent();
    let span = x1 - x0;
    // A position's cell, rounded (objects) or the cell it falls in (the places' edges).
    let col = |x: f64| ((x.clamp(x0, x1) - x0) / span * width as f64).round() as usize;
    let cell = |x: f64| (((x.clamp(x0, x1) - x0) / span * width as f64).floor() as usize).min(width);
    let mut lines = Vec::new();
    for row in places::rows(layout) {
        let floor = layout.place(row[0]).floor;
        let mut cells: Vec<Cell> = vec![(' ', theme.text()); width];
        // Where a place touches the one before it in the row, the cell of their border.
        let border = |i: usize| {
            let p = layout.place(row[i]);
            (i > 0 && (layout.place(row[i - 1]).right - p.left).abs() < 1e-9).then(|| cell(p.left))
        };
        if let Some(i) = marked.and_then(|l| row.iter().position(|&r| r == l)) {
            let p = layout.place(row[i]);
            let from = border(i).map_or(cell(p.left), |b| b + 1);
            cells.iter_mut().take(cell(p.right)).skip(from).for_each(|c| *c = ('·', theme.accent()));
        }
        for b in (0..row.len()).filter_map(border).filter(|&b| b < width) {
            cells[b] = ('┆', theme.dim());
        }
        for (p, style) in painted.iter().filter(|(p, _)| (p.rect.y - floor).abs() < 1e-6) {
            let (from, to) = (col(p.rect.x), col(p.rect.x + p.rect.w).max(col(p.rect.x) + 1));
            paint(&mut cells, from, to, home.name(p.object), *style, fill(home.category(p.object)));
        }
        lines.push(Line::from(cells.into_iter().map(|(c, s)| Span::styled(c.to_string(), s)).collect::<Vec<_>>()));
        // The floor, with its name on it.
        let name = fit::cut(&format!("▔{}", places::row_name(layout, &row)), width);
        let rest = width.saturating_sub(fit::width(&name));
        lines.push(Line::from(Span::styled(format!("{name}{}", "▔".repeat(rest)), theme.dim())));
    }
    lines
}

/// The categories' fills and what the `styles` (a modifier each, with what it marks) mean, in
/// words where `room` lines of `width` cells allow, else shorter: the categories' short words,
/// the styles shown on the words themselves.
pub(in crate::tui) fn legend(
    home: &Home,
    width: usize,
    room: usize,
    styles: &[(&str, Modifier)],
    theme: &Theme,
) -> Vec<Line<'static>> {
    // A no-break space keeps each fill with its name when the legend wraps.
    let entry = |c: Category, name: &str| Span::styled(format!("{}\u{a0}{name}  ", fill(c)), theme.category(c));
    let said = |m: Modifier| if m == Modifier::REVERSED { "reversed" } else { "underlined" };
    let meanings: Vec<String> = styles.iter().map(|&(what, m)| format!("{}: {what}", said(m))).collect();
    let full: Vec<Span> = home
        .categories()
        .map(|c| entry(c, home.category_name(c)))
        .chain([Span::styled(meanings.join(" · "), theme.dim())])
        .collect();
    let mut short: Vec<Span> = home.categories().map(|c| entry(c, brief(home, c))).collect();
    for (i, &(what, m)) in styles.iter().enumerate() {
        if i > 0 {
            short.push(Span::raw(" "));
        }
        short.push(Span::styled(what.to_string(), theme.dim().add_modifier(m)));
    }
    let full = fit::wrap(Line::from(full), width);
    if full.len() <= room { full } else { fit::wrap(Line::from(short), width) }
}

/// A category in a word, where its name does not fit: the taxonomy's short word for it.
pub(in crate::tui) fn brief(home: &Home, c: Category) -> &str {
    &home.taxonomy().category(c).short
}

/// The plan in the order the robot places it: `✓` placed, `…` next, and what did not fit. A
/// place's short name stands in for its full one where that does not fit.
pub fn plan_list(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let Some(plan) = &app.plan else {
        let text = Line::from(Span::styled("no plan yet: the engine plans once it stops asking", theme.dim()));
        show(frame, area, "Plan", vec![text], Overflow::Wrap, theme);
        return;
    };
    let done = done(app);
    let room = area.width.saturating_sub(2) as usize;
    let mut lines: Vec<Line> = plan
        .placements
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mark = match &app.phase {
                _ if i < done => "✓",
                Phase::Executing if app.robot.running == Some(p.object) => "…",
                Phase::ActionFailed { object, .. } if *object == p.object => "✗",
                _ => " ",
            };
            let row = |place: &str| {
                Line::from(vec![
                    Span::styled(format!("{mark} {}. ", i + 1), theme.accent()),
                    Span::styled(app.home.name(p.object).to_string(), theme.category(app.home.category(p.object))),
                    Span::styled(format!(" → {place}"), theme.text()),
                ])
            };
            fit::first_fitting(&[row(app.home.place_name(p.location)), row(short(app.home, p.location))], room)
        })
        .collect();
    for &o in &plan.unplaced {
        lines.push(Line::from(Span::styled(format!("✗ {}: did not fit", app.home.name(o)), theme.error())));
    }
    for &o in &app.robot.skipped {
        lines.push(Line::from(Span::styled(format!("– {}: skipped, on the counter", app.home.name(o)), theme.dim())));
    }
    show(frame, area, "Plan", lines, Overflow::Cut, theme);
}
