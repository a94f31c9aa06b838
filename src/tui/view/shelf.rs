//! The shelf map: the fridge's places drawn to scale in characters, in columns by x (the
//! cabinet, a door beside it drawn narrow) and in each a row per floor (the highest first, see
//! `tui::places`), the objects already in it, the planned placements at their positions
//! (reversed until the robot has placed them, then underlined; the one in progress in the
//! accent), coloured and filled by category with a legend, and the robot's progress in the
//! title; and the plan as a list (✓ placed, … in progress, ✗ failed, – skipped).

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};

use super::fit::{self, Overflow};
use super::pane::{short, show, show_pane};
use crate::fridge::{Category, Home, Location};
use crate::tui::app::{App, Phase};
use crate::tui::focus::Pane;
use crate::tui::places::{self, Column};
use crate::tui::scroll::Extent;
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

pub(super) fn fill(c: Category) -> char {
    FILLS[c.index() % FILLS.len()]
}

/// One character cell of a shelf row: its text and style.
type Cell = (char, Style);

/// Paints `name` over the cells of [from, to), padded with the object's fill; a name longer
/// than the object is cut with `…`, and an object too narrow for that shows only its fill. A
/// name that would fill the object exactly up to another object's (`touching`) is cut a cell
/// short, so that two names never run together (`watermel…▒pumpk…`, not `watermelonpumpk…`).
fn paint(row: &mut [Cell], (from, to): (usize, usize), name: &str, style: Style, fill: char, touching: bool) {
    let to = to.min(row.len());
    let room = to.saturating_sub(from);
    let room = if touching && fit::width(name) == room { room - 1 } else { room };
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
    // Two lines a row where they fit, else one.
    let compact = 2 * places::depth(&home.layout) > area.height.saturating_sub(2) as usize;
    let mut lines = shelves(home, &painted, None, inner_w, compact, theme);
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

/// What every row of the map draws from.
struct Scene<'a> {
    home: &'a Home,
    painted: &'a [(Placement, Style)],
    marked: Option<Location>,
    /// One line a row: the objects stand on the named floor (where two lines a row do not fit).
    compact: bool,
    theme: &'a Theme,
}

/// The places drawn in `width` cells: the columns of `places::columns` side by side, left to
/// right, with a light line between them (a door's edge), each to scale in its width (see
/// `widths`); in each column a row per floor over its named floor, its places' objects (the
/// `painted` ones in order, a later one over an earlier, each its name over its category's fill
/// in its own style), a dashed line between places side by side, and the empty floor of place
/// `marked` dotted in the accent (where the case editor is about to put something). `compact`
/// draws each row on its floor, in one line.
pub(in crate::tui) fn shelves(
    home: &Home,
    painted: &[(Placement, Style)],
    marked: Option<Location>,
    width: usize,
    compact: bool,
    theme: &Theme,
) -> Vec<Line<'static>> {
    let scene = Scene { home, painted, marked, compact, theme };
    let columns = places::columns(&home.layout);
    let per_row = if compact { 1 } else { 2 };
    let mut lines: Vec<Vec<Cell>> = vec![Vec::new(); per_row * places::depth(&home.layout)];
    for (k, (column, w)) in columns.iter().zip(widths(&columns, width)).enumerate() {
        for (r, lines) in lines.chunks_mut(per_row).enumerate() {
            let drawn = match column.rows.get(r) {
                Some(row) => row_cells(&scene, column, row, w),
                None => vec![vec![(' ', theme.text()); w]; per_row],
            };
            for (line, cells) in lines.iter_mut().zip(drawn) {
                if k > 0 {
                    line.push(('│', theme.dim()));
                }
                line.extend(cells);
            }
        }
    }
    let spans = |cells: Vec<Cell>| cells.into_iter().take(width).map(|(c, s)| Span::styled(c.to_string(), s));
    lines.into_iter().map(|cells| Line::from(spans(cells).collect::<Vec<_>>())).collect()
}

