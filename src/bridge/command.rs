//! `apricot bridge serve`: protocol v1 on an address, in front of the simulator (a case's
//! scenario, optionally a script of faults and disturbances) or of a ROS 1 robot (`--ros1`, in a
//! build with the `ros1` feature). Reads its flags and the token and hands over to `server`;
//! what the protocol does lives there and in `plans`.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use anyhow::{Context as _, Result, bail};
use clap::{Args, Subcommand};

use super::sim::{Script, Scripted, SimBridge, SimControl, simulator_within};
use super::{DEFAULT_ADDR, RobotBridge, TOKEN_VAR, server};
use crate::fridge::Home;

#[derive(Subcommand)]
pub enum BridgeCommand {
    /// Serve protocol v1 (docs/bridge.openapi.yaml); the token is read from APRICOT_BRIDGE_TOKEN.
    Serve(ServeArgs),
}

#[derive(Args)]
pub struct ServeArgs {
    /// Put the simulated robot behind the protocol.
    #[arg(long, conflicts_with = "ros1")]
    pub sim: bool,
    /// Put a ROS 1 robot behind the protocol: its master's URI (e.g. http://localhost:11311).
    #[arg(long, value_name = "MASTER_URI")]
    pub ros1: Option<String>,
    /// The namespace of the ROS 1 robot's services (move, pick, place, get_world).
    #[arg(long, default_value = "/fake_stretch", requires = "ros1")]
    pub ros_ns: String,
    /// The ROS 1 robot's own stop (std_srvs/Trigger), which the emergency stop calls: a name
    /// relative to --ros-ns, or absolute (e.g. /stop_the_robot for the Stretch driver).
    #[arg(long, default_value = "stop_the_robot", requires = "ros1")]
    pub ros_stop: String,
    /// Where to listen (loopback by default; port 0 picks a free one, printed at start).
    #[arg(long, default_value = DEFAULT_ADDR)]
    pub addr: SocketAddr,
    /// The case whose scenario the simulator starts from (FILE or FILE:ID; default: the bundled one).
    #[arg(long, value_name = "FILE[:ID]")]
    pub case: Option<String>,
    /// Which of the case's scenarios.
    #[arg(long, default_value_t = 0)]
    pub scenario: usize,
    /// The simulated robot's time per action, in milliseconds (from 0 to 60000).
    #[arg(long, default_value_t = 500, value_parser = crate::values::ROBOT_STEP_MS.parser(), allow_negative_numbers = true)]
    pub step_ms: usize,
    /// Faults and disturbances for the simulator, as JSON (the body of POST /v1/sim/script).
    #[arg(long, value_name = "FILE")]
    pub script: Option<PathBuf>,
    /// The simulator's perception is off by up to this many metres on each axis, as a real
    /// robot's is (from 0 to 0.02).
    #[arg(long, value_name = "METRES", conflicts_with = "ros1", value_parser = crate::values::POSE_NOISE.parser(), allow_negative_numbers = true)]
    pub pose_noise: Option<f64>,
    /// Poses of one object that differ by at most this many metres on each axis are the same
    /// place (stated in capabilities): what the robot's perception is good to (from 0 to 0.2).
    #[arg(long, value_name = "METRES", default_value_t = super::DEFAULT_POSE_TOLERANCE, value_parser = crate::values::POSE_TOLERANCE.parser(), allow_negative_numbers = true)]
    pub pose_tolerance: f64,
    /// Where the bridge keeps its plans, their events, the e-stop and the world's revisions, so
    /// that they survive a restart or a crash (journal.jsonl). A ROS 1 robot's default:
    /// $XDG_STATE_HOME/apricot/bridge; the simulator keeps none unless given one (its world
    /// starts again from the case).
    #[arg(long, value_name = "DIR")]
    pub state_dir: Option<PathBuf>,
}

pub async fn run(command: BridgeCommand) -> Result<()> {
    match command {
        BridgeCommand::Serve(args) => serve(args).await,
    }
}

/// The token the bridge and its clients share, from the environment.
pub fn token_from_env() -> Option<String> {
    std::env::var(TOKEN_VAR).ok().filter(|t| !t.trim().is_empty())
}

