//! Headless snapshots of every panel and state at 80×24 and 120×40, and of the household
//! fridges' maps up to 200×60 (ratatui's TestBackend and insta; the `.snap` files are committed
//! and CI only compares), plus cell checks where colour or style carries meaning.

use std::time::Duration;

use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::style::{Color, Modifier};

use super::draw;
use crate::bridge::link::{Outcome, Progress};
use crate::dataset::format::parse;
use crate::fridge::Home;
use crate::learner::LearnerConfig;
use crate::reasoner::embedded::Embedded;
use crate::tui::app::{Action, App, Effect, Phase, PlanView, update};
use crate::tui::command::{Choice, Command};
use crate::tui::robot::Control;
use crate::tui::theme::Theme;
use crate::tui::{Worker, settle};
use crate::world::World;

const SIZES: [(u16, u16); 2] = [(80, 24), (120, 40)];

fn bundled_cases() -> Vec<crate::dataset::Case> {
    parse("bundled", include_str!("../../../assets/benchmark-seed1.json"), Home::paper()).unwrap()
}

pub(in crate::tui) fn bundled_case() -> crate::dataset::Case {
    bundled_cases().swap_remove(0)
}

pub(in crate::tui) fn new_app() -> App {
    app_for(bundled_case())
}

pub(in crate::tui) fn app_for(case: crate::dataset::Case) -> App {
    let home = Home::paper();
    let world = World::from_state(home, &case.scenarios[0].initial).unwrap();
    App::new(case, 0, home, world)
}

/// Runs effects the way the console's worker does, and feeds their results back.
pub(in crate::tui) fn run(app: &mut App, effects: Vec<Effect>) {
    let worker = Worker::new(
        Embedded::default().into(),
        LearnerConfig::default(),
        app.home,
        app.case.clone(),
        app.scenario,
        Duration::ZERO,
    );
    futures::executor::block_on(settle(app, &worker, effects));
}

pub(in crate::tui) fn prepared() -> App {
    prepare(new_app())
}

fn prepare(mut app: App) -> App {
    run(&mut app, vec![Effect::Prepare]);
    assert!(matches!(app.phase, Phase::Asking(_)), "{:?}", app.phase);
    app
}

pub(in crate::tui) fn press(app: &mut App, c: Command) {
    let effects = update(app, Action::Command(c));
    run(app, effects);
}

/// Answers yes until the engine stops; the plan is then on the map.
pub(in crate::tui) fn stopped() -> App {
    let app = futures::executor::block_on(crate::bench::console::plan_shown(bundled_case(), Home::paper())).unwrap();
    assert!(matches!(app.phase, Phase::PlanShown(_)), "{:?}", app.phase);
    app
}

/// The robot places everything sent and says the plan is done.
pub(in crate::tui) fn finish(app: &mut App) {
    for i in 0..app.robot.sent.len() {
        update(app, Action::Robot(Progress::Placed(i)));
    }
    update(app, Action::Robot(Progress::Finished(Outcome::Done)));
}

pub(in crate::tui) fn render(app: &App, theme: &Theme, (w, h): (u16, u16)) -> Terminal<TestBackend> {
    let mut terminal = Terminal::new(TestBackend::new(w, h)).unwrap();
    terminal
        .draw(|f| {
            draw(f, app, theme);
        })
        .unwrap();
    terminal
}

