//! One connection to the robot: a node registered with the ROS master, the robot's services
//! (`get_world`, its stop, and the fake robot's `control` when offered) and the `put_away`
//! action's topics. Made whole or not at all, naming what is missing; a connection that fails is
//! dropped and made again (`super::reconnect`), never mended.

use std::time::Duration;

use roslibrust::ros1::{NodeHandle, ServiceClient};

use super::action::ActionClient;
use super::types::apricot_stretch::{Control, GetWorld};
use super::types::std_srvs::Trigger;

/// The longest making one connection may take before the try counts as failed (the action server
/// has its own wait on top).
const CONNECT_TIMEOUT: Duration = Duration::from_secs(5);

/// Where the robot is: the master, this peer's node name, the robot's namespace and its stop.
#[derive(Clone, Debug)]
pub struct Target {
    pub master: String,
    pub node: String,
    /// The namespace of the robot's services and action, without a trailing `/`.
    pub ns: String,
    /// The robot's stop, resolved (absolute).
    pub stop: String,
}

impl Target {
    /// `stop` is relative to `ns` unless it starts with `/`.
    pub fn new(master: &str, node: &str, ns: &str, stop: &str) -> Target {
        let ns = ns.trim_end_matches('/').to_string();
        let stop = if stop.starts_with('/') { stop.to_string() } else { format!("{ns}/{stop}") };
        Target { master: master.into(), node: node.into(), ns, stop }
    }

    /// `name` under the robot's namespace.
    pub fn name(&self, name: &str) -> String {
        format!("{}/{name}", self.ns)
    }
}

pub(super) struct Connection {
    // Kept so that the node stays registered with the master while the clients live.
    _node: NodeHandle,
    pub worlds: ServiceClient<GetWorld>,
    pub stop: ServiceClient<Trigger>,
    pub control: Option<ServiceClient<Control>>,
    pub action: ActionClient,
}

async fn within<T, E: std::fmt::Display>(
    what: &str,
    step: impl std::future::Future<Output = Result<T, E>>,
) -> Result<T, String> {
    match tokio::time::timeout(CONNECT_TIMEOUT, step).await {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(format!("{what}: {e}")),
        Err(_) => Err(format!("{what}: no answer within {CONNECT_TIMEOUT:?}")),
    }
}

impl Connection {
    /// Registers with the master and finds the robot's services and action server; says which
    /// could not be reached (a robot without a stop or without the action is refused).
    pub async fn open(target: &Target) -> Result<Connection, String> {
        let nh =
            within(&format!("ROS master {}", target.master), NodeHandle::new(&target.master, &target.node)).await?;
        let world = target.name("get_world");
        let worlds = within(&world, nh.service_client::<GetWorld>(&world)).await?;
        let stop_what = format!("the robot's stop {}", target.stop);
        let stop = within(&stop_what, nh.service_client::<Trigger>(&target.stop)).await?;
        let control = nh.service_client::<Control>(&target.name("control")).await.ok();
        let action = ActionClient::open(&nh, &target.node, &target.name("put_away")).await?;
        Ok(Connection { _node: nh, worlds, stop, control, action })
    }
}
