//! The text panels: the demonstrations, the candidate preferences with their posterior bars, the
//! current question (or why the engine stopped), and the log.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};

use super::fit::{self, Overflow};
use super::known::{self, Known};
use super::pane::{SPINNER, short, show, show_pane};
use crate::fridge::{Home, ObjectId};
use crate::reasoner::Provenance;
use crate::tui::app::{App, Phase, confident};
use crate::tui::command::{Command, RobotCommand};
use crate::tui::focus::Pane;
use crate::tui::keys;
use crate::tui::scroll::Extent;
use crate::tui::theme::Theme;

/// Each demonstration's fridge after, per place; `+` marks what the person put away, so
/// the rest is the fridge before, and `?` (underlined) a placement the most probable
/// preference takes for the person's slip.
pub fn demonstrations(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let home = app.home;
    let slips = app.suspected_slips();
    let needed: usize = app
        .case
        .demonstrations
        .iter()
        .map(|d| 1 + home.places().filter(|&l| !d.final_state.at(l).is_empty()).count())
        .sum();
    let title = format!("Demonstrations (case {})", app.case.id);
    if needed > area.height.saturating_sub(2) as usize {
        return show(frame, area, &title, demonstrations_compact(app, &slips, theme), Overflow::Wrap, theme);
    }
    let mut lines = Vec::new();
    for (i, d) in app.case.demonstrations.iter().enumerate() {
        lines.push(Line::from(Span::styled(format!("Demo {} (+ put away)", i + 1), theme.accent())));
        for l in home.places() {
            let items = d.final_state.at(l);
            if items.is_empty() {
                continue;
            }
            let mut spans = vec![Span::styled(format!(" {} ", short(home, l)), theme.dim())];
            for it in items {
                let put = d.objects_to_put_away.contains(&it.object);
                let style = theme.category(home.category(it.object));
                let style = if put { style.add_modifier(Modifier::BOLD) } else { style };
                spans.push(put_away(home, it.object, put, slips.contains(&(i, it.object)), style));
            }
            lines.push(Line::from(spans));
        }
    }
    show(frame, area, &title, lines, Overflow::Cut, theme);
}

/// When there is no room for every place: one line per demonstration with only what the
/// person put away, and where.
fn demonstrations_compact(app: &App, slips: &[(usize, ObjectId)], theme: &Theme) -> Vec<Line<'static>> {
    let home = app.home;
    app.case
        .demonstrations
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let mut spans = vec![Span::styled(format!("Demo {}: ", i + 1), theme.accent())];
            for l in home.places() {
                let put: Vec<_> =
                    d.final_state.at(l).iter().filter(|it| d.objects_to_put_away.contains(&it.object)).collect();
                if put.is_empty() {
                    continue;
                }
                for it in put {
                    let style = theme.category(home.category(it.object)).add_modifier(Modifier::BOLD);
                    spans.push(put_away(home, it.object, true, slips.contains(&(i, it.object)), style));
                }
                spans.push(Span::styled(format!("→ {}  ", short(home, l)), theme.dim()));
            }
            Line::from(spans)
        })
        .collect()
}

/// One object of a demonstration: `+` when the person put it away, `?` and underlined when
/// that placement is taken for a slip.
fn put_away(home: &Home, object: ObjectId, put: bool, slip: bool, style: Style) -> Span<'static> {
    let (mark, slip_mark) = (if put { "+" } else { "" }, if slip { "?" } else { "" });
    let style = if slip { style.add_modifier(Modifier::UNDERLINED) } else { style };
    Span::styled(format!("{mark}{}{slip_mark} ", home.name(object)), style)
}

const BAR: usize = 10;

fn bar(p: f64, theme: &Theme, favoured: bool) -> Vec<Span<'static>> {
    let filled = ((p * BAR as f64).round() as usize).min(BAR);
    vec![
        Span::styled("█".repeat(filled), theme.bar(favoured)),
        Span::styled("░".repeat(BAR - filled), theme.bar(false)),
        Span::styled(format!(" {:>3.0}% ", 100.0 * p), if favoured { theme.accent() } else { theme.text() }),
    ]
}

