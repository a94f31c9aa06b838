//! The case picker, shown before the console when `--case FILE` names a file of several cases
//! without an id: the cases listed with their group and what they put away, moved through with
//! the keys of `KEYS` (declared with the console's key machinery, which also makes its help);
//! `/` filters the list as k9s and lazygit do (by id, group or object, never by a case's ground
//! truth); `n` opens the case editor to add a case to the file instead. Below the console's
//! minimum size it shows one status line and takes only `q` and Ctrl-C.

use crossterm::event::{KeyCode, KeyEvent};
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};

use super::keys::{Binding, CTRL_C, each_key, hints_when_too_small, hints_where, typed_or_bound};
use super::theme::Theme;
use super::view::{cramped_keys, fit::Overflow, help, show, too_small};
use crate::dataset::Case;
use crate::fridge::Home;

#[derive(Clone)]
pub struct Picker {
    pub file: String,
    /// Each case's line of the list (`describe`), in the file's order.
    pub lines: Vec<String>,
    /// What the filter searches in each case (`searched`), in the same order.
    searched: Vec<String>,
    /// The chosen case, as an index into the file's cases.
    pub selected: usize,
    /// The keys are shown over the list.
    pub help: bool,
    /// What the list is filtered by (every word must match; empty: no filter).
    pub filter: String,
    /// The filter's line is open: letters go into it.
    pub typing: bool,
    /// The terminal was last drawn below the minimum size: only `q` and Ctrl-C act.
    pub cramped: bool,
}

impl Picker {
    /// The picker over `cases` of `file`, their objects named in `home`.
    pub fn new(file: &str, cases: &[Case], home: &Home) -> Picker {
        Picker {
            file: file.to_string(),
            lines: cases.iter().map(|c| describe(home, c)).collect(),
            searched: cases.iter().map(|c| searched(home, c)).collect(),
            selected: 0,
            help: false,
            filter: String::new(),
            typing: false,
            cramped: false,
        }
    }

    /// The cases the filter lets through, as indices into the file's cases, in its order.
    pub fn shown(&self) -> Vec<usize> {
        let words: Vec<String> = self.filter.split_whitespace().map(str::to_lowercase).collect();
        (0..self.searched.len()).filter(|&i| words.iter().all(|w| self.searched[i].contains(w.as_str()))).collect()
    }

    /// Where the chosen case stands among those shown (the first if it is filtered out).
    fn position(&self, shown: &[usize]) -> usize {
        shown.iter().position(|&i| i == self.selected).unwrap_or(0)
    }

    /// Moves the choice `by` cases among those shown (up when negative), staying among them.
    fn step(&mut self, by: isize) {
        let shown = self.shown();
        let Some(last) = shown.len().checked_sub(1) else { return };
        let at = self.position(&shown).saturating_add_signed(by).min(last);
        self.selected = shown[at];
    }

    /// After the filter changed: the choice stays on its case if shown, else the first shown.
    fn refiltered(&mut self) {
        let shown = self.shown();
        if !shown.contains(&self.selected)
            && let Some(&first) = shown.first()
        {
            self.selected = first;
        }
    }
}

/// What a picker key does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Act {
    Up(usize),
    Down(usize),
    First,
    Last,
    Open,
    New,
    Help,
    Quit,
    /// Open the filter's line.
    Filter,
    /// A character typed into the filter.
    Type,
    Erase,
    /// Keep the filter and go back to moving through the list.
    Keep,
    /// Clear the filter (and close its line).
    Clear,
    Interrupt,
}

/// Moving through the list: no box, no filter being typed.
fn listing(p: &Picker) -> bool {
    !p.help && !p.typing
}
/// Arrows and the page keys move while the filter is typed too.
fn moving(p: &Picker) -> bool {
    !p.help
}
fn typing(p: &Picker) -> bool {
    !p.help && p.typing
}
fn can_open(p: &Picker) -> bool {
    listing(p) && !p.shown().is_empty()
}
fn can_clear(p: &Picker) -> bool {
    typing(p) || (listing(p) && !p.filter.is_empty())
}
/// Esc quits only once there is no filter to clear and no help to close.
fn esc_quits(p: &Picker) -> bool {
    listing(p) && p.filter.is_empty()
}
fn not_typing(p: &Picker) -> bool {
    !p.typing
}
/// `q` quits unless it is typed into the filter; on a terminal too small to show the list, the
/// filter takes no letters, so `q` quits there too.
fn can_quit(p: &Picker) -> bool {
    !p.typing || p.cramped
}
fn in_help(p: &Picker) -> bool {
    p.help
}
fn always(_: &Picker) -> bool {
    true
}

