//! Plane Couette flow of the paper's plasma between walls moving at `-U` and `+U`: a linear
//! profile whose slope is compared with the no-slip value `2 U / H`, and the apparent slip.
//!
//! ```text
//! cargo run --release --example couette -- [--height H] [--length L] [--wall-speed U]
//!     [--density RHO] [--a A] [--gamma G] [--thickness T] [--dt DT] [--equilibrate STEPS]
//!     [--steps STEPS] [--seed S] [--geometry] [--threads N] [--out DIR] [--json]
//! ```
//!
//! Writes `profile.csv` (`y,ux,density`) and `profile.svg` (profile against the line fit and the
//! no-slip line) under DIR (default `out/couette/`).

mod common;

use clap::Parser;
use common::{Common, Series, chart, fail, finite, non_negative, positive, steps};
use dpd_rbc::defaults;
use dpd_rbc::distributed::Processes;
use dpd_rbc::observe::{ChannelProfile, Schedule, ShearStressProfile, WallShearStress};
use dpd_rbc::prelude::*;

/// Plane Couette flow of the paper's plasma between walls moving at -U and +U: the profile's
/// slope against the no-slip 2 U / H, the apparent slip and the viscosity.
#[derive(Parser, Debug)]
#[command(name = "couette")]
struct Args {
    /// Fluid height H between the walls (r_c)
    #[arg(long, value_name = "H", default_value_t = 10.0, value_parser = positive)]
    height: f64,
    /// Channel length L, periodic (r_c)
    #[arg(long, value_name = "L", default_value_t = 20.0, value_parser = positive)]
    length: f64,
    /// Wall speed U: the lower wall moves at -U, the upper at +U (r_c / t_DPD)
    #[arg(long, value_name = "U", default_value_t = 1.0, value_parser = finite)]
    wall_speed: f64,
    /// Number density of fluid and walls (r_c^-2)
    #[arg(long, value_name = "RHO", default_value_t = defaults::PLASMA_DENSITY, value_parser = positive)]
    density: f64,
    /// Conservative repulsion a (kT / r_c)
    #[arg(long, value_name = "A", default_value_t = defaults::REPULSION_A, value_parser = finite)]
    a: f64,
    /// Dissipation gamma (kT t_DPD / r_c^2)
    #[arg(long, value_name = "G", default_value_t = defaults::PLASMA_GAMMA, value_parser = non_negative)]
    gamma: f64,
    /// Wall thickness (r_c)
    #[arg(long, value_name = "T", default_value_t = defaults::WALL_THICKNESS, value_parser = positive)]
    thickness: f64,
    /// Time step (t_DPD)
    #[arg(long, value_name = "DT", default_value_t = defaults::DT, value_parser = positive)]
    dt: f64,
    /// Steps before sampling
    #[arg(long, value_name = "STEPS", default_value_t = 3000)]
    equilibrate: u64,
    /// Sampled steps, >= 1
    #[arg(long, value_name = "STEPS", default_value_t = 6000, value_parser = steps)]
    steps: u64,
    /// Random seed
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
    /// The channel from walls of any shape: two half-planes translating at -U and +U
    #[arg(long)]
    geometry: bool,
    #[command(flatten)]
    common: Common,
}

fn main() {
    let args: Args = common::parse("out/couette");
    args.common.apply_threads();
    let Args {
        height,
        length,
        wall_speed: u,
        density,
        a,
        gamma,
        thickness,
        dt,
        equilibrate,
        steps,
        seed,
        geometry,
        ..
    } = args;
    let json = args.common.json;
    let out = args.common.out_dir();

    let mut species = SpeciesTable::new();
    let fluid = species.add(Species::new("plasma"));
    let wall = species.add(Species::frozen("wall"));
    let p = PairParams::new(a, gamma);
    let (y0, y1) = (thickness, thickness + height);
    let builder = Simulation::builder()
        .domain(Domain::channel(length, height + 2.0 * thickness).unwrap_or_else(|e| fail(e)))
        .species(species)
        .interactions(
            InteractionMatrix::new()
                .with(fluid, fluid, p)
                .with(fluid, wall, p)
                .with(wall, wall, p),
        )
        .fill(fluid, density);
    let builder = if geometry {
        builder.geometry(dpd_rbc::geometry::GeometryWalls::flat_channel(
            wall,
            height + 2.0 * thickness,
            thickness,
            -u,
            u,
        ))
    } else {
        builder.walls(
            Walls::new(wall)
                .with_thickness(thickness)
                .with_velocities(-u, u),
        )
    };
    let mut processes = Processes::from_environment().unwrap_or_else(|e| fail(e));
    let sim = builder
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
    // Under `mpirun` (with the `mpi` feature) the run is decomposed; rank 0 reports.
    let mut sim = processes.run(sim).unwrap_or_else(|e| fail(e));
    sim.run(equilibrate).unwrap_or_else(|e| fail(e));
    // From the first production step: the wall drag every step, the profiles every fifth.
    let first = sim.local().step_count() + 1;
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
    let Some(sim) = sim.view().unwrap_or_else(|e| fail(e)) else {
        return;
    };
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
    chart(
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
        "walls": if geometry { "geometry" } else { "flat" },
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

#[cfg(test)]
mod tests {
    use super::Args;
    use crate::common::{assert_refused, test_parse};
    use clap::CommandFactory;
    use dpd_rbc::defaults;

    fn parse(argv: &[&str]) -> clap::error::Result<Args> {
        test_parse("out/couette", argv)
    }

    #[test]
    fn flags_are_consistent() {
        Args::command().debug_assert();
    }

    #[test]
    fn defaults_are_the_librarys() {
        let a = parse(&[]).unwrap();
        assert_eq!(
            (a.density, a.a, a.gamma, a.thickness, a.dt),
            (
                defaults::PLASMA_DENSITY,
                defaults::REPULSION_A,
                defaults::PLASMA_GAMMA,
                defaults::WALL_THICKNESS,
                defaults::DT
            )
        );
        assert_eq!((a.height, a.length, a.wall_speed), (10.0, 20.0, 1.0));
        assert_eq!((a.equilibrate, a.steps, a.seed), (3000, 6000, 1));
        assert!(!a.geometry);
    }

    #[test]
    fn bad_values_are_refused_naming_the_flag() {
        assert_refused(parse(&["--steps", "0"]), "--steps");
        assert_refused(parse(&["--dt", "-0.01"]), "--dt");
        assert_refused(parse(&["--density", "0"]), "--density");
        assert_refused(parse(&["--height", "-1"]), "--height");
        assert_refused(parse(&["--thickness", "0"]), "--thickness");
        assert_refused(parse(&["--wall-speed", "nan"]), "--wall-speed");
        assert_refused(parse(&["--equilibrate", "-5"]), "--equilibrate");
    }
}
