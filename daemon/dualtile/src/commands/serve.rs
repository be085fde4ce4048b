//! `dualtile serve` and `dualtile users add`.
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use anyhow::Context as _;
use dualtile_api::config::DEFAULT_LISTEN;
use dualtile_api::{Config, Fabrication, Options};
use dualtile_queue::Store;

use crate::daemon_cli::{ServeArgs, UsersCommand};
use crate::failure::Failure;

/// The data folder: `--data`, else the config's, else `$STATE_DIRECTORY`
/// (systemd's `StateDirectory=`), else `$XDG_DATA_HOME/dualtile`, else
/// `~/.local/share/dualtile`, else `/var/lib/dualtile`.
pub fn data_dir(flag: Option<&Path>, config: Option<&Config>) -> PathBuf {
    if let Some(dir) = flag.map(Path::to_owned).or_else(|| config.and_then(|c| c.data_dir.clone())) {
        return dir;
    }
    if let Some(state) = std::env::var_os("STATE_DIRECTORY") {
        // systemd passes a colon-separated list when several are configured.
        if let Some(first) = state.to_string_lossy().split(':').find(|s| !s.is_empty()) {
            return PathBuf::from(first);
        }
    }
    if let Some(xdg) = std::env::var_os("XDG_DATA_HOME").filter(|v| !v.is_empty()) {
        return PathBuf::from(xdg).join("dualtile");
    }
    if let Some(home) = std::env::var_os("HOME").filter(|v| !v.is_empty()) {
        return PathBuf::from(home).join(".local/share/dualtile");
    }
    PathBuf::from("/var/lib/dualtile")
}

pub fn load_config(path: Option<&Path>) -> Result<Config, Failure> {
    match path {
        Some(path) => Config::load(path).map_err(Failure::user),
        None => Ok(Config::default()),
    }
}

pub fn serve(args: &ServeArgs) -> Result<(), Failure> {
    let config = load_config(args.config.as_deref())?;
    let listen = match args.listen.or(config.listen) {
        Some(addr) => addr,
        None => DEFAULT_LISTEN.parse().context("default listen address")?,
    };
    let data_dir = data_dir(args.data.as_deref(), Some(&config));
    let profiles = match &config.profiles {
        Some(dir) => dualtile_profiles::ProfileSet::load_over_builtin(dir),
        None => dualtile_profiles::ProfileSet::builtin(),
    }
    .map_err(Failure::user)?;
    let pipeline = Arc::new(Fabrication::new(profiles.clone()));
    let options = Options {
        listen,
        data_dir: data_dir.clone(),
        printers: config.printers(),
        workers: config.workers,
        max_upload_bytes: usize::try_from(config.max_upload_mb.saturating_mul(1024 * 1024)).unwrap_or(usize::MAX),
        profiles,
        users: config.users.clone(),
        web: config.web_options(),
    };
    let runtime = tokio::runtime::Runtime::new().context("starting the async runtime")?;
    runtime.block_on(async move {
        // Listen for signals before telling anyone we are up: a SIGTERM
        // right after readiness must already be a clean stop.
        let stop = stop_signals()?;
        let running = dualtile_api::start(options, pipeline).await.map_err(|e| match e {
            dualtile_api::ServeError::Store(e) => Failure::Internal(e.into()),
            other => Failure::user(other),
        })?;
        tracing::info!(data = %data_dir.display(), "data folder");
        // One line on stdout for scripts and tests: where to reach us.
        println!("listening on http://{}", running.addr);
        notify(&[sd_notify::NotifyState::Ready]);
        spawn_watchdog();
        stop.await;
        tracing::info!("stopping: no new requests; making running prints safe");
        notify(&[sd_notify::NotifyState::Stopping]);
        running.shutdown().await;
        Ok(())
    })
}

/// Tell systemd (if it is listening; a no-op otherwise).
fn notify(state: &[sd_notify::NotifyState<'_>]) {
    if let Err(e) = sd_notify::notify(false, state) {
        tracing::warn!("sd_notify: {e}");
    }
}

/// Ping systemd's watchdog at half its interval while the runtime is alive:
/// a wedged runtime stops the pings and systemd restarts us.
fn spawn_watchdog() {
    let mut usec = 0;
    if !sd_notify::watchdog_enabled(false, &mut usec) || usec == 0 {
        return;
    }
    let every = Duration::from_micros(usec / 2);
    tokio::spawn(async move {
        let mut tick = tokio::time::interval(every);
        loop {
            tick.tick().await;
            notify(&[sd_notify::NotifyState::Watchdog]);
        }
    });
}

/// A future that completes on SIGTERM or SIGINT; the handlers are installed
/// when this returns.
fn stop_signals() -> Result<impl Future<Output = ()>, Failure> {
    use tokio::signal::unix::{SignalKind, signal};
    let mut term = signal(SignalKind::terminate()).context("listening for SIGTERM")?;
    let mut int = signal(SignalKind::interrupt()).context("listening for SIGINT")?;
    Ok(async move {
        tokio::select! {
            _ = term.recv() => tracing::info!("SIGTERM"),
            _ = int.recv() => tracing::info!("SIGINT"),
        }
    })
}

pub fn users(command: UsersCommand) -> Result<(), Failure> {
    match command {
        UsersCommand::Add { name, admin, data } => {
            let dir = data_dir(data.as_deref(), None);
            let store = Store::open_shared(&dir).map_err(|e| Failure::Internal(e.into()))?;
            let key = store.add_user(&name, admin).map_err(|e| match e {
                dualtile_queue::StoreError::User(m) => Failure::user(m),
                other => Failure::Internal(other.into()),
            })?;
            eprintln!(
                "added {} `{name}` in {}; the key is shown only now:",
                if admin { "admin" } else { "member" },
                dir.display()
            );
            println!("{}", key.secret);
            Ok(())
        }
    }
}
