//! The plan book over any robot: what protocol v1 promises about plans, kept once for the
//! simulator and the ROS 1 peer alike. Plans are named by their client's id (the same id again
//! is the same plan, never run twice); one runs at a time; a plan made for another world
//! revision is refused; each plan's events are numbered from 1 and kept, so a stream can resume
//! after any of them. Cancel takes effect before the next action starts; the emergency stop at
//! once: it latches, halts the robot (`Robot::halt`) and preempts the action in motion, which
//! ends `action_failed` with reason `estopped` (never `action_succeeded`), the plan `cancelled`
//! with reason `estop`.
//!
//! With a journal (`Executor::durable`, `journal`) the book outlives the process: read back on
//! start, a plan that was running becomes `aborted`, ids stay idempotent, event ids go on, the
//! e-stop stays latched, and the revision goes on from the last one written.
//!
//! The revision is the book's count of the world states it has seen: every observation that
//! differs from the one before raises it. Before each action and after it the book looks at the
//! world; a change the plan's own action does not explain (a person took something out) ends the
//! plan as `cancelled` with reason `world-changed`, so the client replans from what is there.

use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, Mutex, MutexGuard};

use futures::StreamExt;
use futures::future::BoxFuture;
use tokio::sync::watch;

use super::journal::{Entry, Journal};
use super::{
    ActionState, ActionStatus, BridgeError, COUNTER, Capabilities, DEFAULT_POSE_TOLERANCE, Event, EventKind, Events,
    Failure, PICK_AND_PLACE, PROTOCOL, PlanAction, PlanRequest, PlanState, PlanStatus, RobotBridge, Submitted,
    WorldObject, WorldView,
};
use crate::fridge::Layout;
use crate::world::fridge3d::Fridge3D;

/// The longest plan id the book takes (ids travel in URL paths).
const MAX_ID: usize = 128;
/// The most actions a plan may have (a fridge holds far fewer objects).
pub const MAX_ACTIONS: usize = 256;

/// A robot's body: what it sees, and taking one action.
pub trait Robot: Send + Sync + 'static {
    /// `sim` or `ros1`.
    fn kind(&self) -> &'static str;
    /// The robot's skills, as its own interface names them.
    fn skills(&self) -> Vec<String>;
    fn fridge(&self) -> &Fridge3D;
    /// The layout whose places the robot's world and actions name.
    fn layout(&self) -> &Layout;
    fn observe(&self) -> BoxFuture<'_, Result<Vec<WorldObject>, String>>;
    /// Takes `action` (its object, location and pose are not checked before: the robot says what
    /// it cannot do). The executor drops the future when an emergency stop preempts the action.
    fn act<'a>(&'a self, action: &'a PlanAction) -> BoxFuture<'a, Result<(), Failure>>;
    /// Stops the robot at once, whatever it is doing: the action in motion does not complete,
    /// and the robot is left where it is (the world then says where its object is).
    fn halt(&self) -> BoxFuture<'_, Result<(), String>>;
    /// How far (metres, on each axis) the poses it reports of one object may differ and be the
    /// same place: what its perception is good to.
    fn pose_tolerance(&self) -> f64 {
        DEFAULT_POSE_TOLERANCE
    }
    /// The link to the robot, if it is behind a connection that can break (the ROS 1 peer).
    fn link(&self) -> Option<super::RobotLink> {
        None
    }
}

/// How many finished plans keep their events and actions; older ones keep only their status and
/// their content's digest, so that their ids stay idempotent (docs/bridge.md).
pub const KEEP_FINISHED: usize = 256;

struct Record {
    /// The plan as submitted (its actions dropped once evicted).
    request: PlanRequest,
    /// The request's content, hashed: a submission under the same id is the same plan if and
    /// only if its digest is this, evicted or not.
    digest: [u8; 32],
    /// Its events and actions were dropped (`KEEP_FINISHED`).
    evicted: bool,
    status: PlanStatus,
    events: Vec<Event>,
    /// When each event was emitted (for `apricot bench bridge`).
    emitted: Vec<std::time::Instant>,
    cancel: bool,
}

