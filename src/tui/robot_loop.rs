//! The console's closed loop with the robot: what the console does when the robot starts,
//! places, fails, meets a fridge a person changed, or is stopped, and what the operator's robot
//! keys do. Part of `app::update`: it changes the state (`App::robot`, what `robot` holds) and
//! returns the work to start; it draws nothing and talks to no robot itself.

use crate::bridge::link::{Checked, Fridge, Outcome, Progress, Unusable};
use crate::fridge::ObjectId;
use crate::world::Placement;

use super::app::{App, Effect, Phase, PlanView};
use super::command::RobotCommand;
use super::robot::{Control, Link};

impl App {
    /// How many placements of the plan are in the fridge (the plan's first ones).
    pub fn placed_count(&self) -> usize {
        self.robot.placed.len()
    }

    /// The placements still to do.
    pub fn rest(&self) -> &[Placement] {
        self.plan.as_ref().map_or(&[], |p| p.placements.get(self.placed_count()..).unwrap_or(&[]))
    }

    /// The fridge as the console believes it is now: the case's objects and what the robot
    /// placed in it; on the counter, every object to put away that is not placed yet.
    pub fn expected(&self) -> Fridge {
        let mut placed = self.world.placed.clone();
        placed.extend(self.robot.placed.iter().copied());
        let counter = self
            .scenario()
            .objects_to_put_away
            .iter()
            .copied()
            .filter(|&o| !placed.iter().any(|p| p.object == o))
            .collect();
        Fridge { placed, counter }
    }

    /// Sends what is left of the plan, or finishes when nothing is.
    pub(super) fn send_rest(&mut self) -> Vec<Effect> {
        let rest = self.rest().to_vec();
        if rest.is_empty() {
            self.say("robot: every placement done");
            self.phase = Phase::Done;
            self.say_whats_next();
            // Written as finished: nothing is left to resume.
            return self.journal();
        }
        self.robot.attempts += 1;
        self.robot.halted = None;
        self.robot.running = None;
        self.robot.sent = rest.clone();
        self.phase = Phase::Executing;
        vec![Effect::Execute { send: rest, expected: self.expected(), attempt: self.robot.attempts }]
    }

    /// The rest of the plan, made again from the fridge as the robot sees it.
    fn replan(&mut self) -> Vec<Effect> {
        let Some(session) = &self.session else { return Vec::new() };
        let mut remaining: Vec<ObjectId> = self.rest().iter().map(|p| p.object).collect();
        remaining.extend(self.plan.as_ref().map_or(&[][..], |p| &p.unplaced).iter().copied());
        // What the robot placed is planned again if a person put it back on the counter (the
        // worker plans only what the robot sees there).
        remaining.extend(self.robot.placed.iter().map(|p| p.object));
        remaining.retain(|o| !self.robot.skipped.contains(o));
        let effect = Effect::Replan { session: Box::new(session.clone()), remaining };
        self.phase = Phase::Replanning;
        vec![effect]
    }

    fn name(&self, o: ObjectId) -> String {
        self.home.name(o).to_string()
    }

    /// What the bridge said when the console first asked it: the badge, and a line that says
    /// what is wrong and what to do.
    pub(super) fn checked(&mut self, result: Result<Checked, Unusable>) -> Vec<Effect> {
        match result {
            Ok(c) => {
                let robot = match &c.robot_ok {
                    Ok(()) => "its robot answers".to_string(),
                    Err(why) => format!("but its robot does not answer ({why})"),
                };
                self.say(format!("robot: the bridge answers and takes the token ({}); {robot}", c.robot));
                if c.estopped {
                    self.say(
                        "warning: robot: the bridge's emergency stop is latched: it refuses plans until it is reset",
                    );
                }
                self.robot.link = Link::Up { robot: c.robot, robot_ok: c.robot_ok.is_ok(), estopped: c.estopped };
            }
            Err(u) => {
                self.say(format!("warning: robot: {}", u.message));
                self.robot.link = Link::Down(u.cause.to_string());
            }
        }
        Vec::new()
    }

