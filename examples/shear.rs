//! A red blood cell in shear flow between moving walls, or without walls between sliding
//! (Lees–Edwards) images (`--boundary lees-edwards`): tank-treading or tumbling.
//!
//! ```text
//! cargo run --release --example shear -- [--shear-rate G] [--viscosity-ratio R]
//!     [--reduced-area NU] [--strains S] [--orientation DEG] [--height H] [--length L]
//!     [--dt DT] [--gamma G] [--membrane-fluid-gamma G] [--membrane-cytosol-gamma G]
//!     [--spring-stiffness KS] [--area-modulus KA] [--membrane-viscosity G]
//!     [--membrane-viscosity-t G] [--seed S] [--boundary walls|lees-edwards]
//!     [--sweep [--rates G1,G2,..] [--ratios R1,R2,..]] [--threads N] [--out DIR] [--json] [--quiet]
//! ```
//!
//! Units: r_c = 1 um, t_DPD = 1 ms (a shear rate of 0.1 is 100 / s). A single run prints the
//! regime, the mean inclination of the long axis, the tank-treading and tumbling frequencies, the
//! deformation index, the ring's reduced area `4 pi A / L^2`, its perimeter relative to the first
//! sample and how often it has a concave region, all over the second half of the run, with the
//! 2-D Keller–Skalak reference for the measured deformation
//! (`cells::rotation::KellerSkalak2d`), and writes membrane snapshots (`membrane_strain_XX.csv`),
//! the time series (`series.csv`) and a strip of shapes (`shapes.svg`) under DIR (default
//! `out/shear/`). `--sweep` runs shear rates 0.05–0.4 and viscosity ratios 1–10 and writes
//! `sweep.csv` and a phase diagram `phase_diagram.svg`.
//!
//! `--spring-stiffness KS` sets the bond modulus `k_s` of eq. 2 (in kT; default the paper's 1000;
//! must be finite and > 0): a stiffer ring holds its reduced area better at high shear
//! (docs/validation.md, "Stiffer ring"). The membrane sub-steps adapt to the stiffer springs.
//! `--membrane-viscosity G` adds the central bond dissipation `gamma_C = G` with its random
//! force, `--membrane-viscosity-t G` the full-vector one `gamma_T` (`forces::MembraneViscosity`;
//! default 0, off); every run reports the beads' temperature
//! over the second half (`bead_temperature`, `forces::ring_temperature`).
//! `--help` lists the flags with their units and defaults; a run too short for two samples of
//! the cell (20 steps apart) is refused.

mod common;

use std::io::Write;
use std::path::Path;

use clap::Parser;
use common::{Bar, COLORS, Common, fail, finite, non_negative, positive, text_style};
use dpd_rbc::cells::rotation::{KellerSkalak2d, RotationSummary, RotationTracker};
use dpd_rbc::distributed::Processes;
use dpd_rbc::observe::{CellRotation, ChannelProfile, RingShape, Schedule};
use dpd_rbc::presets::{ShearBoundary, ShearCell};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

