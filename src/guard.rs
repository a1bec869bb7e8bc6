//! Numerical stability: the time-step limits of a scene ([`StabilityReport`], checked at build
//! time) and the run-time checks of the stability guard ([`Simulation::step`] runs them every
//! `guard_interval` steps; a violation stops the run with [`Error::Unstable`]).
//!
//! **Time-step limits.** Each stiff effect has a rate `w` (1 / t_DPD) and is stable for
//! `w dt` below a bound of order one:
//!
//! - *DPD friction* between species `i` and `j`: the relative velocity of a pair relaxes at
//!   `w_ij = gamma_ij rho pi / 12 (1/m_i + 1/m_j)`, where `rho` is the number density of the
//!   scene (all particles over the box area) and `pi / 12 = (1/2) int_0^1 (1 - r)^2 2 pi r dr` is
//!   the angular average of the 2-D weight `w_D = (1 - r / r_c)^2`. Measured (rho 6, gamma 45,
//!   `w = 141.4`): kT within 0.3 % at dt 0.01 (`w dt = 1.41`), +1.4 % at dt 0.014 (`w dt = 1.98`,
//!   the edge), +50 % at dt 0.02 (`w dt = 2.83`) (`docs/validation.md`). The builder refuses
//!   `w dt >` [`FRICTION_PHASE_LIMIT`] = 2.
//! - *Membrane bonds*, sub-stepped: the highest bond frequency
//!   [`omega_max`](crate::membrane::MembraneModel::omega_max) per sub-step `h = dt / n`.
//!   Velocity-Verlet is stable for `omega_max h < 2` ([`MEMBRANE_PHASE_LIMIT`], refused above);
//!   automatic sub-steps keep it at [`AUTO_SUBSTEP_PHASE`](crate::cells::AUTO_SUBSTEP_PHASE).
//! - *DPD friction at a membrane* (advisory, not enforced): a fluid particle touching a
//!   membrane of bead spacing `l0` feels its own fluid's friction plus the bead line's,
//!   `w = gamma_ff rho pi / 6 / m_f + gamma_fb / (3 l0) (1/m_f + 1/m_b)`. In the paper's channel
//!   (N = 80, l0 = 0.24) `w dt = 1.91`; with N = 160 (`l0 = 0.12`) it is 2.41 and the run blows
//!   up within 10 steps (`examples/accuracy_cost.rs`); but a membrane of unit-mass beads in
//!   `tests/cell_coupling.rs` (2.24) runs, so the estimate is not enforced.
//! - *DPD repulsion* (advisory, not enforced): a particle caged by its neighbours oscillates at
//!   about `omega_ij = sqrt(a_ij rho pi / 2 (1/m_i + 1/m_j))`; reported with the bound 2 but
//!   never refused (it is far from limiting at the paper's a = 25: `dt < 0.09`).
//!
//! **Run-time checks** (every guard step): non-finite position, velocity or force;
//! displacement `|v| dt` above `max_displacement r_c`; a membrane bond longer than
//! [`BOND_STRETCH_LIMIT`] `l0` or shorter than [`BOND_COMPRESSION_LIMIT`] `l0`; a
//! self-intersecting membrane ([`crate::membrane::ring::check_simple`]).
//!
//! **The last good state** (opt-in, `SimulationBuilder::keep_last_good_state(true)`: 36 bytes
//! per particle, about a third of a fluid's footprint). After every guard step that passes,
//! the positions and velocities are copied into a [`GoodState`]
//! ([`Simulation::last_good_state`]); when a step fails, the
//! particles hold the failed step's values and the `GoodState` holds those of the last step that
//! passed the guard (`guard_interval` steps earlier at most).
//!
//! [`Simulation::step`]: crate::Simulation::step
//! [`Simulation::last_good_state`]: crate::Simulation::last_good_state

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::forcing::BodyForce;
use crate::math::{Real, Vector};
use crate::particles::{ParticleId, Particles};
use crate::system::System;

