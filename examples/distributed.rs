//! One scene decomposed over ranks, checked bit for bit against one process.
//!
//! Ranks are threads standing in for processes (`--ranks N`), or MPI processes:
//!
//! ```text
//! cargo run --release --example distributed -- --ranks 2 --check
//! cargo build --release --features mpi --example distributed
//! mpirun -np 2 target/release/examples/distributed --mpi --check
//! ```
//!
//! The default scene is a periodic box of the paper's plasma (`--width x --height` at density 6,
//! 60,000 particles); `--scene FILE` runs a scene file instead (fluids, body forces, flat walls,
//! walls from geometry, the near-wall force, Lees–Edwards images on a single column of ranks,
//! cells).
//! Rank 0 prints the summary (or `--json`), and writes `particles.csv` (the gathered state, with
//! each particle's rank) and `decomposition.svg` (the particles coloured by rank) under `--out`.
//! `--check` also runs the scene on one process and compares the fingerprints of the whole
//! state (and the speed: `speedup` is one process' time over the decomposed run's); with cells,
//! also the cells' fingerprint (every membrane force's bits and the barrier's per-cell
//! counters: bounces, leaks, bead crossings).

mod common;

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use clap::Parser;
use common::{Common, Series, fail};
use dpd_rbc::boundary::MembraneBarrier;
use dpd_rbc::cells::barrier::BarrierStats;
use dpd_rbc::distributed::{
    Communicator, DistributedSimulation, GatheredParticles, RankGrid, Timed, run_on_threads,
};
use dpd_rbc::math::Vector;
use dpd_rbc::presets::PlasmaBox;
use dpd_rbc::scene::Scene;

/// Runs a scene decomposed over ranks (threads, or MPI processes with --mpi).
#[derive(Parser, Debug, Clone)]
#[command(name = "distributed")]
struct Args {
    /// Scene file (TOML, or JSON for .json) instead of the plasma box
    #[arg(long, value_name = "FILE")]
    scene: Option<PathBuf>,
    /// Width of the plasma box (r_c)
    #[arg(long, default_value_t = 100.0, value_parser = common::positive)]
    width: f64,
    /// Height of the plasma box (r_c)
    #[arg(long, default_value_t = 100.0, value_parser = common::positive)]
    height: f64,
    /// Steps to run (timed)
    #[arg(long, default_value_t = 500, value_parser = common::steps)]
    steps: u64,
    /// Steps run before the timed ones (decomposed too; also run by --check)
    #[arg(long, default_value_t = 0, value_parser = common::whole)]
    equilibrate: u64,
    /// Ranks, as threads of this program (with --mpi the ranks are mpirun's processes)
    #[arg(long, default_value_t = 2, value_parser = |s: &str| common::count(s, 1))]
    ranks: usize,
    /// Rank grid COLUMNSxROWS [default: the grid with the least halo]
    #[arg(long, value_name = "CxR", value_parser = grid)]
    grid: Option<RankGrid>,
    /// Run on MPI processes (build with --features mpi, start with mpirun)
    #[arg(long)]
    mpi: bool,
    /// Also run one process and compare the fingerprints and the time
    #[arg(long)]
    check: bool,
    #[command(flatten)]
    common: Common,
}

fn grid(s: &str) -> Result<RankGrid, String> {
    let (c, r) = s
        .split_once('x')
        .ok_or_else(|| format!("`{s}` is not COLUMNSxROWS"))?;
    let n = |t: &str| t.trim().parse::<usize>().map_err(|e| format!("`{t}`: {e}"));
    RankGrid::new(n(c)?, n(r)?).map_err(|e| e.to_string())
}

fn scene(args: &Args) -> Scene {
    match &args.scene {
        Some(path) => Scene::from_file(path).unwrap_or_else(|e| fail(e)),
        None => {
            let plasma = PlasmaBox {
                width: args.width,
                height: args.height,
                seed: 1,
                ..PlasmaBox::default()
            };
            plasma.scene().unwrap_or_else(|e| fail(e)).0
        }
    }
}