/// A red cell in shear flow between moving walls: tank-treading or tumbling, against the 2-D
/// Keller-Skalak reference. Units: r_c = 1 um, t_DPD = 1 ms (a shear rate of 0.1 is 100 / s).
#[derive(Parser, Debug)]
#[command(name = "shear")]
struct Args {
    /// Nominal shear rate 2 U / H, > 0 (1 / t_DPD)
    #[arg(long, value_name = "G", default_value_t = ShearCell::default().shear_rate, value_parser = positive)]
    shear_rate: f64,
    /// Viscosity ratio cytosol / plasma
    #[arg(long, value_name = "R", default_value_t = ShearCell::default().viscosity_ratio, value_parser = positive)]
    viscosity_ratio: f64,
    /// Reduced area of the cell, in (0.3, 1]
    #[arg(long, value_name = "NU", default_value_t = ShearCell::default().reduced_area, value_parser = reduced_area)]
    reduced_area: f64,
    /// Length of the run in strains (shear rate x time)
    #[arg(long, value_name = "S", default_value_t = 20.0, value_parser = positive)]
    strains: f64,
    /// Initial angle of the cell's long axis to the flow (degrees)
    #[arg(long, value_name = "DEG", default_value_t = ShearCell::default().orientation_rad.to_degrees(), value_parser = finite)]
    orientation: f64,
    /// Fluid height H between the walls (r_c)
    #[arg(long, value_name = "H", default_value_t = ShearCell::default().height, value_parser = positive)]
    height: f64,
    /// Channel length L, periodic (r_c)
    #[arg(long, value_name = "L", default_value_t = ShearCell::default().length, value_parser = positive)]
    length: f64,
    /// Time step (t_DPD)
    #[arg(long, value_name = "DT", default_value_t = ShearCell::default().dt, value_parser = positive)]
    dt: f64,
    /// Plasma dissipation gamma (kT t_DPD / r_c^2)
    #[arg(long, value_name = "G", default_value_t = ShearCell::default().gamma, value_parser = non_negative)]
    gamma: f64,
    /// Dissipation between membrane beads and both fluids, > 0 (kT t_DPD / r_c^2)
    #[arg(long, value_name = "G", default_value_t = ShearCell::default().membrane_fluid_gamma, value_parser = positive)]
    membrane_fluid_gamma: f64,
    /// Dissipation between membrane beads and the cytosol alone, > 0 (kT t_DPD / r_c^2)
    /// [default: --membrane-fluid-gamma]
    #[arg(long, value_name = "G", value_parser = positive)]
    membrane_cytosol_gamma: Option<f64>,
    /// Bond modulus k_s of eq. 2, > 0 (kT)
    #[arg(long, value_name = "KS", default_value_t = ShearCell::default().membrane.k_spring, value_parser = positive)]
    spring_stiffness: f64,
    /// Area modulus k_a of eq. 3, > 0 (kT): resists the loss of enclosed area that lowers a
    /// sheared ring's reduced area at fixed perimeter
    #[arg(long, value_name = "KA", default_value_t = ShearCell::default().membrane.k_area, value_parser = positive)]
    area_modulus: f64,
    /// Membrane viscosity: central bond dissipation gamma_C with its random force, >= 0
    /// (kT t_DPD / r_c^2; 0: off)
    #[arg(long, value_name = "G", default_value_t = 0.0, value_parser = non_negative)]
    membrane_viscosity: f64,
    /// Membrane viscosity, full-vector bond dissipation gamma_T with its random force, >= 0
    /// (kT t_DPD / r_c^2; 0: off)
    #[arg(long, value_name = "G", default_value_t = 0.0, value_parser = non_negative)]
    membrane_viscosity_t: f64,
    /// Random seed
    #[arg(long, value_name = "S", default_value_t = ShearCell::default().seed)]
    seed: u64,
    /// What bounds the flow across y: moving walls, or sliding Lees-Edwards images (a box H
    /// high, unbounded shear)
    #[arg(long, value_enum, default_value_t = Boundary::Walls)]
    boundary: Boundary,
    /// Run every shear rate of --rates with every viscosity ratio of --ratios; writes sweep.csv
    /// and phase_diagram.svg
    #[arg(long)]
    sweep: bool,
    /// Shear rates of the sweep, comma-separated, each > 0 (1 / t_DPD)
    #[arg(long, value_name = "G1,G2,..", requires = "sweep", value_delimiter = ',',
          default_value = "0.05,0.1,0.2,0.4", value_parser = positive)]
    rates: Vec<f64>,
    /// Viscosity ratios of the sweep, comma-separated, each > 0
    #[arg(long, value_name = "R1,R2,..", requires = "sweep", value_delimiter = ',',
          default_value = "1,3,5,10", value_parser = positive)]
    ratios: Vec<f64>,
    /// No progress display or snapshot lines
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    common: Common,
}

/// `--boundary`: what bounds the flow across y.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum Boundary {
    /// Walls moving at -U and +U, 2 U / H the shear rate
    Walls,
    /// Lees-Edwards boundaries: images sliding at +-shear H
    LeesEdwards,
}

impl Boundary {
    fn preset(self) -> ShearBoundary {
        match self {
            Boundary::Walls => ShearBoundary::Walls,
            Boundary::LeesEdwards => ShearBoundary::LeesEdwards,
        }
    }
}

