//! Thermodynamics of a run: kinetic temperature, the temperature of the motion relative to the
//! local mean flow, virial pressure and total momentum, each accumulated as a [`BlockAverage`].
//!
//! The kinetic temperature [`Simulation::kinetic_temperature`] counts the kinetic energy of a
//! mean flow as heat: a fluid at `kT = 1` in a Couette flow from `-U` to `U` reads
//! `1 + m U^2 / 6`. The **temperature with the flow subtracted** bins the mobile particles in
//! slabs across y (the flow is along x in the channel and shear scenes), takes each slab's mean
//! velocity as the local flow and counts only the motion relative to it:
//!
//! ```text
//! kT_rel = 1 / (2 N - 2 B) * sum_b sum_{i in b} m_i |v_i - u_b|^2,
//! u_b    = sum_{i in b} m_i v_i / sum_{i in b} m_i
//! ```
//!
//! with `N` the mobile particles and `B` the non-empty slabs (`kT`). Each slab's mean velocity is
//! estimated from the velocities it is subtracted from, which removes two degrees of freedom
//! (one per axis) per slab; with that count the estimate is unbiased for velocities that are
//! Maxwellian about a flow uniform within each slab. A flow gradient `gamma` across a slab of
//! height `h` adds its variance within the slab, `m gamma^2 h^2 / 24`.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, require_positive};
use crate::math::{Real, Vector};
use crate::simulation::Simulation;

use super::{BlockAverage, Observer, Schedule};

/// The temperature of the mobile particles' motion relative to the local mean flow, from slabs
/// of height about `1 / bins_per_length` across the box height (`kT`; the equation is in the
/// module docs): `round(L_y * bins_per_length)` slabs, at least one. NaN when there are no more
/// particles than non-empty slabs.
pub fn flow_subtracted_temperature(sim: &Simulation, bins_per_length: Real) -> Result<Real> {
    require_positive("flow subtraction bins per length", bins_per_length)?;
    let height = sim.domain().size().y;
    let bins = ((height * bins_per_length).round() as usize).max(1);
    let slab = height / bins as Real;
    let slab_of = |y: Real| ((y / slab).floor().max(0.0) as usize).min(bins - 1);
    let p = sim.particles();
    let (r, v, species) = (p.positions(), p.velocities(), p.species());
    let mut mass = vec![0.0; bins];
    let mut momentum = vec![Vector::ZERO; bins];
    let mut count = vec![0usize; bins];
    for k in 0..p.len() {
        let im = sim.inverse_mass(species[k]);
        if im == 0.0 {
            continue;
        }
        let b = slab_of(r[k].y);
        mass[b] += 1.0 / im;
        momentum[b] += v[k] / im;
        count[b] += 1;
    }
    let flow: Vec<Vector> = momentum
        .iter()
        .zip(&mass)
        .map(|(p, &m)| if m > 0.0 { *p / m } else { Vector::ZERO })
        .collect();
    // Second pass: the squares of the deviations, not sum m v^2 - M u^2, which cancels badly
    // when the flow is fast compared with the thermal speed.
    let mut twice_kinetic = 0.0;
    for k in 0..p.len() {
        let im = sim.inverse_mass(species[k]);
        if im != 0.0 {
            twice_kinetic += (v[k] - flow[slab_of(r[k].y)]).length_squared() / im;
        }
    }
    let n: usize = count.iter().sum();
    let occupied = count.iter().filter(|&&c| c > 0).count();
    let dof = 2 * n as i64 - 2 * occupied as i64;
    Ok(if dof > 0 {
        twice_kinetic / dof as Real
    } else {
        Real::NAN
    })
}

/// Samples the thermodynamic state on its schedule: the kinetic temperature
/// ([`Simulation::kinetic_temperature`], `kT`) and the total momentum
/// ([`Simulation::total_momentum`], `m r_c / t_DPD`) at every observation, and on request the
/// virial pressure ([`Simulation::pressure`], `kT / r_c^2`, on its own schedule because it can
/// cost a pair pass) and the temperature with the flow subtracted
/// ([`flow_subtracted_temperature`], `kT`). Each scalar is a [`BlockAverage`] (mean and
/// standard error); the momentum drift is the largest `|P - P_ref|` seen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Thermodynamics {
    schedule: Schedule,
    pressure_schedule: Option<Schedule>,
    flow_bins_per_length: Option<Real>,
    reference_momentum: Option<Vector>,
    temperature: BlockAverage,
    flow_temperature: BlockAverage,
    pressure: BlockAverage,
    momentum_x: BlockAverage,
    momentum_y: BlockAverage,
    max_drift: Real,
}

