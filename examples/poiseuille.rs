//! Plane Poiseuille flow of the paper's plasma between walls of frozen particles, or the
//! wall-free reverse-Poiseuille flow (`--reverse`), with the viscosity from a parabola fit.
//!
//! ```text
//! cargo run --release --example poiseuille -- [--height H] [--length L] [--density RHO]
//!     [--a A] [--gamma G] [--mass M] [--force F | --mean-velocity U] [--thickness T]
//!     [--wall-density RHO_W] [--adaptive-wall-force] [--dt DT]
//!     [--equilibrate STEPS] [--steps STEPS] [--seed S] [--reverse] [--geometry | --angle DEG]
//!     [--threads N] [--out DIR] [--json] [--quiet]
//! ```
//!
//! `--geometry` builds the same flat channel from walls of any shape (two half-planes,
//! `GeometryWalls::flat_channel`) instead of the flat `Walls`. `--angle DEG` runs the channel
//! inclined by DEG in a box periodic in x and y: parallel channels of fluid width `H` every
//! `P = H + 2 T` across (`Shape::Channel` with a period), the body force along the channel, the
//! box `k P / |sin| x P / |cos|` so that the stripes are periodic (`k` the whole number nearest
//! `L |sin cos| / P`, at least 1; an axis-aligned angle keeps `L`), and the profile taken
//! across the channel (`SlabProfile`).
//!
//! `H` is the fluid height (the box adds two walls of thickness `T`, default 1 r_c); with
//! `--reverse` the periodic box is `2H` high and each half is fitted. Keep `L <= 2H` with
//! `--reverse`: in longer boxes the reverse-Poiseuille flow develops large-scale vortices (the
//! long-wavelength instability of Kolmogorov-type flows) and the fitted viscosity is too high
//! (docs/validation.md, "Channel flow"). `--mean-velocity U`
//! chooses `F = 12 eta U / (rho H^2)` (plane Poiseuille mean velocity `U = rho F H^2 / (12 eta)`)
//! with the 2-D kinetic-theory estimate of the viscosity for the weights
//! `w_D = (1 - r/r_c)^2`:
//!
//! ```text
//! eta = 6 kT / (pi gamma r_c^2) + pi gamma rho^2 r_c^4 / 480
//! ```
//!
//! Writes `profile.csv` (`y,ux,density`) and `profile.svg` under DIR (default `out/poiseuille/`).

mod common;

use clap::Parser;
use common::{
    Bar, Common, ProgressObserver, Series, chart, fail, finite, non_negative, positive, steps,
};
use dpd_rbc::defaults;
use dpd_rbc::distributed::Processes;
use dpd_rbc::geometry::GeometryWalls;
use dpd_rbc::observe::{
    ChannelProfile, ParabolaFit, Schedule, ShearStressProfile, WallShearStress,
};
use dpd_rbc::prelude::*;