/// The scene's rule for the reduced area: in (0.3, 1].
fn reduced_area(s: &str) -> Result<f64, String> {
    let nu = finite(s)?;
    if nu > 0.3 && nu <= 1.0 {
        Ok(nu)
    } else {
        Err("must lie in (0.3, 1]".into())
    }
}

/// Steps between samples of the cell.
const EVERY: u64 = 20;

/// Steps of a run of `strains` strains.
fn run_steps(scene: &ShearCell, strains: f64) -> u64 {
    steps_for(strains, scene.shear_rate, scene.dt)
}

/// Steps of a run of `strains` strains at `shear_rate` with time step `dt`.
fn steps_for(strains: f64, shear_rate: f64, dt: f64) -> u64 {
    let total_time = strains / shear_rate;
    (total_time / dt).round() as u64
}

/// Refuses a run too short for two samples of the cell (the shortest run of a sweep is the
/// one at its highest shear rate).
fn check(args: &Args) -> Result<(), clap::Error> {
    let fastest = if args.sweep {
        args.rates.iter().copied().fold(f64::MIN, f64::max)
    } else {
        args.shear_rate
    };
    let steps = steps_for(args.strains, fastest, args.dt);
    if steps < 2 * EVERY {
        return Err(common::conflict::<Args>(format!(
            "--strains {} at shear rate {fastest} and --dt {} is {steps} steps; a run needs at \
             least {} (two samples of the cell)",
            args.strains,
            args.dt,
            2 * EVERY
        )));
    }
    Ok(())
}

struct RunResult {
    summary: RotationSummary,
    shape: RingShape,
    measured_shear_rate: f64,
    snapshots: Vec<(f64, Vec<dpd_rbc::math::Vector>)>,
    tracker: RotationTracker,
    leaks: u64,
    bead_temperature: f64,
    seconds: f64,
}

/// One run of `scene`; `None` on the ranks other than rank 0 of a decomposed run (they take
/// part, rank 0 measures).
fn run(
    processes: &mut Processes,
    scene: &ShearCell,
    strains: f64,
    quiet: bool,
) -> Option<RunResult> {
    let clock = std::time::Instant::now();
    let quiet = quiet || !processes.is_root();
    let (sim, species) = scene.build().unwrap_or_else(|e| fail(e));
    let bead_mass = sim
        .species()
        .get(species.membrane)
        .map(|s| s.mass)
        .unwrap_or_else(|e| fail(e));
    let mut sim = processes.run(sim).unwrap_or_else(|e| fail(e));
    let (y0, y1) = scene.fluid_range();
    let steps = run_steps(scene, strains);
    let every = EVERY;
    // The cell every `every` steps; its ring's shape and the plasma profile over the second
    // half of the run (the steps after `steps / 2`), the window of the rotation summary.
    let window = steps / 2 + 1;
    let mut rotation = CellRotation::new(0, Schedule::every(every).unwrap_or_else(|e| fail(e)))
        .with_window_from(window);
    let mut profile = ChannelProfile::new(species.plasma, y0, y1, scene.length, 1.0)
        .unwrap_or_else(|e| fail(e))
        .with_schedule(
            Schedule::every(every)
                .unwrap_or_else(|e| fail(e))
                .starting_at(window.div_ceil(every) * every),
        );
    let mut snapshots = Vec::new();
    let mut next_snapshot = 0.0;
    let mut k = 0u64;
    let progress = Bar::new("strain", strains, !quiet);
    let mut bead_temperature = dpd_rbc::observe::BlockAverage::new();
    while k < steps {
        sim.run_with(every, &mut [&mut rotation, &mut profile])
            .unwrap_or_else(|e| fail(e));
        k += every;
        // The whole run, on rank 0 (the others go on to the next steps).
        let Some(view) = sim.view().unwrap_or_else(|e| fail(e)) else {
            continue;
        };
        if k >= window {
            let v = view.cell_bead_velocities(0).unwrap_or_default();
            bead_temperature.push(dpd_rbc::forces::ring_temperature(&v, bead_mass));
        }
        let strain = view.time() * scene.shear_rate;
        progress.set(strain);
        if strain >= next_snapshot {
            snapshots.push((strain, view.cell_beads(0).unwrap()));
            next_snapshot += (strains / 8.0).max(0.5);
            if !quiet {
                let tracker = rotation.tracker();
                let s = tracker.summary(0.0);
                progress.println(format!(
                    "strain {strain:5.1}: inclination {:6.1} deg, membrane turns {:.2}",
                    tracker.inclination_rad.last().unwrap().to_degrees(),
                    s.membrane_revolutions
                ));
            }
        }
    }
    progress.finish();
    let sim = sim.view().unwrap_or_else(|e| fail(e))?;
    let fit = profile
        .fit_line(y0 + 1.0, y1 - 1.0)
        .unwrap_or_else(|e| fail(e));
    Some(RunResult {
        summary: rotation.summary(0.5),
        shape: rotation.ring_shape(),
        measured_shear_rate: fit.slope,
        snapshots,
        tracker: rotation.tracker().clone(),
        leaks: sim.barrier_stats().leaks,
        bead_temperature: bead_temperature.mean(),
        seconds: clock.elapsed().as_secs_f64(),
    })
}

