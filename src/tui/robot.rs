//! What the console knows of the robot: what it has placed (over every plan sent; the journal
//! keeps it, so a resume never sends it again), what the operator left on the counter, the plan
//! it runs, how its link stands, and the controls the operator can send it. The closed loop that
//! changes these is `robot_loop`'s part of `app::update`; nothing here knows the console's state.

use crate::fridge::{Home, ObjectId};
use crate::world::Placement;

use super::journal::{self, Running};

/// The robot's side of the session.
#[derive(Clone, Debug, Default)]
pub struct Robot {
    /// Placements the robot has finished, in order, over every plan sent. The plan on the map
    /// always begins with them.
    pub placed: Vec<Placement>,
    /// Objects the operator chose to leave on the counter after their action failed.
    pub skipped: Vec<ObjectId>,
    /// The placements of the plan last sent, as the robot's progress numbers them.
    pub sent: Vec<Placement>,
    /// The object the robot is placing now.
    pub running: Option<ObjectId>,
    /// Plans sent so far: part of each plan's id, so that a retry is a new plan while a plan
    /// sent again after a lost answer is the same one.
    pub attempts: u64,
    /// The emergency stop was sent and not reset.
    pub estopped: bool,
    /// Why the robot stopped, while it waits.
    pub halted: Option<String>,
    /// The bridge's id of the plan the robot runs now (the journal names it, so that a resume
    /// follows it).
    pub plan_id: Option<String>,
    /// The robot is behind a bridge that outlives the console (not the simulator in process):
    /// a plan can be left running at it.
    pub remote: bool,
    /// What the console found when it first asked the bridge (the status badge).
    pub link: Link,
    /// The bridge does not answer and the console is trying again: the try, and why.
    pub connecting: Option<(u32, String)>,
    /// A plan left running by an earlier console (from `--resume`): its id and placements, to
    /// follow instead of sending a new plan once the answers are replayed.
    pub adopt: Option<(String, Vec<Placement>)>,
}

impl Robot {
    /// The plan the robot runs now, as the journal writes it.
    pub fn running(&self, home: &Home) -> Option<Running> {
        self.plan_id.as_ref().map(|plan| Running { plan: plan.clone(), sent: journal::placed(home, &self.sent) })
    }
}

/// What the console knows of its link to the robot.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum Link {
    /// Not asked yet.
    #[default]
    Unknown,
    /// The simulator, in process.
    Simulator,
    /// The bridge answered with the token: its robot's kind, whether the robot answers it, and
    /// whether its e-stop is latched.
    Up { robot: String, robot_ok: bool, estopped: bool },
    /// The bridge could not be used: what failed and what to do.
    Down(String),
}

/// What the operator can ask of the robot itself (not of a plan's content).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    Cancel,
    Estop,
    Reset,
}

impl Control {
    pub fn name(self) -> &'static str {
        match self {
            Control::Cancel => "cancelling the plan",
            Control::Estop => "the emergency stop",
            Control::Reset => "resetting the emergency stop",
        }
    }
}
