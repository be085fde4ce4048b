//! `dualtile run JOB`: a job end to end on this machine, without a daemon.
//! A design job runs through the pipeline (one progress bar per stage),
//! leaves its artifacts in the output folder and prints a summary; when the
//! job says `print`, its G-code then streams to the built-in simulated
//! printer of the job's profile. A print job (or a bare G-code file) only
//! streams.
use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Duration;

use anyhow::Context as _;
use dualtile_marlin::PrintJob;
use dualtile_marlin::driver::{self, Command, PrintError, Printer};
use dualtile_marlin::sim::memory;
use dualtile_pipeline::{Cancel, Control, DesignSpec, Inputs, PipelineError, Progress, Report, Stage};
use dualtile_profiles::ProfileSet;
use dualtile_queue::JobSpec;
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::daemon_cli::RunArgs;
use crate::failure::Failure;

/// Printer profile for a bare G-code file or a print job.
const DEFAULT_PRINT_PROFILE: &str = "prusa-mk3s";

pub fn run(args: RunArgs) -> Result<(), Failure> {
    if let Some(k) = args.sim_speed
        && !(k.is_finite() && (0.01..=1e6).contains(&k))
    {
        return Err(Failure::user(format!("--sim-speed must be between 0.01 and 1000000, got {k}")));
    }
    let speed = args.sim_speed;
    let name = args.job.file_name().and_then(|n| n.to_str()).unwrap_or("").to_owned();
    if dualtile_queue::spec::has_gcode_extension(&name) {
        return print_locally(&args.job, DEFAULT_PRINT_PROFILE, speed).map(|_| ());
    }
    let text = std::fs::read_to_string(&args.job).map_err(|e| Failure::user(format!("{}: {e}", args.job.display())))?;
    let spec = dualtile_pipeline::spec::parse(&text).map_err(|e| Failure::user(prefixed(&args.job, &e.to_string())))?;
    let folder = args.job.parent().map_or_else(|| PathBuf::from("."), PathBuf::from);
    match spec {
        JobSpec::Print(p) => print_locally(&folder.join(&p.gcode), DEFAULT_PRINT_PROFILE, speed).map(|_| ()),
        JobSpec::Design(d) => {
            let out = args.out.unwrap_or_else(|| PathBuf::from(format!("{}-out", slug(&d.name))));
            design(&args.job, &d, &folder, &out, speed)
        }
    }
}

fn prefixed(job: &Path, errors: &str) -> String {
    errors.lines().map(|l| format!("{}: {l}", job.display())).collect::<Vec<_>>().join("\n")
}

fn design(job: &Path, spec: &DesignSpec, folder: &Path, out: &Path, speed: Option<f64>) -> Result<(), Failure> {
    let profiles = ProfileSet::builtin().map_err(Failure::user)?;
    let stages = dualtile_pipeline::plan(spec, &profiles).map_err(|e| Failure::user(prefixed(job, &e.to_string())))?;
    let bars = StageBars::new(&stages);
    let cancel = Cancel::new();
    let progress = |p: Progress| bars.update(p);
    let inputs = Inputs { files: folder, profiles: &profiles };
    let watch = interrupt::Watch::start(cancel.clone())?;
    let result = dualtile_pipeline::run(spec, &inputs, out, Control::new(&progress, &cancel));
    drop(watch);
    bars.finish();
    let report = result.map_err(|e| match e {
        PipelineError::Cancelled(stage) if cancel.is_cancelled() => {
            Failure::Interrupted(format!("the {stage} stage was stopped; nothing was published to {}", out.display()))
        }
        e if e.is_input() => Failure::user(e),
        e => Failure::Internal(anyhow::Error::new(e).context("the pipeline")),
    })?;
    print_summary(&report, out);
    if spec.print {
        let Some(gcode) = report.gcode() else {
            return Err(Failure::user("the job asks to print, but its target made no G-code"));
        };
        print_locally(&out.join(gcode), &spec.profile, speed)?;
    }
    Ok(())
}