/// Plane Poiseuille flow of the paper's plasma between frozen walls, or the wall-free
/// reverse-Poiseuille flow (--reverse), with the viscosity from a parabola fit.
#[derive(Parser, Debug)]
#[command(name = "poiseuille")]
struct Args {
    /// Fluid height H (r_c); the box adds two walls of --thickness, or is 2 H high with
    /// --reverse
    #[arg(long, value_name = "H", default_value_t = 10.0, value_parser = positive)]
    height: f64,
    /// Channel length L, periodic (r_c); keep L <= 2 H with --reverse
    #[arg(long, value_name = "L", default_value_t = 40.0, value_parser = positive)]
    length: f64,
    /// Number density of the fluid (r_c^-2)
    #[arg(long, value_name = "RHO", default_value_t = defaults::PLASMA_DENSITY, value_parser = positive)]
    density: f64,
    /// Conservative repulsion a (kT / r_c)
    #[arg(long, value_name = "A", default_value_t = defaults::REPULSION_A, value_parser = finite)]
    a: f64,
    /// Dissipation gamma (kT t_DPD / r_c^2)
    #[arg(long, value_name = "G", default_value_t = defaults::PLASMA_GAMMA, value_parser = non_negative)]
    gamma: f64,
    /// Particle mass (the cytosol of presets::ChannelCell is --gamma 225 --mass 5)
    #[arg(long, value_name = "M", default_value_t = 1.0, value_parser = positive)]
    mass: f64,
    /// Body force per unit mass F along x (r_c / t_DPD^2) [default: from --mean-velocity]
    #[arg(long, value_name = "F", value_parser = finite, conflicts_with = "mean_velocity")]
    force: Option<f64>,
    /// Mean velocity U that chooses F = 12 eta U / (rho H^2) with the kinetic-theory eta
    /// (r_c / t_DPD) [default: 1 without --force]
    #[arg(long, value_name = "U", value_parser = finite)]
    mean_velocity: Option<f64>,
    /// Wall thickness (r_c)
    #[arg(long, value_name = "T", default_value_t = defaults::WALL_THICKNESS, value_parser = positive,
          conflicts_with = "reverse")]
    thickness: f64,
    /// Number density of the frozen walls (r_c^-2) [default: the fluid's]
    #[arg(long, value_name = "RHO_W", value_parser = positive, conflicts_with = "reverse")]
    wall_density: Option<f64>,
    /// Near-wall density remedy: an adaptive wall force, learnt during the settling and
    /// equilibration, then fixed
    #[arg(long, conflicts_with = "reverse")]
    adaptive_wall_force: bool,
    /// Time step (t_DPD); the random start first settles 1000 steps at half of it
    #[arg(long, value_name = "DT", default_value_t = defaults::DT, value_parser = positive)]
    dt: f64,
    /// Steps before sampling (after the settling)
    #[arg(long, value_name = "STEPS", default_value_t = 5000)]
    equilibrate: u64,
    /// Sampled steps, >= 1
    #[arg(long, value_name = "STEPS", default_value_t = 10000, value_parser = steps)]
    steps: u64,
    /// Random seed
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
    /// Wall-free reverse-Poiseuille flow: +F in the lower half of a periodic 2 H box, -F in the
    /// upper
    #[arg(long)]
    reverse: bool,
    /// The flat channel from walls of any shape (two half-planes) instead of the flat walls
    #[arg(long, conflicts_with_all = ["reverse", "adaptive_wall_force", "angle"])]
    geometry: bool,
    /// The channel inclined by DEG (degrees) in a box periodic in x and y, walls from geometry,
    /// the profile taken across the channel
    #[arg(long, value_name = "DEG", value_parser = finite,
          conflicts_with_all = ["reverse", "adaptive_wall_force"])]
    angle: Option<f64>,
    /// No progress display
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    common: Common,
}

/// Refuses --gamma 0 without --force: the kinetic-theory viscosity that turns the mean
/// velocity into a force is infinite at gamma = 0.
fn check(args: &Args) -> Result<(), clap::Error> {
    if args.force.is_none() && args.gamma == 0.0 {
        return Err(common::conflict::<Args>(
            "--gamma 0 needs --force: the kinetic-theory viscosity that turns --mean-velocity \
             into a force is infinite at gamma = 0",
        ));
    }
    Ok(())
}

/// The body force per particle: `--force`, or `12 eta U / (rho H^2)` with the kinetic-theory
/// viscosity for `--mean-velocity U` (default 1).
fn force_of(args: &Args) -> f64 {
    let eta = dpd_rbc::dpd::kinetic_viscosity_2d(
        defaults::KT,
        args.gamma,
        args.density,
        defaults::CUTOFF,
    );
    match args.force {
        Some(f) => f,
        None => {
            12.0 * eta * args.mean_velocity.unwrap_or(1.0)
                / (args.density * args.height * args.height)
        }
    }
}