struct Book {
    plans: HashMap<String, Record>,
    /// Plan ids in the order they were accepted.
    order: Vec<String>,
    active: Option<String>,
    /// How many finished plans keep their events (`KEEP_FINISHED`; tests make it smaller).
    keep: usize,
    /// How many plans of `order` from its start are evicted or running (eviction goes on from
    /// there).
    swept: usize,
}

impl Default for Book {
    fn default() -> Book {
        Book { plans: HashMap::new(), order: Vec::new(), active: None, keep: KEEP_FINISHED, swept: 0 }
    }
}

/// The digest of a plan's content, as submissions under one id are compared.
fn digest(request: &PlanRequest) -> [u8; 32] {
    use sha2::Digest;
    sha2::Sha256::digest(serde_json::to_vec(request).unwrap_or_default().as_slice()).into()
}

impl Book {
    fn accept(&mut self, request: PlanRequest) {
        let id = request.id.clone();
        let status = queued(&request);
        let digest = digest(&request);
        let record =
            Record { request, digest, evicted: false, status, events: Vec::new(), emitted: Vec::new(), cancel: false };
        self.plans.insert(id.clone(), record);
        self.order.push(id);
    }

    /// Drops the events and actions of the oldest finished plans beyond `keep`.
    fn evict(&mut self) {
        // Every plan before `swept` is evicted: only those after it are counted.
        let mut kept_now =
            self.order[self.swept..].iter().filter(|id| self.plans.get(*id).is_some_and(|r| !r.evicted)).count();
        while kept_now > self.keep && self.swept < self.order.len() {
            let id = &self.order[self.swept];
            if let Some(r) = self.plans.get_mut(id).filter(|r| r.status.state.finished() && !r.evicted) {
                r.events = Vec::new();
                r.emitted = Vec::new();
                r.request.actions = Vec::new();
                r.evicted = true;
                kept_now -= 1;
            } else if self.plans.get(id).is_some_and(|r| !r.status.state.finished()) {
                // A plan still running stays, and so does everything after it.
                break;
            }
            self.swept += 1;
        }
    }

    /// `event` kept with its plan, whose status follows it.
    fn apply(&mut self, event: Event) {
        let Some(r) = self.plans.get_mut(&event.plan) else { return };
        match &event.kind {
            EventKind::ActionStarted { action, .. } => r.status.actions[*action].state = ActionState::Running,
            EventKind::ActionSucceeded { action, .. } => r.status.actions[*action].state = ActionState::Succeeded,
            EventKind::ActionFailed { action, failure, .. } => {
                r.status.actions[*action].state = ActionState::Failed;
                r.status.actions[*action].reason = Some(failure.reason.clone());
            }
            EventKind::PlanFinished { state, reason } => {
                r.status.state = *state;
                r.status.reason = reason.clone();
                for a in &mut r.status.actions {
                    if matches!(a.state, ActionState::Pending | ActionState::Running) {
                        a.state = ActionState::NotRun;
                    }
                }
            }
            EventKind::WorldChanged { .. } => {}
        }
        if r.status.state.finished() && self.active.as_deref() == Some(event.plan.as_str()) {
            self.active = None;
        }
        let finished = r.status.state.finished();
        r.events.push(event);
        r.emitted.push(std::time::Instant::now());
        if finished {
            self.evict();
        }
    }
}

/// A plan's status as it is accepted: queued, every action pending.
fn queued(request: &PlanRequest) -> PlanStatus {
    PlanStatus {
        id: request.id.clone(),
        state: PlanState::Queued,
        world_revision: request.world_revision,
        actions: request
            .actions
            .iter()
            .map(|a| ActionStatus {
                object: a.object.clone(),
                location: a.location.clone(),
                state: ActionState::Pending,
                reason: None,
            })
            .collect(),
        reason: None,
    }
}

/// What the book last saw, and its revision.
#[derive(Default)]
struct Seen {
    revision: u64,
    objects: Option<Vec<WorldObject>>,
}