fn print_summary(report: &Report, out: &Path) {
    println!("{}: {} target, {} with {}", report.name, report.target, report.profile, report.material);
    println!("  artifacts:  {} ({})", out.display(), report.artifacts.join(", "));
    if let Some(t) = &report.tiling {
        println!(
            "  tiling:     {} / {}{}, rule {}, energy {:.4}, fidelity φ solid {:.3}, hollow {:.3} (lower is closer)",
            t.primary,
            t.secondary,
            if t.suggested { " (suggested from the library)" } else { "" },
            t.rule,
            t.energy,
            t.fidelity_solid,
            t.fidelity_hollow
        );
    }
    if let Some(p) = &report.print {
        println!(
            "  print:      {} layers, {:.1} × {:.1} × {:.1} mm, estimated {}, filament {:.2} m ({:.1} g)",
            p.layers,
            p.size_mm[0],
            p.size_mm[1],
            p.size_mm[2],
            dualtile_gcode::writer::duration(p.time_s),
            p.filament_mm / 1000.0,
            p.filament_g
        );
    }
    if let Some(s) = &report.sla {
        println!(
            "  resin:      {} layers, {} support points, estimated {:.0} min, {:.1} ml",
            s.layers,
            s.support_points,
            s.time_s / 60.0,
            s.resin_ml
        );
    }
    if let Some(l) = &report.laser {
        println!(
            "  laser:      {} pieces, {} bridges (narrowest {:.2} mm), cut {:.0} mm, estimated {:.1} min",
            l.pieces,
            l.bridges,
            l.min_bridge_width_mm.unwrap_or(0.0),
            l.cut_length_mm,
            l.time_s / 60.0
        );
    }
    if let Some(s) = &report.shell {
        println!(
            "  shell:      {} hollow tiles cut ({} left solid), {:.1} × {:.1} × {:.1} mm, {:.1} cm³, thinnest wall {:.2} mm",
            s.tiles_cut, s.tiles_left_solid, s.size_mm[0], s.size_mm[1], s.size_mm[2], s.volume_cm3, s.min_wall_mm
        );
    }
    if let Some(f) = &report.fem {
        println!(
            "  fem:        safety factor {:.2} (required {:.2}: {}), max von Mises {:.2} MPa, max displacement {:.3} mm, {} solve(s)",
            f.safety_factor,
            f.required_safety_factor,
            if f.passes { "passes" } else { "FAILS" },
            f.max_von_mises_mpa,
            f.max_displacement_mm,
            f.iterations
        );
    }
    let times: Vec<String> = report.stages.iter().map(|s| format!("{} {:.1} s", s.stage, s.seconds)).collect();
    println!("  stages:     {}", times.join(", "));
}

/// One bar per stage of the run. indicatif (already the workspace's choice
/// for `dualtile stream`) draws several bars at once and redraws them at a
/// bounded rate, so a stage reporting often costs nothing; off a terminal
/// the bars are hidden and each stage's end is logged as a line instead.
struct StageBars {
    bars: Vec<(Stage, ProgressBar)>,
    terminal: bool,
    ended: Mutex<Vec<Stage>>,
}

impl StageBars {
    fn new(stages: &[Stage]) -> Self {
        let terminal = std::io::stderr().is_terminal();
        let multi = MultiProgress::with_draw_target(if terminal {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        });
        let style = ProgressStyle::with_template("{prefix:>8} {spinner} [{bar:30}] {percent:>3}% {elapsed:>4} {msg}")
            .expect("the template is valid")
            .progress_chars("=> ");
        let bars = stages
            .iter()
            .map(|&stage| {
                let bar = multi.add(ProgressBar::new(1000).with_style(style.clone()).with_prefix(stage.as_str()));
                bar.set_message("waiting");
                (stage, bar)
            })
            .collect();
        Self { bars, terminal, ended: Mutex::new(Vec::new()) }
    }

