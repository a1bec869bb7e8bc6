//! Optical-tweezer stretching of the paper's red cell: two groups of beads at the ends of its
//! long axis are pulled apart with equal and opposite forces `+-F` in plasma at rest, and the
//! axial and transverse diameters are measured against `F` (the experiment of Mills et al.,
//! Mech. Chem. Biosyst. 1, 169 (2004), in 2-D).
//!
//! ```text
//! cargo run --release --example stretch -- [--forces 0,25,50,100,200,400] [--group 4]
//!     [--equilibrate 1500] [--steps 3000] [--seed 1] [--threads N] [--out DIR] [--json]
//! ```
//!
//! Forces are totals per group in `kT / r_c` (4.1 fN at kT = 4.1e-21 J, r_c = 1 um), each
//! shared equally by the group's `--group` beads; the pull is an
//! [`ExternalForce`](dpd_rbc::forces::ExternalForce) changed between steps, so one simulation
//! runs the whole force ramp. Writes `stretch.csv` (force, axial and transverse diameter with
//! their standard errors) and `stretch.svg` under DIR (default `out/stretch/`).

mod common;

use clap::Parser;
use common::{Common, Series, chart, fail, finite};
use dpd_rbc::defaults;
use dpd_rbc::forces::ExternalForce;
use dpd_rbc::observe::BlockAverage;
use dpd_rbc::prelude::*;
use dpd_rbc::presets::{deflated_shape, fluids};

/// Plasma at rest around the cell: a periodic box this large (`r_c`) keeps the stretched cell
/// (up to about 12 r_c) well away from its images.
const BOX: (f64, f64) = (28.0, 16.0);

/// Optical-tweezer stretching of the paper's cell: two groups of beads at the ends of its long
/// axis pulled apart with +-F in plasma at rest.
#[derive(Parser, Debug)]
#[command(name = "stretch")]
struct Args {
    /// The force ramp: total force per group, comma-separated (kT / r_c)
    // Hyphen values: a list such as `-5,5` is a value, not a flag.
    #[arg(long, value_name = "F1,F2,..", value_delimiter = ',', allow_hyphen_values = true,
          default_value = "0,25,50,100,200,400", value_parser = finite)]
    forces: Vec<f64>,
    /// Beads per group, 1 to half the ring's beads
    #[arg(long, value_name = "N", default_value_t = 4, value_parser = group)]
    group: usize,
    /// Steps at each force before sampling
    #[arg(long, value_name = "STEPS", default_value_t = 1500)]
    equilibrate: u64,
    /// Sampled steps at each force (the diameters every 10), >= 10
    #[arg(long, value_name = "STEPS", default_value_t = 3000, value_parser = sampled_steps)]
    steps: u64,
    /// Random seed
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    common: Common,
}

/// A group size: at least one bead, and the two groups (the ends of the ring) must not share
/// beads.
fn group(s: &str) -> Result<usize, String> {
    let n = common::count(s, 1)?;
    if n <= defaults::BEADS / 2 {
        Ok(n)
    } else {
        Err(format!(
            "must be at most {} (half the ring's {} beads)",
            defaults::BEADS / 2,
            defaults::BEADS
        ))
    }
}

/// Sampled steps: at least one sample of the diameters (every 10 steps).
fn sampled_steps(s: &str) -> Result<u64, String> {
    let n = common::steps(s)?;
    if n >= 10 {
        Ok(n)
    } else {
        Err("must be >= 10 (the diameters are sampled every 10 steps)".into())
    }
}

/// Diameters of a bead ring along x (axial) and y (transverse), `r_c`.
fn diameters(beads: &[Vector]) -> (f64, f64) {
    let (lo, hi) = beads.iter().fold(
        (
            Vector::splat(f64::INFINITY),
            Vector::splat(f64::NEG_INFINITY),
        ),
        |(lo, hi), b| (lo.min(*b), hi.max(*b)),
    );
    (hi.x - lo.x, hi.y - lo.y)
}