const fn bind(
    key: KeyCode,
    label: &'static str,
    act: Act,
    hint: &'static str,
    does: &'static str,
    active: fn(&Picker) -> bool,
) -> Binding<Picker, Act> {
    Binding { key, label, command: act, hint, does, active }
}

use KeyCode as K;

/// Every key the picker knows, in the order help lists them.
pub const KEYS: &[Binding<Picker, Act>] = &[
    bind(K::Up, "↑", Act::Up(1), "choose", "the previous case", moving),
    bind(K::Down, "↓", Act::Down(1), "choose", "the next case", moving),
    bind(K::Char('k'), "k", Act::Up(1), "", "the previous case", listing),
    bind(K::Char('j'), "j", Act::Down(1), "", "the next case", listing),
    bind(K::PageUp, "PgUp", Act::Up(10), "", "ten cases up", moving),
    bind(K::PageDown, "PgDn", Act::Down(10), "", "ten cases down", moving),
    bind(K::Home, "Home", Act::First, "", "the first case", moving),
    bind(K::End, "End", Act::Last, "", "the last case", moving),
    bind(K::Enter, "Enter", Act::Open, "open", "open the case", can_open),
    bind(K::Enter, "Enter", Act::Keep, "keep the filter", "keep the filter, back to the list", typing),
    bind(K::Char('/'), "/", Act::Filter, "filter", "filter the cases by id, group or object", listing),
    bind(K::Null, "letters", Act::Type, "", "type the filter (every word must match)", typing),
    bind(K::Backspace, "Backspace", Act::Erase, "erase", "erase the filter's last letter", typing),
    bind(K::Esc, "Esc", Act::Clear, "clear the filter", "clear the filter", can_clear),
    bind(K::Char('n'), "n", Act::New, "new case", "a new case, in the editor", listing),
    bind(K::Char('?'), "?", Act::Help, "keys", "show or hide these keys", not_typing),
    bind(K::Esc, "Esc", Act::Help, "close", "close these keys", in_help),
    bind(K::Char('q'), "q", Act::Quit, "quit", "quit", can_quit),
    bind(K::Esc, "Esc", Act::Quit, "quit", "quit", esc_quits),
    bind(CTRL_C, "Ctrl-C", Act::Interrupt, "quit", "quit at once", always),
];

/// What the filter searches in a case: its id, its group and the objects the list shows.
fn searched(home: &Home, case: &Case) -> String {
    format!("{} {} {}", case.id, case.group_name(), objects(home, case).join(" ")).to_lowercase()
}

/// The first scenario's objects to put away, by name.
fn objects<'h>(home: &'h Home, case: &Case) -> Vec<&'h str> {
    case.scenarios.first().map(|s| s.objects_to_put_away.iter().map(|&o| home.name(o)).collect()).unwrap_or_default()
}

/// One line per case: id, group, and the first scenario's objects to put away.
fn describe(home: &Home, case: &Case) -> String {
    format!("{:>4}  {:<22} put away: {}", case.id, case.group_name(), objects(home, case).join(", "))
}

/// The keys named above the list: those that act now, with a word each.
fn headline(picker: &Picker, theme: &Theme) -> Line<'static> {
    if picker.typing {
        return Line::from(vec![
            Span::styled(format!("/{}▏", picker.filter), theme.accent()),
            Span::styled("   Enter keep the filter · Esc clear it · ↑/↓ choose", theme.dim()),
        ]);
    }
    let named: Vec<String> = hints_where(KEYS, picker, |b| !b.hint.is_empty())
        .into_iter()
        .map(|(key, hint)| format!("{key} {hint}"))
        .collect();
    Line::from(Span::styled(named.join(" · "), theme.dim()))
}

