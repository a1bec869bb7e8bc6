//! A run decomposed over ranks is the run of one process, bit for bit: the whole state (every
//! particle's id, species, position, velocity and force, in id order) after 500 steps has the
//! same fingerprint for 1, 2, 3 and 4 ranks (threads standing in for MPI processes; the same
//! decomposition runs under `mpirun` with the `mpi` feature, see `.ci/run`).

use dpd_rbc::blood::Suspension;
use dpd_rbc::boundary::MembraneBarrier;
use dpd_rbc::cells::barrier::BarrierStats;
use dpd_rbc::distributed::{DistributedSimulation, GatheredParticles, RankGrid, run_on_threads};
use dpd_rbc::forces::ExternalForce;
use dpd_rbc::math::Vector;
use dpd_rbc::scene::Scene;

const STEPS: u64 = 500;

fn scene(name: &str) -> Scene {
    Scene::from_file(format!(
        "{}/examples/scenes/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

/// The fingerprint of one process after `STEPS`.
fn serial(scene: &Scene) -> u64 {
    let mut sim = scene.build().unwrap();
    sim.run(STEPS).unwrap();
    GatheredParticles::of(&sim).fingerprint()
}

/// The fingerprint of `ranks` ranks over `grid` (or the chosen grid) after `STEPS`.
fn distributed(scene: &Scene, ranks: usize, grid: Option<RankGrid>) -> u64 {
    let prints = run_on_threads(ranks, |comm| {
        let sim = scene.build().unwrap();
        let mut d = match grid {
            Some(g) => DistributedSimulation::with_grid(sim, comm, g).unwrap(),
            None => DistributedSimulation::new(sim, comm).unwrap(),
        };
        d.run(STEPS).unwrap();
        d.gather().unwrap().map(|g| g.fingerprint())
    });
    prints[0].expect("rank 0 gathers")
}

#[test]
fn fluid_box_is_bit_identical_on_1_to_4_ranks() {
    let s = scene("fluid.toml");
    let one = serial(&s);
    for ranks in 1..=4 {
        assert_eq!(distributed(&s, ranks, None), one, "{ranks} ranks");
    }
    // A strip of two ranks along y as well as the chosen grids.
    let strip = RankGrid::new(1, 2).unwrap();
    assert_eq!(distributed(&s, 2, Some(strip)), one, "1 x 2 ranks");
}

#[test]
fn channel_with_walls_is_bit_identical_on_1_to_4_ranks() {
    let s = scene("poiseuille.toml");
    let one = serial(&s);
    for ranks in 1..=4 {
        assert_eq!(distributed(&s, ranks, None), one, "{ranks} ranks");
    }
    let grid = RankGrid::new(2, 2).unwrap();
    assert_eq!(
        distributed(&s, 4, Some(grid)),
        one,
        "2 x 2 ranks across the walls"
    );
}

#[test]
fn nothing_is_lost_between_ranks() {
    let s = scene("fluid.toml");
    let n = s.build().unwrap().particles().len();
    let counts = run_on_threads(3, |comm| {
        let mut d = DistributedSimulation::new(s.build().unwrap(), comm).unwrap();
        let mut counts = Vec::new();
        for _ in 0..5 {
            d.run(40).unwrap();
            counts.push(d.particle_count().unwrap());
        }
        (d.local().particles().len(), counts)
    });
    let shares: usize = counts.iter().map(|(local, _)| local).sum();
    assert_eq!(shares, n);
    for (_, c) in counts {
        assert!(c.iter().all(|&k| k == n), "{c:?} != {n}");
    }
}

/// Everything a run with cells must agree on: the particles' fingerprint, the cells' membrane
/// forces (bits), and the barrier's per-cell counters.
#[derive(Debug, PartialEq)]
struct CellState {
    fingerprint: u64,
    membrane_force: Vec<u64>,
    barrier: Vec<BarrierStats>,
}

fn membrane_bits(forces: &[Vec<Vector>]) -> Vec<u64> {
    forces
        .iter()
        .flatten()
        .flat_map(|v| [v.x.to_bits(), v.y.to_bits()])
        .collect()
}

fn serial_cells(scene: &Scene, steps: u64) -> CellState {
    let mut sim = scene.build().unwrap();
    sim.run(steps).unwrap();
    let forces: Vec<Vec<Vector>> = sim
        .cells()
        .iter()
        .map(|c| c.membrane_forces().to_vec())
        .collect();
    CellState {
        fingerprint: GatheredParticles::of(&sim).fingerprint(),
        membrane_force: membrane_bits(&forces),
        barrier: sim
            .boundary::<MembraneBarrier>()
            .map(|b| b.per_cell().to_vec())
            .unwrap_or_default(),
    }
}

fn distributed_cells(scene: &Scene, ranks: usize, steps: u64, grid: Option<RankGrid>) -> CellState {
    let states = run_on_threads(ranks, |comm| {
        let sim = scene.build().unwrap();
        let mut d = match grid {
            Some(g) => DistributedSimulation::with_grid(sim, comm, g).unwrap(),
            None => DistributedSimulation::new(sim, comm).unwrap(),
        };
        d.run(steps).unwrap();
        let forces = d.membrane_forces().unwrap();
        let barrier = d.barrier_stats().unwrap().unwrap_or_default();
        let print = d.gather().unwrap().map(|g| g.fingerprint());
        print.map(|fingerprint| CellState {
            fingerprint,
            membrane_force: membrane_bits(&forces),
            barrier,
        })
    });
    states.into_iter().next().flatten().expect("rank 0 gathers")
}

/// The paper's parachute (one cell, walls, body force, cytosol): particles, membrane forces and
/// barrier counters after 500 steps are one process' on 1 to 4 ranks, and on a 2 x 2 grid whose
/// ranks split the cell.
#[test]
fn parachute_is_bit_identical_on_1_to_4_ranks() {
    let s = scene("parachute.toml");
    let one = serial_cells(&s, STEPS);
    assert!(
        one.barrier[0].bounces > 0,
        "the barrier must act: {:?}",
        one.barrier
    );
    assert_eq!(one.barrier[0].leaks, 0);
    for ranks in 1..=4 {
        assert_eq!(
            distributed_cells(&s, ranks, STEPS, None),
            one,
            "{ranks} ranks"
        );
    }
    let grid = RankGrid::new(2, 2).unwrap();
    assert_eq!(
        distributed_cells(&s, 4, STEPS, Some(grid)),
        one,
        "2 x 2 ranks"
    );
}

/// A packed suspension (`suspension.toml`: a 20 x 20 um vessel at haematocrit 0.3, 6 cells,
/// membrane contact and the barrier between cells): bit-identical on 1 to 4 ranks.
#[test]
fn suspension_is_bit_identical_on_1_to_4_ranks() {
    let s = scene("suspension.toml");
    // The file is the packed vessel written out.
    let (packed, _, packing) = Suspension {
        length: 20.0,
        ..Suspension::default()
    }
    .build()
    .unwrap();
    assert_eq!(packing.cells.len(), 6);
    assert_eq!(
        GatheredParticles::of(&s.build().unwrap()),
        GatheredParticles::of(&packed)
    );
    let one = serial_cells(&s, STEPS);
    assert!(
        one.barrier
            .iter()
            .all(|b| b.leaks == 0 && b.bead_crossings == 0)
    );
    for ranks in 1..=4 {
        assert_eq!(
            distributed_cells(&s, ranks, STEPS, None),
            one,
            "{ranks} ranks"
        );
    }
    let grid = RankGrid::new(1, 2).unwrap();
    assert_eq!(
        distributed_cells(&s, 2, STEPS, Some(grid)),
        one,
        "1 x 2 ranks"
    );
}

/// Every bead is counted once (by the rank owning its cell-list cell) though every rank
/// holds them all.
#[test]
fn beads_are_gathered_once() {
    let s = scene("parachute.toml");
    let n = s.build().unwrap().particles().len();
    let counts = run_on_threads(3, |comm| {
        let mut d = DistributedSimulation::new(s.build().unwrap(), comm).unwrap();
        d.run(20).unwrap();
        let total = d.particle_count().unwrap();
        let gathered = d.gather().unwrap().map(|g| g.len());
        (total, gathered)
    });
    assert!(counts.iter().all(|&(t, _)| t == n), "{counts:?} != {n}");
    assert_eq!(counts[0].1, Some(n));
}

#[test]
fn scenes_that_are_not_yet_distributed_are_refused_naming_the_part() {
    // A user's force acts on any particle by id: not yet distributed.
    let s = scene("fluid.toml");
    let e = run_on_threads(2, |comm| {
        let sim = s.builder().force(ExternalForce::new()).build().unwrap();
        DistributedSimulation::new(sim, comm)
            .err()
            .map(|e| e.to_string())
    });
    let msg = e[0].clone().expect("refused");
    assert!(msg.contains("not yet supported"), "{msg}");
    let too_many = run_on_threads(7, |comm| {
        DistributedSimulation::new(scene("fluid.toml").build().unwrap(), comm)
            .err()
            .map(|e| e.to_string())
    });
    assert!(too_many[0].as_deref().unwrap_or("").contains("ranks"));
}

#[test]
fn the_local_share_holds_only_its_own_cells() {
    let s = scene("fluid.toml");
    let sizes = run_on_threads(2, |comm| {
        let mut d = DistributedSimulation::with_grid(
            s.build().unwrap(),
            comm,
            RankGrid::new(2, 1).unwrap(),
        )
        .unwrap();
        d.run(50).unwrap();
        let x: Vec<f64> = d
            .local()
            .particles()
            .positions()
            .iter()
            .map(|r| r.x)
            .collect();
        (d.rank(), x)
    });
    for (rank, xs) in sizes {
        let (lo, hi) = if rank == 0 { (0.0, 5.0) } else { (5.0, 10.0) };
        assert!(xs.iter().all(|&x| (lo..hi).contains(&x)), "rank {rank}");
    }
}

#[test]
fn walls_from_geometry_are_bit_identical_on_1_to_4_ranks() {
    // A periodic constriction (fixed walls, with the bead repulsion idle without cells), and a
    // spinning and a drifting body whose frozen particles move between ranks.
    for name in ["stenosis.toml", "rotor.toml"] {
        let s = scene(name);
        let one = serial(&s);
        for ranks in 1..=4 {
            assert_eq!(distributed(&s, ranks, None), one, "{name}: {ranks} ranks");
        }
        // The chosen grids are 2 x 1, 3 x 1 and 2 x 2; a column of ranks as well.
        let column = RankGrid::new(1, 4).unwrap();
        assert_eq!(distributed(&s, 4, Some(column)), one, "{name}: 1 x 4 ranks");
    }
}

#[test]
fn the_adaptive_near_wall_force_is_bit_identical_on_1_to_4_ranks() {
    // The potential is relearnt every 50 steps from the density counts, summed over the ranks:
    // without the sum each rank would learn from its own share.
    let s = scene("wall_force.toml");
    let mut sim = s.build().unwrap();
    sim.run(STEPS).unwrap();
    let one = GatheredParticles::of(&sim).fingerprint();
    let learnt = sim.wall_force_potential().expect("a near-wall force");
    assert!(learnt[0].iter().any(|&(_, u)| u != 0.0), "nothing learnt");
    for ranks in 1..=4 {
        assert_eq!(distributed(&s, ranks, None), one, "{ranks} ranks");
    }
    // The chosen grids are 2 x 1, 3 x 1 and 2 x 2; on a column of ranks each wall's
    // neighbourhood lies on one rank only, and the other ranks count nothing near it.
    assert_eq!(
        distributed(&s, 3, Some(RankGrid::new(1, 3).unwrap())),
        one,
        "1 x 3 ranks across the channel"
    );
    // Every rank holds one process' potential, bit for bit (its checkpointed state).
    let potentials = run_on_threads(3, |comm| {
        let mut d = DistributedSimulation::new(s.build().unwrap(), comm).unwrap();
        d.run(STEPS).unwrap();
        d.local().wall_force_potential().unwrap()
    });
    for (rank, p) in potentials.iter().enumerate() {
        assert_eq!(p, &learnt, "rank {rank}");
    }
}

#[test]
fn lees_edwards_is_bit_identical_on_1_to_4_ranks_in_one_column() {
    let s = scene("lees_edwards.toml");
    let one = serial(&s);
    for ranks in 1..=4 {
        assert_eq!(distributed(&s, ranks, None), one, "{ranks} ranks");
    }
    // The 16 x 16 box in cells of one cutoff: four rows of cells per rank.
    assert_eq!(
        RankGrid::for_sliding_ranks(4, (16, 16)).unwrap(),
        RankGrid::new(1, 4).unwrap()
    );
}

#[test]
fn lees_edwards_on_several_columns_of_ranks_is_refused_naming_the_grid() {
    let s = scene("lees_edwards.toml");
    let e = run_on_threads(2, |comm| {
        DistributedSimulation::with_grid(s.build().unwrap(), comm, RankGrid::new(2, 1).unwrap())
            .err()
            .map(|e| e.to_string())
    });
    let msg = e[0].clone().expect("refused");
    assert!(
        msg.contains("2 x 1") && msg.contains("single column"),
        "{msg}"
    );
    // More ranks than pairs of rows: no single column fits.
    let e = RankGrid::for_sliding_ranks(9, (16, 16))
        .unwrap_err()
        .to_string();
    assert!(e.contains("single column"), "{e}");
}

/// A membrane whose rest length is 0.4 of its bonds (they start at 2.5 l0): on every rank of a
/// distributed run the guard stops the first step with `Error::Unstable` naming the step, a
/// bead of the cell and the quantity "bond length".
#[test]
fn an_unstable_membrane_is_named_on_the_rank_that_finds_it() {
    use dpd_rbc::prelude::*;
    let build = || {
        let mut species = SpeciesTable::new();
        let plasma = species.add(Species::new("plasma"));
        let membrane = species.add(Species::new("membrane"));
        let shape = dpd_rbc::presets::deflated_shape(0.65, 80).unwrap();
        let l = dpd_rbc::membrane::ring::perimeter(&shape).unwrap() / shape.len() as f64;
        let mut cell = dpd_rbc::cells::CellConfig::new(shape, Vector::new(8.0, 8.0), membrane);
        cell.rest_length = Some(0.4 * l);
        cell.params.k_spring = 1.0;
        let m = InteractionMatrix::new()
            .with(plasma, plasma, PairParams::new(25.0, 4.5))
            .with(membrane, membrane, PairParams::new(0.0, 0.0))
            .with(membrane, plasma, PairParams::new(0.0, 4.5));
        Simulation::builder()
            .domain(Domain::periodic(16.0, 16.0).unwrap())
            .species(species)
            .interactions(m)
            .fill(plasma, 3.0)
            .cell(cell)
            .build()
            .unwrap()
    };
    let beads: Vec<ParticleId> = build().cells()[0].beads().to_vec();
    let errors = run_on_threads(2, |comm| {
        let mut d = DistributedSimulation::new(build(), comm).unwrap();
        d.step().err()
    });
    for e in errors {
        match e {
            Some(Error::Unstable {
                step,
                particle,
                quantity,
                ..
            }) => {
                assert_eq!(step, 1);
                assert_eq!(quantity, "bond length");
                assert!(beads.contains(&particle), "{particle:?} is not a bead");
            }
            other => panic!("expected Unstable, got {other:?}"),
        }
    }
}

/// Cells and sliding images together: a cell tank-treading in unbounded shear.
#[test]
fn a_cell_in_sliding_images_is_bit_identical_on_1_to_3_ranks() {
    let cell = dpd_rbc::presets::ShearCell {
        height: 12.0,
        length: 16.0,
        shear_rate: 0.4,
        boundary: dpd_rbc::presets::ShearBoundary::LeesEdwards,
        ..dpd_rbc::presets::ShearCell::default()
    };
    let (s, _) = cell.scene().unwrap();
    assert!(s.domain.as_ref().is_some_and(|d| d.sliding().is_some()));
    let one = serial(&s);
    for ranks in 1..=3 {
        assert_eq!(distributed(&s, ranks, None), one, "{ranks} ranks");
    }
}
