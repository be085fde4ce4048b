//! `dualtile run JOB`: a job end to end on this machine, without a daemon.
//! A print job streams its G-code to the built-in simulated printer; a
//! design job runs the pipeline stages this build has, and says plainly
//! which are missing.
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use dualtile_api::MissingStages;
use dualtile_api::pipeline::{Pipeline as _, RunContext};
use dualtile_api::printer::{self, Command, Outcome, PrinterSetup, Report};
use dualtile_api::sim::SimLink;
use dualtile_queue::JobSpec;

use crate::daemon_cli::RunArgs;
use crate::failure::Failure;

pub fn run(args: RunArgs) -> Result<(), Failure> {
    let name = args.job.file_name().and_then(|n| n.to_str()).unwrap_or("").to_owned();
    if dualtile_queue::spec::has_gcode_extension(&name) {
        return print_locally(args.job, "prusa-mk3s");
    }
    let text = std::fs::read_to_string(&args.job).map_err(|e| Failure::user(format!("{}: {e}", args.job.display())))?;
    let spec = JobSpec::parse(&text).map_err(|e| Failure::user(format!("{}: {e}", args.job.display())))?;
    let folder = args.job.parent().map_or_else(|| PathBuf::from("."), PathBuf::from);
    match spec {
        JobSpec::Print(p) => print_locally(folder.join(&p.gcode), "prusa-mk3s"),
        JobSpec::Design(d) => {
            let out = args.out.unwrap_or_else(|| PathBuf::from(format!("{}-out", slug(&d.name))));
            let cancelled = AtomicBool::new(false);
            let progress = |p: f64| eprintln!("  {:>3.0}%", p * 100.0);
            let ctx = RunContext { job_dir: &folder, cancelled: &cancelled, progress: &progress };
            let output = MissingStages.run(&d, &ctx).map_err(Failure::user)?;
            std::fs::create_dir_all(&out).with_context(|| out.display().to_string())?;
            for (name, bytes) in &output.artifacts {
                std::fs::write(out.join(name), bytes).with_context(|| name.clone())?;
            }
            println!("{}", output.summary);
            Ok(())
        }
    }
}

fn slug(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' }).collect()
}

/// Stream a G-code file to an in-process simulated printer of `profile`.
fn print_locally(gcode: PathBuf, profile: &str) -> Result<(), Failure> {
    if !gcode.is_file() {
        return Err(Failure::user(format!("{}: no such G-code file", gcode.display())));
    }
    let profiles = dualtile_profiles::ProfileSet::builtin().map_err(Failure::user)?;
    let fdm = profiles.fdm_printer(profile).map_err(Failure::user)?;
    let setup = PrinterSetup {
        name: "sim".into(),
        profile: profile.into(),
        port: "sim".into(),
        cancel_gcode: fdm.cancel_gcode().to_owned(),
        auto_clear: true,
    };
    let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().context("runtime")?;
    runtime.block_on(async move {
        let (reports_tx, mut reports) = tokio::sync::mpsc::channel(64);
        let link = SimLink::new(Duration::ZERO);
        let log = link.log();
        let handle = printer::spawn(setup, link, reports_tx);
        let started = Instant::now();
        handle.send(Command::Start { job: 0, gcode: gcode.clone() }).await;
        let mut shown = -1;
        while let Some(report) = reports.recv().await {
            match report {
                Report::Progress { progress, .. } => {
                    let tenth = (progress * 10.0) as i32;
                    if tenth > shown {
                        shown = tenth;
                        eprintln!("printing on the simulated {profile}: {:>3}%", tenth * 10);
                    }
                }
                Report::Finished { outcome, .. } => {
                    return match outcome {
                        Outcome::Done => {
                            println!(
                                "printed {} on the simulated {profile}: {} commands in {:.1} s",
                                gcode.display(),
                                log.lines().len(),
                                started.elapsed().as_secs_f64()
                            );
                            Ok(())
                        }
                        Outcome::Cancelled => Err(Failure::user("the print was cancelled")),
                        Outcome::Failed(m) => Err(Failure::user(m)),
                    };
                }
            }
        }
        Err(Failure::Internal(anyhow::anyhow!("the simulated printer stopped without a report")))
    })
}