pub fn draw(frame: &mut Frame, picker: &Picker, theme: &Theme) {
    let area: Rect = frame.area();
    if super::screen::too_small(area.width, area.height) {
        return too_small(frame, area, cramped_status(picker, theme), " (or run with --plain)", theme);
    }
    let room = area.height.saturating_sub(4) as usize;
    let shown = picker.shown();
    // Keep the selection on screen.
    let first = picker.position(&shown).saturating_sub(room.saturating_sub(1));
    let mut lines = vec![headline(picker, theme)];
    for &i in shown.iter().skip(first).take(room) {
        let chosen = i == picker.selected;
        let style = if chosen { theme.accent().add_modifier(Modifier::REVERSED) } else { theme.text() };
        lines.push(Line::from(Span::styled(format!("{} {}", if chosen { "▶" } else { " " }, picker.lines[i]), style)));
    }
    if shown.is_empty() {
        lines.push(Line::from(Span::styled(
            format!("no case matches /{}: Backspace erases a letter, Esc clears the filter", picker.filter),
            theme.dim(),
        )));
    }
    show(frame, area, &title(picker, shown.len()), lines, Overflow::Cut, theme);
    if picker.help {
        // What each key does on the list under the help, as if it were closed.
        let under = Picker { help: false, ..picker.clone() };
        let rows = each_key(KEYS, &under, |_| true);
        help(frame, area, "Keys (? or Esc to close)", &[(None, rows)], theme);
    }
}

/// The file and how many cases it holds; with a filter, how many of them it shows, and the
/// filter.
fn title(picker: &Picker, shown: usize) -> String {
    let total = picker.lines.len();
    match picker.filter.is_empty() && !picker.typing {
        true => format!("{} — {total} cases", picker.file),
        false => format!("{} — {shown} of {total} cases · filter /{}", picker.file, picker.filter),
    }
}

/// The picker's one line when the terminal is too small: what it is, the filter (if any) and
/// the keys that still act.
fn cramped_status(picker: &Picker, theme: &Theme) -> Vec<Span<'static>> {
    let mut spans = vec![
        Span::styled(format!(" case picker: {} ", picker.file), theme.accent().add_modifier(Modifier::REVERSED)),
        Span::styled("no robot at work", theme.dim()),
    ];
    if !picker.filter.is_empty() {
        spans.push(Span::styled(format!("filter /{}", picker.filter), theme.dim()));
    }
    spans.extend(cramped_keys(hints_when_too_small(KEYS, picker), theme));
    spans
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

/// The picker's answer to a key press.
pub fn key(picker: &mut Picker, key: KeyEvent) -> Step {
    let Some((act, typed)) = typed_or_bound(KEYS, picker, key, (picker.cramped, typing(picker)), Act::Type) else {
        return Step::Stay;
    };
    match act {
        Act::Up(n) => picker.step(-(n as isize)),
        Act::Down(n) => picker.step(n as isize),
        Act::First => picker.step(isize::MIN),
        Act::Last => picker.step(isize::MAX),
        Act::Open => return Step::Open(picker.selected),
        Act::New => return Step::New,
        Act::Help => picker.help = !picker.help,
        Act::Quit => return Step::Quit,
        Act::Interrupt => return Step::Interrupt,
        Act::Filter => picker.typing = true,
        Act::Type | Act::Erase => {
            match typed {
                Some(c) => picker.filter.push(c),
                None => drop(picker.filter.pop()),
            }
            picker.refiltered();
        }
        Act::Keep => picker.typing = false,
        Act::Clear => {
            picker.filter.clear();
            picker.typing = false;
        }
    }
    Step::Stay
}

