//! The shelf map: the fridge's three shelves drawn to scale in characters, the objects already
//! in it, the planned placements at their positions (reversed until the robot has placed them,
//! then underlined), coloured and filled by category with a legend; and the plan as a list.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};

use super::panel;
use crate::fridge::{Category, Shelf};
use crate::tui::app::{App, Phase};
use crate::tui::theme::Theme;
use crate::world::Placement;

/// How far the robot has got: placements before this index are in the fridge.
fn done(app: &App) -> usize {
    match app.phase {
        Phase::Executing { done } => done,
        Phase::Done => usize::MAX,
        _ => 0,
    }
}

/// Each category's fill on the map and in the legend, so that categories can be told apart
/// without colour (the mono theme, NO_COLOR).
fn fill(c: Category) -> char {
    match c {
        Category::Fruits => '▒',
        Category::Vegetables => '░',
        Category::JuiceAndSoftDrinks => '≈',
        Category::DairyProducts => '▓',
        Category::Condiments => '#',
    }
}

/// One character cell of a shelf row: its text and style.
type Cell = (char, Style);

/// Paints `name` over the cells of [from, to), padded with the object's fill.
fn paint(row: &mut [Cell], from: usize, to: usize, name: &str, style: Style, fill: char) {
    let to = to.min(row.len());
    let mut letters = name.chars();
    for cell in row.iter_mut().take(to).skip(from) {
        *cell = (letters.next().unwrap_or(fill), style);
    }
}

pub fn map(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let inner_w = area.width.saturating_sub(2) as usize;
    let catalog = app.catalog;
    let planned: &[Placement] = app.plan.as_ref().map_or(&[], |p| &p.placements);
    let done = done(app);
    let mut lines = Vec::new();
    for shelf in [Shelf::Top, Shelf::Middle, Shelf::Bottom] {
        let floor = shelf.floor();
        let mut row: Vec<Cell> = vec![(' ', theme.text()); inner_w];
        let split = inner_w / 2;
        if split < row.len() {
            row[split] = ('┆', theme.dim());
        }
        let col = |x: f64| ((x.clamp(0.0, 1.0)) * inner_w as f64).round() as usize;
        for p in app.world.placed.iter().filter(|p| (p.rect.y - floor).abs() < 1e-6) {
            let style = theme.category(catalog.category(p.object));
            paint(
                &mut row,
                col(p.rect.x),
                col(p.rect.x + p.rect.w).max(col(p.rect.x) + 1),
                catalog.name(p.object),
                style,
                fill(catalog.category(p.object)),
            );
        }
        for (i, p) in planned.iter().enumerate().filter(|(_, p)| (p.rect.y - floor).abs() < 1e-6) {
            let base = theme.category(catalog.category(p.object));
            let style = if i < done {
                base.add_modifier(Modifier::UNDERLINED | Modifier::BOLD)
            } else {
                base.add_modifier(Modifier::REVERSED)
            };
            paint(
                &mut row,
                col(p.rect.x),
                col(p.rect.x + p.rect.w).max(col(p.rect.x) + 1),
                catalog.name(p.object),
                style,
                fill(catalog.category(p.object)),
            );
        }
        lines.push(Line::from(row.into_iter().map(|(c, s)| Span::styled(c.to_string(), s)).collect::<Vec<_>>()));
        // The shelf's floor, with its name on it.
        let name = format!("▔{}", shelf.name());
        let rest = inner_w.saturating_sub(name.chars().count());
        lines.push(Line::from(Span::styled(format!("{name}{}", "▔".repeat(rest)), theme.dim())));
    }
    // What did not fit comes first: it must show even when the legend is cut off.
    if let Some(plan) = app.plan.as_ref().filter(|p| !p.unplaced.is_empty()) {
        let names: Vec<&str> = plan.unplaced.iter().map(|&o| catalog.name(o)).collect();
        lines.push(Line::from(Span::styled(format!("⚠ did not fit: {}", names.join(", ")), theme.error())));
    }
    let mut legend: Vec<Span> =
        Category::ALL.iter().map(|&c| Span::styled(format!("{} {}  ", fill(c), c.name()), theme.category(c))).collect();
    legend.push(Span::styled("reversed: planned · underlined: placed", theme.dim()));
    lines.push(Line::from(legend));
    frame.render_widget(Paragraph::new(lines).wrap(Wrap { trim: false }).block(panel("Shelf map", theme)), area);
}

/// The plan in the order the robot places it: `✓` placed, `…` next, and what did not fit.
pub fn plan_list(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let Some(plan) = &app.plan else {
        let text = Line::from(Span::styled("no plan yet: the engine plans once it stops asking", theme.dim()));
        frame.render_widget(Paragraph::new(text).block(panel("Plan", theme)), area);
        return;
    };
    let done = done(app);
    let mut lines: Vec<Line> = plan
        .placements
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mark = if i < done {
                "✓"
            } else if i == done && matches!(app.phase, Phase::Executing { .. }) {
                "…"
            } else {
                " "
            };
            Line::from(vec![
                Span::styled(format!("{mark} {}. ", i + 1), theme.accent()),
                Span::styled(app.catalog.name(p.object).to_string(), theme.category(app.catalog.category(p.object))),
                Span::styled(format!(" → {}", p.location), theme.text()),
            ])
        })
        .collect();
    for &o in &plan.unplaced {
        lines.push(Line::from(Span::styled(format!("✗ {}: did not fit", app.catalog.name(o)), theme.error())));
    }
    frame.render_widget(Paragraph::new(lines).block(panel("Plan", theme)), area);
}
