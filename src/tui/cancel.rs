//! Cancelling the engine's work (`c` while it prepares, takes an answer in or plans): the state
//! goes back at once to where the operator can act, and the log says so and what can be done
//! next; the runner aborts the work's task and drops whatever it still sends (`Runner`,
//! `Action::Engine`), so nothing of it acts later. `r` starts the work again. Part of
//! `app::update`: it changes the state and returns the work to start.

use super::app::{App, Effect, Phase};

impl App {
    /// `c` while the engine works: back to before that work, at once.
    pub(super) fn cancel(&mut self) -> Vec<Effect> {
        let mut effects = vec![Effect::Cancel];
        match self.phase {
            Phase::Preparing => {
                self.phase = Phase::Cancelled;
                self.say("cancelled: the engine stopped preparing; r prepares again, q quits");
                self.refuse_waiting("preparing was cancelled");
            }
            Phase::Thinking(q) => {
                let n = self.asked();
                self.transcript.pop();
                self.phase = Phase::Asking(q);
                self.say(format!("cancelled: answer {n} was not taken in; question {n} is asked again"));
                self.refuse_waiting("the answer before them was cancelled");
                effects.extend(self.journal());
            }
            Phase::Planning(reason) => {
                self.phase = Phase::PlanShown(reason);
                self.say("cancelled: no plan was made; r plans again, u takes back the last answer");
            }
            _ => return Vec::new(),
        }
        effects
    }