fn main() {
    let args: Args = common::parse("out/shear");
    check(&args).unwrap_or_else(|e| e.exit());
    args.common.apply_threads();
    let d = ShearCell::default();
    let scene = ShearCell {
        shear_rate: args.shear_rate,
        viscosity_ratio: args.viscosity_ratio,
        reduced_area: args.reduced_area,
        orientation_rad: args.orientation.to_radians(),
        height: args.height,
        length: args.length,
        dt: args.dt,
        gamma: args.gamma,
        membrane_fluid_gamma: args.membrane_fluid_gamma,
        membrane_cytosol_gamma: args.membrane_cytosol_gamma,
        seed: args.seed,
        boundary: args.boundary.preset(),
        membrane_viscosity: (args.membrane_viscosity > 0.0 || args.membrane_viscosity_t > 0.0)
            .then(|| {
                dpd_rbc::forces::MembraneViscosity::new(
                    args.membrane_viscosity,
                    args.membrane_viscosity_t,
                )
                .unwrap_or_else(|e| fail(e))
            }),
        membrane: dpd_rbc::cells::MembraneParams {
            k_spring: args.spring_stiffness,
            k_area: args.area_modulus,
            ..d.membrane
        },
        ..d
    };
    let strains = args.strains;
    let sweep = args.sweep;
    let (rates, ratios) = (args.rates.clone(), args.ratios.clone());
    let json = args.common.json;
    let quiet = args.quiet || json || sweep;
    let out = args.common.out_dir();
    // Under `mpirun` (with the `mpi` feature) every run is decomposed; rank 0 reports.
    let mut processes = Processes::from_environment().unwrap_or_else(|e| fail(e));

    if sweep {
        run_sweep(&mut processes, &scene, strains, &rates, &ratios, &out, json);
        return;
    }
    let Some(r) = run(&mut processes, &scene, strains, quiet) else {
        return;
    };
    let s = r.summary;
    let mut paths = Vec::new();
    for (strain, beads) in &r.snapshots {
        let p = out.join(format!("membrane_strain_{strain:05.2}.csv"));
        let mut text = String::from("x,y\n");
        for b in beads {
            text += &format!("{},{}\n", b.x, b.y);
        }
        std::fs::write(&p, text).unwrap_or_else(|e| fail(e));
        paths.push(p.display().to_string());
    }
    write_series(&out.join("series.csv"), &r.tracker);
    write_strip(&out.join("shapes.svg"), &r.snapshots, &scene);
    let summary = serde_json::json!({
        "regime": s.regime.name(),
        "inclination_deg": s.inclination_deg,
        "inclination_swing_deg": s.inclination_swing_deg,
        "tank_treading_frequency": s.tank_treading_frequency,
        "tumbling_frequency": s.tumbling_frequency,
        "deformation_index": s.deformation_index,
        "membrane_revolutions": s.membrane_revolutions,
        "measured_reduced_area": r.shape.reduced_area,
        "perimeter_over_initial": r.shape.perimeter_ratio,
        "concave_fraction": r.shape.concave_fraction,
        "shear_rate": scene.shear_rate,
        "measured_shear_rate": r.measured_shear_rate,
        "tank_treading_over_shear": s.tank_treading_frequency / scene.shear_rate,
        "tank_treading_over_measured_shear": s.tank_treading_frequency / r.measured_shear_rate,
        "tumbling_over_shear": s.tumbling_frequency / scene.shear_rate,
        "axis_turn_rad": s.axis_turn_rad,
        "keller_skalak_2d": keller_skalak(&s, scene.viscosity_ratio),
        "viscosity_ratio": scene.viscosity_ratio,
        "membrane_fluid_gamma": scene.membrane_fluid_gamma,
        "membrane_cytosol_gamma": scene.membrane_cytosol_gamma,
        "spring_stiffness": scene.membrane.k_spring,
        "area_modulus": scene.membrane.k_area,
        "membrane_viscosity": scene.membrane_viscosity.map_or(0.0, |v| v.gamma_c),
        "membrane_viscosity_t": scene.membrane_viscosity.map_or(0.0, |v| v.gamma_t),
        "bead_temperature": r.bead_temperature,
        "seed": scene.seed,
        "boundary": format!("{:?}", scene.boundary),
        "reynolds_number": reynolds(&scene),
        "capillary_number": capillary(&scene),
        "reduced_area": scene.reduced_area,
        "strains": strains,
        "barrier_leaks": r.leaks,
        "wall_seconds": r.seconds,
        "snapshots": paths,
        "figure": out.join("shapes.svg").display().to_string(),
    });
    if json {
        println!("{summary}");
    } else {
        println!(
            "RBC (reduced area {}) in shear {} / t_DPD (measured {:.4}), viscosity ratio {}, {strains} strains:",
            scene.reduced_area, scene.shear_rate, r.measured_shear_rate, scene.viscosity_ratio
        );
        println!(
            "  regime {}: inclination {:.1} deg (swing {:.1}), tank-treading {:.4} / t_DPD ({:.3} x shear), tumbling {:.4} / t_DPD",
            s.regime.name(),
            s.inclination_deg,
            s.inclination_swing_deg,
            s.tank_treading_frequency,
            s.tank_treading_frequency / scene.shear_rate,
            s.tumbling_frequency
        );
        if let Ok(k) = KellerSkalak2d::new(s.deformation_index, scene.viscosity_ratio) {
            println!(
                "  2-D Keller-Skalak for D {:.3}: lambda_c {:.2}, {}",
                k.deformation_index,
                k.critical_viscosity_ratio,
                match k.inclination_deg {
                    Some(th) => format!(
                        "tank-treading at {th:.1} deg, {:.4} x shear",
                        k.tank_treading_over_shear
                    ),
                    None => format!("tumbling at {:.4} x shear", k.tumbling_over_shear),
                }
            );
        }
        println!(
            "  deformation index {:.3}, reduced area {:.3}, perimeter {:.4} x initial, concave {:.0} % of the time; {:.1} s wall; results in {}",
            s.deformation_index,
            r.shape.reduced_area,
            r.shape.perimeter_ratio,
            100.0 * r.shape.concave_fraction,
            r.seconds,
            out.display()
        );
        println!(
            "  bead temperature {:.3} kT (membrane viscosity gamma_C {})",
            r.bead_temperature,
            scene.membrane_viscosity.map_or(0.0, |v| v.gamma_c)
        );
    }
}

