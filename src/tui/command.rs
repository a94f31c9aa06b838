//! What the operator's keys mean, apart from which key means it when: the commands the console's
//! state takes (`app::update`), the key table binds (`keys`) and the line console reads as words
//! (`plain`). Knows nothing of the state: the key table judges that, and `update` acts on it.

use super::focus::Step;
use super::scroll::Move;

/// What a key press (or a line of the line console) means.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Command {
    Yes,
    No,
    Skip,
    Undo,
    Accept,
    Help,
    Close,
    Quit,
    /// Quit after all, once the robot's plan has ended under the box that asked.
    QuitNow,
    /// Do not quit: the robot carries on.
    KeepWorking,
    /// Quit while the robot works, with what becomes of it.
    Leave(Choice),
    ForceQuit,
    /// Stop the engine's work in progress (a language model's requests too).
    Cancel,
    /// Prepare again, after preparing failed or was cancelled.
    Retry,
    /// Something for the robot: cancel, e-stop, and what to do after a failure or a stop.
    Robot(RobotCommand),
    /// After the plan finished: a new session on the next scenario, or the next case.
    Next,
    /// Scroll the focused pane.
    Scroll(Move),
    /// Move the focus to another pane that scrolls.
    Focus(Step),
    /// Write over the unfinished journal found at start (this session replaces it).
    StartAfresh,
}

/// What becomes of the robot when the console quits while it works.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Choice {
    /// Cancel the plan after the action under way; quit when it has ended.
    Cancel,
    /// The emergency stop, now; quit when the robot has stopped.
    Estop,
    /// Quit and leave the plan running at the robot (a bridge that outlives the console).
    Running,
}

/// What the operator asks of the robot (or of the plan it runs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RobotCommand {
    Cancel,
    Estop,
    Reset,
    Retry,
    Replan,
    Skip,
    /// After a stop: send the rest of the plan.
    Continue,
}
