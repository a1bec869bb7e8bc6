//! A red blood cell in shear flow between moving walls: tank-treading or tumbling.
//!
//! ```text
//! cargo run --release --example shear -- [--shear-rate G] [--viscosity-ratio R]
//!     [--reduced-area NU] [--strains S] [--orientation DEG] [--height H] [--length L]
//!     [--dt DT] [--gamma G] [--membrane-fluid-gamma G] [--membrane-cytosol-gamma G]
//!     [--spring-stiffness KS] [--seed S]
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
//! must be finite and > 0, else the scene refuses it with `membrane.k_spring` in the error): a
//! stiffer ring holds its reduced area better at high shear (docs/validation.md, "Stiffer
//! ring"). The membrane sub-steps adapt to the stiffer springs.

mod common;

use std::io::Write;
use std::path::Path;

use common::legacy::{Args, Progress, fail};
use dpd_rbc::cells::rotation::{KellerSkalak2d, RotationSummary, RotationTracker};
use dpd_rbc::observe::{CellRotation, ChannelProfile, RingShape, Schedule};
use dpd_rbc::presets::ShearCell;

struct RunResult {
    summary: RotationSummary,
    shape: RingShape,
    measured_shear_rate: f64,
    snapshots: Vec<(f64, Vec<dpd_rbc::math::Vector>)>,
    tracker: RotationTracker,
    leaks: u64,
    seconds: f64,
}

fn run(scene: &ShearCell, strains: f64, quiet: bool) -> RunResult {
    let clock = std::time::Instant::now();
    let (mut sim, species) = scene.build().unwrap_or_else(|e| fail(e));
    let t = scene.wall_thickness;
    let total_time = strains / scene.shear_rate;
    let steps = (total_time / scene.dt).round() as u64;
    let every = 20u64;
    // The cell every `every` steps; its ring's shape and the plasma profile over the second
    // half of the run (the steps after `steps / 2`), the window of the rotation summary.
    let window = steps / 2 + 1;
    let mut rotation = CellRotation::new(0, Schedule::every(every).unwrap_or_else(|e| fail(e)))
        .with_window_from(window);
    let mut profile = ChannelProfile::new(species.plasma, t, t + scene.height, scene.length, 1.0)
        .unwrap_or_else(|e| fail(e))
        .with_schedule(
            Schedule::every(every)
                .unwrap_or_else(|e| fail(e))
                .starting_at(window.div_ceil(every) * every),
        );
    let mut snapshots = Vec::new();
    let mut next_snapshot = 0.0;
    let mut k = 0u64;
    let mut progress = Progress::new("strain", strains, !quiet);
    while k < steps {
        sim.run_with(every, &mut [&mut rotation, &mut profile])
            .unwrap_or_else(|e| fail(e));
        k += every;
        let strain = sim.time() * scene.shear_rate;
        progress.update(strain);
        if strain >= next_snapshot {
            snapshots.push((strain, sim.cell_beads(0).unwrap()));
            next_snapshot += (strains / 8.0).max(0.5);
            if !quiet {
                let tracker = rotation.tracker();
                let s = tracker.summary(0.0);
                eprintln!(
                    "\r\x1b[2Kstrain {strain:5.1}: inclination {:6.1} deg, membrane turns {:.2}",
                    tracker.inclination_rad.last().unwrap().to_degrees(),
                    s.membrane_revolutions
                );
            }
        }
    }
    progress.finish();
    let fit = profile
        .fit_line(t + 1.0, t + scene.height - 1.0)
        .unwrap_or_else(|e| fail(e));
    RunResult {
        summary: rotation.summary(0.5),
        shape: rotation.ring_shape(),
        measured_shear_rate: fit.slope,
        snapshots,
        tracker: rotation.tracker().clone(),
        leaks: sim.barrier_stats().leaks,
        seconds: clock.elapsed().as_secs_f64(),
    }
}

fn main() {
    let args = Args::parse(&["json", "quiet", "sweep"]);
    args.apply_threads();
    let d = ShearCell::default();
    let scene = ShearCell {
        shear_rate: args.get("shear-rate", d.shear_rate),
        viscosity_ratio: args.get("viscosity-ratio", d.viscosity_ratio),
        reduced_area: args.get("reduced-area", d.reduced_area),
        orientation_rad: args
            .get("orientation", d.orientation_rad.to_degrees())
            .to_radians(),
        height: args.get("height", d.height),
        length: args.get("length", d.length),
        dt: args.get("dt", d.dt),
        gamma: args.get("gamma", d.gamma),
        membrane_fluid_gamma: args.get("membrane-fluid-gamma", d.membrane_fluid_gamma),
        membrane_cytosol_gamma: args.maybe("membrane-cytosol-gamma"),
        seed: args.get("seed", d.seed),
        membrane: dpd_rbc::cells::MembraneParams {
            k_spring: args.get("spring-stiffness", d.membrane.k_spring),
            ..d.membrane
        },
        ..d
    };
    let strains: f64 = args.get("strains", 20.0);
    let sweep = args.flag("sweep");
    let list = |key: &str, default: &str| -> Vec<f64> {
        let text: String = args.get(key, default.to_string());
        text.split(',')
            .map(|v| {
                v.trim()
                    .parse()
                    .unwrap_or_else(|_| fail(format!("--{key}: cannot parse `{v}`")))
            })
            .collect()
    };
    let rates = list("rates", "0.05,0.1,0.2,0.4");
    let ratios = list("ratios", "1,3,5,10");
    let json = args.flag("json");
    let quiet = args.flag("quiet") || json || sweep;
    let out = args.out_dir("shear");
    args.reject_unknown();

    if sweep {
        run_sweep(&scene, strains, &rates, &ratios, &out, json);
        return;
    }
    let r = run(&scene, strains, quiet);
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
        "seed": scene.seed,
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
    }
}

