//! What every pane of the console is drawn with: a bordered, titled block, the one way text
//! goes into it (`show`, and `show_pane` for a pane that scrolls), a place's short name and the
//! spinner's frames. The panels' own files use these, and so does `view`'s top, without either
//! importing the other.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Paragraph};

use super::fit::{self, Overflow};
use crate::fridge::{Home, Location};
use crate::tui::focus::View;
use crate::tui::scroll::Extent;
use crate::tui::theme::Theme;

/// A spinner's frames, one a tick while the engine works.
pub(super) const SPINNER: [&str; 4] = ["|", "/", "-", "\\"];

/// A bordered block with a title that fits its width, in the theme's colours.
pub(super) fn panel(title: &str, width: u16, theme: &Theme) -> Block<'static> {
    let title = fit::cut(&format!(" {title} "), width.saturating_sub(2) as usize);
    Block::default().borders(Borders::ALL).border_style(theme.border()).title(Span::styled(title, theme.title()))
}

/// Draws `lines` in a panel, wrapped or cut to its inner width and clipped to its inner height
/// (see `fit`): the one way every panel puts text on screen.
pub(in crate::tui) fn show(
    frame: &mut Frame,
    area: Rect,
    title: &str,
    lines: Vec<Line>,
    overflow: Overflow,
    theme: &Theme,
) {
    let block = panel(title, area.width, theme);
    let inner = block.inner(area);
    let lines = fit::fit(lines, inner.width as usize, inner.height as usize, overflow);
    frame.render_widget(Paragraph::new(lines).block(block), area);
}

/// Draws `lines` in a pane that scrolls (the candidates, the plan, the log): fitted to its inner
/// width (wrapped or cut) and never clipped, the rows from where `view` stands. The focused
/// pane's title starts with `▸` and its border is in the accent; a pane that holds more rows
/// than it shows says on its bottom border which it shows, with an arrow for each way there is
/// more (`4–9/14 ↑↓`, `5/5 ↑` where it shows one row). Returns what it held, which its keys are judged against.
pub(super) fn show_pane(
    frame: &mut Frame,
    area: Rect,
    title: &str,
    lines: Vec<Line>,
    overflow: Overflow,
    view: View,
    theme: &Theme,
) -> Extent {
    let room = area.width.saturating_sub(2) as usize;
    let page = area.height.saturating_sub(2) as usize;
    let mut rows: Vec<Line> = Vec::new();
    let mut newest = 0;
    for line in lines {
        if view.follows {
            newest = rows.len();
        }
        rows.extend(fit::fit(vec![line], room, usize::MAX, overflow));
    }
    let extent = Extent { rows: rows.len(), page, newest };
    let first = view.scroll.first(extent);
    let title = if view.focused { format!("▸ {title}") } else { title.to_string() };
    let mut block = panel(&title, area.width, theme);
    if view.focused {
        block = block.border_style(theme.accent());
    }
    if rows.len() > page {
        let last = (first + page).min(rows.len());
        let up = if first > 0 { "↑" } else { "" };
        let down = if last < rows.len() { "↓" } else { "" };
        let shown = if last == first + 1 { last.to_string() } else { format!("{}–{last}", first + 1) };
        let at = fit::cut(&format!(" {shown}/{} {up}{down} ", rows.len()), room);
        block = block.title_bottom(Line::from(Span::styled(at, theme.title())).right_aligned());
    }
    let shown: Vec<Line> = rows.into_iter().skip(first).take(page).collect();
    frame.render_widget(Paragraph::new(shown).block(block), area);
    extent
}

/// A place's short name (the layout's `short`), for where the full one does not fit.
pub(in crate::tui) fn short(home: &Home, l: Location) -> &str {
    home.layout.short(l)
}