/// Largest `w dt` of the DPD friction the builder accepts (see the module docs).
pub const FRICTION_PHASE_LIMIT: Real = 2.0;
/// Largest `omega_max dt / n` of a membrane the builder accepts (velocity-Verlet bound).
pub const MEMBRANE_PHASE_LIMIT: Real = 2.0;
/// The guard stops a run when a membrane bond is longer than this many rest lengths `l0`.
pub const BOND_STRETCH_LIMIT: Real = 2.0;
/// The guard stops a run when a membrane bond is shorter than this many rest lengths `l0`.
pub const BOND_COMPRESSION_LIMIT: Real = 0.25;

/// The stability guard's settings (a scene file's `[guard]` table; every key optional).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GuardSettings {
    /// Largest displacement per step, as a fraction of `r_c`, before the run is stopped.
    pub max_displacement: Real,
    /// Check every this many steps (0 switches the guard off).
    pub interval: u64,
    /// Keep the last good state ([`GoodState`]; 36 bytes per particle).
    pub keep_last_good: bool,
}

impl Default for GuardSettings {
    /// A quarter of `r_c` per step, checked every step, no copy kept.
    fn default() -> Self {
        Self {
            max_displacement: crate::defaults::MAX_DISPLACEMENT,
            interval: crate::defaults::GUARD_INTERVAL,
            keep_last_good: false,
        }
    }
}

/// One stiff effect of a scene and the time step it allows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EffectLimit {
    /// What it is, e.g. `"DPD friction plasma-plasma"`, `"membrane of cell 0"`.
    pub effect: String,
    /// Its rate `w` (1 / t_DPD): friction rate or highest angular frequency.
    pub rate: Real,
    /// The step it is integrated with (t_DPD): `dt`, or `dt / n` for a sub-stepped membrane.
    pub step: Real,
    /// `rate * step`, the dimensionless phase per step.
    pub phase: Real,
    /// The largest stable phase.
    pub phase_limit: Real,
    /// The largest outer `dt` at which `phase <= phase_limit` (t_DPD).
    pub dt_limit: Real,
    /// `true` if the builder refuses a scene beyond `phase_limit`.
    pub enforced: bool,
}

impl EffectLimit {
    /// An effect of rate `rate` integrated with step `step`, stable for `rate * step <=
    /// phase_limit`.
    fn new(effect: String, rate: Real, step: Real, phase_limit: Real, enforced: bool) -> Self {
        Self {
            effect,
            rate,
            step,
            phase: rate * step,
            phase_limit,
            dt_limit: phase_limit / rate,
            enforced,
        }
    }
}

/// The time-step limits of a scene, from [`Simulation::stability_report`](crate::Simulation::stability_report).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StabilityReport {
    /// The scene's time step (t_DPD).
    pub dt: Real,
    /// Number density used for the DPD estimates: all particles over the box area (r_c^-2).
    pub density: Real,
    /// One entry per stiff effect.
    pub limits: Vec<EffectLimit>,
}

impl StabilityReport {
    /// The enforced effect with the smallest `dt_limit`, if any.
    pub fn stiffest(&self) -> Option<&EffectLimit> {
        self.limits
            .iter()
            .filter(|l| l.enforced)
            .min_by(|a, b| a.dt_limit.total_cmp(&b.dt_limit))
    }

    /// The largest stable `dt` over the enforced effects (infinite if none limits it).
    pub fn dt_limit(&self) -> Real {
        self.stiffest().map_or(Real::INFINITY, |l| l.dt_limit)
    }

    /// `Err(InvalidParameter { name: "dt", .. })` if an enforced effect is beyond its limit.
    pub fn check(&self) -> Result<()> {
        for l in self.limits.iter().filter(|l| l.enforced) {
            if l.phase > l.phase_limit || l.phase.is_nan() {
                return Err(Error::invalid(
                    "dt",
                    self.dt,
                    format!(
                        "{}: rate {:.4} per t_DPD times step {:.4e} = {:.3} exceeds the stable \
                         bound {}; use dt <= {:.4e}{}",
                        l.effect,
                        l.rate,
                        l.step,
                        l.phase,
                        l.phase_limit,
                        l.dt_limit,
                        if l.effect.starts_with("membrane") {
                            " or more sub-steps (Substeps::Auto)"
                        } else {
                            ""
                        }
                    ),
                ));
            }
        }
        Ok(())
    }