async fn serve(args: ServeArgs) -> Result<()> {
    let Some(token) = token_from_env() else {
        bail!("bridge serve: {TOKEN_VAR} is not set: choose a token and export it for the bridge and its clients");
    };
    let listener = tokio::net::TcpListener::bind(args.addr)
        .await
        .with_context(|| format!("--addr {}: cannot listen", args.addr))?;
    let (bridge, scripted, what): (Arc<dyn RobotBridge>, Option<Arc<dyn Scripted>>, String) = match &args.ros1 {
        Some(master) => {
            let dir = args.state_dir.clone().unwrap_or_else(|| crate::xdg::state_home().join("bridge"));
            ros1(master, &args.ros_ns, &args.ros_stop, args.pose_tolerance, &dir, Home::paper()).await?
        }
        None if args.sim => {
            let (bridge, control, what) = sim(&args)?;
            (Arc::new(bridge), Some(Arc::new(control)), what)
        }
        None => bail!("bridge serve: say which robot to serve: --sim (the simulator) or --ros1 MASTER_URI"),
    };
    if !args.addr.ip().is_loopback() {
        eprintln!(
            "bridge: warning: serving on {} reaches beyond this machine: anyone with the token can move the robot, \
             and the traffic is not encrypted (put TLS in front of it)",
            args.addr
        );
    }
    let running =
        server::start(listener, bridge.clone(), &token, scripted).with_context(|| format!("--addr {}", args.addr))?;
    println!("bridge: protocol v1, {what}, listening on http://{}", running.addr);
    tokio::select! {
        served = running.wait() => served,
        signal = terminated() => {
            // Asked to stop: the robot is halted first (the e-stop, journaled when there is a
            // state folder), then the bridge goes.
            let halted = bridge.estop().await;
            match halted {
                Ok(()) => eprintln!("bridge: {signal}: the robot is halted and the e-stop latched; stopping"),
                Err(e) => eprintln!("bridge: {signal}: halting the robot failed ({e}); stopping"),
            }
            Ok(())
        }
    }
}

/// Waits for SIGTERM or Ctrl-C; which it was.
async fn terminated() -> &'static str {
    #[cfg(unix)]
    {
        let Ok(mut term) = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) else {
            let _ = tokio::signal::ctrl_c().await;
            return "Ctrl-C";
        };
        tokio::select! {
            _ = term.recv() => "SIGTERM",
            _ = tokio::signal::ctrl_c() => "Ctrl-C",
        }
    }
    #[cfg(not(unix))]
    {
        let _ = tokio::signal::ctrl_c().await;
        "Ctrl-C"
    }
}

/// The simulator before the case's scenario, with its script.
fn sim(args: &ServeArgs) -> Result<(SimBridge, SimControl, String)> {
    let home = Home::paper();
    let (case, scenario) = crate::dataset::bundled::case_and_scenario(home, args.case.as_deref(), args.scenario)?;
    let step = Duration::from_millis(args.step_ms as u64);
    let (bridge, control) = simulator_within(home, &scenario, step, args.pose_tolerance, args.state_dir.as_deref())
        .map_err(|e| anyhow::anyhow!("case {}: {e}", case.id))?;
    if let Some(m) = args.pose_noise {
        let noise = Script { pose_noise: Some(m), ..Script::default() };
        control.robot().add_script(noise).map_err(|e| anyhow::anyhow!("--pose-noise: {e}"))?;
    }
    if let Some(path) = &args.script {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("--script {}: cannot read", path.display()))?;
        let script: Script = serde_json::from_str(&text)
            .with_context(|| format!("--script {}: not a simulator script", path.display()))?;
        control.robot().add_script(script).map_err(|e| anyhow::anyhow!("--script {}: {e}", path.display()))?;
    }
    Ok((bridge, control, format!("simulated robot on case {} scenario {}", case.id, args.scenario)))
}

type Served = (Arc<dyn RobotBridge>, Option<Arc<dyn Scripted>>, String);

/// A ROS 1 robot working in `home`'s fridge.
#[cfg(feature = "ros1")]
async fn ros1(master: &str, ns: &str, stop: &str, tolerance: f64, dir: &Path, home: &Home) -> Result<Served> {
    use super::ros1::{Ros1Control, Ros1Robot};
    let fridge = crate::world::fridge3d::Fridge3D::for_layout(&home.layout)?;
    let node = format!("/apricot_bridge_{}", std::process::id());
    let robot = Ros1Robot::connect(master, &node, ns, stop, fridge, home.layout.clone()).await;
    let robot = Arc::new(robot.map_err(|e| anyhow::anyhow!("--ros1: {e}"))?);
    let scripted: Option<Arc<dyn Scripted>> =
        if robot.scriptable() { Some(Arc::new(Ros1Control(robot.clone()))) } else { None };
    let bridge = super::plans::Executor::durable(robot, tolerance, dir).map_err(anyhow::Error::msg)?;
    Ok((Arc::new(bridge), scripted, format!("ROS 1 robot {ns} via {master}")))
}

#[cfg(not(feature = "ros1"))]
async fn ros1(_master: &str, _ns: &str, _stop: &str, _tolerance: f64, _dir: &Path, _home: &Home) -> Result<Served> {
    bail!(
        "--ros1: this apricot was built without the ROS 1 peer: build it with `cargo build --release --features ros1`"
    )
}
