//! Bit-for-bit reproducibility: any thread count, and the `parallel` feature on or off, give the
//! same trajectory.

use dpd_rbc::prelude::*;

fn scene() -> Simulation {
    scene_of(12.0, 9.0)
}

fn scene_of(width: f64, height: f64) -> Simulation {
    let mut species = SpeciesTable::new();
    let s = species.add(Species::new("fluid"));
    Simulation::builder()
        .domain(Domain::periodic(width, height).unwrap())
        .species(species)
        .interactions(InteractionMatrix::uniform(PairParams::new(25.0, 45.0)))
        .fill(s, 6.0)
        .body_force(BodyForce::Uniform(Vector::new(0.02, 0.0)))
        .lambda(0.65)
        .seed(2024)
        .track_virial(true)
        .build()
        .unwrap()
}

/// FNV-1a over the bits of every particle's id, position and velocity, in id order.
fn fingerprint(sim: &Simulation) -> u64 {
    let p = sim.particles();
    let mut rows: Vec<(u32, [u64; 4])> = (0..p.len())
        .map(|k| {
            let (r, v) = (p.positions()[k], p.velocities()[k]);
            (
                p.ids()[k].0,
                [r.x.to_bits(), r.y.to_bits(), v.x.to_bits(), v.y.to_bits()],
            )
        })
        .collect();
    rows.sort_unstable_by_key(|r| r.0);
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for (id, bits) in rows {
        for w in std::iter::once(id as u64).chain(bits) {
            for b in w.to_le_bytes() {
                h = (h ^ b as u64).wrapping_mul(0x100_0000_01b3);
            }
        }
    }
    h
}

/// The trajectory after 150 steps, as a fingerprint. The same number must come out of every
/// build: `cargo test --release --test determinism` and
/// `cargo test --release --no-default-features --test determinism` both check it. If a change
/// alters the trajectory on purpose (a new kernel, another noise stream), update the constant
/// and say why in the commit.
const GOLDEN: u64 = 0x011a_7541_6231_aaab;

#[test]
fn same_trajectory_in_every_build() {
    let mut sim = scene();
    sim.run(150).unwrap();
    let f = fingerprint(&sim);
    assert_eq!(
        f, GOLDEN,
        "fingerprint {f:#018x} differs from the golden value {GOLDEN:#018x}"
    );
}

#[cfg(feature = "parallel")]
#[test]
fn same_trajectory_for_1_2_and_4_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = scene();
            sim.run(150).unwrap();
            (fingerprint(&sim), sim.pair_sums().virial_total.to_bits())
        })
    };
    let one = run(1);
    assert_eq!(run(2), one);
    assert_eq!(run(4), one);
}

/// A box large enough (21,600 particles) for the element-wise stages (cell sort, integrator,
/// wrap, guard) to run split across threads: same trajectory for 1, 2 and 4 threads and, through
/// the golden value, without the `parallel` feature.
const GOLDEN_LARGE: u64 = 0x6fb8_edc3_ccf2_09f2;

fn large_run() -> (u64, u64) {
    let mut sim = scene_of(60.0, 60.0);
    sim.run(20).unwrap();
    (fingerprint(&sim), sim.pair_sums().virial_total.to_bits())
}

#[test]
fn large_scene_same_trajectory_in_every_build() {
    let (f, _) = large_run();
    assert_eq!(
        f, GOLDEN_LARGE,
        "fingerprint {f:#018x} differs from the golden value {GOLDEN_LARGE:#018x}"
    );
}

#[cfg(feature = "parallel")]
#[test]
fn large_scene_same_trajectory_for_1_2_and_4_threads() {
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(large_run)
    };
    let one = run(1);
    assert_eq!(run(2), one);
    assert_eq!(run(4), one);
}