    /// A short hint for unstable runs: the stiffest effect and its dt limit.
    pub(crate) fn hint(&self) -> String {
        let mut s = match self.stiffest() {
            Some(l) => format!(
                "stiffest effect: {} (stable for dt <= {:.4e}, phase {:.3} of {})",
                l.effect, l.dt_limit, l.phase, l.phase_limit
            ),
            None => "no stiff effect limits dt in this scene".into(),
        };
        for l in self
            .limits
            .iter()
            .filter(|l| !l.enforced && l.phase > l.phase_limit)
        {
            s += &format!(
                "; beyond its bound: {} (phase {:.3} of {}, dt <= {:.4e})",
                l.effect, l.phase, l.phase_limit, l.dt_limit
            );
        }
        s
    }
}

/// The friction entry of a pair of species (`inv_mass` 0 for frozen species).
pub(crate) fn friction_limit(
    name: String,
    gamma: Real,
    density: Real,
    inv_mass_sum: Real,
    dt: Real,
) -> EffectLimit {
    let rate = gamma * density * std::f64::consts::PI / 12.0 * inv_mass_sum;
    EffectLimit::new(name, rate, dt, FRICTION_PHASE_LIMIT, true)
}

/// The advisory repulsion entry of a pair of species.
pub(crate) fn repulsion_limit(
    name: String,
    a: Real,
    density: Real,
    inv_mass_sum: Real,
    dt: Real,
) -> EffectLimit {
    let rate = (a.abs() * density * std::f64::consts::FRAC_PI_2 * inv_mass_sum).sqrt();
    EffectLimit::new(name, rate, dt, 2.0, false)
}

/// The advisory entry of a fluid particle touching a membrane: its own friction plus that of
/// the bead line, `gamma_fb (2 / (3 l0)) (1/2) (1/m_f + 1/m_b)` (line density `1 / l0`,
/// `int w_D dx = 2/3` across the cutoff, angular factor 1/2).
pub(crate) fn membrane_friction_limit(name: String, rate: Real, dt: Real) -> EffectLimit {
    EffectLimit::new(name, rate, dt, FRICTION_PHASE_LIMIT, false)
}

/// The entry of a membrane with highest frequency `omega` and `substeps` sub-steps.
pub(crate) fn membrane_limit(cell: usize, omega: Real, substeps: u32, dt: Real) -> EffectLimit {
    let n = substeps.max(1) as Real;
    EffectLimit {
        effect: format!("membrane of cell {cell} ({substeps} sub-steps)"),
        rate: omega,
        step: dt / n,
        phase: omega * dt / n,
        phase_limit: MEMBRANE_PHASE_LIMIT,
        dt_limit: MEMBRANE_PHASE_LIMIT * n / omega,
        enforced: true,
    }
}

/// Positions and velocities of the last step that passed the stability guard, by particle id.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GoodState {
    /// The step these values belong to.
    pub step: u64,
    /// Particle ids (the storage order of that step).
    pub id: Vec<ParticleId>,
    /// Positions (r_c).
    pub position: Vec<Vector>,
    /// Velocities (r_c / t_DPD).
    pub velocity: Vec<Vector>,
}

impl GoodState {
    pub(crate) fn record(
        &mut self,
        step: u64,
        id: &[ParticleId],
        position: &[Vector],
        velocity: &[Vector],
    ) {
        self.step = step;
        crate::parallel::copy_into(&mut self.position, position);
        crate::parallel::copy_into(&mut self.velocity, velocity);
        crate::parallel::copy_into(&mut self.id, id);
    }
}

/// The first bond of `beads` (ring order) outside `[BOND_COMPRESSION_LIMIT, BOND_STRETCH_LIMIT]
/// * l0`: its index and length.
pub(crate) fn bad_bond(beads: &[Vector], l0: Real) -> Option<(usize, Real)> {
    let n = beads.len();
    (0..n).find_map(|k| {
        let l = (beads[(k + 1) % n] - beads[k]).length();
        (!(BOND_COMPRESSION_LIMIT * l0..=BOND_STRETCH_LIMIT * l0).contains(&l)).then_some((k, l))
    })
}

