//! The operator's `n`: once a plan has finished (every action done, or the robot stopped with
//! nothing left), a new session on the case's next scenario or the file's next case, with the
//! same engine settings and robot. The state is made afresh (the log goes on); the loop is told
//! to point its worker and journal at the new case (`Effect::Begin`).

use crate::world::World;

use super::app::{App, Effect, Phase};
use super::series::Step;

impl App {
    /// Whether the plan has finished: every placement done, or the robot stopped with nothing
    /// left to send (and no emergency stop in force).
    pub fn finished(&self) -> bool {
        match self.phase {
            Phase::Done => true,
            Phase::Halted => self.rest().is_empty() && !self.robot.estopped,
            _ => false,
        }
    }

    /// What `n` starts now, if anything: only after the plan finished.
    pub fn upcoming(&self) -> Option<Step> {
        if self.finished() { self.series.next(self.scenario) } else { None }
    }

    /// Said when the plan finishes: what `n` starts, or that this was the last case.
    pub(super) fn say_whats_next(&mut self) {
        let line = match self.series.next(self.scenario) {
            Some(step) => format!("next: n starts {}", self.series.describe(step)),
            None => format!(
                "that was the last case of {} ({}): nothing comes after it; q quits",
                self.series.from_where(),
                crate::words::count(self.series.cases.len(), "case")
            ),
        };
        self.say(line);
    }