    /// A plan left running by an earlier console (`--resume`), followed instead of sending a
    /// new one: the plan on the map is what the robot finished and that plan's placements.
    pub(super) fn adopt(&mut self, id: String, sent: Vec<Placement>) -> Vec<Effect> {
        // The plan's events are followed from its first, so what it placed is said placed again:
        // the fridge the console expects is the one before the plan.
        self.robot.placed.retain(|p| !sent.iter().any(|s| s.object == p.object));
        let mut placements = self.robot.placed.clone();
        placements.extend(sent.iter().copied());
        self.plan = Some(PlanView { placements, ..PlanView::default() });
        self.say(format!(
            "robot: following plan {id}, left running by the console before ({}); c cancels it, e stops the robot",
            crate::words::count(sent.len(), "action")
        ));
        self.robot.attempts += 1;
        self.robot.halted = None;
        self.robot.running = None;
        self.robot.sent = sent.clone();
        self.robot.plan_id = Some(id.clone());
        self.phase = Phase::Executing;
        vec![Effect::Adopt { id, sent, expected: self.expected() }]
    }

    /// What the robot reported.
    pub(super) fn robot_progress(&mut self, progress: Progress) -> Vec<Effect> {
        if !matches!(self.phase, Phase::Executing) {
            return Vec::new();
        }
        self.robot.connecting = None;
        match progress {
            Progress::Submitted(id) => {
                self.say(format!("robot: plan {id} sent ({} actions)", self.robot.sent.len()));
                self.robot.plan_id = Some(id);
                vec![Effect::Journal]
            }
            Progress::Started(i) => {
                self.robot.running = self.robot.sent.get(i).map(|p| p.object);
                Vec::new()
            }
            Progress::Placed(i) => {
                let Some(&p) = self.robot.sent.get(i) else { return Vec::new() };
                if self.robot.placed.iter().any(|q| q.object == p.object) {
                    return Vec::new();
                }
                let at = self.placed_count();
                if let Some(plan) = self.plan.as_mut()
                    && let Some(j) = plan.placements[at..].iter().position(|q| q.object == p.object)
                {
                    plan.placements.remove(at + j);
                    plan.placements.insert(at, p);
                }
                self.robot.placed.push(p);
                self.robot.running = None;
                let total = self.plan.as_ref().map_or(0, |p| p.placements.len());
                self.say(format!(
                    "robot: placed {} on the {} ({} of {total})",
                    self.name(p.object),
                    self.home.place_words(p.location),
                    at + 1
                ));
                vec![Effect::Journal]
            }
            Progress::Changed(changes) => {
                self.say(format!("robot: the fridge changed: {}", changes.join(", ")));
                Vec::new()
            }
            Progress::Finished(end) => self.robot_finished(end),
        }
    }

    /// The plan's end: what it leads to, unless the console was waiting for it to quit. The
    /// journal no longer names it as running.
    fn robot_finished(&mut self, end: Outcome) -> Vec<Effect> {
        let had_plan = self.robot.plan_id.take().is_some();
        let mut effects = self.robot_ended(end);
        if self.quitting_after_robot() {
            return self.quit_after_robot(effects);
        }
        if had_plan && !effects.iter().any(|e| matches!(e, Effect::Journal)) {
            effects.push(Effect::Journal);
        }
        effects
    }