struct Inner<R> {
    robot: R,
    book: Mutex<Book>,
    seen: tokio::sync::Mutex<Seen>,
    /// One submission at a time, so that checks and creation do not interleave.
    submitting: tokio::sync::Mutex<()>,
    /// Raised with every new event, so that streams wake.
    bump: watch::Sender<u64>,
    /// The emergency stop's latch: the action in motion waits on it too.
    estop: watch::Sender<bool>,
    /// Poses of one object this close (metres, each axis) are the same place.
    tolerance: f64,
    /// Where the book is written, when it outlives the process.
    journal: Option<Journal>,
}

/// Protocol v1's plans over robot `R`.
pub struct Executor<R> {
    inner: Arc<Inner<R>>,
}

impl<R> Clone for Executor<R> {
    fn clone(&self) -> Self {
        Executor { inner: self.inner.clone() }
    }
}

fn lock(book: &Mutex<Book>) -> MutexGuard<'_, Book> {
    // A panic elsewhere never leaves the book half-changed: every change is a single assignment.
    book.lock().unwrap_or_else(|p| p.into_inner())
}

/// Checks a plan's shape: an id fit for a path, at least one action, only pick-and-place.
fn check(request: &PlanRequest) -> Result<(), BridgeError> {
    let id = &request.id;
    if id.is_empty() || id.len() > MAX_ID || !id.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c)) {
        return Err(BridgeError::BadRequest(format!(
            "id: '{id}' must be 1 to {MAX_ID} letters, digits, '-', '_' or '.'"
        )));
    }
    if request.actions.is_empty() {
        return Err(BridgeError::BadRequest("actions: a plan needs at least one action".into()));
    }
    if request.actions.len() > MAX_ACTIONS {
        return Err(BridgeError::TooLarge(format!(
            "actions: {} actions, at most {MAX_ACTIONS} a plan",
            request.actions.len()
        )));
    }
    if let Some((i, a)) = request.actions.iter().enumerate().find(|(_, a)| a.kind != PICK_AND_PLACE) {
        return Err(BridgeError::BadRequest(format!(
            "actions[{i}].kind: '{}' is not an action protocol v1 knows ({PICK_AND_PLACE})",
            a.kind
        )));
    }
    Ok(())
}

impl<R: Robot> Executor<R> {
    /// The plans over `robot`, its poses the same within its own tolerance.
    pub fn new(robot: R) -> Executor<R> {
        let tolerance = robot.pose_tolerance();
        Executor::with_pose_tolerance(robot, tolerance)
    }

    /// The plans over `robot`, poses within `tolerance` metres the same place.
    pub fn with_pose_tolerance(robot: R, tolerance: f64) -> Executor<R> {
        Executor::build(robot, tolerance, None)
    }

    /// The plans over `robot` kept in the journal in `dir`, read back first: a plan that was
    /// running when the bridge stopped is ended as `aborted` (reason `bridge-restarted`), the
    /// e-stop is as it was left, and the revision goes on from the last one.
    pub fn durable(robot: R, tolerance: f64, dir: &Path) -> Result<Executor<R>, String> {
        let (journal, entries) = Journal::open(dir)?;
        let exec = Executor::build(robot, tolerance, Some(journal));
        let mut revision = 0;
        {
            let mut book = lock(&exec.inner.book);
            for entry in entries {
                match entry {
                    Entry::Plan { request } => book.accept(request),
                    Entry::Event { event } => book.apply(event),
                    Entry::Estop { on } => drop(exec.inner.estop.send_replace(on)),
                    Entry::Revision { revision: r } => revision = revision.max(r),
                }
            }
        }
        exec.inner.seen.try_lock().map_err(|e| e.to_string())?.revision = revision;
        let unfinished: Vec<String> = {
            let book = lock(&exec.inner.book);
            book.order.iter().filter(|id| !book.plans[*id].status.state.finished()).cloned().collect()
        };
        for id in unfinished {
            tracing::warn!("plan {id} was running when the bridge stopped: it is aborted");
            exec.finish(&id, PlanState::Aborted, Some("bridge-restarted"));
        }
        Ok(exec)
    }

    fn build(robot: R, tolerance: f64, journal: Option<Journal>) -> Executor<R> {
        Executor {
            inner: Arc::new(Inner {
                robot,
                book: Mutex::new(Book::default()),
                seen: tokio::sync::Mutex::new(Seen::default()),
                submitting: tokio::sync::Mutex::new(()),
                bump: watch::channel(0).0,
                estop: watch::channel(false).0,
                tolerance,
                journal,
            }),
        }
    }