fn main() {
    let args: Args = common::parse("out/poiseuille");
    check(&args).unwrap_or_else(|e| e.exit());
    args.common.apply_threads();
    let Args {
        height,
        length,
        density,
        a,
        gamma,
        mass,
        thickness,
        wall_density,
        dt,
        equilibrate,
        steps,
        seed,
        force,
        mean_velocity,
        reverse,
        adaptive_wall_force: adaptive,
        geometry,
        angle,
        ..
    } = args;
    if let Some(deg) = angle {
        inclined::run(&args, deg, force_of(&args));
        return;
    }
    let json = args.common.json;
    let quiet = args.quiet || json;
    let out = args.common.out_dir();

    let eta_kinetic =
        dpd_rbc::dpd::kinetic_viscosity_2d(defaults::KT, gamma, density, defaults::CUTOFF);
    let _ = (force, mean_velocity);
    let force = force_of(&args);

    let mut species = SpeciesTable::new();
    let fluid = species.add(Species::new("plasma").with_mass(mass));
    let wall = species.add(Species::frozen("wall"));
    let p = PairParams::new(a, gamma);
    let interactions = InteractionMatrix::new()
        .with(fluid, fluid, p)
        .with(fluid, wall, p)
        .with(wall, wall, p);
    let builder = Simulation::builder()
        .species(species)
        .interactions(interactions)
        .fill(fluid, density)
        .seed(seed);
    let builder = if reverse {
        builder
            .domain(Domain::periodic(length, 2.0 * height).unwrap_or_else(|e| fail(e)))
            .body_force(BodyForce::ReversePoiseuille(Vector::new(force, 0.0)))
    } else if geometry {
        builder
            .domain(Domain::channel(length, height + 2.0 * thickness).unwrap_or_else(|e| fail(e)))
            .geometry({
                let g = GeometryWalls::flat_channel(
                    wall,
                    height + 2.0 * thickness,
                    thickness,
                    0.0,
                    0.0,
                );
                match wall_density {
                    Some(d) => g.with_density(d),
                    None => g,
                }
            })
            .body_force(BodyForce::Uniform(Vector::new(force, 0.0)))
    } else {
        builder
            .domain(Domain::channel(length, height + 2.0 * thickness).unwrap_or_else(|e| fail(e)))
            .walls({
                let w = Walls::new(wall).with_thickness(thickness);
                let w = match wall_density {
                    Some(d) => w.with_density(d),
                    None => w,
                };
                if adaptive {
                    w.with_adaptive_force(AdaptiveWallForce {
                        adapt_steps: 1000 + equilibrate,
                        ..AdaptiveWallForce::default()
                    })
                } else {
                    w
                }
            })
            .body_force(BodyForce::Uniform(Vector::new(force, 0.0)))
    };
    let mut processes = Processes::from_environment().unwrap_or_else(|e| fail(e));
    let root = processes.is_root();
    let sim = builder.build().unwrap_or_else(|e| fail(e));
    let mut sim = processes.run(sim).unwrap_or_else(|e| fail(e));
    // The random start has close pairs: settle it at half the time step first.
    sim.set_dt(0.5 * dt).unwrap_or_else(|e| fail(e));
    sim.run(1000).unwrap_or_else(|e| fail(e));
    sim.set_dt(dt).unwrap_or_else(|e| fail(e));
    sim.run(equilibrate).unwrap_or_else(|e| fail(e));

    let walls = sim.local().walls().cloned();
    let (y0, y1) = match walls {
        Some(w) => (w.lower, w.upper),
        None if geometry => (thickness, thickness + height),
        None => (0.0, 2.0 * height),
    };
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
    let mut progress = ProgressObserver::new(
        Bar::new("steps", steps as f64, !quiet && root),
        sim.local().step_count(),
        100,
    );
    sim.run_with(
        steps,
        &mut [&mut wall_stress, &mut profile, &mut stress, &mut progress],
    )
    .unwrap_or_else(|e| fail(e));
    progress.bar.finish();
    // Rank 0 holds the whole run and reports it.
    let Some(sim) = sim.view().unwrap_or_else(|e| fail(e)) else {
        return;
    };

    // Fits: the whole channel, or each half of the reverse-Poiseuille box (the lower half is
    // driven by +F, the upper by -F).
    let fits: Vec<(f64, f64, ParabolaFit)> = if reverse {
        vec![(0.0, height), (height, 2.0 * height)]
    } else {
        vec![(y0, y1)]
    }
    .into_iter()
    .map(|(lo, hi)| {
        (
            lo,
            hi,
            profile.fit_parabola(lo, hi).unwrap_or_else(|e| fail(e)),
        )
    })
    .collect();
    let viscosity = fits
        .iter()
        .map(|f| f.2.viscosity(density, force))
        .sum::<f64>()
        / fits.len() as f64;
    let fit_r2 = fits.iter().map(|f| f.2.r2).fold(f64::INFINITY, f64::min);
    let walled = !reverse;
    let slip_length = if !walled {
        f64::NAN
    } else {
        let f = &fits[0].2;
        0.5 * (f.slip_length(y0) + f.slip_length(y1))
    };
    let bins = profile.bins();
    let u_max = profile.max_speed();
    let u_mean = if reverse {
        // Signed flux cancels between the halves: report the mean speed of the lower half.
        profile.flux_between(0.0, height) / height
    } else {
        profile.flux() / (y1 - y0)
    };
    // Largest relative deviation of the binned density from the bulk density (near the walls
    // in a channel: the layering of the fluid against the frozen wall).
    let wall_density_deviation = profile.max_density_deviation(density);

    // Momentum balance: each wall carries half the body force, and tau_xy falls by rho F per
    // unit height (`d tau / dy = -rho F`); without walls only the profile is measured.
    let n_fluid = sim.mobile_count() as f64;
    let wall_drag = sim.walls().map(|_| wall_stress.mean_drag());
    let wall_drag_expected = n_fluid * force / (2.0 * length);
    let stress_slope = if reverse {
        stress.fit_line(0.0, height).map(|l| l.slope)
    } else {
        stress.fit_line(y0, y1).map(|l| l.slope)
    }
    .unwrap_or(f64::NAN);
    let stress_bins = stress.bins();

    let csv = out.join("profile.csv");
    let mut text = String::from("y,ux,density,shear_stress\n");
    for (b, s) in bins.iter().zip(&stress_bins) {
        text += &format!("{},{},{},{}\n", b.y, b.ux, b.density, s.total);
    }
    std::fs::write(&csv, text).unwrap_or_else(|e| fail(e));
    let measured: Vec<(f64, f64)> = bins.iter().map(|b| (b.y, b.ux)).collect();
    let fitted: Vec<(f64, f64)> = fits
        .iter()
        .flat_map(|(lo, hi, f)| {
            (0..=50).map(move |k| {
                let y = lo + (hi - lo) * k as f64 / 50.0;
                (y, f.at(y))
            })
        })
        .collect();
    chart(
        &out.join("profile.svg"),
        &format!(
            "{} flow, H = {height}, density {density}, gamma = {gamma}, F = {force:.4}",
            if reverse {
                "reverse Poiseuille"
            } else {
                "Poiseuille"
            }
        ),
        "y / r_c",
        "u_x / (r_c / t_DPD)",
        &[
            Series {
                name: "measured",
                points: &measured,
                line: false,
            },
            Series {
                name: "parabola fit",
                points: &fitted,
                line: true,
            },
        ],
    );

    let densities: Vec<(f64, f64)> = bins.iter().map(|b| (b.y, b.density)).collect();
    let bulk: Vec<(f64, f64)> = vec![(y0, density), (y1, density)];
    chart(
        &out.join("density.svg"),
        &format!(
            "density across the channel ({})",
            if adaptive {
                "adaptive wall force"
            } else {
                "plain frozen walls"
            }
        ),
        "y / r_c",
        "number density / r_c^-2",
        &[
            Series {
                name: "measured (4 bins per r_c)",
                points: &densities,
                line: false,
            },
            Series {
                name: "bulk density",
                points: &bulk,
                line: true,
            },
        ],
    );

    let summary = serde_json::json!({
        "mode": if reverse { "reverse-poiseuille" } else if geometry { "geometry" } else { "walls" },
        "viscosity": viscosity,
        "viscosity_kinetic_theory": eta_kinetic,
        "fit_r2": fit_r2,
        "u_max": u_max,
        "u_mean": u_mean,
        "slip_length": slip_length,
        "wall_density_deviation": wall_density_deviation,
        "lost_particles": sim.lost_particles(),
        "adaptive_wall_force": adaptive,
        "wall_shear_stress": wall_drag,
        "wall_shear_stress_expected": if reverse { None } else { Some(wall_drag_expected) },
        "shear_stress_slope": stress_slope,
        "shear_stress_slope_expected": -density * force,
        "force": force,
        "height": height,
        "length": length,
        "density": density,
        "gamma": gamma,
        "a": a,
        "dt": dt,
        "steps": steps,
        // Includes the mean-flow kinetic energy (not a thermal temperature).
        "kinetic_temperature_with_flow": sim.kinetic_temperature(),
        "profile_csv": csv.display().to_string(),
    });
    if json {
        println!("{summary}");
    } else {
        println!(
            "{} flow: H = {height}, L = {length}, density {density}, a = {a}, gamma = {gamma}, F = {force:.4}",
            if reverse {
                "reverse-Poiseuille"
            } else {
                "walled Poiseuille"
            }
        );
        println!(
            "  viscosity {viscosity:.4} (kinetic theory {eta_kinetic:.4}), fit R^2 {fit_r2:.5}"
        );
        println!(
            "  u_max {u_max:.4}, u_mean {u_mean:.4}, slip length {slip_length:.3}, max density deviation {:.1} %",
            100.0 * wall_density_deviation
        );
        if let Some(d) = wall_drag {
            println!(
                "  wall shear stress {d:.4} (momentum balance N F / 2L = {wall_drag_expected:.4}), \
                 d tau/dy {stress_slope:.4} (-rho F = {:.4})",
                -density * force
            );
        }
        println!(
            "  lost particles {}; results in {}",
            sim.lost_particles(),
            out.display()
        );
    }
}

