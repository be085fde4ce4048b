//! Fidelity and time of the default (balanced) search on a fixed set of
//! pairs: library pairs and pairs with the shapes drawn for the tests
//! (`tests/fixtures/`), which the search was not tuned on.
//!
//! `cargo bench -p dualtile-tiling --bench fidelity` prints one row per pair
//! (rule, λ, φ solid, φ hollow, seconds), then the mean and median and
//! whether the goals hold (every pair φ solid ≤ 0.15 and φ hollow ≤ 0.30;
//! mean ≤ 0.10 / 0.22; median time ≤ 1 s). `-- --lambda L` measures Liu's E
//! at a fixed λ instead; `-- camel dog swan lily` only the pairs given.
use std::path::Path;
use std::time::Instant;

use dualtile_tiling::{Lambda, SearchOptions, Shape, ShapeOptions, library, load_shape, tile};

/// The measured pairs (solid, hollow). A name is a library shape or a file
/// in `tests/fixtures/`.
const PAIRS: [(&str, &str); 16] = [
    ("camel", "dog"),
    ("swan", "lily"),
    ("bird", "fish"),
    ("camel", "cat"),
    ("swan", "bell"),
    ("horse", "dog"),
    ("dove", "bird"),
    ("turtle", "frog"),
    ("rabbit", "cat"),
    ("cat", "mouse"),
    ("fox", "rabbit"),
    ("elephant", "bear"),
    ("shark", "dolphin"),
    ("pawn", "fish"),
    ("hammer", "bird"),
    ("dog", "tulip"),
];

fn shape(name: &str) -> Shape {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(format!("{name}.json"));
    if fixture.is_file() {
        return load_shape(&fixture, &ShapeOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    library::resolve(name, &ShapeOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// CPU seconds this process has used (all threads, user + system), from
/// /proc/self/stat in USER_HZ = 100 ticks; `None` off Linux. On a shared
/// machine the wall time depends on the load, this does not.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are the 14th and 15th.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 { s[n / 2] } else { 0.5 * (s[n / 2 - 1] + s[n / 2]) }
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).filter(|a| a != "--bench").collect();
    let mut lambda = Lambda::Auto;
    if let Some(i) = args.iter().position(|a| a == "--lambda") {
        lambda = args.get(i + 1).expect("--lambda L").parse().expect("--lambda");
        args.drain(i..=i + 1);
    }
    let given: Vec<(String, String)> = args.chunks(2).map(|c| (c[0].clone(), c[1].clone())).collect();
    let pairs: Vec<(String, String)> =
        if given.is_empty() { PAIRS.iter().map(|(a, b)| ((*a).to_owned(), (*b).to_owned())).collect() } else { given };
    let options = SearchOptions::for_lambda(lambda);
    println!("search: lambda {lambda}, {} rayon threads", rayon::current_num_threads());
    println!(
        "{:<16} {:<12} {:>6} {:>9} {:>10} {:>8} {:>8}",
        "pair", "rule", "lambda", "phi solid", "phi hollow", "seconds", "cpu s"
    );
    let (mut solid, mut hollow, mut secs, mut cpus, mut misses) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (a, b) in &pairs {
        let (s1, s2) = (shape(a), shape(b));
        let (t, cpu) = (Instant::now(), cpu_seconds());
        let found = tile(&s1, &s2, 1, &options).unwrap_or_else(|e| panic!("{a}/{b}: {e}"));
        let dt = t.elapsed().as_secs_f64();
        let cpu = cpu.zip(cpu_seconds()).map_or(f64::NAN, |(a, b)| b - a);
        let c = &found[0].coupled;
        let miss = c.solid.phi > 0.15 || c.hollow.phi > 0.30;
        println!(
            "{:<16} {:<12} {:>6.2} {:>9.3} {:>10.3} {:>8.3} {:>8.2}{}",
            format!("{a}/{b}"),
            found[0].scheme.rule.name(),
            c.lambda,
            c.solid.phi,
            c.hollow.phi,
            dt,
            cpu,
            if miss { "  misses 0.15/0.30" } else { "" }
        );
        if miss {
            misses.push(format!("{a}/{b}"));
        }
        solid.push(c.solid.phi);
        hollow.push(c.hollow.phi);
        secs.push(dt);
        cpus.push(cpu);
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    println!(
        "{:<16} {:<12} {:>6} {:>9.3} {:>10.3} {:>8.3} {:>8.2}",
        format!("mean of {}", pairs.len()),
        "",
        "",
        mean(&solid),
        mean(&hollow),
        mean(&secs),
        mean(&cpus)
    );
    println!(
        "{:<16} {:<12} {:>6} {:>9.3} {:>10.3} {:>8.3} {:>8.2}",
        "median",
        "",
        "",
        median(&solid),
        median(&hollow),
        median(&secs),
        median(&cpus)
    );
    println!(
        "goals: every pair <= 0.15/0.30: {} ({} miss{}); mean <= 0.10/0.22: {}; median time <= 1 s: {} (wall \
         time on this machine at its present load; cpu s / 2 bounds it from below on an idle 2-core machine)",
        if misses.is_empty() { "met" } else { "not met" },
        misses.len(),
        if misses.is_empty() { String::new() } else { format!(": {}", misses.join(", ")) },
        if mean(&solid) <= 0.10 && mean(&hollow) <= 0.22 { "met" } else { "not met" },
        if median(&secs) <= 1.0 { "met" } else { "not met" },
    );
}
