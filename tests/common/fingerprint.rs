//! A 64-bit fingerprint of a simulation's whole observable state, built from the crate's public
//! accessors only, so that the same function gives the same number before and after an internal
//! refactor that keeps the trajectory.
//!
//! FNV-1a 64 over, in this order (every float as its IEEE-754 bits, every integer as a
//! little-endian `u64`):
//!
//! 1. the particle count, then per particle in id order: id, species index, position `x, y`,
//!    velocity `x, y`, force `x, y`;
//! 2. the step count;
//! 3. the barrier counters (candidates, sweeps, bounces, sticks, leaks);
//! 4. the lost-particle count;
//! 5. the wall impulses (a 0/1 tag, then lower `x, y` and upper `x, y` when there are walls);
//! 6. the adaptive near-wall force's learnt potentials (a 0/1 tag, then per wall the bin count
//!    and each bin's `h, U(h)`);
//! 7. the pair virials of the last evaluation (conservative, total; zero unless tracked);
//! 8. the cell count, then per cell its bead count, the bead ids in ring order and the bead
//!    positions in ring order as the unwrapped chain of `Simulation::cell_beads`.
//!
//! The Groot–Warren predicted velocity has no public accessor and is left out; it enters the
//! forces of every step, so a change in it shows in the hashed forces and later trajectory.
//! Effort counters (pair evaluations, noise draws, work counters) and timings are left out on
//! purpose: they describe how the step was computed, not the state.

use dpd_rbc::Simulation;

/// FNV-1a 64 over little-endian words.
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Self::new()
    }
}

impl Fnv {
    /// The FNV-1a 64 offset basis.
    pub fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    /// Hashes the eight little-endian bytes of `w`.
    pub fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x100_0000_01b3);
        }
    }

    /// Hashes the bits of `x`.
    pub fn real(&mut self, x: f64) {
        self.word(x.to_bits());
    }

    /// Hashes the bits of `v.x` then `v.y`.
    pub fn vector(&mut self, v: dpd_rbc::math::Vector) {
        self.real(v.x);
        self.real(v.y);
    }

    /// The hash so far.
    pub fn finish(&self) -> u64 {
        self.0
    }
}

/// The fingerprint of `sim` (see the module documentation for what it covers).
pub fn fingerprint(sim: &Simulation) -> u64 {
    let mut h = Fnv::new();
    let p = sim.particles();
    let mut order: Vec<usize> = (0..p.len()).collect();
    // Storage order is the cell sort's business; the id is the particle's identity.
    order.sort_unstable_by_key(|&k| p.ids()[k]);
    h.word(p.len() as u64);
    for k in order {
        h.word(p.ids()[k].0 as u64);
        h.word(p.species()[k].index() as u64);
        h.vector(p.positions()[k]);
        h.vector(p.velocities()[k]);
        h.vector(p.forces()[k]);
    }
    h.word(sim.step_count());
    let b = sim.barrier_stats();
    for w in [b.candidates, b.sweeps, b.bounces, b.sticks, b.leaks] {
        h.word(w);
    }
    h.word(sim.lost_particles());
    match sim.wall_impulses() {
        Some([lower, upper]) => {
            h.word(1);
            h.vector(lower);
            h.vector(upper);
        }
        None => h.word(0),
    }
    match sim.wall_force_potential() {
        Some(walls) => {
            h.word(1);
            for bins in walls {
                h.word(bins.len() as u64);
                for (d, u) in bins {
                    h.real(d);
                    h.real(u);
                }
            }
        }
        None => h.word(0),
    }
    let sums = sim.pair_sums();
    h.real(sums.virial_conservative);
    h.real(sums.virial_total);
    h.word(sim.cells().len() as u64);
    for (c, cell) in sim.cells().iter().enumerate() {
        h.word(cell.beads().len() as u64);
        for id in cell.beads() {
            h.word(id.0 as u64);
        }
        for r in sim.cell_beads(c).unwrap_or_default() {
            h.vector(r);
        }
    }
    h.finish()
}
