//! Blood in a vessel: red cells packed at a haematocrit in a channel of plasma driven by a body
//! force. Measures the tube and discharge haematocrits, the cell-free layer at each wall, the
//! haematocrit and velocity profiles across the vessel and the apparent viscosity relative to
//! the plasma's, measured in the same channel without cells under the same driving.
//!
//! ```text
//! cargo run --release --example suspension -- [--width H] [--length L] [--haematocrit HT]
//!     [--viscosity-ratio R] [--mean-velocity U] [--travel X] [--seed S] [--sweep]
//!     [--threads N] [--out DIR] [--json]
//! ```
//!
//! Lengths in um (r_c = 1 um), velocities in mm/s. Writes under DIR (default
//! `out/suspension/`): `velocity_profile.csv`, `haematocrit_profile.csv`, `channel.svg` (the
//! vessel with its cells at the end), `profiles.svg`; with `--sweep`, `sweep.csv` and
//! `sweep.svg` (relative apparent viscosity and cell-free layer over widths 10, 20, 40, 80 um
//! and haematocrits 0.15, 0.30, 0.45).

mod common;

use std::io::Write;
use std::path::Path;

use clap::Parser;
use common::{Common, Series, chart, fail, positive};
use dpd_rbc::blood::{Suspension, SuspensionObserver, SuspensionSummary};
use dpd_rbc::distributed::Processes;
use dpd_rbc::observe::Schedule;
use dpd_rbc::prelude::*;
use plotters::prelude::*;

/// Red cells in a channel at a haematocrit: haematocrits, cell-free layer, profiles, apparent
/// viscosity.
#[derive(Parser, Debug)]
#[command(name = "suspension")]
struct Args {
    /// Width of the lumen (um)
    #[arg(long, value_name = "H", default_value_t = Suspension::default().width, value_parser = positive)]
    width: f64,
    /// Length of the periodic channel (um)
    #[arg(long, value_name = "L", default_value_t = Suspension::default().length, value_parser = positive)]
    length: f64,
    /// Target haematocrit, cells' area over the lumen's, in (0, 0.45]
    #[arg(long, value_name = "HT", default_value_t = Suspension::default().haematocrit, value_parser = haematocrit)]
    haematocrit: f64,
    /// Cytosol / plasma viscosity ratio
    #[arg(long, value_name = "R", default_value_t = Suspension::default().viscosity_ratio, value_parser = positive)]
    viscosity_ratio: f64,
    /// Mean velocity of the plasma alone under the same driving (mm/s)
    #[arg(long, value_name = "U", default_value_t = Suspension::default().mean_velocity, value_parser = positive)]
    mean_velocity: f64,
    /// Travel of the plasma at its mean velocity over the run (um); the second half is sampled
    #[arg(long, value_name = "X", default_value_t = 40.0, value_parser = positive)]
    travel: f64,
    /// Random seed (packing and noise)
    #[arg(long, value_name = "S", default_value_t = Suspension::default().seed)]
    seed: u64,
    /// Map the relative apparent viscosity and the cell-free layer over --widths and
    /// --haematocrits (ignores --width and --haematocrit). Each vessel's row is appended to
    /// DIR/sweep.csv as soon as it is measured and vessels already in that file (same width,
    /// haematocrit, length, travel and seed) are skipped, so a sweep can be run in parts; the
    /// figure is drawn from every row of the file
    #[arg(long)]
    sweep: bool,
    /// Widths of the sweep (um, comma-separated)
    #[arg(long, value_name = "H,..", value_delimiter = ',', default_values_t = [10.0, 20.0, 40.0, 80.0], value_parser = positive)]
    widths: Vec<f64>,
    /// Haematocrits of the sweep (comma-separated, each in (0, 0.45])
    #[arg(long, value_name = "HT,..", value_delimiter = ',', default_values_t = [0.15, 0.30, 0.45], value_parser = haematocrit)]
    haematocrits: Vec<f64>,
    #[command(flatten)]
    common: Common,
}

fn haematocrit(s: &str) -> Result<f64, String> {
    let v = positive(s)?;
    if v > 0.45 {
        return Err(format!("{v}: at most 0.45"));
    }
    Ok(v)
}

