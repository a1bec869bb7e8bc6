//! A periodic 2-D DPD fluid: temperature, pressure, g(r), momentum and throughput.
//!
//! ```text
//! cargo run --release --example fluid -- [--width W] [--height H] [--density RHO] [--a A]
//!     [--gamma G] [--kt KT] [--dt DT] [--lambda L] [--equilibrate STEPS] [--steps STEPS]
//!     [--seed S] [--threads N] [--out DIR] [--json]
//! ```
//! Writes `rdf.csv` and `rdf.svg` under DIR (default `out/fluid/`). `--help` lists the flags
//! with their units and defaults. Built with `--features mpi` and started by `mpirun -np N`,
//! the same run is decomposed over N ranks (the same numbers, bit for bit; rank 0 prints and
//! writes).

mod common;

use clap::Parser;
use common::{Common, Series, chart, fail, finite, non_negative, positive, steps, unit_interval};
use dpd_rbc::defaults;
use dpd_rbc::distributed::Processes;
use dpd_rbc::observe::{RadialDistribution, Schedule, Thermodynamics};
use dpd_rbc::prelude::*;

/// A periodic 2-D DPD fluid: temperature, pressure, g(r), momentum drift and throughput.
#[derive(Parser, Debug)]
#[command(name = "fluid")]
struct Args {
    /// Box width (r_c)
    #[arg(long, value_name = "W", default_value_t = 20.0, value_parser = positive)]
    width: f64,
    /// Box height (r_c)
    #[arg(long, value_name = "H", default_value_t = 20.0, value_parser = positive)]
    height: f64,
    /// Number density (r_c^-2)
    #[arg(long, value_name = "RHO", default_value_t = defaults::PLASMA_DENSITY, value_parser = positive)]
    density: f64,
    /// Conservative repulsion a (kT / r_c)
    #[arg(long, value_name = "A", default_value_t = defaults::REPULSION_A, value_parser = finite)]
    a: f64,
    /// Dissipation gamma (kT t_DPD / r_c^2)
    #[arg(long, value_name = "G", default_value_t = defaults::PLASMA_GAMMA, value_parser = non_negative)]
    gamma: f64,
    /// Thermostat temperature kT (the unit of energy)
    #[arg(long, value_name = "KT", default_value_t = defaults::KT, value_parser = non_negative)]
    kt: f64,
    /// Time step (t_DPD)
    #[arg(long, value_name = "DT", default_value_t = defaults::DT, value_parser = positive)]
    dt: f64,
    /// Groot-Warren predictor weight lambda, in [0, 1] (1/2: plain velocity-Verlet)
    #[arg(long, value_name = "L", default_value_t = defaults::LAMBDA, value_parser = unit_interval)]
    lambda: f64,
    /// Steps before sampling
    #[arg(long, value_name = "STEPS", default_value_t = 1000)]
    equilibrate: u64,
    /// Sampled steps, >= 1
    #[arg(long, value_name = "STEPS", default_value_t = 5000, value_parser = steps)]
    steps: u64,
    /// Random seed
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    common: Common,
}