/// Runs the picker full screen; `None` when the operator quits, `Interrupted` for Ctrl-C.
pub async fn choose(file: &str, cases: &[Case], home: &Home, theme: &Theme) -> anyhow::Result<Option<Pick>> {
    let mut picker = Picker::new(file, cases, home);
    let end = super::screen::run(
        &mut picker,
        |f, p| draw(f, p, theme),
        |p, width, height| p.cramped = super::screen::too_small(width, height),
        |p, k| match key(p, k) {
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
    use crossterm::event::KeyModifiers;
    use ratatui::Terminal;
    use ratatui::backend::TestBackend;

    fn bundled() -> Vec<Case> {
        crate::dataset::format::parse("bundled", include_str!("../../assets/benchmark-seed1.json"), Home::paper())
            .unwrap()
    }

    fn press(p: &mut Picker, code: KeyCode) -> Step {
        key(p, KeyEvent::new(code, KeyModifiers::NONE))
    }

    fn typed(p: &mut Picker, text: &str) {
        for c in text.chars() {
            press(p, KeyCode::Char(c));
        }
    }

    fn draw_at(p: &Picker, width: u16, height: u16) -> (Terminal<TestBackend>, String) {
        let theme = Theme::builtin("default").unwrap();
        let mut terminal = Terminal::new(TestBackend::new(width, height)).unwrap();
        terminal.draw(|f| draw(f, p, &theme)).unwrap();
        let text = format!("{}", terminal.backend());
        (terminal, text)
    }

    #[test]
    fn the_picker_lists_cases_without_their_truth_and_moves_the_selection() {
        let cases = bundled();
        let mut picker = Picker::new("benchmark-seed1.json", &cases, Home::paper());
        for _ in 0..25 {
            press(&mut picker, KeyCode::Down);
        }
        press(&mut picker, KeyCode::Up);
        assert_eq!(picker.selected, 24);
        let (terminal, text) = draw_at(&picker, 100, 24);
        insta::assert_snapshot!("picker_100x24", terminal.backend());
        assert!(text.contains("▶   24") && !text.contains("I want"), "{text}");
        assert!(matches!(press(&mut picker, KeyCode::Enter), Step::Open(24)));
        assert!(matches!(press(&mut picker, KeyCode::Char('n')), Step::New));
        assert!(matches!(press(&mut picker, KeyCode::Char('q')), Step::Quit));
    }

    #[test]
    fn home_end_and_help_work_and_ctrl_c_is_an_interrupt() {
        let cases = bundled();
        let mut picker = Picker::new("benchmark-seed1.json", &cases, Home::paper());
        picker.selected = 3;
        press(&mut picker, KeyCode::End);
        assert_eq!(picker.selected, cases.len() - 1);
        press(&mut picker, KeyCode::Home);
        assert_eq!(picker.selected, 0);
        press(&mut picker, KeyCode::Char('?'));
        let (terminal, text) = draw_at(&picker, 80, 24);
        insta::assert_snapshot!("picker_help_80x24", terminal.backend());
        for label in ["Home", "End", "Enter", "/", "Ctrl-C"] {
            assert!(text.contains(label), "{label}:\n{text}");
        }
        // Help takes only its own keys: j does not move the list under it.
        press(&mut picker, KeyCode::Char('j'));
        assert_eq!(picker.selected, 0);
        // Esc closes the help first; Ctrl-C is not an ordinary quit.
        assert!(matches!(press(&mut picker, KeyCode::Esc), Step::Stay) && !picker.help);
        assert!(matches!(key(&mut picker, KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL)), Step::Interrupt));
        assert!(matches!(press(&mut picker, KeyCode::Esc), Step::Quit));
    }

    #[test]
    fn slash_filters_by_id_group_or_object_enter_keeps_it_and_esc_clears_it() {
        let cases = bundled();
        let home = Home::paper();
        let mut picker = Picker::new("benchmark-seed1.json", &cases, home);
        let has = |c: &Case, name: &str| objects(home, c).contains(&name);
        let expected: Vec<usize> = (0..cases.len())
            .filter(|&i| cases[i].group_name() == "general_location" && has(&cases[i], "cabbage"))
            .collect();
        assert!(expected.len() > 1 && expected.len() < cases.len(), "{expected:?}");
        press(&mut picker, KeyCode::Char('/'));
        assert!(picker.typing);
        // Letters are the filter's, even those that are keys on the list (n, q, j).
        typed(&mut picker, "general cabbage");
        assert_eq!(picker.shown(), expected);
        assert_eq!(picker.selected, expected[0], "the choice moves to a case shown");
        let (terminal, text) = draw_at(&picker, 100, 24);
        insta::assert_snapshot!("picker_filter_typing_100x24", terminal.backend());
        let of = format!("{} of {} cases · filter /general cabbage", expected.len(), cases.len());
        assert!(text.contains(&of) && text.contains("/general cabbage▏"), "{text}");
        // Enter keeps the filter and goes back to moving: j moves among the cases shown.
        assert!(matches!(press(&mut picker, KeyCode::Enter), Step::Stay) && !picker.typing);
        press(&mut picker, KeyCode::Char('j'));
        assert_eq!(picker.selected, expected[1]);
        let (terminal, text) = draw_at(&picker, 100, 24);
        insta::assert_snapshot!("picker_filter_kept_100x24", terminal.backend());
        assert!(text.contains(&of) && text.contains("Esc clear the filter"), "{text}");
        assert!(matches!(press(&mut picker, KeyCode::Enter), Step::Open(i) if i == expected[1]));
        // By id: the id's digits; Backspace erases.
        press(&mut picker, KeyCode::Char('/'));
        typed(&mut picker, "x");
        press(&mut picker, KeyCode::Backspace);
        assert_eq!(picker.filter, "general cabbage");
        // Esc clears the filter (while typing, or once kept) before it quits.
        assert!(matches!(press(&mut picker, KeyCode::Esc), Step::Stay));
        assert!(picker.filter.is_empty() && !picker.typing && picker.shown().len() == cases.len());
        assert_eq!(picker.selected, expected[1], "the choice stays on its case");
        press(&mut picker, KeyCode::Char('/'));
        typed(&mut picker, &cases[42].id);
        assert!(picker.shown().contains(&42));
        press(&mut picker, KeyCode::Enter);
        press(&mut picker, KeyCode::Esc);
        assert!(picker.filter.is_empty());
        assert!(matches!(press(&mut picker, KeyCode::Esc), Step::Quit));
    }

    #[test]
    fn the_filter_never_searches_a_cases_ground_truth_and_says_when_nothing_matches() {
        let cases = bundled();
        // Words of the ground truth that no id, group or object holds.
        assert!(cases.iter().any(|c| c.gt_preference.as_deref().is_some_and(|t| t.contains("shelf"))));
        let mut picker = Picker::new("benchmark-seed1.json", &cases, Home::paper());
        press(&mut picker, KeyCode::Char('/'));
        typed(&mut picker, "shelf");
        assert!(picker.shown().is_empty());
        assert!(matches!(press(&mut picker, KeyCode::Enter), Step::Stay), "Enter keeps the filter");
        assert!(matches!(press(&mut picker, KeyCode::Enter), Step::Stay), "and opens nothing");
        let (_, text) = draw_at(&picker, 100, 24);
        assert!(text.contains("0 of 100 cases") && text.contains("no case matches /shelf"), "{text}");
    }

    #[test]
    fn too_small_the_picker_shows_a_status_line_and_takes_only_q_and_ctrl_c() {
        let cases = bundled();
        let mut picker = Picker::new("benchmark-seed1.json", &cases, Home::paper());
        picker.cramped = true;
        for code in [KeyCode::Down, KeyCode::Char('j'), KeyCode::End, KeyCode::Char('/'), KeyCode::Char('?')] {
            assert!(matches!(press(&mut picker, code), Step::Stay));
        }
        assert!(matches!(press(&mut picker, KeyCode::Enter), Step::Stay));
        assert!(matches!(press(&mut picker, KeyCode::Char('n')), Step::Stay));
        assert!(matches!(press(&mut picker, KeyCode::Esc), Step::Stay));
        assert_eq!((picker.selected, picker.typing, picker.help), (0, false, false));
        let (terminal, text) = draw_at(&picker, 40, 10);
        insta::assert_snapshot!("picker_too_small_40x10", terminal.backend());
        assert!(text.contains("case picker") && text.contains("q = quit"), "{text}");
        assert!(matches!(key(&mut picker, KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL)), Step::Interrupt));
        // Even with the filter's line open, q quits on a small screen (it types nothing there).
        picker.cramped = false;
        press(&mut picker, KeyCode::Char('/'));
        picker.cramped = true;
        assert!(matches!(press(&mut picker, KeyCode::Char('q')), Step::Quit));
        // Large again, every key is back.
        picker.cramped = false;
        assert!(matches!(press(&mut picker, KeyCode::Char('q')), Step::Stay));
        assert_eq!(picker.filter, "q");
    }
}