/// One measured vessel.
struct Measured {
    summary: SuspensionSummary,
    relative_viscosity: f64,
    /// The relative apparent viscosity of the steady flows, both relaxed by [`Relaxed`] (a
    /// model that over-corrects where it was checked, docs/validation.md).
    relaxed_relative_viscosity: f64,
    /// The plasma's apparent viscosity in the same channel: measured and relaxed.
    plasma_viscosity: [f64; 2],
    /// The suspension's relaxation ([`Relaxed`]).
    relaxed: Relaxed,
    /// The suspension's flow rate, relative change from the third quarter of the run to the
    /// last: near 0 when the flow is steady, negative while it still slows from the plasma's
    /// profile it started with.
    flow_change: f64,
    profiles: Vec<(f64, f64, f64)>,
    cells: usize,
    leaks: u64,
    bead_crossings: u64,
    lost: u64,
    rings: Vec<Vec<Vector>>,
    /// Wall seconds of the steps of the plasma-only run and of the suspension's (same steps,
    /// one after the other on this machine; building and packing left out).
    seconds: [f64; 2],
    /// Seconds of the suspension run's membrane and barrier stages.
    stage_seconds: [f64; 2],
    /// Every stage's share of the suspension run's step time.
    shares: std::collections::BTreeMap<String, f64>,
}

/// One run's means over the second half, the flow rate's relative change from the third
/// quarter to the last (how far the flow is from steady), the profiles, the simulation at the
/// end and the seconds of its steps.
struct Run {
    summary: SuspensionSummary,
    /// The vessel's flow relaxed from its start ([`Relaxed`]).
    relaxed: Relaxed,
    flow_change: f64,
    profiles: Vec<(f64, f64, f64)>,
    sim: Simulation,
    /// The stage timings of rank 0's share (of the whole run on one process).
    timings: dpd_rbc::effects::Timings,
    seconds: f64,
}

/// Runs `scene` for `travel` of the plasma, sampling the second half (and its last quarter
/// apart, for the flow's drift).
/// `None` on the ranks other than rank 0 of a decomposed run (they take part; rank 0 measures).
fn run(processes: &mut Processes, scene: &Suspension, travel: f64) -> Option<Run> {
    let (sim, s, _) = scene.build().unwrap_or_else(|e| fail(e));
    let mut sim = processes.run(sim).unwrap_or_else(|e| fail(e));
    let steps = ((travel / scene.mean_velocity / scene.dt).ceil() as u64).max(20);
    let half = steps / 2;
    let three_quarters = half + (steps - half) / 2;
    let (lower, upper) = scene.lumen();
    let bins = (scene.width.round() as usize * 2).max(4);
    let observer = |from: u64| {
        SuspensionObserver::new(
            lower,
            upper,
            bins,
            1.0,
            vec![s.plasma, s.cytosol],
            scene.body_force(),
            Schedule::every(10)
                .unwrap_or_else(|e| fail(e))
                .starting_at(from + 1),
        )
        .unwrap_or_else(|e| fail(e))
    };
    let (mut obs, mut last) = (observer(half), observer(three_quarters));
    let clock = std::time::Instant::now();
    sim.run_with(three_quarters, &mut [&mut obs])
        .unwrap_or_else(|e| fail(e));
    sim.run_with(steps - three_quarters, &mut [&mut obs, &mut last])
        .unwrap_or_else(|e| fail(e));
    let seconds = clock.elapsed().as_secs_f64();
    let timings = sim.local().timings().clone();
    let sim = sim.into_view().unwrap_or_else(|e| fail(e))?;
    let summary = obs.summary();
    let q_last = last.summary().flow_rate;
    // The second half's mean is the mean of its two quarters (equal sample counts to one).
    let q_third = 2.0 * summary.flow_rate - q_last;
    // Mass per lumen area of everything that moves (fluids and beads: the cytosol and the beads
    // weigh R each, so a cell is R times as heavy as the plasma it displaces).
    let p = sim.particles();
    let mass: f64 = p
        .species()
        .iter()
        .map(|&sp| sim.inverse_mass(sp))
        .filter(|&w| w > 0.0)
        .map(|w| 1.0 / w)
        .sum();
    let relaxed = Relaxed::fit(
        summary.flow_rate,
        scene.mean_velocity * scene.width,
        summary.driving,
        scene.width,
        mass / (scene.width * scene.length),
        steps as f64 * scene.dt,
    );
    Some(Run {
        relaxed,
        flow_change: (q_last - q_third) / summary.flow_rate,
        profiles: obs.profiles(),
        summary,
        sim,
        timings,
        seconds,
    })
}

