//! Sending part of a grounded plan to a robot through any `RobotBridge` and following it to its
//! end, as the console does in its closed loop: the world read first and held against what the
//! console expects (what a person changed is said, not run over), the placements turned into
//! actions with poses from the 3D fridge model, one submission under an id made of the world's
//! revision, the console's attempt and the actions (a plan sent again, by a console that lost its
//! answer, is the same plan and is never run twice), and the events turned into progress. After
//! each action the world is read again; a change the plan does not explain cancels the rest, so
//! that the console replans it. Knows nothing of the console: it reports through a callback.

use std::sync::Arc;
use std::time::Duration;

use futures::StreamExt;
use sha2::{Digest, Sha256};

use super::client::{HttpBridge, OnRetry, Patience};
use super::command::token_from_env;
use super::pose::{foot, rect_near};
use super::{
    BridgeError, COUNTER, EventKind, Failure, PlanAction, PlanRequest, PlanState, RobotBridge, WorldObject, WorldView,
    changes, plan_actions, same_pose,
};
use crate::dataset::Scenario;
use crate::fridge::{FridgeState, Home, Item, ObjectId};
use crate::world::Placement;
use crate::world::fridge3d::Fridge3D;

/// Where the console's robot is: `sim` (in process, before the case's scenario) or a bridge's URL.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    Sim,
    Url(String),
}

impl Target {
    pub fn parse(text: &str) -> Result<Target, String> {
        match text.trim() {
            "" | "sim" => Ok(Target::Sim),
            url if url.starts_with("http://") || url.starts_with("https://") => Ok(Target::Url(url.to_string())),
            other => Err(format!("'{other}' is neither sim nor a bridge's http:// or https:// address")),
        }
    }

    /// The bridge: a fresh simulator before `scenario` (`step` per action), or an HTTP client
    /// with the token from the environment that tells `on_retry` of each retry.
    pub fn connect(
        &self,
        home: &'static Home,
        scenario: &Scenario,
        step: Duration,
        on_retry: Option<OnRetry>,
    ) -> Result<Arc<dyn RobotBridge>, String> {
        match self {
            Target::Sim => Ok(Arc::new(super::sim::simulator(home, scenario, step)?.0)),
            Target::Url(url) => {
                let mut client =
                    HttpBridge::new(url, token_from_env(), Patience::default()).map_err(|e| e.to_string())?;
                if let Some(tell) = on_retry {
                    client = client.with_on_retry(tell);
                }
                Ok(Arc::new(client))
            }
        }
    }
}

/// What a bridge said when the console first asked it (`check`).
#[derive(Clone, Debug, PartialEq)]
pub struct Checked {
    /// The robot's kind (`sim`, `ros1`), from its capabilities.
    pub robot: String,
    /// Whether the robot answers the bridge, or what the bridge says is wrong with it.
    pub robot_ok: Result<(), String>,
    /// The bridge's emergency stop is latched: plans are refused until it is reset.
    pub estopped: bool,
}

/// Why a bridge could not be used, in a word for a badge, and in words with what to do.
#[derive(Clone, Debug, PartialEq)]
pub struct Unusable {
    pub cause: &'static str,
    pub message: String,
}

