//! Putting the daemon together: store, printers, scheduler and HTTP server.
use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;

use axum::Router;
use axum::extract::DefaultBodyLimit;
use axum::routing::{get, post};
use dualtile_profiles::{Printer, ProfileSet};
use dualtile_queue::store::Recovery;
use dualtile_queue::{DesignSpec, Store};
use tokio::sync::{Notify, broadcast, mpsc, watch};

use crate::config::PrinterConfig;
use crate::error::ApiError;
use crate::events::Event;
use crate::pipeline::Pipeline;
use crate::printer::{self, PrinterHandle, PrinterSetup, PrinterState, PrinterStatus};
use crate::scheduler::{Scheduler, Shared};
use crate::{octoprint, routes};
use dualtile_marlin::sim::memory::SimLog;

/// Everything `start` needs.
#[derive(Debug)]
pub struct Options {
    pub listen: SocketAddr,
    pub data_dir: PathBuf,
    pub printers: Vec<PrinterConfig>,
    pub workers: usize,
    pub max_upload_bytes: usize,
    pub profiles: ProfileSet,
    /// Users from the configuration file, made or updated at start.
    pub users: Vec<crate::config::UserConfig>,
    /// The dashboard's session cookie.
    pub web: crate::web::session::WebOptions,
}

#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    #[error(
        "refusing to listen on {0}: it is reachable from other machines and no API keys exist; \
         add a user first (`dualtile users add NAME --admin`) or listen on 127.0.0.1"
    )]
    OpenNonLoopback(SocketAddr),
    #[error("printers[{index}] `{name}`: {message}")]
    Printer { index: usize, name: String, message: String },
    #[error(transparent)]
    Store(#[from] dualtile_queue::StoreError),
    #[error("cannot listen on {addr}: {source}")]
    Bind { addr: SocketAddr, source: std::io::Error },
}

/// Handler state.
#[derive(Debug)]
pub struct App {
    pub shared: Arc<Shared>,
    pub data_dir: PathBuf,
    pub profiles: ProfileSet,
    pub pipeline: Arc<dyn Pipeline>,
    /// Turns true when the daemon stops.
    pub stop: watch::Receiver<bool>,
    pub max_upload_bytes: usize,
    pub web: crate::web::WebState,
}

impl App {
    pub async fn staging(&self) -> Result<tempfile::TempDir, ApiError> {
        let store = self.shared.store.clone();
        let data = self.data_dir.clone();
        tokio::task::spawn_blocking(move || store.staging_dir(&data))
            .await
            .map_err(ApiError::internal)?
            .map_err(ApiError::internal)
    }

    /// A design job's profile and material must exist and suit its target,
    /// and this build's pipeline must be able to make it.
    pub fn check_design(&self, spec: &DesignSpec) -> Result<(), ApiError> {
        spec.check_profiles(&self.profiles).map_err(ApiError::from)?;
        self.pipeline.check(spec).map_err(ApiError::from)
    }
}

/// A running daemon.
#[derive(Debug)]
pub struct Running {
    pub addr: SocketAddr,
    pub recovery: Recovery,
    /// What each simulated printer's firmware executed, by printer name.
    pub sim_logs: BTreeMap<String, SimLog>,
    stop: watch::Sender<bool>,
    server: tokio::task::JoinHandle<std::io::Result<()>>,
    scheduler: tokio::task::JoinHandle<()>,
}

impl Running {
    /// Stop accepting requests, let those in flight finish their durable
    /// writes, make running prints safe, then return.
    pub async fn shutdown(self) {
        let _ = self.stop.send(true);
        if let Ok(Err(e)) = self.server.await {
            tracing::error!("HTTP server: {e}");
        }
        let _ = self.scheduler.await;
    }
}

