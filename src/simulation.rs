//! The [`Simulation`] and its [`SimulationBuilder`].
//!
//! A scene is what the builder was told; [`SimulationBuilder::build`] validates it and returns
//! a `Simulation` holding exactly those effects. Downstream code then drives it with
//! [`Simulation::step`] or [`Simulation::run`] and reads particles and observables between
//! steps.
//!
//! One step, in order (see `docs/architecture.md`):
//!
//! 1. **Integrate, first half**: `v += dt/2 f/m`, `r += dt v`, predicted `v~` (Groot–Warren).
//! 2. **Boundaries**: wall bounce-back (walled channels, see [`crate::boundary`]), periodic wrap.
//! 3. **Cell list**: sort particles by `(cell, id)`.
//! 4. **Forces** at `t + dt`: DPD pairs (with `v~` and the noise of step `n + 1`), body force.
//! 5. **Integrate, second half**: `v += dt/2 f/m`.
//! 6. **Stability guard**: non-finite or runaway values, overstretched membrane bonds or a
//!    self-intersecting membrane stop the run with [`Error::Unstable`]; see [`crate::guard`].
//!
//! At build time the time step is checked against the stiffest effects of the scene
//! ([`Simulation::stability_report`]); a `dt` beyond any stable range is refused.

use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::boundary::{WallForceState, WallGeometry, Walls};
use crate::cells::barrier::{self, BarrierInput, BarrierStats};
use crate::cells::{Cell, CellConfig, SubstepInput};
use crate::domain::Domain;
use crate::dpd::noise::{Seed, StepNoise};
use crate::dpd::{DpdPairForces, Kernel, PairSums};
use crate::effects::{Effect, Stage, Timings, WorkCounters};
use crate::error::{Error, Result, require_non_negative, require_positive};
use crate::forcing::{BodyForce, InitialFlow};
use crate::guard::{self, GoodState, StabilityReport};
use crate::integrator::{self, VelocityVerlet};
use crate::math::{Real, Vector};
use crate::neighbors::{CellGrid, CellList};
use crate::observe::{ShearStressProfile, StressInput, WallShearStress};
use crate::pairs::PairInput;
use crate::particles::{ParticleId, Particles, SpeciesId};
use crate::species::{InteractionMatrix, SpeciesTable};

/// Where the builder's particles come from, in the order the calls were made (ids follow it).
#[derive(Debug, Clone, PartialEq)]
enum Source {
    Fill {
        species: SpeciesId,
        density: Real,
        min: Vector,
        max: Vector,
    },
    Particle {
        id: Option<ParticleId>,
        species: SpeciesId,
        position: Vector,
        velocity: Option<Vector>,
    },
}

/// Builds a [`Simulation`]; by-value setters, validated by [`SimulationBuilder::build`].
#[derive(Debug, Clone)]
pub struct SimulationBuilder {
    domain: Option<Domain>,
    species: SpeciesTable,
    interactions: InteractionMatrix,
    kt: Real,
    cutoff: Real,
    integrator: VelocityVerlet,
    seed: Seed,
    sources: Vec<Source>,
    body_force: Option<BodyForce>,
    initial_flow: Option<InitialFlow>,
    cells: Vec<CellConfig>,
    walls: Option<Walls>,
    max_displacement: Real,
    guard_interval: u64,
    keep_last_good: bool,
    track_virial: bool,
}

/// Most cells the pair search may use (4 bytes each, and cell indices fit an `i32`).
pub(crate) const MAX_CELLS: usize = 1 << 28;

impl Default for SimulationBuilder {
    fn default() -> Self {
        Self {
            domain: None,
            species: SpeciesTable::new(),
            interactions: InteractionMatrix::new(),
            kt: 1.0,
            cutoff: 1.0,
            integrator: VelocityVerlet::default(),
            seed: Seed(0),
            sources: Vec::new(),
            body_force: None,
            initial_flow: None,
            cells: Vec::new(),
            walls: None,
            max_displacement: 0.25,
            guard_interval: 1,
            keep_last_good: false,
            track_virial: false,
        }
    }
}

impl SimulationBuilder {
    /// The simulation box (required).
    pub fn domain(mut self, domain: Domain) -> Self {
        self.domain = Some(domain);
        self
    }

    /// The species table (required: at least one species).
    pub fn species(mut self, species: SpeciesTable) -> Self {
        self.species = species;
        self
    }

    /// The DPD interaction matrix; it must cover every species pair.
    pub fn interactions(mut self, interactions: InteractionMatrix) -> Self {
        self.interactions = interactions;
        self
    }

    /// Thermal energy `kT` (default 1). `kT = 0` removes the random force.
    pub fn kt(mut self, kt: Real) -> Self {
        self.kt = kt;
        self
    }

    /// Cutoff radius `r_c` of the pair forces (default 1, the unit of length).
    pub fn cutoff(mut self, cutoff: Real) -> Self {
        self.cutoff = cutoff;
        self
    }

    /// Time step `dt` in `t_DPD` (default 0.01).
    pub fn dt(mut self, dt: Real) -> Self {
        self.integrator.dt = dt;
        self
    }

    /// Groot–Warren predictor `lambda` in `[0, 1]` (default 0.5, plain velocity-Verlet).
    pub fn lambda(mut self, lambda: Real) -> Self {
        self.integrator.lambda = lambda;
        self
    }