/// The steady flow that a run started away from it is heading to, from the slowest viscous
/// mode of a Newtonian fluid of the vessel's mass density `rho` and apparent viscosity.
/// Started at the flow rate `Q0` (the plasma's developed profile), the flow rate relaxes as
/// `Q(t) = Q_inf + (Q0 - Q_inf) e^(-t / tau)` with `tau = rho H^2 / (pi^2 mu_inf)` (the lowest
/// mode carries `96 / pi^4` = 98.6 % of a parabolic profile's flow) and `mu_inf = f H^3 / (12
/// Q_inf)`. The mean over the sampled second half `[T/2, T]` is `Q_inf + (Q0 - Q_inf) G` with
/// `G = (2 tau / T) (e^(-T / (2 tau)) - e^(-T / tau))`; `Q_inf` and `tau` are solved for
/// together (bisection on `Q_inf`). A model: checked against a run three times as long
/// (docs/validation.md), it over-corrects (the flow relaxes faster than its `tau`), so the
/// measured value from below and this one from above bracket the steady value there.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Relaxed {
    /// Apparent viscosity of the steady flow, `f H^3 / (12 Q_inf)`.
    viscosity: f64,
    /// Relaxation time `tau` (`t_DPD`).
    tau: f64,
    /// The model's relative change of the flow rate from the third quarter to the last.
    predicted_change: f64,
}

impl Relaxed {
    fn fit(q_mean: f64, q0: f64, driving: f64, h: f64, rho: f64, t: f64) -> Self {
        let pi2 = std::f64::consts::PI.powi(2);
        let tau_of = |q: f64| rho * h * h * 12.0 * q / (pi2 * driving * h.powi(3));
        let g_of = |tau: f64| 2.0 * tau / t * ((-t / (2.0 * tau)).exp() - (-t / tau).exp());
        // r(Q) = 0 at the steady flow: r(q_mean) has the sign of q0 - q_mean, r -> -q_mean as
        // Q -> 0, so a slowing flow has its root in (0, q_mean); a flow still speeding up has
        // it above q_mean, bracketed by doubling.
        let r = |q: f64| q + (q0 - q) * g_of(tau_of(q)) - q_mean;
        let (mut lo, mut hi) = if q0 >= q_mean {
            (0.0, q_mean)
        } else {
            let mut hi = 2.0 * q_mean;
            let mut k = 0;
            while r(hi) < 0.0 && k < 60 {
                hi *= 2.0;
                k += 1;
            }
            (q_mean, hi)
        };
        let q_inf = if q0 == q_mean || r(hi) < 0.0 {
            q_mean
        } else {
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if r(mid) < 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        };
        let tau = tau_of(q_inf);
        let quarter =
            |a: f64, b: f64| 4.0 * tau / t * ((-a * t / tau).exp() - (-b * t / tau).exp());
        let dq = (q0 - q_inf) * (quarter(0.75, 1.0) - quarter(0.5, 0.75));
        Self {
            viscosity: driving * h.powi(3) / (12.0 * q_inf),
            tau,
            predicted_change: dq / q_mean,
        }
    }
}

/// `None` on the ranks other than rank 0 of a decomposed run.
fn measure(processes: &mut Processes, scene: &Suspension, travel: f64) -> Option<Measured> {
    let plasma = Suspension {
        haematocrit: 0.0,
        ..scene.clone()
    };
    let reference = run(processes, &plasma, travel);
    let cells = run(processes, scene, travel);
    let (reference, cells) = (reference?, cells?);
    let t_plasma = reference.seconds;
    let reference_relaxed = reference.relaxed;
    let reference = reference.summary;
    let Run {
        summary,
        relaxed,
        flow_change,
        profiles,
        sim,
        timings,
        seconds: t_cells,
    } = cells;
    let seconds = [t_plasma, t_cells];
    let stage = |st: Stage| timings.get(st).as_secs_f64();
    let stage_seconds = [stage(Stage::Membrane), stage(Stage::Barrier)];
    let per_cell = sim
        .boundary::<dpd_rbc::boundary::MembraneBarrier>()
        .map(|b| b.per_cell().to_vec())
        .unwrap_or_default();
    let rings = (0..sim.cells().len())
        .filter_map(|c| sim.cell_beads(c))
        .collect();
    Some(Measured {
        relative_viscosity: summary.apparent_viscosity / reference.apparent_viscosity,
        relaxed_relative_viscosity: relaxed.viscosity / reference_relaxed.viscosity,
        plasma_viscosity: [reference.apparent_viscosity, reference_relaxed.viscosity],
        relaxed,
        flow_change,
        summary,
        profiles,
        cells: sim.cells().len(),
        leaks: per_cell.iter().map(|s| s.leaks).sum(),
        bead_crossings: per_cell.iter().map(|s| s.bead_crossings).sum(),
        lost: sim.lost_particles(),
        rings,
        seconds,
        stage_seconds,
        shares: timings
            .shares()
            .iter()
            .map(|(st, f)| (st.name().to_string(), *f))
            .collect(),
    })
}

