//! A run decomposed over ranks is the run of one process, bit for bit: the whole state (every
//! particle's id, species, position, velocity and force, in id order) after 500 steps has the
//! same fingerprint for 1, 2, 3 and 4 ranks (threads standing in for MPI processes; the same
//! decomposition runs under `mpirun` with the `mpi` feature, see `.ci/run`).

use dpd_rbc::distributed::{DistributedSimulation, GatheredParticles, RankGrid, run_on_threads};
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

#[test]
fn scenes_that_are_not_yet_distributed_are_refused_naming_the_part() {
    let s = scene("parachute.toml");
    let e = run_on_threads(2, |comm| {
        DistributedSimulation::new(s.build().unwrap(), comm)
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
