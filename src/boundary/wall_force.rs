//! An adaptive near-wall force that flattens the fluid density next to frozen walls.
//!
//! A fluid particle within `r_c` of a frozen wall has part of its cutoff disc filled by wall
//! particles that do not relax like fluid, and bounce-back adds a hard reflection at the
//! interface: the density piles up in the first bin (7.5 against 6 for the paper's fluid,
//! docs/validation.md). Following the adaptive boundary forces of Fedosov & Karniadakis
//! (J. Comput. Phys. 228, 1157 (2009)), each wall pushes every mobile particle within `range` of
//! its interface along the normal with a force `F(h) = -dU/dh` of the distance `h`, where the
//! potential `U` is learnt from the density by iterative Boltzmann inversion:
//!
//! ```text
//! U_b <- U_b + g kT ln(rho_b / rho_bulk)       every `interval` steps, for `adapt_steps` steps
//! ```
//!
//! (`rho_b` the density in bin `b` of `h`, each wall with its own potential since the two are
//! different random packings; `rho_bulk` the density farther than `range` from both walls; `g`
//! the gain). In the ideal-gas limit `rho(h) ~ exp(-U(h)/kT)`, so a
//! gain of 1 would flatten the profile in one update; interactions make it iterative. `U` is
//! piecewise linear between the bin centres and falls to zero at `h = range`, so the force is
//! piecewise constant. It acts only along y: it exchanges no x momentum with the fluid and
//! leaves the shear stress on the walls to the wall particles and bounce-back.

use serde::{Deserialize, Serialize};

use super::WallGeometry;
use crate::effects::{Effect, Stage, WorkCounters};
use crate::error::{Error, Result};
use crate::forces::Force;
use crate::forces::reduction::{GlobalReduction, OneProcess};
use crate::math::{Real, Vector};
use crate::system::System;

/// Settings of the adaptive near-wall force (see the module docs). In a scene file every field
/// may be left out for its default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AdaptiveWallForce {
    /// Distance from each interface over which the force acts (`r_c`).
    pub range: Real,
    /// Bins of `h` in `[0, range)`.
    pub bins: usize,
    /// Steps between updates of the potential (the density is sampled every step).
    pub interval: u64,
    /// Gain `g` of each update, in `(0, 1]`.
    pub gain: Real,
    /// Steps after which the potential stops adapting and stays fixed (measure after this).
    pub adapt_steps: u64,
}

impl Default for AdaptiveWallForce {
    /// One `r_c`, 8 bins, an update every 500 steps at gain 1, adapting for 10,000 steps (the
    /// paper's fluid in an 8 x 10 channel: largest density deviation 3.6 % against 17 % for plain
    /// walls, tests/channel.rs).
    fn default() -> Self {
        Self {
            range: 1.0,
            bins: 8,
            interval: 500,
            gain: 1.0,
            adapt_steps: 10000,
        }
    }
}

impl AdaptiveWallForce {
    pub(crate) fn validate(&self, channel_height: Real) -> Result<()> {
        if !(self.range.is_finite() && self.range > 0.0 && 2.0 * self.range < channel_height) {
            return Err(Error::invalid(
                "wall force range",
                self.range,
                format!(
                    "must be positive and leave a bulk between the walls (channel height {channel_height})"
                ),
            ));
        }
        if self.bins == 0 {
            return Err(Error::invalid("wall force bins", 0, "must be at least 1"));
        }
        if self.interval == 0 {
            return Err(Error::invalid(
                "wall force interval",
                0,
                "must be at least 1 step",
            ));
        }
        if !(self.gain > 0.0 && self.gain <= 1.0) {
            return Err(Error::invalid(
                "wall force gain",
                self.gain,
                "must lie in (0, 1]",
            ));
        }
        Ok(())
    }
}

/// The adaptive near-wall force of a walled channel as a [`Force`] of the step (see the module
/// docs): the learnt potentials and the density counts of the current window.
#[derive(Debug, Clone, PartialEq)]
pub struct NearWallForce {
    geometry: WallGeometry,
    learnt: Learnt,
    applications: u64,
}

/// What the force has learnt (checkpointed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Learnt {
    settings: AdaptiveWallForce,
    /// `U` at the bin centres (`kT`), lower and upper wall.
    potential: [Vec<Real>; 2],
    counts: [Vec<u64>; 2],
    bulk_count: u64,
    window: u64,
    steps: u64,
}

