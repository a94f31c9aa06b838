//! The line-oriented console (`--plain`, or no terminal): the same state machine and keys as
//! the full-screen one, printed and read a line at a time, for screen readers, logs and pipes.
//! A line is a key's letter or a whole word for it, trimmed, in any case: `y`/`yes`, `n`/`no`
//! (or `next` after a plan, `no` in the quit box), `s`/`skip`, `u`/`undo`, `a`/`accept`
//! (`continue` after a stop), `c`/`cancel`, `r`/`retry`, `p`/`replan`, `o`/`reset`,
//! `e`/`estop`/`e-stop`, `l`/`leave`, `f`/`afresh`, `q`/`quit`, `?`/`help`. A word acts only
//! where its letter means that word (`next` never answers a question), and any other line
//! (`yellow`) acts on nothing: the console says what it accepts now. Input is read whenever the
//! console waits for the operator and while the robot works (so `e` stops it and `q` asks what
//! becomes of it); Ctrl-C is the same key as in the full-screen console.

use anyhow::Result;
use tokio::io::{AsyncBufReadExt, BufReader};

use super::app::{Action, App, Effect, Phase};
use super::command::Command;
use super::keys;
use super::runner::{Interrupted, Runner, trace_new_lines};

pub(super) async fn run(app: &mut App, runner: &mut Runner) -> Result<()> {
    let mut input = BufReader::new(tokio::io::stdin()).lines();
    let mut printed = 0;
    // The prompt last printed: it is printed again only when it or the log changes.
    let mut prompted = String::new();
    // Once stdin ends, the robot's work is still followed to its end.
    let mut input_closed = false;
    // Lines read while the robot worked that were not its keys, for the prompts after.
    let mut pending: std::collections::VecDeque<String> = std::collections::VecDeque::new();
    // Ctrl-C is a key here too: a robot at work is never left by a stray interrupt.
    let tx = runner.tx.clone();
    tokio::spawn(async move {
        while tokio::signal::ctrl_c().await.is_ok() {
            if tx.send(Action::Command(Command::ForceQuit)).is_err() {
                return;
            }
        }
    });
    runner.start(vec![Effect::Prepare], app);
    loop {
        // What has already come back (a journal that failed, say) is taken in before anything
        // is printed or asked.
        while let Some(a) = runner.ready() {
            runner.apply(app, a);
        }
        let logged = printed;
        for line in &app.log[printed..] {
            println!("{line}");
        }
        printed = trace_new_lines(app, printed);
        // The robot waiting for the operator has said what went wrong in the log; there is no
        // box to close here.
        let robot_waits = matches!(app.phase, Phase::Halted | Phase::ActionFailed { .. });
        if robot_waits {
            app.error = None;
        }
        // A finished plan with a case after it waits for `n`; the last one ends the console.
        let done = matches!(app.phase, Phase::Done);
        if app.quit && app.interrupted {
            return Err(Interrupted.into());
        }
        if app.quit || (done && app.upcoming().is_none()) || app.error.is_some() {
            return app.error.clone().map_or(Ok(()), |e| Err(anyhow::anyhow!(e)));
        }
        let prompt = prompt(app);
        let prompt_shown = prompt.is_some();
        let reading = prompt_shown || (app.robot_busy() && app.leaving.is_none());
        if let Some(p) = prompt.filter(|p| *p != prompted || printed > logged) {
            if matches!(app.phase, Phase::PlanShown(_)) && !app.asking_to_quit() {
                print_plan(app);
            }
            println!("{p}");
            prompted = p;
        }
        let action = if let Some(line) = if prompt_shown { pending.pop_front() } else { None } {
            // A line typed while the robot worked that meant nothing then: it is for this prompt.
            key(app, &line)
        } else if reading && !input_closed {
            tokio::select! {
                line = input.next_line() => match line? {
                    // While the robot works only its keys act; any other line waits for the
                    // next prompt (a script's answers for later are not lost).
                    Some(line) if !prompt_shown && command(app, &line).is_none() => {
                        pending.push_back(line);
                        None
                    }
                    Some(line) => key(app, &line),
                    // Nobody can answer any more: the console ends, unless the robot works, which
                    // is followed to its end.
                    None if app.robot_busy() => {
                        input_closed = true;
                        None
                    }
                    None => return Ok(()),
                },
                a = runner.next() => a,
            }
        } else if reading && !app.robot_busy() {
            return Ok(());
        } else {
            runner.next().await
        };
        if let Some(a) = action {
            runner.apply(app, a);
        }
    }
}