    /// Looks at the world: its revision (raised if it changed since the last look) and objects.
    async fn observe(&self) -> Result<(u64, Vec<WorldObject>), BridgeError> {
        let mut seen = self.inner.seen.lock().await;
        let objects = self.inner.robot.observe().await.map_err(BridgeError::Robot)?;
        let changed = seen.objects.as_ref().is_none_or(|before| !self.changes(before, &objects).is_empty());
        if changed {
            seen.revision += 1;
            seen.objects = Some(objects.clone());
            // Written before anyone is told it, so that no revision is ever given twice.
            self.write(&Entry::Revision { revision: seen.revision }).map_err(BridgeError::Robot)?;
        }
        Ok((seen.revision, objects))
    }

    /// Appends `entry` to the journal, if there is one.
    fn write(&self, entry: &Entry) -> Result<(), String> {
        self.inner.journal.as_ref().map_or(Ok(()), |j| j.append(entry))
    }

    fn emit(&self, id: &str, kind: EventKind) {
        let mut book = lock(&self.inner.book);
        let Some(r) = book.plans.get(id) else { return };
        let event = Event { id: r.events.len() as u64 + 1, plan: id.to_string(), kind };
        // Journaled in order, under the book's lock; a journal that cannot be written is said
        // and the plan goes on (what the robot does must still be reported).
        if let Err(e) = self.write(&Entry::Event { event: event.clone() }) {
            tracing::error!("plan {id}: event {} not journaled: {e}", event.id);
        }
        book.apply(event);
        drop(book);
        self.inner.bump.send_modify(|n| *n += 1);
    }

    fn finish(&self, id: &str, state: PlanState, reason: Option<&str>) {
        self.emit(id, EventKind::PlanFinished { state, reason: reason.map(str::to_string) });
    }