    fn update(&self, p: Progress) {
        let Some((_, bar)) = self.bars.iter().find(|(s, _)| *s == p.stage) else { return };
        if p.fraction <= 0.0 {
            bar.reset_elapsed();
            bar.enable_steady_tick(Duration::from_millis(120));
            bar.set_message("");
        }
        bar.set_position((p.fraction * 1000.0) as u64);
        if p.fraction >= 1.0 {
            bar.finish_with_message("done");
            let mut ended = self.ended.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
            if !self.terminal && !ended.contains(&p.stage) {
                ended.push(p.stage);
                eprintln!(
                    "{:>8} done in {:.1} s ({:>3.0}% of the job)",
                    p.stage,
                    bar.elapsed().as_secs_f64(),
                    p.overall * 100.0
                );
            }
        }
    }

    fn finish(&self) {
        for (_, bar) in &self.bars {
            if !bar.is_finished() {
                bar.abandon_with_message("stopped");
            }
        }
    }
}

fn slug(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' }).collect()
}

/// Stream a G-code file to an in-process simulated Marlin printer of
/// `profile`, through the same host protocol and driver as a USB printer
/// (line numbers, checksums, resends); returns the lines the printer
/// acknowledged and the seconds taken.
fn print_locally(gcode: &Path, profile: &str, speed: Option<f64>) -> Result<(usize, f64), Failure> {
    if !gcode.is_file() {
        return Err(Failure::user(format!("{}: no such G-code file", gcode.display())));
    }
    let profiles = ProfileSet::builtin().map_err(Failure::user)?;
    let fdm = profiles.fdm_printer(profile).map_err(Failure::user)?;
    let config = dualtile_api::marlin::host_config(fdm).map_err(Failure::user)?;
    let pace = dualtile_api::marlin::SimPace { speed, per_command: Duration::ZERO };
    let sim = dualtile_api::marlin::sim_config(fdm, pace);
    let text = std::fs::read_to_string(gcode).map_err(|e| Failure::user(format!("{}: {e}", gcode.display())))?;
    let job = PrintJob::from_gcode(&text, config.max_line_bytes)
        .map_err(|e| Failure::user(format!("{}: {e}", gcode.display())))?;
    let cancel_gcode = config.cancel_gcode.clone();
    let terminal = std::io::stderr().is_terminal();
    let bar = if terminal { ProgressBar::new(1000) } else { ProgressBar::hidden() };
    bar.set_style(
        ProgressStyle::with_template("{prefix:>8} [{bar:30}] {percent:>3}% {elapsed:>4}")
            .expect("the template is valid")
            .progress_chars("=> "),
    );
    bar.set_prefix("print");
    let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().context("runtime")?;
    runtime.block_on(async move {
        let (transport, simulator) = memory::spawn(sim).map_err(Failure::user)?;
        let printer = Printer::spawn(Box::new(transport), config).context("starting the printer driver")?;
        let mut sigint = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::interrupt())
            .context("listening for Ctrl-C")?;
        let mut shown = -1;
        let on_progress = |p: &dualtile_marlin::Progress| {
            bar.set_position((p.percent * 10.0) as u64);
            let tenth = (p.percent / 10.0) as i32;
            if !terminal && tenth > shown {
                shown = tenth;
                eprintln!("printing on the simulated {profile}: {:>3}%", tenth * 10);
            }
        };
        let mut interrupted = false;
        let result = {
            let print = driver::print(&printer, job, Duration::from_millis(100), on_progress);
            tokio::pin!(print);
            loop {
                tokio::select! {
                    result = &mut print => break result,
                    _ = sigint.recv() => {
                        if interrupted {
                            eprintln!("interrupted again: exiting without waiting for the printer");
                            std::process::exit(130);
                        }
                        interrupted = true;
                        eprintln!("interrupted: cancelling the print (the printer's cancel G-code turns the heaters off)…");
                        let _ = printer.request(Command::Cancel).await;
                    }
                }
            }
        };
        bar.finish();
        printer.close().await;
        let executed = simulator.stop();
        match result {
            Ok(summary) => {
                let seconds = summary.elapsed.as_secs_f64();
                println!(
                    "printed {} on the simulated {profile}: {} lines acknowledged in {seconds:.1} s \
                     ({} sent with line numbers and checksums, {} resends, {} stalls; protocol lines included)",
                    gcode.display(),
                    summary.lines,
                    summary.stats.transmitted,
                    summary.stats.resends,
                    summary.stats.stalls,
                );
                Ok((summary.lines, seconds))
            }
            Err(PrintError::Cancelled) if interrupted => {
                let commands: Vec<String> = executed.into_iter().map(|e| e.command).collect();
                Err(Failure::Interrupted(cancel_message(&commands, &cancel_gcode)))
            }
            Err(e) => Err(Failure::user(format!("print failed: {e}"))),
        }
    })
}

