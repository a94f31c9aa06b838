//! `apricot bridge serve`: protocol v1 on an address, in front of the simulator (a case's
//! scenario, optionally a script of faults and disturbances). Reads its flags and the token and
//! hands over to `server`; what the protocol does lives there and in `plans`.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use anyhow::{Context as _, Result, bail};
use clap::{Args, Subcommand};

use super::sim::{Script, simulator};
use super::{DEFAULT_ADDR, TOKEN_VAR, server};
use crate::fridge::Catalog;

#[derive(Subcommand)]
pub enum BridgeCommand {
    /// Serve protocol v1 (docs/bridge.openapi.yaml); the token is read from APRICOT_BRIDGE_TOKEN.
    Serve(ServeArgs),
}

#[derive(Args)]
pub struct ServeArgs {
    /// Put the simulated robot behind the protocol (the only robot this build serves).
    #[arg(long)]
    pub sim: bool,
    /// Where to listen (loopback by default; port 0 picks a free one, printed at start).
    #[arg(long, default_value = DEFAULT_ADDR)]
    pub addr: SocketAddr,
    /// The case whose scenario the simulator starts from (FILE or FILE:ID; default: the bundled one).
    #[arg(long, value_name = "FILE[:ID]")]
    pub case: Option<String>,
    /// Which of the case's scenarios.
    #[arg(long, default_value_t = 0)]
    pub scenario: usize,
    /// The simulated robot's time per action, in milliseconds (0 to 60000).
    #[arg(long, default_value_t = 500, value_parser = clap::value_parser!(u64).range(0..=60000))]
    pub step_ms: u64,
    /// Faults and disturbances for the simulator, as JSON (the body of POST /v1/sim/script).
    #[arg(long, value_name = "FILE")]
    pub script: Option<PathBuf>,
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
    if !args.sim {
        bail!("bridge serve: say which robot to serve: --sim (the simulator)");
    }
    let Some(token) = token_from_env() else {
        bail!("bridge serve: {TOKEN_VAR} is not set: choose a token and export it for the bridge and its clients");
    };
    let catalog = Catalog::builtin();
    let (case, scenario) = crate::cli::case_and_scenario(catalog, args.case.as_deref(), args.scenario)?;
    let (bridge, control) = simulator(catalog, &scenario, Duration::from_millis(args.step_ms))
        .map_err(|e| anyhow::anyhow!("case {}: {e}", case.id))?;
    if let Some(path) = &args.script {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("--script {}: cannot read", path.display()))?;
        let script: Script = serde_json::from_str(&text)
            .with_context(|| format!("--script {}: not a simulator script", path.display()))?;
        control.robot().add_script(script).map_err(|e| anyhow::anyhow!("--script {}: {e}", path.display()))?;
    }
    let listener = tokio::net::TcpListener::bind(args.addr)
        .await
        .with_context(|| format!("--addr {}: cannot listen", args.addr))?;
    let running = server::start(listener, Arc::new(bridge), &token, Some(control))
        .with_context(|| format!("--addr {}", args.addr))?;
    println!(
        "bridge: protocol v1, simulated robot on case {} scenario {}, listening on http://{}",
        case.id, args.scenario, running.addr
    );
    running.wait().await
}