    /// Why the plan must stop before its next action, if it must.
    fn stop_reason(&self, id: &str) -> Option<&'static str> {
        if self.estopped() {
            Some("estop")
        } else if lock(&self.inner.book).plans.get(id).is_some_and(|r| r.cancel) {
            Some("cancelled")
        } else {
            None
        }
    }

    /// Runs plan `id`, whose world is `known` at the start.
    async fn run(self, id: String, actions: Vec<PlanAction>, mut known: Vec<WorldObject>) {
        {
            let mut book = lock(&self.inner.book);
            if let Some(r) = book.plans.get_mut(&id) {
                r.status.state = PlanState::Running;
            }
        }
        for (i, action) in actions.iter().enumerate() {
            if let Some(reason) = self.stop_reason(&id) {
                return self.finish(&id, PlanState::Cancelled, Some(reason));
            }
            // Someone may have changed the world between two actions.
            let now = match self.observe().await {
                Ok((_, objects)) => objects,
                Err(e) => return self.failed_robot(&id, i, action, e),
            };
            let theirs = self.changes(&known, &now);
            if !theirs.is_empty() {
                let revision = self.inner.seen.lock().await.revision;
                self.emit(&id, EventKind::WorldChanged { world_revision: revision, changes: theirs, by_robot: false });
                return self.finish(&id, PlanState::Cancelled, Some("world-changed"));
            }
            self.emit(&id, EventKind::ActionStarted { action: i, object: action.object.clone() });
            let mut estop = self.inner.estop.subscribe();
            let acted = tokio::select! {
                biased;
                // The latch never closes while the executor lives.
                _ = estop.wait_for(|on| *on) => None,
                done = self.inner.robot.act(action) => Some(done),
            };
            match acted {
                None => return self.estopped_during(&id, i, action, &known).await,
                Some(Err(failure)) => {
                    self.emit(&id, EventKind::ActionFailed { action: i, object: action.object.clone(), failure });
                    return self.finish(&id, PlanState::Failed, Some("action-failed"));
                }
                Some(Ok(())) => {}
            }
            self.emit(&id, EventKind::ActionSucceeded { action: i, object: action.object.clone() });
            let (revision, after) = match self.observe().await {
                Ok(seen) => seen,
                Err(e) => {
                    // Action i was done; the next never started: the plan fails on the look.
                    tracing::warn!("plan {id}: the world could not be read after action {i}: {e}");
                    return self.finish(&id, PlanState::Failed, Some("robot-error"));
                }
            };
            let expected = moved(&known, action);
            let mut said = self.changes(&known, &expected);
            let theirs = self.changes(&expected, &after);
            let by_robot = theirs.is_empty();
            said.extend(theirs);
            self.emit(&id, EventKind::WorldChanged { world_revision: revision, changes: said, by_robot });
            known = after;
            if !by_robot && i + 1 < actions.len() {
                return self.finish(&id, PlanState::Cancelled, Some("world-changed"));
            }
        }
        self.finish(&id, PlanState::Succeeded, None);
    }

    /// The emergency stop preempted action `i`: it failed, the world is read again and what the
    /// halted robot left is said, and the plan is cancelled.
    async fn estopped_during(&self, id: &str, i: usize, action: &PlanAction, known: &[WorldObject]) {
        let failure = Failure::new(
            "estopped",
            format!(
                "the emergency stop halted the robot while it put away {}; the world says where it is",
                action.object
            ),
        );
        self.emit(id, EventKind::ActionFailed { action: i, object: action.object.clone(), failure });
        if let Ok((revision, now)) = self.observe().await {
            let left = self.changes(known, &now);
            if !left.is_empty() {
                self.emit(id, EventKind::WorldChanged { world_revision: revision, changes: left, by_robot: true });
            }
        }
        self.finish(id, PlanState::Cancelled, Some("estop"));
    }

    /// `super::changes` within the robot's pose tolerance.
    fn changes(&self, before: &[WorldObject], after: &[WorldObject]) -> Vec<String> {
        super::changes(before, after, self.inner.tolerance)
    }

    /// Whether the emergency stop is latched.
    fn estopped(&self) -> bool {
        *self.inner.estop.borrow()
    }

    /// The robot could not be asked what it sees before action `i`: it fails, and the plan.
    fn failed_robot(&self, id: &str, i: usize, action: &PlanAction, e: BridgeError) {
        let failure = Failure::new("robot-error", e.to_string());
        self.emit(id, EventKind::ActionFailed { action: i, object: action.object.clone(), failure });
        self.finish(id, PlanState::Failed, Some("robot-error"));
    }

    /// Whether each action names an object the robot sees, a place of its fridge, and a pose in
    /// that place (on its floor, within the pose tolerance); the first that does not is refused
    /// with its index.
    fn check_against(&self, actions: &[PlanAction], world: &[WorldObject]) -> Result<(), BridgeError> {
        let robot = &self.inner.robot;
        for (i, a) in actions.iter().enumerate() {
            let invalid = |message: String| BridgeError::InvalidPlan { action: i, message };
            if !world.iter().any(|o| o.name == a.object) {
                return Err(invalid(format!("object '{}' is not in the robot's world", a.object)));
            }
            let Some(place) = robot.layout().find(&a.location) else {
                return Err(invalid(format!("location '{}' is not a place of the fridge", a.location)));
            };
            super::pose::on_place(robot.fridge(), robot.layout(), place, a.pose, self.inner.tolerance)
                .map_err(|e| invalid(format!("pose: {e}")))?;
        }
        Ok(())
    }

    async fn submit_plan(&self, request: PlanRequest) -> Result<Submitted, BridgeError> {
        check(&request)?;
        let _one = self.inner.submitting.lock().await;
        {
            let book = lock(&self.inner.book);
            if let Some(r) = book.plans.get(&request.id) {
                return if r.digest == digest(&request) {
                    Ok(Submitted { status: r.status.clone(), created: false })
                } else {
                    Err(BridgeError::PlanIdTaken(request.id.clone()))
                };
            }
            if self.estopped() {
                return Err(BridgeError::Estopped);
            }
            if let Some(running) = &book.active {
                return Err(BridgeError::PlanConflict { running: running.clone() });
            }
        }
        let (current, known) = self.observe().await?;
        if request.world_revision != current {
            return Err(BridgeError::StaleWorld { planned: request.world_revision, current });
        }
        self.check_against(&request.actions, &known)?;
        let status = queued(&request);
        let id = request.id.clone();
        let actions = request.actions.clone();
        // Journaled before it is accepted: a plan the bridge cannot remember is not run.
        self.write(&Entry::Plan { request: request.clone() })
            .map_err(|e| BridgeError::Robot(format!("the bridge cannot keep the plan: {e}")))?;
        {
            let mut book = lock(&self.inner.book);
            book.accept(request);
            book.active = Some(id.clone());
        }
        tokio::spawn(self.clone().run(id, actions, known));
        Ok(Submitted { status, created: true })
    }

    fn status(&self, id: &str) -> Result<PlanStatus, BridgeError> {
        lock(&self.inner.book).plans.get(id).map(|r| r.status.clone()).ok_or_else(|| unknown(id))
    }

    fn stream(&self, id: String, after: u64) -> Result<Events, BridgeError> {
        if lock(&self.inner.book).plans.get(&id).is_some_and(|r| r.evicted) {
            return Err(BridgeError::NotFound(format!(
                "plan '{id}' finished long ago: its events are no longer kept (the bridge keeps those of the last \
                 {KEEP_FINISHED} finished plans); GET /v1/plans/{id} has its status"
            )));
        }
        self.status(&id)?;
        let state = (self.clone(), id, after, self.inner.bump.subscribe());
        let stream = futures::stream::unfold(state, |(exec, id, cursor, mut wake)| async move {
            loop {
                wake.borrow_and_update();
                let next = {
                    let book = lock(&exec.inner.book);
                    let r = book.plans.get(&id)?;
                    if r.evicted {
                        return None;
                    }
                    match r.events.get(cursor as usize) {
                        Some(e) => Some(e.clone()),
                        // Every event sent, the last being plan_finished: the stream ends.
                        None if r.status.state.finished() => return None,
                        None => None,
                    }
                };
                match next {
                    Some(e) => return Some((Ok(e), (exec, id, cursor + 1, wake))),
                    None => wake.changed().await.ok()?,
                }
            }
        });
        Ok(stream.boxed())
    }
}