fn run_sweep(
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
            let res = run(&scene, strains, true);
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
            rows.push((g, r, s));
        }
    }
    std::fs::write(out.join("sweep.csv"), csv).unwrap_or_else(|e| fail(e));
    write_phase_diagram(&out.join("phase_diagram.svg"), &rows, base.reduced_area);
    if json {
        let list: Vec<_> = rows
            .iter()
            .map(|(g, r, s)| {
                serde_json::json!({
                    "shear_rate": g, "viscosity_ratio": r, "regime": s.regime.name(),
                    "inclination_deg": s.inclination_deg,
                    "tank_treading_frequency": s.tank_treading_frequency,
                    "tumbling_frequency": s.tumbling_frequency,
                    "deformation_index": s.deformation_index,
                    "membrane_revolutions": s.membrane_revolutions,
                    "axis_turn_rad": s.axis_turn_rad,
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

fn write_strip(path: &Path, snaps: &[(f64, Vec<dpd_rbc::math::Vector>)], scene: &ShearCell) {
    let scale = 14.0;
    let gap = 10.0;
    let width = (snaps.len() as f64 * gap + 2.0) * scale;
    let height = 12.0 * scale + 40.0;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"8\" y=\"14\" font-size=\"13\">shear rate {}, viscosity ratio {}: shapes by strain (upper wall moves right); the dot is the tagged bead</text>\n",
        scene.shear_rate, scene.viscosity_ratio
    );
    for (k, (strain, beads)) in snaps.iter().enumerate() {
        let c = beads.iter().copied().sum::<dpd_rbc::math::Vector>() / beads.len() as f64;
        let ox = (1.0 + gap * (k as f64 + 0.5)) * scale;
        let oy = 20.0 + 6.0 * scale;
        let pts: Vec<String> = beads
            .iter()
            .map(|b| {
                format!(
                    "{:.1},{:.1}",
                    ox + (b.x - c.x) * scale,
                    oy - (b.y - c.y) * scale
                )
            })
            .collect();
        let b0 = beads[0] - c;
        s += &format!(
            "<polygon points=\"{}\" fill=\"#d62728\" fill-opacity=\"0.35\" stroke=\"#8b0000\" stroke-width=\"1.5\"/>\n<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"3\" fill=\"black\"/>\n<text x=\"{ox}\" y=\"{}\" text-anchor=\"middle\">strain {strain:.1}</text>\n",
            pts.join(" "),
            ox + b0.x * scale,
            oy - b0.y * scale,
            height - 8.0
        );
    }
    s += "</svg>\n";
    std::fs::write(path, s).unwrap_or_else(|e| fail(e));
}

fn write_phase_diagram(path: &Path, rows: &[(f64, f64, RotationSummary)], nu: f64) {
    let (w, h, m) = (520.0, 420.0, 70.0);
    let xs =
        |g: f64| m + (g.log2() - 0.05f64.log2()) / (0.4f64.log2() - 0.05f64.log2()) * (w - 2.0 * m);
    let ys = |r: f64| h - m - (r.log2()) / (10f64.log2()) * (h - 2.0 * m);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{}\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">Regimes, reduced area {nu}</text>\n<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">shear rate (1/t_DPD, log)</text>\n<text x=\"16\" y=\"{}\" transform=\"rotate(-90 16 {})\" text-anchor=\"middle\">viscosity ratio (log)</text>\n",
        w / 2.0,
        w / 2.0,
        h - 15.0,
        h / 2.0,
        h / 2.0
    );
    for (g, r, sm) in rows {
        let (color, label) = match sm.regime {
            dpd_rbc::cells::rotation::Regime::TankTreading => ("#1f77b4", "TT"),
            dpd_rbc::cells::rotation::Regime::Swinging => ("#2ca02c", "SW"),
            dpd_rbc::cells::rotation::Regime::Tumbling => ("#d62728", "TU"),
            dpd_rbc::cells::rotation::Regime::Other => ("#7f7f7f", "?"),
        };
        s += &format!(
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"14\" fill=\"{color}\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" fill=\"white\">{label}</text>\n<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"9\">{:.0} deg</text>\n",
            xs(*g),
            ys(*r),
            xs(*g),
            ys(*r) + 4.0,
            xs(*g),
            ys(*r) + 26.0,
            sm.inclination_deg
        );
    }
    for g in [0.05, 0.1, 0.2, 0.4] {
        s += &format!(
            "<text x=\"{:.1}\" y=\"{}\" text-anchor=\"middle\">{g}</text>\n",
            xs(g),
            h - m + 40.0
        );
    }
    for r in [1.0, 3.0, 5.0, 10.0] {
        s += &format!(
            "<text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{r}</text>\n",
            m - 22.0,
            ys(r) + 4.0
        );
    }
    s += "</svg>\n";
    std::fs::write(path, s).unwrap_or_else(|e| fail(e));
}