    /// Seed of the initial placement, the initial velocities and the pair noise (default 0).
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = Seed(seed);
        self
    }

    /// Fills the whole box with particles of `species` at number density `density`
    /// (per `r_c^2`), on a randomly jittered lattice (see `docs/architecture.md`), with
    /// Maxwell–Boltzmann velocities at `kT` and zero net momentum.
    pub fn fill(self, species: SpeciesId, density: Real) -> Self {
        self.fill_region(
            species,
            density,
            Vector::ZERO,
            Vector::splat(Real::INFINITY),
        )
    }

    /// Like [`fill`](Self::fill) but within the rectangle `[min, max)` (clipped to the box).
    pub fn fill_region(
        mut self,
        species: SpeciesId,
        density: Real,
        min: Vector,
        max: Vector,
    ) -> Self {
        self.sources.push(Source::Fill {
            species,
            density,
            min,
            max,
        });
        self
    }

    /// Adds one particle; without a velocity it gets a Maxwell–Boltzmann draw at `kT`.
    pub fn particle(
        mut self,
        species: SpeciesId,
        position: Vector,
        velocity: Option<Vector>,
    ) -> Self {
        self.sources.push(Source::Particle {
            id: None,
            species,
            position,
            velocity,
        });
        self
    }

    /// Adds one particle with an explicit stable id (ids must be unique; automatic ids are the
    /// particle's position in the builder's call order). Restoring a saved state, or storing the
    /// same particles in another order, keeps the trajectory: the noise is keyed by id.
    pub fn particle_with_id(
        mut self,
        id: ParticleId,
        species: SpeciesId,
        position: Vector,
        velocity: Vector,
    ) -> Self {
        self.sources.push(Source::Particle {
            id: Some(id),
            species,
            position,
            velocity: Some(velocity),
        });
        self
    }

    /// A mean flow added to the initial velocities of every mobile particle (none by default).
    pub fn initial_flow(mut self, flow: InitialFlow) -> Self {
        self.initial_flow = Some(flow);
        self
    }

    /// A body force on every mobile particle (none by default).
    pub fn body_force(mut self, force: BodyForce) -> Self {
        self.body_force = Some(force);
        self
    }

    /// Adds a red blood cell: its beads are placed, the fluid inside it is removed and, if the
    /// config asks, the inside is filled with cytosol. Cells are placed after all fills and
    /// particles, in call order.
    pub fn cell(mut self, config: CellConfig) -> Self {
        self.cells.push(config);
        self
    }

    /// Walls of frozen particles at the bottom and top of a [`Domain::channel`] (none by
    /// default). Fills of mobile species are then clipped to the fluid region `[t, Ly - t)`, and
    /// single mobile particles placed inside a wall are rejected with
    /// [`Error::ParticleOutsideBox`]. The wall particles are added after every other source (their
    /// ids follow), at the wall density, with the wall's velocity.
    pub fn walls(mut self, walls: Walls) -> Self {
        self.walls = Some(walls);
        self
    }

    /// Largest displacement per step, as a fraction of `r_c`, before the stability guard stops
    /// the run (default 0.25).
    pub fn max_displacement(mut self, fraction: Real) -> Self {
        self.max_displacement = fraction;
        self
    }

    /// Run the stability guard every `steps` steps (default 1; 0 switches it off).
    pub fn guard_interval(mut self, steps: u64) -> Self {
        self.guard_interval = steps;
        self
    }

    /// Keep a copy of the positions and velocities of the last step that passed the stability
    /// guard, for [`Simulation::last_good_state`] (default off). The copy costs 36 bytes per
    /// particle and a copy of the state every guarded step; without it an
    /// [`Error::Unstable`] still names the step, particle and quantity.
    pub fn keep_last_good_state(mut self, keep: bool) -> Self {
        self.keep_last_good = keep;
        self
    }

    /// Sum the pair virials in every force evaluation (default off), for
    /// [`Simulation::pair_sums`] and a [`Simulation::pressure`] that costs nothing extra.
    /// Without it the pair loop skips them (about a tenth of its time) and `pressure()`
    /// computes the conservative virial of the current positions when asked: the same value,
    /// at the cost of a pair pass. Sampling the pressure every step, turn this on.
    pub fn track_virial(mut self, track: bool) -> Self {
        self.track_virial = track;
        self
    }

    /// Validates the scene and builds the simulation, with the forces of step 0 evaluated.
    pub fn build(self) -> Result<Simulation> {
        let domain = self
            .domain
            .ok_or_else(|| Error::invalid("domain", "none", "a simulation box is required"))?;
        require_non_negative("kT", self.kt)?;
        require_positive("cutoff", self.cutoff)?;
        self.integrator.validate()?;
        self.species.validate()?;
        domain.check_against_cutoff(self.cutoff)?;
        require_positive("max_displacement", self.max_displacement)?;
        if let Some(f) = &self.body_force {
            f.validate()?;
        }
        let wall_geometry = match &self.walls {
            None => None,
            Some(w) => {
                if domain.periodic_axes() != [true, false] {
                    return Err(Error::invalid(
                        "walls",
                        format!("periodic axes {:?}", domain.periodic_axes()),
                        "walls need a channel periodic in x only (Domain::channel)",
                    ));
                }
                w.validate(domain.size().y, self.cutoff)?;
                if self.species.get(w.species)?.mobile {
                    return Err(Error::invalid(
                        "wall species",
                        &self.species.get(w.species)?.name,
                        "must be frozen (Species::frozen)",
                    ));
                }
                Some(w.geometry(domain.size().y))
            }
        };
        let table = self.interactions.resolve(&self.species, self.kt)?;
        let dpd = DpdPairForces::new(table, self.cutoff, self.kt);

        let mut ctx = Placement {
            domain: &domain,
            walls: wall_geometry.as_ref(),
            species: &self.species,
            kt: self.kt,
            dt: self.integrator.dt,
            cutoff: self.cutoff,
            rng: Xoshiro256PlusPlus::seed_from_u64(self.seed.0),
            particles: Particles::default(),
            counter: 0,
        };
        for source in &self.sources {
            add_source(source, &mut ctx)?;
        }
        let mut cells = Vec::with_capacity(self.cells.len());
        for (k, config) in self.cells.iter().enumerate() {
            cells.push(place_cell(k, config, &mut ctx)?);
        }
        let Placement {
            mut rng,
            mut particles,
            counter: mut next_id,
            ..
        } = ctx;
        if let (Some(w), Some(g)) = (&self.walls, &wall_geometry) {
            let density = match w.density {
                Some(d) => d,
                None => self
                    .sources
                    .iter()
                    .find_map(|s| match *s {
                        Source::Fill {
                            species, density, ..
                        } if self.species.get(species).is_ok_and(|sp| sp.mobile) => Some(density),
                        _ => None,
                    })
                    .ok_or_else(|| {
                        Error::invalid(
                            "wall density",
                            "none",
                            "no fluid fill to take it from: set Walls::density",
                        )
                    })?,
            };
            let size = domain.size();
            for (lo, hi, u) in [
                (0.0, g.lower, g.lower_velocity),
                (g.upper, size.y, g.upper_velocity),
            ] {
                let count = (density * size.x * (hi - lo)).round() as usize;
                for _ in 0..count {
                    let p = Vector::new(
                        size.x * rng.random::<Real>(),
                        lo + (hi - lo) * rng.random::<Real>(),
                    );
                    let id = fresh_id(&mut next_id)?;
                    particles.push(id, w.species, domain.wrap(p), u);
                }
            }
        }
        let mut ids = particles.id.clone();
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(Error::invalid("particle id", w[0], "ids must be unique"));
        }
        if let Some(flow) = &self.initial_flow {
            flow.validate()?;
            for k in 0..particles.len() {
                if self.species.get(particles.species[k])?.mobile {
                    let u = flow.at(particles.position[k]);
                    particles.velocity[k] += u;
                }
            }
        }
        if self.integrator.needs_prediction() {
            particles.predicted_velocity = particles.velocity.clone();
        }

        let inv_mass = self
            .species
            .iter()
            .map(|(_, s)| if s.mobile { 1.0 / s.mass } else { 0.0 })
            .collect();
        let grid = CellGrid::new(&domain, self.cutoff);
        if grid.cell_count() > MAX_CELLS {
            return Err(Error::invalid(
                "domain",
                format!("{} x {}", domain.size().x, domain.size().y),
                format!(
                    "needs {} cells of side r_c = {} for the pair search; at most {MAX_CELLS}",
                    grid.cell_count(),
                    self.cutoff
                ),
            ));
        }
        let cell_list = CellList::new(grid);
        let mut is_membrane = vec![false; self.species.len()];
        for c in &cells {
            is_membrane[c.membrane.index()] = true;
        }
        let drift = is_membrane.iter().map(|m| !m).collect();
        if !cells.is_empty() {
            particles.previous_position = particles.position.clone();
        }

        let mut effects = vec![Effect::Integrator];
        if domain.periodic_axes().iter().any(|&p| p) {
            effects.push(Effect::PeriodicWrap);
        }
        effects.push(Effect::CellList);
        let terms = dpd.terms();
        if terms.conservative {
            effects.push(Effect::DpdConservative);
        }
        if terms.dissipative {
            effects.push(Effect::DpdDissipative);
        }
        if terms.random {
            effects.push(Effect::DpdRandom);
        }
        if self.body_force.is_some() {
            effects.push(Effect::BodyForce);
        }
        if !cells.is_empty() {
            effects.push(Effect::MembraneForces);
            effects.push(Effect::MembraneBarrier);
        }
        if wall_geometry.is_some() {
            effects.push(Effect::WallBounceBack);
        }
        let wall_force = self
            .walls
            .and_then(|w| w.adaptive_force)
            .map(WallForceState::new);
        if wall_force.is_some() {
            effects.push(Effect::WallForce);
        }
        if self.guard_interval > 0 {
            effects.push(Effect::StabilityGuard);
        }

        let mut sim = Simulation {
            domain,
            species: self.species,
            inv_mass,
            kt: self.kt,
            integrator: self.integrator,
            seed: self.seed,
            step: 0,
            particles,
            cell_list,
            cells,
            index_of: Vec::new(),
            is_membrane,
            drift,
            barrier_stats: BarrierStats::default(),
            dpd,
            body_force: self.body_force,
            walls: wall_geometry,
            lost_particles: 0,
            wall_impulse: [Vector::ZERO; 2],
            wall_force,
            max_displacement: self.max_displacement * self.cutoff,
            guard_interval: self.guard_interval,
            effects,
            timings: Timings::default(),
            counters: WorkCounters::default(),
            pair_sums: PairSums::default(),
            report: StabilityReport {
                dt: 0.0,
                density: 0.0,
                limits: Vec::new(),
            },
            good: self.keep_last_good.then(GoodState::default),
            track_virial: self.track_virial,
        };
        sim.report = sim.compute_report(sim.integrator.dt)?;
        sim.report.check()?;
        sim.recompute_forces();
        sim.init_membrane_forces()?;
        let p = &sim.particles;
        if let Some(good) = sim.good.as_mut() {
            good.record(0, &p.id, &p.position, &p.velocity);
        }
        Ok(sim)
    }
}