/// The guard's particle test, particle by particle (after the fused test in the closing kick
/// failed), as [`Error::Unstable`] naming the worst offender: a particle with a non-finite
/// position, velocity or force (the lowest id of those), else the one with the largest
/// displacement `|v| dt` above `limit` (`r_c`; ties to the lowest id), so the storage order
/// never decides. The hint says its species, how its speed compares with the thermal speed
/// `sqrt(kT / m)` and what likely drove it ([`likely_cause`]).
pub(crate) fn find_bad_particle(
    system: &System,
    limit: Real,
    report: &StabilityReport,
    body_force: Option<&BodyForce>,
) -> Result<()> {
    let p = system.particles();
    let dt = system.dt();
    // (non-finite first, then the larger displacement, then the lower id).
    let mut worst: Option<(usize, &'static str, Real)> = None;
    let mut worst_non_finite = false;
    for k in 0..p.len() {
        let non_finite = if !p.position[k].is_finite() {
            Some(("position", p.position[k].length()))
        } else if !p.velocity[k].is_finite() {
            Some(("velocity", p.velocity[k].length()))
        } else if !p.force[k].is_finite() {
            Some(("force", p.force[k].length()))
        } else {
            None
        };
        let better = |w: &Option<(usize, &'static str, Real)>, finite_value: Real| match w {
            None => true,
            Some((j, _, v)) => {
                if non_finite.is_some() {
                    !worst_non_finite || p.id[k] < p.id[*j]
                } else {
                    !worst_non_finite
                        && (finite_value > *v || (finite_value == *v && p.id[k] < p.id[*j]))
                }
            }
        };
        if let Some((quantity, value)) = non_finite {
            if better(&worst, value) {
                worst = Some((k, quantity, value));
                worst_non_finite = true;
            }
            continue;
        }
        let d = (p.velocity[k] * dt).length();
        if d > limit && better(&worst, d) {
            worst = Some((k, "displacement", d));
        }
    }
    let Some((k, quantity, value)) = worst else {
        return Ok(());
    };
    Err(Error::Unstable {
        step: system.step(),
        particle: p.id[k],
        quantity,
        value,
        hint: format!(
            "{}; displacement limit {limit} r_c per step at dt = {dt}; {}",
            likely_cause(system, k, report, body_force),
            report.hint()
        ),
    })
}

/// What likely drove particle `k` (storage index) out of bounds, from what the guard sees: its
/// species and speed against the thermal speed `sqrt(kT / m)`, a body force driving the mean
/// flow far beyond it, a friction phase near its bound in `report`.
pub(crate) fn likely_cause(
    system: &System,
    k: usize,
    report: &StabilityReport,
    body_force: Option<&BodyForce>,
) -> String {
    let p = system.particles();
    let s = p.species[k];
    let species = system.species();
    let (name, mass) = species
        .get(s)
        .map_or(("?".to_string(), 1.0), |sp| (sp.name.clone(), sp.mass));
    let kt = system.kt();
    let thermal = (kt / mass).sqrt();
    let speed = p.velocity[k].length();
    let mut causes = vec![format!("particle {} is of species `{name}`", p.id[k])];
    if !speed.is_finite() || !p.force[k].is_finite() || !p.position[k].is_finite() {
        causes.push(
            "a force on it diverged (overlapping particles at the start, a membrane bond out of \
             range, or a dt beyond the stable range)"
                .into(),
        );
    } else if kt > 0.0 {
        let ratio = speed / thermal;
        causes.push(format!(
            "its speed {} r_c/t_DPD is {} times the thermal speed sqrt(kT/m) = {}{}",
            num(speed),
            num(ratio),
            num(thermal),
            if ratio > 5.0 {
                ": far beyond it, so a strong force drove it"
            } else {
                ""
            }
        ));
    } else {
        causes.push(format!(
            "its speed is {speed:.4} r_c/t_DPD (kT = 0: no thermal speed)"
        ));
    }
    if let Some(f) = body_force {
        // The mean flow of the mobile particles, against the thermal speed of unit mass.
        let (mut sum, mut n) = (Vector::ZERO, 0usize);
        for j in 0..p.len() {
            if system.is_mobile(p.species[j]) && p.velocity[j].is_finite() {
                sum += p.velocity[j];
                n += 1;
            }
        }
        let flow = if n > 0 {
            (sum / n as Real).length()
        } else {
            0.0
        };
        let magnitude = match f {
            BodyForce::Uniform(v) | BodyForce::ReversePoiseuille(v) => v.length(),
        };
        let unit = kt.sqrt();
        if kt > 0.0 && flow > 3.0 * unit {
            causes.push(format!(
                "the body force ({} kT/r_c per particle) drives the mean flow to {} r_c/t_DPD, \
                 {} times the thermal speed: weaken it",
                num(magnitude),
                num(flow),
                num(flow / unit)
            ));
        } else {
            causes.push(format!(
                "a body force of {} kT/r_c acts (mean flow {} r_c/t_DPD)",
                num(magnitude),
                num(flow)
            ));
        }
    }
    if let Some(l) = report
        .limits
        .iter()
        .filter(|l| l.effect.starts_with("DPD friction") && l.phase > 0.75 * l.phase_limit)
        .max_by(|a, b| a.phase.total_cmp(&b.phase))
    {
        causes.push(format!(
            "the {} is at phase {:.3} of its bound {}: lower dt below {:.4e}",
            l.effect, l.phase, l.phase_limit, l.dt_limit
        ));
    }
    format!("likely cause: {}", causes.join("; "))
}

/// `x` with four decimals, or in scientific notation when very large or small.
fn num(x: Real) -> String {
    if x == 0.0 || (1e-3..1e6).contains(&x.abs()) {
        format!("{:.4}", x)
    } else {
        format!("{x:.4e}")
    }
}

/// The first particle (in id order) of `p` with a non-finite position, velocity, force or
/// predicted velocity: its id, the quantity and the value.
pub(crate) fn non_finite_particle(p: &Particles) -> Option<(ParticleId, &'static str, Vector)> {
    let mut first: Option<(ParticleId, &'static str, Vector)> = None;
    let fields: [(&'static str, &[Vector]); 4] = [
        ("position", &p.position),
        ("velocity", &p.velocity),
        ("force", &p.force),
        ("predicted velocity", &p.predicted_velocity),
    ];
    for (quantity, values) in fields {
        for (k, v) in values.iter().enumerate() {
            if !v.is_finite() && first.is_none_or(|(id, _, _)| p.id[k] < id) {
                first = Some((p.id[k], quantity, *v));
            }
        }
    }
    first
}

/// The closing check of a run ([`Simulation::run`](crate::Simulation::run)): every position,
/// velocity and force finite, whether or not the guard ran on the last steps (with
/// `guard_interval(0)` it never does), so a run never ends without an error on a state that
/// holds NaN. One pass, `O(N)`, against the run's steps of many passes each.
pub(crate) fn check_finite_state(system: &System, guard_interval: u64) -> Result<()> {
    let p = system.particles();
    // `0 x` is 0 for a finite x and NaN otherwise (as in the closing kick's fused test).
    let sum: Vector = p
        .position
        .iter()
        .zip(&p.velocity)
        .zip(&p.force)
        .map(|((r, v), f)| (*r + *v + *f) * 0.0)
        .sum();
    if sum == Vector::ZERO {
        return Ok(());
    }
    let Some((id, quantity, v)) = non_finite_particle(p) else {
        return Ok(());
    };
    let k = p.id.iter().position(|&i| i == id).unwrap_or(0);
    Err(Error::Unstable {
        step: system.step(),
        particle: id,
        quantity,
        value: v.length(),
        hint: format!(
            "the state is not finite at the end of the run and the stability guard {}; {}",
            if guard_interval == 0 {
                "is off (guard_interval 0): turn it on to stop at the first bad step".to_string()
            } else {
                format!("runs only every {guard_interval} steps")
            },
            likely_cause(
                system,
                k,
                &StabilityReport {
                    dt: system.dt(),
                    density: 0.0,
                    limits: Vec::new()
                },
                None
            )
        ),
    })
}
