//! The paper's main result (Figures 3 and 4): a red blood cell in its equilibrium shape, placed in
//! a developed flow in the 10 um channel, becomes a parachute and stays on the centerline; from
//! 1 um off the centerline (`--offset 1.0`) it migrates back, then becomes a parachute.
//!
//! ```text
//! cargo run --release --example parachute -- [--offset DY] [--mean-velocity U] [--travel X]
//!     [--viscosity-ratio R] [--clearance C] [--snapshot-every X] [--substeps N] [--dt DT]
//!     [--seed S] [--depletion-length D] [--threads N] [--out DIR] [--json] [--quiet]
//! ```
//!
//! `--travel` defaults to 40 um for the centred cell and to 120 um with an `--offset`.
//!
//! Lengths in um (r_c = 1 um), velocities in mm/s (t_DPD = 1 ms). Writes, under DIR (default
//! `out/parachute/`): one CSV of bead coordinates per snapshot (`membrane_travel_XX.Xum.csv`,
//! `x,y` in um in the channel frame, unwrapped along x), `series.csv` (time series of the cell's
//! measures) and `parachute.svg` (the shapes along the channel, like the paper's figures).

mod common;

use std::io::Write;
use std::time::Instant;

use clap::Parser;
use common::{Bar, Common, fail, finite, non_negative, positive, text_style};
use dpd_rbc::cells::observe::ShapeClass;
use dpd_rbc::distributed::Processes;
use dpd_rbc::observe::{CellShapeTracker, CellSides, Schedule, ShapeSample};
use dpd_rbc::prelude::*;
use dpd_rbc::presets::ChannelCell;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

/// The paper's parachute (Figures 3 and 4): a red cell in a developed flow in the 10 um
/// channel, centred or off the centerline. Lengths in um (r_c = 1 um), velocities in mm/s
/// (t_DPD = 1 ms).
#[derive(Parser, Debug)]
#[command(name = "parachute")]
struct Args {
    /// Start of the cell's centroid off the centerline (um)
    #[arg(long, value_name = "DY", default_value_t = ChannelCell::default().offset, value_parser = finite)]
    offset: f64,
    /// Mean velocity of the developed flow, > 0 (mm/s)
    #[arg(long, value_name = "U", default_value_t = ChannelCell::default().mean_velocity, value_parser = positive)]
    mean_velocity: f64,
    /// Travel of the cell's centroid at which the run ends, > 0 (um) [default: 40, or 120 with
    /// a non-zero --offset]
    #[arg(long, value_name = "X", value_parser = positive)]
    travel: Option<f64>,
    /// Viscosity ratio cytosol / plasma
    #[arg(long, value_name = "R", default_value_t = ChannelCell::default().viscosity_ratio, value_parser = positive)]
    viscosity_ratio: f64,
    /// Least distance between the cell and a wall when it must be tilted to fit (um)
    #[arg(long, value_name = "C", default_value_t = 0.3, value_parser = non_negative)]
    clearance: f64,
    /// Travel between membrane snapshots (um)
    #[arg(long, value_name = "X", default_value_t = 5.0, value_parser = positive)]
    snapshot_every: f64,
    /// Fixed membrane sub-steps per step, >= 1 [default: automatic, from the membrane's
    /// stiffness]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    substeps: Option<u32>,
    /// Time step (ms = t_DPD)
    #[arg(long, value_name = "DT", default_value_t = ChannelCell::default().dt, value_parser = positive)]
    dt: f64,
    /// Random seed
    #[arg(long, value_name = "S", default_value_t = ChannelCell::default().seed)]
    seed: u64,
    /// Depletion length subtracted from the cytosol fill, rho (A0 - D P) particles, so that the
    /// cytosol's bulk density matches the plasma's (um; 0: the plasma's density over the whole
    /// area)
    #[arg(long, value_name = "D", default_value_t = ChannelCell::default().cytosol_depletion_length, value_parser = non_negative)]
    depletion_length: f64,
    /// No progress display or snapshot lines
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    common: Common,
}