fn run_sweep(
    processes: &mut Processes,
    base: &ShearCell,
    strains: f64,
    rates: &[f64],
    ratios: &[f64],
    out: &Path,
    json: bool,
) {
    let (rates, ratios) = (rates.to_vec(), ratios.to_vec());
    let mut rows = Vec::new();
    let mut csv = String::from(
        "shear_rate,viscosity_ratio,measured_shear_rate,regime,inclination_deg,inclination_swing_deg,tank_treading_frequency,tumbling_frequency,deformation_index,membrane_revolutions,axis_turn_rad\n",
    );
    for &g in &rates {
        for &r in &ratios {
            let scene = ShearCell {
                shear_rate: g,
                viscosity_ratio: r,
                ..base.clone()
            };
            let Some(res) = run(processes, &scene, strains, true) else {
                continue;
            };
            let s = res.summary;
            csv += &format!(
                "{g},{r},{},{},{},{},{},{},{},{},{}\n",
                res.measured_shear_rate,
                s.regime.name(),
                s.inclination_deg,
                s.inclination_swing_deg,
                s.tank_treading_frequency,
                s.tumbling_frequency,
                s.deformation_index,
                s.membrane_revolutions,
                s.axis_turn_rad
            );
            if !json {
                eprintln!(
                    "shear {g:5.2}, ratio {r:4.1}: {:13} inclination {:6.1} deg, f_tt {:.4}, f_tumble {:.4}",
                    s.regime.name(),
                    s.inclination_deg,
                    s.tank_treading_frequency,
                    s.tumbling_frequency
                );
            }
            rows.push((g, r, s, res.bead_temperature));
        }
    }
    if !processes.is_root() {
        return;
    }
    std::fs::write(out.join("sweep.csv"), csv).unwrap_or_else(|e| fail(e));
    let summaries: Vec<_> = rows.iter().map(|(g, r, s, _)| (*g, *r, *s)).collect();
    write_phase_diagram(
        &out.join("phase_diagram.svg"),
        &summaries,
        base.reduced_area,
    );
    if json {
        let list: Vec<_> = rows
            .iter()
            .map(|(g, r, s, bead_t)| {
                serde_json::json!({
                    "shear_rate": g, "viscosity_ratio": r, "regime": s.regime.name(),
                    "inclination_deg": s.inclination_deg,
                    "tank_treading_frequency": s.tank_treading_frequency,
                    "tumbling_frequency": s.tumbling_frequency,
                    "deformation_index": s.deformation_index,
                    "membrane_revolutions": s.membrane_revolutions,
                    "axis_turn_rad": s.axis_turn_rad,
                    "bead_temperature": bead_t,
                    "reynolds_number": reynolds(&ShearCell { shear_rate: *g, ..base.clone() }),
                    "capillary_number": capillary(&ShearCell { shear_rate: *g, ..base.clone() }),
                })
            })
            .collect();
        println!(
            "{}",
            serde_json::json!({ "sweep": list, "csv": out.join("sweep.csv").display().to_string() })
        );
    } else {
        println!("sweep written to {}", out.display());
    }
}

