//! Headless snapshots of every panel and state at 80×24 and 120×40 (ratatui's TestBackend and
//! insta; the `.snap` files are committed and CI only compares), plus cell checks where colour
//! or style carries meaning.

use std::time::Duration;

use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::style::{Color, Modifier};

use super::draw;
use crate::dataset::format::parse;
use crate::fridge::Catalog;
use crate::learner::LearnerConfig;
use crate::reasoner::embedded::Embedded;
use crate::tui::app::{Action, App, Effect, Phase, update};
use crate::tui::keys::Command;
use crate::tui::theme::Theme;
use crate::tui::{Worker, settle};
use crate::world::{Fridge2D, World};

const SIZES: [(u16, u16); 2] = [(80, 24), (120, 40)];

fn bundled_case() -> crate::dataset::Case {
    parse("bundled", include_str!("../../../assets/benchmark-seed1.json"), Catalog::builtin()).unwrap().swap_remove(0)
}

fn new_app() -> App {
    let catalog = Catalog::builtin();
    let case = bundled_case();
    let world = World::from_state(Fridge2D::benchmark(), catalog, &case.scenarios[0].initial).unwrap();
    App::new(case, 0, catalog, world, Duration::from_millis(250))
}

/// Runs effects the way the console's worker does, and feeds their results back.
fn run(app: &mut App, effects: Vec<Effect>) {
    let worker = Worker::new(
        Embedded::default(),
        LearnerConfig::default(),
        app.catalog,
        app.case.clone(),
        app.scenario,
        Duration::ZERO,
    );
    futures::executor::block_on(settle(app, &worker, effects));
}

fn prepared() -> App {
    let mut app = new_app();
    run(&mut app, vec![Effect::Prepare]);
    assert!(matches!(app.phase, Phase::Asking(_)), "{:?}", app.phase);
    app
}

fn press(app: &mut App, c: Command) {
    let effects = update(app, Action::Command(c));
    run(app, effects);
}

/// Answers yes until the engine stops; the plan is then on the map.
fn stopped() -> App {
    let app =
        futures::executor::block_on(crate::bench::console::plan_shown(bundled_case(), Catalog::builtin())).unwrap();
    assert!(matches!(app.phase, Phase::PlanShown(_)), "{:?}", app.phase);
    app
}

fn render(app: &App, theme: &Theme, (w, h): (u16, u16)) -> Terminal<TestBackend> {
    let mut terminal = Terminal::new(TestBackend::new(w, h)).unwrap();
    terminal.draw(|f| draw(f, app, theme)).unwrap();
    terminal
}

fn snapshot(name: &str, app: &App) {
    let theme = Theme::builtin("default").unwrap();
    for size in SIZES {
        let terminal = render(app, &theme, size);
        insta::assert_snapshot!(format!("{name}_{}x{}", size.0, size.1), terminal.backend());
    }
}

#[test]
fn preparing() {
    let mut app = new_app();
    app.ticks = 3;
    snapshot("preparing", &app);
}

#[test]
fn asking() {
    snapshot("asking", &prepared());
}

#[test]
fn after_an_answer() {
    let mut app = prepared();
    press(&mut app, Command::No);
    snapshot("after_answer", &app);
}

#[test]
fn after_undo_the_screen_is_the_one_before_the_answer() {
    let before = prepared();
    let mut app = prepared();
    press(&mut app, Command::No);
    press(&mut app, Command::Undo);
    snapshot("after_undo", &app);
    let theme = Theme::builtin("default").unwrap();
    for size in SIZES {
        // The log keeps the history; every other panel is as it was.
        let (a, b) = (render(&before, &theme, size), render(&app, &theme, size));
        let rows = |t: &Terminal<TestBackend>| -> Vec<String> { text_rows(t.backend().buffer()) };
        let log_start = rows(&a).iter().position(|r| r.contains(" Log ")).unwrap();
        assert_eq!(rows(&a)[..log_start], rows(&b)[..log_start], "{size:?}");
    }
}

#[test]
fn stopped_while_planning() {
    // The moment between the stop and the plan: what `update` leaves before `Planned` arrives.
    let mut app = stopped();
    let Phase::PlanShown(reason) = app.phase.clone() else { unreachable!() };
    app.phase = Phase::Planning(reason);
    app.plan = None;
    app.ticks = 1;
    snapshot("stopped", &app);
}