impl NearWallForce {
    /// The force with `settings` next to the interfaces of `geometry`, starting from `U = 0`.
    pub fn new(settings: AdaptiveWallForce, geometry: WallGeometry) -> Self {
        Self {
            geometry,
            learnt: Learnt::new(settings),
            applications: 0,
        }
    }

    /// `(h, U(h))` at the bin centres (`r_c`, `kT`) of the lower (`0`) or upper (`1`) wall.
    pub fn potential(&self, side: usize) -> Vec<(Real, Real)> {
        self.learnt.potential(side)
    }

    /// `true` while the potential still adapts.
    pub fn adapting(&self) -> bool {
        self.learnt.adapting()
    }
}

impl NearWallForce {
    /// [`Force::prepare`] with the density counts of this step summed over the ranks by
    /// `global` before they enter the window (see [`crate::forces::reduction`]): each rank
    /// counts the mobile particles it owns, so after the sum every rank holds one process'
    /// counts and learns one process' potential.
    pub(crate) fn prepare_reduced<G: GlobalReduction + ?Sized>(
        &mut self,
        system: &System,
        global: &mut G,
    ) -> Result<()> {
        if !self.learnt.adapting() {
            return Ok(());
        }
        let (inv_mass, species) = (&system.inv_mass, &system.particles.species);
        let mobile = |k: usize| inv_mass[species[k].index()] != 0.0 && global.owns(system, k);
        let mut step = self
            .learnt
            .count(&self.geometry, mobile, &system.particles.position);
        global.sum_counts(&mut step)?;
        self.learnt.add_counts(&step);
        self.learnt.close_step(&self.geometry, system.kt);
        Ok(())
    }
}

impl Force for NearWallForce {
    fn name(&self) -> &'static str {
        "near-wall-force"
    }

    fn effects(&self) -> Vec<Effect> {
        vec![Effect::WallForce]
    }

    fn stage(&self) -> Stage {
        Stage::WallForce
    }

    fn prepare(&mut self, system: &System) -> Result<()> {
        self.prepare_reduced(system, &mut OneProcess)
    }

    fn add_forces(&mut self, system: &System, force: &mut [Vector]) -> Result<()> {
        let (inv_mass, species) = (&system.inv_mass, &system.particles.species);
        let mobile = |k: usize| inv_mass[species[k].index()] != 0.0;
        self.applications +=
            self.learnt
                .apply(&self.geometry, mobile, &system.particles.position, force);
        Ok(())
    }

    fn count_work(&self, counters: &mut WorkCounters) {
        counters.wall_force_applications += self.applications;
    }

    fn save_state(&self) -> Option<serde_json::Value> {
        serde_json::to_value((&self.learnt, self.applications)).ok()
    }

    fn load_state(&mut self, state: serde_json::Value) -> Result<()> {
        let (learnt, applications): (Learnt, u64) =
            serde_json::from_value(state).map_err(|e| Error::part_state(self.name(), e))?;
        if learnt.settings != self.learnt.settings {
            return Err(Error::part_state(
                self.name(),
                "its settings differ from the scene's",
            ));
        }
        let bins = learnt.settings.bins;
        for side in 0..2 {
            if learnt.potential[side].len() != bins || learnt.counts[side].len() != bins {
                return Err(Error::part_state(
                    self.name(),
                    format!(
                        "{} potential values and {} counts for {bins} bins",
                        learnt.potential[side].len(),
                        learnt.counts[side].len()
                    ),
                ));
            }
            if learnt.potential[side].iter().any(|u| !u.is_finite()) {
                return Err(Error::part_state(self.name(), "a potential is not finite"));
            }
        }
        self.learnt = learnt;
        self.applications = applications;
        Ok(())
    }
}

impl Learnt {
    fn new(settings: AdaptiveWallForce) -> Self {
        Self {
            settings,
            potential: [vec![0.0; settings.bins], vec![0.0; settings.bins]],
            counts: [vec![0; settings.bins], vec![0; settings.bins]],
            bulk_count: 0,
            window: 0,
            steps: 0,
        }
    }

    fn width(&self) -> Real {
        self.settings.range / self.settings.bins as Real
    }

    /// `(h, U(h))` at the bin centres (`r_c`, `kT`) of the lower (`0`) or upper (`1`) wall.
    fn potential(&self, side: usize) -> Vec<(Real, Real)> {
        let w = self.width();
        self.potential[side]
            .iter()
            .enumerate()
            .map(|(b, &u)| ((b as Real + 0.5) * w, u))
            .collect()
    }