fn main() {
    let args: Args = common::parse("out/suspension");
    args.common.apply_threads();
    let out = args.common.out_dir();
    let base = Suspension {
        width: args.width,
        length: args.length,
        haematocrit: args.haematocrit,
        viscosity_ratio: args.viscosity_ratio,
        mean_velocity: args.mean_velocity,
        seed: args.seed,
        ..Suspension::default()
    };
    // Under `mpirun` (with the `mpi` feature) every run is decomposed; rank 0 reports.
    let mut processes = Processes::from_environment().unwrap_or_else(|e| fail(e));
    if args.sweep {
        sweep(
            &mut processes,
            &base,
            args.travel,
            (&args.widths, &args.haematocrits),
            &out,
            args.common.json,
        );
        return;
    }
    let Some(m) = measure(&mut processes, &base, args.travel) else {
        return;
    };
    let vel_csv = out.join("velocity_profile.csv");
    let hct_csv = out.join("haematocrit_profile.csv");
    write_profiles(&vel_csv, &hct_csv, &m.profiles);
    let u: Vec<(f64, f64)> = m.profiles.iter().map(|p| (p.0, p.2)).collect();
    let h: Vec<(f64, f64)> = m.profiles.iter().map(|p| (p.0, p.1)).collect();
    chart(
        &out.join("profiles.svg"),
        &format!(
            "{} um vessel, haematocrit {}: profiles across it",
            base.width, base.haematocrit
        ),
        "y (um)",
        "u_x (mm/s), local haematocrit",
        &[
            Series {
                name: "u_x",
                points: &u,
                line: true,
            },
            Series {
                name: "haematocrit",
                points: &h,
                line: true,
            },
        ],
    );
    draw_channel(&out.join("channel.svg"), &base, &m.rings);
    let s = &m.summary;
    let summary = serde_json::json!({
        "cells": m.cells,
        "tube_haematocrit": s.tube_haematocrit,
        "discharge_haematocrit": s.discharge_haematocrit,
        "cell_free_layer": s.cell_free_layer,
        "relative_apparent_viscosity": m.relative_viscosity,
        "leaks": m.leaks,
        "bead_crossings": m.bead_crossings,
        "lost_particles": m.lost,
        "velocity_profile_csv": vel_csv.display().to_string(),
        "haematocrit_profile_csv": hct_csv.display().to_string(),
        "flow_rate": s.flow_rate,
        "flow_rate_change_last_quarter": m.flow_change,
        "flow_rate_change_predicted": m.relaxed.predicted_change,
        "relaxation_time": m.relaxed.tau,
        "relative_apparent_viscosity_relaxed": m.relaxed_relative_viscosity,
        "plasma_viscosity": m.plasma_viscosity,
        "samples": s.samples,
        "seconds_plasma_only": m.seconds[0],
        "seconds_suspension": m.seconds[1],
        "cost_ratio": m.seconds[1] / m.seconds[0],
        "membrane_stage_seconds": m.stage_seconds[0],
        "barrier_stage_seconds": m.stage_seconds[1],
        "timings": m.shares,
    });
    if args.common.json {
        println!("{summary}");
    } else {
        println!(
            "{}",
            serde_json::to_string_pretty(&summary).unwrap_or_default()
        );
    }
}