/// The cell's half-length `a` (`r_c`): half the largest distance between two beads of its
/// rest shape (4 um for the paper's 65 % cell, the length of docs/validation.md's Re).
fn half_length(scene: &ShearCell) -> f64 {
    dpd_rbc::presets::deflated_shape(scene.reduced_area, scene.beads)
        .map(|s| {
            let mut d: f64 = 0.0;
            for p in &s {
                for q in &s {
                    d = d.max(p.distance(*q));
                }
            }
            0.5 * d
        })
        .unwrap_or(f64::NAN)
}

/// The plasma's viscosity: the 2-D kinetic-theory estimate less the 7 % the walled channel
/// measures below it (docs/validation.md, "Channel flow").
fn plasma_viscosity(scene: &ShearCell) -> f64 {
    0.93 * dpd_rbc::dpd::kinetic_viscosity_2d(1.0, scene.gamma, scene.density, 1.0)
}

/// Reynolds number `rho shear a^2 / eta` of the cell (`a` its half-length).
fn reynolds(scene: &ShearCell) -> f64 {
    let r = half_length(scene);
    scene.density * scene.shear_rate * r * r / plasma_viscosity(scene)
}

/// Capillary number `eta shear a / k_s`: the viscous force on the cell's half-length over the
/// membrane's bond modulus `k_s` (eq. 2, kT).
fn capillary(scene: &ShearCell) -> f64 {
    plasma_viscosity(scene) * scene.shear_rate * half_length(scene) / scene.membrane.k_spring
}

/// The 2-D Keller–Skalak reference for the measured mean deformation and the nominal ratio.
fn keller_skalak(s: &RotationSummary, ratio: f64) -> serde_json::Value {
    match KellerSkalak2d::new(s.deformation_index, ratio) {
        Ok(k) => serde_json::to_value(k).unwrap_or(serde_json::Value::Null),
        Err(_) => serde_json::Value::Null,
    }
}

fn write_series(path: &Path, t: &RotationTracker) {
    let mut f = std::fs::File::create(path).unwrap_or_else(|e| fail(e));
    let _ = writeln!(f, "time,inclination_rad,phase_rad,deformation_index");
    for k in 0..t.len() {
        let _ = writeln!(
            f,
            "{},{},{},{}",
            t.time[k], t.inclination_rad[k], t.phase_rad[k], t.deformation[k]
        );
    }
}

