//! Times and measures shipped pairs under `SearchOptions` knobs from the
//! environment, starting from the balanced default (LIU=L for Liu's E at a
//! fixed λ instead; LAMBDAS, SHARP, NOBAL, EXTRA, CAND, POLISH, SHORT, SPIKES,
//! MLAMBDA, WEIGHTS, ROUNDS, STEPS, STEP, SMOOTH, ON, SLIDE), e.g.
//! `cargo run --release -p dualtile-tiling --example tradeprobe -- swan lily camel dog`.
use dualtile_tiling::{SearchOptions, library, tile};
use std::time::Instant;

fn main() {
    let shapes = library::builtin();
    let fixtures = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    // A library name, or a shape drawn for the tests.
    let find = |n: &str| {
        shapes.iter().find(|s| s.name == n).cloned().unwrap_or_else(|| {
            dualtile_tiling::load_shape(&fixtures.join(format!("{n}.json")), &dualtile_tiling::ShapeOptions::default())
                .unwrap()
        })
    };
    let mut o = match std::env::var("LIU") {
        Ok(l) => SearchOptions::liu(l.parse().unwrap()),
        Err(_) => SearchOptions::default(),
    };
    let env = |k: &str| std::env::var(k).ok();
    if let Some(v) = env("ROUNDS") {
        o.flow.rounds = v.parse().unwrap();
    }
    if let Some(v) = env("STEPS") {
        o.flow.steps = v.parse().unwrap();
    }
    if let Some(v) = env("STEP") {
        o.flow.step = v.parse().unwrap();
    }
    if let Some(v) = env("SMOOTH") {
        o.flow.smoothing = v.parse().unwrap();
    }
    if let Some(v) = env("ON") {
        o.flow.on_boundary = v.parse().unwrap();
    }
    if let Some(v) = env("SLIDE") {
        o.flow.slide = v.parse().unwrap();
    }
    if let Some(v) = env("LAMBDAS") {
        o.auto_lambdas = v.split(',').filter(|x| !x.is_empty()).map(|x| x.parse().unwrap()).collect();
    }
    if let Some(v) = env("EXTRA") {
        o.extra_candidates = v.split(',').filter(|x| !x.is_empty()).map(|x| x.parse().unwrap()).collect();
    }
    if let Some(v) = env("CAND") {
        o.candidates = v.parse().unwrap();
    }
    if let Some(v) = env("POLISH") {
        o.polish = v.parse().unwrap();
    }
    if let Some(v) = env("MLAMBDA") {
        o.morph.lambda = v.parse().unwrap();
    }
    if let Some(v) = env("WEIGHTS") {
        o.morph.weights = v.split(',').map(|x| x.parse().unwrap()).collect();
    }
    if let Some(v) = env("SPIKES") {
        o.spikes = v.split(',').map(|x| x.parse().unwrap()).collect();
    }
    if env("NOBAL").is_some() {
        o.flow.balance = None;
    }
    if let Some(v) = env("SHARP") {
        o.auto_sharpness = v.parse().unwrap();
    }
    if let Some(v) = env("SHORT") {
        o.shortlist_per_rule = v.parse().unwrap();
    }
    let pairs: Vec<(String, String)> =
        std::env::args().skip(1).collect::<Vec<_>>().chunks(2).map(|c| (c[0].clone(), c[1].clone())).collect();
    for (a, b) in pairs {
        let t = Instant::now();
        let r = tile(&find(&a), &find(&b), 1, &o).unwrap();
        let c = &r[0].coupled;
        println!(
            "{a}/{b}: {:.3} s {} lambda {} phi {:.3}/{:.3} E {:.4}",
            t.elapsed().as_secs_f64(),
            r[0].scheme.rule.name(),
            c.lambda,
            c.solid.phi,
            c.hollow.phi,
            c.energy
        );
    }
}