fn write_profiles(vel: &Path, hct: &Path, profiles: &[(f64, f64, f64)]) {
    let mut f = std::fs::File::create(vel).unwrap_or_else(|e| fail(e));
    let _ = writeln!(f, "y_um,u_x_mm_s");
    for p in profiles {
        let _ = writeln!(f, "{},{}", p.0, p.2);
    }
    let mut f = std::fs::File::create(hct).unwrap_or_else(|e| fail(e));
    let _ = writeln!(f, "y_um,haematocrit");
    for p in profiles {
        let _ = writeln!(f, "{},{}", p.0, p.1);
    }
}

/// The vessel and its cells (wrapped along x).
fn draw_channel(path: &Path, scene: &Suspension, rings: &[Vec<Vector>]) {
    let scale = 10.0;
    let (lx, ly) = (scene.length, scene.width + 2.0 * scene.wall_thickness);
    let size = ((lx * scale) as u32 + 20, (ly * scale) as u32 + 40);
    let px = |p: Vector| {
        (
            (10.0 + p.x * scale).round() as i32,
            (30.0 + (ly - p.y) * scale).round() as i32,
        )
    };
    let fill = RGBColor(0xd6, 0x27, 0x28).mix(0.4).filled();
    common::write_svg(path, size, |root| {
        root.draw(&Text::new(
            format!(
                "{} cells, {} x {} um vessel",
                rings.len(),
                scene.length,
                scene.width
            ),
            (10, 6),
            ("sans-serif", 14),
        ))?;
        for y in [scene.wall_thickness, scene.wall_thickness + scene.width] {
            root.draw(&PathElement::new(
                vec![px(Vector::new(0.0, y)), px(Vector::new(lx, y))],
                BLACK.stroke_width(2),
            ))?;
        }
        for r in rings {
            let cx = r.iter().map(|b| b.x).sum::<f64>() / r.len() as f64;
            for shift in [-lx, 0.0, lx] {
                let dx = shift - lx * (cx / lx).floor();
                let pts: Vec<(i32, i32)> =
                    r.iter().map(|&b| px(b + Vector::new(dx, 0.0))).collect();
                if pts.iter().all(|p| p.0 < 0 || p.0 > size.0 as i32) {
                    continue;
                }
                root.draw(&Polygon::new(pts, fill))?;
            }
        }
        Ok(())
    });
}

/// Pries, Neuhaus & Gaehtgens (1992) in-vitro law: the relative apparent viscosity of blood at
/// discharge haematocrit `hd` in a glass tube of diameter `d` (um),
/// `mu_rel = 1 + (mu_0.45 - 1) [(1 - H_D)^C - 1] / [(1 - 0.45)^C - 1]` with
/// `mu_0.45 = 220 e^(-1.3 D) + 3.2 - 2.44 e^(-0.06 D^0.645)` and
/// `C = (0.8 + e^(-0.075 D)) (-1 + 1/(1 + 1e-11 D^12)) + 1/(1 + 1e-11 D^12)`
/// (docs/validation.md: the trend reference, 3-D tubes, not a 2-D target).
fn pries_1992(d: f64, hd: f64) -> f64 {
    let mu45 = 220.0 * (-1.3 * d).exp() + 3.2 - 2.44 * (-0.06 * d.powf(0.645)).exp();
    let s = 1.0 / (1.0 + 1e-11 * d.powi(12));
    let c = (0.8 + (-0.075 * d).exp()) * (-1.0 + s) + s;
    1.0 + (mu45 - 1.0) * ((1.0 - hd).powf(c) - 1.0) / ((1.0 - 0.45f64).powf(c) - 1.0)
}

/// The header of `sweep.csv`.
const SWEEP_HEADER: &str = "width_um,haematocrit,length_um,travel_um,seed,cells,tube_haematocrit,discharge_haematocrit,cfl_lower_um,cfl_upper_um,relative_apparent_viscosity,pries_1992_at_discharge,leaks,bead_crossings,lost_particles,samples,seconds,flow_rate_change_last_quarter,flow_rate_change_predicted,relaxation_time,relative_apparent_viscosity_relaxed,plasma_viscosity,plasma_viscosity_relaxed";

/// One row of `sweep.csv`, read back.
#[derive(Debug, Clone, PartialEq)]
struct SweepRow {
    width: f64,
    haematocrit: f64,
    length: f64,
    travel: f64,
    seed: u64,
    discharge: f64,
    cfl: [f64; 2],
    relative_viscosity: f64,
    pries: f64,
    relaxed: f64,
}