/// The shapes by strain side by side, each centred on its centroid, with the tagged bead (bead
/// 0) as a dot.
fn write_strip(path: &Path, snaps: &[(f64, Vec<dpd_rbc::math::Vector>)], scene: &ShearCell) {
    let scale = 14.0; // px per r_c
    let gap = 10.0; // r_c between drawn shapes
    let title = format!(
        "shear rate {}, viscosity ratio {}: shapes by strain (upper wall moves right); the dot is the tagged bead",
        scene.shear_rate, scene.viscosity_ratio
    );
    // Wide enough for the title too (about 8 px a character).
    let width = ((snaps.len() as f64 * gap + 2.0) * scale).max(8.0 * title.len() as f64 + 20.0);
    let height = 12.0 * scale + 40.0;
    let fill = RGBColor(0xd6, 0x27, 0x28).mix(0.35).filled();
    let stroke = RGBColor(0x8b, 0x00, 0x00).stroke_width(2);
    let px = |x: f64, y: f64| (x.round() as i32, y.round() as i32);
    common::write_svg(path, (width.ceil() as u32, height.ceil() as u32), |root| {
        root.draw(&Text::new(title, (8, 4), ("sans-serif", 16)))?;
        let label = text_style(14.0, HPos::Center, VPos::Bottom);
        for (k, (strain, beads)) in snaps.iter().enumerate() {
            let c = beads.iter().copied().sum::<dpd_rbc::math::Vector>() / beads.len() as f64;
            let ox = (1.0 + gap * (k as f64 + 0.5)) * scale;
            let oy = 20.0 + 6.0 * scale;
            let ring: Vec<(i32, i32)> = beads
                .iter()
                .map(|b| px(ox + (b.x - c.x) * scale, oy - (b.y - c.y) * scale))
                .collect();
            root.draw(&Polygon::new(ring.clone(), fill))?;
            let mut outline = ring.clone();
            outline.push(ring[0]);
            root.draw(&PathElement::new(outline, stroke))?;
            let b0 = beads[0] - c;
            root.draw(&Circle::new(
                px(ox + b0.x * scale, oy - b0.y * scale),
                3,
                BLACK.filled(),
            ))?;
            root.draw(&Text::new(
                format!("strain {strain:.1}"),
                px(ox, height - 4.0),
                label.clone(),
            ))?;
        }
        Ok(())
    });
}

/// The regimes of the sweep on log axes of shear rate and viscosity ratio, one labelled disc
/// per run with its mean inclination.
fn write_phase_diagram(path: &Path, rows: &[(f64, f64, RotationSummary)], nu: f64) {
    let mut rates: Vec<f64> = rows.iter().map(|r| r.0).collect();
    let mut ratios: Vec<f64> = rows.iter().map(|r| r.1).collect();
    for v in [&mut rates, &mut ratios] {
        v.sort_by(f64::total_cmp);
        v.dedup();
    }
    // Room for the discs: a factor 1.4 beyond the extreme values on each log axis.
    let span = |v: &[f64]| (v[0] / 1.4, v[v.len() - 1] * 1.4);
    let ((g0, g1), (r0, r1)) = (span(&rates), span(&ratios));
    common::write_svg(path, (560, 460), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(format!("Regimes, reduced area {nu}"), ("sans-serif", 18))
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(60)
            .build_cartesian_2d(
                (g0..g1).log_scale().with_key_points(rates.clone()),
                (r0..r1).log_scale().with_key_points(ratios.clone()),
            )?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("shear rate (1/t_DPD, log)")
            .y_desc("viscosity ratio (log)")
            .x_label_formatter(&|v| format!("{v}"))
            .y_label_formatter(&|v| format!("{v}"))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .draw()?;
        let white = text_style(13.0, HPos::Center, VPos::Center).color(&WHITE);
        let small = text_style(11.0, HPos::Center, VPos::Top);
        chart.draw_series(rows.iter().map(|(g, r, sm)| {
            let (color, label) = match sm.regime {
                dpd_rbc::cells::rotation::Regime::TankTreading => (COLORS[0], "TT"),
                dpd_rbc::cells::rotation::Regime::Swinging => (COLORS[2], "SW"),
                dpd_rbc::cells::rotation::Regime::Tumbling => (COLORS[1], "TU"),
                dpd_rbc::cells::rotation::Regime::Other => (COLORS[7], "?"),
            };
            EmptyElement::at((*g, *r))
                + Circle::new((0, 0), 14, color.filled())
                + Text::new(label, (0, 0), white.clone())
                + Text::new(
                    format!("{:.0} deg", sm.inclination_deg),
                    (0, 16),
                    small.clone(),
                )
        }))?;
        Ok(())
    });
}