/// Asks the bridge at `url` once, at once (no retries), whether it answers and takes `token`:
/// its health (no token needed), then its capabilities (with the token).
pub async fn check(url: &str, token: Option<String>) -> Result<Checked, Unusable> {
    let patience = Patience { timeout: Duration::from_secs(5), attempts: 1, backoff: Duration::from_millis(50) };
    let unusable = |e: BridgeError| {
        let (cause, what) = match &e {
            BridgeError::Unreachable(_) => {
                ("unreachable", "; start the bridge (`apricot bridge serve`) or give --robot its address")
            }
            BridgeError::Timeout(_) => ("timeout", "; is that address a protocol v1 bridge?"),
            BridgeError::Unauthorized => ("token refused", ""),
            _ => ("not a bridge", "; is that address a protocol v1 bridge?"),
        };
        Unusable { cause, message: format!("{e}{what}") }
    };
    let bridge = HttpBridge::new(url, token.clone(), patience).map_err(unusable)?;
    let health = bridge.health().await.map_err(unusable)?;
    if token.is_none() {
        return Err(Unusable {
            cause: "no token",
            message: format!(
                "the bridge at {url} answers, but no token is set: set {} to the bridge's token",
                super::TOKEN_VAR
            ),
        });
    }
    let robot = bridge.capabilities().await.map_err(unusable)?.robot;
    // The robot's link as the bridge keeps it (a ROS peer reconnecting), then whether it answered.
    let link = health.get("link").filter(|l| l.get("state").and_then(|s| s.as_str()).is_some_and(|s| s != "up"));
    let robot_ok = match (link, health.get("robot").and_then(|r| r.as_str())) {
        (Some(l), _) => Err(l.get("summary").and_then(|s| s.as_str()).unwrap_or("its link is down").to_string()),
        (None, None | Some("ok")) => Ok(()),
        (None, Some(other)) => Err(other.to_string()),
    };
    let estopped = health.get("estopped").and_then(|e| e.as_bool()).unwrap_or(false);
    Ok(Checked { robot, robot_ok, estopped })
}

/// The fridge as the console believes it is (or as the robot saw it): what stands in it, and
/// what waits on the counter.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Fridge {
    pub placed: Vec<Placement>,
    pub counter: Vec<ObjectId>,
}

impl Fridge {
    /// The same, as a scenario: a simulator started before it shows this fridge.
    pub fn scenario(&self) -> Scenario {
        let mut initial = FridgeState::new();
        for p in &self.placed {
            initial.add(p.location, Item { object: p.object, position: Some([p.rect.x, p.rect.y]) });
        }
        Scenario { objects_to_put_away: self.counter.clone(), initial }
    }

    /// As the protocol's world objects, poses from `fridge`.
    fn objects(&self, fridge: &Fridge3D, home: &Home) -> Vec<WorldObject> {
        let mut out: Vec<WorldObject> = self
            .placed
            .iter()
            .map(|p| WorldObject {
                name: home.name(p.object).into(),
                location: home.place_name(p.location).into(),
                pose: Some(foot(fridge, &home.layout, p)),
            })
            .collect();
        out.extend(self.counter.iter().map(|&o| WorldObject {
            name: home.name(o).into(),
            location: COUNTER.into(),
            pose: None,
        }));
        out
    }

    /// The world a bridge reported, read into the console's terms; an object the catalog does
    /// not know, a place the layout does not have, or a pose off its place by more than the
    /// robot's `tolerance` (metres), is an error naming it.
    pub fn observed(world: &WorldView, fridge: &Fridge3D, home: &Home, tolerance: f64) -> Result<Fridge, String> {
        let mut out = Fridge::default();
        for (i, o) in world.objects.iter().enumerate() {
            let at = || format!("the robot's world (GET /v1/world), objects[{i}] '{}'", o.name);
            let id = home.id(&o.name).ok_or_else(|| format!("{}: {}", at(), home.unknown(&o.name)))?;
            if o.location == COUNTER {
                out.counter.push(id);
                continue;
            }
            let location = home
                .layout
                .find(&o.location)
                .ok_or_else(|| format!("{}: location '{}' is not a place in the fridge", at(), o.location))?;
            let pose = o.pose.ok_or_else(|| format!("{}: no pose on the {}", at(), home.place_name(location)))?;
            let rect = rect_near(fridge, home, id, location, pose, tolerance).map_err(|e| format!("{}: {e}", at()))?;
            out.placed.push(Placement { object: id, location, rect });
        }
        Ok(out)
    }
}

