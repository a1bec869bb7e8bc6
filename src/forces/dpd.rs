//! The DPD pair force as a [`Force`] of the step.

use serde::{Deserialize, Serialize};

use super::Force;
use crate::dpd::{DpdPairForces, Kernel, PairSums};
use crate::effects::{Effect, Stage, WorkCounters};
use crate::error::{Error, Result};
use crate::guard::{self, EffectLimit};
use crate::math::Vector;
use crate::system::System;

/// The DPD pair forces (eqs 7-12: conservative, dissipative and random), evaluated once per
/// pair over the half-stencil traversal, bit-identical for any thread count. Always the first
/// force of a simulation: it writes every particle's force (the traversal's first phase clears
/// what it owns), so the step needs no clearing pass.
#[derive(Debug, Clone)]
pub struct DpdForce {
    pairs: DpdPairForces,
    track_virial: bool,
    work: DpdWork,
}

/// What a checkpoint keeps of the DPD force: the sums of the last evaluation and the counts.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
struct DpdWork {
    sums: PairSums,
    pair_evaluations: u64,
    noise_draws: u64,
}

impl DpdForce {
    /// The force for resolved coefficients; `track_virial` sums the virials every evaluation.
    pub(crate) fn new(pairs: DpdPairForces, track_virial: bool) -> Self {
        Self {
            pairs,
            track_virial,
            work: DpdWork::default(),
        }
    }

    /// The coefficients, cutoff and terms.
    pub fn pairs(&self) -> &DpdPairForces {
        &self.pairs
    }

    /// Whether every evaluation sums the virials.
    pub fn tracks_virial(&self) -> bool {
        self.track_virial
    }

    /// The sums (virials, counts) of the last evaluation; the virials are zero unless tracked.
    pub fn last_sums(&self) -> PairSums {
        self.work.sums
    }

    /// The conservative virial `sum_{i<j} r_ij . F^C_ij` of `system`'s current positions
    /// (`kT`): the last evaluation's when tracked, otherwise a pair pass of the conservative
    /// force alone (the same pairs, products and order, so the same bits).
    pub fn conservative_virial(&self, system: &System) -> f64 {
        if self.track_virial {
            return self.work.sums.virial_conservative;
        }
        let frozen = system.frozen_species();
        let input = system.pair_input(&system.particles.velocity, &frozen, true);
        let mut scratch = vec![Vector::ZERO; system.particles.len()];
        self.pairs
            .pair_forces(
                &input,
                system.cell_list(),
                &mut scratch,
                Kernel::ConservativeOnly,
            )
            .virial_conservative
    }
}

impl DpdForce {
    /// Evaluates the last sums again over `system` when the force tracks its virials (a
    /// distributed run's whole state gathered on one rank: the same pairs in the same order
    /// give one process' sums); the counters stay.
    pub(crate) fn refresh_sums(&mut self, system: &System) {
        if !self.track_virial {
            return;
        }
        let frozen = system.frozen_species();
        let input = system.pair_input(system.force_velocities(), &frozen, true);
        let mut scratch = vec![Vector::ZERO; system.particles.len()];
        self.work.sums =
            self.pairs
                .pair_forces(&input, system.cell_list(), &mut scratch, Kernel::Full);
    }
}

impl Force for DpdForce {
    fn name(&self) -> &'static str {
        "dpd"
    }

    fn effects(&self) -> Vec<Effect> {
        let t = self.pairs.terms();
        [
            (t.conservative, Effect::DpdConservative),
            (t.dissipative, Effect::DpdDissipative),
            (t.random, Effect::DpdRandom),
        ]
        .into_iter()
        .filter_map(|(on, e)| on.then_some(e))
        .collect()
    }

    fn stage(&self) -> Stage {
        Stage::DpdPairs
    }

    fn overwrites(&self) -> bool {
        true
    }

    fn conserves_momentum(&self) -> bool {
        true
    }

    fn add_forces(&mut self, system: &System, force: &mut [Vector]) -> Result<()> {
        let frozen = system.frozen_species();
        let input = system.pair_input(system.force_velocities(), &frozen, self.track_virial);
        let sums = self
            .pairs
            .pair_forces(&input, system.cell_list(), force, Kernel::Full);
        self.work.pair_evaluations += sums.pair_evaluations;
        self.work.noise_draws += sums.noise_draws;
        self.work.sums = sums;
        Ok(())
    }

    fn limits(&self, system: &System, dt: f64) -> Result<Vec<EffectLimit>> {
        let density = system.density();
        let present = system.present_species();
        let species = &system.species;
        let mut limits = Vec::new();
        let ids: Vec<_> = species.iter().map(|(id, _)| id).collect();
        for (a, &i) in ids.iter().enumerate() {
            for &j in &ids[a..] {
                let ims = system.inverse_mass(i) + system.inverse_mass(j);
                if !(present[i.index()] && present[j.index()]) || ims == 0.0 {
                    continue;
                }
                let c = self.pairs.coefficients(i, j);
                let pair = format!("{}-{}", species.get(i)?.name, species.get(j)?.name);
                if c.gamma > 0.0 {
                    limits.push(guard::friction_limit(
                        format!("DPD friction {pair}"),
                        c.gamma,
                        density,
                        ims,
                        dt,
                    ));
                }
                if c.a != 0.0 {
                    limits.push(guard::repulsion_limit(
                        format!("DPD repulsion {pair} (advisory)"),
                        c.a,
                        density,
                        ims,
                        dt,
                    ));
                }
            }
        }
        // A fluid particle at a membrane feels its own fluid's friction and the bead line's.
        for (k, cell) in system.cells.iter().enumerate() {
            let b = cell.membrane;
            let l0 = cell.reference_perimeter / cell.beads.len().max(1) as f64;
            for &f in &ids {
                let gamma_fb = self.pairs.coefficients(f, b).gamma;
                if f == b || !present[f.index()] || !system.is_mobile(f) || gamma_fb <= 0.0 {
                    continue;
                }
                let own = self.pairs.coefficients(f, f).gamma * density * std::f64::consts::PI
                    / 12.0
                    * 2.0
                    * system.inverse_mass(f);
                let line =
                    gamma_fb / (3.0 * l0) * (system.inverse_mass(f) + system.inverse_mass(b));
                limits.push(guard::membrane_friction_limit(
                    format!(
                        "DPD friction of {} at the membrane of cell {k} (advisory)",
                        species.get(f)?.name
                    ),
                    own + line,
                    dt,
                ));
            }
        }
        Ok(limits)
    }

    fn count_work(&self, counters: &mut WorkCounters) {
        counters.pair_evaluations += self.work.pair_evaluations;
        counters.noise_draws += self.work.noise_draws;
    }

    fn save_state(&self) -> Option<serde_json::Value> {
        serde_json::to_value(self.work).ok()
    }

    fn load_state(&mut self, state: serde_json::Value) -> Result<()> {
        self.work = serde_json::from_value(state).map_err(|e| Error::part_state(self.name(), e))?;
        Ok(())
    }
}