/// The candidates' texts as they fit in `room` cells: in full if they all fit, else with short
/// names for the places; and never two alike (see `fit::distinct`).
fn candidate_texts(home: &Home, texts: Vec<String>, room: usize) -> Vec<String> {
    let texts = if texts.iter().all(|t| fit::width(t) <= room) {
        texts
    } else {
        // The longest names first, so that none is cut inside another that holds it.
        let mut places: Vec<_> = home.places().collect();
        places.sort_by_key(|&l| std::cmp::Reverse(home.place_words(l).len()));
        texts
            .into_iter()
            .map(|t| places.iter().fold(t, |t, &l| t.replace(&format!("the {}", home.place_words(l)), short(home, l))))
            .collect()
    };
    fit::distinct(&texts, room)
}

/// The candidates per category, grouped as the engine groups them (by where they put this
/// scenario's objects): the category being asked about first, then the undecided ones, then
/// one line for each settled one, and last, dimmed, those with nothing to put away (saying
/// whether any demonstration shows one). `▶` marks the favoured group, and an accented `[text]` a
/// free-text candidate (one the rule language cannot say; the model reasons about it). On a
/// language model, a first line says whose candidates they are: a banner in the error colour
/// when the engine stood in for the model, else how many were the model's and what the engine
/// completed in them, and a second what the marks on them mean (`[read]`, `[+N]`), if any has one.
pub fn candidates(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) -> Option<Extent> {
    let home = app.home;
    let Some(session) = &app.session else {
        let spin = SPINNER[(app.ticks % 4) as usize];
        let text = Line::from(Span::styled(format!("{spin} building the candidates…"), theme.dim()));
        show(frame, area, "Candidates", vec![text], Overflow::Cut, theme);
        return None;
    };
    let asked = match app.phase {
        Phase::Asking(q) => Some(session.questions[q].factor),
        _ => None,
    };
    let known = |f: usize| known::known(home, &app.case, app.scenario, &session.factors[f].label);
    // Nothing of the category to put away (and not asked about): its one group's 100% is empty.
    let idle = |f: usize| Some(f) != asked && known(f).is_some_and(|k| !k.to_put_away);
    let mut order: Vec<usize> = (0..session.factors.len()).collect();
    let top = |f: usize| session.candidates(home, f).first().map_or(1.0, |c| c.1);
    order.sort_by(|&a, &b| {
        (Some(b) == asked).cmp(&(Some(a) == asked)).then(idle(a).cmp(&idle(b))).then(top(a).total_cmp(&top(b)))
    });
    // What is left of a row for the text after the mark, the bar and the percentage.
    let room = (area.width.saturating_sub(2) as usize).saturating_sub(3 + BAR + 6);
    let mut lines = Vec::new();
    if let Some(headline) = session.provenance().headline() {
        let style = match session.provenance() {
            Provenance::Fallback { .. } => theme.error().add_modifier(Modifier::BOLD),
            _ => theme.dim(),
        };
        lines.push(Line::from(Span::styled(headline, style)));
    }
    if let Some(legend) = session.provenance().legend() {
        lines.push(Line::from(Span::styled(legend, theme.dim())));
    }
    for f in order {
        let label = &session.factors[f].label;
        let groups = session.candidates(home, f);
        let strip = |text: &str| {
            text.strip_prefix(label.as_str()).map(|t| t.trim_start().to_string()).unwrap_or_else(|| text.to_string())
        };
        let settled = groups.first().is_some_and(|g| g.1 >= 0.99) && Some(f) != asked;
        let style =
            home.categories().find(|&c| home.category_name(c) == label).map_or(theme.text(), |c| theme.category(c));
        // A one-line category's rule, with short place names where the full ones do not fit.
        let line_room = |lead: &str| (area.width.saturating_sub(2) as usize).saturating_sub(fit::width(lead));
        if idle(f) {
            let lead = format!("{label}: nothing to put away; ");
            let what = match (known(f), groups.first()) {
                (Some(Known { evidence: true, .. }), Some((rule, _))) => {
                    let room = line_room(&format!("{lead}learned: "));
                    let rule = candidate_texts(home, vec![strip(rule)], room).into_iter().next().unwrap_or_default();
                    format!("learned: {rule}")
                }
                _ => "no demonstration shows one".to_string(),
            };
            lines.push(Line::from(Span::styled(format!("{lead}{what}"), theme.dim())));
            continue;
        }
        if settled {
            let percent = format!("({:.0}%) ", 100.0 * groups[0].1);
            let rule = candidate_texts(home, vec![strip(&groups[0].0)], line_room(&format!("{label}: {percent}")));
            let mut spans = vec![Span::styled(format!("{label}: "), style)];
            spans.push(Span::styled(percent, theme.dim()));
            spans.extend(marked(rule.into_iter().next().unwrap_or_default(), theme.text(), theme));
            lines.push(Line::from(spans));
            continue;
        }
        let mark = if Some(f) == asked { " ◀ asked" } else { "" };
        lines.push(Line::from(vec![
            Span::styled(label.clone(), style.add_modifier(Modifier::BOLD)),
            Span::styled(mark, theme.accent()),
        ]));
        let shown: Vec<&(String, f64)> = groups.iter().take(3).collect();
        let texts = candidate_texts(home, shown.iter().map(|(text, _)| strip(text)).collect(), room);
        for (i, ((_, p), text)) in shown.into_iter().zip(texts).enumerate() {
            let favoured = i == 0;
            let mut spans = vec![Span::styled(if favoured { " ▶ " } else { "   " }, theme.accent())];
            spans.extend(bar(*p, theme, favoured));
            let t = if favoured { theme.text().add_modifier(Modifier::BOLD) } else { theme.text() };
            spans.extend(marked(text, t, theme));
            lines.push(Line::from(spans));
        }
    }
    Some(show_pane(frame, area, "Candidates", lines, Overflow::Cut, app.panes.view(Pane::Candidates), theme))
}

