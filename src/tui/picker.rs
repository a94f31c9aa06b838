//! The case picker, shown before the console when `--case FILE` names a file of several cases
//! without an id: the cases listed with their group and what they put away, moved through with
//! the keys of `KEYS` (which also make its help); `n` opens the case editor to add a case to the
//! file instead. It never shows a case's ground truth.

use crossterm::event::{KeyCode, KeyModifiers};
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};
use ratatui::widgets::Clear;

use super::theme::Theme;
use super::view::{centred, fit::Overflow, show};
use crate::dataset::Case;
use crate::fridge::Home;

pub struct Picker<'a> {
    pub file: &'a str,
    pub cases: &'a [Case],
    /// The catalog the cases' objects are named in.
    pub home: &'a Home,
    pub selected: usize,
    /// The keys are shown over the list.
    pub help: bool,
}

/// What a picker key does.
#[derive(Clone, Copy)]
enum Act {
    Up(usize),
    Down(usize),
    First,
    Last,
    Open,
    New,
    Help,
    Quit,
}

/// A picker key: how help writes it, what it does, the key codes that mean it.
struct Key {
    label: &'static str,
    does: &'static str,
    codes: &'static [KeyCode],
    act: Act,
    /// Its word on the line above the list, if it is named there.
    hint: Option<&'static str>,
}

/// Every key the picker knows (Ctrl-C aside: it always interrupts).
const KEYS: &[Key] = &[
    Key {
        label: "↑/k", does: "previous case", codes: &[KeyCode::Up, KeyCode::Char('k')], act: Act::Up(1), hint: None
    },
    Key {
        label: "↓/j", does: "next case", codes: &[KeyCode::Down, KeyCode::Char('j')], act: Act::Down(1), hint: None
    },
    Key { label: "PgUp", does: "ten cases up", codes: &[KeyCode::PageUp], act: Act::Up(10), hint: None },
    Key { label: "PgDn", does: "ten cases down", codes: &[KeyCode::PageDown], act: Act::Down(10), hint: None },
    Key { label: "Home", does: "the first case", codes: &[KeyCode::Home], act: Act::First, hint: None },
    Key { label: "End", does: "the last case", codes: &[KeyCode::End], act: Act::Last, hint: None },
    Key { label: "Enter", does: "open the case", codes: &[KeyCode::Enter], act: Act::Open, hint: Some("open") },
    Key {
        label: "n",
        does: "a new case, in the editor",
        codes: &[KeyCode::Char('n')],
        act: Act::New,
        hint: Some("new case"),
    },
    Key {
        label: "?",
        does: "show or hide these keys",
        codes: &[KeyCode::Char('?')],
        act: Act::Help,
        hint: Some("keys"),
    },
    Key {
        label: "q/Esc",
        does: "quit",
        codes: &[KeyCode::Char('q'), KeyCode::Esc],
        act: Act::Quit,
        hint: Some("quit"),
    },
];

/// One line per case: id, group, and the first scenario's objects to put away.
fn describe(home: &Home, case: &Case) -> String {
    let objects: Vec<&str> = case
        .scenarios
        .first()
        .map(|s| s.objects_to_put_away.iter().map(|&o| home.name(o)).collect())
        .unwrap_or_default();
    format!("{:>4}  {:<22} put away: {}", case.id, case.group_name(), objects.join(", "))
}

pub fn draw(frame: &mut Frame, picker: &Picker, theme: &Theme) {
    let area: Rect = frame.area();
    let room = area.height.saturating_sub(4) as usize;
    // Keep the selection on screen.
    let first = picker.selected.saturating_sub(room.saturating_sub(1));
    let named: Vec<String> = KEYS.iter().filter_map(|k| k.hint.map(|h| format!("{} {h}", k.label))).collect();
    let headline = format!("↑/↓ choose · {}", named.join(" · "));
    let mut lines = vec![Line::from(Span::styled(headline, theme.dim()))];
    for (i, case) in picker.cases.iter().enumerate().skip(first).take(room) {
        let chosen = i == picker.selected;
        let style = if chosen { theme.accent().add_modifier(Modifier::REVERSED) } else { theme.text() };
        lines.push(Line::from(Span::styled(
            format!("{} {}", if chosen { "▶" } else { " " }, describe(picker.home, case)),
            style,
        )));
    }
    let title = format!("{} — {} cases", picker.file, picker.cases.len());
    show(frame, area, &title, lines, Overflow::Cut, theme);
    if picker.help {
        let mut keys: Vec<Line> = KEYS
            .iter()
            .map(|k| {
                Line::from(vec![
                    Span::styled(format!(" {:>6}  ", k.label), theme.accent()),
                    Span::styled(k.does, theme.text()),
                ])
            })
            .collect();
        keys.push(Line::from(vec![
            Span::styled(format!(" {:>6}  ", "Ctrl-C"), theme.accent()),
            Span::styled("quit at once", theme.text()),
        ]));
        let rect = centred(area, 44, keys.len() as u16 + 2);
        frame.render_widget(Clear, rect);
        show(frame, rect, "Keys (? or Esc to close)", keys, Overflow::Cut, theme);
    }
}