/// What the console asks now, with its keys; None while it waits for work it started.
fn prompt(app: &App) -> Option<String> {
    let keys = keys::prompt(app);
    if app.asking_to_quit() {
        return Some(match app.robot_busy() {
            true => format!("the robot is working: what becomes of it? {keys}"),
            false => format!("the robot's plan has ended: quit? {keys}"),
        });
    }
    Some(match &app.phase {
        Phase::Done => format!("the plan is done: {keys}"),
        Phase::ActionFailed { message, .. } => format!("the robot could not place {message}: {keys}"),
        Phase::Halted => format!("the robot stopped: {keys}"),
        Phase::Asking(q) => {
            let s = app.session.as_ref()?;
            // What the candidates panel shows, in words: the asked category's leading groups.
            let f = s.questions[*q].factor;
            let top: Vec<String> =
                s.candidates(app.home, f).iter().take(3).map(|(text, p)| format!("{:.0}% {text}", 100.0 * p)).collect();
            format!(
                "candidates for {}: {}\nQ{}: {}  {keys}",
                s.factors[f].label,
                top.join("; "),
                app.asked() + 1,
                s.questions[*q].question.text
            )
        }
        Phase::PlanShown(_) => match &app.plan {
            Some(p) if p.placements.is_empty() => format!("nothing to send: no object of the plan fits {keys}"),
            _ => format!("accept the plan? {keys}"),
        },
        _ => return None,
    })
}

/// Whether a line means a command: a word means only its own, a letter any its key has.
type Means = fn(Command) -> bool;

/// The words a line may be, each with its key and the commands it names.
const WORDS: &[(&str, char, Means)] = {
    use super::command::{Choice, RobotCommand as R};
    use Command as C;
    &[
        ("yes", 'y', |c| matches!(c, C::Yes | C::QuitNow)),
        ("no", 'n', |c| matches!(c, C::No | C::KeepWorking)),
        ("next", 'n', |c| c == C::Next),
        ("skip", 's', |c| matches!(c, C::Skip | C::Robot(R::Skip))),
        ("undo", 'u', |c| c == C::Undo),
        ("accept", 'a', |c| c == C::Accept),
        ("continue", 'a', |c| c == C::Robot(R::Continue)),
        ("cancel", 'c', |c| matches!(c, C::Cancel | C::Robot(R::Cancel) | C::Leave(Choice::Cancel))),
        ("retry", 'r', |c| matches!(c, C::Retry | C::Robot(R::Retry))),
        ("replan", 'p', |c| c == C::Robot(R::Replan)),
        ("reset", 'o', |c| c == C::Robot(R::Reset)),
        ("estop", 'e', |c| matches!(c, C::Robot(R::Estop) | C::Leave(Choice::Estop))),
        ("e-stop", 'e', |c| matches!(c, C::Robot(R::Estop) | C::Leave(Choice::Estop))),
        ("leave", 'l', |c| c == C::Leave(Choice::Running)),
        ("afresh", 'f', |c| c == C::StartAfresh),
        ("quit", 'q', |c| matches!(c, C::Quit | C::QuitNow)),
        ("help", '?', |c| c == C::Help),
    ]
};

/// What a line is: a key (its letter, or a word for it) and the commands it may mean (any,
/// for a letter; a word's own for a word). None for a line that is neither.
fn parse(line: &str) -> Option<(char, Means)> {
    let line = line.trim().to_lowercase();
    let mut chars = line.chars();
    match (chars.next(), chars.next()) {
        (Some(key), None) => Some((key, |_| true)),
        _ => WORDS.iter().find(|(w, ..)| *w == line).map(|&(_, key, means)| (key, means)),
    }
}

