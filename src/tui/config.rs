//! The console's settings: `assets/console.toml` built in, the user's file merged over it
//! (`$APRICOT_CONFIG`, else `$XDG_CONFIG_HOME/apricot/config.toml`, else
//! `~/.config/apricot/config.toml`), and flags over both (the caller applies those).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::toml_error::explain;

const DEFAULTS: &str = include_str!("../../assets/console.toml");

#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    pub theme: String,
    pub robot_step_ms: u64,
    /// `sim` or a robot bridge's address (docs/bridge.md).
    pub robot: String,
    pub journal: String,
    pub log_file: String,
    pub log_level: String,
    /// The operator's own objects (`--catalog`), empty for the builtin ones.
    pub catalog: String,
}

/// The user's config file, if one is set or exists in the usual place.
pub fn user_path() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("APRICOT_CONFIG") {
        return Some(PathBuf::from(p));
    }
    let base = std::env::var_os("XDG_CONFIG_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".config")))?;
    Some(base.join("apricot").join("config.toml")).filter(|p| p.exists())
}

impl Config {
    /// The built-in settings with the file at `path` (if any) merged over them.
    pub fn load(path: Option<&Path>) -> Result<Config, String> {
        let name = path.map_or("built-in console settings".to_string(), |p| format!("config {}", p.display()));
        let user = match path {
            Some(path) => std::fs::read_to_string(path).map_err(|e| format!("{name}: {e}"))?,
            None => String::new(),
        };
        let config: Config = merged(DEFAULTS, &user, &name, "setting")?;
        config
            .level()
            .map(|_| config.clone())
            .ok_or_else(|| format!("{name}: log_level '{}' is not error, warn, info, debug or trace", config.log_level))
    }

    pub fn level(&self) -> Option<tracing::Level> {
        self.log_level.parse().ok()
    }

    /// A path setting: empty means the default under `$XDG_STATE_HOME/apricot`.
    pub fn state_path(value: &str, file: &str) -> PathBuf {
        if !value.is_empty() {
            return PathBuf::from(value);
        }
        crate::xdg::state_home().join(file)
    }
}

/// `user`'s TOML over `defaults`' (built in, and known to be complete), read as a `T`: what the
/// user leaves out keeps its default, and a key the defaults do not have is an error naming it
/// (`name` says where, `noun` what a key is: "setting").
pub fn merged<T: serde::de::DeserializeOwned>(defaults: &str, user: &str, name: &str, noun: &str) -> Result<T, String> {
    let mut table: toml::Table = toml::from_str(defaults).map_err(|e| format!("{name}: the built-in {noun}s: {e}"))?;
    let user_text = user;
    let user: toml::Table = toml::from_str(user).map_err(|e| format!("{name}: {}", explain(user_text, &e)))?;
    for (key, value) in user {
        if !table.contains_key(&key) {
            return Err(format!("{name}: unknown {noun} '{key}'"));
        }
        table.insert(key, value);
    }
    // Read from the merged text, so that the error's span finds the key at fault (the user's:
    // the defaults are known to be right).
    let text = toml::to_string(&table).map_err(|e| format!("{name}: {e}"))?;
    toml::from_str(&text).map_err(|e| format!("{name}: {}", explain(&text, &e)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_user_file_overrides_only_what_it_names_and_bad_keys_are_named() {
        let dir = std::env::temp_dir().join(format!("apricot-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("config.toml");
        std::fs::write(&path, "theme = \"light\"\n").unwrap();
        let c = Config::load(Some(&path)).unwrap();
        assert_eq!((c.theme.as_str(), c.robot_step_ms), ("light", 400));
        std::fs::write(&path, "colour = \"red\"\n").unwrap();
        assert!(Config::load(Some(&path)).unwrap_err().contains("unknown setting 'colour'"));
        std::fs::write(&path, "robot_step_ms = \"fast\"\n").unwrap();
        let wrong = Config::load(Some(&path)).unwrap_err();
        assert!(wrong.contains("config.toml") && wrong.contains("robot_step_ms"), "{wrong}");
        std::fs::write(&path, "log_level = \"loud\"\n").unwrap();
        assert!(Config::load(Some(&path)).unwrap_err().contains("'loud'"));
        std::fs::remove_dir_all(&dir).ok();
        assert_eq!(Config::load(None).unwrap().theme, "default");
    }
}