/// A candidate's text in `style`, its mark (if any: `[text]` for free text, or where a model's
/// candidate was not the model's alone, `[read]`, `[+N]`) in the accent colour.
fn marked(text: String, style: ratatui::style::Style, theme: &Theme) -> Vec<Span<'static>> {
    let tag = text.starts_with('[').then(|| text.find(']')).flatten();
    match tag {
        Some(end) => {
            let (tag, rest) = text.split_at(end + 1);
            vec![Span::styled(tag.to_string(), theme.accent()), Span::styled(rest.to_string(), style)]
        }
        None => vec![Span::styled(text, style)],
    }
}

/// The current question and its keys (or what the engine is doing, or why it stopped), as a
/// title and lines wrapped to `room` cells: the caller sizes the panel to them.
pub fn question(app: &App, theme: &Theme, room: usize) -> (String, Vec<Line<'static>>) {
    let n = app.asked();
    let (title, text, keys): (String, Vec<Line>, Option<Line>) = match (&app.phase, &app.session) {
        (Phase::Asking(q), Some(s)) => (
            format!("Question {}", n + 1),
            question_lines(&s.questions[*q].question.text, theme),
            Some(Line::from(Span::styled(
                keys::offered(app, &[Command::Yes, Command::No, Command::Skip, Command::Undo]),
                theme.dim(),
            ))),
        ),
        (Phase::Preparing | Phase::Thinking(_), _) => {
            let doing = if app.phase == Phase::Preparing {
                "Reading the demonstrations and weighing every rule…"
            } else {
                "Taking the answer into account…"
            };
            let waiting = match app.ahead.len() {
                0 => String::new(),
                n => format!("   {n} answers typed ahead wait for their questions"),
            };
            ("Question".to_string(), vec![Line::from(Span::styled(format!("{doing}{waiting}"), theme.dim()))], None)
        }
        (Phase::Planning(r) | Phase::PlanShown(r), _) => {
            // A stop short of confidence (the question limit, or nothing left to ask while the
            // plan is still in doubt) is a warning, not a success.
            let reason = if confident(r) {
                Span::styled(format!("✓ {r}"), theme.text())
            } else {
                Span::styled(format!("⚠ {r}"), theme.error())
            };
            let next = if matches!(app.phase, Phase::Planning(_)) {
                "planning where everything goes…".to_string()
            } else if app.plan.as_ref().is_some_and(|p| p.placements.is_empty()) {
                format!("nothing to send: no object of the plan fits   {}", keys::offered(app, &[Command::Undo]))
            } else {
                keys::offered(app, &[Command::Accept, Command::Retry, Command::Undo])
            };
            (
                format!("Stopped after {n} question{}", if n == 1 { "" } else { "s" }),
                vec![Line::from(reason)],
                Some(Line::from(Span::styled(next, theme.dim()))),
            )
        }
        (Phase::Executing | Phase::Replanning, _) => {
            let total = app.plan.as_ref().map_or(0, |p| p.placements.len());
            let done = app.placed_count();
            let doing = match (&app.phase, app.robot.running) {
                (Phase::Replanning, _) => {
                    format!("{done} of {total} placed; planning the rest again from the fridge as it is…")
                }
                (_, Some(o)) => format!("placing {}: {done} of {total} done", app.home.name(o)),
                _ => format!("placing: {done} of {total} done"),
            };
            let keys = keys::offered(app, &[Command::Robot(RobotCommand::Cancel), Command::Robot(RobotCommand::Estop)]);
            ("Robot".to_string(), vec![Line::from(Span::styled(doing, theme.accent()))], Some(dim(keys, theme)))
        }
        (Phase::ActionFailed { message, .. }, _) => (
            "Action failed".to_string(),
            vec![Line::from(Span::styled(format!("✗ the robot could not place {message}"), theme.error()))],
            Some(dim(
                keys::offered(
                    app,
                    &[
                        Command::Robot(RobotCommand::Retry),
                        Command::Robot(RobotCommand::Replan),
                        Command::Robot(RobotCommand::Skip),
                        Command::Robot(RobotCommand::Estop),
                    ],
                ),
                theme,
            )),
        ),
        (Phase::Halted, _) => {
            let total = app.plan.as_ref().map_or(0, |p| p.placements.len());
            let placed = format!("{} of {total} placed", app.placed_count());
            let text = if app.robot.estopped {
                Span::styled(
                    format!("■ EMERGENCY STOP: the robot stays still until the stop is reset ({placed})"),
                    theme.error(),
                )
            } else {
                let why = app.robot.halted.as_deref().unwrap_or("stopped");
                Span::styled(format!("■ the robot stopped: {why} ({placed})"), theme.accent())
            };
            let keys = keys::offered(
                app,
                &[
                    Command::Robot(RobotCommand::Reset),
                    Command::Robot(RobotCommand::Continue),
                    Command::Next,
                    Command::Quit,
                ],
            );
            ("Robot stopped".to_string(), vec![Line::from(text)], Some(dim(keys, theme)))
        }
        (Phase::Done, _) => {
            let total = app.plan.as_ref().map_or(0, |p| p.placements.len());
            (
                "Done".to_string(),
                vec![Line::from(Span::styled(
                    format!("✓ the robot placed all {total} objects of the plan"),
                    theme.accent(),
                ))],
                Some(dim(keys::offered(app, &[Command::Next, Command::Quit]), theme)),
            )
        }
        (Phase::Asking(_), None) => ("Question".to_string(), vec![Line::default()], None),
        (Phase::Cancelled, _) => (
            "Cancelled".to_string(),
            vec![Line::from(Span::styled(
                "■ preparing was cancelled: the engine has no candidates or questions yet",
                theme.accent(),
            ))],
            Some(dim(keys::offered(app, &[Command::Retry, Command::Quit]), theme)),
        ),
        (Phase::Failed, _) => (
            "Stopped".to_string(),
            vec![Line::from(Span::styled("✗ the work cannot go on (see the log); q quits", theme.error()))],
            None,
        ),
    };
    let mut lines: Vec<Line> = text.into_iter().flat_map(|t| fit::wrap(t, room)).collect();
    if let Some(keys) = keys {
        // On a line of their own, unless that would make the panel taller than its two lines
        // and the text's last line has room for them.
        let rows = lines.len();
        match lines.last_mut() {
            Some(last) if rows >= 2 && last.width() + 3 + keys.width() <= room => {
                last.spans.push(Span::raw("   "));
                last.spans.extend(keys.spans);
            }
            _ => lines.extend(fit::wrap(keys, room)),
        }
    }
    (title, lines)
}

