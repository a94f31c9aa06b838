//! What every pane of the console is drawn with: a bordered, titled block, the one way text
//! goes into it (`show`), a place's short name and the spinner's frames. The panels' own files
//! use these, and so does `view`'s top, without either importing the other.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Paragraph};

use super::fit::{self, Overflow};
use crate::fridge::{Home, Location};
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

/// A place's short name (the layout's `short`), for where the full one does not fit.
pub(in crate::tui) fn short(home: &Home, l: Location) -> &str {
    home.layout.short(l)
}
