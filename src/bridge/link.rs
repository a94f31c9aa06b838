//! Sending a grounded plan to a robot through any `RobotBridge` and following it to its end, as
//! the console does when the operator accepts: the world's revision read first, the placements
//! turned into actions with poses from the 3D fridge model, one submission under an id that is
//! the plan's content (a plan sent again, by a resumed console say, is the same plan and is
//! never run twice), and the events turned into progress. Knows nothing of the console: it
//! reports through a callback.

use std::sync::Arc;
use std::time::Duration;

use futures::StreamExt;
use sha2::{Digest, Sha256};

use super::client::{HttpBridge, Patience};
use super::command::token_from_env;
use super::{BridgeError, EventKind, PlanRequest, PlanState, RobotBridge, plan_actions};
use crate::dataset::Scenario;
use crate::fridge::Catalog;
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
    /// with the token from the environment.
    pub fn connect(
        &self,
        catalog: &'static Catalog,
        scenario: &Scenario,
        step: Duration,
    ) -> Result<Arc<dyn RobotBridge>, String> {
        match self {
            Target::Sim => Ok(Arc::new(super::sim::simulator(catalog, scenario, step)?.0)),
            Target::Url(url) => {
                Ok(Arc::new(HttpBridge::new(url, token_from_env(), Patience::default()).map_err(|e| e.to_string())?))
            }
        }
    }
}

/// What the robot did, as it happens.
#[derive(Clone, Debug, PartialEq)]
pub enum Progress {
    /// Placement `index` of the plan is in the fridge.
    Placed(usize),
    /// The plan ended: every placement done, or why not (which object, what the robot said).
    Finished(Result<(), String>),
}

/// The id of the plan that carries out `request`'s actions: their content, hashed.
fn plan_id(request: &PlanRequest) -> String {
    let text = serde_json::to_string(&request.actions).unwrap_or_default();
    let digest = Sha256::digest(text.as_bytes());
    format!("apricot-{}", digest.iter().take(12).map(|b| format!("{b:02x}")).collect::<String>())
}

/// Sends `placements` to `bridge` and reports each placed one, then the end; stops early when
/// `report` returns false (nobody listens any more).
pub async fn execute(
    bridge: &dyn RobotBridge,
    catalog: &Catalog,
    placements: &[Placement],
    mut report: impl FnMut(Progress) -> bool,
) {
    let end = follow(bridge, catalog, placements, &mut report).await;
    report(Progress::Finished(end));
}

async fn follow(
    bridge: &dyn RobotBridge,
    catalog: &Catalog,
    placements: &[Placement],
    report: &mut impl FnMut(Progress) -> bool,
) -> Result<(), String> {
    let fridge = Fridge3D::builtin().map_err(|e| e.to_string())?;
    let say = |e: BridgeError| e.to_string();
    let world = bridge.world().await.map_err(say)?;
    let mut request = PlanRequest {
        id: String::new(),
        world_revision: world.revision,
        actions: plan_actions(&fridge, catalog, placements),
    };
    request.id = plan_id(&request);
    let id = request.id.clone();
    bridge.submit(request).await.map_err(say)?;
    let mut events = bridge.events(id.clone(), 0).await.map_err(say)?;
    let mut why = Vec::new();
    while let Some(event) = events.next().await {
        match event.map_err(say)?.kind {
            EventKind::ActionSucceeded { action, .. } if !report(Progress::Placed(action)) => return Ok(()),
            EventKind::ActionFailed { object, failure, .. } => {
                why.push(format!("{object}: {} ({})", failure.message, failure.reason))
            }
            EventKind::WorldChanged { changes, by_robot: false, .. } => {
                why.push(format!("the fridge changed: {}", changes.join(", ")))
            }
            EventKind::PlanFinished { state: PlanState::Succeeded, .. } => return Ok(()),
            EventKind::PlanFinished { state, reason } => {
                let reason = reason.unwrap_or_else(|| state.name().to_string());
                why.insert(0, format!("plan {id} {} ({reason})", state.name()));
                return Err(why.join("; "));
            }
            _ => {}
        }
    }
    Err(format!("plan {id}: the event stream ended before the plan finished"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_read_as_sim_or_an_address() {
        assert_eq!(Target::parse("sim"), Ok(Target::Sim));
        assert_eq!(Target::parse("http://127.0.0.1:8765"), Ok(Target::Url("http://127.0.0.1:8765".into())));
        assert!(Target::parse("robot.local").unwrap_err().contains("neither sim nor"));
    }
}