/// What an interrupted print did, from what the simulated firmware executed:
/// the cancel G-code's commands must be the last it executed.
fn cancel_message(executed: &[String], cancel: &[String]) -> String {
    let tail: Vec<&str> = executed.iter().rev().take(cancel.len()).rev().map(String::as_str).collect();
    if !cancel.is_empty() && tail == cancel {
        format!("the print was cancelled; the printer received its cancel G-code ({})", cancel.join(", "))
    } else {
        format!("the print was cancelled, but the printer's last commands were not its cancel G-code: {tail:?}")
    }
}

/// Ctrl-C during the computation: the first sets the run's cancel token (the
/// running stage stops at its next poll and nothing is published), a second
/// exits at once.
mod interrupt {
    use dualtile_pipeline::Cancel;
    use tokio::signal::unix::{SignalKind, signal};

    use crate::failure::Failure;

    /// Listens while it lives; dropping it stops the listener.
    pub struct Watch {
        stop: Option<tokio::sync::oneshot::Sender<()>>,
        thread: Option<std::thread::JoinHandle<()>>,
    }

    impl Watch {
        /// Returns once the handler is installed, so a Ctrl-C from then on is caught.
        pub fn start(cancel: Cancel) -> Result<Self, Failure> {
            let (stop, mut stopped) = tokio::sync::oneshot::channel::<()>();
            let (ready_tx, ready) = std::sync::mpsc::channel();
            let thread = std::thread::spawn(move || {
                let runtime = match tokio::runtime::Builder::new_current_thread().enable_all().build() {
                    Ok(r) => r,
                    Err(e) => return drop(ready_tx.send(Err(e.to_string()))),
                };
                runtime.block_on(async move {
                    let mut sigint = match signal(SignalKind::interrupt()) {
                        Ok(s) => s,
                        Err(e) => return drop(ready_tx.send(Err(e.to_string()))),
                    };
                    let _ = ready_tx.send(Ok(()));
                    tokio::select! {
                        _ = sigint.recv() => {}
                        _ = &mut stopped => return,
                    }
                    eprintln!("interrupted: stopping the running stage (Ctrl-C again to exit at once)…");
                    cancel.cancel();
                    tokio::select! {
                        _ = sigint.recv() => {
                            eprintln!("interrupted again: exiting");
                            std::process::exit(130);
                        }
                        _ = &mut stopped => {}
                    }
                });
            });
            match ready.recv() {
                Ok(Ok(())) => Ok(Self { stop: Some(stop), thread: Some(thread) }),
                Ok(Err(e)) => Err(Failure::Internal(anyhow::anyhow!("listening for Ctrl-C: {e}"))),
                Err(_) => Err(Failure::Internal(anyhow::anyhow!("the Ctrl-C listener did not start"))),
            }
        }
    }

    impl Drop for Watch {
        fn drop(&mut self) {
            if let Some(stop) = self.stop.take() {
                let _ = stop.send(());
            }
            if let Some(thread) = self.thread.take() {
                let _ = thread.join();
            }
        }
    }

    impl std::fmt::Debug for Watch {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("interrupt::Watch")
        }
    }
}