/// The keys offered under a panel's text.
fn dim(text: String, theme: &Theme) -> Line<'static> {
    Line::from(Span::styled(text, theme.dim()))
}

/// The question's text; one about several categories shows each part on a line of its own.
pub(super) fn question_lines(asked: &str, theme: &Theme) -> Vec<Line<'static>> {
    let parts = match crate::joined::split(asked) {
        Some((mode, parts)) => std::iter::once(crate::joined::lead(mode).to_string())
            .chain(parts.iter().enumerate().map(|(i, p)| format!("({}) {p}", i + 1)))
            .collect(),
        None => vec![asked.to_string()],
    };
    parts.into_iter().map(|p| Line::from(Span::styled(p, theme.accent()))).collect()
}

/// The log: what the engine did, the transcript, errors, each line wrapped so that it reads in
/// full; the newest rows, unless the operator scrolled back (the bottom border then says where
/// the view is).
pub fn log(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) -> Extent {
    let lines = app
        .log
        .iter()
        .map(|l| {
            let style = if l.starts_with("error") { theme.error() } else { theme.text() };
            Line::from(Span::styled(l.clone(), style))
        })
        .collect();
    show_pane(frame, area, "Log", lines, Overflow::Wrap, app.panes.view(Pane::Log), theme)
}
