//! Placing the particles of a scene at build time: fills on a jittered lattice, single
//! particles, cells (beads, removal of the fluid inside, cytosol) and wall particles, with
//! Maxwell-Boltzmann velocities. Ids follow the order of the builder's calls.

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::boundary::{WallGeometry, Walls};
use crate::cells::{Cell, CellConfig};
use crate::domain::Domain;
use crate::error::{Error, Result, require_positive};
use crate::math::{Real, Vector};
use crate::particles::{ParticleId, Particles};
use crate::species::SpeciesTable;

use crate::scene::{Fill, PlacedParticle, Scene};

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

/// One source of particles: a fill or a single particle.
enum Source<'a> {
    Fill(&'a Fill),
    Particle(&'a PlacedParticle),
}

fn add_source(source: Source<'_>, ctx: &mut Placement<'_>) -> Result<()> {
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
    match source {
        Source::Fill(&Fill {
            species: s,
            density,
            min,
            max,
        }) => {
            let sp = species.get(s)?;
            require_positive("density", density)?;
            let mut lo = min.unwrap_or(Vector::ZERO).max(Vector::ZERO);
            let mut hi = max.map_or(domain.size(), |m| m.min(domain.size()));
            if let (Some(w), true) = (walls, sp.mobile) {
                lo.y = lo.y.max(w.lower);
                hi.y = hi.y.min(w.upper);
            }
            let extent = hi - lo;
            if !(extent.x > 0.0 && extent.y > 0.0) {
                return Err(Error::invalid(
                    "fill region",
                    format!("[{lo}, {hi})"),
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
        Source::Particle(&PlacedParticle {
            id,
            species: s,
            position,
            velocity,
        }) => {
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
    let shape = config.shape.points()?;
    let beads = config.place(&shape)?;
    let model = config.model_of(&shape, kt)?;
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
    Cell::from_config(config, &model, &beads, bead_ids, cytosol_ids, dt, mass)
}

/// A 2-D Maxwell–Boltzmann velocity of standard deviation `sd` per component (Box–Muller).
fn maxwell(rng: &mut Xoshiro256PlusPlus, sd: Real) -> Vector {
    let u1: Real = 1.0 - rng.random::<Real>(); // (0, 1]
    let u2: Real = rng.random::<Real>();
    let r = (-2.0 * u1.ln()).sqrt() * sd;
    let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
    Vector::new(r * c, r * s)
}

/// Every particle and cell of the scene `config` describes, in id order: the builder's sources
/// in call order, then the cells, then the wall particles; with the initial flow added and the
/// predicted velocities allocated when the integrator needs them.
pub(crate) fn place(
    config: &Scene,
    domain: &Domain,
    walls: Option<&WallGeometry>,
) -> Result<(Particles, Vec<Cell>)> {
    let mut ctx = Placement {
        domain,
        walls,
        species: &config.species,
        kt: config.kt,
        dt: config.dt,
        cutoff: config.cutoff,
        rng: Xoshiro256PlusPlus::seed_from_u64(config.seed),
        particles: Particles::default(),
        counter: 0,
    };
    for fill in &config.fills {
        add_source(Source::Fill(fill), &mut ctx)?;
    }
    for (k, particle) in config.particles.iter().enumerate() {
        if particle.id.is_some() && particle.velocity.is_none() {
            return Err(Error::invalid(
                "particle id",
                format!("particles[{k}]"),
                "an explicit id needs a velocity",
            ));
        }
        add_source(Source::Particle(particle), &mut ctx)?;
    }
    let mut cells = Vec::with_capacity(config.cells.len());
    for (k, cell) in config.cells.iter().enumerate() {
        cells.push(place_cell(k, cell, &mut ctx)?);
    }
    let Placement {
        mut rng,
        mut particles,
        counter: mut next_id,
        ..
    } = ctx;
    if let (Some(w), Some(g)) = (&config.walls, walls) {
        place_walls(config, w, g, domain, &mut rng, &mut particles, &mut next_id)?;
    }
    let mut ids = particles.id.clone();
    ids.sort_unstable();
    if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
        return Err(Error::invalid("particle id", w[0], "ids must be unique"));
    }
    if let Some(flow) = &config.initial_flow {
        flow.validate()?;
        for k in 0..particles.len() {
            if config.species.get(particles.species[k])?.mobile {
                let u = flow.at(particles.position[k]);
                particles.velocity[k] += u;
            }
        }
    }
    if config.integrator().needs_prediction() {
        particles.predicted_velocity = particles.velocity.clone();
    }
    Ok((particles, cells))
}

/// The frozen particles of both walls, uniformly at random at the wall density (default: the
/// first mobile fill's) with the wall's velocity.
fn place_walls(
    config: &Scene,
    w: &Walls,
    g: &WallGeometry,
    domain: &Domain,
    rng: &mut Xoshiro256PlusPlus,
    particles: &mut Particles,
    next_id: &mut u64,
) -> Result<()> {
    let density = match w.density {
        Some(d) => d,
        None => config
            .fills
            .iter()
            .find(|f| config.species.get(f.species).is_ok_and(|sp| sp.mobile))
            .map(|f| f.density)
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
            let id = fresh_id(next_id)?;
            particles.push(id, w.species, domain.wrap(p), u);
        }
    }
    Ok(())
}