    fn robot_ended(&mut self, end: Outcome) -> Vec<Effect> {
        self.robot.running = None;
        self.robot.connecting = None;
        match end {
            Outcome::Done => self.send_rest(),
            Outcome::Changed if self.rest().is_empty() => {
                self.say("robot: nothing was left to put away; the fridge is as the log says");
                self.send_rest()
            }
            Outcome::Changed => {
                let names: Vec<String> = self.rest().iter().map(|p| self.name(p.object)).collect();
                self.say(format!(
                    "replanning the {} left ({}) from the fridge as observed",
                    crate::words::count(names.len(), "object"),
                    names.join(", ")
                ));
                self.replan()
            }
            Outcome::Failed { index, failure } => {
                let object = self.robot.sent.get(index).map(|p| p.object).or(self.rest().first().map(|p| p.object));
                let Some(object) = object else { return self.send_rest() };
                let message = format!("{}: {} ({})", self.name(object), failure.message, failure.reason);
                self.say(format!("robot: could not place {message}; r retries it, p replans the rest, s skips it"));
                self.phase = Phase::ActionFailed { object, message };
                Vec::new()
            }
            Outcome::Estopped { during } => {
                if let Some(object) = during.and_then(|i| self.robot.sent.get(i)).map(|p| p.object) {
                    self.say(format!(
                        "robot: the emergency stop halted it while it put away {}, which was not placed",
                        self.name(object)
                    ));
                }
                self.robot_ended(Outcome::Stopped("estop".into()))
            }
            Outcome::Stopped(reason) => {
                let why = match reason.as_str() {
                    "estop" => "emergency-stopped".to_string(),
                    "cancelled" => "the plan was cancelled".to_string(),
                    other => other.to_string(),
                };
                self.robot.estopped |= reason == "estop";
                self.say(format!("robot: stopped ({why}) with {} of {} placed", self.placed_count(), self.total()));
                self.robot.halted = Some(why);
                self.phase = Phase::Halted;
                if self.finished() {
                    self.say_whats_next();
                }
                Vec::new()
            }
            Outcome::Lost(e) => {
                self.robot.halted = Some("the bridge did not answer".into());
                self.phase = Phase::Halted;
                self.fail("robot", format!("{e}; nothing placed is lost: a sends the rest when the bridge is back"));
                Vec::new()
            }
        }
    }

    fn total(&self) -> usize {
        self.plan.as_ref().map_or(0, |p| p.placements.len())
    }

    /// The rest of the plan made again: the fridge as the robot saw it, and the new placements.
    pub(super) fn replanned(&mut self, result: Result<(Fridge, PlanView), String>) -> Vec<Effect> {
        if !matches!(self.phase, Phase::Replanning) {
            return Vec::new();
        }
        if self.quitting_after_robot() {
            self.phase = Phase::Halted;
            return self.quit_after_robot(Vec::new());
        }
        let (seen, new) = match result {
            Ok(r) => r,
            Err(e) => {
                self.robot.halted = Some("replanning failed".into());
                self.phase = Phase::Halted;
                self.fail("replanning", e);
                return Vec::new();
            }
        };
        // What the robot placed is where the robot sees it now: moved by a person, or back on
        // the counter, and then no longer placed (the new plan puts it away again).
        let back: Vec<String> = self
            .robot
            .placed
            .iter()
            .filter(|p| seen.counter.contains(&p.object))
            .map(|p| self.name(p.object))
            .collect();
        self.robot.placed.retain(|p| !seen.counter.contains(&p.object));
        for p in self.robot.placed.iter_mut() {
            if let Some(q) = seen.placed.iter().find(|q| q.object == p.object) {
                *p = *q;
            }
        }
        if !back.is_empty() {
            self.say(format!("robot: back on the counter, so planned again: {}", back.join(", ")));
        }
        let ours: Vec<ObjectId> = self.robot.placed.iter().map(|p| p.object).collect();
        self.world.placed = seen.placed.iter().copied().filter(|p| !ours.contains(&p.object)).collect();
        let planned: Vec<String> = new
            .placements
            .iter()
            .map(|p| format!("{} → {}", self.name(p.object), self.home.place_words(p.location)))
            .collect();
        let mut line = match planned.is_empty() {
            true => "replanned: nothing left to place".to_string(),
            false => format!("replanned: {}", planned.join(", ")),
        };
        if !new.unplaced.is_empty() {
            let names: Vec<String> = new.unplaced.iter().map(|&o| self.name(o)).collect();
            line.push_str(&format!("; did not fit: {}", names.join(", ")));
        }
        self.say(line);
        if let Some(plan) = self.plan.as_mut() {
            plan.placements = self.robot.placed.clone();
            plan.placements.extend(new.placements);
            plan.unplaced = new.unplaced;
            // The marks of what the robot placed stay; the new plan brings its own.
            let kept = &plan.placements;
            plan.against.retain(|a| kept.contains(&a.placement));
            plan.against.extend(new.against);
            plan.made = new.made;
        }
        let mut effects = self.send_rest();
        effects.push(Effect::Journal);
        effects
    }

