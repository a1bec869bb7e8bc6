//! Structure-of-arrays particle store.
//!
//! Each particle has a position, a velocity, the force acting on it, a stable [`ParticleId`]
//! and a [`SpeciesId`]. Storage order is an implementation detail: the simulation reorders
//! particles by cell for locality, so identify a particle by its id, never by its index.
//! `Particles::permute` moves every per-particle field together so the arrays can never fall
//! out of step.

use serde::{Deserialize, Serialize};

use crate::math::Vector;

pub(crate) use crate::ids::with_species_names;
pub use crate::ids::{ParticleId, SpeciesId};

/// Particle data, one array per field (positions in `r_c`, velocities in `r_c / t_DPD`, forces
/// in `kT / r_c`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Particles {
    pub(crate) position: Vec<Vector>,
    pub(crate) velocity: Vec<Vector>,
    pub(crate) force: Vec<Vector>,
    pub(crate) id: Vec<ParticleId>,
    pub(crate) species: Vec<SpeciesId>,
    /// Velocity predicted by the integrator for the force evaluation (Groot–Warren `v~`);
    /// empty when the integrator does not need it (lambda = 1/2).
    pub(crate) predicted_velocity: Vec<Vector>,
    /// Positions at the start of the step, for the membrane barrier's sweep; empty in scenes
    /// without cells. Scratch of the step, not state: checkpoints leave it out.
    #[serde(skip)]
    pub(crate) previous_position: Vec<Vector>,
}

impl Particles {
    /// Number of particles.
    #[inline]
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// `true` if there are no particles.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Positions (`r_c`), in storage order.
    pub fn positions(&self) -> &[Vector] {
        &self.position
    }

    /// Velocities (`r_c / t_DPD`), in storage order.
    pub fn velocities(&self) -> &[Vector] {
        &self.velocity
    }

    /// Total forces of the last evaluation (`kT / r_c`), in storage order.
    pub fn forces(&self) -> &[Vector] {
        &self.force
    }

    /// Stable ids, in storage order.
    pub fn ids(&self) -> &[ParticleId] {
        &self.id
    }

    /// Species, in storage order.
    pub fn species(&self) -> &[SpeciesId] {
        &self.species
    }

    /// Reserves room for `additional` more particles in every array that [`push`](Self::push)
    /// fills (build time: the arrays are then allocated once, not doubled as they grow).
    pub(crate) fn reserve(&mut self, additional: usize) {
        self.position.reserve(additional);
        self.velocity.reserve(additional);
        self.force.reserve(additional);
        self.id.reserve(additional);
        self.species.reserve(additional);
    }

    pub(crate) fn push(
        &mut self,
        id: ParticleId,
        species: SpeciesId,
        position: Vector,
        velocity: Vector,
    ) {
        self.position.push(position);
        self.velocity.push(velocity);
        self.force.push(Vector::ZERO);
        self.id.push(id);
        self.species.push(species);
    }

    /// Keeps the particles for which `keep(k)` is true, in every field (the predicted velocity
    /// and the previous positions too, where they are held).
    pub(crate) fn retain(&mut self, mut keep: impl FnMut(usize) -> bool) {
        let flags: Vec<bool> = (0..self.len()).map(&mut keep).collect();
        fn filter<T>(field: &mut Vec<T>, flags: &[bool]) {
            let mut k = 0;
            field.retain(|_| (flags[k], k += 1).0);
        }
        filter(&mut self.position, &flags);
        filter(&mut self.velocity, &flags);
        filter(&mut self.force, &flags);
        filter(&mut self.id, &flags);
        filter(&mut self.species, &flags);
        if !self.predicted_velocity.is_empty() {
            filter(&mut self.predicted_velocity, &flags);
        }
        if !self.previous_position.is_empty() {
            filter(&mut self.previous_position, &flags);
        }
    }

    /// Keeps the particles of the index ranges `keep` (ascending, disjoint) and drops the
    /// rest, in every field: each range is moved down whole (one `copy_within` per range and
    /// field), so dropping a distributed run's halo costs a memory move of what stays, not a
    /// test per particle.
    pub(crate) fn keep_ranges(&mut self, keep: &[std::ops::Range<usize>]) {
        fn compact<T: Copy>(field: &mut Vec<T>, keep: &[std::ops::Range<usize>]) {
            let mut to = 0;
            for r in keep {
                if r.start != to {
                    field.copy_within(r.clone(), to);
                }
                to += r.len();
            }
            field.truncate(to);
        }
        compact(&mut self.position, keep);
        compact(&mut self.velocity, keep);
        compact(&mut self.force, keep);
        compact(&mut self.id, keep);
        compact(&mut self.species, keep);
        if !self.predicted_velocity.is_empty() {
            compact(&mut self.predicted_velocity, keep);
        }
        if !self.previous_position.is_empty() {
            compact(&mut self.previous_position, keep);
        }
    }

    /// Appends a particle with its predicted velocity, for particles that arrive during a
    /// step; `predicted` is `Some` exactly when the store holds that field (the integrator
    /// needs a prediction).
    pub(crate) fn push_moving(
        &mut self,
        id: ParticleId,
        species: SpeciesId,
        position: Vector,
        velocity: Vector,
        predicted: Option<Vector>,
    ) {
        self.push(id, species, position, velocity);
        if let Some(v) = predicted {
            self.predicted_velocity.push(v);
        }
    }

    /// Reorders every per-particle field so that new index `k` holds old index `order[k]`,
    /// except the forces, which the caller recomputes after sorting (they are left as they
    /// were, no longer matching their particles).
    ///
    /// `order` must be a permutation of `0..len()`; `scratch` is reused between calls.
    pub(crate) fn permute(&mut self, order: &[u32], scratch: &mut Scratch) {
        debug_assert_eq!(order.len(), self.len());
        permute_field(&mut self.position, order, &mut scratch.vectors);
        permute_field(&mut self.velocity, order, &mut scratch.vectors);
        if !self.predicted_velocity.is_empty() {
            permute_field(&mut self.predicted_velocity, order, &mut scratch.vectors);
        }
        if !self.previous_position.is_empty() {
            permute_field(&mut self.previous_position, order, &mut scratch.vectors);
        }
        permute_field(&mut self.id, order, &mut scratch.ids);
        permute_field(&mut self.species, order, &mut scratch.species);
    }
}

/// Reusable buffers for [`Particles::permute`].
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    vectors: Vec<Vector>,
    ids: Vec<ParticleId>,
    species: Vec<SpeciesId>,
}

fn permute_field<T: Copy + Send + Sync>(field: &mut Vec<T>, order: &[u32], scratch: &mut Vec<T>) {
    crate::parallel::gather_into(scratch, field, order);
    std::mem::swap(field, scratch);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permute_moves_all_fields_but_the_forces_together() {
        let mut p = Particles::default();
        for k in 0..5u32 {
            let f = k as f64;
            p.push(
                ParticleId(k),
                SpeciesId(k as u16 % 2),
                Vector::new(f, 0.0),
                Vector::new(0.0, f),
            );
        }
        let mut s = Scratch::default();
        p.permute(&[3, 1, 4, 0, 2], &mut s);
        for k in 0..5 {
            let f = p.id[k].0 as f64;
            assert_eq!(p.position[k].x, f);
            assert_eq!(p.velocity[k].y, f);
            assert_eq!(p.species[k].0 as u32, p.id[k].0 % 2);
        }
        assert_eq!(p.id[0], ParticleId(3));
    }
}