/// The channel inclined by an angle in a box periodic in x and y (`--angle`).
mod inclined {
    use super::{Args, Bar, ProgressObserver, Series, chart, fail};
    use dpd_rbc::geometry::{GeometryWalls, Shape, SlabProfile, WallBody};
    use dpd_rbc::observe::Schedule;
    use dpd_rbc::prelude::*;

    /// The box `(Lx, Ly)` in which stripes of period `p` along `e = (cos, sin)` are periodic:
    /// a translation by `Lx` changes the distance across by `Lx |sin|`, by `Ly` by
    /// `Ly |cos|`; both must be whole periods.
    pub fn box_for(deg: f64, period: f64, length: f64) -> (f64, f64) {
        let (s, c) = deg.to_radians().sin_cos();
        let (s, c) = (s.abs(), c.abs());
        if s < 1e-12 {
            return (length, period);
        }
        if c < 1e-12 {
            return (period, length);
        }
        let k = (length * s * c / period).round().max(1.0);
        (k * period / s, period / c)
    }

    pub fn run(args: &Args, deg: f64, force: f64) {
        let (h, t, rho) = (args.height, args.thickness, args.density);
        let json = args.common.json;
        let quiet = args.quiet || json;
        let out = args.common.out_dir();
        let period = h + 2.0 * t;
        let (lx, ly) = box_for(deg, period, args.length);
        let e = Vector::from_angle(deg.to_radians());
        let centre = Vector::new(0.0, 0.5 * period);

        let mut species = SpeciesTable::new();
        let fluid = species.add(Species::new("plasma").with_mass(args.mass));
        let wall = species.add(Species::frozen("wall"));
        let p = PairParams::new(args.a, args.gamma);
        let interactions = InteractionMatrix::new()
            .with(fluid, fluid, p)
            .with(fluid, wall, p)
            .with(wall, wall, p);
        let shape = Shape::Channel {
            center: centre,
            direction: e,
            width: h,
            period: Some(period),
        };
        let mut walls = GeometryWalls::new(wall, vec![WallBody::fixed(shape)]).with_depth(t);
        if let Some(d) = args.wall_density {
            walls = walls.with_density(d);
        }
        let mut sim = Simulation::builder()
            .domain(Domain::periodic(lx, ly).unwrap_or_else(|e| fail(e)))
            .species(species)
            .interactions(interactions)
            .fill(fluid, rho)
            .seed(args.seed)
            .geometry(walls)
            .body_force(BodyForce::Uniform(e * force))
            .build()
            .unwrap_or_else(|e| fail(e));
        sim.set_dt(0.5 * args.dt).unwrap_or_else(|e| fail(e));
        sim.run(1000).unwrap_or_else(|e| fail(e));
        sim.set_dt(args.dt).unwrap_or_else(|e| fail(e));
        sim.run(args.equilibrate).unwrap_or_else(|e| fail(e));

        let first = sim.step_count() + 1;
        let schedule = Schedule::every(5)
            .unwrap_or_else(|e| fail(e))
            .starting_at(first);
        let mut profile = SlabProfile::new(
            fluid,
            centre,
            e,
            Some(period),
            (-0.5 * h, 0.5 * h),
            lx * ly / period,
            4.0,
        )
        .unwrap_or_else(|e| fail(e))
        .with_schedule(schedule);
        let mut progress = ProgressObserver::new(
            Bar::new("steps", args.steps as f64, !quiet),
            sim.step_count(),
            100,
        );
        sim.run_with(args.steps, &mut [&mut profile, &mut progress])
            .unwrap_or_else(|e| fail(e));
        progress.bar.finish();

        let fit = profile
            .fit_parabola(-0.5 * h, 0.5 * h)
            .unwrap_or_else(|e| fail(e));
        let viscosity = fit.viscosity(rho, force);
        let slip = 0.5 * (fit.slip_length(-0.5 * h) + fit.slip_length(0.5 * h));
        let bins = profile.bins();
        let width = h / bins.len() as f64;
        let u_mean = bins.iter().map(|b| b.1 * width).sum::<f64>() / h;
        let u_max = bins.iter().map(|b| b.1).fold(f64::NEG_INFINITY, f64::max);
        let deviation = bins
            .iter()
            .map(|b| (b.2 - rho).abs() / rho)
            .fold(0.0, f64::max);

        let csv = out.join("profile.csv");
        let mut text = String::from("v,u_along,density\n");
        for b in &bins {
            text += &format!("{},{},{}\n", b.0, b.1, b.2);
        }
        std::fs::write(&csv, text).unwrap_or_else(|e| fail(e));
        let measured: Vec<(f64, f64)> = bins.iter().map(|b| (b.0, b.1)).collect();
        let fitted: Vec<(f64, f64)> = (0..=50)
            .map(|k| {
                let v = -0.5 * h + h * k as f64 / 50.0;
                (v, fit.at(v))
            })
            .collect();
        chart(
            &out.join("profile.svg"),
            &format!(
                "channel inclined by {deg} deg, H = {h}, box {lx:.2} x {ly:.2}, F = {force:.4}"
            ),
            "distance across the channel / r_c",
            "velocity along the channel / (r_c / t_DPD)",
            &[
                Series {
                    name: "measured",
                    points: &measured,
                    line: false,
                },
                Series {
                    name: "parabola fit",
                    points: &fitted,
                    line: true,
                },
            ],
        );
        super::geometry_picture(&sim, &out.join("geometry.svg"));
        let summary = serde_json::json!({
            "mode": "inclined",
            "angle_deg": deg,
            "box": [lx, ly],
            "period": period,
            "viscosity": viscosity,
            "fit_r2": fit.r2,
            "u_max": u_max,
            "u_mean": u_mean,
            "slip_length": slip,
            "wall_density_deviation": deviation,
            "lost_particles": sim.lost_particles(),
            "particles_inside_walls": sim.particles_inside_walls(),
            "force": force,
            "height": h,
            "density": rho,
            "gamma": args.gamma,
            "a": args.a,
            "dt": args.dt,
            "steps": args.steps,
            "fluid_particles": sim.mobile_count(),
            "profile_csv": csv.display().to_string(),
        });
        if json {
            println!("{summary}");
        } else {
            println!(
                "channel inclined by {deg} deg in a periodic {lx:.3} x {ly:.3} box: viscosity {viscosity:.4}, \
                 fit R^2 {:.5}, slip {slip:.3}, u_mean {u_mean:.4}, max density deviation {:.1} %, lost {}",
                fit.r2,
                100.0 * deviation,
                sim.lost_particles()
            );
        }
    }
}