/// What placing particles at build time reads and fills.
struct Placement<'a> {
    domain: &'a Domain,
    walls: Option<&'a WallGeometry>,
    species: &'a SpeciesTable,
    kt: Real,
    dt: Real,
    cutoff: Real,
    rng: Xoshiro256PlusPlus,
    particles: Particles,
    /// The next automatic particle id.
    counter: u64,
}

fn add_source(source: &Source, ctx: &mut Placement<'_>) -> Result<()> {
    let Placement {
        domain,
        walls,
        species,
        kt,
        rng,
        particles,
        counter,
        ..
    } = ctx;
    let (domain, walls, species, kt) = (*domain, *walls, *species, *kt);
    let mut next_id = |_: &Particles| fresh_id(counter);
    match *source {
        Source::Fill {
            species: s,
            density,
            min,
            max,
        } => {
            let sp = species.get(s)?;
            require_positive("density", density)?;
            let mut lo = min.max(Vector::ZERO);
            let mut hi = max.min(domain.size());
            if let (Some(w), true) = (walls, sp.mobile) {
                lo.y = lo.y.max(w.lower);
                hi.y = hi.y.min(w.upper);
            }
            let extent = hi - lo;
            if !(extent.x > 0.0 && extent.y > 0.0) {
                return Err(Error::invalid(
                    "fill region",
                    format!("[{min}, {max})"),
                    "is empty or outside the box",
                ));
            }
            let count = (density * extent.x * extent.y).round() as usize;
            let first = particles.len();
            let sd = (kt / sp.mass).sqrt();
            for p in jittered_lattice(lo, extent, count, rng) {
                let v = if sp.mobile {
                    maxwell(rng, sd)
                } else {
                    Vector::ZERO
                };
                let id = next_id(particles)?;
                particles.push(id, s, domain.wrap(p), v);
            }
            if sp.mobile && count > 0 {
                let mean =
                    particles.velocity[first..].iter().copied().sum::<Vector>() / count as Real;
                particles.velocity[first..]
                    .iter_mut()
                    .for_each(|v| *v -= mean);
            }
        }
        Source::Particle {
            id,
            species: s,
            position,
            velocity,
        } => {
            let sp = species.get(s)?;
            let id = match id {
                Some(id) => {
                    *counter = (*counter).max(id.0 as u64 + 1);
                    id
                }
                None => next_id(particles)?,
            };
            if !position.is_finite() {
                return Err(Error::NonFiniteInput {
                    id,
                    quantity: "position",
                    value: position.to_string(),
                });
            }
            if !domain.contains(position) {
                return Err(Error::ParticleOutsideBox {
                    id,
                    position,
                    reason: format!(
                        "the box is [0, {}) x [0, {})",
                        domain.size().x,
                        domain.size().y
                    ),
                });
            }
            if let (Some(w), true) = (walls, sp.mobile)
                && !w.contains(position.y)
            {
                return Err(Error::ParticleOutsideBox {
                    id,
                    position,
                    reason: format!(
                        "inside a wall: the fluid lives in y in [{}, {})",
                        w.lower, w.upper
                    ),
                });
            }
            let v = match velocity {
                Some(v) if !v.is_finite() => {
                    return Err(Error::NonFiniteInput {
                        id,
                        quantity: "velocity",
                        value: v.to_string(),
                    });
                }
                Some(v) => v,
                None if sp.mobile => maxwell(rng, (kt / sp.mass).sqrt()),
                None => Vector::ZERO,
            };
            particles.push(id, s, position, v);
        }
    }
    Ok(())
}

/// `count` points in the rectangle `[lo, lo + extent)`: a random subset of the nodes of a grid
/// with at least `count` nodes, each jittered by up to 30 % of the spacing. Unlike uniform random
/// points this leaves no nearly coincident pairs, whose stiff start would need a smaller dt.
fn jittered_lattice(
    lo: Vector,
    extent: Vector,
    count: usize,
    rng: &mut Xoshiro256PlusPlus,
) -> Vec<Vector> {
    if count == 0 {
        return Vec::new();
    }
    let nx = ((count as Real * extent.x / extent.y).sqrt().ceil() as usize).max(1);
    let ny = count.div_ceil(nx);
    let spacing = Vector::new(extent.x / nx as Real, extent.y / ny as Real);
    let mut nodes: Vec<usize> = (0..nx * ny).collect();
    // Partial Fisher–Yates: the first `count` entries are a uniform random subset.
    for k in 0..count {
        let j = k + (rng.random::<u64>() % (nodes.len() - k) as u64) as usize;
        nodes.swap(k, j);
    }
    nodes[..count]
        .iter()
        .map(|&node| {
            let cell = Vector::new((node % nx) as Real, (node / nx) as Real);
            let jitter = Vector::new(rng.random::<Real>() - 0.5, rng.random::<Real>() - 0.5) * 0.6;
            let p = lo + (cell + Vector::splat(0.5) + jitter) * spacing;
            p.min(lo + extent - extent * Real::EPSILON)
        })
        .collect()
}