impl SweepRow {
    fn parse(line: &str) -> Option<Self> {
        let v: Vec<&str> = line.split(',').collect();
        let f = |k: usize| v.get(k)?.parse::<f64>().ok();
        Some(Self {
            width: f(0)?,
            haematocrit: f(1)?,
            length: f(2)?,
            travel: f(3)?,
            seed: v.get(4)?.parse().ok()?,
            discharge: f(7)?,
            cfl: [f(8)?, f(9)?],
            relative_viscosity: f(10)?,
            pries: f(11)?,
            relaxed: f(20)?,
        })
    }

    /// The same vessel and run (the row's key).
    fn is(&self, width: f64, haematocrit: f64, length: f64, travel: f64, seed: u64) -> bool {
        let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
        same(self.width, width)
            && same(self.haematocrit, haematocrit)
            && same(self.length, length)
            && same(self.travel, travel)
            && self.seed == seed
    }
}

fn sweep(
    processes: &mut Processes,
    base: &Suspension,
    travel: f64,
    grid: (&[f64], &[f64]),
    out: &Path,
    json: bool,
) {
    let (widths, hcts) = grid;
    let csv = out.join("sweep.csv");
    let mut rows: Vec<SweepRow> = std::fs::read_to_string(&csv)
        .ok()
        .filter(|t| t.lines().next() == Some(SWEEP_HEADER))
        .map(|t| t.lines().skip(1).filter_map(SweepRow::parse).collect())
        .unwrap_or_default();
    if rows.is_empty() && processes.is_root() {
        std::fs::write(&csv, format!("{SWEEP_HEADER}\n")).unwrap_or_else(|e| fail(e));
    }
    for &w in widths {
        for &h in hcts {
            if rows
                .iter()
                .any(|r| r.is(w, h, base.length, travel, base.seed))
            {
                continue;
            }
            let scene = Suspension {
                width: w,
                haematocrit: h,
                ..base.clone()
            };
            let Some(m) = measure(processes, &scene, travel) else {
                continue;
            };
            let s = &m.summary;
            let line = format!(
                "{w},{h},{},{travel},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                base.length,
                base.seed,
                m.cells,
                s.tube_haematocrit,
                s.discharge_haematocrit,
                s.cell_free_layer[0],
                s.cell_free_layer[1],
                m.relative_viscosity,
                pries_1992(w, s.discharge_haematocrit),
                m.leaks,
                m.bead_crossings,
                m.lost,
                s.samples,
                m.seconds[0] + m.seconds[1],
                m.flow_change,
                m.relaxed.predicted_change,
                m.relaxed.tau,
                m.relaxed_relative_viscosity,
                m.plasma_viscosity[0],
                m.plasma_viscosity[1],
            );
            let mut f = std::fs::OpenOptions::new()
                .append(true)
                .open(&csv)
                .unwrap_or_else(|e| fail(e));
            let _ = writeln!(f, "{line}");
            rows.extend(SweepRow::parse(&line));
            if !json {
                eprintln!("{line}");
            }
        }
    }
    if !processes.is_root() {
        return;
    }
    let svg = out.join("sweep.svg");
    draw_sweep(&svg, &rows);
    let summary = serde_json::json!({
        "sweep_csv": csv.display().to_string(),
        "figure": svg.display().to_string(),
        "runs": rows.iter().map(|r| serde_json::json!({
            "width": r.width,
            "haematocrit": r.haematocrit,
            "length": r.length,
            "travel": r.travel,
            "seed": r.seed,
            "discharge_haematocrit": r.discharge,
            "relative_apparent_viscosity": r.relative_viscosity,
            "relative_apparent_viscosity_relaxed": r.relaxed,
            "pries_1992_at_discharge": r.pries,
            "cell_free_layer": r.cfl,
        })).collect::<Vec<_>>(),
    });
    if json {
        println!("{summary}");
    } else {
        println!(
            "{}",
            serde_json::to_string_pretty(&summary).unwrap_or_default()
        );
    }
}

