//! A periodic 2-D DPD fluid: temperature, pressure, g(r), momentum and throughput.
//!
//! ```text
//! cargo run --release --example fluid -- [--width W] [--height H] [--density RHO] [--a A]
//!     [--gamma G] [--kt KT] [--dt DT] [--lambda L] [--equilibrate STEPS] [--steps STEPS]
//!     [--seed S] [--threads N] [--out DIR] [--json]
//! ```
//! Writes `rdf.csv` and `rdf.svg` under DIR (default `out/fluid/`).

mod common;

use common::legacy::{Args, Series, fail, svg_plot};
use dpd_rbc::observe::{RadialDistribution, Schedule, Thermodynamics};
use dpd_rbc::prelude::*;

fn main() {
    let args = Args::parse(&["json"]);
    let width: f64 = args.get("width", 20.0);
    let height: f64 = args.get("height", 20.0);
    let density: f64 = args.get("density", 6.0);
    let a: f64 = args.get("a", 25.0);
    let gamma: f64 = args.get("gamma", 45.0);
    let kt: f64 = args.get("kt", 1.0);
    let dt: f64 = args.get("dt", 0.01);
    let lambda: f64 = args.get("lambda", 0.5);
    let equilibrate: u64 = args.get("equilibrate", 1000);
    let steps: u64 = args.get("steps", 5000);
    let seed: u64 = args.get("seed", 1);
    let json = args.flag("json");
    args.apply_threads();
    let out = args.out_dir("fluid");
    args.reject_unknown();

    let mut species = SpeciesTable::new();
    let fluid = species.add(Species::new("fluid"));
    let domain = Domain::periodic(width, height).unwrap_or_else(|e| fail(e));
    let mut sim = Simulation::builder()
        .domain(domain)
        .species(species)
        .interactions(InteractionMatrix::uniform(PairParams::new(a, gamma)))
        .kt(kt)
        .dt(dt)
        .lambda(lambda)
        .seed(seed)
        .fill(fluid, density)
        .build()
        .unwrap_or_else(|e| fail(e));
    sim.run(equilibrate).unwrap_or_else(|e| fail(e));
    sim.reset_timings();

    // From the first production step: kT and the momentum drift every step, the pressure every
    // tenth (on demand, so the step sums no virial, like LAMMPS between thermo outputs), g(r)
    // every twentieth.
    let first = sim.step_count() + 1;
    let every = |k: u64| {
        Schedule::every(k)
            .unwrap_or_else(|e| fail(e))
            .starting_at(first)
    };
    let mut thermo = Thermodynamics::new(every(1))
        .with_pressure(every(10))
        .with_momentum_reference(sim.total_momentum())
        .unwrap_or_else(|e| fail(e));
    let r_max = 3.0f64.min(0.5 * width.min(height));
    let mut rdf = RadialDistribution::new(&domain, r_max, 120)
        .unwrap_or_else(|e| fail(e))
        .with_schedule(every(20));
    sim.run_with(steps, &mut [&mut thermo, &mut rdf])
        .unwrap_or_else(|e| fail(e));
    let (temperature, pressure) = (thermo.temperature(), thermo.pressure());
    let drift = thermo.max_momentum_drift();
    // The step's own stages: the observers' sampling is not part of the throughput.
    let stepping = sim.timings().total();
    let n = sim.particles().len();
    let rate = (n as f64 * steps as f64) / stepping.as_secs_f64();
    let (peak_r, peak_g) = rdf.peak();
    let g = rdf.result();
    let csv = out.join("rdf.csv");
    let mut text = String::from("r,g\n");
    for (r, v) in &g {
        text += &format!("{r},{v}\n");
    }
    std::fs::write(&csv, text).unwrap_or_else(|e| fail(e));
    svg_plot(
        &out.join("rdf.svg"),
        &format!("g(r), 2-D DPD fluid, density {density}, a = {a}, gamma = {gamma}"),
        "r / r_c",
        "g(r)",
        &[Series {
            name: "g(r)",
            points: &g,
            line: true,
        }],
    );
    let summary = serde_json::json!({
        "particles": n,
        "kT": temperature.mean(),
        "kT_stderr": temperature.standard_error(20),
        "pressure": pressure.mean(),
        "pressure_stderr": pressure.standard_error(10),
        "rdf_peak_r": peak_r,
        "rdf_peak_g": peak_g,
        "momentum_drift": drift,
        "particle_steps_per_second": rate,
        "threads": dpd_rbc::parallel::thread_count(),
        "steps": steps,
        "dt": dt,
        "lambda": lambda,
        "density": density,
        "a": a,
        "gamma": gamma,
        "kT_target": kt,
        "timings": sim.timings().shares().iter().map(|(s, f)| (s.name().to_string(), *f)).collect::<std::collections::BTreeMap<_, _>>(),
        "rdf_csv": csv.display().to_string(),
    });
    if json {
        println!("{summary}");
    } else {
        println!(
            "2-D DPD fluid: {n} particles in {width} x {height}, density {density}, a = {a}, gamma = {gamma}, dt = {dt}, lambda = {lambda}"
        );
        println!(
            "  kT       = {:.5} ± {:.5} (target {kt})",
            temperature.mean(),
            temperature.standard_error(20)
        );
        println!(
            "  pressure = {:.4} ± {:.4}",
            pressure.mean(),
            pressure.standard_error(10)
        );
        println!("  g(r) peak {peak_g:.3} at r = {peak_r:.3}; momentum drift {drift:.2e}");
        println!(
            "  {:.3e} particle-steps/s; results in {}",
            rate,
            out.display()
        );
    }
}
