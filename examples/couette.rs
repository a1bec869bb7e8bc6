//! Plane Couette flow of the paper's plasma between walls moving at `-U` and `+U`: a linear
//! profile whose slope is compared with the no-slip value `2 U / H`, and the apparent slip.
//!
//! ```text
//! cargo run --release --example couette -- [--height H] [--length L] [--wall-speed U]
//!     [--density RHO] [--a A] [--gamma G] [--thickness T] [--dt DT] [--equilibrate STEPS]
//!     [--steps STEPS] [--seed S] [--threads N] [--out DIR] [--json]
//! ```
//!
//! Writes `profile.csv` (`y,ux,density`) and `profile.svg` (profile against the line fit and the
//! no-slip line) under DIR (default `out/couette/`).

mod common;

use common::legacy::{Args, Series, fail, svg_plot};
use dpd_rbc::observe::{ChannelProfile, Schedule, ShearStressProfile, WallShearStress};
use dpd_rbc::prelude::*;

fn main() {
    let args = Args::parse(&["json"]);
    args.apply_threads();
    let height: f64 = args.get("height", 10.0);
    let length: f64 = args.get("length", 20.0);
    let u: f64 = args.get("wall-speed", 1.0);
    let density: f64 = args.get("density", 6.0);
    let a: f64 = args.get("a", 25.0);
    let gamma: f64 = args.get("gamma", 45.0);
    let thickness: f64 = args.get("thickness", 1.0);
    let dt: f64 = args.get("dt", 0.01);
    let equilibrate: u64 = args.get("equilibrate", 3000);
    let steps: u64 = args.get("steps", 6000);
    let seed: u64 = args.get("seed", 1);
    let json = args.flag("json");
    let out = args.out_dir("couette");
    args.reject_unknown();

    let mut species = SpeciesTable::new();
    let fluid = species.add(Species::new("plasma"));
    let wall = species.add(Species::frozen("wall"));
    let p = PairParams::new(a, gamma);
    let (y0, y1) = (thickness, thickness + height);
    let mut sim = Simulation::builder()
        .domain(Domain::channel(length, height + 2.0 * thickness).unwrap_or_else(|e| fail(e)))
        .species(species)
        .interactions(
            InteractionMatrix::new()
                .with(fluid, fluid, p)
                .with(fluid, wall, p)
                .with(wall, wall, p),
        )
        .fill(fluid, density)
        .walls(
            Walls::new(wall)
                .with_thickness(thickness)
                .with_velocities(-u, u),
        )
        .initial_flow(InitialFlow::Couette {
            lower_velocity: -u,
            upper_velocity: u,
            y_lower: y0,
            y_upper: y1,
        })
        .dt(dt)
        .seed(seed)
        .build()
        .unwrap_or_else(|e| fail(e));
    sim.run(equilibrate).unwrap_or_else(|e| fail(e));
    // From the first production step: the wall drag every step, the profiles every fifth.
    let first = sim.step_count() + 1;
    let every = |k: u64| {
        Schedule::every(k)
            .unwrap_or_else(|e| fail(e))
            .starting_at(first)
    };
    let mut profile = ChannelProfile::new(fluid, y0, y1, length, 4.0)
        .unwrap_or_else(|e| fail(e))
        .with_schedule(every(5));
    let mut stress = ShearStressProfile::new(y0, y1, length, 4.0)
        .unwrap_or_else(|e| fail(e))
        .with_schedule(every(5));
    let mut wall_stress = WallShearStress::new().with_schedule(every(1));
    sim.run_with(steps, &mut [&mut wall_stress, &mut profile, &mut stress])
        .unwrap_or_else(|e| fail(e));
    // tau_xy is uniform in Couette flow: the channel mean of the profile and the walls' drag
    // (lower wall dragged to +x, upper to -x) measure it twice.
    let tau_profile = stress.mean(y0, y1);
    let tau_walls = wall_stress.shear_stress();
    // The bulk line (one r_c away from each wall), where the fluid has its full set of partners.
    let fit = profile
        .fit_line(y0 + 1.0, y1 - 1.0)
        .unwrap_or_else(|e| fail(e));
    let no_slip = 2.0 * u / height;
    // Apparent slip: distance beyond each interface at which the bulk line reaches the wall speed.
    let slip_lower = y0 - fit.position_of(-u);
    let slip_upper = fit.position_of(u) - y1;
    let bins = profile.bins();
    let mut text = String::from("y,ux,density,shear_stress\n");
    for (b, s) in bins.iter().zip(stress.bins()) {
        text += &format!("{},{},{},{}\n", b.y, b.ux, b.density, s.total);
    }
    let csv = out.join("profile.csv");
    std::fs::write(&csv, text).unwrap_or_else(|e| fail(e));
    let measured: Vec<(f64, f64)> = bins.iter().map(|b| (b.y, b.ux)).collect();
    let line: Vec<(f64, f64)> = [y0, y1].iter().map(|&y| (y, fit.at(y))).collect();
    let ideal: Vec<(f64, f64)> = [y0, y1]
        .iter()
        .map(|&y| (y, -u + no_slip * (y - y0)))
        .collect();
    svg_plot(
        &out.join("profile.svg"),
        &format!("Couette flow, H = {height}, walls at -{u} and +{u}"),
        "y (r_c)",
        "u_x (r_c / t_DPD)",
        &[
            Series {
                name: "measured",
                points: &measured,
                line: false,
            },
            Series {
                name: "bulk line fit",
                points: &line,
                line: true,
            },
            Series {
                name: "no slip",
                points: &ideal,
                line: true,
            },
        ],
    );
    let summary = serde_json::json!({
        "slope": fit.slope,
        "slope_no_slip": no_slip,
        "slope_ratio": fit.slope / no_slip,
        "fit_r2": fit.r2,
        "slip_length_lower": slip_lower,
        "slip_length_upper": slip_upper,
        "shear_stress": tau_profile,
        "wall_shear_stress": tau_walls,
        "viscosity": tau_walls / fit.slope,
        "viscosity_from_profile": tau_profile / fit.slope,
        "lost_particles": sim.lost_particles(),
        "particles_outside_channel": sim.particles_outside_channel(),
        "profile_csv": csv.display().to_string(),
    });
    if json {
        println!("{summary}");
    } else {
        println!("Couette flow, H = {height}, L = {length}, walls at -{u} and +{u}:");
        println!(
            "  bulk shear rate {:.4} (no-slip {no_slip:.4}, ratio {:.3}), R^2 {:.5}",
            fit.slope,
            fit.slope / no_slip,
            fit.r2
        );
        println!(
            "  shear stress {tau_profile:.4} (profile) / {tau_walls:.4} (wall drag): viscosity \
             {:.4} / {:.4}",
            tau_profile / fit.slope,
            tau_walls / fit.slope
        );
        println!(
            "  apparent slip {slip_lower:.3} / {slip_upper:.3} r_c; profile in {}",
            csv.display()
        );
    }
}
