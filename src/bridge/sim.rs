//! The simulated robot: a case's scenario on the world model (its objects in the fridge, its
//! objects to put away on the counter), one action per `step`, checked as the world model checks
//! a placement (the object must be on the counter, the pose on its place's floor, the spot
//! free). A script injects faults (a grasp that fails, an object dropped on the way) and
//! disturbances (a person adds or takes out objects after the robot's n-th action: the paper's two
//! replanning examples). `hold` keeps every action at its start until released, so that tests
//! can act at a known point of a plan without timing it. `halt` (the emergency stop) stops the
//! motion at once: an action not yet placed never is, and its object stays on the counter (the
//! simulator does not model an object held in the gripper).

use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use futures::future::BoxFuture;
use serde::{Deserialize, Serialize};
use tokio::sync::watch;

use super::plans::Robot;
use super::pose::{foot, rect_at};
use super::{COUNTER, Failure, PlanAction, Pose, WorldObject};
use crate::dataset::Scenario;
use crate::fridge::{Home, Layout, Location, ObjectId};
use crate::world::fridge3d::Fridge3D;
use crate::world::{Placement, World, WorldError};

/// Something that goes wrong for the robot, once per entry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Fault {
    /// The gripper closes on nothing: the object stays on the counter.
    GraspFailure { object: String },
    /// The object slips on the way and ends back on the counter.
    Drop { object: String },
}

/// A person changing the fridge: objects put in (packed flush on their place) and taken
/// out (by name).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Disturbance {
    /// After how many of the robot's successful actions (counted over every plan) it happens;
    /// ignored for a change made now.
    #[serde(default)]
    pub after_actions: usize,
    #[serde(default)]
    pub add: Vec<Put>,
    #[serde(default)]
    pub remove: Vec<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Put {
    pub object: String,
    pub location: String,
}

/// What goes wrong and who interferes, as `--script FILE` and `POST /v1/sim/script` give it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Script {
    #[serde(default)]
    pub faults: Vec<Fault>,
    #[serde(default)]
    pub disturbances: Vec<Disturbance>,
    /// From now on the robot's perception is off by up to this many metres on each axis (drawn
    /// anew for every pose it reports), as a real robot's is; 0 to `MAX_POSE_NOISE`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pose_noise: Option<f64>,
}

/// The most pose noise a script may ask for (metres): beyond it, objects would seem to jump.
pub const MAX_POSE_NOISE: f64 = 0.02;

struct State {
    world: World,
    counter: Vec<ObjectId>,
    script: Script,
    /// The robot's successful actions so far.
    done: usize,
    /// How many times the robot was halted: an action started before a halt never places.
    halts: u64,
    /// When the last halt reached the robot (for `apricot bench bridge`).
    halted_at: Option<std::time::Instant>,
    /// How far off (metres) each reported pose may be, and the draws.
    noise: f64,
    rng: crate::rng::Rng,
}

/// The simulated robot (use it through `plans::Executor`).
pub struct SimRobot {
    home: &'static Home,
    fridge: Fridge3D,
    step: Duration,
    state: Mutex<State>,
    hold: watch::Sender<bool>,
}

/// A handle to drive a simulator from outside (tests, the server's sim endpoints).
#[derive(Clone)]
pub struct SimControl(Arc<SimRobot>);