#[test]
fn plan_shown() {
    snapshot("plan_shown", &stopped());
}

#[test]
fn executing_and_done() {
    let mut app = stopped();
    press(&mut app, Command::Accept);
    assert!(matches!(app.phase, Phase::Executing { done: 0 }));
    update(&mut app, Action::RobotStep(0));
    update(&mut app, Action::RobotStep(1));
    snapshot("executing", &app);
    let n = app.plan.as_ref().unwrap().placements.len();
    for i in 2..n {
        update(&mut app, Action::RobotStep(i));
    }
    update(&mut app, Action::RobotFinished(Ok(())));
    assert_eq!(app.phase, Phase::Done);
    snapshot("done", &app);
}

#[test]
fn help_overlay() {
    let mut app = prepared();
    press(&mut app, Command::Help);
    snapshot("help", &app);
}

#[test]
fn error_message() {
    // A reachable error: the engine fails to take an answer; the same question waits under it.
    let mut app = prepared();
    update(&mut app, Action::Command(Command::Yes));
    update(&mut app, Action::Answered(Err("reasoner: the LLM server returned garbage".into())));
    snapshot("error", &app);
}

#[test]
fn a_failed_answer_asks_the_same_question_again_and_keeps_the_transcript_honest() {
    let mut app = prepared();
    let Phase::Asking(q) = app.phase else { unreachable!() };
    let effects = update(&mut app, Action::Command(Command::Yes));
    assert!(matches!(app.phase, Phase::Thinking(_)) && app.asked() == 1 && !effects.is_empty());
    update(&mut app, Action::Answered(Err("the reasoner timed out".into())));
    assert_eq!((app.phase.clone(), app.asked()), (Phase::Asking(q), 0));
    assert!(app.error.is_some());
    press(&mut app, Command::Close);
    press(&mut app, Command::No);
    assert_eq!(app.asked(), 1);
}

#[test]
fn too_small_says_so_at_any_size_without_panicking() {
    let app = prepared();
    let theme = Theme::builtin("default").unwrap();
    insta::assert_snapshot!("too_small_60x20", render(&app, &theme, (60, 20)).backend());
    for w in 0..90 {
        for h in [0, 1, 5, 23, 24, 30] {
            render(&app, &theme, (w, h));
        }
    }
}

fn text_rows(buf: &Buffer) -> Vec<String> {
    (0..buf.area.height).map(|y| (0..buf.area.width).map(|x| buf[(x, y)].symbol().to_string()).collect()).collect()
}

/// The cell where `needle` starts, if it is on screen.
fn find(buf: &Buffer, needle: &str) -> Option<(u16, u16)> {
    let rows = text_rows(buf);
    rows.iter().enumerate().find_map(|(y, r)| {
        let chars: Vec<char> = r.chars().collect();
        let n: Vec<char> = needle.chars().collect();
        (0..chars.len().saturating_sub(n.len() - 1))
            .find(|&x| chars[x..x + n.len()] == n[..])
            .map(|x| (x as u16, y as u16))
    })
}

#[test]
fn the_favoured_candidate_is_marked_by_a_glyph_and_the_accent_colour() {
    let app = prepared();
    let theme = Theme::builtin("default").unwrap();
    let t = render(&app, &theme, (120, 40));
    let buf = t.backend().buffer();
    let (x, y) = find(buf, "▶").expect("a favoured candidate");
    assert_eq!(buf[(x, y)].fg, theme.accent);
    assert!(buf[(x, y)].modifier.contains(Modifier::BOLD));
}