    /// `true` while the potential still adapts.
    fn adapting(&self) -> bool {
        self.steps < self.settings.adapt_steps
    }

    /// The force along +h (away from wall `side`) at distance `h` (`kT / r_c`).
    fn force_at(&self, side: usize, h: Real) -> Real {
        let w = self.width();
        let u = &self.potential[side];
        let n = u.len();
        // Segment between centres c_b and c_{b+1}; the last one runs to U = 0 at `range`.
        let b = ((h / w) - 0.5).floor().max(0.0) as usize;
        if b + 1 < n {
            -(u[b + 1] - u[b]) / w
        } else {
            u[n - 1] / (0.5 * w)
        }
    }

    /// Adds the force to every mobile particle within `range` of an interface.
    fn apply(
        &self,
        g: &WallGeometry,
        mobile: impl Fn(usize) -> bool,
        position: &[Vector],
        force: &mut [Vector],
    ) -> u64 {
        let range = self.settings.range;
        let mut applied = 0;
        for k in 0..position.len() {
            let y = position[k].y;
            let (side, h, sign) = if y - g.lower < g.upper - y {
                (0, y - g.lower, 1.0)
            } else {
                (1, g.upper - y, -1.0)
            };
            if h < range && mobile(k) {
                force[k].y += sign * self.force_at(side, h.max(0.0));
                applied += 1;
            }
        }
        applied
    }

    /// This step's counts of the mobile particles (those `mobile` accepts) by distance from
    /// the nearer wall: the bins of the lower wall, those of the upper, then the bulk.
    fn count(
        &self,
        g: &WallGeometry,
        mobile: impl Fn(usize) -> bool,
        position: &[Vector],
    ) -> Vec<u64> {
        let (range, w, bins) = (self.settings.range, self.width(), self.settings.bins);
        let mut counts = vec![0u64; 2 * bins + 1];
        for (k, r) in position.iter().enumerate() {
            let (side, h) = if r.y - g.lower < g.upper - r.y {
                (0, r.y - g.lower)
            } else {
                (1, g.upper - r.y)
            };
            if h.is_nan() || h < 0.0 || !mobile(k) {
                continue;
            }
            if h < range {
                let b = ((h / w) as usize).min(bins - 1);
                counts[side * bins + b] += 1;
            } else {
                counts[2 * bins] += 1;
            }
        }
        counts
    }

    /// Adds one step's counts (in the layout of [`count`](Self::count)) to the window.
    fn add_counts(&mut self, step: &[u64]) {
        let bins = self.settings.bins;
        for side in 0..2 {
            for (c, s) in self.counts[side].iter_mut().zip(&step[side * bins..]) {
                *c += s;
            }
        }
        self.bulk_count += step[2 * bins];
    }

    /// Ends a sampled step: every `interval` steps updates the potential from the window's
    /// counts and starts a new window.
    fn close_step(&mut self, g: &WallGeometry, kt: Real) {
        let (range, w) = (self.settings.range, self.width());
        self.window += 1;
        self.steps += 1;
        if self.window == self.settings.interval {
            // Densities per unit height: a bin covers w, the bulk H - 2 range.
            let bulk = self.bulk_count as Real / (g.channel_height() - 2.0 * range);
            if bulk > 0.0 {
                for side in 0..2 {
                    for (u, &c) in self.potential[side].iter_mut().zip(&self.counts[side]) {
                        let ratio = (c as Real / w / bulk).clamp(0.1, 10.0);
                        *u += self.settings.gain * kt * ratio.ln();
                    }
                }
            }
            self.counts.iter_mut().flatten().for_each(|c| *c = 0);
            self.bulk_count = 0;
            self.window = 0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_is_minus_the_slope_of_the_piecewise_linear_potential() {
        let mut s = Learnt::new(AdaptiveWallForce {
            range: 1.0,
            bins: 4,
            ..AdaptiveWallForce::default()
        });
        s.potential[1] = vec![2.0, 1.0, 0.5, 0.25];
        // Centres 0.125, 0.375, 0.625, 0.875; U falls to 0 at h = 1.
        assert_eq!(s.force_at(1, 0.0), 4.0);
        assert_eq!(s.force_at(1, 0.2), 4.0);
        assert_eq!(s.force_at(1, 0.5), 2.0);
        assert_eq!(s.force_at(1, 0.7), 1.0);
        assert_eq!(s.force_at(1, 0.9), 2.0);
        assert_eq!(s.force_at(0, 0.5), 0.0);
    }
}