fn main() {
    let args: Args = common::parse("out/parachute");
    let defaults = ChannelCell::default();
    let scene = ChannelCell {
        offset: args.offset,
        mean_velocity: args.mean_velocity,
        viscosity_ratio: args.viscosity_ratio,
        dt: args.dt,
        seed: args.seed,
        cytosol_depletion_length: args.depletion_length,
        substeps: match args.substeps {
            Some(n) => dpd_rbc::cells::Substeps::Fixed(n),
            None => defaults.substeps,
        },
        ..defaults
    };
    // 40 um for the centred cell (the paper's Figure 3 develops within 30 um); an off-centre
    // start first migrates back, and becomes a parachute only at ~100 um (docs/validation.md),
    // so its default is 120 um.
    let travel_target = args
        .travel
        .unwrap_or(if scene.offset == 0.0 { 40.0 } else { 120.0 });
    let args_clearance = args.clearance;
    let snapshot_every = args.snapshot_every;
    let json = args.common.json;
    let quiet = args.quiet || json;
    args.common.apply_threads();
    let out = args.common.out_dir();

    let wall_clock = Instant::now();
    let shape = scene.cell_shape().unwrap_or_else(|e| fail(e));
    // Upright (across the flow) if it fits; otherwise (the paper's 1 um offset) tilted just
    // enough to keep 0.3 um from the walls.
    let scene = ChannelCell {
        orientation_rad: scene
            .fitting_orientation(&shape, args_clearance)
            .unwrap_or_else(|e| fail(e)),
        ..scene
    };
    let (builder, species) = scene.builder(shape).unwrap_or_else(|e| fail(e));
    let sim = builder.build().unwrap_or_else(|e| fail(e));
    // Under `mpirun` (with the `mpi` feature) the run is decomposed; rank 0 measures, prints
    // and writes.
    let mut processes = Processes::from_environment().unwrap_or_else(|e| fail(e));
    let root = processes.is_root();
    let quiet = quiet || !root;
    let mut sim = processes.run(sim).unwrap_or_else(|e| fail(e));
    let centerline = scene.centerline();

    // The cell's measures every `steps_per_check` steps, its centroid followed across the
    // periodic side of the channel; the first sample is the initial state.
    let steps_per_check = 10;
    let mut shapes = CellShapeTracker::new(
        &[0],
        centerline,
        Schedule::every(steps_per_check).unwrap_or_else(|e| fail(e)),
    )
    .unwrap_or_else(|e| fail(e));
    if let Some(view) = sim.view().unwrap_or_else(|e| fail(e)) {
        shapes.sample(view).unwrap_or_else(|e| fail(e));
    }
    let mut snapshots: Vec<(f64, std::path::PathBuf, Vec<Vector>)> = Vec::new();
    let mut next_snapshot = 0.0;
    let mut travel = 0.0;
    let max_steps = (travel_target / scene.mean_velocity.max(1e-3) / scene.dt * 4.0) as u64 + 1000;
    let mut steps = 0u64;
    let progress = Bar::new("travel (um)", travel_target, !quiet);
    let setup_seconds = wall_clock.elapsed().as_secs_f64();
    while travel < travel_target && steps < max_steps {
        sim.run_with(steps_per_check, &mut [&mut shapes])
            .unwrap_or_else(|e| fail(e));
        steps += steps_per_check;
        travel = sim.from_root(shapes.travel(0)).unwrap_or_else(|e| fail(e));
        if travel >= next_snapshot - 1e-9 || travel >= travel_target {
            let Some(view) = sim.view().unwrap_or_else(|e| fail(e)) else {
                next_snapshot += snapshot_every;
                continue;
            };
            let time = view.time();
            let beads = shapes.unwrapped_beads(view, 0).unwrap_or_else(|e| fail(e));
            let path = out.join(format!("membrane_travel_{:04.1}um.csv", travel.max(0.0)));
            write_beads(&path, &beads);
            snapshots.push((travel, path, beads));
            next_snapshot += snapshot_every;
            if !quiet {
                let snap = &shapes.last(0).unwrap_or_else(|| fail("no sample")).snapshot;
                progress.println(format!(
                    "travel {travel:5.1} um  t = {time:6.2} ms  y = {:5.2}  shape {:9}  rear concavity {:.2}",
                    snap.centroid.y,
                    snap.shape.name(),
                    snap.rear_concavity
                ));
            }
        }
        progress.set(travel);
    }
    progress.finish();
    let travel_seconds = wall_clock.elapsed().as_secs_f64() - setup_seconds;
    let timings = sim.local().timings().shares();
    let Some(sim) = sim.view().unwrap_or_else(|e| fail(e)) else {
        return;
    };
    let last = shapes.last(0).unwrap_or_else(|| fail("no sample")).snapshot;
    let sides = CellSides::new(0, species.cytosol, species.plasma, Schedule::default())
        .count(sim)
        .unwrap_or_else(|e| fail(e));
    let (cytosol_lost, plasma_inside) = (sides.inner_outside, sides.outer_inside);
    // The parachute is established at the first sample from which the class stays `parachute`
    // to the end and the rear cavity has reached 90 % of its plateau (its mean over the last
    // quarter of the run).
    let plateau = shapes.rear_concavity_plateau(0);
    let established = shapes.parachute_established_at(0);
    // Share of the samples classified `parachute` in consecutive 40 um windows of travel: near
    // the parachute-slipper boundary the class alternates, and one end snapshot says little.
    let parachute_fraction = shapes
        .class_fraction_by_travel(0, ShapeClass::Parachute, 40.0)
        .unwrap_or_else(|e| fail(e));
    let x0 = shapes.samples(0)[0].snapshot.centroid.x;
    // The instantaneous area spreads by sqrt(kT / k_a) = 1.3 % thermally: its mean over the last
    // quarter of the travel is the sharp measure.
    let late: Vec<f64> = shapes
        .samples(0)
        .iter()
        .filter(|s| s.snapshot.centroid.x - x0 >= 0.75 * travel)
        .map(|s| s.snapshot.area_error)
        .collect();
    let area_error_mean = late.iter().sum::<f64>() / late.len().max(1) as f64;
    write_series(&out.join("series.csv"), shapes.samples(0), x0);
    write_svg(&out.join("parachute.svg"), &snapshots, &scene);
    let stats = sim.barrier_stats();
    let seconds = wall_clock.elapsed().as_secs_f64();
    let summary = serde_json::json!({
        "travel": travel,
        "time": sim.time(),
        "steps": steps,
        "centroid_y": last.centroid.y,
        "centerline": centerline,
        "offset_final": last.centroid.y - centerline,
        "offset_initial": scene.offset,
        "orientation_deg": scene.orientation_rad.to_degrees(),
        "symmetry_error": last.symmetry_error,
        "rear_concavity": last.rear_concavity,
        "front_concavity": last.front_concavity,
        "shape": last.shape.name(),
        "parachute_established_at_travel": established,
        "parachute_fraction_per_40um": parachute_fraction,
        "rear_concavity_plateau": plateau,
        "cell_velocity": last.velocity.x,
        "length": last.extent_x,
        "width": last.extent_y,
        "area_error": last.area_error,
        "area_error_mean_last_quarter": area_error_mean,
        // The end value of the area is this time average: the travel window it covers (um).
        "area_error_mean_window": [0.75 * travel, travel],
        "cytosol_particles": sim.cells()[0].cytosol_count(),
        "cytosol_depletion_length": scene.cytosol_depletion_length,
        "perimeter_error": last.perimeter_error,
        "cytosol_lost": cytosol_lost,
        "plasma_inside": plasma_inside,
        "barrier_bounces": stats.bounces,
        "barrier_leaks": stats.leaks,
        "substeps": sim.cells()[0].substeps(),
        "viscosity_ratio": scene.viscosity_ratio,
        "mean_velocity": scene.mean_velocity,
        "body_force": scene.body_force(),
        "lost_particles": sim.lost_particles(),
        "wall_seconds": seconds,
        "setup_seconds": setup_seconds,
        "travel_seconds": travel_seconds,
        "snapshots": snapshots.iter().map(|s| s.1.display().to_string()).collect::<Vec<_>>(),
        "figure": out.join("parachute.svg").display().to_string(),
        "timings": timings.iter().map(|(s, f)| (s.name().to_string(), *f)).collect::<std::collections::BTreeMap<_, _>>(),
    });
    if json {
        println!("{summary}");
    } else {
        println!(
            "RBC in a {} x {} um channel at U = {} mm/s, offset {} um, viscosity ratio {}:",
            scene.length, scene.height, scene.mean_velocity, scene.offset, scene.viscosity_ratio
        );
        println!(
            "  travelled {travel:.1} um in {:.1} ms ({steps} steps, {seconds:.1} s wall)",
            sim.time()
        );
        println!(
            "  final shape {} (rear concavity {:.2} um, front {:.2} um), established at {}",
            last.shape.name(),
            last.rear_concavity,
            last.front_concavity,
            established.map_or("—".to_string(), |t| format!("{t:.1} um of travel"))
        );
        println!(
            "  share of samples classified parachute per 40 um of travel: {}",
            parachute_fraction
                .iter()
                .map(|f| format!("{f:.2}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        println!(
            "  centroid {:.2} um from the centerline (started at {}), symmetry error {:.3} um",
            last.centroid.y - centerline,
            scene.offset,
            last.symmetry_error
        );
        println!(
            "  area error {:+.2} %, perimeter error {:+.2} %, cytosol lost {cytosol_lost}, plasma inside {plasma_inside}",
            100.0 * last.area_error,
            100.0 * last.perimeter_error
        );
        println!(
            "  mean area error over the last quarter of the travel {:+.2} % (cytosol {} particles, fill depletion length {} um)",
            100.0 * area_error_mean,
            sim.cells()[0].cytosol_count(),
            scene.cytosol_depletion_length
        );
        println!("  figure and data in {}", out.display());
    }
}

fn write_beads(path: &std::path::Path, beads: &[Vector]) {
    let mut s = String::from("x,y\n");
    for b in beads {
        s += &format!("{},{}\n", b.x, b.y);
    }
    std::fs::write(path, s).unwrap_or_else(|e| fail(format!("{}: {e}", path.display())));
}

fn write_series(path: &std::path::Path, series: &[ShapeSample], x0: f64) {
    let mut f = std::fs::File::create(path).unwrap_or_else(|e| fail(e));
    let _ = writeln!(
        f,
        "time_ms,travel_um,centroid_y_um,velocity_mm_s,area_error,perimeter_error,extent_x_um,extent_y_um,inclination_rad,symmetry_error_um,rear_concavity_um,front_concavity_um,shape"
    );
    for ShapeSample {
        time: t,
        snapshot: s,
    } in series
    {
        let _ = writeln!(
            f,
            "{t},{},{},{},{},{},{},{},{},{},{},{},{}",
            s.centroid.x - x0,
            s.centroid.y,
            s.velocity.x,
            s.area_error,
            s.perimeter_error,
            s.extent_x,
            s.extent_y,
            s.inclination_rad,
            s.symmetry_error,
            s.rear_concavity,
            s.front_concavity,
            s.shape.name()
        );
    }
}

/// The shapes along the channel: each snapshot drawn at its own travel, spread out along x so
/// they do not overlap (the paper's Figures 3 and 4).
fn write_svg(
    path: &std::path::Path,
    snaps: &[(f64, std::path::PathBuf, Vec<Vector>)],
    scene: &ChannelCell,
) {
    let scale = 12.0; // px per um
    let gap = 11.0; // um between drawn shapes
    let title = format!(
        "RBC in a {} um channel, U = {} mm/s, offset {} um: shape at each travel (flow to the right)",
        scene.height, scene.mean_velocity, scene.offset
    );
    // Wide enough for the title too (about 8 px a character).
    let width = ((snaps.len() as f64 * gap + 4.0) * scale).max(8.0 * title.len() as f64 + 20.0);
    let h = scene.height;
    let t = scene.wall_thickness;
    let height_px = (h + 2.0) * scale + 60.0;
    let y_px = |y: f64| (30.0 + (h + t - y + 1.0) * scale).round() as i32;
    let size = (width.ceil() as u32, height_px.ceil() as u32);
    let w = size.0 as i32;
    let fill = RGBColor(0xd6, 0x27, 0x28).mix(0.35).filled();
    let stroke = RGBColor(0x8b, 0x00, 0x00).stroke_width(2);
    common::write_svg(path, size, |root| {
        root.draw(&Text::new(title, (10, 6), ("sans-serif", 16)))?;
        for y in [t, t + h] {
            root.draw(&PathElement::new(
                vec![(0, y_px(y)), (w, y_px(y))],
                BLACK.stroke_width(2),
            ))?;
        }
        root.draw(&DashedPathElement::new(
            vec![(0, y_px(t + 0.5 * h)), (w, y_px(t + 0.5 * h))],
            4,
            4,
            RGBColor(0x80, 0x80, 0x80),
        ))?;
        let label = text_style(14.0, HPos::Center, VPos::Bottom);
        for (k, (travel, _, beads)) in snaps.iter().enumerate() {
            let cx = beads.iter().map(|b| b.x).sum::<f64>() / beads.len() as f64;
            let ox = (2.0 + gap * (k as f64 + 0.5)) * scale;
            let ring: Vec<(i32, i32)> = beads
                .iter()
                .map(|b| ((ox + (b.x - cx) * scale).round() as i32, y_px(b.y)))
                .collect();
            root.draw(&Polygon::new(ring.clone(), fill))?;
            let mut outline = ring.clone();
            outline.push(ring[0]);
            root.draw(&PathElement::new(outline, stroke))?;
            root.draw(&Text::new(
                format!("{travel:.0} um"),
                (ox.round() as i32, (height_px - 8.0) as i32),
                label.clone(),
            ))?;
        }
        Ok(())
    });
}

#[cfg(test)]
mod tests {
    use super::Args;
    use crate::common::{assert_refused, test_parse};
    use clap::CommandFactory;
    use dpd_rbc::presets::ChannelCell;

    fn parse(argv: &[&str]) -> clap::error::Result<Args> {
        test_parse("out/parachute", argv)
    }

    #[test]
    fn flags_are_consistent() {
        Args::command().debug_assert();
    }

    #[test]
    fn defaults_are_the_presets() {
        let a = parse(&[]).unwrap();
        let d = ChannelCell::default();
        assert_eq!(
            (a.offset, a.mean_velocity, a.viscosity_ratio, a.dt, a.seed),
            (d.offset, d.mean_velocity, d.viscosity_ratio, d.dt, d.seed)
        );
        assert_eq!((a.travel, a.substeps), (None, None));
        assert_eq!((a.clearance, a.snapshot_every), (0.3, 5.0));
        assert_eq!(a.depletion_length, d.cytosol_depletion_length);
        assert_eq!(
            a.depletion_length,
            dpd_rbc::defaults::CYTOSOL_DEPLETION_LENGTH
        );
        assert_refused(parse(&["--depletion-length", "-0.1"]), "--depletion-length");
    }

    #[test]
    fn runs_that_cannot_end_and_bad_values_are_refused() {
        assert_refused(parse(&["--mean-velocity", "0"]), "--mean-velocity");
        assert_refused(parse(&["--mean-velocity", "-1"]), "--mean-velocity");
        assert_refused(parse(&["--travel", "0"]), "--travel");
        assert_refused(parse(&["--snapshot-every", "0"]), "--snapshot-every");
        assert_refused(parse(&["--substeps", "0"]), "--substeps");
        assert_refused(parse(&["--viscosity-ratio", "0"]), "--viscosity-ratio");
        assert_refused(parse(&["--dt", "0"]), "--dt");
        assert_refused(parse(&["--offset", "inf"]), "--offset");
        assert!(parse(&["--offset", "-1.0"]).is_ok());
    }
}