fn main() {
    let args: Args = common::parse("out/fluid");
    let Args {
        width,
        height,
        density,
        a,
        gamma,
        kt,
        dt,
        lambda,
        equilibrate,
        steps,
        seed,
        ..
    } = args;
    let json = args.common.json;
    args.common.apply_threads();
    let out = args.common.out_dir();

    let mut species = SpeciesTable::new();
    let fluid = species.add(Species::new("fluid"));
    let domain = Domain::periodic(width, height).unwrap_or_else(|e| fail(e));
    let mut processes = Processes::from_environment().unwrap_or_else(|e| fail(e));
    let sim = Simulation::builder()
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
    let ranks = processes.count();
    let mut sim = processes.run(sim).unwrap_or_else(|e| fail(e));
    sim.run(equilibrate).unwrap_or_else(|e| fail(e));
    sim.reset_timings();

    // From the first production step: kT and the momentum drift every step, the pressure every
    // tenth (on demand, so the step sums no virial, like LAMMPS between thermo outputs), g(r)
    // every twentieth.
    let first = sim.local().step_count() + 1;
    let momentum = match sim.view().unwrap_or_else(|e| fail(e)) {
        Some(view) => view.total_momentum(),
        None => Vector::ZERO,
    };
    let every = |k: u64| {
        Schedule::every(k)
            .unwrap_or_else(|e| fail(e))
            .starting_at(first)
    };
    let mut thermo = Thermodynamics::new(every(1))
        .with_pressure(every(10))
        .with_momentum_reference(momentum)
        .unwrap_or_else(|e| fail(e));
    let r_max = 3.0f64.min(0.5 * width.min(height));
    let mut rdf = RadialDistribution::new(&domain, r_max, 120)
        .unwrap_or_else(|e| fail(e))
        .with_schedule(every(20));
    sim.run_with(steps, &mut [&mut thermo, &mut rdf])
        .unwrap_or_else(|e| fail(e));
    let (temperature, pressure) = (thermo.temperature(), thermo.pressure());
    let drift = thermo.max_momentum_drift();
    // The step's own stages (of rank 0): the observers' sampling is not part of the throughput.
    let stepping = sim.local().timings().total();
    let timings = sim.local().timings().shares();
    let Some(view) = sim.view().unwrap_or_else(|e| fail(e)) else {
        return;
    };
    let n = view.particles().len();
    let rate = (n as f64 * steps as f64) / stepping.as_secs_f64();
    let (peak_r, peak_g) = rdf.peak();
    let g = rdf.result();
    let csv = out.join("rdf.csv");
    let mut text = String::from("r,g\n");
    for (r, v) in &g {
        text += &format!("{r},{v}\n");
    }
    std::fs::write(&csv, text).unwrap_or_else(|e| fail(e));
    chart(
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
        "ranks": ranks,
        "steps": steps,
        "dt": dt,
        "lambda": lambda,
        "density": density,
        "a": a,
        "gamma": gamma,
        "kT_target": kt,
        "timings": timings.iter().map(|(s, f)| (s.name().to_string(), *f)).collect::<std::collections::BTreeMap<_, _>>(),
        "rdf_csv": csv.display().to_string(),
    });
    if json {
        println!("{summary}");
    } else {
        println!(
            "2-D DPD fluid: {n} particles in {width} x {height}, density {density}, a = {a}, gamma = {gamma}, dt = {dt}, lambda = {lambda}, {ranks} rank(s)"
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

#[cfg(test)]
mod tests {
    use super::Args;
    use crate::common::{assert_refused, test_parse};
    use clap::CommandFactory;
    use dpd_rbc::defaults;

    fn parse(argv: &[&str]) -> clap::error::Result<Args> {
        test_parse("out/fluid", argv)
    }

    #[test]
    fn flags_are_consistent() {
        Args::command().debug_assert();
    }

    #[test]
    fn defaults_are_the_librarys() {
        let a = parse(&[]).unwrap();
        assert_eq!(
            (a.density, a.a, a.gamma, a.kt, a.dt, a.lambda),
            (
                defaults::PLASMA_DENSITY,
                defaults::REPULSION_A,
                defaults::PLASMA_GAMMA,
                defaults::KT,
                defaults::DT,
                defaults::LAMBDA
            )
        );
        assert_eq!((a.equilibrate, a.steps, a.seed), (1000, 5000, 1));
        assert_eq!(a.common.out, std::path::PathBuf::from("out/fluid"));
    }

    #[test]
    fn bad_values_are_refused_naming_the_flag() {
        assert_refused(parse(&["--steps", "0"]), "--steps");
        assert_refused(parse(&["--dt", "-0.01"]), "--dt");
        assert_refused(parse(&["--dt", "inf"]), "--dt");
        assert_refused(parse(&["--density", "0"]), "--density");
        assert_refused(parse(&["--lambda", "1.5"]), "--lambda");
        assert_refused(parse(&["--gamma", "-1"]), "--gamma");
        assert_refused(parse(&["--threads", "0"]), "--threads");
        assert_refused(parse(&["--bogus"]), "--bogus");
        assert_refused(parse(&["--out"]), "--out");
    }
}
