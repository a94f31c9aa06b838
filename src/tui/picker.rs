//! The case picker, shown before the console when `--case FILE` names a file of several cases
//! without an id: the cases listed with their group and what they put away; ↑/↓ (or k/j) to
//! move, Enter to open, q to quit. It never shows a case's ground truth.

use crossterm::event::{Event, EventStream, KeyCode, KeyEventKind, KeyModifiers};
use futures::StreamExt;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Paragraph};

use super::theme::Theme;
use crate::dataset::Case;
use crate::fridge::Catalog;

pub struct Picker<'a> {
    pub file: &'a str,
    pub cases: &'a [Case],
    /// The catalog the cases' objects are named in.
    pub catalog: &'a Catalog,
    pub selected: usize,
}

/// One line per case: id, group, and the first scenario's objects to put away.
fn describe(catalog: &Catalog, case: &Case) -> String {
    let objects: Vec<&str> = case
        .scenarios
        .first()
        .map(|s| s.objects_to_put_away.iter().map(|&o| catalog.name(o)).collect())
        .unwrap_or_default();
    format!("{:>4}  {:<22} put away: {}", case.id, case.group_name(), objects.join(", "))
}

pub fn draw(frame: &mut Frame, picker: &Picker, theme: &Theme) {
    let area: Rect = frame.area();
    let room = area.height.saturating_sub(4) as usize;
    // Keep the selection on screen.
    let first = picker.selected.saturating_sub(room.saturating_sub(1));
    let mut lines = vec![Line::from(Span::styled("↑/↓ choose · Enter open · q quit", theme.dim()))];
    for (i, case) in picker.cases.iter().enumerate().skip(first).take(room) {
        let chosen = i == picker.selected;
        let style = if chosen { theme.accent().add_modifier(Modifier::REVERSED) } else { theme.text() };
        lines.push(Line::from(Span::styled(
            format!("{} {}", if chosen { "▶" } else { " " }, describe(picker.catalog, case)),
            style,
        )));
    }
    let title = format!(" {} — {} cases ", picker.file, picker.cases.len());
    let block =
        Block::default().borders(Borders::ALL).border_style(theme.border()).title(Span::styled(title, theme.title()));
    frame.render_widget(Paragraph::new(lines).block(block), area);
}

/// The picker's answer to a key: move, choose, or give up.
pub enum Step {
    Stay,
    Open(usize),
    Quit,
}

pub fn key(picker: &mut Picker, code: KeyCode, modifiers: KeyModifiers) -> Step {
    let last = picker.cases.len().saturating_sub(1);
    match code {
        KeyCode::Up | KeyCode::Char('k') => picker.selected = picker.selected.saturating_sub(1),
        KeyCode::Down | KeyCode::Char('j') => picker.selected = (picker.selected + 1).min(last),
        KeyCode::PageUp => picker.selected = picker.selected.saturating_sub(10),
        KeyCode::PageDown => picker.selected = (picker.selected + 10).min(last),
        KeyCode::Enter if !picker.cases.is_empty() => return Step::Open(picker.selected),
        KeyCode::Char('c') if modifiers.contains(KeyModifiers::CONTROL) => return Step::Quit,
        KeyCode::Char('q') | KeyCode::Esc => return Step::Quit,
        _ => {}
    }
    Step::Stay
}

/// Runs the picker full screen; `None` when the operator quits.
pub async fn choose(file: &str, cases: &[Case], catalog: &Catalog, theme: &Theme) -> std::io::Result<Option<usize>> {
    let mut terminal = ratatui::init();
    let mut picker = Picker { file, cases, catalog, selected: 0 };
    let mut events = EventStream::new();
    let result = loop {
        if let Err(e) = terminal.draw(|f| draw(f, &picker, theme)) {
            break Err(e);
        }
        match events.next().await {
            Some(Ok(Event::Key(k))) if k.kind == KeyEventKind::Press => match key(&mut picker, k.code, k.modifiers) {
                Step::Stay => {}
                Step::Open(i) => break Ok(Some(i)),
                Step::Quit => break Ok(None),
            },
            Some(Ok(_)) => {}
            Some(Err(e)) => break Err(e),
            None => break Ok(None),
        }
    };
    ratatui::restore();
    result
}

/// The line-by-line picker: the list, then a case id read from standard input.
pub fn choose_plain(file: &str, cases: &[Case], catalog: &Catalog) -> std::io::Result<Option<usize>> {
    println!("{file}: {} cases", cases.len());
    for c in cases {
        println!("{}", describe(catalog, c));
    }
    loop {
        println!("which case? (an id; empty to quit)");
        let mut line = String::new();
        if std::io::stdin().read_line(&mut line)? == 0 || line.trim().is_empty() {
            return Ok(None);
        }
        match cases.iter().position(|c| c.id == line.trim()) {
            Some(i) => return Ok(Some(i)),
            None => println!("no case '{}' in {file}", line.trim()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ratatui::Terminal;
    use ratatui::backend::TestBackend;

    #[test]
    fn the_picker_lists_cases_without_their_truth_and_moves_the_selection() {
        let catalog = Catalog::builtin();
        let cases =
            crate::dataset::format::parse("bundled", include_str!("../../assets/benchmark-seed1.json"), catalog)
                .unwrap();
        let mut picker = Picker { file: "benchmark-seed1.json", cases: &cases, catalog, selected: 0 };
        for _ in 0..25 {
            key(&mut picker, KeyCode::Down, KeyModifiers::NONE);
        }
        key(&mut picker, KeyCode::Up, KeyModifiers::NONE);
        assert_eq!(picker.selected, 24);
        let theme = Theme::builtin("default").unwrap();
        let mut terminal = Terminal::new(TestBackend::new(100, 24)).unwrap();
        terminal.draw(|f| draw(f, &picker, &theme)).unwrap();
        insta::assert_snapshot!("picker_100x24", terminal.backend());
        let screen = format!("{}", terminal.backend());
        assert!(screen.contains("▶   24") && !screen.contains("I want"), "{screen}");
        assert!(matches!(key(&mut picker, KeyCode::Enter, KeyModifiers::NONE), Step::Open(24)));
        assert!(matches!(key(&mut picker, KeyCode::Char('q'), KeyModifiers::NONE), Step::Quit));
    }
}