fn main() {
    let args: Args = common::parse("out/stretch");
    let Args {
        forces,
        group,
        equilibrate,
        steps,
        seed,
        ..
    } = args;
    let json = args.common.json;
    args.common.apply_threads();
    let out = args.common.out_dir();

    let run = || -> dpd_rbc::Result<Vec<(f64, BlockAverage, BlockAverage)>> {
        let (species, s, m) = fluids(
            defaults::REPULSION_A,
            defaults::PLASMA_GAMMA,
            defaults::VISCOSITY_RATIO,
            None,
        )?;
        let shape = deflated_shape(defaults::REDUCED_AREA, defaults::BEADS)?;
        let centre = Vector::new(0.5 * BOX.0, 0.5 * BOX.1);
        let mut sim = Simulation::builder()
            .domain(Domain::periodic(BOX.0, BOX.1)?)
            .species(species)
            .interactions(m)
            .fill(s.plasma, defaults::PLASMA_DENSITY)
            .cell(
                CellConfig::new(shape, centre, s.membrane)
                    .with_cytosol(s.cytosol, defaults::PLASMA_DENSITY),
            )
            .force(ExternalForce::new())
            .seed(seed)
            .build()?;
        // The groups: the beads farthest along -x and +x of the cell's long axis.
        let beads = sim.cell_beads(0).unwrap_or_default();
        let ids = sim.cells()[0].beads().to_vec();
        let mut order: Vec<usize> = (0..beads.len()).collect();
        order.sort_by(|&a, &b| beads[a].x.total_cmp(&beads[b].x));
        let left: Vec<ParticleId> = order[..group].iter().map(|&k| ids[k]).collect();
        let right: Vec<ParticleId> = order[order.len() - group..]
            .iter()
            .map(|&k| ids[k])
            .collect();
        let mut rows = Vec::new();
        for &f in &forces {
            let pull = sim
                .force_mut::<ExternalForce>()
                .expect("the builder was given the pull");
            pull.set_group("left", left.clone(), Vector::new(-f, 0.0))?;
            pull.set_group("right", right.clone(), Vector::new(f, 0.0))?;
            sim.run(equilibrate)?;
            let (mut axial, mut transverse) = (BlockAverage::new(), BlockAverage::new());
            for _ in 0..steps / 10 {
                sim.run(10)?;
                let (a, t) = diameters(&sim.cell_beads(0).unwrap_or_default());
                axial.push(a);
                transverse.push(t);
            }
            if sim.barrier_stats().leaks > 0 {
                return Err(dpd_rbc::Error::invalid(
                    "barrier",
                    sim.barrier_stats().leaks,
                    "fluid leaked through the membrane",
                ));
            }
            rows.push((f, axial, transverse));
        }
        Ok(rows)
    };
    let rows = run().unwrap_or_else(|e| fail(e));

    let blocks = 10;
    let axial: Vec<f64> = rows.iter().map(|r| r.1.mean()).collect();
    let transverse: Vec<f64> = rows.iter().map(|r| r.2.mean()).collect();
    let axial_err: Vec<f64> = rows.iter().map(|r| r.1.standard_error(blocks)).collect();
    let transverse_err: Vec<f64> = rows.iter().map(|r| r.2.standard_error(blocks)).collect();
    // The small-force response: the slope of the first two non-zero forces' secant from F = 0.
    let slope = |d: &[f64]| (d.len() > 1).then(|| (d[1] - d[0]) / (forces[1] - forces[0]));
    let linearity = (forces.len() > 2).then(|| {
        let predicted = axial[0] + slope(&axial).unwrap_or(0.0) * (forces[2] - forces[0]);
        (axial[2] - axial[0]) / (predicted - axial[0])
    });

    let mut csv = String::from("force,axial,axial_err,transverse,transverse_err\n");
    for k in 0..rows.len() {
        csv += &format!(
            "{},{},{},{},{}\n",
            forces[k], axial[k], axial_err[k], transverse[k], transverse_err[k]
        );
    }
    std::fs::write(out.join("stretch.csv"), csv).unwrap_or_else(|e| fail(e));
    let a: Vec<(f64, f64)> = forces.iter().copied().zip(axial.iter().copied()).collect();
    let t: Vec<(f64, f64)> = forces
        .iter()
        .copied()
        .zip(transverse.iter().copied())
        .collect();
    chart(
        &out.join("stretch.svg"),
        "Stretching the red cell (2-D)",
        "force per group F (kT / r_c)",
        "diameter (r_c = 1 um)",
        &[
            Series {
                name: "axial",
                points: &a,
                line: true,
            },
            Series {
                name: "transverse",
                points: &t,
                line: true,
            },
        ],
    );

    if json {
        let summary = serde_json::json!({
            "forces": forces,
            "axial": axial,
            "axial_err": axial_err,
            "transverse": transverse,
            "transverse_err": transverse_err,
            "axial_slope": slope(&axial),
            "transverse_slope": slope(&transverse),
            "linearity": linearity,
            "group": group,
            "csv": out.join("stretch.csv"),
            "svg": out.join("stretch.svg"),
        });
        println!("{summary}");
    } else {
        println!("stretching the paper's cell, {group} beads per group, plasma at rest");
        println!("   F (kT/r_c)   axial (um)        transverse (um)");
        for k in 0..rows.len() {
            println!(
                "   {:>9.1}   {:.3} +- {:.3}   {:.3} +- {:.3}",
                forces[k], axial[k], axial_err[k], transverse[k], transverse_err[k]
            );
        }
        if let (Some(s), Some(l)) = (slope(&axial), linearity) {
            println!(
                "small-force axial compliance {s:.4} r_c per kT/r_c; at the third force the \
                 extension is {l:.2} of the linear prediction"
            );
        }
        println!("wrote {}", out.display());
    }
}

#[cfg(test)]
mod tests {
    use super::Args;
    use crate::common::{assert_refused, test_parse};
    use clap::CommandFactory;

    fn parse(argv: &[&str]) -> clap::error::Result<Args> {
        test_parse("out/stretch", argv)
    }

    #[test]
    fn flags_are_consistent() {
        Args::command().debug_assert();
    }

    #[test]
    fn defaults_and_refusals() {
        let a = parse(&[]).unwrap();
        assert_eq!(a.forces, [0.0, 25.0, 50.0, 100.0, 200.0, 400.0]);
        assert_eq!(
            (a.group, a.equilibrate, a.steps, a.seed),
            (4, 1500, 3000, 1)
        );
        assert_refused(parse(&["--forces", "0,inf"]), "--forces");
        assert_refused(parse(&["--group", "0"]), "--group");
        assert_refused(parse(&["--group", "41"]), "--group");
        assert_refused(parse(&["--steps", "5"]), "--steps");
        assert_eq!(parse(&["--forces", "-5,5"]).unwrap().forces, [-5.0, 5.0]);
    }
}