/// Open the store, start the printers and the scheduler, and listen.
pub async fn start(options: Options, pipeline: Arc<dyn Pipeline>) -> Result<Running, ServeError> {
    let data_dir = options.data_dir.clone();
    let (store, recovery) = tokio::task::spawn_blocking(move || Store::open(&data_dir))
        .await
        .map_err(|e| dualtile_queue::StoreError::User(e.to_string()))??;
    for id in &recovery.interrupted {
        tracing::warn!(job = id, "this print was cut short by the last stop; marked interrupted");
    }
    for id in &recovery.requeued {
        tracing::info!(job = id, "computation cut short by the last stop; queued again");
    }
    for user in &options.users {
        store.put_user(&user.name, user.admin, &user.key_sha256)?;
    }
    if !options.listen.ip().is_loopback() && !store.has_users()? {
        return Err(ServeError::OpenNonLoopback(options.listen));
    }
    let store = Arc::new(store);
    let (events, _) = broadcast::channel(1024);
    let (reports_tx, reports) = mpsc::channel(256);
    let mut printers = BTreeMap::new();
    let mut sim_logs = BTreeMap::new();
    for (index, config) in options.printers.iter().enumerate() {
        let err = |message: String| ServeError::Printer { index, name: config.name.clone(), message };
        let named = options.profiles.printer(&config.profile).map_err(|e| err(e.to_string()))?;
        let Printer::Fdm(profile) = &named.profile else {
            return Err(err(format!("`{}` is not an FDM profile; only FDM printers can be driven", config.profile)));
        };
        if let Some(material) = &config.material {
            match options.profiles.material(material).map(|m| m.profile.kind()) {
                Ok("filament") => {}
                Ok(kind) => return Err(err(format!("material `{material}` is a {kind}, not a filament"))),
                Err(e) => return Err(err(e.to_string())),
            }
        }
        let setup = PrinterSetup {
            name: config.name.clone(),
            profile: config.profile.clone(),
            port: config.port.clone(),
            bed_mm: [profile.bed.size_x_mm, profile.bed.size_y_mm, profile.bed.max_height_mm],
            material: config.material.clone(),
            auto_clear: config.port == "sim",
        };
        let handle = if config.port == "sim" {
            let host = crate::marlin::host_config(profile).map_err(err)?;
            let sim = crate::marlin::sim_config(profile, config.sim_pace());
            let (handle, log) = crate::marlin::spawn_sim(setup, host, sim, reports_tx.clone()).map_err(err)?;
            sim_logs.insert(config.name.clone(), log);
            handle
        } else {
            serial_printer(setup, profile, config, reports_tx.clone())
        };
        forward_status(&handle, events.clone());
        printers.insert(config.name.clone(), handle);
    }
    let (notices_tx, notices) = mpsc::channel(64);
    let shared = Arc::new(Shared { store, printers, events, wake: Notify::new(), notices: notices_tx });
    let (stop, stop_rx) = watch::channel(false);
    let scheduler = Scheduler::new(shared.clone(), pipeline.clone(), options.workers, reports, notices);
    let scheduler = tokio::spawn(scheduler.run(stop_rx.clone()));
    let app = Arc::new(App {
        shared,
        data_dir: options.data_dir.clone(),
        profiles: options.profiles,
        pipeline,
        stop: stop_rx.clone(),
        max_upload_bytes: options.max_upload_bytes,
        web: crate::web::WebState::new(options.web),
    });
    let router = router(app, options.max_upload_bytes);
    let listener = tokio::net::TcpListener::bind(options.listen)
        .await
        .map_err(|source| ServeError::Bind { addr: options.listen, source })?;
    let addr = listener.local_addr().map_err(|source| ServeError::Bind { addr: options.listen, source })?;
    tracing::info!(%addr, "listening");
    let mut stop_server = stop_rx;
    let server = tokio::spawn(async move {
        axum::serve(listener, router)
            .with_graceful_shutdown(async move {
                let _ = stop_server.wait_for(|s| *s).await;
            })
            .await
    });
    Ok(Running { addr, recovery, sim_logs, stop, server, scheduler })
}

/// A printer on a serial port, driven by the Marlin driver. A port that
/// cannot be opened (unplugged, wrong path) shows as offline with the reason,
/// and the daemon runs on.
fn serial_printer(
    setup: PrinterSetup,
    profile: &dualtile_profiles::FdmPrinter,
    config: &PrinterConfig,
    reports: mpsc::Sender<printer::Report>,
) -> PrinterHandle {
    let host = match crate::marlin::host_config(profile) {
        Ok(host) => host,
        Err(e) => return offline(&setup, e),
    };
    let baud = config.baud.unwrap_or(profile.firmware.baud_rate);
    let transport = match dualtile_marlin::transport::SerialTransport::open(std::path::Path::new(&config.port), baud) {
        Ok(t) => t,
        Err(e) => return offline(&setup, format!("cannot open {}: {e}", config.port)),
    };
    let fallback = setup.clone();
    crate::marlin::spawn(setup, Box::new(transport), host, reports)
        .unwrap_or_else(|e| offline(&fallback, format!("cannot start the printer driver on {}: {e}", config.port)))
}

fn offline(setup: &PrinterSetup, message: String) -> PrinterHandle {
    tracing::error!(printer = %setup.name, "{message}");
    PrinterHandle::offline(PrinterStatus {
        name: setup.name.clone(),
        kind: "fdm".into(),
        profile: setup.profile.clone(),
        port: setup.port.clone(),
        bed_mm: setup.bed_mm,
        material: setup.material.clone(),
        state: PrinterState::Offline,
        job: None,
        progress: 0.0,
        temperatures: printer::Temperatures::default(),
        message: Some(message),
    })
}

fn forward_status(handle: &PrinterHandle, events: broadcast::Sender<Event>) {
    let mut watch = handle.watch();
    tokio::spawn(async move {
        while watch.changed().await.is_ok() {
            let printer = watch.borrow_and_update().clone();
            let _ = events.send(Event::Printer { printer });
        }
    });
}

pub fn router(app: Arc<App>, max_upload_bytes: usize) -> Router {
    let api = Router::new()
        .route("/api/jobs", post(routes::submit).get(routes::list))
        .route("/api/jobs/{id}", get(routes::show))
        .route("/api/jobs/{id}/cancel", post(routes::cancel))
        .route("/api/jobs/{id}/start", post(routes::start))
        .route("/api/jobs/{id}/retry", post(routes::retry))
        .route("/api/jobs/{id}/move", post(routes::reorder))
        .route("/api/jobs/{id}/artifacts/{name}", get(routes::artifact))
        .route("/api/printers", get(routes::printers))
        .route("/api/printers/{name}/{action}", post(routes::printer_action))
        .route("/api/queue/{action}", post(routes::queue_action))
        .route("/api/events", get(routes::events))
        .route("/api/version", get(octoprint::version))
        .route("/api/files/local", post(octoprint::upload));
    let pages = crate::web::routes().layer(axum::middleware::from_fn(crate::web::security_headers));
    api.merge(pages).fallback(routes::not_found).layer(DefaultBodyLimit::max(max_upload_bytes)).with_state(app)
}
