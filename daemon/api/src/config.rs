//! The daemon's configuration file (TOML). Everything has a default, so
//! `dualtile serve` works without one.
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::time::Duration;

use serde::Deserialize;

/// Where the daemon listens without `--listen`: loopback only.
pub const DEFAULT_LISTEN: &str = "127.0.0.1:8090";
pub const DEFAULT_MAX_UPLOAD_MB: u64 = 256;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    #[serde(default)]
    pub listen: Option<SocketAddr>,
    #[serde(default)]
    pub data_dir: Option<PathBuf>,
    /// Design jobs computed at once (default 1: the pipeline uses every core itself).
    #[serde(default = "one")]
    pub workers: usize,
    #[serde(default = "default_upload")]
    pub max_upload_mb: u64,
    /// More profiles (a file or folder) on top of the shipped ones.
    #[serde(default)]
    pub profiles: Option<PathBuf>,
    /// Printers of the farm; without any, one simulated printer.
    #[serde(default)]
    pub printers: Vec<PrinterConfig>,
    /// Users with their keys' SHA-256 (`printf %s "$KEY" | sha256sum`), so
    /// the file holds no secret; made or updated in the store at start.
    #[serde(default)]
    pub users: Vec<UserConfig>,
    /// For the client commands: the server URL and key.
    #[serde(default)]
    pub client: ClientConfig,
    /// The dashboard's sessions.
    #[serde(default)]
    pub web: WebConfig,
}

/// `[web]`: the dashboard's session cookie.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WebConfig {
    /// Hours a sign-in lasts (default 12).
    #[serde(default = "twelve")]
    pub session_hours: u64,
    /// Send the cookie only over HTTPS (`Secure`): set this when the
    /// dashboard is reached through a TLS proxy. Default false (plain HTTP on a LAN).
    #[serde(default)]
    pub secure_cookie: bool,
}

impl Default for WebConfig {
    fn default() -> Self {
        Self { session_hours: 12, secure_cookie: false }
    }
}

fn twelve() -> u64 {
    12
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClientConfig {
    pub server: Option<String>,
    pub api_key: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UserConfig {
    pub name: String,
    #[serde(default)]
    pub admin: bool,
    /// Lower-case hex SHA-256 of the user's API key.
    pub key_sha256: String,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrinterConfig {
    pub name: String,
    /// Machine profile name, e.g. `prusa-mk3s`.
    pub profile: String,
    /// `sim` for the built-in simulator, or a serial port path.
    pub port: String,
    /// Serial speed; default from the profile.
    #[serde(default)]
    pub baud: Option<u32>,
    /// For `sim`: time the simulator takes at least per command, in milliseconds.
    #[serde(default)]
    pub sim_ms_per_line: Option<u64>,
    /// For `sim`: moves take their planned time from the G-code's feedrates,
    /// this many times faster than real (1 = real time, 60 = an hour's print
    /// in a minute). Default: moves take no time.
    #[serde(default)]
    pub sim_speed: Option<f64>,
    /// The filament loaded (a material profile name, `pla`); jobs for
    /// another material wait for another printer. Default: not said, any.
    #[serde(default)]
    pub material: Option<String>,
}

fn one() -> usize {
    1
}

fn default_upload() -> u64 {
    DEFAULT_MAX_UPLOAD_MB
}

impl Default for Config {
    fn default() -> Self {
        Self {
            listen: None,
            data_dir: None,
            workers: 1,
            max_upload_mb: DEFAULT_MAX_UPLOAD_MB,
            profiles: None,
            printers: Vec::new(),
            users: Vec::new(),
            client: ClientConfig::default(),
            web: WebConfig::default(),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{path}: {message}")]
    Invalid { path: PathBuf, message: String },
}

impl Config {
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read { path: path.into(), source })?;
        let config: Self = toml::from_str(&text)
            .map_err(|e| ConfigError::Invalid { path: path.into(), message: e.message().to_owned() })?;
        config.validate().map_err(|message| ConfigError::Invalid { path: path.into(), message })?;
        Ok(config)
    }

    pub fn validate(&self) -> Result<(), String> {
        if self.workers == 0 || self.workers > 64 {
            return Err(format!("workers: must be 1 to 64, got {}", self.workers));
        }
        if self.max_upload_mb == 0 || self.max_upload_mb > 16 * 1024 {
            return Err(format!("max_upload_mb: must be 1 to 16384, got {}", self.max_upload_mb));
        }
        if self.web.session_hours == 0 || self.web.session_hours > 24 * 365 {
            return Err(format!("web.session_hours: must be 1 to 8760, got {}", self.web.session_hours));
        }
        let mut names = std::collections::BTreeSet::new();
        let mut hashes = std::collections::BTreeSet::new();
        for (i, u) in self.users.iter().enumerate() {
            dualtile_queue::users::check_user_name(&u.name).map_err(|m| format!("users[{i}].name: {m}"))?;
            if !names.insert(&u.name) {
                return Err(format!("users[{i}].name: `{}` is listed twice", u.name));
            }
            let hex = u.key_sha256.len() == 64 && u.key_sha256.chars().all(|c| matches!(c, '0'..='9' | 'a'..='f'));
            if !hex {
                return Err(format!(
                    "users[{i}].key_sha256: must be 64 lower-case hex digits (`sha256sum` of the key)"
                ));
            }
            if !hashes.insert(&u.key_sha256) {
                return Err(format!("users[{i}].key_sha256: the same key is given to two users"));
            }
        }
        let mut seen = std::collections::BTreeSet::new();
        for (i, p) in self.printers.iter().enumerate() {
            let ok = !p.name.is_empty()
                && p.name.len() <= 64
                && p.name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || matches!(c, '-' | '_'));
            if !ok {
                return Err(format!("printers[{i}].name: `{}` is not a valid printer name (a-z, 0-9, -, _)", p.name));
            }
            if !seen.insert(&p.name) {
                return Err(format!("printers[{i}].name: `{}` is listed twice", p.name));
            }
            if let Some(speed) = p.sim_speed
                && !(speed.is_finite() && (0.01..=1e6).contains(&speed))
            {
                return Err(format!("printers[{i}].sim_speed: must be between 0.01 and 1000000, got {speed}"));
            }
            if p.sim_ms_per_line.is_some_and(|ms| ms > 60_000) {
                return Err(format!("printers[{i}].sim_ms_per_line: at most 60000 ms"));
            }
        }
        Ok(())
    }

    pub fn web_options(&self) -> crate::web::session::WebOptions {
        crate::web::session::WebOptions {
            session_ttl: Duration::from_secs(self.web.session_hours * 3600),
            secure_cookie: self.web.secure_cookie,
        }
    }

    /// The printers to run: the configured ones, or one simulator.
    pub fn printers(&self) -> Vec<PrinterConfig> {
        if self.printers.is_empty() {
            vec![PrinterConfig {
                name: "sim".into(),
                profile: "prusa-mk3s".into(),
                port: "sim".into(),
                baud: None,
                sim_ms_per_line: None,
                sim_speed: None,
                material: None,
            }]
        } else {
            self.printers.clone()
        }
    }
}

impl PrinterConfig {
    pub fn sim_pace(&self) -> crate::marlin::SimPace {
        crate::marlin::SimPace {
            speed: self.sim_speed,
            per_command: Duration::from_millis(self.sim_ms_per_line.unwrap_or(0)),
        }
    }
}
