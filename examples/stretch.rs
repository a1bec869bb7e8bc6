//! Optical-tweezer stretching of the paper's red cell: two groups of beads at the ends of its
//! long axis are pulled apart with equal and opposite forces `+-F` in plasma at rest, and the
//! axial and transverse diameters are measured against `F` (the experiment of Mills et al.,
//! Mech. Chem. Biosyst. 1, 169 (2004), in 2-D).
//!
//! ```text
//! cargo run --release --example stretch -- [--forces 0,2,4,6,8,16,32,64] [--group 4]
//!     [--warmup 3000] [--equilibrate 1500] [--steps 4000] [--linear-up-to 8] [--seed 1]
//!     [--threads N] [--out DIR] [--json]
//! ```
//!
//! Forces are totals per group in `kT / r_c` (4.1 fN at kT = 4.1e-21 J, r_c = 1 um), each
//! shared equally by the group's `--group` beads; the pull is an
//! [`ExternalForce`](dpd_rbc::forces::ExternalForce) changed between steps, so one simulation
//! runs the whole force ramp. The small-force response is a least-squares line through the
//! points with `F <= --linear-up-to`, weighted by their standard errors; `chi2_per_dof` near 1
//! says the response there is linear within the thermal noise. Writes `stretch.csv` (force,
//! axial and transverse diameter with their standard errors) and `stretch.svg` under DIR
//! (default `out/stretch/`).

mod common;

use common::{Args, Series, fail, svg_plot};
use dpd_rbc::forces::ExternalForce;
use dpd_rbc::observe::BlockAverage;
use dpd_rbc::prelude::*;
use dpd_rbc::presets::{deflated_shape, fluids};

/// Plasma at rest around the cell: a periodic box this large (`r_c`) keeps the stretched cell
/// (up to about 12 r_c) well away from its images.
const BOX: (f64, f64) = (28.0, 16.0);

/// Diameters of a bead ring (`r_c`) along the line from the centroid of the beads `left` to
/// that of `right` (axial: the pulling direction in the cell's own frame, which turns with the
/// cell) and across it (transverse). `left`, `right`: ring indices.
fn diameters(beads: &[Vector], left: &[usize], right: &[usize]) -> (f64, f64) {
    let centroid = |g: &[usize]| g.iter().map(|&k| beads[k]).sum::<Vector>() / g.len() as f64;
    let u = (centroid(right) - centroid(left)).normalize_or(Vector::X);
    let n = Vector::new(-u.y, u.x);
    let extent = |e: Vector| {
        let (lo, hi) = beads
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), b| {
                (lo.min(b.dot(e)), hi.max(b.dot(e)))
            });
        hi - lo
    };
    (extent(u), extent(n))
}

fn main() {
    let args = Args::parse(&["json"]);
    let forces: Vec<f64> = args
        .get::<String>("forces", "0,2,4,6,8,16,32,64".into())
        .split(',')
        .map(|f| {
            f.trim()
                .parse()
                .unwrap_or_else(|_| fail(format!("--forces: `{f}` is not a number")))
        })
        .collect();
    let group: usize = args.get("group", 4);
    let warmup: u64 = args.get("warmup", 3000);
    let equilibrate: u64 = args.get("equilibrate", 1500);
    let steps: u64 = args.get("steps", 4000);
    let linear_up_to: f64 = args.get("linear-up-to", 8.0);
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
        let left_ring: Vec<usize> = order[..group].to_vec();
        let right_ring: Vec<usize> = order[order.len() - group..].to_vec();
        let left: Vec<ParticleId> = left_ring.iter().map(|&k| ids[k]).collect();
        let right: Vec<ParticleId> = right_ring.iter().map(|&k| ids[k]).collect();
        sim.run(warmup)?;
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
                let beads = sim.cell_beads(0).unwrap_or_default();
                let (a, t) = diameters(&beads, &left_ring, &right_ring);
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
    // The small-force response: a weighted least-squares line through the points with
    // F <= linear_up_to (weights 1 / se^2), and its chi^2 per degree of freedom.
    let fit = |d: &[f64], e: &[f64]| -> Option<(f64, f64, f64)> {
        let pts: Vec<(f64, f64, f64)> = (0..forces.len())
            .filter(|&k| forces[k] <= linear_up_to)
            .map(|k| (forces[k], d[k], 1.0 / e[k].max(1e-9).powi(2)))
            .collect();
        if pts.len() < 3 {
            return None;
        }
        let (sw, sx, sy, sxx, sxy) = pts.iter().fold((0.0, 0.0, 0.0, 0.0, 0.0), |a, &(x, y, w)| {
            (
                a.0 + w,
                a.1 + w * x,
                a.2 + w * y,
                a.3 + w * x * x,
                a.4 + w * x * y,
            )
        });
        let slope = (sw * sxy - sx * sy) / (sw * sxx - sx * sx);
        let intercept = (sy - slope * sx) / sw;
        let chi2: f64 = pts
            .iter()
            .map(|&(x, y, w)| w * (y - intercept - slope * x).powi(2))
            .sum();
        Some((slope, intercept, chi2 / (pts.len() - 2) as f64))
    };
    let axial_fit = fit(&axial, &axial_err);
    let transverse_fit = fit(&transverse, &transverse_err);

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
            "linear_up_to": linear_up_to,
            "axial_fit": axial_fit.map(|(s, i, c)| serde_json::json!({"slope": s, "intercept": i, "chi2_per_dof": c})),
            "transverse_fit": transverse_fit.map(|(s, i, c)| serde_json::json!({"slope": s, "intercept": i, "chi2_per_dof": c})),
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
        if let (Some((sa, _, ca)), Some((st, _, ct))) = (axial_fit, transverse_fit) {
            println!(
                "up to F = {linear_up_to}: axial {sa:.4} r_c per kT/r_c (chi2/dof {ca:.2}), \
                 transverse {st:.4} (chi2/dof {ct:.2})"
            );
        }
        println!("wrote {}", out.display());
    }
}