/// `known` with the action's object taken from the counter to its place.
fn moved(known: &[WorldObject], action: &PlanAction) -> Vec<WorldObject> {
    let mut out = known.to_vec();
    if let Some(i) = out.iter().position(|o| o.name == action.object && o.location == COUNTER) {
        out.remove(i);
    }
    out.push(WorldObject { name: action.object.clone(), location: action.location.clone(), pose: Some(action.pose) });
    out
}

fn unknown(id: &str) -> BridgeError {
    BridgeError::NotFound(format!("no plan with id '{id}'"))
}

impl<R: Robot> RobotBridge for Executor<R> {
    fn capabilities(&self) -> BoxFuture<'_, Result<Capabilities, BridgeError>> {
        Box::pin(async move {
            let robot = &self.inner.robot;
            Ok(Capabilities {
                protocol: PROTOCOL.into(),
                robot: robot.kind().into(),
                skills: robot.skills(),
                actions: vec![PICK_AND_PLACE.into()],
                fridge: super::pose::model(robot.fridge(), robot.layout()),
                pose_tolerance: self.inner.tolerance,
            })
        })
    }

    fn world(&self) -> BoxFuture<'_, Result<WorldView, BridgeError>> {
        Box::pin(async move {
            let (revision, objects) = self.observe().await?;
            Ok(WorldView { revision, objects })
        })
    }

    fn submit(&self, plan: PlanRequest) -> BoxFuture<'_, Result<Submitted, BridgeError>> {
        Box::pin(self.submit_plan(plan))
    }

    fn plan(&self, id: String) -> BoxFuture<'_, Result<PlanStatus, BridgeError>> {
        Box::pin(async move { self.status(&id) })
    }

    fn events(&self, id: String, after: u64) -> BoxFuture<'_, Result<Events, BridgeError>> {
        Box::pin(async move { self.stream(id, after) })
    }

    fn cancel(&self, id: String) -> BoxFuture<'_, Result<PlanStatus, BridgeError>> {
        Box::pin(async move {
            let mut book = lock(&self.inner.book);
            let r = book.plans.get_mut(&id).ok_or_else(|| unknown(&id))?;
            if !r.status.state.finished() {
                r.cancel = true;
            }
            Ok(r.status.clone())
        })
    }

    fn estop(&self) -> BoxFuture<'_, Result<(), BridgeError>> {
        Box::pin(async move {
            // Latched first (the action in motion is dropped, no new plan starts), then the
            // robot's own stop, then the journal; a robot that cannot be reached leaves the
            // latch on.
            self.inner.estop.send_replace(true);
            let halted = self.inner.robot.halt().await;
            if let Err(e) = self.write(&Entry::Estop { on: true }) {
                tracing::error!("the e-stop is latched but not journaled: {e}");
            }
            halted.map_err(|e| BridgeError::Robot(format!("halting the robot: {e}")))
        })
    }

    fn reset(&self) -> BoxFuture<'_, Result<(), BridgeError>> {
        Box::pin(async move {
            // Journaled first: a release the bridge could not remember does not happen.
            self.write(&Entry::Estop { on: false })
                .map_err(|e| BridgeError::Robot(format!("the e-stop stays latched: {e}")))?;
            self.inner.estop.send_replace(false);
            Ok(())
        })
    }

    fn estopped(&self) -> BoxFuture<'_, Result<bool, BridgeError>> {
        Box::pin(async move { Ok(Executor::estopped(self)) })
    }

    fn link(&self) -> Option<super::RobotLink> {
        self.inner.robot.link()
    }

    fn plans(&self, state: Option<PlanState>) -> BoxFuture<'_, Result<Vec<PlanStatus>, BridgeError>> {
        Box::pin(async move {
            let book = lock(&self.inner.book);
            Ok(book
                .order
                .iter()
                .map(|id| book.plans[id].status.clone())
                .filter(|s| state.is_none_or(|want| s.state == want))
                .collect())
        })
    }
}