/// What the robot did, as it happens; an index counts the placements given to `execute`.
#[derive(Clone, Debug, PartialEq)]
pub enum Progress {
    /// The plan went to the bridge under this id.
    Submitted(String),
    /// The robot began placement `index`.
    Started(usize),
    /// Placement `index` is in the fridge (also said, before anything is sent, of a placement
    /// the robot's world already shows done).
    Placed(usize),
    /// The fridge changed in a way the plan does not explain: in words.
    Changed(Vec<String>),
    Finished(Outcome),
}

/// How a plan ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Every placement is in the fridge.
    Done,
    /// Placement `index` could not be taken (the ones after it were not run).
    Failed { index: usize, failure: Failure },
    /// The fridge is not what the plan expected (`Progress::Changed` said how): the rest needs a
    /// new plan from the world as it is.
    Changed,
    /// The plan was stopped before its end: `cancelled` or `estop`, as the bridge says.
    Stopped(String),
    /// The emergency stop ended the plan; `during`: the placement it halted in motion (not
    /// placed: the robot left it where the world now says).
    Estopped { during: Option<usize> },
    /// The bridge could not be asked (unreachable, silent, the token refused, a broken
    /// protocol): what failed, naming the endpoint.
    Lost(String),
}

/// The id of the plan that carries out `actions` for world `revision`, on the console's
/// `attempt`: their content, hashed.
fn plan_id(revision: u64, attempt: u64, actions: &[PlanAction]) -> String {
    let text = serde_json::to_string(actions).unwrap_or_default();
    let digest = Sha256::digest(format!("{revision}/{attempt}/{text}").as_bytes());
    format!("apricot-{}", digest.iter().take(12).map(|b| format!("{b:02x}")).collect::<String>())
}

/// Whether `o` stands where `action` puts its object, to within `tolerance` metres.
fn done_by(o: &WorldObject, action: &PlanAction, tolerance: f64) -> bool {
    o.name == action.object
        && o.location == action.location
        && o.pose.is_some_and(|p| same_pose(p, action.pose, tolerance))
}

/// What in `observed` neither `expected` nor the plan's own `actions` explain: each object the
/// plan has put where it planned counts as still on the counter, and counter objects the
/// console does not expect (someone's other shopping) are not its business. Poses within
/// `tolerance` metres are the same.
pub fn unexplained(
    expected: &[WorldObject],
    actions: &[PlanAction],
    observed: &[WorldObject],
    tolerance: f64,
) -> Vec<String> {
    let ours = |o: &WorldObject| expected.iter().any(|e| e.location == COUNTER && e.name == o.name);
    let seen: Vec<WorldObject> = observed
        .iter()
        .filter(|o| o.location != COUNTER || ours(o))
        .map(|o| match actions.iter().any(|a| done_by(o, a, tolerance)) {
            true => WorldObject { name: o.name.clone(), location: COUNTER.into(), pose: None },
            false => o.clone(),
        })
        .collect();
    changes(expected, &seen, tolerance)
}

/// Sends `placements` to `bridge` for a fridge that the console believes is `expected`, on its
/// `attempt`-th submission, and reports what happens until the end; stops early when `report`
/// returns false (nobody listens any more).
pub async fn execute(
    bridge: &dyn RobotBridge,
    home: &Home,
    expected: &Fridge,
    placements: &[Placement],
    attempt: u64,
    mut report: impl FnMut(Progress) -> bool,
) {
    let end = match Fridge3D::for_layout(&home.layout) {
        Ok(fridge) => follow(bridge, &fridge, home, expected, placements, attempt, &mut report).await,
        Err(e) => Outcome::Lost(format!("the 3D fridge model: {e}")),
    };
    report(Progress::Finished(end));
}