/// What rank 0 knows at the end.
struct Outcome {
    state: GatheredParticles,
    ranks: usize,
    grid: RankGrid,
    seconds: f64,
    /// Rank 0's wall time per stage (s).
    stages: Vec<(String, f64)>,
    /// Per rank, in rank order: its particles, stage times, exchange traffic and waits over
    /// the timed steps.
    per_rank: Vec<serde_json::Value>,
    /// The cells' fingerprint ([`cells_print`]).
    cells: u64,
}

/// FNV-1a 64 over every cell's membrane forces (IEEE-754 bits, ring order) and the barrier's
/// per-cell counters: equal cell states, equal numbers.
fn cells_print(forces: &[Vec<Vector>], barrier: &[BarrierStats]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |w: u64| {
        for b in w.to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for v in forces.iter().flatten() {
        eat(v.x.to_bits());
        eat(v.y.to_bits());
    }
    for s in barrier {
        for w in s.counts() {
            eat(w);
        }
    }
    h
}

/// The cells' fingerprint of one process.
fn serial_cells_print(sim: &dpd_rbc::simulation::Simulation) -> u64 {
    let forces: Vec<Vec<Vector>> = sim
        .cells()
        .iter()
        .map(|c| c.membrane_forces().to_vec())
        .collect();
    let barrier = sim
        .boundary::<MembraneBarrier>()
        .map(|b| b.per_cell().to_vec())
        .unwrap_or_default();
    cells_print(&forces, &barrier)
}

/// The decomposed run on this rank; `Some` on rank 0.
fn run_rank<C: Communicator>(scene: &Scene, comm: C, args: &Args) -> Option<Outcome> {
    let sim = scene.build().unwrap_or_else(|e| fail(e));
    let comm = Timed::new(comm);
    let mut d = match args.grid {
        Some(g) => DistributedSimulation::with_grid(sim, comm, g),
        None => DistributedSimulation::new(sim, comm),
    }
    .unwrap_or_else(|e| fail(e));
    if args.equilibrate > 0 {
        d.run(args.equilibrate).unwrap_or_else(|e| fail(e));
    }
    d.communicator_mut().reset();
    let before: Vec<(String, f64)> = stage_seconds(&d);
    let t = Instant::now();
    d.run(args.steps).unwrap_or_else(|e| fail(e));
    let seconds = t.elapsed().as_secs_f64();
    let forces = d.membrane_forces().unwrap_or_else(|e| fail(e));
    let barrier = d.barrier_stats().unwrap_or_else(|e| fail(e));
    let cells = cells_print(&forces, &barrier.unwrap_or_default());
    let c = d.communicator().stats();
    let mut mine = serde_json::Map::new();
    mine.insert("rank".into(), d.rank().into());
    mine.insert("particles".into(), d.local().particles().len().into());
    mine.insert("seconds".into(), seconds.into());
    mine.insert("exchange_seconds".into(), c.exchange_seconds.into());
    mine.insert(
        "messages_per_step".into(),
        (c.messages as f64 / args.steps as f64).into(),
    );
    mine.insert(
        "bytes_per_step".into(),
        (c.bytes as f64 / args.steps as f64).into(),
    );
    let stages: Vec<(String, f64)> = stage_seconds(&d)
        .into_iter()
        .map(|(s, t)| {
            let t0 = before.iter().find(|(b, _)| *b == s).map_or(0.0, |b| b.1);
            (s, t - t0)
        })
        .collect();
    let stage_map: serde_json::Map<_, _> = stages
        .iter()
        .map(|(s, t)| (s.clone(), serde_json::json!(t)))
        .collect();
    mine.insert("stage_seconds".into(), stage_map.into());
    let bytes = serde_json::to_vec(&serde_json::Value::Object(mine)).unwrap_or_default();
    let all = d
        .communicator_mut()
        .all_gather(bytes)
        .unwrap_or_else(|e| fail(e));
    let per_rank = all
        .iter()
        .map(|b| serde_json::from_slice(b).unwrap_or(serde_json::Value::Null))
        .collect();
    let state = d.gather().unwrap_or_else(|e| fail(e))?;
    Some(Outcome {
        state,
        ranks: d.ranks(),
        grid: d.grid(),
        seconds,
        stages,
        per_rank,
        cells,
    })
}

/// This rank's wall time per stage so far (s).
fn stage_seconds<C: Communicator>(d: &DistributedSimulation<C>) -> Vec<(String, f64)> {
    d.local()
        .timings()
        .entries()
        .iter()
        .map(|(s, t)| (s.name().to_string(), t.as_secs_f64()))
        .collect()
}

#[cfg(feature = "mpi")]
fn run_mpi(scene: &Scene, args: &Args) -> Option<Outcome> {
    let comm = dpd_rbc::distributed::MpiComm::init().unwrap_or_else(|e| fail(e));
    run_rank(scene, comm, args)
}

#[cfg(not(feature = "mpi"))]
fn run_mpi(_: &Scene, _: &Args) -> Option<Outcome> {
    common::refuse::<Args>("--mpi needs the mpi feature: cargo build --release --features mpi")
}

fn main() {
    let args: Args = common::parse("out/distributed");
    args.common.apply_threads();
    let scene = scene(&args);
    let outcome = if args.mpi {
        run_mpi(&scene, &args)
    } else {
        run_on_threads(args.ranks, |comm| run_rank(&scene, comm, &args))
            .into_iter()
            .next()
            .flatten()
    };
    // Only rank 0 reports.
    let Some(o) = outcome else { return };
    let fingerprint = o.state.fingerprint();
    let serial = args.check.then(|| {
        let mut sim = scene.build().unwrap_or_else(|e| fail(e));
        sim.run(args.equilibrate).unwrap_or_else(|e| fail(e));
        let t = Instant::now();
        sim.run(args.steps).unwrap_or_else(|e| fail(e));
        (
            GatheredParticles::of(&sim).fingerprint(),
            t.elapsed().as_secs_f64(),
            serial_cells_print(&sim),
        )
    });
    let out = args.common.out_dir();
    write_outputs(&out, &o);
    let particle_steps = o.state.len() as f64 * args.steps as f64;
    let summary = serde_json::json!({
        "ranks": o.ranks,
        "grid": [o.grid.columns, o.grid.rows],
        "threads_per_rank": dpd_rbc::parallel::thread_count(),
        "mpi": args.mpi,
        "particles": o.state.len(),
        "steps": args.steps,
        "seconds": o.seconds,
        "particle_steps_per_second": particle_steps / o.seconds,
        "fingerprint": format!("{fingerprint:016x}"),
        "serial_fingerprint": serial.map(|s| format!("{:016x}", s.0)),
        "bit_identical": serial.map(|s| s.0 == fingerprint && s.2 == o.cells),
        "cells_fingerprint": format!("{:016x}", o.cells),
        "serial_cells_fingerprint": serial.map(|s| format!("{:016x}", s.2)),
        "serial_seconds": serial.map(|s| s.1),
        "speedup": serial.map(|s| s.1 / o.seconds),
        "rank0_stage_seconds": o.stages.iter().map(|(s, t)| (s.clone(), serde_json::json!(t))).collect::<serde_json::Map<_, _>>(),
        "per_rank": o.per_rank,
        "particles_csv": out.join("particles.csv"),
        "decomposition_svg": out.join("decomposition.svg"),
    });
    if args.common.json {
        println!("{summary}");
    } else {
        println!(
            "{} particles, {} steps on {} ranks ({} x {}{}): {:.2} s, {:.3e} particle-steps/s",
            o.state.len(),
            args.steps,
            o.ranks,
            o.grid.columns,
            o.grid.rows,
            if args.mpi { ", MPI" } else { ", threads" },
            o.seconds,
            particle_steps / o.seconds
        );
        println!("fingerprint {fingerprint:016x}");
        let stages: Vec<String> = o
            .stages
            .iter()
            .map(|(s, t)| format!("{s} {t:.2}"))
            .collect();
        println!("rank 0 stages (s): {}", stages.join(", "));
        for r in &o.per_rank {
            println!(
                "rank {}: {} particles, exchanges {:.3} s, {} messages and {:.0} bytes sent per step",
                r["rank"],
                r["particles"],
                r["exchange_seconds"].as_f64().unwrap_or(0.0),
                r["messages_per_step"],
                r["bytes_per_step"].as_f64().unwrap_or(0.0)
            );
        }
        println!("cells fingerprint {:016x}", o.cells);
        if let Some((s, t, c)) = serial {
            println!(
                "one process: {s:016x}, cells {c:016x} ({}), {t:.2} s, speed-up {:.2}",
                if s == fingerprint && c == o.cells {
                    "bit-identical"
                } else {
                    "DIFFERENT"
                },
                t / o.seconds
            );
        }
        println!("wrote {}", out.display());
    }
    if serial.is_some_and(|s| s.0 != fingerprint || s.2 != o.cells) {
        std::process::exit(1);
    }
}

fn write_outputs(out: &std::path::Path, o: &Outcome) {
    let path = out.join("particles.csv");
    let mut f = std::io::BufWriter::new(
        std::fs::File::create(&path).unwrap_or_else(|e| fail(format!("{}: {e}", path.display()))),
    );
    let s = &o.state;
    let mut text = String::from("id,species,x,y,vx,vy,rank\n");
    for k in 0..s.len() {
        text.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            s.id[k].0,
            s.species[k].0,
            s.position[k].x,
            s.position[k].y,
            s.velocity[k].x,
            s.velocity[k].y,
            s.rank[k]
        ));
    }
    f.write_all(text.as_bytes())
        .unwrap_or_else(|e| fail(format!("{}: {e}", path.display())));
    // At most 20,000 points in the figure: every k-th particle.
    let every = s.len().div_ceil(20_000).max(1);
    let per_rank: Vec<Vec<(f64, f64)>> = (0..o.ranks)
        .map(|r| {
            (0..s.len())
                .step_by(every)
                .filter(|&k| s.rank[k] == r)
                .map(|k| (s.position[k].x, s.position[k].y))
                .collect()
        })
        .collect();
    let names: Vec<String> = (0..o.ranks).map(|r| format!("rank {r}")).collect();
    let series: Vec<Series<'_>> = per_rank
        .iter()
        .zip(&names)
        .map(|(points, name)| Series {
            name,
            points,
            line: false,
        })
        .collect();
    common::chart(
        &out.join("decomposition.svg"),
        &format!(
            "{} particles over {} x {} ranks",
            s.len(),
            o.grid.columns,
            o.grid.rows
        ),
        "x (um)",
        "y (um)",
        &series,
    );
}

#[cfg(test)]
mod tests {
    use super::Args;
    use crate::common::{assert_refused, test_parse};
    use clap::CommandFactory;

    fn parse(argv: &[&str]) -> clap::error::Result<Args> {
        test_parse("out/distributed", argv)
    }

    #[test]
    fn flags_are_consistent() {
        Args::command().debug_assert();
    }

    #[test]
    fn the_default_is_the_60000_particle_plasma_box_on_two_ranks() {
        let a = parse(&[]).unwrap();
        assert_eq!((a.width * a.height * 6.0, a.ranks), (60_000.0, 2));
        assert_eq!(a.grid, None);
    }

    #[test]
    fn bad_values_are_refused_naming_the_flag() {
        assert_refused(parse(&["--ranks", "0"]), "--ranks");
        assert_refused(parse(&["--grid", "2by1"]), "--grid");
        assert_refused(parse(&["--grid", "0x2"]), "--grid");
        assert_refused(parse(&["--steps", "-5"]), "--steps");
        assert_refused(parse(&["--width", "0"]), "--width");
    }
}