#[cfg(test)]
mod tests {
    use super::Args;
    use crate::common::{assert_refused, test_parse};
    use clap::CommandFactory;
    use dpd_rbc::presets::ShearCell;

    fn parse(argv: &[&str]) -> clap::error::Result<Args> {
        test_parse("out/shear", argv)
    }

    #[test]
    fn flags_are_consistent() {
        Args::command().debug_assert();
    }

    fn checked(argv: &[&str]) -> clap::error::Result<Args> {
        parse(argv).and_then(|a| super::check(&a).map(|()| a))
    }

    #[test]
    fn defaults_are_the_presets() {
        let a = checked(&[]).unwrap();
        let d = ShearCell::default();
        assert_eq!(
            (
                a.shear_rate,
                a.viscosity_ratio,
                a.reduced_area,
                a.height,
                a.length,
                a.dt
            ),
            (
                d.shear_rate,
                d.viscosity_ratio,
                d.reduced_area,
                d.height,
                d.length,
                d.dt
            )
        );
        assert_eq!(a.orientation.to_radians(), d.orientation_rad);
        assert_eq!(
            (a.gamma, a.membrane_fluid_gamma),
            (d.gamma, d.membrane_fluid_gamma)
        );
        assert_eq!(a.spring_stiffness, d.membrane.k_spring);
        assert_eq!((a.membrane_viscosity, a.membrane_viscosity_t), (0.0, 0.0));
        assert_eq!(a.area_modulus, d.membrane.k_area);
        assert_eq!(d.membrane_viscosity, None);
        assert_eq!(a.strains, 20.0);
        assert_eq!(a.rates, [0.05, 0.1, 0.2, 0.4]);
        assert_eq!(a.ratios, [1.0, 3.0, 5.0, 10.0]);
    }

    #[test]
    fn the_boundary_flag_picks_walls_or_sliding_images() {
        use super::Boundary;
        use dpd_rbc::presets::ShearBoundary;
        let a = checked(&[]).unwrap();
        assert_eq!(a.boundary, Boundary::Walls);
        assert_eq!(a.boundary.preset(), ShearCell::default().boundary);
        let a = checked(&["--boundary", "lees-edwards"]).unwrap();
        assert_eq!(a.boundary.preset(), ShearBoundary::LeesEdwards);
        assert_refused(checked(&["--boundary", "slabs"]), "--boundary");
    }

    #[test]
    fn runs_that_cannot_end_and_bad_values_are_refused() {
        assert_refused(checked(&["--shear-rate", "0"]), "--shear-rate");
        assert_refused(checked(&["--shear-rate", "-0.1"]), "--shear-rate");
        assert_refused(checked(&["--sweep", "--rates", "0.1,0"]), "--rates");
        assert_refused(checked(&["--strains", "0"]), "--strains");
        assert_refused(checked(&["--strains", "0.01"]), "--strains");
        assert_refused(checked(&["--reduced-area", "0.2"]), "--reduced-area");
        assert_refused(checked(&["--spring-stiffness", "0"]), "--spring-stiffness");
        assert_refused(checked(&["--area-modulus", "-5"]), "--area-modulus");
        assert_refused(
            checked(&["--membrane-viscosity", "-1"]),
            "--membrane-viscosity",
        );
        assert_eq!(
            checked(&["--membrane-viscosity", "20"])
                .unwrap()
                .membrane_viscosity,
            20.0
        );
        assert_refused(
            checked(&["--membrane-cytosol-gamma", "0"]),
            "--membrane-cytosol-gamma",
        );
        assert_refused(checked(&["--ratios", "1,2"]), "--sweep");
        let a = checked(&["--sweep", "--rates", "0.1,0.3"]).unwrap();
        assert_eq!(a.rates, [0.1, 0.3]);
    }
}