/// Draws the particles (fluid grey, walls black) and the walls' zero level (red) as an SVG.
fn geometry_picture(sim: &Simulation, path: &std::path::Path) {
    common::geometry_svg(sim, path, "particles and walls", &[], &[]);
}

#[cfg(test)]
mod tests {
    use super::Args;
    use crate::common::{assert_refused, test_parse};
    use clap::CommandFactory;
    use dpd_rbc::defaults;

    fn parse(argv: &[&str]) -> clap::error::Result<Args> {
        test_parse("out/poiseuille", argv)
    }

    #[test]
    fn flags_are_consistent() {
        Args::command().debug_assert();
    }

    fn checked(argv: &[&str]) -> clap::error::Result<Args> {
        parse(argv).and_then(|a| super::check(&a).map(|()| a))
    }

    #[test]
    fn defaults_are_the_librarys() {
        let a = checked(&[]).unwrap();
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
        assert_eq!((a.height, a.length, a.mass), (10.0, 40.0, 1.0));
        assert_eq!(
            (a.force, a.mean_velocity, a.wall_density),
            (None, None, None)
        );
        assert_eq!((a.equilibrate, a.steps, a.seed), (5000, 10000, 1));
    }

    #[test]
    fn bad_values_and_combinations_are_refused_naming_the_flag() {
        assert_refused(checked(&["--density", "0"]), "--density");
        assert_refused(checked(&["--dt", "-0.01"]), "--dt");
        assert_refused(checked(&["--steps", "0"]), "--steps");
        assert_refused(checked(&["--mass", "0"]), "--mass");
        assert_refused(checked(&["--wall-density", "0"]), "--wall-density");
        assert_refused(
            checked(&["--force", "1", "--mean-velocity", "1"]),
            "--force",
        );
        assert_refused(
            checked(&["--reverse", "--adaptive-wall-force"]),
            "--reverse",
        );
        assert_refused(checked(&["--reverse", "--thickness", "2"]), "--reverse");
        assert_refused(checked(&["--gamma", "0"]), "--gamma");
        assert!(checked(&["--gamma", "0", "--force", "0.1"]).is_ok());
        assert!(checked(&["--reverse", "--mean-velocity", "-1"]).is_ok());
        assert_refused(checked(&["--reverse", "--angle", "30"]), "--reverse");
        assert_refused(checked(&["--geometry", "--angle", "30"]), "--geometry");
        assert_refused(checked(&["--angle", "x"]), "--angle");
        let a = checked(&["--angle", "30", "--geometry"]);
        assert!(a.is_err());
        assert_eq!(checked(&["--angle", "30"]).unwrap().angle, Some(30.0));
        assert!(checked(&["--geometry"]).unwrap().geometry);
    }
}
