//! Where apricot keeps what outlives a run: the XDG state folder (`$XDG_STATE_HOME/apricot`,
//! else `~/.local/state/apricot`, else `./apricot` when there is no home).

use std::path::PathBuf;

/// `$XDG_STATE_HOME/apricot`, else `~/.local/state/apricot`, else `./apricot`.
pub fn state_home() -> PathBuf {
    let base = std::env::var_os("XDG_STATE_HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".local/state")))
        .unwrap_or_else(|| PathBuf::from("."));
    base.join("apricot")
}