/// The next automatic particle id.
fn fresh_id(counter: &mut u64) -> Result<ParticleId> {
    let id = u32::try_from(*counter)
        .map(ParticleId)
        .map_err(|_| Error::invalid("particle count", *counter, "at most 2^32 particles"))?;
    *counter += 1;
    Ok(id)
}

/// Places cell `k`: beads, removal of the fluid inside, cytosol fill.
fn place_cell(k: usize, config: &CellConfig, ctx: &mut Placement<'_>) -> Result<Cell> {
    let Placement {
        domain,
        walls,
        species,
        kt,
        dt,
        cutoff,
        rng,
        particles,
        counter,
    } = ctx;
    let (domain, walls, species, kt, dt, cutoff) = (*domain, *walls, *species, *kt, *dt, *cutoff);
    let membrane = species.get(config.membrane)?;
    if !membrane.mobile {
        return Err(Error::CellPlacement {
            cell: k,
            reason: format!("membrane species `{}` is frozen", membrane.name),
        });
    }
    let beads = config.placed_beads()?;
    let model = config.model(kt)?;
    let size = domain.size();
    let [px, py] = domain.periodic_axes();
    for b in &beads {
        let outside_x = !px && !(0.0..size.x).contains(&b.x);
        let outside_y = !py && !(0.0..size.y).contains(&b.y);
        if outside_x || outside_y || !b.is_finite() {
            return Err(Error::CellPlacement {
                cell: k,
                reason: format!("bead at ({}, {}) lies outside the box", b.x, b.y),
            });
        }
    }
    let (lo, hi) = crate::math::bounding_box(beads.iter().copied());
    let extent = hi - lo;
    if let Some(g) = walls
        && (lo.y <= g.lower || hi.y >= g.upper)
    {
        return Err(Error::CellPlacement {
            cell: k,
            reason: format!(
                "the cell spans y in [{}, {}], which overlaps a wall: the fluid lies in ({}, {})",
                lo.y, hi.y, g.lower, g.upper
            ),
        });
    }
    if (px && extent.x + cutoff >= size.x) || (py && extent.y + cutoff >= size.y) {
        return Err(Error::CellPlacement {
            cell: k,
            reason: format!(
                "the cell ({} x {}) plus r_c does not fit the periodic box ({} x {}): it would \
                 touch its own image",
                extent.x, extent.y, size.x, size.y
            ),
        });
    }
    // The cell's frame: points are brought next to the cell before the inside test.
    let centre = config.centroid;
    let local = |p: Vector| centre + domain.minimum_image(p - centre);
    let inside = |p: Vector| crate::cells::geometry::point_in_polygon(&beads, local(p));
    // Remove the fluid (mobile particles) inside the cell.
    let mobile: Vec<bool> = species.iter().map(|(_, s)| s.mobile).collect();
    let keep: Vec<bool> = (0..particles.len())
        .map(|i| !(mobile[particles.species[i].index()] && inside(particles.position[i])))
        .collect();
    particles.retain(|i| keep[i]);
    let mut bead_ids = Vec::with_capacity(beads.len());
    let mass = membrane.mass;
    for &b in &beads {
        let id = fresh_id(counter)?;
        particles.push(
            id,
            config.membrane,
            domain.wrap(b),
            maxwell(rng, (kt / mass).sqrt()),
        );
        bead_ids.push(id);
    }
    let mut cytosol_ids = Vec::new();
    if let Some(c) = config.cytosol {
        let sp = species.get(c.species)?;
        require_positive("cytosol density", c.density)?;
        let area = crate::membrane::ring::signed_area(&beads)?;
        let count = (c.density * area).round() as usize;
        let mut placed = 0;
        let mut tries = 0usize;
        while placed < count {
            tries += 1;
            if tries > 1000 * count + 1000 {
                return Err(Error::CellPlacement {
                    cell: k,
                    reason: "could not place the cytosol inside the membrane".into(),
                });
            }
            let p = lo + extent * Vector::new(rng.random::<Real>(), rng.random::<Real>());
            if !crate::cells::geometry::point_in_polygon(&beads, p) {
                continue;
            }
            let id = fresh_id(counter)?;
            particles.push(
                id,
                c.species,
                domain.wrap(p),
                maxwell(rng, (kt / sp.mass).sqrt()),
            );
            cytosol_ids.push(id);
            placed += 1;
        }
    }
    cytosol_ids.sort_unstable();
    let substeps = Cell::substeps_for(config, &model, dt, mass)?;
    let n = beads.len();
    Ok(Cell {
        beads: bead_ids,
        reference_area: model
            .area
            .as_ref()
            .map_or(crate::membrane::ring::signed_area(&beads)?, |a| a.a0()),
        reference_perimeter: model
            .spring
            .as_ref()
            .map_or(crate::membrane::ring::perimeter(&beads)?, |s| {
                s.l0() * n as Real
            }),
        model,
        substeps,
        membrane: config.membrane,
        cytosol_ids,
        cytosol: config.cytosol,
        membrane_force: vec![Vector::ZERO; n],
    })
}

/// A 2-D Maxwell–Boltzmann velocity of standard deviation `sd` per component (Box–Muller).
fn maxwell(rng: &mut Xoshiro256PlusPlus, sd: Real) -> Vector {
    let u1: Real = 1.0 - rng.random::<Real>(); // (0, 1]
    let u2: Real = rng.random::<Real>();
    let r = (-2.0 * u1.ln()).sqrt() * sd;
    let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
    Vector::new(r * c, r * s)
}

/// A running simulation: particles, effects, clock. Serialized by [`Simulation::save`]
/// (checkpoints, see [`crate::checkpoint`]); the timings are not part of the state.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Simulation {
    domain: Domain,
    species: SpeciesTable,
    inv_mass: Vec<Real>,
    kt: Real,
    integrator: VelocityVerlet,
    seed: Seed,
    step: u64,
    particles: Particles,
    cell_list: CellList,
    cells: Vec<Cell>,
    /// Storage index of each particle id (`u32::MAX`: none), rebuilt after every sort in scenes
    /// with cells.
    index_of: Vec<u32>,
    /// Per species: membrane beads.
    is_membrane: Vec<bool>,
    /// Per species: moved by the outer drift (everything but sub-stepped beads).
    drift: Vec<bool>,
    barrier_stats: BarrierStats,
    dpd: DpdPairForces,
    body_force: Option<BodyForce>,
    walls: Option<WallGeometry>,
    lost_particles: u64,
    /// Momentum handed to the lower and upper wall by bounce-back since the build.
    #[serde(default)]
    wall_impulse: [Vector; 2],
    /// The adaptive near-wall force, when the walls have one.
    #[serde(default)]
    wall_force: Option<WallForceState>,
    max_displacement: Real,
    guard_interval: u64,
    effects: Vec<Effect>,
    #[serde(skip)]
    timings: Timings,
    counters: WorkCounters,
    pair_sums: PairSums,
    report: StabilityReport,
    /// The last good state, if the builder was asked to keep it.
    #[serde(default)]
    good: Option<GoodState>,
    /// Whether every force evaluation sums the virials.
    #[serde(default)]
    track_virial: bool,
}