impl SimRobot {
    /// The robot in front of `scenario`'s fridge with its objects to put away on the counter.
    pub fn new(
        home: &'static Home,
        fridge: Fridge3D,
        scenario: &Scenario,
        step: Duration,
    ) -> Result<SimRobot, WorldError> {
        let world = World::from_state(home, &scenario.initial)?;
        Ok(SimRobot {
            home,
            fridge,
            step,
            state: Mutex::new(State {
                world,
                counter: scenario.objects_to_put_away.clone(),
                script: Script::default(),
                done: 0,
                halts: 0,
                halted_at: None,
                noise: 0.0,
                rng: crate::rng::Rng::new(0x5eed),
            }),
            hold: watch::channel(false).0,
        })
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    fn object(&self, name: &str) -> Result<ObjectId, String> {
        self.home.id(name).ok_or_else(|| self.home.unknown(name))
    }

    /// A place of the fridge by its name.
    fn location(&self, text: &str) -> Result<Location, String> {
        let layout = &self.home.layout;
        layout.find(text).ok_or_else(|| {
            let first = layout.places().next().map(|l| layout.name(l)).unwrap_or_default();
            format!("'{text}' is not a place in the fridge (e.g. '{first}')")
        })
    }

    /// Adds `script`'s faults and disturbances to those waiting.
    pub fn add_script(&self, script: Script) -> Result<(), String> {
        for name in script.faults.iter().map(|f| match f {
            Fault::GraspFailure { object } | Fault::Drop { object } => object,
        }) {
            self.object(name).map_err(|e| format!("faults: {e}"))?;
        }
        for d in &script.disturbances {
            self.check(d)?;
        }
        if let Some(m) = script.pose_noise.filter(|m| !(0.0..=MAX_POSE_NOISE).contains(m)) {
            return Err(format!("pose_noise: {m} m is not from 0 to {MAX_POSE_NOISE} m"));
        }
        let mut state = self.lock();
        if let Some(m) = script.pose_noise {
            state.noise = m;
        }
        state.script.faults.extend(script.faults);
        state.script.disturbances.extend(script.disturbances);
        Ok(())
    }

    fn check(&self, d: &Disturbance) -> Result<(), String> {
        for p in &d.add {
            self.object(&p.object).map_err(|e| format!("add: {e}"))?;
            self.location(&p.location).map_err(|e| format!("add {}: {e}", p.object))?;
        }
        for name in &d.remove {
            self.object(name).map_err(|e| format!("remove: {e}"))?;
        }
        Ok(())
    }

    /// A person changes the fridge now; says what could not be done (an object with no room,
    /// one that is not there).
    pub fn disturb(&self, d: &Disturbance) -> Result<Vec<String>, String> {
        self.check(d)?;
        Ok(self.apply(&mut self.lock(), d))
    }

    fn apply(&self, state: &mut State, d: &Disturbance) -> Vec<String> {
        let mut problems = Vec::new();
        for name in &d.remove {
            let Ok(id) = self.object(name) else { continue };
            match state.world.placed.iter().position(|p| p.object == id) {
                Some(i) => drop(state.world.placed.remove(i)),
                None => problems.push(format!("{name} is not in the fridge")),
            }
        }
        for put in &d.add {
            let (Ok(id), Ok(location)) = (self.object(&put.object), self.location(&put.location)) else { continue };
            let info = self.home.get(id);
            match state.world.flush(location, info.width, info.height) {
                Ok(rect) => state.world.placed.push(Placement { object: id, location, rect }),
                Err(why) => problems.push(format!("{} on the {}: {why}", put.object, self.home.place_name(location))),
            }
        }
        problems
    }

    /// Holds every action at its start (`true`) or lets them go.
    pub fn hold(&self, on: bool) {
        self.hold.send_replace(on);
    }

    /// Stops the robot: whatever action is in motion never places its object.
    pub fn halt(&self) {
        let mut state = self.lock();
        state.halts += 1;
        state.halted_at = Some(std::time::Instant::now());
    }

    /// When the last halt reached the robot.
    pub fn halted_at(&self) -> Option<std::time::Instant> {
        self.lock().halted_at
    }

    /// Takes the action begun after `halts` halts on the world, or says why not.
    fn place(&self, action: &PlanAction, halts: u64) -> Result<(), Failure> {
        let id = self.object(&action.object).map_err(|e| Failure::new("unknown-object", e))?;
        let location = self.location(&action.location).map_err(|e| Failure::new("bad-location", e))?;
        let mut state = self.lock();
        if state.halts != halts {
            return Err(Failure::new(
                "estopped",
                format!("the robot was halted: {} is still on the counter", action.object),
            ));
        }
        let Some(on_counter) = state.counter.iter().position(|&o| o == id) else {
            return Err(Failure::new("not-on-counter", format!("{} is not on the counter", action.object)));
        };
        let fault = state.script.faults.iter().position(|f| match f {
            Fault::GraspFailure { object } | Fault::Drop { object } => object == &action.object,
        });
        if let Some(f) = fault {
            return Err(match state.script.faults.remove(f) {
                Fault::GraspFailure { .. } => Failure::new(
                    "grasp-failed",
                    format!("the gripper closed on nothing: {} is still on the counter", action.object),
                ),
                Fault::Drop { .. } => Failure::new(
                    "dropped",
                    format!("{} slipped from the gripper and is back on the counter", action.object),
                ),
            });
        }
        let rect = rect_at(&self.fridge, self.home, id, location, action.pose)
            .map_err(|e| Failure::new("bad-pose", format!("{}: {e}", action.object)))?;
        let area = state.world.area(location);
        let place = self.home.place_name(location);
        let inside =
            rect.x >= area.left - crate::geometry::TOUCH && rect.x + rect.w <= area.right + crate::geometry::TOUCH;
        // A plan made from noisy poses may overlap a neighbour by up to the noise: the object
        // nudges it that far aside, as on a real shelf.
        let nudge = (state.noise / self.fridge.metres_per_unit()).min(rect.w / 4.0);
        let core = crate::world::Rect { x: rect.x + nudge, w: rect.w - 2.0 * nudge, ..rect };
        if !inside || !state.world.fits(&core) {
            let why = match state.world.flush(location, rect.w, rect.h) {
                Err(no_room) => no_room.to_string(),
                Ok(_) => format!("the spot at x = {:.3} is taken or sticks out of the {place}", rect.x),
            };
            return Err(Failure::new("no-room", format!("{} on the {place}: {why}", action.object)));
        }
        state.counter.remove(on_counter);
        state.world.placed.push(Placement { object: id, location, rect });
        state.done += 1;
        let done = state.done;
        let due: Vec<Disturbance> =
            state.script.disturbances.iter().filter(|d| d.after_actions == done).cloned().collect();
        state.script.disturbances.retain(|d| d.after_actions != done);
        for d in &due {
            for problem in self.apply(&mut state, d) {
                tracing::warn!("simulated person: {problem}");
            }
        }
        Ok(())
    }
}

impl Robot for Arc<SimRobot> {
    fn kind(&self) -> &'static str {
        "sim"
    }