pub(in crate::tui) fn snapshot(name: &str, app: &App) {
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

/// An answer the engine thought unlikely is pointed out, with the way to take it back; an
/// expected one is not. (The first bundled case whose first question's answer the engine is
/// nearly sure of.)
#[test]
fn an_unexpected_answer_is_pointed_out_with_the_way_to_take_it_back() {
    let note = |app: &App| app.log.iter().any(|l| l.contains("chance: if it was a slip, u takes it back"));
    let p_first = |app: &App| match app.phase {
        Phase::Asking(q) => app.session.as_ref().map(|s| s.p_yes(q)),
        _ => None,
    };
    let case = bundled_cases()
        .into_iter()
        .find(|case| {
            let mut app = app_for(case.clone());
            run(&mut app, vec![Effect::Prepare]);
            p_first(&app).is_some_and(|p| !(0.1..=0.9).contains(&p))
        })
        .expect("some bundled case starts with a question whose answer is nearly sure");
    for (command, surprising) in [(Command::Yes, true), (Command::No, false)] {
        let mut app = prepare(app_for(case.clone()));
        let yes_is_unlikely = p_first(&app).unwrap() < 0.1;
        press(&mut app, command);
        assert_eq!(note(&app), surprising == yes_is_unlikely, "case {}, {:?}: {:?}", case.id, command, app.log);
    }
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
        let log_start = rows(&a).iter().position(|r| r.starts_with("┌ ▸ Log")).unwrap();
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

/// A session of `case`'s first scenario prepared on the LLM back end against `server`.
async fn prepared_on(
    server: &crate::llm::fault::FaultServer,
    app: &App,
    case: &crate::dataset::Case,
) -> crate::learner::Session {
    let config = crate::llm::LlmConfig { url: server.url(), cache_dir: None, ..crate::llm::LlmConfig::default() };
    let reasoner =
        crate::reasoner::llm::LlmReasoner::new(config, crate::reasoner::embedded::EmbeddedConfig::default()).unwrap();
    let ctx =
        crate::reasoner::Context { home: app.home, demonstrations: &case.demonstrations, scenario: &case.scenarios[0] };
    crate::learner::Session::prepare(&reasoner, ctx, LearnerConfig::default()).await.unwrap()
}

/// A session over the truth and a candidate the rule language cannot say, from a scripted model
/// on loopback that plans everything onto the left of the top shelf for the words, judges only
/// such a plan good for them, and asks one question that favours the words.
fn with_free_text() -> App {
    use crate::llm::fault::{FaultServer, Reply};
    use crate::reasoner::Role;

    let mut app = new_app();
    let case = bundled_case();
    let home = app.home;
    let truth = crate::preference::text::render(home, &case.ground_truth(home).unwrap());
    let objects: Vec<String> =
        case.scenarios[0].objects_to_put_away.iter().map(|o| app.home.name(*o).to_string()).collect();
    let words = "Whatever I buy goes where my grandmother kept it.";
    let session = tokio::runtime::Runtime::new().unwrap().block_on(async {
        let server = FaultServer::respond_with(move |req| {
            let json = |v: serde_json::Value| Reply::text(v.to_string());
            let reply = match req.role() {
                Some(Role::Propose) => json(serde_json::json!({ "preferences": [truth, words] })),
                Some(Role::Plan) => json(serde_json::json!({ "placements": objects.iter().map(|o| serde_json::json!({"object": o, "location": "left side of top shelf"})).collect::<Vec<_>>() })),
                Some(Role::Score) => {
                    // Good for the words only when every placement is on the left of the top shelf.
                    let placed = req.last_message().split("What the robot did").nth(1).unwrap_or_default();
                    let all_there = placed
                        .lines()
                        .filter(|l| l.starts_with(|c: char| c.is_ascii_digit()))
                        .all(|l| l.ends_with("left side of top shelf"));
                    json(serde_json::json!({ "judgements": vec![if all_there { "yes" } else { "no" }; objects.len()] }))
                }
                Some(Role::Questions) => json(serde_json::json!({ "questions": ["Do you keep things as your grandmother did?"] })),
                Some(Role::Likelihood) if req.last_message().contains("grandmother kept") => {
                    Reply::text("Yes").with_logprobs(&[("Yes", 0.8), ("No", 0.2)])
                }
                Some(Role::Likelihood) => Reply::text("No").with_logprobs(&[("Yes", 0.3), ("No", 0.7)]),
                _ => json(serde_json::json!({ "clauses": [] })),
            };
            reply.into()
        })
        .await;
        prepared_on(&server, &app, &case).await
    });
    let _ = update(&mut app, Action::Prepared(Ok(session)));
    assert!(matches!(app.phase, Phase::Asking(_)), "{:?}", app.phase);
    app
}

#[test]
fn a_free_text_candidate_is_marked() {
    let app = with_free_text();
    snapshot("free_text", &app);
    let theme = Theme::builtin("default").unwrap();
    for size in SIZES {
        let terminal = render(&app, &theme, size);
        let buffer = terminal.backend().buffer();
        let (x, y) = find(buffer, "[text]").expect("the mark is shown");
        // The mark carries the accent colour, so that it stands out from the words after it.
        assert_eq!(buffer[(x, y)].fg, theme.accent().fg.unwrap_or(Color::Reset), "{size:?}");
    }
}

/// A model whose one candidate is in words only its `read` role can restate, and restates as the
/// truth's rules but the last (the engine fills that category): the mark `[read +1]` shows, in
/// the accent colour, and a line under the headline says what the marks mean.
#[test]
fn the_models_candidates_say_what_the_engine_and_the_reader_did() {
    use crate::llm::fault::{FaultServer, Reply};
    use crate::reasoner::Role;

    let mut app = new_app();
    let case = bundled_case();
    let home = app.home;
    let truth = case.ground_truth(home).unwrap();
    let mut clauses: Vec<String> =
        truth.rules().map(|(c, r)| crate::preference::text::render_clause(home, c, &r)).collect();
    clauses.pop();
    let session = tokio::runtime::Runtime::new().unwrap().block_on(async {
        let server = FaultServer::respond_with(move |req| {
            let json = |v: serde_json::Value| Reply::text(v.to_string());
            match req.role() {
                Some(Role::Propose) => json(serde_json::json!({ "preferences": ["Just as I showed you, all of it."] })),
                Some(Role::Read) => json(serde_json::json!({ "clauses": clauses })),
                _ => Reply::status(400, "nothing else is asked"),
            }
            .into()
        })
        .await;
        prepared_on(&server, &app, &case).await
    });
    let _ = update(&mut app, Action::Prepared(Ok(session)));
    snapshot("model_marks", &app);
    let theme = Theme::builtin("default").unwrap();
    for size in SIZES {
        let terminal = render(&app, &theme, size);
        let buffer = terminal.backend().buffer();
        let (x, y) = find(buffer, "[read +1]").unwrap_or_else(|| panic!("the mark is shown at {size:?}"));
        assert_eq!(buffer[(x, y)].fg, theme.accent().fg.unwrap_or(Color::Reset), "{size:?}");
    }
    let terminal = render(&app, &theme, SIZES[1]);
    assert!(find(terminal.backend().buffer(), "[read] restated by the model · [+N] N categories").is_some());
}

/// A model that answers only prose: the engine's candidates stand in, and the candidates panel
/// says so first, in the error colour, at every size.
#[test]
fn the_engine_standing_in_for_the_model_is_a_banner() {
    use crate::llm::fault::{FaultServer, Reply};

    let mut app = new_app();
    let case = bundled_case();
    let session = tokio::runtime::Runtime::new().unwrap().block_on(async {
        let server = FaultServer::respond_with(|_| Reply::text("A tidy fridge, I would say.").into()).await;
        prepared_on(&server, &app, &case).await
    });
    assert!(session.provenance().fell_back());
    let _ = update(&mut app, Action::Prepared(Ok(session)));
    // The log says it too, and so the line-by-line console prints it.
    assert!(app.log.iter().any(|l| l.contains("the ENGINE STOOD IN for the model")), "{:?}", app.log);
    let theme = Theme::builtin("default").unwrap();
    for size in SIZES {
        let terminal = render(&app, &theme, size);
        let buffer = terminal.backend().buffer();
        let (x, y) = find(buffer, "⚠ the engine stood").expect("the banner is shown");
        assert_eq!(buffer[(x, y)].fg, theme.error().fg.unwrap_or(Color::Reset), "{size:?}");
    }
}

#[test]
fn plan_shown() {
    snapshot("plan_shown", &stopped());
}

#[test]
fn executing_and_done() {
    let mut app = stopped();
    press(&mut app, Command::Accept);
    assert!(matches!(app.phase, Phase::Executing));
    update(&mut app, Action::Robot(Progress::Placed(0)));
    update(&mut app, Action::Robot(Progress::Placed(1)));
    snapshot("executing", &app);
    // In the bundled set, a case comes after this one: the panel offers it.
    let all = parse("bundled", include_str!("../../../assets/benchmark-seed1.json"), Home::paper()).unwrap();
    app.series = crate::tui::series::Series::new(crate::tui::series::Source::Bundled, all, 0);
    finish(&mut app);
    assert_eq!(app.phase, Phase::Done);
    snapshot("done", &app);
}

/// The key press that means `label` in the console's table.
fn key_of(label: &str) -> crossterm::event::KeyEvent {
    use crate::tui::keys::{CTRL_C, KEYS};
    use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
    match KEYS.iter().find(|b| b.label == label).map(|b| b.key) {
        Some(CTRL_C) => KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL),
        Some(code) => KeyEvent::from(code),
        None => panic!("no key {label}"),
    }
}

/// The four phases an operator meets: a question waits, the plan is ready, the robot works,
/// the plan is done (with a case after it).
fn phases() -> Vec<(&'static str, App)> {
    let plan = stopped();
    let mut working = plan.clone();
    press(&mut working, Command::Accept);
    update(&mut working, Action::Robot(Progress::Placed(0)));
    let mut done = working.clone();
    let all = parse("bundled", include_str!("../../../assets/benchmark-seed1.json"), Home::paper()).unwrap();
    done.series = crate::tui::series::Series::new(crate::tui::series::Source::Bundled, all, 0);
    finish(&mut done);
    assert_eq!((&working.phase, &done.phase), (&Phase::Executing, &Phase::Done));
    vec![("asking", prepared()), ("plan_ready", plan), ("robot_working", working), ("done", done)]
}

/// Help tells the truth: in each phase it lists each key once, under its group, and marks as
/// acting now exactly the keys that act on the screen under it once help is closed (help's own
/// keys, the view's, act with help open); what it says is a snapshot per phase.
#[test]
fn help_at_each_phase_marks_what_acts_on_the_screen_under_it() {
    use crate::tui::keys::{Group, command_for, help};
    let theme = Theme::builtin("default").unwrap();
    let expected_now: [(&str, &[&str]); 4] =
        [("asking", &["y", "n", "s"]), ("plan_ready", &["u", "a"]), ("robot_working", &["e", "c"]), ("done", &["n"])];
    for ((name, under), (phase, keys_now)) in phases().into_iter().zip(expected_now) {
        assert_eq!(name, phase);
        // Help judges the keys against the screen last drawn, as the console's loop draws it.
        for size in SIZES {
            let mut app = under.clone();
            drawn(&mut app, &theme, size);
            press(&mut app, Command::Help);
            let shown = render(&app, &theme, size);
            insta::assert_snapshot!(format!("help_{name}_{}x{}", size.0, size.1), shown.backend());
        }
        let mut app = under.clone();
        press(&mut app, Command::Help);
        let sections = help(&app);
        let rows: Vec<_> = sections.iter().flat_map(|(_, rows)| rows).collect();
        let mut labels: Vec<&str> = rows.iter().flat_map(|r| r.keys.iter().map(|k| k.label)).collect();
        labels.sort();
        let count = labels.len();
        labels.dedup();
        assert_eq!(labels.len(), count, "{name}: each key once: {labels:?}");
        for (group, rows) in &sections {
            for r in rows {
                let judged = if *group == Group::View { &app } else { &under };
                for k in &r.keys {
                    let acts = command_for(judged, key_of(k.label)) == Some(k.command);
                    assert_eq!(k.now, acts, "{name}: {} ({}) is marked {}", k.label, r.does, k.now);
                }
            }
        }
        for key in keys_now {
            assert!(rows.iter().any(|r| r.keys.iter().any(|k| k.label == *key && k.now)), "{name}: {key} acts now");
        }
        // On screen: each key's line says "(not now)" exactly when none of its keys acts now,
        // and names the keys that do not where another does.
        for size in SIZES {
            let screen = text_rows(render(&app, &theme, size).backend().buffer()).join("\n");
            for r in &rows {
                let line = format!(" {:>7}  {}", r.label(), r.does);
                let at = screen.find(&line).unwrap_or_else(|| panic!("{name} {size:?}: {line}\n{screen}"));
                let rest = &screen[at + line.len()..];
                let marked = rest.lines().next().is_some_and(|l| l.trim_start().starts_with("(not now)"));
                assert_eq!(marked, !r.now(), "{name} {size:?}: {line}");
                assert!(rest.starts_with(&r.mark()), "{name} {size:?}: {line}{}", r.mark());
            }
        }
    }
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

/// Below 80×24 the screen is one status line (the robot's state, the keys that still act) and
/// every key but `e`, `q` and Ctrl-C is dropped: nothing acts on a screen the operator cannot
/// see (at 40×10 `a` used to send the plan and `y` to answer). The keys come back at 80×24.
#[test]
fn a_terminal_too_small_drops_every_key_but_e_q_and_ctrl_c() {
    use crate::tui::keys::{KEYS, command_for};
    use crossterm::event::{KeyCode, KeyEvent};
    let theme = Theme::builtin("default").unwrap();
    let mut quitting = stopped();
    press(&mut quitting, Command::Accept);
    press(&mut quitting, Command::Quit);
    let states = phases().into_iter().chain([("quit_box", quitting)]);
    for (name, seen) in states {
        let mut app = seen.clone();
        update(&mut app, Action::Drawn { width: 40, height: 10, panes: Default::default() });
        assert!(app.cramped, "{name}");
        let mut all: Vec<KeyEvent> = KEYS.iter().map(|b| key_of(b.label)).collect();
        all.extend("bdfghijkmtvwxz1 ".chars().map(|c| KeyEvent::from(KeyCode::Char(c))));
        for k in all {
            let (small, large) = (command_for(&app, k), command_for(&seen, k));
            let kept = ['e', 'q'].map(|c| KeyEvent::from(KeyCode::Char(c))).contains(&k) || key_of("Ctrl-C") == k;
            assert_eq!(small, if kept { large } else { None }, "{name}: {k:?}");
        }
        // The status: the robot's state first, then the keys that act, the e-stop among them
        // whenever the robot works.
        let screen = text_rows(render(&app, &theme, (40, 10)).backend().buffer());
        let status: String = screen.iter().take_while(|l| !l.trim().is_empty()).cloned().collect();
        let robot_works = matches!(app.phase, Phase::Executing);
        assert_eq!(status.contains("e = E-STOP") || status.contains("e = e-stop"), robot_works, "{name}: {screen:?}");
        let robot = ["robot idle", "robot working", "robot done"];
        assert!(robot.iter().any(|r| screen[0].contains(r)), "{name}: the robot's state: {screen:?}");
        insta::assert_snapshot!(format!("too_small_{name}_40x10"), render(&app, &theme, (40, 10)).backend());
        update(&mut app, Action::Drawn { width: 80, height: 24, panes: Default::default() });
        assert!(KEYS.iter().all(|b| command_for(&app, key_of(b.label)) == command_for(&seen, key_of(b.label))));
    }
    // At 40×10 `a` no longer sends the plan, nor `y` answers.
    let mut app = stopped();
    update(&mut app, Action::Drawn { width: 40, height: 10, panes: Default::default() });
    assert_eq!(command_for(&app, key_of("a")), None);
    let mut app = prepared();
    update(&mut app, Action::Drawn { width: 40, height: 10, panes: Default::default() });
    assert_eq!(command_for(&app, key_of("y")), None);
}

#[test]
fn too_small_says_so_at_any_size_without_panicking() {
    let mut app = prepared();
    let theme = Theme::builtin("default").unwrap();
    update(&mut app, Action::Drawn { width: 60, height: 20, panes: Default::default() });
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
    let name = app.home.name(first.object).to_string();
    let colour = theme.category(app.home.category(first.object)).fg.unwrap();
    let cell = |app: &App| {
        let t = render(app, &theme, (120, 40));
        let buf = t.backend().buffer().clone();
        // The name on the map (left panel), not in the plan list.
        let rows = text_rows(&buf);
        let map_start = rows.iter().position(|r| r.contains(" Shelf map")).unwrap();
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
    update(&mut app, Action::Robot(Progress::Placed(0)));
    let placed = cell(&app);
    assert!(placed.modifier.contains(Modifier::UNDERLINED) && !placed.modifier.contains(Modifier::REVERSED));
}

#[test]
fn the_monochrome_theme_uses_no_colour_but_keeps_the_glyphs_and_modifiers() {
    let theme = Theme::builtin("mono").unwrap();
    let (asking, stopped) = (render(&prepared(), &theme, (120, 40)), render(&stopped(), &theme, (120, 40)));
    for buf in [asking.backend().buffer(), stopped.backend().buffer()] {
        for y in 0..buf.area.height {
            for x in 0..buf.area.width {
                assert!(matches!(buf[(x, y)].fg, Color::Reset), "colour at {x},{y}");
            }
        }
    }
    let buf = asking.backend().buffer();
    assert!(find(buf, "▶").is_some() && find(buf, "%").is_some(), "the posterior bars keep their glyphs");
    let buf = stopped.backend().buffer();
    let reversed =
        (0..buf.area.height).any(|y| (0..buf.area.width).any(|x| buf[(x, y)].modifier.contains(Modifier::REVERSED)));
    assert!(reversed, "planned objects still stand out");
}

/// A box stays until the operator answers it: the quit box outlives the robot's plan (and its
/// `n` keeps the console, with a case after this one), an error stays when an answer comes
/// back, a second error joins the first instead of replacing it, and Esc closes only the box
/// on top (help), never an error hidden under it.
#[test]
fn boxes_stay_until_the_operator_answers_them() {
    use crate::tui::keys::command_for;
    use crossterm::event::{KeyCode, KeyEvent};
    let theme = Theme::builtin("default").unwrap();
    let (_, mut app) = phases().swap_remove(2);
    assert!(app.upcoming().is_none() && app.phase == Phase::Executing);
    let all = parse("bundled", include_str!("../../../assets/benchmark-seed1.json"), Home::paper()).unwrap();
    app.series = crate::tui::series::Series::new(crate::tui::series::Source::Bundled, all, 0);
    press(&mut app, Command::Quit);
    finish(&mut app);
    assert!(app.asking_to_quit() && app.upcoming().is_some(), "{:?}", app.phase);
    for size in SIZES {
        let screen = text_rows(render(&app, &theme, size).backend().buffer()).join("\n");
        assert!(screen.contains("The robot's plan has ended with 6 of 6 placed"), "{size:?}:\n{screen}");
        assert!(screen.contains("[y/q] quit now  [n/Esc] keep working"), "{size:?}:\n{screen}");
    }
    let n = command_for(&app, KeyEvent::from(KeyCode::Char('n'))).unwrap();
    press(&mut app, n);
    assert_eq!((app.case.id.as_str(), &app.phase, app.leaving), ("0", &Phase::Done, None));
    assert_eq!(app.log.last().map(String::as_str), Some("not quitting"), "nothing runs to carry on");

    // An error that came while the engine took an answer in is still there once it is in.
    let mut app = prepared();
    let effects = update(&mut app, Action::Command(Command::No));
    update(&mut app, Action::RobotControlled(Control::Reset, Err("bridge gone".into())));
    run(&mut app, effects);
    assert!(matches!(app.phase, Phase::Asking(_)) && app.asked() == 1, "{:?}", app.phase);
    assert!(app.error.as_deref().is_some_and(|e| e.contains("bridge gone")), "{:?}", app.error);
    // A second error joins it, each on its own line of the box.
    update(&mut app, Action::WorkFailed("the task died".into()));
    let screen = text_rows(render(&app, &theme, (80, 24)).backend().buffer()).join("\n");
    assert!(screen.contains("✗ robot: resetting the emergency stop: bridge gone"), "{screen}");
    assert!(screen.contains("✗ background work: the task died"), "{screen}");
    // Help over the error: Esc closes help, and the error shows until Esc again.
    press(&mut app, Command::Help);
    let esc = |app: &App| command_for(app, KeyEvent::from(KeyCode::Esc)).unwrap();
    let close = esc(&app);
    press(&mut app, close);
    assert!(!app.help && app.error.is_some());
    let screen = text_rows(render(&app, &theme, (80, 24)).backend().buffer()).join("\n");
    assert!(screen.contains("✗ background work: the task died"), "{screen}");
    let close = esc(&app);
    press(&mut app, close);
    assert!(app.error.is_none());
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
    // While an answer is being taken in, the next one is queued, and only that can be undone.
    update(&mut app, Action::Command(Command::Yes));
    assert!(matches!(app.phase, Phase::Thinking(_)));
    assert_eq!((command_for(&app, key('u')), command_for(&app, key('n'))), (None, Some(Command::No)));
    update(&mut app, Action::Command(Command::No));
    assert_eq!(command_for(&app, key('u')), Some(Command::Undo));
    update(&mut app, Action::Command(Command::Undo));
    assert!(app.ahead.is_empty() && app.asked() == 1);
    // Accepting twice sends the plan once; during the robot's work q and Ctrl-C ask what becomes
    // of it, and Ctrl-C again stops the robot before quitting.
    let mut app = stopped();
    assert_eq!(update(&mut app, Action::Command(Command::Accept)).len(), 1);
    assert!(update(&mut app, Action::Command(Command::Accept)).is_empty());
    press(&mut app, Command::Quit);
    assert!(app.asking_to_quit() && !app.quit);
    let c = command_for(&app, ctrl_c).unwrap();
    let effects = update(&mut app, Action::Command(c));
    assert!(matches!(effects.as_slice(), [Effect::Robot(Control::Estop)]), "{effects:?}");
    assert!(!app.quit && app.interrupted, "it waits for the robot to stop");
    update(&mut app, Action::Robot(Progress::Finished(Outcome::Estopped { during: None })));
    assert!(app.quit);
    // A robot that finishes while the box is open leaves it open: its `n` keeps the console,
    // and does not start the next case.
    let mut app = stopped();
    press(&mut app, Command::Accept);
    press(&mut app, Command::Quit);
    finish(&mut app);
    assert!(app.asking_to_quit() && app.phase == Phase::Done);
    assert_eq!(command_for(&app, key('n')), Some(Command::KeepWorking));
    assert_eq!(command_for(&app, key('y')), Some(Command::QuitNow));
    assert_eq!(command_for(&app, key('c')), None, "nothing runs to cancel");
}

#[test]
fn objects_that_do_not_fit_are_flagged_on_the_map_even_at_80x24() {
    let mut app = stopped();
    let melon = app.home.id("watermelon").unwrap();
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

/// The rows of the panel whose top border holds `title`, inside its borders.
fn panel_rows(buf: &Buffer, title: &str) -> Vec<String> {
    let rows = text_rows(buf);
    let Some((top, x0)) = rows.iter().enumerate().find_map(|(y, r)| {
        let chars: Vec<char> = r.chars().collect();
        // The focused pane's title starts with its mark.
        [format!("┌ {title}"), format!("┌ ▸ {title}")].into_iter().find_map(|t| {
            let t: Vec<char> = t.chars().collect();
            (0..chars.len().saturating_sub(t.len() - 1)).find(|&x| chars[x..x + t.len()] == t[..]).map(|x| (y, x))
        })
    }) else {
        return Vec::new();
    };
    let chars = |y: usize| rows[y].chars().collect::<Vec<char>>();
    let x1 = (x0 + 1..chars(top).len()).find(|&x| chars(top)[x] == '┐').unwrap_or(chars(top).len());
    (top + 1..rows.len()).take_while(|&y| chars(y)[x0] == '│').map(|y| chars(y)[x0 + 1..x1].iter().collect()).collect()
}

/// Every state the console can be in while it asks, for a few cases and ways of answering.
fn asking_states() -> Vec<App> {
    let cases = parse("bundled", include_str!("../../../assets/benchmark-seed1.json"), Home::paper()).unwrap();
    let mut states = Vec::new();
    for case in cases.into_iter().take(12) {
        for answers in [[Command::Yes; 3], [Command::No; 3], [Command::No, Command::Yes, Command::No]] {
            let home = Home::paper();
            let world = World::from_state(home, &case.scenarios[0].initial).unwrap();
            let mut app = App::new(case.clone(), 0, home, world);
            run(&mut app, vec![Effect::Prepare]);
            for a in answers {
                if !matches!(app.phase, Phase::Asking(_)) {
                    break;
                }
                states.push(app.clone());
                press(&mut app, a);
            }
        }
    }
    states
}

#[test]
fn two_different_candidates_never_look_alike() {
    let theme = Theme::builtin("default").unwrap();
    let mut checked = 0;
    for app in asking_states() {
        for size in SIZES {
            let t = render(&app, &theme, size);
            let mut seen: Vec<String> = Vec::new();
            for row in panel_rows(t.backend().buffer(), "Candidates") {
                if !row.starts_with(' ') {
                    seen.clear(); // a category's heading: its candidates follow
                } else if let Some((_, text)) = row.split_once("% ") {
                    let text = text.trim_end().to_string();
                    assert!(
                        !seen.contains(&text),
                        "case {} at {size:?}: {text:?} twice:\n{}",
                        app.case.id,
                        t.backend()
                    );
                    seen.push(text);
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 100, "{checked} candidate rows checked");
}

#[test]
fn the_question_and_its_keys_always_show_whole_at_80x24() {
    let theme = Theme::builtin("default").unwrap();
    let app = prepared();
    let session = app.session.clone().unwrap();
    for q in 0..session.questions.len() {
        let mut app = app.clone();
        app.phase = Phase::Asking(q);
        let t = render(&app, &theme, (80, 24));
        let shown = panel_rows(t.backend().buffer(), &format!("Question {}", app.asked() + 1)).join(" ");
        let words = |s: &str| s.split_whitespace().map(str::to_string).collect::<Vec<_>>().join(" ");
        let text = &session.questions[q].question.text;
        assert!(words(&shown).contains(&words(text)), "{text:?} is not whole:\n{}", t.backend());
        assert!(shown.contains("[y] yes") && shown.contains("[n] no"), "the keys:\n{}", t.backend());
    }
}

#[test]
fn cut_text_ends_in_a_mark_at_80x24() {
    let theme = Theme::builtin("default").unwrap();
    let app = stopped();
    let t = render(&app, &theme, (80, 24));
    let buf = t.backend().buffer();
    // Each plan row ends with a whole place (its full or short name) or with the mark.
    let places: Vec<String> = app
        .home
        .places()
        .flat_map(|l| [app.home.place_name(l).to_string(), super::short(app.home, l).to_string()])
        .collect();
    for row in panel_rows(buf, "Plan").iter().map(|r| r.trim_end()).filter(|r| r.contains('→')) {
        assert!(places.iter().any(|p| row.ends_with(p.as_str())) || row.ends_with('…'), "{row:?}:\n{}", t.backend());
    }
    // The legend's last line says what planned and placed objects look like, or is marked.
    let map = panel_rows(buf, "Shelf map");
    let last = map.iter().rev().map(|r| r.trim_end()).find(|r| !r.is_empty()).unwrap();
    assert!(last.ends_with("placed") || last.ends_with('…'), "{last:?}:\n{}", t.backend());
    // The log is not cut but wrapped: a line longer than the pane shows from its beginning,
    // and the bottom border says where the view is and that there is more below (PgDn shows
    // the rest).
    let mut app = prepared();
    let long = format!("a long line that cannot fit in the log at this width {}", "and goes on ".repeat(6));
    app.log.push(long.clone());
    drawn(&mut app, &theme, (80, 24));
    let t = drawn(&mut app, &theme, (80, 24));
    let rows = log_rows(&t);
    assert!(!rows.is_empty() && rows.iter().all(|r| !r.ends_with('…')), "{}", t.backend());
    assert!(long.starts_with(rows[0].trim_end()), "{:?}:\n{}", rows[0], t.backend());
    let screen = text_rows(t.backend().buffer());
    let bottom = screen.iter().rev().find(|r| r.starts_with('└')).unwrap();
    assert!(bottom.contains('/') && bottom.contains("↑↓ "), "older lines above, the rest below:\n{}", t.backend());
}

#[test]
fn the_status_line_counts_engine_time_not_the_operators_idle_time() {
    let theme = Theme::builtin("default").unwrap();
    let status = |app: &App| text_rows(render(app, &theme, (120, 40)).backend().buffer()).pop().unwrap();
    let mut app = prepared();
    let before = status(&app);
    // The operator thinks for a long while: ticks pass, the engine does nothing.
    for _ in 0..120 {
        update(&mut app, Action::Tick);
    }
    assert_eq!(status(&app), before);
    assert!(before.contains("engine 0 ms"), "the time says what it measures: {before}");
    update(&mut app, Action::EngineTime(Duration::from_millis(1500)));
    assert!(status(&app).contains("engine 1.5 s"), "{}", status(&app));
}

/// Answers no, then types `keys` as keys while the engine takes that in; returns the work to run.
fn answer_and_type_ahead(app: &mut App, keys: &str) -> Vec<Effect> {
    use crate::tui::keys::command_for;
    use crossterm::event::{KeyCode, KeyEvent};
    let mut effects = update(app, Action::Command(Command::No));
    assert!(matches!(app.phase, Phase::Thinking(_)));
    for c in keys.chars() {
        let command = command_for(app, KeyEvent::from(KeyCode::Char(c))).expect("an answer key works while thinking");
        effects.extend(update(app, Action::Command(command)));
    }
    effects
}

#[test]
fn answers_typed_while_the_engine_works_are_queued_and_applied_in_order() {
    use crate::learner::Answer;
    let mut app = prepared();
    let effects = answer_and_type_ahead(&mut app, "nsn");
    assert_eq!(app.asked(), 1, "typed-ahead answers wait for their questions");
    run(&mut app, effects);
    let answers: Vec<Option<Answer>> = app.transcript.iter().map(|e| e.answer).collect();
    assert_eq!(answers[..4], [Some(Answer::No), Some(Answer::No), None, Some(Answer::No)]);
    assert!(app.log.iter().any(|l| l.starts_with("typed ahead")), "{:?}", app.log);
}

#[test]
fn answers_typed_ahead_past_the_last_question_are_refused_visibly() {
    let mut app = prepared();
    let effects = answer_and_type_ahead(&mut app, &"y".repeat(15));
    run(&mut app, effects);
    assert!(matches!(app.phase, Phase::PlanShown(_)), "{:?}", app.phase);
    let unused = 16 - app.asked();
    let said = format!("{unused} answers typed ahead were not used");
    assert!(app.log.iter().any(|l| l.contains(&said)), "{said:?} not in {:?}", app.log);
}

#[test]
fn quitting_while_the_robot_works_asks_what_becomes_of_it_in_a_box_with_its_own_keys() {
    use crate::tui::keys::command_for;
    use crossterm::event::{KeyCode, KeyEvent};
    let key = |c: char| KeyEvent::from(KeyCode::Char(c));
    let mut app = stopped();
    app.robot.remote = true;
    press(&mut app, Command::Accept);
    update(&mut app, Action::Robot(Progress::Submitted("plan-7".into())));
    let q = command_for(&app, key('q')).unwrap();
    press(&mut app, q);
    assert!(!app.quit);
    // The robot goes on working and logging; the question stays on screen.
    for i in 0..3 {
        update(&mut app, Action::Robot(Progress::Placed(i)));
    }
    update(&mut app, Action::Robot(Progress::Started(3)));
    let theme = Theme::builtin("default").unwrap();
    for size in SIZES {
        let t = render(&app, &theme, size);
        let box_rows = panel_rows(t.backend().buffer(), "Quit while the robot works?").join("\n");
        for choice in ["[c] cancel after this action, then quit", "[e] e-stop now, then quit", "[l] leave it running"] {
            assert!(box_rows.contains(choice), "{choice} at {size:?}:\n{}", t.backend());
        }
        assert!(box_rows.contains("[n/Esc] keep working"), "{size:?}:\n{}", t.backend());
    }
    snapshot("quit_confirm", &app);
    // Only its keys act: s, u, a, q or y do nothing, n and Esc carry on.
    for other in ['s', 'u', 'a', 'q', '?', 'y'] {
        assert_eq!(command_for(&app, key(other)), None, "{other}");
    }
    let n = command_for(&app, key('n')).unwrap();
    press(&mut app, n);
    assert!(app.leaving.is_none() && !app.quit);
    press(&mut app, q);
    let esc = command_for(&app, KeyEvent::from(KeyCode::Esc)).unwrap();
    press(&mut app, esc);
    assert!(app.leaving.is_none() && !app.quit);
    let asked = app.clone();

    // Cancel after this action: the cancel is sent, the placement under way still reaches the
    // journal, and the console quits when the plan has ended.
    let mut app = asked.clone();
    press(&mut app, q);
    let chosen = command_for(&app, key('c')).unwrap();
    let effects = update(&mut app, Action::Command(chosen));
    assert!(matches!(effects.as_slice(), [Effect::Robot(Control::Cancel)]), "{effects:?}");
    assert!(!app.quit);
    assert_eq!(command_for(&app, key('e')), Some(Command::Leave(Choice::Estop)), "e still stops the robot");
    snapshot("quit_waiting", &app);
    let effects = update(&mut app, Action::Robot(Progress::Placed(3)));
    assert!(matches!(effects.as_slice(), [Effect::Journal]), "{effects:?}");
    let effects = update(&mut app, Action::Robot(Progress::Finished(Outcome::Stopped("cancelled".into()))));
    assert!(app.quit && !app.interrupted && app.placed_count() == 4);
    assert!(matches!(effects.as_slice(), [Effect::Journal]), "only the journal, no next plan: {effects:?}");

    // E-stop now: sent at once; the console quits once the robot has stopped.
    let mut app = asked.clone();
    press(&mut app, q);
    let chosen = command_for(&app, key('e')).unwrap();
    let effects = update(&mut app, Action::Command(chosen));
    assert!(matches!(effects.as_slice(), [Effect::Robot(Control::Estop)]), "{effects:?}");
    update(&mut app, Action::RobotControlled(Control::Estop, Ok(())));
    assert!(!app.quit, "the plan has not ended yet");
    update(&mut app, Action::Robot(Progress::Finished(Outcome::Estopped { during: Some(3) })));
    assert!(app.quit && app.robot.estopped);
    // An e-stop that did not reach the robot asks again, and says so.
    let mut app = asked.clone();
    press(&mut app, q);
    press(&mut app, Command::Leave(Choice::Estop));
    update(&mut app, Action::RobotControlled(Control::Estop, Err("bridge gone".into())));
    assert!(app.asking_to_quit() && !app.quit);
    assert!(
        app.error.as_deref().is_some_and(|e| e.contains("bridge gone") && e.contains("own stop")),
        "{:?}",
        app.error
    );

    // Leave it running: the console quits at once and the journal names the plan.
    let mut app = asked.clone();
    press(&mut app, q);
    let chosen = command_for(&app, key('l')).unwrap();
    let effects = update(&mut app, Action::Command(chosen));
    assert!(app.quit && matches!(effects.as_slice(), [Effect::Journal]), "{effects:?}");
    let running = app.robot.running(app.home).unwrap();
    assert_eq!((running.plan.as_str(), running.sent.len()), ("plan-7", app.robot.sent.len()));

    // The simulator dies with the console: leaving it running is not offered.
    let mut app = asked;
    app.robot.remote = false;
    press(&mut app, q);
    assert_eq!(command_for(&app, key('l')), None);
}

#[test]
fn when_no_object_of_the_plan_fits_accepting_is_not_offered() {
    let mut app = stopped();
    let plan = app.plan.as_mut().unwrap();
    plan.unplaced.extend(plan.placements.drain(..).map(|p| p.object));
    let theme = Theme::builtin("default").unwrap();
    for size in SIZES {
        let t = render(&app, &theme, size);
        let screen = format!("{}", t.backend());
        assert!(!screen.contains("[a]") && !screen.contains(" a accept"), "{size:?}:\n{screen}");
        assert!(screen.contains("[u] undo") && screen.contains("no object of the plan fits"), "{size:?}:\n{screen}");
    }
    assert_eq!(crate::tui::keys::prompt(&app), "[u/?/q]", "the line-by-line prompt offers the same");
    let stopped = stopped();
    assert_eq!(crate::tui::keys::prompt(&stopped), "[u/a/?/q]");
}

#[test]
fn a_stop_at_the_question_limit_is_marked_as_a_warning() {
    use crate::learner::StopReason;
    let theme = Theme::builtin("default").unwrap();
    let mut app = stopped();
    let row = |app: &App| {
        let t = render(app, &theme, (120, 40));
        let y = text_rows(t.backend().buffer()).iter().position(|r| r.contains("Stopped after")).unwrap() + 1;
        (text_rows(t.backend().buffer())[y].clone(), t.backend().buffer()[(1, y as u16)].clone())
    };
    let (text, _) = row(&app);
    assert!(text.contains("│✓ confident"), "{text}");
    app.phase = Phase::PlanShown(StopReason::QuestionCap { asked: 10, expected_disadvantage: 0.16 });
    let (text, cell) = row(&app);
    assert!(text.contains("│⚠ question limit reached") && !text.contains('✓'), "{text}");
    assert_eq!(cell.fg, theme.error, "a warning looks like one");
    app.phase = Phase::PlanShown(StopReason::NothingToAsk { expected_disadvantage: 0.16 });
    assert!(row(&app).0.contains("│⚠ no question left"));
}

#[test]
fn a_journal_that_cannot_be_written_is_said_once_and_stays_on_the_status_line() {
    let theme = Theme::builtin("default").unwrap();
    let status = |app: &App| text_rows(render(app, &theme, (80, 24)).backend().buffer()).pop().unwrap();
    let mut app = prepared();
    for _ in 0..3 {
        update(&mut app, Action::JournalFailed("journal /x/j.json: Not a directory".into()));
    }
    assert_eq!(app.log.iter().filter(|l| l.contains("answers are not being saved")).count(), 1);
    assert!(status(&app).contains("⚠ answers not saved"), "{}", status(&app));
    update(&mut app, Action::JournalSaved);
    assert!(!status(&app).contains("not saved") && app.log.last().unwrap().contains("written again"));
}

/// A question about several categories shows its lead and each part on lines of their own.
#[test]
fn a_joined_question_shows_each_part_on_its_own_line() {
    let theme = Theme::builtin("default").unwrap();
    let text = crate::joined::join(
        crate::joined::Join::Any,
        &["Do you put dairy products next to the condiments?".into(), "Do you keep milk apart?".into()],
    );
    let lines: Vec<String> = super::panels::question_lines(&text, &theme)
        .iter()
        .map(|l| l.spans.iter().map(|s| s.content.to_string()).collect())
        .collect();
    assert_eq!(
        lines,
        [
            "Is at least one of these so?",
            "(1) Do you put dairy products next to the condiments?",
            "(2) Do you keep milk apart?"
        ]
    );
}

#[test]
fn cancel_is_offered_only_while_the_engine_works() {
    let mut app = prepared();
    assert_eq!(crate::tui::keys::command_for(&app, key('c')), None, "a question waits: nothing to cancel");
    update(&mut app, Action::Command(Command::Yes));
    assert_eq!(crate::tui::keys::command_for(&app, key('c')), Some(Command::Cancel));
}

pub(in crate::tui) fn key(c: char) -> crossterm::event::KeyEvent {
    crossterm::event::KeyEvent::new(crossterm::event::KeyCode::Char(c), crossterm::event::KeyModifiers::NONE)
}

/// Accepted, and the robot has placed the plan's first `n` objects.
fn placing(n: usize) -> App {
    let mut app = stopped();
    press(&mut app, Command::Accept);
    for i in 0..n {
        update(&mut app, Action::Robot(Progress::Started(i)));
        update(&mut app, Action::Robot(Progress::Placed(i)));
    }
    app
}

#[test]
fn a_failed_action_offers_retry_replan_and_skip_and_each_does_what_it_says() {
    use crate::bridge::Failure;
    use crate::tui::command::RobotCommand;
    use crate::tui::keys::command_for;
    let mut app = placing(1);
    update(&mut app, Action::Robot(Progress::Started(1)));
    let second = app.robot.sent[1].object;
    let why = Failure::new("grasp-failed", "the gripper closed on nothing: it is still on the counter");
    update(&mut app, Action::Robot(Progress::Finished(Outcome::Failed { index: 1, failure: why })));
    assert!(matches!(app.phase, Phase::ActionFailed { object, .. } if object == second), "{:?}", app.phase);
    for (k, c) in [('r', RobotCommand::Retry), ('p', RobotCommand::Replan), ('s', RobotCommand::Skip)] {
        assert_eq!(command_for(&app, key(k)), Some(Command::Robot(c)));
    }
    snapshot("action_failed", &app);
    // Retry: the failed object and the rest go again, as a new plan (its attempt counts up).
    let mut retried = app.clone();
    let effects = update(&mut retried, Action::Command(Command::Robot(RobotCommand::Retry)));
    let [Effect::Execute { send, attempt, expected }] = effects.as_slice() else { panic!("{effects:?}") };
    assert_eq!((send[0].object, *attempt), (second, 2));
    assert!(expected.counter.contains(&second) && !expected.counter.contains(&app.robot.placed[0].object));
    // Skip: the object stays on the counter and the rest goes.
    let mut skipped = app.clone();
    let effects = update(&mut skipped, Action::Command(Command::Robot(RobotCommand::Skip)));
    let [Effect::Execute { send, .. }] = effects.as_slice() else { panic!("{effects:?}") };
    assert!(send.iter().all(|p| p.object != second) && skipped.robot.skipped == vec![second]);
    // Replan: the rest, the failed object with it, from the world as the robot sees it.
    let effects = update(&mut app, Action::Command(Command::Robot(RobotCommand::Replan)));
    let [Effect::Replan { remaining, .. }] = effects.as_slice() else { panic!("{effects:?}") };
    assert_eq!(remaining[0], second);
    assert_eq!(app.phase, Phase::Replanning);
}

#[test]
fn the_emergency_stop_needs_no_confirmation_and_waits_for_its_reset() {
    use crate::tui::command::RobotCommand;
    use crate::tui::keys::command_for;
    use crate::tui::robot::Control;
    let mut app = placing(1);
    update(&mut app, Action::Robot(Progress::Started(1)));
    let effects = update(&mut app, Action::Command(Command::Robot(RobotCommand::Estop)));
    assert!(matches!(effects.as_slice(), [Effect::Robot(Control::Estop)]), "{effects:?}");
    update(&mut app, Action::RobotControlled(Control::Estop, Ok(())));
    update(&mut app, Action::Robot(Progress::Placed(1)));
    update(&mut app, Action::Robot(Progress::Finished(Outcome::Stopped("estop".into()))));
    assert_eq!((app.phase.clone(), app.robot.estopped, app.placed_count()), (Phase::Halted, true, 2));
    assert_eq!(command_for(&app, key('a')), None, "nothing is sent while stopped");
    assert_eq!(command_for(&app, key('o')), Some(Command::Robot(RobotCommand::Reset)));
    snapshot("estopped", &app);
    let effects = update(&mut app, Action::Command(Command::Robot(RobotCommand::Reset)));
    assert!(matches!(effects.as_slice(), [Effect::Robot(Control::Reset)]), "{effects:?}");
    update(&mut app, Action::RobotControlled(Control::Reset, Ok(())));
    assert_eq!(command_for(&app, key('a')), Some(Command::Robot(RobotCommand::Continue)));
    let effects = update(&mut app, Action::Command(Command::Robot(RobotCommand::Continue)));
    let [Effect::Execute { send, .. }] = effects.as_slice() else { panic!("{effects:?}") };
    assert_eq!(send.len(), app.plan.as_ref().unwrap().placements.len() - 2, "the placed ones are not sent again");
}

#[test]
fn a_changed_fridge_replans_the_rest_and_says_what_changed() {
    let mut app = placing(2);
    let gone = app.world.placed[0].object;
    let change =
        format!("removed {} from the {}", app.home.name(gone), app.home.place_name(app.world.placed[0].location));
    update(&mut app, Action::Robot(Progress::Changed(vec![change.clone()])));
    let effects = update(&mut app, Action::Robot(Progress::Finished(Outcome::Changed)));
    let [Effect::Replan { remaining, .. }] = effects.as_slice() else { panic!("{effects:?}") };
    // The rest, what did not fit, and what the robot placed (planned again if it is back on the
    // counter).
    let plan = app.plan.as_ref().unwrap();
    assert_eq!(remaining.len(), app.rest().len() + plan.unplaced.len() + app.placed_count());
    // The robot's world: the person took the object out; the rest goes in reverse order.
    let mut seen = app.expected();
    seen.placed.retain(|p| p.object != gone);
    let mut rest = app.rest().to_vec();
    rest.reverse();
    let effects =
        update(&mut app, Action::Replanned(Ok((seen, PlanView { placements: rest.clone(), ..PlanView::default() }))));
    let [Effect::Execute { send, .. }, Effect::Journal] = effects.as_slice() else { panic!("{effects:?}") };
    assert_eq!(send, &rest);
    assert!(app.world.placed.iter().all(|p| p.object != gone), "the map shows the fridge as observed");
    update(&mut app, Action::Robot(Progress::Started(0)));
    assert!(app.log.iter().any(|l| l.contains(&change)), "{:?}", app.log);
    assert!(app.log.iter().any(|l| l.starts_with("replanned: ")), "{:?}", app.log);
    snapshot("replanned", &app);
}

#[test]
fn an_object_the_robot_placed_that_a_person_put_back_on_the_counter_is_planned_again() {
    let mut app = placing(2);
    let back = app.robot.placed[0];
    update(&mut app, Action::Robot(Progress::Changed(vec!["moved it back to the counter".into()])));
    let effects = update(&mut app, Action::Robot(Progress::Finished(Outcome::Changed)));
    let [Effect::Replan { remaining, .. }] = effects.as_slice() else { panic!("{effects:?}") };
    assert!(remaining.contains(&back.object), "{remaining:?}");
    // The robot sees it on the counter; the new plan puts it away again, with the rest.
    let mut seen = app.expected();
    seen.placed.retain(|p| p.object != back.object);
    seen.counter.push(back.object);
    let mut again = app.rest().to_vec();
    again.push(back);
    let effects =
        update(&mut app, Action::Replanned(Ok((seen, PlanView { placements: again.clone(), ..PlanView::default() }))));
    let [Effect::Execute { send, expected, .. }, Effect::Journal] = effects.as_slice() else { panic!("{effects:?}") };
    assert_eq!(send, &again);
    assert!(expected.counter.contains(&back.object), "the console expects it on the counter");
    assert_eq!(app.placed_count(), 1, "it is no longer counted as placed");
    let said = format!("back on the counter, so planned again: {}", app.home.name(back.object));
    assert!(app.log.iter().any(|l| l.contains(&said)), "{:?}", app.log);
    // Placed again, it counts again.
    update(&mut app, Action::Robot(Progress::Placed(send.len() - 1)));
    assert!(app.robot.placed.iter().any(|p| p.object == back.object));
}

#[test]
fn the_shelf_map_draws_any_layout_a_row_per_floor_highest_first() {
    use crate::world::{Placement, Rect};
    let home = crate::tui::places::testing::home();
    let theme = Theme::builtin("mono").unwrap();
    let melon = home.id("watermelon").unwrap();
    let (crisper, bin) = (home.layout.find("crisper").unwrap(), home.layout.find("door bin").unwrap());
    let placed = Placement { object: melon, location: crisper, rect: Rect { x: 0.0, y: 0.0, w: 0.3, h: 0.25 } };
    let lines = super::shelf::shelves(home, &[(placed, theme.text())], Some(bin), 24, false, &theme);
    let text: Vec<String> = lines.iter().map(|l| l.spans.iter().map(|s| s.content.as_ref()).collect()).collect();
    // 20 cells a unit: the upper halves meet at 10, the door bin (dotted: where the editor
    // would put something) starts at 20; the watermelon takes 6 cells of the crisper.
    assert_eq!(
        text,
        [
            "          ┆         ┆···",
            "▔UL · UR · bin▔▔▔▔▔▔▔▔▔▔",
            "water…                  ",
            "▔crisper▔▔▔▔▔▔▔▔▔▔▔▔▔▔▔▔",
        ]
    );
}

/// A bundled household fridge's first shipped case, the engine stopped and its plan on the map:
/// the cabinet and its doors side by side, at every size.
#[test]
fn a_household_fridge_is_drawn_in_columns_cabinet_and_doors() {
    let cases = [
        ("top-freezer", include_str!("../../../assets/cases/top-freezer.json")),
        ("french-door", include_str!("../../../assets/cases/french-door.json")),
    ];
    let theme = Theme::builtin("default").unwrap();
    for (name, text) in cases {
        let home = Home::bundled(name).unwrap();
        let case = parse(name, text, home).unwrap().swap_remove(0);
        let app = futures::executor::block_on(crate::bench::console::plan_shown(case, home)).unwrap();
        for size in [(80, 24), (120, 40), (200, 60)] {
            let terminal = render(&app, &theme, size);
            let snap = format!("household_{}_{}x{}", name.replace('-', "_"), size.0, size.1);
            insta::assert_snapshot!(snap, terminal.backend());
        }
    }
}

/// Layouts unlike any bundled one (one place, a door and no cabinet, very wide, very tall, many
/// columns) draw at any size and every arrow stays on a place.
#[test]
fn odd_layouts_draw_without_panicking() {
    use crate::tui::editor::state::{Editor, Focus, update as edit};
    use crate::tui::editor::{command::Command as Key, state::Action as Edit};
    use crate::tui::places::{self, Arrow};
    use crate::world::{Placement, Rect};
    let place = |kind: &str, x: [f64; 2], floor: f64| {
        format!(
            "[[place]]\nname = \"p{x:?}{floor}\"\nkind = \"{kind}\"\nx = [{:?}, {:?}]\nfloor = {floor:?}\n\
             height = 0.4\ndepth = 0.5\n",
            x[0], x[1]
        )
    };
    let layouts: Vec<Vec<String>> = vec![
        vec![place("shelf", [0.0, 1.0], 0.0)],
        vec![place("door_bin", [0.0, 0.3], 0.0), place("door_bin", [0.0, 0.3], 0.5)],
        vec![place("shelf", [0.0, 50.0], 0.0), place("door_bin", [50.5, 51.0], 0.0)],
        (0..64).map(|i| place("shelf", [0.0, 1.0], i as f64 * 0.5)).collect(),
        (0..20)
            .map(|i| place(if i % 3 == 0 { "shelf" } else { "door_bin" }, [i as f64, i as f64 + 0.5], 0.0))
            .collect(),
        vec![place("door_bin", [-1.0, -0.5], 0.7), place("drawer", [0.0, 0.4], 0.0), place("shelf", [0.6, 1.0], 0.5)],
    ];
    let theme = Theme::builtin("default").unwrap();
    for places_text in layouts {
        let text = format!("name = \"odd\"\nmetres_per_unit = 1.0\n{}", places_text.concat());
        let layout = crate::fridge::Layout::parse("odd.toml", &text).unwrap();
        let home: &'static Home = Box::leak(Box::new(Home::new(layout, Home::paper().catalog.clone()).unwrap()));
        let apple = home.id("apple").unwrap();
        let first = places::first(&home.layout);
        let p = home.layout.place(first);
        let placed = Placement { object: apple, location: first, rect: Rect { x: p.left, y: p.floor, w: 0.1, h: 0.1 } };
        for width in 0..60 {
            for compact in [false, true] {
                let lines = super::shelf::shelves(home, &[(placed, theme.text())], Some(first), width, compact, &theme);
                assert!(lines.iter().all(|l| l.width() <= width), "{width}: {lines:?}");
            }
        }
        let world = World { fridge: home.layout.clone(), placed: vec![placed] };
        let case = crate::dataset::Case {
            id: "odd".into(),
            kind: None,
            label: None,
            gt_preference: None,
            demonstrations: Vec::new(),
            scenarios: vec![crate::dataset::Scenario { objects_to_put_away: vec![apple], initial: world.state() }],
        };
        let app = App::new(case, 0, home, world);
        let mut editor = Editor::new(home, "odd.json", "1");
        editor.focus = Focus::Place(apple);
        for size in [(40, 10), (80, 24), (200, 60)] {
            render(&app, &theme, size);
            let mut terminal = Terminal::new(TestBackend::new(size.0, size.1)).unwrap();
            terminal.draw(|f| crate::tui::editor::view::draw(f, &editor, &theme)).unwrap();
        }
        for l in home.layout.places() {
            for arrow in [Arrow::Up, Arrow::Down, Arrow::Left, Arrow::Right] {
                assert!(places::step(&home.layout, l, arrow).index() < home.layout.len());
            }
        }
        for key in [Key::Left, Key::Right, Key::Up, Key::Down] {
            edit(&mut editor, Edit::Command(key, None));
        }
    }
}

/// `state` without the objects of `c`.
fn without(home: &Home, state: &crate::fridge::FridgeState, c: crate::fridge::Category) -> crate::fridge::FridgeState {
    let mut out = crate::fridge::FridgeState::new();
    for (l, it) in state.items().filter(|(_, it)| home.category(it.object) != c) {
        out.add(l, *it);
    }
    out
}

#[test]
fn a_category_with_no_evidence_and_nothing_to_put_away_says_so_dimmed_not_as_a_rule() {
    let home = Home::paper();
    let mut case = bundled_case();
    let condiments = home.categories().find(|&c| home.category_name(c) == "condiments").unwrap();
    let others = |objects: &mut Vec<crate::fridge::ObjectId>| objects.retain(|&o| home.category(o) != condiments);
    for d in &mut case.demonstrations {
        d.initial = without(home, &d.initial, condiments);
        d.final_state = without(home, &d.final_state, condiments);
        others(&mut d.objects_to_put_away);
    }
    for s in &mut case.scenarios {
        s.initial = without(home, &s.initial, condiments);
        others(&mut s.objects_to_put_away);
    }
    let app = prepare(app_for(case));
    let theme = Theme::builtin("default").unwrap();
    // At 80×24 the panel shows only the category asked about.
    for size in [(120, 40), (200, 60)] {
        let t = render(&app, &theme, size);
        let rows = panel_rows(t.backend().buffer(), "Candidates");
        let row = rows.iter().find(|r| r.starts_with("condiments")).unwrap_or_else(|| panic!("{}", t.backend()));
        assert!(row.starts_with("condiments: nothing to put away"), "{row:?}");
        assert!(!row.contains('%'), "no percentage for a category with nothing to put away: {row:?}");
        let (x, y) = find(t.backend().buffer(), "condiments: nothing").unwrap();
        assert_eq!(t.backend().buffer()[(x, y)].fg, theme.dim, "dimmed");
        let last = rows.iter().rposition(|r| !r.trim().is_empty()).unwrap();
        assert!(rows[last].starts_with("condiments"), "after the categories that have something to put away: {rows:?}");
    }
    let t = render(&app, &theme, (120, 40));
    assert!(
        panel_rows(t.backend().buffer(), "Candidates").iter().any(|r| r.contains("no demonstration shows one")),
        "{}",
        t.backend()
    );
}

/// Draws `app` and tells it what was drawn, as the console's loop does.
fn drawn(app: &mut App, theme: &Theme, (w, h): (u16, u16)) -> Terminal<TestBackend> {
    let mut terminal = Terminal::new(TestBackend::new(w, h)).unwrap();
    let mut panes = Default::default();
    terminal.draw(|f| panes = draw(f, app, theme)).unwrap();
    update(app, Action::Drawn { width: w, height: h, panes });
    terminal
}

fn log_rows(t: &Terminal<TestBackend>) -> Vec<String> {
    let buf = t.backend().buffer();
    let rows = text_rows(buf);
    let Some(top) = rows.iter().position(|r| r.starts_with("┌ Log") || r.starts_with("┌ ▸ Log")) else {
        return Vec::new();
    };
    rows[top + 1..]
        .iter()
        .take_while(|r| r.starts_with('│'))
        .map(|r| r.trim_matches('│').trim_end().to_string())
        .collect()
}

#[test]
fn the_log_grows_with_the_window_wraps_its_lines_and_scrolls_back_with_pgup() {
    let theme = Theme::builtin("default").unwrap();
    let mut app = prepared();
    let long = format!("replanned: {}", "pepsi → the left side of top shelf, ".repeat(6));
    for i in 0..40 {
        app.log.push(format!("line {i}"));
    }
    app.log.push(long.clone());
    // Taller windows show more of the log.
    let heights: Vec<usize> = [(80, 24), (120, 40), (200, 60)]
        .into_iter()
        .map(|s| log_rows(&drawn(&mut app.clone(), &theme, s)).len())
        .collect();
    assert!(heights[0] >= 1 && heights[1] > 5 && heights[2] > heights[1], "{heights:?}");
    // The newest line reads in full, wrapped (drawn again, as the loop does, once the keys that
    // act have changed).
    drawn(&mut app, &theme, (120, 40));
    let t = drawn(&mut app, &theme, (120, 40));
    let words = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(words(&log_rows(&t).join(" ")).contains(&words(&long)), "{}", t.backend());
    assert!(
        text_rows(t.backend().buffer()).last().is_some_and(|r| r.contains("↑ scroll")),
        "the keys are offered:\n{}",
        t.backend()
    );
    // PgUp shows older lines; the view stays put as lines come; PgDn goes back to the newest.
    let newest = log_rows(&t);
    press(&mut app, Command::Scroll(crate::tui::scroll::Move::PageUp));
    let t = drawn(&mut app, &theme, (120, 40));
    let back = log_rows(&t);
    assert_ne!(back, newest);
    assert!(back.iter().any(|r| r == "line 30"), "{back:?}");
    app.log.push("a line that comes while the operator reads".into());
    assert_eq!(log_rows(&drawn(&mut app, &theme, (120, 40))), back, "the view stays where the operator put it");
    while crate::tui::keys::command_for(&app, key_of("PgDn")).is_some() {
        press(&mut app, Command::Scroll(crate::tui::scroll::Move::PageDown));
        drawn(&mut app, &theme, (120, 40));
    }
    let end = log_rows(&drawn(&mut app, &theme, (120, 40)));
    assert_eq!(end.last().map(String::as_str), Some("a line that comes while the operator reads"));
    // At the top, PgUp no longer acts.
    for _ in 0..20 {
        press(&mut app, Command::Scroll(crate::tui::scroll::Move::PageUp));
        drawn(&mut app, &theme, (120, 40));
    }
    assert!(log_rows(&drawn(&mut app, &theme, (120, 40))).iter().any(|r| r == "reading the demonstrations"));
    assert_eq!(crate::tui::keys::command_for(&app, key_of("PgUp")), None);
}

#[test]
fn the_objects_to_put_away_are_listed_before_the_plan_exists() {
    let theme = Theme::builtin("default").unwrap();
    let app = prepared();
    let objects = &app.scenario().objects_to_put_away;
    assert!(objects.len() > 1);
    for size in SIZES {
        let t = render(&app, &theme, size);
        let title = format!("To put away: {} objects", objects.len());
        let shown = panel_rows(t.backend().buffer(), &title).join(" ").replace('\u{a0}', " ");
        for &o in objects {
            let name = app.home.name(o);
            assert!(shown.contains(name), "{name} at {size:?}:\n{}", t.backend());
            let c = app.home.category(o);
            let first = format!("{}\u{a0}{}", super::shelf::fill(c), name.split(' ').next().unwrap());
            let (x, y) = find(t.backend().buffer(), &first).unwrap();
            assert_eq!(t.backend().buffer()[(x, y)].fg, theme.category(c).fg.unwrap(), "{name}");
        }
    }
    // Once the plan exists, the panel is the plan.
    let t = render(&stopped(), &theme, (120, 40));
    assert!(!text_rows(t.backend().buffer()).iter().any(|r| r.contains("To put away")), "{}", t.backend());
}

/// The bananas: one demonstration puts fruit on the right side of the middle shelf and
/// three bananas are to be put away, of which two fit there. The plan puts those two there, and
/// the third, elsewhere, is marked with the reason the world model gives; the title and the log
/// say which planner made it.
/// A case whose first demonstration puts the pepsi where no rule for drinks explains it
/// (tests/slips.rs made it): once the engine has proposed, the demonstrations panel marks that
/// placement `?`, underlined, and nothing else.
#[test]
fn a_placement_taken_for_a_slip_is_marked_on_the_demonstrations() {
    let case = parse("slip-case.json", include_str!("../../../tests/data/slip-case.json"), Home::paper())
        .unwrap()
        .swap_remove(0);
    let theme = Theme::builtin("default").unwrap();
    let before = app_for(case.clone());
    assert!(before.suspected_slips().is_empty(), "nothing is suspected before the engine proposes");
    let app = prepare(app_for(case));
    let pepsi = Home::paper().id("pepsi").unwrap();
    assert_eq!(app.suspected_slips(), vec![(0, pepsi)]);
    for size in [(80, 24), (120, 40)] {
        let t = render(&app, &theme, size);
        let buf = t.backend().buffer();
        let (x, y) = find(buf, "+pepsi?").unwrap_or_else(|| panic!("{size:?}:\n{}", t.backend()));
        assert!(buf[(x + 1, y)].modifier.contains(Modifier::UNDERLINED), "{size:?}");
        let marks = panel_rows(buf, "Demonstrations (case 0)").iter().map(|r| r.matches('?').count()).sum::<usize>();
        assert_eq!(marks, 1, "{size:?}:\n{}", t.backend());
    }
}

#[test]
fn a_placement_against_the_preference_is_marked_with_why() {
    let case = parse("banana-case.json", include_str!("../../../tests/data/banana-case.json"), Home::paper())
        .unwrap()
        .swap_remove(0);
    let mut app = prepare(app_for(case));
    while matches!(app.phase, Phase::Asking(_)) {
        press(&mut app, Command::No);
    }
    assert!(matches!(app.phase, Phase::PlanShown(_)), "{:?}", app.phase);
    let plan = app.plan.as_ref().unwrap();
    let mid_r = crate::fridge::testing::MIDDLE_RIGHT;
    assert_eq!(plan.placements.iter().filter(|p| p.location == mid_r).count(), 2, "{plan:?}");
    assert_eq!(plan.against.len(), 1, "{plan:?}");
    assert!(
        app.log.iter().any(|l| l.starts_with("plan: the complete planner's plan, the best there is")),
        "{:?}",
        app.log
    );
    assert!(app.log.iter().any(|l| l.contains("not where the preference wants it: no free stretch")), "{:?}", app.log);
    let theme = Theme::builtin("default").unwrap();
    // The reason under the third banana, with the place's full name where it fits.
    for (size, reason) in
        [((120, 40), "⚠ no room on mid R"), ((200, 60), "⚠ no room on the right side of the middle shelf")]
    {
        let t = render(&app, &theme, size);
        let shown = panel_rows(t.backend().buffer(), "Plan (complete planner)");
        let at = shown.iter().position(|r| r.contains("3. banana → ")).unwrap_or_else(|| panic!("{}", t.backend()));
        assert!(shown[at + 1].trim_start().starts_with(reason), "{size:?}:\n{}", t.backend());
        let (x, y) = find(t.backend().buffer(), "⚠ no room").unwrap();
        assert_eq!(t.backend().buffer()[(x, y)].fg, theme.error().fg.unwrap());
    }
    snapshot("plan_against_the_preference", &app);
}

/// The rows of the pane titled `title` down to its last that holds text.
fn filled_rows(buf: &Buffer, title: &str) -> Vec<String> {
    let mut rows: Vec<String> = panel_rows(buf, title).into_iter().map(|r| r.trim_end().to_string()).collect();
    while rows.last().is_some_and(|r| r.is_empty()) {
        rows.pop();
    }
    rows
}

/// The bottom border of the pane whose top-left corner is at `(x, y)`.
fn bottom_border(buf: &Buffer, (x, y): (u16, u16)) -> String {
    let rows = text_rows(buf);
    let below = (y as usize + 1..rows.len()).find(|&r| rows[r].chars().nth(x as usize) == Some('└')).unwrap();
    rows[below].chars().skip(x as usize).take_while(|&c| c != '┘').collect()
}

/// At 80×24 the candidates hold more rows than they show. Tab gives them the focus (the title
/// marked, the border in the accent), ↓ scrolls them a row at a time to their last row, each view
/// the list's own rows from where it stands, the bottom border saying which show; PgUp goes back
/// to the top; Shift-Tab gives the log its focus back, and the log has not moved.
#[test]
fn tab_gives_the_candidates_the_focus_and_the_arrows_scroll_them_to_their_last_row() {
    use crate::tui::focus::{Pane, Step};
    use crate::tui::keys::command_for;
    use crossterm::event::{KeyCode, KeyEvent};
    let theme = Theme::builtin("default").unwrap();
    let mut app = prepared();
    for i in 0..10 {
        app.log.push(format!("line {i}"));
    }
    // Every row, at the same width, on a screen tall enough to show them all.
    let all = filled_rows(render(&app, &theme, (80, 120)).backend().buffer(), "Candidates");
    let t = drawn(&mut app, &theme, (80, 24));
    let log = log_rows(&t);
    let shown = filled_rows(t.backend().buffer(), "Candidates");
    assert!(shown.len() < all.len(), "{}", t.backend());
    assert_eq!(shown[..], all[..shown.len()]);
    assert_eq!(app.panes.focus(), Pane::Log);
    let key = |code| KeyEvent::from(code);
    assert_eq!(command_for(&app, key(KeyCode::Tab)), Some(Command::Focus(Step::Next)));
    assert_eq!(command_for(&app, key(KeyCode::Down)), None, "the log follows its newest line");
    press(&mut app, Command::Focus(Step::Next));
    let t = drawn(&mut app, &theme, (80, 24));
    let buf = t.backend().buffer();
    assert_eq!(app.panes.focus(), Pane::Candidates);
    let corner = find(buf, "┌ ▸ Candidates").unwrap_or_else(|| panic!("{}", t.backend()));
    assert_eq!(buf[corner].fg, theme.accent, "the focused pane's border is in the accent");
    let log_corner = find(buf, "┌ Log").unwrap_or_else(|| panic!("{}", t.backend()));
    assert_eq!(buf[log_corner].fg, theme.border);
    assert!(bottom_border(buf, corner).contains(&format!(" 1–{}/{} ↓ ", shown.len(), all.len())));
    let mut top = 0;
    while let Some(c) = command_for(&app, key(KeyCode::Down)) {
        assert_eq!(c, Command::Scroll(crate::tui::scroll::Move::Down));
        press(&mut app, c);
        top += 1;
        let t = drawn(&mut app, &theme, (80, 24));
        let rows = filled_rows(t.backend().buffer(), "Candidates");
        assert_eq!(rows[..], all[top..top + rows.len()], "{}", t.backend());
        assert!(top < all.len(), "never past the last row");
    }
    let t = drawn(&mut app, &theme, (80, 24));
    let rows = filled_rows(t.backend().buffer(), "Candidates");
    assert_eq!(rows.last(), all.last(), "the last row shows:\n{}", t.backend());
    let at = bottom_border(t.backend().buffer(), corner);
    assert!(at.contains(&format!(" {}–{n}/{n} ↑ ", top + 1, n = all.len())), "{at}");
    assert_eq!(log_rows(&t), log, "the log did not move");
    insta::assert_snapshot!("candidates_scrolled_80x24", t.backend());
    while let Some(c) = command_for(&app, key(KeyCode::PageUp)) {
        press(&mut app, c);
        drawn(&mut app, &theme, (80, 24));
    }
    let t = drawn(&mut app, &theme, (80, 24));
    assert_eq!(filled_rows(t.backend().buffer(), "Candidates"), shown);
    assert_eq!(command_for(&app, key(KeyCode::Up)), None);
    press(&mut app, Command::Focus(Step::Back));
    assert_eq!(app.panes.focus(), Pane::Log, "round, from the first to the last");
    assert_eq!(log_rows(&drawn(&mut app, &theme, (80, 24))), log);
}

/// A plan longer than its pane: Shift-Tab from the log focuses it, and PgDn reaches its last
/// row (what did not fit, listed after the placements). Help lists the keys, each row marked
/// as it acts; the status line mentions Tab.
#[test]
fn a_plan_longer_than_its_pane_scrolls_to_its_last_row() {
    use crate::tui::focus::{Pane, Step};
    use crate::tui::keys::command_for;
    use crossterm::event::{KeyCode, KeyEvent};
    let theme = Theme::builtin("default").unwrap();
    let mut app = stopped();
    let objects = app.scenario().objects_to_put_away.clone();
    let plan = app.plan.as_mut().unwrap();
    plan.unplaced.extend(objects.iter().chain(&objects).copied());
    let title = "Plan (complete planner)";
    // Drawn twice, as the loop does once the keys that act have changed.
    drawn(&mut app, &theme, (80, 24));
    let t = drawn(&mut app, &theme, (80, 24));
    assert!(text_rows(t.backend().buffer()).last().unwrap().contains("Tab focus"), "{}", t.backend());
    // The placements, then what did not fit, a row each.
    let placed = app.plan.as_ref().unwrap().placements.len();
    let mut all = filled_rows(t.backend().buffer(), title)[..placed].to_vec();
    all.extend(app.plan.as_ref().unwrap().unplaced.iter().map(|&o| format!("✗ {}: did not fit", app.home.name(o))));
    assert!(filled_rows(t.backend().buffer(), title).len() < all.len(), "{}", t.backend());
    press(&mut app, Command::Focus(Step::Back));
    assert_eq!(app.panes.focus(), Pane::Plan);
    drawn(&mut app, &theme, (80, 24));
    let down = KeyEvent::from(KeyCode::PageDown);
    for _ in 0..all.len() {
        if let Some(c) = command_for(&app, down) {
            press(&mut app, c);
            drawn(&mut app, &theme, (80, 24));
        }
    }
    let t = drawn(&mut app, &theme, (80, 24));
    let rows = filled_rows(t.backend().buffer(), title);
    assert_eq!(rows[..], all[all.len() - rows.len()..], "{}", t.backend());
    assert_eq!(command_for(&app, down), None);
    // Help, over the plan scrolled to its end: up acts, down does not, and help says so.
    press(&mut app, Command::Help);
    let rows: Vec<_> = crate::tui::keys::help(&app).into_iter().flat_map(|(_, rows)| rows).collect();
    let row = |label: &str| rows.iter().find(|r| r.label() == label).unwrap_or_else(|| panic!("{label}: {rows:?}"));
    assert_eq!(row("Tab/Shift-Tab").mark(), "");
    assert_eq!(row("↑/↓").mark(), "  (↓ not now)");
    assert_eq!(row("PgUp/PgDn").mark(), "  (PgDn not now)");
    // Help covers the panes: the keys that scroll them do not act under it.
    assert_eq!(command_for(&app, KeyEvent::from(KeyCode::Up)), None);
    assert_eq!(command_for(&app, KeyEvent::from(KeyCode::Tab)), None);
}