/// The command `key` means now, if any.
fn command_of(app: &App, key: char) -> Option<Command> {
    keys::command_for(app, crossterm::event::KeyEvent::from(crossterm::event::KeyCode::Char(key)))
}

/// The command a line typed means now, if any.
fn command(app: &App, line: &str) -> Option<Command> {
    let (key, means) = parse(line)?;
    command_of(app, key).filter(|&c| means(c))
}

/// What a line may be now, as "y/yes, n/no, ?/help": each key that acts, with its words.
fn accepted(app: &App) -> String {
    // Each key that acts now, in the order of `WORDS`, as "y/yes".
    let mut keys: Vec<(char, String)> = Vec::new();
    for &(word, key, means) in WORDS {
        let Some(c) = command_of(app, key) else { continue };
        let i = keys.iter().position(|(k, _)| *k == key).unwrap_or_else(|| {
            keys.push((key, key.to_string()));
            keys.len() - 1
        });
        if means(c) {
            keys[i].1 += &format!("/{word}");
        }
    }
    keys.into_iter().map(|(_, said)| said).collect::<Vec<_>>().join(", ")
}

/// What a line typed does now (help is printed here, and a line that does nothing says so).
fn key(app: &App, line: &str) -> Option<Action> {
    match command(app, line) {
        Some(Command::Help) => {
            for (group, rows) in keys::help(app) {
                println!("{}", group.name());
                for r in rows {
                    println!("  {:>7}  {}{}", r.label(), r.does, r.mark());
                }
            }
            None
        }
        Some(c) => Some(Action::Command(c)),
        None if parse(line).is_some() => {
            println!("'{}' does nothing now; ? lists the keys", line.trim());
            None
        }
        None => {
            println!("'{}' is not a key or word here; this accepts {}", line.trim(), accepted(app));
            None
        }
    }
}

fn print_plan(app: &App) {
    let Some(plan) = &app.plan else { return };
    for (i, p) in plan.placements.iter().enumerate() {
        let against = plan.against.iter().find(|a| a.placement == *p);
        let why = against.map_or(String::new(), |a| format!("  ⚠ {}", a.reason(app.home, false)));
        println!(
            "  {}. {} → {} (x = {:.3}){why}",
            i + 1,
            app.home.name(p.object),
            app.home.place_words(p.location),
            p.rect.x
        );
    }
    for &o in &plan.unplaced {
        println!("  did not fit: {}", app.home.name(o));
    }
}

#[cfg(test)]
mod tests {
    use super::parse;

    fn key(line: &str) -> Option<char> {
        parse(line).map(|(k, _)| k)
    }

    #[test]
    fn a_line_is_a_letter_or_a_whole_word_trimmed_in_any_case() {
        for (line, k) in
            [("y", 'y'), ("yes", 'y'), (" YES \n", 'y'), ("Y", 'y'), ("n", 'n'), ("No", 'n'), ("next", 'n')]
        {
            assert_eq!(key(line), Some(k), "{line:?}");
        }
        for (line, k) in [("q", 'q'), ("quit", 'q'), ("accept", 'a'), ("e-stop", 'e'), ("?", '?'), ("help", '?')] {
            assert_eq!(key(line), Some(k), "{line:?}");
        }
        // A word that merely starts with a key's letter is no key: `yellow` answers nothing.
        for line in ["yellow", "nope", "yess", "y es", "quitting", "", "   "] {
            assert_eq!(key(line), None, "{line:?}");
        }
    }

    #[test]
    fn a_word_means_only_its_own_commands() {
        use crate::tui::command::Command;
        let (_, yes) = parse("yes").unwrap();
        assert!(yes(Command::Yes) && yes(Command::QuitNow) && !yes(Command::No));
        let (_, next) = parse("next").unwrap();
        assert!(next(Command::Next) && !next(Command::No), "`next` never answers a question no");
        let (_, letter) = parse("n").unwrap();
        assert!(letter(Command::No) && letter(Command::Next), "a letter is the key, whatever it means now");
    }
}