    fn skills(&self) -> Vec<String> {
        ["move", "pick", "place"].map(String::from).to_vec()
    }

    fn fridge(&self) -> &Fridge3D {
        &self.fridge
    }

    fn layout(&self) -> &Layout {
        &self.home.layout
    }

    fn observe(&self) -> BoxFuture<'_, Result<Vec<WorldObject>, String>> {
        Box::pin(async move {
            let mut state = self.lock();
            let State { world, rng, noise, .. } = &mut *state;
            let mut off = || (rng.unit() * 2.0 - 1.0) * *noise;
            let mut out: Vec<WorldObject> = world
                .placed
                .iter()
                .map(|p| WorldObject {
                    name: self.home.name(p.object).into(),
                    location: self.home.place_name(p.location).into(),
                    pose: Some(foot(&self.fridge, &self.home.layout, p)).map(|f| Pose {
                        x: f.x + off(),
                        y: f.y + off(),
                        z: f.z + off(),
                    }),
                })
                .collect();
            out.extend(state.counter.iter().map(|&o| WorldObject {
                name: self.home.name(o).into(),
                location: COUNTER.into(),
                pose: None,
            }));
            Ok(out)
        })
    }

    fn act<'a>(&'a self, action: &'a PlanAction) -> BoxFuture<'a, Result<(), Failure>> {
        Box::pin(async move {
            let halts = self.lock().halts;
            let mut hold = self.hold.subscribe();
            // A closed channel cannot happen (the robot owns the sender); go on if it did.
            let _ = hold.wait_for(|held| !held).await;
            tokio::time::sleep(self.step).await;
            self.place(action, halts)
        })
    }

    fn halt(&self) -> BoxFuture<'_, Result<(), String>> {
        Box::pin(async move {
            SimRobot::halt(self);
            Ok(())
        })
    }
}

/// The simulator behind protocol v1: its plans and a handle to script it.
pub type SimBridge = super::plans::Executor<Arc<SimRobot>>;

/// A simulated robot in `home`'s fridge (its places boxed by its 3D fridge, `Fridge3D::for_layout`) before
/// `scenario`, `step` per action.
pub fn simulator(home: &'static Home, scenario: &Scenario, step: Duration) -> Result<(SimBridge, SimControl), String> {
    simulator_within(home, scenario, step, super::DEFAULT_POSE_TOLERANCE, None)
}

/// As [`simulator`], poses within `tolerance` metres the same place, and its plans kept in the
/// journal in `state` when given (`plans::Executor::durable`).
pub fn simulator_within(
    home: &'static Home,
    scenario: &Scenario,
    step: Duration,
    tolerance: f64,
    state: Option<&std::path::Path>,
) -> Result<(SimBridge, SimControl), String> {
    let fridge = Fridge3D::for_layout(&home.layout).map_err(|e| e.to_string())?;
    let robot = Arc::new(SimRobot::new(home, fridge, scenario, step).map_err(|e| format!("the scenario: {e}"))?);
    let bridge = match state {
        Some(dir) => super::plans::Executor::durable(robot.clone(), tolerance, dir)?,
        None => super::plans::Executor::with_pose_tolerance(robot.clone(), tolerance),
    };
    Ok((bridge, SimControl(robot)))
}

impl SimControl {
    pub fn robot(&self) -> &Arc<SimRobot> {
        &self.0
    }
}

/// A robot whose faults, people and pace tests can script: the simulator, or a fake robot
/// behind the ROS 1 peer. The server's `/v1/sim/...` endpoints drive it.
pub trait Scripted: Send + Sync {
    fn script(&self, script: Script) -> BoxFuture<'_, Result<(), String>>;
    /// A person changes the fridge now; says what could not be done.
    fn disturb(&self, d: Disturbance) -> BoxFuture<'_, Result<Vec<String>, String>>;
    /// Holds every action at its start (`true`) or lets them go.
    fn hold(&self, on: bool) -> BoxFuture<'_, Result<(), String>>;
}

impl Scripted for SimControl {
    fn script(&self, script: Script) -> BoxFuture<'_, Result<(), String>> {
        Box::pin(async move { self.0.add_script(script) })
    }

    fn disturb(&self, d: Disturbance) -> BoxFuture<'_, Result<Vec<String>, String>> {
        Box::pin(async move { self.0.disturb(&d) })
    }

    fn hold(&self, on: bool) -> BoxFuture<'_, Result<(), String>> {
        Box::pin(async move {
            self.0.hold(on);
            Ok(())
        })
    }
}