#[test]
fn planned_objects_are_reversed_and_placed_ones_underlined_in_their_category_colour() {
    let mut app = stopped();
    let theme = Theme::builtin("default").unwrap();
    let first = app.plan.as_ref().unwrap().placements[0];
    let name = app.catalog.name(first.object).to_string();
    let colour = theme.category(app.catalog.category(first.object)).fg.unwrap();
    let cell = |app: &App| {
        let t = render(app, &theme, (120, 40));
        let buf = t.backend().buffer().clone();
        // The name on the map (left panel), not in the plan list.
        let rows = text_rows(&buf);
        let map_start = rows.iter().position(|r| r.contains(" Shelf map ")).unwrap();
        let (x, y) = (map_start..rows.len())
            .find_map(|y| {
                rows[y].find(&name).filter(|&x| x < 70).map(|x| (rows[y][..x].chars().count() as u16, y as u16))
            })
            .expect("the planned object on the map");
        buf[(x, y)].clone()
    };
    let shown = cell(&app);
    assert_eq!(shown.fg, colour);
    assert!(shown.modifier.contains(Modifier::REVERSED));
    press(&mut app, Command::Accept);
    update(&mut app, Action::RobotStep(0));
    let placed = cell(&app);
    assert!(placed.modifier.contains(Modifier::UNDERLINED) && !placed.modifier.contains(Modifier::REVERSED));
}

#[test]
fn the_monochrome_theme_uses_no_colour_but_keeps_the_glyphs_and_modifiers() {
    let app = stopped();
    let theme = Theme::builtin("mono").unwrap();
    let t = render(&app, &theme, (120, 40));
    let buf = t.backend().buffer();
    for y in 0..buf.area.height {
        for x in 0..buf.area.width {
            assert!(matches!(buf[(x, y)].fg, Color::Reset), "colour at {x},{y}");
        }
    }
    assert!(find(buf, "▶").is_some() && find(buf, "%").is_some());
    let reversed =
        (0..buf.area.height).any(|y| (0..buf.area.width).any(|x| buf[(x, y)].modifier.contains(Modifier::REVERSED)));
    assert!(reversed, "planned objects still stand out");
}

#[test]
fn keys_only_act_where_they_make_sense() {
    use crate::tui::keys::command_for;
    use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
    let key = |c: char| KeyEvent::from(KeyCode::Char(c));
    let ctrl_c = KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL);
    // Under the help overlay the question cannot be answered; Esc and q still work.
    let mut app = prepared();
    press(&mut app, Command::Help);
    assert_eq!(command_for(&app, key('y')), None);
    assert_eq!(command_for(&app, KeyEvent::from(KeyCode::Esc)), Some(Command::Close));
    press(&mut app, Command::Close);
    assert_eq!(command_for(&app, key('y')), Some(Command::Yes));
    // While an answer is being taken in, nothing can be undone or answered again.
    update(&mut app, Action::Command(Command::Yes));
    assert!(matches!(app.phase, Phase::Thinking(_)));
    assert_eq!((command_for(&app, key('u')), command_for(&app, key('n'))), (None, None));
    // Accepting twice sends the plan once; during the robot's work q asks, Ctrl-C quits at once.
    let mut app = stopped();
    assert_eq!(update(&mut app, Action::Command(Command::Accept)).len(), 1);
    assert!(update(&mut app, Action::Command(Command::Accept)).is_empty());
    press(&mut app, Command::Quit);
    assert!(app.confirm_quit && !app.quit);
    let c = command_for(&app, ctrl_c).unwrap();
    press(&mut app, c);
    assert!(app.quit);
    // A robot that finishes while the question is open clears it.
    let mut app = stopped();
    press(&mut app, Command::Accept);
    press(&mut app, Command::Quit);
    update(&mut app, Action::RobotFinished(Ok(())));
    assert!(!app.confirm_quit && app.phase == Phase::Done);
}

#[test]
fn objects_that_do_not_fit_are_flagged_on_the_map_even_at_80x24() {
    let mut app = stopped();
    let melon = app.catalog.id("watermelon").unwrap();
    app.plan.as_mut().unwrap().unplaced.push(melon);
    let theme = Theme::builtin("default").unwrap();
    for size in SIZES {
        let t = render(&app, &theme, size);
        let (x, y) = find(t.backend().buffer(), "⚠ did not fit: watermelon")
            .unwrap_or_else(|| panic!("{size:?}:\n{}", t.backend()));
        assert_eq!(t.backend().buffer()[(x, y)].fg, theme.error, "{size:?}");
        assert!(
            find(t.backend().buffer(), "✗ watermelon: did not fit").is_some(),
            "{size:?}: the plan list says so too"
        );
    }
}