/// The picker's answer to a key: move, choose, make a new case, give up, or stop at once
/// (Ctrl-C).
pub enum Step {
    Stay,
    Open(usize),
    New,
    Quit,
    Interrupt,
}

/// What the operator chose in the picker.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pick {
    /// The case at this index.
    Case(usize),
    /// A new case, made in the editor.
    New,
}

pub fn key(picker: &mut Picker, code: KeyCode, modifiers: KeyModifiers) -> Step {
    if code == KeyCode::Char('c') && modifiers.contains(KeyModifiers::CONTROL) {
        return Step::Interrupt;
    }
    // Esc closes the help before it quits.
    if picker.help && code == KeyCode::Esc {
        picker.help = false;
        return Step::Stay;
    }
    let last = picker.cases.len().saturating_sub(1);
    match KEYS.iter().find(|k| k.codes.contains(&code)).map(|k| k.act) {
        Some(Act::Up(n)) => picker.selected = picker.selected.saturating_sub(n),
        Some(Act::Down(n)) => picker.selected = (picker.selected + n).min(last),
        Some(Act::First) => picker.selected = 0,
        Some(Act::Last) => picker.selected = last,
        Some(Act::Open) if !picker.cases.is_empty() => return Step::Open(picker.selected),
        Some(Act::New) => return Step::New,
        Some(Act::Help) => picker.help = !picker.help,
        Some(Act::Quit) => return Step::Quit,
        Some(Act::Open) | None => {}
    }
    Step::Stay
}

/// Runs the picker full screen; `None` when the operator quits, `Interrupted` for Ctrl-C.
pub async fn choose(file: &str, cases: &[Case], home: &Home, theme: &Theme) -> anyhow::Result<Option<Pick>> {
    let mut picker = Picker { file, cases, home, selected: 0, help: false };
    let end = super::screen::run(
        &mut picker,
        |f, p| draw(f, p, theme),
        |_, _, _| {},
        |p, k| match key(p, k.code, k.modifiers) {
            Step::Stay => None,
            Step::Open(i) => Some(Ok(Some(Pick::Case(i)))),
            Step::New => Some(Ok(Some(Pick::New))),
            Step::Quit => Some(Ok(None)),
            Step::Interrupt => Some(Err(anyhow::Error::new(super::Interrupted))),
        },
    )
    .await?;
    end.unwrap_or(Ok(None))
}

/// The line-by-line picker: the list, then a case id read from standard input.
pub fn choose_plain(file: &str, cases: &[Case], home: &Home) -> std::io::Result<Option<usize>> {
    println!("{file}: {} cases", cases.len());
    for c in cases {
        println!("{}", describe(home, c));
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
        let home = Home::paper();
        let cases =
            crate::dataset::format::parse("bundled", include_str!("../../assets/benchmark-seed1.json"), home).unwrap();
        let mut picker = Picker { file: "benchmark-seed1.json", cases: &cases, home, selected: 0, help: false };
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
        assert!(matches!(key(&mut picker, KeyCode::Char('n'), KeyModifiers::NONE), Step::New));
        assert!(matches!(key(&mut picker, KeyCode::Char('q'), KeyModifiers::NONE), Step::Quit));
    }

    #[test]
    fn home_end_and_help_work_and_ctrl_c_is_an_interrupt() {
        let cases =
            crate::dataset::format::parse("bundled", include_str!("../../assets/benchmark-seed1.json"), Home::paper())
                .unwrap();
        let mut picker =
            Picker { file: "benchmark-seed1.json", cases: &cases, home: Home::paper(), selected: 3, help: false };
        key(&mut picker, KeyCode::End, KeyModifiers::NONE);
        assert_eq!(picker.selected, cases.len() - 1);
        key(&mut picker, KeyCode::Home, KeyModifiers::NONE);
        assert_eq!(picker.selected, 0);
        key(&mut picker, KeyCode::Char('?'), KeyModifiers::NONE);
        let theme = Theme::builtin("default").unwrap();
        let mut terminal = Terminal::new(TestBackend::new(80, 24)).unwrap();
        terminal.draw(|f| draw(f, &picker, &theme)).unwrap();
        insta::assert_snapshot!("picker_help_80x24", terminal.backend());
        let screen = format!("{}", terminal.backend());
        for label in ["Home", "End", "Enter", "Ctrl-C"] {
            assert!(screen.contains(label), "{label}:\n{screen}");
        }
        // Esc closes the help first; Ctrl-C is not an ordinary quit.
        assert!(matches!(key(&mut picker, KeyCode::Esc, KeyModifiers::NONE), Step::Stay) && !picker.help);
        assert!(matches!(key(&mut picker, KeyCode::Char('c'), KeyModifiers::CONTROL), Step::Interrupt));
    }
}