    /// The answer to a control sent to the robot.
    pub(super) fn controlled(&mut self, control: Control, result: Result<(), String>) -> Vec<Effect> {
        let failed = result.is_err();
        match (control, result) {
            (Control::Reset, Ok(())) if self.rest().is_empty() && matches!(self.phase, Phase::Halted) => {
                self.robot.estopped = false;
                self.say("robot: the emergency stop is reset; nothing of the plan is left to send");
                self.say_whats_next();
            }
            (Control::Reset, Ok(())) => {
                self.robot.estopped = false;
                self.say("robot: the emergency stop is reset; a sends the rest of the plan");
            }
            (Control::Estop, Ok(())) => {
                self.say("robot: the emergency stop is in force");
                // No plan to wait for: the robot has stopped.
                if self.quitting_after_robot() && !matches!(self.phase, Phase::Executing) {
                    return self.quit_after_robot(Vec::new());
                }
            }
            (Control::Cancel, Ok(())) => {}
            (Control::Estop, Err(e)) => {
                self.robot.estopped = false;
                let more =
                    if self.quitting_after_robot() { "; the robot may still be moving: use its own stop" } else { "" };
                self.fail("robot", format!("{} did not reach the robot: {e}{more}", control.name()));
            }
            (_, Err(e)) => self.fail("robot", format!("{}: {e}", control.name())),
        }
        // What was sent to let the console quit did not take: the operator chooses again.
        if self.quitting_after_robot() && failed {
            self.leaving = Some(super::app::Leaving::Asking);
        }
        Vec::new()
    }

    /// The operator's commands to the robot.
    pub(super) fn robot_command(&mut self, c: RobotCommand) -> Vec<Effect> {
        match (c, self.phase.clone()) {
            (RobotCommand::Estop, _) => {
                self.robot.estopped = true;
                self.say("robot: EMERGENCY STOP sent");
                if !matches!(self.phase, Phase::Executing) {
                    self.robot.halted = Some("emergency-stopped".into());
                    self.phase = Phase::Halted;
                }
                vec![Effect::Robot(Control::Estop)]
            }
            (RobotCommand::Reset, Phase::Halted) if self.robot.estopped => vec![Effect::Robot(Control::Reset)],
            (RobotCommand::Cancel, Phase::Executing) => {
                self.say("robot: cancelling the plan; the action in progress completes");
                vec![Effect::Robot(Control::Cancel)]
            }
            (RobotCommand::Retry, Phase::ActionFailed { object, .. }) => {
                self.say(format!("robot: trying {} again", self.name(object)));
                self.send_rest()
            }
            (RobotCommand::Replan, Phase::ActionFailed { .. }) => {
                self.say("replanning the rest from the fridge as observed");
                self.replan()
            }
            (RobotCommand::Skip, Phase::ActionFailed { object, .. }) => {
                if let Some(plan) = self.plan.as_mut() {
                    plan.placements.retain(|p| p.object != object);
                }
                self.robot.skipped.push(object);
                self.say(format!("robot: skipped {}: it stays on the counter", self.name(object)));
                self.send_rest()
            }
            (RobotCommand::Continue, Phase::Halted) if !self.robot.estopped => {
                self.say(format!("robot: sending the rest ({} placements)", self.rest().len()));
                self.send_rest()
            }
            _ => Vec::new(),
        }
    }
}
