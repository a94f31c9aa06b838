//! `apricot bench bridge`: what the HTTP bridge costs on loopback. The simulator (no time per
//! action) is served by `server` and driven through `client` as the console drives a robot;
//! each plan is one action the simulator refuses (its object is not on the counter), which takes
//! a plan's whole path — checks, observations, events — and leaves the world as it was, so that
//! plans can follow one another without end. Then as many emergency stops, each while an action
//! is in motion (held at its start): from `POST /v1/estop` being sent to the halt reaching the
//! simulated robot, and to the client holding the halted action's `action_failed`.

use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result};
use futures::StreamExt;

use super::client::{HttpBridge, Patience};
use super::sim::{Scripted, simulator};
use super::{COUNTER, EventKind, PICK_AND_PLACE, PlanAction, PlanRequest, Pose, RobotBridge, server};
use crate::fridge::Home;

/// What was measured.
pub struct Report {
    pub plans: usize,
    /// From the bridge emitting an event to the client holding it, for the events emitted
    /// while the client's stream was open.
    pub event_latency: Vec<Duration>,
    /// `POST /v1/plans`, from sending to the answer.
    pub submit: Vec<Duration>,
    /// Plans one after another, each from its submission to its `plan_finished` in hand.
    pub plans_per_second: f64,
    /// From sending `POST /v1/estop` to the halt reaching the robot.
    pub estop_to_halt: Vec<Duration>,
    /// From sending `POST /v1/estop` to the client holding the halted action's `action_failed`.
    pub estop_to_failed: Vec<Duration>,
}

fn percentile(sorted: &[Duration], p: f64) -> Duration {
    if sorted.is_empty() {
        return Duration::ZERO;
    }
    let rank = ((p / 100.0) * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

impl Report {
    pub fn lines(&self) -> Vec<String> {
        let row = |name: &str, v: &[Duration]| {
            let mut v = v.to_vec();
            v.sort();
            format!(
                "  {name:<44} p50 {:>7.3} ms   p99 {:>7.3} ms   ({} samples)",
                ms(percentile(&v, 50.0)),
                ms(percentile(&v, 99.0)),
                v.len()
            )
        };
        vec![
            format!("bridge over loopback HTTP, {} plans of one action, one at a time:", self.plans),
            row("event latency (bridge emits → client has it)", &self.event_latency),
            row("submission (POST /v1/plans round trip)", &self.submit),
            format!("  {:<44} {:.0}", "plans per second (submit → plan_finished)", self.plans_per_second),
            row("e-stop → halt reaches the robot", &self.estop_to_halt),
            row("e-stop → client has the action_failed", &self.estop_to_failed),
        ]
    }
}

/// Runs `plans` plans through the HTTP bridge and measures them.
pub async fn run(plans: usize) -> Result<Report> {
    let home = Home::paper();
    let case = crate::dataset::bundled::case_and_scenario(home, None, 0)?.1;
    let (bridge, control) = simulator(home, &case, Duration::ZERO).map_err(anyhow::Error::msg)?;
    let token = format!("bench-{}", std::process::id());
    let listener =
        tokio::net::TcpListener::bind("127.0.0.1:0").await.context("bench bridge: cannot listen on loopback")?;
    let sim = control.clone();
    let control: Arc<dyn Scripted> = Arc::new(control);
    let running = server::start(listener, Arc::new(bridge.clone()), &token, Some(control.clone()))?;
    let client = HttpBridge::new(&format!("http://{}", running.addr), Some(token), Patience::default())?;
    let world = client.world().await?;
    // An object in the fridge: picking it from the counter fails, and nothing moves.
    let absent =
        world.objects.iter().find(|o| o.location != COUNTER).context("the bundled scenario's fridge is empty")?;
    let action = PlanAction {
        kind: PICK_AND_PLACE.into(),
        object: absent.name.clone(),
        location: absent.location.clone(),
        pose: absent.pose.unwrap_or(Pose { x: 0.0, y: 0.0, z: 0.0 }),
    };
    let mut report = Report {
        plans,
        event_latency: Vec::new(),
        submit: Vec::new(),
        plans_per_second: 0.0,
        estop_to_halt: Vec::new(),
        estop_to_failed: Vec::new(),
    };
    let began = Instant::now();
    for i in 0..plans {
        let id = format!("bench-{i}");
        // Each action waits at its start until the stream is open, so that its later events
        // measure delivery and not the stream's connection.
        control.hold(true).await.map_err(anyhow::Error::msg)?;
        let request = PlanRequest { id: id.clone(), world_revision: world.revision, actions: vec![action.clone()] };
        let sent = Instant::now();
        client.submit(request).await?;
        report.submit.push(sent.elapsed());
        let mut events = client.events(id.clone(), 0).await?;
        let open = Instant::now();
        control.hold(false).await.map_err(anyhow::Error::msg)?;
        while let Some(e) = events.next().await {
            let e = e?;
            let had = Instant::now();
            if let Some(at) = bridge.emitted_at(&id, e.id).filter(|&at| at >= open) {
                report.event_latency.push(had.saturating_duration_since(at));
            }
            if matches!(e.kind, EventKind::PlanFinished { .. }) {
                break;
            }
        }
    }
    report.plans_per_second = plans as f64 / began.elapsed().as_secs_f64().max(1e-9);
    for i in 0..plans {
        let id = format!("estop-{i}");
        control.hold(true).await.map_err(anyhow::Error::msg)?;
        client
            .submit(PlanRequest { id: id.clone(), world_revision: world.revision, actions: vec![action.clone()] })
            .await?;
        let mut events = client.events(id.clone(), 0).await?;
        // The action is in motion (held at its start, it would never end by itself).
        while let Some(e) = events.next().await {
            if matches!(e?.kind, EventKind::ActionStarted { .. }) {
                break;
            }
        }
        let sent = Instant::now();
        client.estop().await?;
        let halted = sim.robot().halted_at().filter(|&at| at >= sent).context("the e-stop never reached the robot")?;
        report.estop_to_halt.push(halted.saturating_duration_since(sent));
        while let Some(e) = events.next().await {
            match e?.kind {
                EventKind::ActionFailed { .. } => report.estop_to_failed.push(sent.elapsed()),
                EventKind::PlanFinished { .. } => break,
                _ => {}
            }
        }
        client.reset().await?;
        control.hold(false).await.map_err(anyhow::Error::msg)?;
    }
    running.stop().await;
    Ok(report)
}