impl Simulation {
    /// A new builder.
    pub fn builder() -> SimulationBuilder {
        SimulationBuilder::default()
    }

    /// Advances one time step (see the module docs for the stage order).
    pub fn step(&mut self) -> Result<()> {
        self.in_pool(Self::advance)
    }

    /// Runs `f` on a worker thread of the pool when there is more than one thread: the step's
    /// parallel stages then start from inside the pool instead of each handing work over from
    /// the caller's thread and waking it afterwards (two thread wake-ups per stage).
    fn in_pool<R: Send>(&mut self, f: impl FnOnce(&mut Self) -> R + Send) -> R {
        #[cfg(feature = "parallel")]
        if crate::parallel::thread_count() > 1 && rayon::current_thread_index().is_none() {
            return rayon::scope(|_| f(self));
        }
        f(self)
    }

    /// One time step, on whatever thread calls it.
    fn advance(&mut self) -> Result<()> {
        let t0 = Instant::now();
        let p = &mut self.particles;
        if !self.cells.is_empty() {
            p.previous_position.copy_from_slice(&p.position);
        }
        integrator::kick_drift(
            &self.integrator,
            integrator::Motion {
                inv_mass: &self.inv_mass,
                drift: &self.drift,
            },
            &p.species,
            &mut p.position,
            &mut p.velocity,
            &p.force,
            &mut p.predicted_velocity,
        );
        self.timings.add(Stage::Integrate, t0.elapsed());
        if !self.cells.is_empty() {
            self.membrane_substeps()?;
            self.membrane_barrier();
        }
        let t1 = Instant::now();
        if let Some(w) = self.walls {
            let p = &mut self.particles;
            let inv_mass = &self.inv_mass;
            let species = &p.species;
            let c = w.bounce_back(
                |k| inv_mass[species[k].index()],
                &mut p.position,
                &mut p.velocity,
                &mut p.predicted_velocity,
            );
            self.counters.wall_reflections += c.reflected;
            self.lost_particles += c.lost;
            self.wall_impulse[0] += c.impulse[0];
            self.wall_impulse[1] += c.impulse[1];
            self.timings.add(Stage::WallBounceBack, t1.elapsed());
        }
        self.step += 1;
        // The periodic wrap runs in the cell sort's pass over the positions.
        let periodic = self.domain.periodic_axes().iter().any(|&a| a);
        self.sort_by_cell(periodic);
        if let (Some(state), Some(g)) = (self.wall_force.as_mut(), self.walls) {
            // Sampled here, not in evaluate_forces, so recompute_forces stays idempotent.
            let t = Instant::now();
            let (inv_mass, species) = (&self.inv_mass, &self.particles.species);
            let mobile = |k: usize| inv_mass[species[k].index()] != 0.0;
            state.sample(&g, self.kt, mobile, &self.particles.position);
            self.timings.add(Stage::WallForce, t.elapsed());
        }
        self.evaluate_forces();
        let t2 = Instant::now();
        let p = &mut self.particles;
        let guarded = self.guard_interval > 0 && self.step.is_multiple_of(self.guard_interval);
        // On a guarded step the kick also runs the guard's particle test.
        let check = guarded.then_some((&p.position[..], self.max_displacement));
        let particles_fine = integrator::kick(
            &self.integrator,
            &self.inv_mass,
            &p.species,
            &mut p.velocity,
            &p.force,
            check,
        );
        self.timings.add(Stage::Integrate, t2.elapsed());
        self.counters.steps += 1;
        if guarded {
            let t3 = Instant::now();
            let r = self.check_stability(particles_fine);
            if let (true, Some(good)) = (r.is_ok(), self.good.as_mut()) {
                let p = &self.particles;
                good.record(self.step, &p.id, &p.position, &p.velocity);
            }
            self.timings.add(Stage::StabilityGuard, t3.elapsed());
            r?;
        }
        Ok(())
    }

    /// Advances `steps` time steps, stopping at the first error.
    pub fn run(&mut self, steps: u64) -> Result<()> {
        self.in_pool(|sim| {
            for _ in 0..steps {
                sim.advance()?;
            }
            Ok(())
        })
    }

    /// Re-evaluates every force of the current state (idempotent: same step, same noise). Steps
    /// do this themselves; it is public for benchmarks and analysis of the force stage alone.
    pub fn recompute_forces(&mut self) {
        self.sort_by_cell(false);
        self.evaluate_forces();
    }

    /// Sorts the particles by cell (wrapping them into the box first when `wrap`).
    fn sort_by_cell(&mut self, wrap: bool) {
        let t0 = Instant::now();
        if wrap {
            self.cell_list
                .sort_wrapped(&mut self.particles, &self.domain);
        } else {
            self.cell_list.sort(&mut self.particles);
        }
        if !self.cells.is_empty() {
            self.rebuild_index();
        }
        self.timings.add(Stage::CellList, t0.elapsed());
    }

    /// Evaluates every force of the current step into `particles.force` (the particles sorted
    /// by cell).
    fn evaluate_forces(&mut self) {
        let t1 = Instant::now();

        let frozen = self.frozen_species();
        let p = &mut self.particles;
        let velocity = if p.predicted_velocity.is_empty() {
            &p.velocity
        } else {
            &p.predicted_velocity
        };
        let input = PairInput {
            position: &p.position,
            velocity,
            id: &p.id,
            species: &p.species,
            frozen: &frozen,
            noise: StepNoise::new(self.seed, self.step),
            inv_sqrt_dt: 1.0 / self.integrator.dt.sqrt(),
            virial: self.track_virial,
        };
        let sums = self
            .dpd
            .pair_forces(&input, &self.cell_list, &mut p.force, Kernel::Full);
        self.counters.pair_evaluations += sums.pair_evaluations;
        self.counters.noise_draws += sums.noise_draws;
        self.pair_sums = sums;
        let t2 = Instant::now();
        self.timings.add(Stage::DpdPairs, t2 - t1);

        if let Some(bf) = self.body_force {
            let height = self.domain.size().y;
            let mut applied = 0u64;
            for k in 0..p.len() {
                if self.inv_mass[p.species[k].index()] != 0.0 {
                    p.force[k] += bf.at(p.position[k], height);
                    applied += 1;
                }
            }
            self.counters.body_force_applications += applied;
            self.timings.add(Stage::BodyForce, t2.elapsed());
        }

        if let (Some(state), Some(g)) = (self.wall_force.as_mut(), self.walls) {
            let t3 = Instant::now();
            let inv_mass = &self.inv_mass;
            let species = &p.species;
            let mobile = |k: usize| inv_mass[species[k].index()] != 0.0;
            self.counters.wall_force_applications +=
                state.apply(&g, mobile, &p.position, &mut p.force);
            self.timings.add(Stage::WallForce, t3.elapsed());
        }
    }