/// Each column's width in cells, sharing out `width` less the lines between them: to scale by
/// x, except that a door beside a cabinet takes no more than a fifth, so that the cabinet keeps
/// room for names.
fn widths(columns: &[Column], width: usize) -> Vec<usize> {
    let room = width.saturating_sub(columns.len().saturating_sub(1));
    let cabinet = columns.iter().any(|c| !c.door);
    let narrow = |c: &Column| c.door && cabinet;
    let span = |c: &Column| c.right - c.left;
    let total: f64 = columns.iter().map(span).sum();
    let mut widths: Vec<usize> = columns
        .iter()
        .map(|c| if narrow(c) { ((room as f64 * span(c) / total).round() as usize).min(room / 5) } else { 0 })
        .collect();
    let rest = room.saturating_sub(widths.iter().sum());
    let wide: f64 = columns.iter().filter(|c| !narrow(c)).map(span).sum();
    // Rounded where each column ends, so that the widths add up to the rest.
    let (mut reached, mut given) = (0.0, 0);
    for (c, w) in columns.iter().zip(&mut widths).filter(|(c, _)| !narrow(c)) {
        reached += span(c);
        let end = ((rest as f64 * reached / wide).round() as usize).min(rest);
        *w = end.saturating_sub(given);
        given = end;
    }
    widths
}

/// A row of `column` drawn in `width` cells: its objects' line over its named floor, or
/// (compact) its objects on its named floor.
fn row_cells(scene: &Scene, column: &Column, row: &[Location], width: usize) -> Vec<Vec<Cell>> {
    let (home, theme) = (scene.home, scene.theme);
    let layout = &home.layout;
    let (x0, x1) = (column.left, column.right);
    let span = x1 - x0;
    // A position's cell, rounded (objects) or the cell it falls in (the places' edges).
    let col = |x: f64| ((x.clamp(x0, x1) - x0) / span * width as f64).round() as usize;
    let cell = |x: f64| (((x.clamp(x0, x1) - x0) / span * width as f64).floor() as usize).min(width);
    let ground = if scene.compact { (FLOOR, theme.dim()) } else { (' ', theme.text()) };
    let mut cells: Vec<Cell> = vec![ground; width];
    // Between a place and the one before it in the row, the cell where it starts.
    let border = |i: usize| (i > 0).then(|| cell(layout.place(row[i]).left));
    if let Some(i) = scene.marked.and_then(|l| row.iter().position(|&r| r == l)) {
        let p = layout.place(row[i]);
        let from = border(i).map_or(cell(p.left), |b| b + 1);
        cells.iter_mut().take(cell(p.right)).skip(from).for_each(|c| *c = ('·', theme.accent()));
    }
    for b in (0..row.len()).filter_map(border).filter(|&b| b < width) {
        cells[b] = ('┆', theme.dim());
    }
    let span_of = |p: &crate::world::Placement| (col(p.rect.x), col(p.rect.x + p.rect.w).max(col(p.rect.x) + 1));
    let in_row: Vec<_> = scene.painted.iter().filter(|(p, _)| row.contains(&p.location)).collect();
    for (i, (p, style)) in in_row.iter().enumerate() {
        let (from, to) = span_of(p);
        let touching = in_row.iter().enumerate().any(|(j, (q, _))| j != i && span_of(q).0 == to);
        paint(&mut cells, (from, to), home.name(p.object), *style, fill(home.category(p.object)), touching);
    }
    let names = places::row_names(layout, row);
    if scene.compact {
        // The row's name, else each place's short name on its own stretch of floor.
        if !label(&mut cells, &names, theme.dim()) {
            for &l in row {
                let p = layout.place(l);
                label(&mut cells[cell(p.left)..cell(p.right)], &[layout.short(l).to_string()], theme.dim());
            }
        }
        return vec![cells];
    }
    // The floor, with its name on it: the longest that fits.
    let room = width.saturating_sub(1);
    let name = names.iter().find(|n| fit::width(n) <= room).or(names.last()).map_or("", |n| n.as_str());
    let name = fit::cut(&format!("{FLOOR}{name}"), width);
    let rest = width.saturating_sub(fit::width(&name));
    let floor = format!("{name}{}", FLOOR.to_string().repeat(rest)).chars().map(|c| (c, theme.dim())).collect();
    vec![cells, floor]
}

/// What a floor is drawn with.
const FLOOR: char = '▔';