/// Reads the world and holds it against `expected`: the placements the robot has already done
/// (said as placed), or what changed.
async fn look(
    bridge: &dyn RobotBridge,
    expected: &[WorldObject],
    actions: &[PlanAction],
    tolerance: &mut Option<f64>,
    report: &mut impl FnMut(Progress) -> bool,
) -> Result<(WorldView, Vec<usize>), Outcome> {
    let world = bridge.world().await.map_err(|e| Outcome::Lost(e.to_string()))?;
    let tolerance = match *tolerance {
        Some(t) => t,
        None => *tolerance.insert(pose_tolerance(bridge).await.map_err(Outcome::Lost)?),
    };
    let changed = unexplained(expected, actions, &world.objects, tolerance);
    if !changed.is_empty() {
        report(Progress::Changed(changed));
        return Err(Outcome::Changed);
    }
    let done =
        (0..actions.len()).filter(|&i| world.objects.iter().any(|o| done_by(o, &actions[i], tolerance))).collect();
    Ok((world, done))
}

/// What the robot's perception is good to (its capabilities): poses that close are the same
/// place. A bridge without capabilities (404) has the default.
pub async fn pose_tolerance(bridge: &dyn RobotBridge) -> Result<f64, String> {
    match bridge.capabilities().await {
        Ok(c) => Ok(c.pose_tolerance),
        Err(BridgeError::NotFound(_)) => Ok(super::DEFAULT_POSE_TOLERANCE),
        Err(e) => Err(e.to_string()),
    }
}

/// What in the robot's world now the plan does not explain.
async fn noticed(
    bridge: &dyn RobotBridge,
    expected: &[WorldObject],
    actions: &[PlanAction],
    tolerance: f64,
) -> Result<Vec<String>, Outcome> {
    let world = bridge.world().await.map_err(|e| Outcome::Lost(e.to_string()))?;
    Ok(unexplained(expected, actions, &world.objects, tolerance))
}

async fn follow(
    bridge: &dyn RobotBridge,
    fridge: &Fridge3D,
    home: &Home,
    expected: &Fridge,
    placements: &[Placement],
    attempt: u64,
    report: &mut impl FnMut(Progress) -> bool,
) -> Outcome {
    let expected = expected.objects(fridge, home);
    let all = plan_actions(fridge, home, placements);
    let mut tolerance = None;
    // A plan for a world that changed between the look and the submission is refused: look again.
    let mut tries = 0;
    let (id, sent) = loop {
        let (world, done) = match look(bridge, &expected, &all, &mut tolerance, report).await {
            Ok(seen) => seen,
            Err(end) => return end,
        };
        for &i in &done {
            if !report(Progress::Placed(i)) {
                return Outcome::Stopped("the console went away".into());
            }
        }
        let sent: Vec<usize> = (0..all.len()).filter(|i| !done.contains(i)).collect();
        if sent.is_empty() {
            return Outcome::Done;
        }
        let actions: Vec<PlanAction> = sent.iter().map(|&i| all[i].clone()).collect();
        let request =
            PlanRequest { id: plan_id(world.revision, attempt, &actions), world_revision: world.revision, actions };
        let id = request.id.clone();
        match bridge.submit(request).await {
            Ok(_) => break (id, sent),
            Err(BridgeError::StaleWorld { .. }) if tries < 3 => tries += 1,
            // The e-stop came first (the operator pressed it while the plan was on its way).
            Err(BridgeError::Estopped) => return Outcome::Stopped("estop".into()),
            Err(e) => return Outcome::Lost(e.to_string()),
        }
    };
    // Found by the first look.
    let tolerance = tolerance.unwrap_or(super::DEFAULT_POSE_TOLERANCE);
    if !report(Progress::Submitted(id.clone())) {
        return Outcome::Stopped("the console went away".into());
    }
    watch(bridge, &id, &sent, &all, &expected, tolerance, report).await
}