    /// A new session on what comes next, once the plan has finished; nothing otherwise.
    pub(super) fn go_on(&mut self) -> Vec<Effect> {
        let Some(step @ Step { index, scenario }) = self.upcoming() else { return Vec::new() };
        let what = self.series.describe(step);
        let series = self.series.at(step);
        let case = series.cases[index].clone();
        let world = match World::from_state(self.home, &case.scenarios[scenario].initial) {
            Ok(w) => w,
            Err(e) => {
                self.fail("the next case", format!("case {}, scenario {scenario}: {e}", case.id));
                return Vec::new();
            }
        };
        let mut next = App::new(case, scenario, self.home, world);
        next.series = series.clone();
        next.log = std::mem::take(&mut self.log);
        next.model_usage = self.model_usage.take();
        // The journal is written at once: a failing one says so, a mended one too.
        next.unsaved = self.unsaved;
        next.say(format!("— {what}: a new session; reading the demonstrations"));
        *self = next;
        vec![Effect::Begin { series, scenario }, Effect::Prepare, Effect::Journal]
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use crossterm::event::{KeyCode, KeyEvent};
    use futures::executor::block_on;

    use super::*;
    use crate::bridge::link::{Outcome, Progress};
    use crate::dataset::Case;
    use crate::fridge::Home;
    use crate::learner::LearnerConfig;
    use crate::reasoner::embedded::Embedded;
    use crate::tui::Worker;
    use crate::tui::app::{Action, update};
    use crate::tui::command::{Command, RobotCommand};
    use crate::tui::keys::{command_for, hints};
    use crate::tui::series::{Series, Source};

    /// The bundled set's first three cases; the second has a second scenario (its first with
    /// one object fewer to put away).
    fn cases() -> Vec<Case> {
        let text = include_str!("../../assets/benchmark-seed1.json");
        let mut cases = crate::dataset::format::parse("bundled", text, Home::paper()).unwrap();
        cases.truncate(3);
        let mut other = cases[1].scenarios[0].clone();
        other.objects_to_put_away.pop();
        cases[1].scenarios.push(other);
        cases
    }

    fn n(app: &App) -> Option<Command> {
        command_for(app, KeyEvent::from(KeyCode::Char('n')))
    }

    /// Answers yes until the plan is shown, with the engine of the app's case and scenario.
    fn to_plan(app: &mut App, effects: Vec<Effect>) {
        let worker = Worker::new(
            Embedded::default().into(),
            LearnerConfig::default(),
            Home::paper(),
            app.case.clone(),
            app.scenario,
            Duration::ZERO,
        );
        block_on(crate::tui::settle(app, &worker, effects));
        while matches!(app.phase, Phase::Asking(_)) {
            let effects = update(app, Action::Command(Command::Yes));
            block_on(crate::tui::settle(app, &worker, effects));
        }
        assert!(matches!(app.phase, Phase::PlanShown(_)), "{:?}\n{}", app.phase, app.log.join("\n"));
    }

    /// Accepts the plan; the robot places everything and says the plan is done.
    fn accept_and_finish(app: &mut App) {
        update(app, Action::Command(Command::Accept));
        assert_eq!(app.phase, Phase::Executing);
        for i in 0..app.robot.sent.len() {
            update(app, Action::Robot(Progress::Placed(i)));
        }
        update(app, Action::Robot(Progress::Finished(Outcome::Done)));
        assert_eq!(app.phase, Phase::Done);
    }

    #[test]
    fn n_does_nothing_mid_plan_then_starts_the_next_case_and_a_cases_second_scenario() {
        let cases = cases();
        let ids: Vec<String> = cases.iter().map(|c| c.id.clone()).collect();
        let series = Series::new(Source::File("cases.json".into()), cases, 0);
        let mut app = block_on(crate::bench::console::plan_shown(series.cases[0].clone(), Home::paper())).unwrap();
        app.series = series;

        // Mid-plan: the key means nothing, and the command changes nothing.
        update(&mut app, Action::Command(Command::Accept));
        assert_eq!(app.phase, Phase::Executing);
        assert_eq!((n(&app), app.upcoming()), (None, None));
        assert!(update(&mut app, Action::Command(Command::Next)).is_empty());
        assert_eq!((app.case.id.as_str(), &app.phase), (ids[0].as_str(), &Phase::Executing));
        // Stopped with objects left: not finished either.
        update(&mut app, Action::Robot(Progress::Placed(0)));
        update(&mut app, Action::Robot(Progress::Finished(Outcome::Stopped("cancelled".into()))));
        assert_eq!((&app.phase, n(&app)), (&Phase::Halted, None));

        // Sent again and finished: n starts the file's next case, said before it is pressed.
        update(&mut app, Action::Command(Command::Robot(RobotCommand::Continue)));
        for i in 0..app.robot.sent.len() {
            update(&mut app, Action::Robot(Progress::Placed(i)));
        }
        update(&mut app, Action::Robot(Progress::Finished(Outcome::Done)));
        assert_eq!((&app.phase, n(&app)), (&Phase::Done, Some(Command::Next)));
        assert!(hints(&app).contains(&("n".to_string(), "next")), "{:?}", hints(&app));
        let said = app.log.last().unwrap().clone();
        assert!(said.contains(&format!("n starts case {} (2 of 3 in cases.json)", ids[1])), "{said}");
        let log_before = app.log.len();
        let effects = update(&mut app, Action::Command(Command::Next));
        assert!(
            matches!(&effects[..], [Effect::Begin { series, scenario: 0 }, Effect::Prepare, Effect::Journal]
                if series.index == 1),
            "{effects:?}"
        );
        assert_eq!((app.case.id.as_str(), app.scenario, app.series.index), (ids[1].as_str(), 0, 1));
        assert_eq!(app.phase, Phase::Preparing);
        assert!(app.plan.is_none() && app.transcript.is_empty() && app.robot.placed.is_empty());
        assert!(app.log.len() > log_before, "the log goes on");

        // The second case has two scenarios: after its first, n starts its second.
        to_plan(&mut app, effects);
        accept_and_finish(&mut app);
        assert!(app.log.last().unwrap().contains(&format!("n starts scenario 1 of case {}", ids[1])));
        let effects = update(&mut app, Action::Command(Command::Next));
        assert!(matches!(&effects[..], [Effect::Begin { scenario: 1, .. }, ..]), "{effects:?}");
        assert_eq!((app.case.id.as_str(), app.scenario, &app.phase), (ids[1].as_str(), 1, &Phase::Preparing));
        assert_eq!(app.scenario().objects_to_put_away, app.case.scenarios[1].objects_to_put_away);

        // After its second scenario comes the last case; after that, nothing.
        to_plan(&mut app, effects);
        accept_and_finish(&mut app);
        update(&mut app, Action::Command(Command::Next));
        assert_eq!((app.case.id.as_str(), app.scenario), (ids[2].as_str(), 0));
        app.phase = Phase::Done;
        assert_eq!((n(&app), app.upcoming()), (None, None));
        app.say_whats_next();
        assert!(app.log.last().unwrap().contains("that was the last case of cases.json (3 cases)"));
        assert!(update(&mut app, Action::Command(Command::Next)).is_empty());
        assert_eq!(app.case.id, ids[2]);
    }
}