impl<R: Robot> Executor<R> {
    /// When event `event` (its id) of plan `id` was emitted.
    pub fn emitted_at(&self, id: &str, event: u64) -> Option<std::time::Instant> {
        let book = lock(&self.inner.book);
        book.plans.get(id)?.emitted.get(usize::try_from(event).ok()?.checked_sub(1)?).copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bridge::Pose;

    fn request(id: &str, object: &str) -> PlanRequest {
        let pose = Pose { x: 0.1, y: 0.5, z: 0.25 };
        let action = PlanAction {
            kind: PICK_AND_PLACE.into(),
            object: object.into(),
            location: "left side of top shelf".into(),
            pose,
        };
        PlanRequest { id: id.into(), world_revision: 1, actions: vec![action] }
    }

    fn finished(book: &mut Book, id: &str, event: u64) {
        book.apply(Event {
            id: event,
            plan: id.into(),
            kind: EventKind::PlanFinished { state: PlanState::Succeeded, reason: None },
        });
    }

    #[test]
    fn finished_plans_beyond_the_bound_lose_their_events_but_keep_their_status_and_digest() {
        let mut book = Book { keep: 2, ..Book::default() };
        for (i, id) in ["a", "b", "c", "d"].iter().enumerate() {
            book.accept(request(id, "pepsi"));
            finished(&mut book, id, i as u64 + 1);
        }
        let evicted: Vec<bool> = ["a", "b", "c", "d"].iter().map(|id| book.plans[*id].evicted).collect();
        assert_eq!(evicted, [true, true, false, false]);
        let a = &book.plans["a"];
        assert!(a.events.is_empty() && a.request.actions.is_empty());
        assert_eq!(a.status.state, PlanState::Succeeded);
        // The same content still matches the evicted plan's digest; other content does not.
        assert_eq!(a.digest, digest(&request("a", "pepsi")));
        assert_ne!(a.digest, digest(&request("a", "fanta")));
        // A running plan is never evicted, nor anything after it.
        book.accept(request("e", "pepsi"));
        book.accept(request("f", "pepsi"));
        finished(&mut book, "f", 9);
        assert!(!book.plans["e"].evicted && !book.plans["f"].evicted && book.plans["c"].evicted);
    }
}