impl Thermodynamics {
    /// Samples the temperature and momentum on `schedule`; no pressure, no flow subtraction.
    pub fn new(schedule: Schedule) -> Self {
        Self {
            schedule,
            pressure_schedule: None,
            flow_bins_per_length: None,
            reference_momentum: None,
            temperature: BlockAverage::new(),
            flow_temperature: BlockAverage::new(),
            pressure: BlockAverage::new(),
            momentum_x: BlockAverage::new(),
            momentum_y: BlockAverage::new(),
            max_drift: 0.0,
        }
    }

    /// Also samples the pressure, at the observations that fall on `schedule` (make its
    /// interval a multiple of the observer's, with the same phase).
    pub fn with_pressure(mut self, schedule: Schedule) -> Self {
        self.pressure_schedule = Some(schedule);
        self
    }

    /// Also samples the temperature with the flow subtracted, in slabs of about
    /// `1 / bins_per_length` (`r_c`) across the box; `bins_per_length` must be positive.
    pub fn with_flow_subtraction(mut self, bins_per_length: Real) -> Result<Self> {
        require_positive("flow subtraction bins per length", bins_per_length)?;
        self.flow_bins_per_length = Some(bins_per_length);
        Ok(self)
    }

    /// Measures the momentum drift from `momentum` (`m r_c / t_DPD`; by default from the first
    /// observed momentum). Pass the momentum before the run to include the first step's drift.
    pub fn with_momentum_reference(mut self, momentum: Vector) -> Result<Self> {
        if !(momentum.x.is_finite() && momentum.y.is_finite()) {
            return Err(Error::invalid(
                "reference momentum",
                momentum,
                "must be finite",
            ));
        }
        self.reference_momentum = Some(momentum);
        Ok(self)
    }

    /// Adds one sample of the current state (what [`Observer::observe`] does).
    pub fn sample(&mut self, sim: &Simulation) -> Result<()> {
        self.temperature.push(sim.kinetic_temperature());
        if let Some(bins) = self.flow_bins_per_length {
            self.flow_temperature
                .push(flow_subtracted_temperature(sim, bins)?);
        }
        if self
            .pressure_schedule
            .is_some_and(|s| s.is_due(sim.step_count()))
        {
            self.pressure.push(sim.pressure());
        }
        let p = sim.total_momentum();
        let p0 = *self.reference_momentum.get_or_insert(p);
        self.max_drift = self.max_drift.max((p - p0).length());
        self.momentum_x.push(p.x);
        self.momentum_y.push(p.y);
        Ok(())
    }

    /// The kinetic temperature samples (`kT`).
    pub fn temperature(&self) -> &BlockAverage {
        &self.temperature
    }

    /// The samples of the temperature with the flow subtracted (`kT`; empty unless
    /// [`with_flow_subtraction`](Self::with_flow_subtraction)).
    pub fn flow_subtracted_temperature(&self) -> &BlockAverage {
        &self.flow_temperature
    }

    /// The pressure samples (`kT / r_c^2`; empty unless [`with_pressure`](Self::with_pressure)).
    pub fn pressure(&self) -> &BlockAverage {
        &self.pressure
    }

    /// The x component of the total momentum (`m r_c / t_DPD`).
    pub fn momentum_x(&self) -> &BlockAverage {
        &self.momentum_x
    }

    /// The y component of the total momentum (`m r_c / t_DPD`).
    pub fn momentum_y(&self) -> &BlockAverage {
        &self.momentum_y
    }

    /// The largest `|P - P_ref|` over the observations (`m r_c / t_DPD`; 0 before any).
    pub fn max_momentum_drift(&self) -> Real {
        self.max_drift
    }
}

impl Observer for Thermodynamics {
    fn name(&self) -> &str {
        "thermodynamics"
    }
    fn every(&self) -> u64 {
        self.schedule.interval()
    }
    fn phase(&self) -> u64 {
        self.schedule.phase()
    }
    fn observe(&mut self, sim: &Simulation) -> Result<()> {
        self.sample(sim)
    }
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}
