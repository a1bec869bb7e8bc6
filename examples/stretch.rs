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

use common::legacy::{Args, Series, fail, svg_plot};
use dpd_rbc::forces::ExternalForce;
use dpd_rbc::observe::BlockAverage;
use dpd_rbc::prelude::*;
use dpd_rbc::presets::{deflated_shape, fluids};

/// Plasma at rest around the cell: a periodic box this large (`r_c`) keeps the stretched cell
/// (up to about 12 r_c) well away from its images.
const BOX: (f64, f64) = (28.0, 16.0);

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
    let args = Args::parse(&["json"]);
    let forces: Vec<f64> = args
        .get::<String>("forces", "0,25,50,100,200,400".into())
        .split(',')
        .map(|f| {
            f.trim()
                .parse()
                .unwrap_or_else(|_| fail(format!("--forces: `{f}` is not a number")))
        })
        .collect();
    let group: usize = args.get("group", 4);
    let equilibrate: u64 = args.get("equilibrate", 1500);
    let steps: u64 = args.get("steps", 3000);
    let seed: u64 = args.get("seed", 1);
    let json = args.flag("json");
    args.apply_threads();
    let out = args.out_dir("stretch");
    args.reject_unknown();
    if forces.iter().any(|f| !f.is_finite()) || group == 0 || steps == 0 {
        fail("--forces must be finite, --group and --steps at least 1");
    }

    let run = || -> dpd_rbc::Result<Vec<(f64, BlockAverage, BlockAverage)>> {
        let (species, s, m) = fluids(25.0, 45.0, 5.0, None)?;
        let shape = deflated_shape(0.65, 80)?;
        let centre = Vector::new(0.5 * BOX.0, 0.5 * BOX.1);
        let mut sim = Simulation::builder()
            .domain(Domain::periodic(BOX.0, BOX.1)?)
            .species(species)
            .interactions(m)
            .fill(s.plasma, 6.0)
            .cell(CellConfig::new(shape, centre, s.membrane).with_cytosol(s.cytosol, 6.0))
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

    std::fs::create_dir_all(&out).unwrap_or_else(|e| fail(e));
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
    svg_plot(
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
