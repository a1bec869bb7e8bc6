//! Memory and speed of the bare fluid (no observables): resident memory per particle after the
//! build and after stepping, and particle-steps/s of `sim.step()` alone.
//!
//! `cargo run --release --example footprint -- PARTICLES STEPS [--threads N]` (Linux: reads
//! /proc/self/status; without `--threads` rayon honours `RAYON_NUM_THREADS`).

use dpd_rbc::prelude::*;
use std::time::Instant;

fn rss_kib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(f64::NAN)
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

/// Exits with a usage message for an argument that does not parse.
fn usage(what: &str, value: &str) -> ! {
    eprintln!(
        "{what}: cannot parse `{value}` (usage: footprint PARTICLES STEPS [--threads N]; \
         PARTICLES at most the default limit of 50 million)"
    );
    std::process::exit(2);
}

fn run() -> Result<()> {
    // `--threads N` anywhere; the rest positional.
    let mut raw: Vec<String> = std::env::args().skip(1).collect();
    if let Some(k) = raw.iter().position(|a| a == "--threads") {
        let v = raw.get(k + 1).cloned().unwrap_or_default();
        let n: usize = v.parse().unwrap_or_else(|_| usage("--threads", &v));
        dpd_rbc::parallel::set_thread_count(n)?;
        raw.drain(k..(k + 2).min(raw.len()));
    }
    let mut args = raw.into_iter();
    let particles: f64 = args.next().map_or(600_000.0, |a| {
        a.parse()
            .ok()
            .filter(|p: &f64| p.is_finite() && *p > 0.0)
            .unwrap_or_else(|| usage("PARTICLES", &a))
    });
    let steps: u64 = args
        .next()
        .map_or(20, |a| a.parse().unwrap_or_else(|_| usage("STEPS", &a)));
    let side = (particles / 6.0).sqrt();
    let before = rss_kib();
    let mut species = SpeciesTable::new();
    let s = species.add(Species::new("fluid"));
    let mut sim = Simulation::builder()
        .domain(Domain::periodic(side, side)?)
        .species(species)
        .interactions(InteractionMatrix::uniform(PairParams::new(25.0, 45.0)))
        .fill(s, 6.0)
        .dt(0.01)
        .seed(1)
        .build()?;
    let n = sim.particles().len() as f64;
    let built = rss_kib();
    sim.run(5)?;
    let t = Instant::now();
    sim.run(steps)?;
    let rate = n * steps as f64 / t.elapsed().as_secs_f64();
    let stepped = rss_kib();
    println!(
        "particles {n} steps {steps} particle_steps_per_second {rate:.4e} \
         bytes_per_particle_built {:.1} bytes_per_particle_stepping {:.1}",
        (built - before) * 1024.0 / n,
        (stepped - before) * 1024.0 / n
    );
    Ok(())
}