/// Writes the first of `names` that fits on the bare floor of a compact row: in the first
/// stretch of it with a cell of floor before the name and after it (or the row's end). Whether
/// one fitted.
fn label(cells: &mut [Cell], names: &[String], style: Style) -> bool {
    let bare = |i: usize| cells.get(i).is_none_or(|c| c.0 == FLOOR);
    for name in names {
        let n = name.chars().count();
        if let Some(at) = (0..cells.len()).find(|&i| (i..=i + n + 1).all(bare) && i + n < cells.len()) {
            cells.iter_mut().skip(at + 1).zip(name.chars()).for_each(|(cell, c)| *cell = (c, style));
            return true;
        }
    }
    false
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

/// Before the plan exists: the objects to put away, in their category's colour and fill, a line
/// each (or one wrapped list where the panel has fewer rows than objects), and when the plan
/// comes.
fn to_put_away(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) -> Extent {
    let home = app.home;
    let objects = &app.scenario().objects_to_put_away;
    // No-break spaces keep each object whole where the list wraps.
    let entry = |o| {
        let c = home.category(o);
        Span::styled(format!("{}\u{a0}{}", fill(c), home.name(o).replace(' ', "\u{a0}")), theme.category(c))
    };
    let note = match app.phase {
        Phase::Planning(_) => "no plan yet: the engine is planning where each goes…",
        _ => "no plan yet: the engine plans once it stops asking",
    };
    let note = Line::from(Span::styled(note, theme.dim()));
    let room = area.height.saturating_sub(2) as usize;
    let mut lines: Vec<Line> = if objects.len() < room {
        objects.iter().map(|&o| Line::from(entry(o))).collect()
    } else {
        let mut spans = Vec::new();
        for (i, &o) in objects.iter().enumerate() {
            if i > 0 {
                spans.push(Span::raw(", "));
            }
            spans.push(entry(o));
        }
        vec![Line::from(spans)]
    };
    lines.push(note);
    let title = format!("To put away: {}", crate::words::count(objects.len(), "object"));
    show_pane(frame, area, &title, lines, Overflow::Wrap, app.panes.view(Pane::Plan), theme)
}

/// The plan in the order the robot places it: `✓` placed, `…` next, and what did not fit; under
/// a placement against the preference, `⚠` and why (`world::against`). A place's short name
/// stands in for its full one where that does not fit. The title says which planner made it.
pub fn plan_list(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) -> Extent {
    let Some(plan) = &app.plan else {
        return to_put_away(frame, area, app, theme);
    };
    let done = done(app);
    let room = area.width.saturating_sub(2) as usize;
    let home = app.home;
    // One kind of place name for the whole list: the full ones if every line fits with them.
    let lines_with = |short_names: bool| {
        let mut lines: Vec<Line> = Vec::new();
        for (i, p) in plan.placements.iter().enumerate() {
            let mark = match &app.phase {
                _ if i < done => "✓",
                Phase::Executing if app.robot.running == Some(p.object) => "…",
                Phase::ActionFailed { object, .. } if *object == p.object => "✗",
                _ => " ",
            };
            let place = if short_names { short(home, p.location).to_string() } else { home.place_words(p.location) };
            lines.push(Line::from(vec![
                Span::styled(format!("{mark} {}. ", i + 1), theme.accent()),
                Span::styled(home.name(p.object).to_string(), theme.category(home.category(p.object))),
                Span::styled(format!(" → {place}"), theme.text()),
            ]));
            if let Some(a) = plan.against.iter().find(|a| a.placement == *p) {
                let why = format!("     ⚠ {}", a.reason(home, short_names));
                lines.push(Line::from(Span::styled(why, theme.error())));
            }
        }
        lines
    };
    let full = lines_with(false);
    let mut lines = if full.iter().all(|l| l.width() <= room) { full } else { lines_with(true) };
    for &o in &plan.unplaced {
        lines.push(Line::from(Span::styled(format!("✗ {}: did not fit", app.home.name(o)), theme.error())));
    }
    for &o in &app.robot.skipped {
        lines.push(Line::from(Span::styled(format!("– {}: skipped, on the counter", app.home.name(o)), theme.dim())));
    }
    let title = plan.made.as_ref().map_or("Plan".to_string(), |m| format!("Plan ({})", m.brief()));
    show_pane(frame, area, &title, lines, Overflow::Cut, app.panes.view(Pane::Plan), theme)
}