    fn rebuild_index(&mut self) {
        let ids = &self.particles.id;
        let max = ids.iter().map(|i| i.0 as usize + 1).max().unwrap_or(0);
        self.index_of.clear();
        self.index_of.resize(max, u32::MAX);
        for (k, id) in ids.iter().enumerate() {
            self.index_of[id.0 as usize] = k as u32;
        }
    }

    fn bead_indices(&self, cell: usize) -> Vec<usize> {
        self.cells[cell]
            .beads
            .iter()
            .map(|id| self.index_of[id.0 as usize] as usize)
            .collect()
    }

    /// Membrane forces of the initial configuration (the inner loop starts from them).
    fn init_membrane_forces(&mut self) -> Result<()> {
        for c in 0..self.cells.len() {
            let idx = self.bead_indices(c);
            let chain = self.cells[c].gather_chain(&self.domain, &self.particles.position, &idx);
            self.cells[c].eval_membrane(&chain)?;
        }
        Ok(())
    }

    /// The inner r-RESPA loop of every cell's beads.
    fn membrane_substeps(&mut self) -> Result<()> {
        let t0 = Instant::now();
        for c in 0..self.cells.len() {
            let idx = self.bead_indices(c);
            let im = self.inv_mass[self.cells[c].membrane.index()];
            let p = &mut self.particles;
            let input = SubstepInput {
                domain: &self.domain,
                dt: self.integrator.dt,
                lambda: self.integrator.lambda,
                inv_mass: im,
                bead_index: &idx,
                position: &mut p.position,
                velocity: &mut p.velocity,
                predicted: &mut p.predicted_velocity,
                force: &p.force,
            };
            if let Err((bead, e)) = self.cells[c].substep(input) {
                self.timings.add(Stage::Membrane, t0.elapsed());
                return Err(Error::Unstable {
                    step: self.step + 1,
                    particle: self.cells[c].beads[bead],
                    quantity: "membrane",
                    value: Real::NAN,
                    hint: format!(
                        "{e}; the membrane forces diverged: raise the sub-steps (now {}) or lower \
                         dt; {}",
                        self.cells[c].substeps,
                        self.report.hint()
                    ),
                });
            }
        }
        self.timings.add(Stage::Membrane, t0.elapsed());
        Ok(())
    }

    /// Bounces fluid particles off the moving membranes and checks every side.
    fn membrane_barrier(&mut self) {
        let t0 = Instant::now();
        for c in 0..self.cells.len() {
            let idx = self.bead_indices(c);
            let p = &mut self.particles;
            let mut input = BarrierInput {
                domain: &self.domain,
                dt: self.integrator.dt,
                position: &mut p.position,
                velocity: &mut p.velocity,
                predicted: &mut p.predicted_velocity,
                previous: &p.previous_position,
                species: &p.species,
                id: &p.id,
                inv_mass: &self.inv_mass,
                is_membrane: &self.is_membrane,
                bead_index: &idx,
            };
            self.barrier_stats += barrier::apply(&self.cells[c], &mut input);
        }
        self.timings.add(Stage::Barrier, t0.elapsed());
    }