/// Follows a plan that an earlier console sent and left running (its id, and its `placements`
/// in order), from its first event: what it placed meanwhile is reported as placed, then it is
/// followed to its end like a plan just sent.
pub async fn adopt(
    bridge: &dyn RobotBridge,
    home: &Home,
    expected: &Fridge,
    placements: &[Placement],
    id: &str,
    mut report: impl FnMut(Progress) -> bool,
) {
    let end = async {
        let fridge =
            Fridge3D::for_layout(&home.layout).map_err(|e| Outcome::Lost(format!("the 3D fridge model: {e}")))?;
        let tolerance = pose_tolerance(bridge).await.map_err(Outcome::Lost)?;
        let expected = expected.objects(&fridge, home);
        let all = plan_actions(&fridge, home, placements);
        let sent: Vec<usize> = (0..all.len()).collect();
        Ok::<_, Outcome>(watch(bridge, id, &sent, &all, &expected, tolerance, &mut report).await)
    };
    let end = end.await.unwrap_or_else(|e| e);
    report(Progress::Finished(end));
}

/// Follows plan `id`'s events to its end: `sent[k]` is the placement its action k carries out,
/// `all` the actions of every placement, `expected` the fridge the console believes in.
async fn watch(
    bridge: &dyn RobotBridge,
    id: &str,
    sent: &[usize],
    all: &[PlanAction],
    expected: &[WorldObject],
    tolerance: f64,
    report: &mut impl FnMut(Progress) -> bool,
) -> Outcome {
    let id = id.to_string();
    let mut events = match bridge.events(id.clone(), 0).await {
        Ok(events) => events,
        Err(e) => return Outcome::Lost(e.to_string()),
    };
    let mut changed = false;
    let mut failed = None;
    while let Some(event) = events.next().await {
        let kind = match event {
            Ok(e) => e.kind,
            Err(e) => return Outcome::Lost(e.to_string()),
        };
        let going = match kind {
            EventKind::ActionStarted { action, .. } => sent.get(action).is_none_or(|&i| report(Progress::Started(i))),
            EventKind::ActionSucceeded { action, .. } => {
                let Some(&i) = sent.get(action) else { continue };
                if !report(Progress::Placed(i)) {
                    return Outcome::Stopped("the console went away".into());
                }
                // The robot says only what it did: whether anyone else changed the fridge, the
                // console sees for itself.
                let seen = match changed {
                    true => Vec::new(),
                    false => match noticed(bridge, expected, all, tolerance).await {
                        Ok(seen) => seen,
                        Err(end) => return end,
                    },
                };
                if !seen.is_empty() {
                    changed = true;
                    report(Progress::Changed(seen));
                    if action + 1 < sent.len()
                        && let Err(e) = bridge.cancel(id.clone()).await
                    {
                        tracing::warn!("plan {id}: cancelling after the fridge changed: {e}");
                    }
                }
                true
            }
            EventKind::ActionFailed { action, failure, .. } => {
                failed = sent.get(action).map(|&i| (i, failure));
                true
            }
            // The bridge's words count the robot's own move too: what nobody planned is said.
            EventKind::WorldChanged { changes, by_robot: false, .. } if !changed => {
                changed = true;
                let seen = match noticed(bridge, expected, all, tolerance).await {
                    Ok(seen) => seen,
                    Err(end) => return end,
                };
                report(Progress::Changed(if seen.is_empty() { changes } else { seen }))
            }
            EventKind::WorldChanged { .. } => true,
            EventKind::PlanFinished { state, reason } => {
                return match (state, failed) {
                    (PlanState::Succeeded, _) => Outcome::Done,
                    (_, failed) if reason.as_deref() == Some("estop") => {
                        Outcome::Estopped { during: failed.filter(|(_, f)| f.reason == "estopped").map(|(i, _)| i) }
                    }
                    (_, Some((index, failure))) => Outcome::Failed { index, failure },
                    _ if changed || reason.as_deref() == Some("world-changed") => Outcome::Changed,
                    (state, None) => Outcome::Stopped(reason.unwrap_or_else(|| state.name().to_string())),
                };
            }
        };
        if !going {
            return Outcome::Stopped("the console went away".into());
        }
    }
    Outcome::Lost(format!("plan {id}: the event stream ended before the plan finished"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bridge::Pose;
    use crate::fridge::testing::*;

    #[test]
    fn targets_read_as_sim_or_an_address() {
        assert_eq!(Target::parse("sim"), Ok(Target::Sim));
        assert_eq!(Target::parse("http://127.0.0.1:8765"), Ok(Target::Url("http://127.0.0.1:8765".into())));
        assert!(Target::parse("robot.local").unwrap_err().contains("neither sim nor"));
    }

    fn at(name: &str, location: &str, x: f64) -> WorldObject {
        WorldObject { name: name.into(), location: location.into(), pose: Some(Pose { x, y: 0.5, z: 0.25 }) }
    }

    fn counter(name: &str) -> WorldObject {
        WorldObject { name: name.into(), location: COUNTER.into(), pose: None }
    }

    #[test]
    fn only_what_the_plan_does_not_explain_is_a_change() {
        let expected = vec![at("carrot", "left side of top shelf", 0.1), counter("pepsi"), counter("apple")];
        let put = |o: &WorldObject| PlanAction {
            kind: crate::bridge::PICK_AND_PLACE.into(),
            object: o.name.clone(),
            location: o.location.clone(),
            pose: o.pose.unwrap(),
        };
        let pepsi = at("pepsi", "right side of top shelf", 0.4);
        let actions = vec![put(&pepsi), put(&at("apple", "left side of top shelf", 0.3))];
        // The plan's own work, and someone's other shopping on the counter: nothing to say.
        let observed = vec![expected[0].clone(), pepsi.clone(), counter("apple"), counter("lettuce")];
        assert!(unexplained(&expected, &actions, &observed, crate::bridge::DEFAULT_POSE_TOLERANCE).is_empty());
        // A person took the carrot out and put the apple somewhere else.
        let observed = vec![pepsi, at("apple", "left side of middle shelf", 0.1)];
        assert_eq!(
            unexplained(&expected, &actions, &observed, crate::bridge::DEFAULT_POSE_TOLERANCE),
            vec![
                "removed carrot from the left side of top shelf",
                "moved apple from the counter to the left side of middle shelf"
            ]
        );
    }

    #[test]
    fn a_plan_id_changes_with_the_world_the_attempt_and_the_actions() {
        let a = vec![PlanAction {
            kind: "pick_and_place".into(),
            object: "pepsi".into(),
            location: "left side of top shelf".into(),
            pose: Pose { x: 0.1, y: 0.5, z: 0.25 },
        }];
        assert_eq!(plan_id(3, 0, &a), plan_id(3, 0, &a.clone()));
        assert_ne!(plan_id(3, 0, &a), plan_id(4, 0, &a));
        assert_ne!(plan_id(3, 0, &a), plan_id(3, 1, &a));
        assert_ne!(plan_id(3, 0, &a), plan_id(3, 0, &[]));
    }

    #[test]
    fn a_world_from_a_bridge_reads_back_or_names_what_does_not() {
        let home = Home::paper();
        let fridge = Fridge3D::builtin().unwrap();
        let pepsi = home.id("pepsi").unwrap();
        let ours = Fridge {
            placed: vec![Placement {
                object: pepsi,
                location: TOP_LEFT,
                rect: crate::world::Rect { x: 0.1, y: home.layout.place(TOP_LEFT).floor, w: 0.1, h: 0.2 },
            }],
            counter: vec![home.id("apple").unwrap()],
        };
        let mut ours = ours;
        ours.placed[0].rect.w = home.get(pepsi).width;
        ours.placed[0].rect.h = home.get(pepsi).height;
        let view = WorldView { revision: 1, objects: ours.objects(&fridge, home) };
        assert_eq!(Fridge::observed(&view, &fridge, home, crate::bridge::DEFAULT_POSE_TOLERANCE).unwrap(), ours);
        let mut bad = view.clone();
        bad.objects[1].name = "unicorn".into();
        let e = Fridge::observed(&bad, &fridge, home, crate::bridge::DEFAULT_POSE_TOLERANCE).unwrap_err();
        assert!(e.contains("objects[1] 'unicorn'"), "{e}");
    }
}