/// Two panels over the vessel width, one curve per haematocrit: the relative apparent
/// viscosity measured (lines), the relaxation model's estimate of the steady value (open
/// circles; it over-corrects, docs/validation.md) and the Pries et al. 1992 in-vitro law at the
/// measured discharge haematocrit (dashed); and the mean cell-free layer of the two walls.
fn draw_sweep(path: &Path, rows: &[SweepRow]) {
    let mut hcts: Vec<f64> = rows.iter().map(|r| r.haematocrit).collect();
    hcts.sort_by(f64::total_cmp);
    hcts.dedup();
    let curve = |h: f64, y: &dyn Fn(&SweepRow) -> f64| {
        let mut p: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.haematocrit == h)
            .map(|r| (r.width, y(r)))
            .filter(|p| p.1.is_finite())
            .collect();
        p.sort_by(|a, b| a.0.total_cmp(&b.0));
        p
    };
    let span = |ys: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = ys.fold((f64::MAX, f64::MIN), |(a, b), y| (a.min(y), b.max(y)));
        if hi < lo {
            (0.0, 1.0)
        } else {
            (lo.min(0.0), hi * 1.1 + 1e-9)
        }
    };
    let xmax = rows.iter().map(|r| r.width).fold(1.0, f64::max) * 1.05;
    let (v0, v1) = span(
        &mut rows
            .iter()
            .flat_map(|r| [r.relative_viscosity, r.relaxed, r.pries])
            .filter(|v| v.is_finite()),
    );
    let v0 = v0.clamp(0.0, 1.0);
    let (c0, c1) = span(
        &mut rows
            .iter()
            .map(|r| 0.5 * (r.cfl[0] + r.cfl[1]))
            .filter(|v| v.is_finite()),
    );
    common::write_svg(path, (1100, 480), |root| {
        let (top, foot) = root.split_vertically(455);
        let (left, right) = top.split_horizontally(550);
        let mut a = ChartBuilder::on(&left)
            .caption("relative apparent viscosity", ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..xmax, v0..v1)?;
        a.configure_mesh()
            .x_desc("vessel width (um)")
            .y_desc("mu_app / mu_plasma")
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        let mut b = ChartBuilder::on(&right)
            .caption(
                "cell-free layer (mean of the two walls)",
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..xmax, c0..c1)?;
        b.configure_mesh()
            .x_desc("vessel width (um)")
            .y_desc("cell-free layer (um)")
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        for (k, &h) in hcts.iter().enumerate() {
            let color = common::COLORS[k % common::COLORS.len()];
            let mu = curve(h, &|r| r.relative_viscosity);
            let relaxed = curve(h, &|r| r.relaxed);
            let pries = curve(h, &|r| r.pries);
            let cfl = curve(h, &|r| 0.5 * (r.cfl[0] + r.cfl[1]));
            a.draw_series(LineSeries::new(mu.iter().copied(), color.stroke_width(2)))?
                .label(format!("Ht = {h}"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
            a.draw_series(mu.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
            a.draw_series(
                relaxed
                    .iter()
                    .map(|&p| Circle::new(p, 4, color.stroke_width(1))),
            )?;
            a.draw_series(std::iter::once(plotters::element::DashedPathElement::new(
                pries.iter().copied(),
                5,
                4,
                color.stroke_width(1),
            )))?;
            b.draw_series(LineSeries::new(cfl.iter().copied(), color.stroke_width(2)))?
                .label(format!("Ht = {h}"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
            b.draw_series(cfl.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
        }
        a.configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK.mix(0.3))
            .draw()?;
        b.configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK.mix(0.3))
            .draw()?;
        foot.draw(&Text::new(
            "lines: measured; open circles: relaxation model; dashed: Pries et al. 1992 at H_D",
            (70, 4),
            ("sans-serif", 13),
        ))?;
        Ok(())
    });
}

#[cfg(test)]
mod tests {
    use super::Args;
    use crate::common::{assert_refused, test_parse};
    use clap::CommandFactory;
    use dpd_rbc::blood::Suspension;

    fn parse(argv: &[&str]) -> clap::error::Result<Args> {
        test_parse("out/suspension", argv)
    }

    #[test]
    fn flags_are_consistent() {
        Args::command().debug_assert();
    }

    #[test]
    fn defaults_are_the_presets_and_bad_values_are_refused() {
        let a = parse(&[]).unwrap();
        let d = Suspension::default();
        assert_eq!(
            (
                a.width,
                a.length,
                a.haematocrit,
                a.viscosity_ratio,
                a.mean_velocity,
                a.seed
            ),
            (
                d.width,
                d.length,
                d.haematocrit,
                d.viscosity_ratio,
                d.mean_velocity,
                d.seed
            )
        );
        assert!(!a.sweep);
        assert_refused(parse(&["--haematocrit", "0.5"]), "--haematocrit");
        assert_refused(parse(&["--haematocrit", "0"]), "--haematocrit");
        assert_refused(parse(&["--width", "0"]), "--width");
        assert_refused(parse(&["--travel", "-1"]), "--travel");
        assert!(parse(&["--sweep"]).unwrap().sweep);
        assert_eq!(a.widths, vec![10.0, 20.0, 40.0, 80.0]);
        assert_eq!(a.haematocrits, vec![0.15, 0.30, 0.45]);
        let b = parse(&["--sweep", "--widths", "10,20", "--haematocrits", "0.3"]).unwrap();
        assert_eq!((b.widths, b.haematocrits), (vec![10.0, 20.0], vec![0.3]));
        assert_refused(parse(&["--haematocrits", "0.3,0.6"]), "--haematocrits");
        assert_refused(parse(&["--widths", "10,-1"]), "--widths");
    }

    /// The in-vitro law at the values docs/validation.md quotes: 1.59 for a 20 um tube at
    /// H_D = 0.45 (the formula's mu_0.45), 1 at H_D = 0 (plasma).
    #[test]
    fn pries_law_at_known_points() {
        use approx::assert_relative_eq;
        // mu_0.45(20) = 220 e^-26 + 3.2 - 2.44 e^(-0.06 * 20^0.645), to the 3 digits quoted.
        assert_relative_eq!(super::pries_1992(20.0, 0.45), 1.59, epsilon = 5e-3);
        assert_relative_eq!(super::pries_1992(20.0, 0.0), 1.0, epsilon = 1e-12);
        assert!(super::pries_1992(10.0, 0.45) < super::pries_1992(80.0, 0.45));
        assert!(super::pries_1992(20.0, 0.15) < super::pries_1992(20.0, 0.45));
    }

    /// The relaxation model recovers the steady flow from the second-half mean of a flow rate
    /// that follows it exactly (a 40 um vessel of mass density 10 run for 40 t_DPD, far
    /// from steady: tau is about 2.5 times the run), and leaves a steady flow as it is.
    #[test]
    fn relaxation_model_recovers_the_steady_flow() {
        use approx::assert_relative_eq;
        let (h, rho, f, t) = (40.0, 10.0, 0.05, 40.0);
        let q0 = 40.0;
        let mu = 17.0;
        let q_inf = f * h * h * h / (12.0 * mu);
        let tau = rho * h * h / (std::f64::consts::PI.powi(2) * mu);
        let g = 2.0 * tau / t * ((-t / (2.0 * tau)).exp() - (-t / tau).exp());
        let q_mean = q_inf + (q0 - q_inf) * g;
        let r = super::Relaxed::fit(q_mean, q0, f, h, rho, t);
        // Bisection to the last bits: the model's own rounding.
        assert_relative_eq!(r.viscosity, mu, max_relative = 1e-9);
        assert_relative_eq!(r.tau, tau, max_relative = 1e-9);
        assert!(r.predicted_change < 0.0);
        let steady = super::Relaxed::fit(q0, q0, f, h, rho, t);
        assert_relative_eq!(
            steady.viscosity,
            f * h * h * h / (12.0 * q0),
            max_relative = 1e-12
        );
    }

    /// A row written by the sweep reads back with its key.
    #[test]
    fn sweep_rows_read_back() {
        let line = "20,0.3,40,20,1,12,0.29,0.33,2.1,2.3,1.5,1.4,0,0,0,100,12.5,-0.01,-0.012,30,1.6,10.1,10.2";
        let r = super::SweepRow::parse(line).unwrap();
        assert!(r.is(20.0, 0.3, 40.0, 20.0, 1));
        assert!(!r.is(20.0, 0.45, 40.0, 20.0, 1));
        assert_eq!(
            (r.cfl, r.relative_viscosity, r.pries),
            ([2.1, 2.3], 1.5, 1.4)
        );
        assert!(super::SweepRow::parse("width_um,haematocrit").is_none());
    }
}