    /// The guard's checks; `particles_fine` is the particle test the closing kick ran (see
    /// [`integrator::kick`]). If it failed, the first bad particle is searched in
    /// storage order.
    fn check_stability(&self, particles_fine: bool) -> Result<()> {
        let p = &self.particles;
        let dt = self.integrator.dt;
        let limit = self.max_displacement;
        for k in 0..if particles_fine { 0 } else { p.len() } {
            let (quantity, value) = if !p.position[k].is_finite() {
                ("position", p.position[k].length())
            } else if !p.velocity[k].is_finite() {
                ("velocity", p.velocity[k].length())
            } else if !p.force[k].is_finite() {
                ("force", p.force[k].length())
            } else if (p.velocity[k] * dt).length_squared() > limit * limit {
                ("displacement", (p.velocity[k] * dt).length())
            } else {
                continue;
            };
            return Err(Error::Unstable {
                step: self.step,
                particle: p.id[k],
                quantity,
                value,
                hint: format!(
                    "dt = {dt} is too large for this scene or the input drives it too hard; \
                     try a smaller dt or a weaker forcing (displacement limit {limit} r_c per \
                     step); {}",
                    self.report.hint()
                ),
            });
        }
        for (c, cell) in self.cells.iter().enumerate() {
            let beads = self.cell_beads(c).unwrap_or_default();
            let n = beads.len();
            let l0 = cell.reference_perimeter / n.max(1) as Real;
            let unstable =
                |bead: usize, quantity: &'static str, value: Real, what: String| Error::Unstable {
                    step: self.step,
                    particle: cell.beads[bead],
                    quantity,
                    value,
                    hint: format!(
                        "{what} in cell {c} at dt = {dt} with {} sub-steps: lower dt, raise \
                         the sub-steps or soften the forcing; {}",
                        cell.substeps,
                        self.report.hint()
                    ),
                };
            if let Some((k, l)) = guard::bad_bond(&beads, l0) {
                return Err(unstable(
                    k,
                    "bond length",
                    l,
                    format!(
                        "bond {k} is {:.3} l0 long (allowed {} to {} l0, l0 = {l0:.4} r_c)",
                        l / l0,
                        guard::BOND_COMPRESSION_LIMIT,
                        guard::BOND_STRETCH_LIMIT
                    ),
                ));
            }
            if let Err(e) = crate::membrane::ring::check_simple(&beads) {
                use crate::membrane::MembraneError as M;
                let (bead, value) = match e {
                    M::SelfIntersection { bond_a, bond_b } => (bond_a, bond_b as Real),
                    _ => (0, Real::NAN),
                };
                return Err(unstable(
                    bead.min(n.saturating_sub(1)),
                    "membrane self-intersection",
                    value,
                    format!("{e} (value: the second bond)"),
                ));
            }
        }
        Ok(())
    }

    /// The time-step limits of the scene at step `dt` (see [`crate::guard`]).
    fn compute_report(&self, dt: Real) -> Result<StabilityReport> {
        let p = &self.particles;
        let density = p.len() as Real / self.domain.area();
        let mut present = vec![false; self.species.len()];
        for s in &p.species {
            present[s.index()] = true;
        }
        let mut limits = Vec::new();
        let ids: Vec<_> = self.species.iter().map(|(id, _)| id).collect();
        for (a, &i) in ids.iter().enumerate() {
            for &j in &ids[a..] {
                let ims = self.inverse_mass(i) + self.inverse_mass(j);
                if !(present[i.index()] && present[j.index()]) || ims == 0.0 {
                    continue;
                }
                let c = self.dpd.coefficients(i, j);
                let pair = format!(
                    "{}-{}",
                    self.species.get(i)?.name,
                    self.species.get(j)?.name
                );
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
        for (k, cell) in self.cells.iter().enumerate() {
            let b = cell.membrane;
            let l0 = cell.reference_perimeter / cell.beads.len().max(1) as Real;
            for &f in &ids {
                let gamma_fb = self.dpd.coefficients(f, b).gamma;
                if f == b || !present[f.index()] || self.inverse_mass(f) == 0.0 || gamma_fb <= 0.0 {
                    continue;
                }
                let own = self.dpd.coefficients(f, f).gamma * density * std::f64::consts::PI / 12.0
                    * 2.0
                    * self.inverse_mass(f);
                let line = gamma_fb / (3.0 * l0) * (self.inverse_mass(f) + self.inverse_mass(b));
                limits.push(guard::membrane_friction_limit(
                    format!(
                        "DPD friction of {} at the membrane of cell {k} (advisory)",
                        self.species.get(f)?.name
                    ),
                    own + line,
                    dt,
                ));
            }
            let mass = self.species.get(cell.membrane)?.mass;
            let omega = cell.model.omega_max(mass);
            if omega > 0.0 {
                limits.push(guard::membrane_limit(k, omega, cell.substeps, dt));
            }
        }
        Ok(StabilityReport {
            dt,
            density,
            limits,
        })
    }

    /// The time-step limits of this scene: for each stiff effect its rate, phase per step and
    /// largest stable `dt` (see [`crate::guard`] for the estimates). The builder refused the
    /// scene if an enforced phase was beyond its bound.
    pub fn stability_report(&self) -> &StabilityReport {
        &self.report
    }

    /// Positions and velocities of the last step that passed the stability guard (the build
    /// state if the guard is off or no guard step has passed yet), if the builder was asked to
    /// keep them ([`SimulationBuilder::keep_last_good_state`]; `None` otherwise). After an
    /// [`Error::Unstable`], the particles hold the failed step; this holds the last good one.
    pub fn last_good_state(&self) -> Option<&GoodState> {
        self.good.as_ref()
    }

    /// Changes the time step (e.g. after equilibrating a random start at a smaller one). The
    /// forces of the current step stay valid; the next step uses the new `dt`.
    pub fn set_dt(&mut self, dt: Real) -> Result<()> {
        let vv = VelocityVerlet {
            dt,
            ..self.integrator
        };
        vv.validate()?;
        let report = self.compute_report(dt)?;
        report.check()?;
        self.report = report;
        self.integrator = vv;
        Ok(())
    }

    /// The wall interfaces and velocities of a walled channel (`None` without walls).
    pub fn walls(&self) -> Option<&WallGeometry> {
        self.walls.as_ref()
    }

    /// Mobile particles that the bounce-back found more than a channel height outside the fluid
    /// region (they were clamped back to the interface); zero in a sound run. Without walls, 0.
    pub fn lost_particles(&self) -> u64 {
        self.lost_particles
    }

    /// The adaptive near-wall force's potentials `(h, U(h))` at its bin centres (`r_c`, `kT`),
    /// `h` the distance from the interface, for the lower and upper wall; `None` without one.
    pub fn wall_force_potential(&self) -> Option<[Vec<(Real, Real)>; 2]> {
        self.wall_force
            .as_ref()
            .map(|s| [s.potential(0), s.potential(1)])
    }

    /// `true` while the adaptive near-wall force still learns its potential.
    pub fn wall_force_adapting(&self) -> bool {
        self.wall_force.as_ref().is_some_and(|s| s.adapting())
    }

    /// Momentum `sum m (v - v')` that bounce-back has handed to the lower and upper wall since
    /// the build (`m r_c / t_DPD`); `None` without walls.
    pub fn wall_impulses(&self) -> Option<[Vector; 2]> {
        self.walls.map(|_| self.wall_impulse)
    }

    /// The DPD force of the current step on the lower and upper wall: the sum of the forces on
    /// each wall's frozen particles (`kT / r_c`; forces between particles of one wall cancel).
    /// `None` without walls.
    pub fn wall_forces(&self) -> Option<[Vector; 2]> {
        let g = self.walls?;
        let p = &self.particles;
        let mut f = [Vector::ZERO; 2];
        for k in 0..p.len() {
            if self.inv_mass[p.species[k].index()] == 0.0 {
                let side = usize::from(p.position[k].y >= g.upper);
                if !g.contains(p.position[k].y) {
                    f[side] += p.force[k];
                }
            }
        }
        Some(f)
    }

    /// Adds the current step to a [`WallShearStress`] meter: the walls' DPD forces and the
    /// bounce-back momentum so far. Without walls, nothing is added.
    pub fn sample_wall_forces(&self, meter: &mut WallShearStress) {
        if let (Some(f), Some(j)) = (self.wall_forces(), self.wall_impulses()) {
            meter.add(self.time(), self.domain.size().x, f, j);
        }
    }

    /// Adds the current state to a [`ShearStressProfile`]: the kinetic term of every mobile
    /// particle and the conservative + dissipative force of every pair within `r_c`, at the
    /// velocities the step's forces used (all species, walls included; the membrane's spring,
    /// area and bending forces are not pair forces of the fluid and are left out). In a box
    /// periodic in y the pair lines are wrapped.
    pub fn sample_shear_stress(&self, profile: &mut ShearStressProfile) {
        let p = &self.particles;
        // The dissipative force must see the velocities the step's forces saw: the prediction
        // `v~`, or for lambda = 1/2 the half-kicked `v - dt/2 f/m`. The fully kicked velocities
        // already carry half of that friction, and its phase per step is O(1) at gamma = 45.
        let used: Vec<Vector> = if p.predicted_velocity.is_empty() {
            let half = 0.5 * self.integrator.dt;
            (0..p.len())
                .map(|k| {
                    let im = self.inv_mass[p.species[k].index()];
                    p.velocity[k] - p.force[k] * (half * im)
                })
                .collect()
        } else {
            p.predicted_velocity.clone()
        };
        let input = StressInput {
            particles: p,
            inv_mass: &self.inv_mass,
            used_velocity: &used,
            cell_list: &self.cell_list,
            dpd: &self.dpd,
            domain: &self.domain,
        };
        crate::observe::sample_shear_stress(profile, &input);
    }

    /// Mobile particles currently outside the fluid region `[t, Ly - t)` of a walled channel
    /// (always zero between steps: the bounce-back puts every crossing particle back).
    pub fn particles_outside_channel(&self) -> usize {
        let Some(w) = self.walls else { return 0 };
        let p = &self.particles;
        (0..p.len())
            .filter(|&k| self.inverse_mass(p.species[k]) != 0.0 && !w.contains(p.position[k].y))
            .count()
    }

    /// The derived tables a checkpoint must agree with (see `crate::checkpoint`).
    pub(crate) fn checkpoint_view(&self) -> crate::checkpoint::View<'_> {
        crate::checkpoint::View {
            inv_mass: &self.inv_mass,
            is_membrane: &self.is_membrane,
            drift: &self.drift,
            index_of: &self.index_of,
            cell_list: &self.cell_list,
        }
    }

    /// The particles (sorted by cell; identify them by id).
    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// The cells of the scene.
    pub fn cells(&self) -> &[Cell] {
        &self.cells
    }

    /// Bead positions of cell `cell` in ring order, as one continuous chain (unwrapped across
    /// periodic sides; r_c).
    pub fn cell_beads(&self, cell: usize) -> Option<Vec<Vector>> {
        (cell < self.cells.len()).then(|| {
            let idx = self.bead_indices(cell);
            self.cells[cell].gather_chain(&self.domain, &self.particles.position, &idx)
        })
    }

    /// Bead velocities of cell `cell` in ring order (r_c / t_DPD).
    pub fn cell_bead_velocities(&self, cell: usize) -> Option<Vec<Vector>> {
        (cell < self.cells.len()).then(|| {
            self.bead_indices(cell)
                .into_iter()
                .map(|i| self.particles.velocity[i])
                .collect()
        })
    }

    /// The measures of cell `cell` now (see [`crate::cells::observe::snapshot`]), with the
    /// symmetry error taken about the line `y = axis`.
    pub fn cell_snapshot(
        &self,
        cell: usize,
        axis: Real,
    ) -> Result<crate::cells::observe::CellSnapshot> {
        let beads = self
            .cell_beads(cell)
            .ok_or(Error::invalid("cell", cell, "no such cell"))?;
        let velocities = self.cell_bead_velocities(cell).unwrap_or_default();
        crate::cells::observe::snapshot(&beads, &velocities, self.cells[cell].references(), axis)
    }

    /// Counters of the membrane barrier (crossings bounced, leaks found).
    pub fn barrier_stats(&self) -> BarrierStats {
        self.barrier_stats
    }

    /// The box.
    pub fn domain(&self) -> &Domain {
        &self.domain
    }

    /// The species table.
    pub fn species(&self) -> &SpeciesTable {
        &self.species
    }

    /// The DPD pair-force effect.
    pub fn dpd(&self) -> &DpdPairForces {
        &self.dpd
    }

    /// The integrator parameters.
    pub fn integrator(&self) -> &VelocityVerlet {
        &self.integrator
    }

    /// Target `kT` of the thermostat.
    pub fn kt(&self) -> Real {
        self.kt
    }

    /// The noise seed.
    pub fn seed(&self) -> Seed {
        self.seed
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// Simulated time `step_count() * dt` in `t_DPD`.
    pub fn time(&self) -> Real {
        self.step as Real * self.integrator.dt
    }

    /// The effects this scene holds.
    pub fn effects(&self) -> &[Effect] {
        &self.effects
    }

    /// `true` if the scene holds `effect`.
    pub fn has_effect(&self, effect: Effect) -> bool {
        self.effects.contains(&effect)
    }

    /// Wall time per stage since build (or the last [`reset_timings`](Self::reset_timings)).
    pub fn timings(&self) -> &Timings {
        &self.timings
    }

    /// Clears the timings (e.g. after equilibration).
    pub fn reset_timings(&mut self) {
        self.timings = Timings::default();
    }

    /// Work done per effect since build.
    pub fn work_counters(&self) -> WorkCounters {
        self.counters
    }

    /// The pair sums (virials, counts) of the last force evaluation; the virials are zero
    /// unless the builder tracks them ([`SimulationBuilder::track_virial`]).
    pub fn pair_sums(&self) -> PairSums {
        self.pair_sums
    }

    /// The conservative pair virial `sum_{i<j} r_ij . F^C_ij` of the current positions (`kT`):
    /// from the last force evaluation when the virial is tracked, otherwise computed now by a
    /// pair pass of the conservative force alone (the same pairs, products and order, so the
    /// same bits).
    pub fn conservative_virial(&self) -> Real {
        if self.track_virial {
            return self.pair_sums.virial_conservative;
        }
        let p = &self.particles;
        let frozen = self.frozen_species();
        let input = PairInput {
            position: &p.position,
            velocity: &p.velocity,
            id: &p.id,
            species: &p.species,
            frozen: &frozen,
            noise: StepNoise::new(self.seed, self.step),
            inv_sqrt_dt: 1.0 / self.integrator.dt.sqrt(),
            virial: true,
        };
        let mut scratch = vec![Vector::ZERO; p.len()];
        self.dpd
            .pair_forces(
                &input,
                &self.cell_list,
                &mut scratch,
                Kernel::ConservativeOnly,
            )
            .virial_conservative
    }

    /// Per species index, `true` if frozen (the pair loop skips pairs of two frozen particles).
    fn frozen_species(&self) -> Vec<bool> {
        self.inv_mass.iter().map(|&m| m == 0.0).collect()
    }

    /// Inverse mass of a species (0 for frozen species).
    pub fn inverse_mass(&self, species: SpeciesId) -> Real {
        self.inv_mass.get(species.index()).copied().unwrap_or(0.0)
    }

    /// Number of mobile particles.
    pub fn mobile_count(&self) -> usize {
        let p = &self.particles;
        p.species
            .iter()
            .filter(|s| self.inverse_mass(**s) != 0.0)
            .count()
    }

    /// `true` if the dynamics conserve total momentum (fully periodic, no body force, nothing
    /// frozen): the temperature then has two fewer degrees of freedom.
    pub fn conserves_momentum(&self) -> bool {
        self.domain.is_fully_periodic()
            && self.body_force.is_none()
            && self.species.iter().all(|(_, s)| s.mobile)
    }

    /// Kinetic energy `sum m v^2 / 2` of the mobile particles (`kT`).
    pub fn kinetic_energy(&self) -> Real {
        let p = &self.particles;
        (0..p.len())
            .filter_map(|k| {
                let im = self.inverse_mass(p.species[k]);
                (im != 0.0).then(|| 0.5 * p.velocity[k].length_squared() / im)
            })
            .sum()
    }

    /// Kinetic temperature `sum m v^2 / N_f` with `N_f = 2 N` degrees of freedom in 2-D, less
    /// two when total momentum is conserved (see [`conserves_momentum`](Self::conserves_momentum)).
    pub fn kinetic_temperature(&self) -> Real {
        let n = self.mobile_count() as Real;
        let dof = if self.conserves_momentum() {
            2.0 * n - 2.0
        } else {
            2.0 * n
        };
        if dof <= 0.0 {
            return 0.0;
        }
        2.0 * self.kinetic_energy() / dof
    }

    /// Virial pressure of the 2-D fluid, `P = (sum m v^2 / 2 + sum_{i<j} r_ij . F^C_ij / 2) / A`
    /// (units `kT / r_c^2`), from the conservative force only (the dissipative and random
    /// contributions average to zero in equilibrium; [`pair_sums`](Self::pair_sums) has both
    /// when tracked). Costs a pair pass unless the virial is tracked
    /// ([`SimulationBuilder::track_virial`]).
    pub fn pressure(&self) -> Real {
        (self.kinetic_energy() + 0.5 * self.conservative_virial()) / self.domain.area()
    }

    /// Total momentum `sum m v` of the mobile particles.
    pub fn total_momentum(&self) -> Vector {
        let p = &self.particles;
        (0..p.len())
            .filter_map(|k| {
                let im = self.inverse_mass(p.species[k]);
                (im != 0.0).then(|| p.velocity[k] / im)
            })
            .sum()
    }
}