    /// `r` after preparing failed or was cancelled: prepare again; after planning failed or was
    /// cancelled: plan again.
    pub(super) fn retry(&mut self) -> Vec<Effect> {
        match (&self.phase, &self.session) {
            (Phase::Failed | Phase::Cancelled, None) => {
                self.phase = Phase::Preparing;
                self.error = None;
                self.say("preparing again");
                vec![Effect::Prepare]
            }
            (&Phase::PlanShown(reason), Some(session)) if self.plan.is_none() => {
                let effect = Effect::Plan { session: Box::new(session.clone()), placed: self.robot.placed.clone() };
                self.phase = Phase::Planning(reason);
                self.error = None;
                self.say("planning again");
                vec![effect]
            }
            _ => Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use crate::learner::LearnerConfig;
    use crate::tui::app::{Action, Effect, Phase, update};
    use crate::tui::command::Command;
    use crate::tui::keys::command_for;
    use crate::tui::runner::{Runner, Worker, of_run};
    use crate::tui::view::tests::{key, new_app, prepared, press, stopped};

    fn last_line(app: &crate::tui::app::App) -> &str {
        app.log.last().map_or("", String::as_str)
    }

    #[test]
    fn c_while_preparing_goes_back_at_once_says_so_and_r_prepares_again() {
        let mut app = new_app();
        assert_eq!(command_for(&app, key('c')), Some(Command::Cancel));
        let effects = update(&mut app, Action::Command(Command::Cancel));
        assert!(matches!(effects.as_slice(), [Effect::Cancel]), "{effects:?}");
        // Not an error: no box, and the log says what can be done next.
        assert_eq!((&app.phase, &app.error), (&Phase::Cancelled, &None));
        assert!(last_line(&app).contains("cancelled") && last_line(&app).contains("r prepares again"), "{:?}", app.log);
        assert_eq!(command_for(&app, key('c')), None, "nothing runs to cancel");
        assert_eq!(command_for(&app, key('y')), None, "no answer is typed ahead for a session that is not coming");
        assert_eq!(command_for(&app, key('r')), Some(Command::Retry));
        press(&mut app, Command::Retry);
        assert!(matches!(app.phase, Phase::Asking(_)), "{:?}", app.phase);
    }

    #[test]
    fn c_while_an_answer_is_taken_in_asks_the_same_question_again_and_rewrites_the_journal() {
        let mut app = prepared();
        let Phase::Asking(q) = app.phase else { unreachable!() };
        update(&mut app, Action::Command(Command::Yes));
        assert_eq!((&app.phase, app.asked()), (&Phase::Thinking(q), 1));
        // An answer typed ahead meanwhile was for a question after this one: it goes too.
        update(&mut app, Action::Command(Command::No));
        let effects = update(&mut app, Action::Command(Command::Cancel));
        assert!(matches!(effects.as_slice(), [Effect::Cancel, Effect::Journal]), "{effects:?}");
        assert_eq!((&app.phase, app.asked(), app.ahead.len()), (&Phase::Asking(q), 0, 0));
        assert!(app.log.iter().any(|l| l.contains("answer 1 was not taken in")), "{:?}", app.log);
        assert_eq!(command_for(&app, key('y')), Some(Command::Yes), "the question waits for its answer again");
    }

    #[test]
    fn c_while_planning_leaves_no_plan_and_r_plans_again() {
        let mut app = stopped();
        let Phase::PlanShown(reason) = app.phase else { unreachable!() };
        let (planned, asked) = (app.plan.take(), app.asked());
        app.phase = Phase::Planning(reason);
        let effects = update(&mut app, Action::Command(Command::Cancel));
        assert!(matches!(effects.as_slice(), [Effect::Cancel]), "{effects:?}");
        assert_eq!((&app.phase, &app.plan), (&Phase::PlanShown(reason), &None));
        assert!(last_line(&app).contains("r plans again"), "{:?}", app.log);
        assert_eq!(command_for(&app, key('a')), None, "there is no plan to accept");
        assert_eq!(command_for(&app, key('r')), Some(Command::Retry));
        press(&mut app, Command::Retry);
        assert_eq!((&app.phase, &app.plan, app.asked()), (&Phase::PlanShown(reason), &planned, asked));
    }

    /// The engine's own work, for a runner.
    fn worker(app: &crate::tui::app::App, reasoner: crate::reasoner::chosen::Chosen) -> Worker {
        Worker::new(reasoner, LearnerConfig::default(), app.home, app.case.clone(), app.scenario, Duration::ZERO)
    }

    #[test]
    fn what_cancelled_work_sends_afterwards_is_dropped_and_the_next_run_is_taken() {
        let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
        rt.block_on(async {
            let mut app = new_app();
            let w = worker(&app, crate::reasoner::embedded::Embedded::default().into());
            let Some(Action::Prepared(Ok(session))) = w.perform(Effect::Prepare).await else { panic!() };
            let mut runner = Runner::new(w, None);
            runner.start(vec![Effect::Prepare], &app);
            runner.apply(&mut app, Action::Command(Command::Cancel));
            assert_eq!(app.phase, Phase::Cancelled);
            // Work that had no await to stop at finishes its step and sends: it is dropped.
            runner.apply(&mut app, of_run(0, Action::Prepared(Ok(session.clone()))));
            assert_eq!(app.phase, Phase::Cancelled, "the cancelled run's result does not act");
            runner.apply(&mut app, Action::Command(Command::Retry));
            runner.until(&mut app, |a| matches!(a.phase, Phase::Asking(_))).await;
            let prepared = app.log.iter().filter(|l| l.contains(" candidates, ")).count();
            assert_eq!(prepared, 1, "{:?}", app.log);
            // The run after the cancel is taken.
            runner.apply(&mut app, Action::Command(Command::Yes));
            runner.apply(&mut app, of_run(1, Action::Answered(Ok(session))));
            assert!(matches!(app.phase, Phase::Asking(_)), "{:?}", app.phase);
        });
    }

    #[test]
    fn cancel_aborts_a_language_models_request_in_flight_and_r_prepares_again() {
        use crate::llm::LlmConfig;
        use crate::llm::fault::{FaultServer, Reply};
        use crate::reasoner::chosen::Chosen;
        use crate::reasoner::embedded::EmbeddedConfig;
        use crate::reasoner::llm::LlmReasoner;
        let rt = tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().unwrap();
        rt.block_on(async {
            // The first request hangs; those after the cancel are answered with nonsense, so the
            // retry falls back to the engine's candidates and prepares.
            let nonsense = Reply::text("no JSON here");
            let server = FaultServer::start([Reply::Hang, nonsense.clone(), nonsense.clone(), nonsense]).await;
            let config = LlmConfig { url: server.url(), cache_dir: None, ..LlmConfig::default() };
            let reasoner = LlmReasoner::new(config, EmbeddedConfig::default()).unwrap();
            let mut app = new_app();
            let mut runner = Runner::new(worker(&app, Chosen::Llm(std::sync::Arc::new(reasoner))), None);
            runner.start(vec![Effect::Prepare], &app);
            let task = runner.engine[0].clone();
            while server.count() == 0 {
                tokio::time::sleep(Duration::from_millis(5)).await;
            }
            runner.apply(&mut app, Action::Command(Command::Cancel));
            assert_eq!(app.phase, Phase::Cancelled, "at once, not when the model answers");
            while !task.is_finished() {
                tokio::time::sleep(Duration::from_millis(5)).await;
            }
            runner.apply(&mut app, Action::Command(Command::Retry));
            runner.until(&mut app, |a| matches!(a.phase, Phase::Asking(_) | Phase::Failed)).await;
            assert!(matches!(app.phase, Phase::Asking(_)), "{:?} {:?}", app.phase, app.log);
            assert!(app.error.is_none(), "an aborted task is not a failure: {:?}", app.error);
        });
    }
}
