//! Quitting while the robot works: the robot is never left unsupervised without the operator
//! saying so. `q` or Ctrl-C opens a box with three choices (cancel after the action under way,
//! e-stop now, leave it running); the console sends what was chosen and, for the first two,
//! waits for the robot's plan to end, so that every placement it finished reaches the journal,
//! before it exits. A plan left running is named in the journal, and `tui --resume` follows it
//! again. Part of `app::update`: it changes the state and returns the work to start.

use super::app::{App, Effect, Leaving, Phase};
use super::command::{Choice, Command};
use super::robot::Control;

impl App {
    /// The quit keys: Ctrl-C, the box's choices, and `y`/`n` once nothing runs.
    pub(super) fn leave(&mut self, c: Command) -> Vec<Effect> {
        match (c, self.leaving) {
            (Command::ForceQuit, None) if self.robot_busy() => {
                self.leaving = Some(Leaving::Asking);
                self.interrupted = true;
                self.say("Ctrl-C while the robot works: say what becomes of it (Ctrl-C again: e-stop and quit)");
                Vec::new()
            }
            (Command::ForceQuit, Some(Leaving::Asking)) if self.robot_busy() => {
                self.interrupted = true;
                self.leave(Command::Leave(Choice::Estop))
            }
            (Command::ForceQuit, Some(Leaving::AfterCancel | Leaving::AfterEstop)) => {
                self.say(match &self.robot.plan_id {
                    Some(id) => format!(
                        "quit without waiting for the robot: plan {id} may still be running; `tui --resume` follows it"
                    ),
                    None => "quit without waiting for the robot".to_string(),
                });
                self.interrupted = true;
                self.quit = true;
                vec![Effect::Journal]
            }
            (Command::ForceQuit, _) => {
                self.interrupted = true;
                self.quit = true;
                Vec::new()
            }
            (Command::QuitNow, Some(Leaving::Asking)) if !self.robot_busy() => {
                self.quit = true;
                Vec::new()
            }
            (Command::KeepWorking, Some(Leaving::Asking)) => {
                self.leaving = None;
                self.interrupted = false;
                self.say(if self.robot_busy() { "not quitting: the robot carries on" } else { "not quitting" });
                Vec::new()
            }
            (Command::Leave(choice), Some(Leaving::Asking)) if self.robot_busy() => self.chosen(choice),
            // While waiting for a cancel to take effect the operator may still stop the robot.
            (Command::Leave(Choice::Estop), Some(Leaving::AfterCancel)) => self.chosen(Choice::Estop),
            _ => Vec::new(),
        }
    }

    fn chosen(&mut self, choice: Choice) -> Vec<Effect> {
        let running = matches!(self.phase, Phase::Executing);
        match choice {
            Choice::Cancel if running => {
                self.say("quitting once the action under way ends: the plan is cancelled after it");
                self.leaving = Some(Leaving::AfterCancel);
                vec![Effect::Robot(Control::Cancel)]
            }
            Choice::Cancel => {
                self.say("quitting: no plan runs at the robot (the rest was being planned again)");
                self.quit = true;
                Vec::new()
            }
            Choice::Estop => {
                self.robot.estopped = true;
                self.say("robot: EMERGENCY STOP sent; quitting once the robot has stopped");
                self.leaving = Some(Leaving::AfterEstop);
                vec![Effect::Robot(Control::Estop)]
            }
            Choice::Running => {
                self.say(match &self.robot.plan_id {
                    Some(id) => format!("quitting: plan {id} is left running at the robot; `tui --resume` follows it"),
                    None => "quitting: no plan runs at the robot (the rest was being planned again)".to_string(),
                });
                self.quit = true;
                vec![Effect::Journal]
            }
        }
    }

    /// Whether the console waits for the robot's plan to end before it quits.
    pub(super) fn quitting_after_robot(&self) -> bool {
        matches!(self.leaving, Some(Leaving::AfterCancel | Leaving::AfterEstop))
    }

    /// The plan ended while the console waited to quit: what it led to is not started (no
    /// replanning, no next plan); only the journal is written, then the console quits.
    pub(super) fn quit_after_robot(&mut self, effects: Vec<Effect>) -> Vec<Effect> {
        self.say(format!("robot: the plan has ended with {} placed; quitting", self.placed_count()));
        self.quit = true;
        let mut kept: Vec<Effect> = effects.into_iter().filter(|e| matches!(e, Effect::Journal)).collect();
        if kept.is_empty() {
            kept.push(Effect::Journal);
        }
        kept
    }
}
