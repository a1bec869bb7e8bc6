//! Checkpoints: the state of a [`Simulation`] in one file, restored bit for bit.
//!
//! A resumed run is bit-identical to an uninterrupted one. The file holds the scene's
//! configuration (what the builder was told) and the state: every per-particle field in
//! storage order (positions, velocities, forces, ids, species, the integrator's predicted
//! velocities), the step counter (the noise is a hash of it and the seed), each cell's
//! particles and last membrane forces, the last good state if kept, and each part's own state
//! (the DPD force's last sums, the bounce-back's and barrier's counts, the near-wall force's
//! learnt potential, an external force's pulls). Caches (the cell list, the id index, the
//! time-step report, the barrier's previous positions) are rebuilt on load, so reshaping a
//! cache changes no file; the wall-time [`Timings`](crate::effects::Timings) start again
//! from zero.
//!
//! # Format (version 2)
//!
//! ```text
//! DPD-RBC CHECKPOINT v2 <payload bytes> <FNV-1a 64 of the payload, 16 hex digits>\n
//! <payload: {"config": ..., "state": ..., "forces": [[name, state], ...],
//!            "boundaries": [[name, state], ...]} as JSON>
//! ```
//!
//! The payload is JSON written by `serde_json`: its float formatting (ryu) writes the shortest
//! decimal that parses back to the same `f64`, and the crate enables `serde_json`'s
//! `float_roundtrip` so that parsing is exact too (`tests/checkpoint.rs` checks random bit
//! patterns). The length and checksum catch truncated and damaged files; a file that passes them
//! is rebuilt through the builder's own validation and checked for consistency (array lengths,
//! species indices, bead ids, the parts of the step) before it is accepted. Version 1 files
//! (which stored the simulation's caches) are refused with
//! [`Error::CheckpointVersion`]. A file is written to a temporary sibling and renamed over the
//! target, so a crash never leaves a torn checkpoint.
//!
//! A scene with user parts (forces or boundaries given to the builder) is saved with their
//! names and states; it is loaded with [`Simulation::load_with`], which adds the same parts
//! again before their states are restored.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::cells::{Cell, CellState};
use crate::error::{Error, Result};
use crate::guard::GoodState;
use crate::math::{Real, Vector};
use crate::membrane::ring;
use crate::particles::Particles;
use crate::scene::Scene;
use crate::simulation::{Simulation, SimulationBuilder};

/// The format version this build writes and reads.
pub const FORMAT_VERSION: u32 = 2;

/// First bytes of every checkpoint file.
pub const MAGIC: &str = "DPD-RBC CHECKPOINT v";

/// The payload of a checkpoint.
#[derive(Debug, Serialize, Deserialize)]
struct Payload {
    scene: Scene,
    state: State,
    forces: Vec<(String, Option<serde_json::Value>)>,
    boundaries: Vec<(String, Option<serde_json::Value>)>,
}

/// The state of the system at a step.
#[derive(Debug, Serialize, Deserialize)]
struct State {
    step: u64,
    steps_taken: u64,
    particles: Particles,
    cells: Vec<CellState>,
    good: Option<GoodState>,
}

/// FNV-1a, 64 bit: a cheap checksum against damaged files (not against tampering).
fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The checkpoint bytes of `sim`.
///
/// A cell with a user membrane term ([`crate::cells::CellConfig::with_term`]) cannot be
/// stored yet (the term's code is not data): that is an [`Error::Checkpoint`] naming the cell and
/// the term, rather than a file that would resume without it.
pub fn to_bytes(sim: &Simulation) -> Result<Vec<u8>> {
    for (c, cell) in sim.cells().iter().enumerate() {
        if let Some(name) = cell.user_term_names().first() {
            return Err(Error::Checkpoint {
                path: String::new(),
                reason: format!(
                    "cell {c} has the user membrane term `{name}`; a checkpoint rebuilds a \
                     cell's model from its configuration, which cannot name user terms, so this \
                     state is not saved"
                ),
            });
        }
    }
    refuse_non_finite(sim)?;
    let payload = Payload {
        scene: sim.scene.clone(),
        state: State {
            step: sim.system.step,
            steps_taken: sim.steps_taken,
            particles: sim.system.particles.clone(),
            cells: sim.system.cells.iter().map(Cell::state).collect(),
            good: sim.good.clone(),
        },
        forces: sim
            .forces
            .iter()
            .map(|f| (f.name().to_string(), f.save_state()))
            .collect(),
        boundaries: sim
            .boundaries
            .iter()
            .map(|b| (b.name().to_string(), b.save_state()))
            .collect(),
    };
    let payload = serde_json::to_vec(&payload).map_err(|e| Error::Checkpoint {
        path: String::new(),
        reason: format!("cannot serialise the state: {e} (non-finite values?)"),
    })?;
    let mut out = format!(
        "{MAGIC}{FORMAT_VERSION} {} {:016x}\n",
        payload.len(),
        fnv1a64(&payload)
    )
    .into_bytes();
    out.extend_from_slice(&payload);
    Ok(out)
}

/// [`Error::NonFiniteState`] for a state holding a NaN or infinite value (JSON would write it as
/// `null`, which no load reads back): particles, membrane forces, the last good state.
fn refuse_non_finite(sim: &Simulation) -> Result<()> {
    let step = sim.system.step;
    let error = |particle, quantity, value: Vector| Error::NonFiniteState {
        step,
        particle,
        quantity,
        value: value.to_string(),
    };
    if let Some((id, quantity, v)) = crate::guard::non_finite_particle(&sim.system.particles) {
        return Err(error(id, quantity, v));
    }
    for cell in &sim.system.cells {
        if let Some(k) = cell.membrane_force.iter().position(|f| !f.is_finite()) {
            return Err(error(
                cell.beads[k],
                "membrane force",
                cell.membrane_force[k],
            ));
        }
    }
    if let Some(g) = &sim.good {
        for (k, (r, v)) in g.position.iter().zip(&g.velocity).enumerate() {
            if !(r.is_finite() && v.is_finite()) {
                let bad = if r.is_finite() { *v } else { *r };
                return Err(error(g.id[k], "last good state", bad));
            }
        }
    }
    Ok(())
}

/// Restores a simulation from checkpoint bytes; `path` names the source in errors.
pub fn from_bytes(bytes: &[u8], path: &str) -> Result<Simulation> {
    from_bytes_with(bytes, path, |b| b)
}

/// [`from_bytes`] for a scene with user parts: `parts` adds them to the rebuilt builder.
pub fn from_bytes_with(
    bytes: &[u8],
    path: &str,
    parts: impl FnOnce(SimulationBuilder) -> SimulationBuilder,
) -> Result<Simulation> {
    let bad = |reason: String| Error::Checkpoint {
        path: path.to_string(),
        reason,
    };
    let Some(rest) = bytes.strip_prefix(MAGIC.as_bytes()) else {
        return Err(bad(format!(
            "not a dpd-rbc checkpoint (it does not start with `{MAGIC}`)"
        )));
    };
    let Some(eol) = rest.iter().position(|&b| b == b'\n') else {
        return Err(bad("the header line is truncated".into()));
    };
    let header =
        std::str::from_utf8(&rest[..eol]).map_err(|_| bad("the header line is not text".into()))?;
    let payload = &rest[eol + 1..];
    let fields: Vec<&str> = header.split(' ').collect();
    let version: u32 = fields
        .first()
        .and_then(|v| v.parse().ok())
        .ok_or_else(|| bad(format!("unreadable version in header `{header}`")))?;
    if version != FORMAT_VERSION {
        return Err(Error::CheckpointVersion {
            path: path.to_string(),
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    let (Some(len), Some(sum), 3) = (
        fields.get(1).and_then(|v| v.parse::<usize>().ok()),
        fields.get(2).and_then(|v| u64::from_str_radix(v, 16).ok()),
        fields.len(),
    ) else {
        return Err(bad(format!(
            "header `{header}` is not `<version> <bytes> <checksum>`"
        )));
    };
    if payload.len() != len {
        return Err(bad(format!(
            "truncated or padded: the header promises {len} payload bytes, the file has {}",
            payload.len()
        )));
    }
    let found = fnv1a64(payload);
    if found != sum {
        return Err(bad(format!(
            "damaged: payload checksum {found:016x}, the header says {sum:016x}"
        )));
    }
    let payload: Payload = serde_json::from_slice(payload)
        .map_err(|e| bad(format!("payload does not decode: {e}")))?;
    restore(payload, parts).map_err(|e| match e {
        Error::Checkpoint { reason, .. } => bad(reason),
        e => bad(format!("the saved scene does not build: {e}")),
    })
}

/// Rebuilds the simulation of a decoded payload.
fn restore(
    payload: Payload,
    parts: impl FnOnce(SimulationBuilder) -> SimulationBuilder,
) -> Result<Simulation> {
    let Payload {
        scene: config,
        state,
        forces,
        boundaries,
    } = payload;
    let invalid = |reason: String| Error::Checkpoint {
        path: String::new(),
        reason,
    };
    check_particles(&config, &state).map_err(invalid)?;
    let builder = parts(SimulationBuilder::from_scene(config));
    let cell_states = state.cells;
    let mut sim = builder.restore(state.particles, |config| {
        rebuild_cells(config, cell_states).map_err(invalid)
    })?;
    sim.system.step = state.step;
    sim.steps_taken = state.steps_taken;
    if sim.good.is_some() != state.good.is_some() {
        return Err(invalid(
            "the last good state does not match the guard settings".into(),
        ));
    }
    sim.good = state.good;
    let names: Vec<&str> = sim.forces.iter().map(|f| f.name()).collect();
    check_part_names("force", &names, &forces)?;
    for (f, (_, state)) in sim.forces.iter_mut().zip(forces) {
        if let Some(state) = state {
            f.load_state(state)?;
        }
    }
    let names: Vec<&str> = sim.boundaries.iter().map(|b| b.name()).collect();
    check_part_names("boundary", &names, &boundaries)?;
    for (b, (_, state)) in sim.boundaries.iter_mut().zip(boundaries) {
        if let Some(state) = state {
            b.load_state(state)?;
        }
    }
    check_state(&sim).map_err(invalid)?;
    Ok(sim)
}

/// Checks a restored state against its scene: every position where the step leaves it (inside
/// the box along periodic axes, mobile particles in the walls' fluid region), each cell's beads
/// and cytosol (existing particles of the right species, each in one cell only, every particle
/// of a membrane species a bead), the particles of every species whose count the scene fixes,
/// and ids below the last the scene places.
fn check_state(sim: &Simulation) -> std::result::Result<(), String> {
    let system = &sim.system;
    let p = &system.particles;
    let size = system.domain.size();
    let [px, py] = system.domain.periodic_axes();
    let name = |k: usize| {
        system
            .species
            .get(p.species[k])
            .map_or("?".to_string(), |s| s.name.clone())
    };
    for k in 0..p.len() {
        let r = p.position[k];
        if (px && !(0.0..size.x).contains(&r.x)) || (py && !(0.0..size.y).contains(&r.y)) {
            return Err(format!(
                "particle {} at ({}, {}) lies outside the periodic box {} x {}",
                p.id[k], r.x, r.y, size.x, size.y
            ));
        }
    }
    if let Some(g) = sim.walls() {
        for k in 0..p.len() {
            if system.is_mobile(p.species[k]) && !g.contains(p.position[k].y) {
                return Err(format!(
                    "mobile particle {} of species `{}` at y = {} lies inside a wall (the fluid \
                     lives in [{}, {}))",
                    p.id[k],
                    name(k),
                    p.position[k].y,
                    g.lower,
                    g.upper
                ));
            }
        }
    }
    // Who owns each id: 0 nobody, 2 c + 1 a bead of cell c, 2 c + 2 its cytosol.
    let mut owner = vec![0usize; system.index_of.len()];
    let role = |o: usize| {
        if o % 2 == 1 {
            format!("a bead of cell {}", (o - 1) / 2)
        } else {
            format!("cytosol of cell {}", (o - 2) / 2)
        }
    };
    for (c, cell) in system.cells.iter().enumerate() {
        for &b in &cell.beads {
            let Some(k) = system.index_of(b) else {
                return Err(format!(
                    "bead {b} of cell {c} is not a particle of the state"
                ));
            };
            if p.species[k] != cell.membrane {
                return Err(format!(
                    "bead {b} of cell {c} is a particle of species `{}`, not of its membrane \
                     species",
                    name(k)
                ));
            }
            let o = &mut owner[b.0 as usize];
            if *o != 0 {
                return Err(format!("bead {b} of cell {c} is also {}", role(*o)));
            }
            *o = 2 * c + 1;
        }
        if !cell.cytosol_ids.is_empty() && cell.cytosol.is_none() {
            return Err(format!(
                "cell {c} has no cytosol in the scene but {} saved cytosol particles",
                cell.cytosol_ids.len()
            ));
        }
        if let Some(w) = cell.cytosol_ids.windows(2).find(|w| w[0] >= w[1]) {
            return Err(format!(
                "the cytosol ids of cell {c} are not sorted and unique ({} before {})",
                w[0], w[1]
            ));
        }
        for &id in &cell.cytosol_ids {
            let Some(k) = system.index_of(id) else {
                return Err(format!(
                    "cytosol particle {id} of cell {c} is not a particle of the state"
                ));
            };
            if Some(p.species[k]) != cell.cytosol.map(|cy| cy.species) {
                return Err(format!(
                    "cytosol particle {id} of cell {c} is of species `{}`, not of its cytosol \
                     species",
                    name(k)
                ));
            }
            let o = &mut owner[id.0 as usize];
            if *o != 0 {
                return Err(format!(
                    "cytosol particle {id} of cell {c} is also {}",
                    role(*o)
                ));
            }
            *o = 2 * c + 2;
        }
    }
    for k in 0..p.len() {
        if system.is_membrane(p.species[k]) && owner[p.id[k].0 as usize].is_multiple_of(2) {
            return Err(format!(
                "particle {} is of the membrane species `{}` but no cell's bead",
                p.id[k],
                name(k)
            ));
        }
    }
    let (expected, id_end) =
        crate::simulation::expected_counts(&sim.scene, &system.domain, sim.walls(), &system.cells)
            .map_err(|e| e.to_string())?;
    if let Some(max) = p.id.iter().max()
        && max.0 as u64 >= id_end
    {
        return Err(format!(
            "particle id {max} is beyond every id the scene places (below {id_end})"
        ));
    }
    let mut found = vec![0u64; system.species.len()];
    for s in &p.species {
        found[s.index()] += 1;
    }
    for (s, sp) in system.species.iter() {
        if let Some(n) = expected[s.index()]
            && n != found[s.index()]
        {
            return Err(format!(
                "species `{}`: the scene places {n} particles of it, the state holds {}",
                sp.name,
                found[s.index()]
            ));
        }
    }
    Ok(())
}

/// Refuses a saved part list that differs from the one the scene rebuilds.
fn check_part_names(
    kind: &str,
    names: &[&str],
    saved: &[(String, Option<serde_json::Value>)],
) -> Result<()> {
    let saved_names: Vec<&str> = saved.iter().map(|(n, _)| n.as_str()).collect();
    if names != saved_names {
        return Err(Error::Checkpoint {
            path: String::new(),
            reason: format!(
                "the saved {kind} list is {saved_names:?} but the scene rebuilds {names:?}; a \
                 scene with user parts is loaded with Simulation::load_with, adding the same parts"
            ),
        });
    }
    Ok(())
}

/// The cells of `config` around the saved particles of each.
fn rebuild_cells(config: &Scene, saved: Vec<CellState>) -> std::result::Result<Vec<Cell>, String> {
    if saved.len() != config.cells.len() {
        return Err(format!(
            "{} saved cells for the {} of the scene",
            saved.len(),
            config.cells.len()
        ));
    }
    let mut cells = Vec::with_capacity(saved.len());
    for (k, (c, s)) in config.cells.iter().zip(saved).enumerate() {
        let fail = |e: Error| format!("cell {k}: {e}");
        let mass = config.species.get(c.membrane).map_err(fail)?.mass;
        // The saved rings must be the shapes' before a shape is resolved (a named shape runs
        // its deflation, sized by its bead count).
        let n = c.shape.beads();
        if s.beads.len() != n || s.membrane_force.len() != n {
            return Err(format!(
                "cell {k}: {} beads and {} membrane forces saved for a shape of {n}",
                s.beads.len(),
                s.membrane_force.len(),
            ));
        }
        let shape = c.shape.points_within(&config.limits).map_err(fail)?;
        let model = c.model_of(&shape, config.kt).map_err(fail)?;
        let beads = c.place(&shape).map_err(fail)?;
        let substeps =
            Cell::substeps_for(k, c, &model, config.dt, mass, config.limits.max_substeps)
                .map_err(fail)?;
        // Cytosol is placed at `round(density * area)` of the placed ring (as at build time).
        let cytosol = match c.cytosol {
            Some(cy) => {
                (cy.density * ring::signed_area(&beads).map_err(|e| fail(e.into()))?).round()
            }
            None => 0.0,
        };
        if s.cytosol_ids.len() as Real != cytosol {
            return Err(format!(
                "cell {k}: {} cytosol particles saved, the scene places {cytosol}",
                s.cytosol_ids.len()
            ));
        }
        let mut cell =
            Cell::from_config(c, &model, &beads, s.beads, s.cytosol_ids, substeps).map_err(fail)?;
        cell.membrane_force = s.membrane_force;
        cells.push(cell);
    }
    Ok(cells)
}

/// Checks that the saved particle arrays are ones the step can run without indexing out of
/// bounds.
fn check_particles(config: &Scene, state: &State) -> std::result::Result<(), String> {
    let p = &state.particles;
    let n = p.position.len();
    let s = config.species.len();
    for (name, len) in [
        ("velocities", p.velocity.len()),
        ("forces", p.force.len()),
        ("ids", p.id.len()),
        ("species entries", p.species.len()),
    ] {
        if len != n {
            return Err(format!("{len} particle {name} for {n} positions"));
        }
    }
    let predicted = if config.integrator().needs_prediction() {
        n
    } else {
        0
    };
    if p.predicted_velocity.len() != predicted {
        return Err(format!(
            "{} predicted velocities, expected {predicted}",
            p.predicted_velocity.len()
        ));
    }
    if let Some(k) = p.species.iter().position(|sp| sp.index() >= s) {
        return Err(format!(
            "particle {} has species {} of {s}",
            p.id[k], p.species[k].0
        ));
    }
    let limits = &config.limits;
    if n as u64 > limits.max_particles {
        return Err(format!(
            "{n} particles, more than limits.max_particles = {}",
            limits.max_particles
        ));
    }
    if let Some(max) = p.id.iter().max()
        && max.0 as u64 >= limits.max_particles
    {
        return Err(format!(
            "particle id {max}: the id index holds one entry per id up to the largest, more \
             than limits.max_particles = {}",
            limits.max_particles
        ));
    }
    let mut ids = p.id.clone();
    ids.sort_unstable();
    if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
        return Err(format!("particle id {} appears twice", w[0]));
    }
    if let Some((id, quantity, v)) = crate::guard::non_finite_particle(p) {
        return Err(format!(
            "the {quantity} of particle {id} is not finite ({v})"
        ));
    }
    if state.step == u64::MAX {
        return Err(format!(
            "the step counter is {}, its maximum: the next step would overflow it",
            state.step
        ));
    }
    if state.steps_taken > state.step {
        return Err(format!(
            "{} steps taken but the step counter is {}",
            state.steps_taken, state.step
        ));
    }
    for (c, cell) in state.cells.iter().enumerate() {
        if let Some(k) = cell.membrane_force.iter().position(|f| !f.is_finite()) {
            return Err(format!(
                "the membrane force on bead {k} of cell {c} is not finite ({})",
                cell.membrane_force[k]
            ));
        }
    }
    if let Some(g) = &state.good {
        if g.id.len() != n || g.position.len() != n || g.velocity.len() != n {
            return Err(format!(
                "the last good state holds {} ids, {} positions and {} velocities for {n} \
                 particles",
                g.id.len(),
                g.position.len(),
                g.velocity.len()
            ));
        }
        if g.step > state.step {
            return Err(format!(
                "the last good state is of step {}, after the state's step {}",
                g.step, state.step
            ));
        }
        if let Some(k) = (0..n).find(|&k| !(g.position[k].is_finite() && g.velocity[k].is_finite()))
        {
            return Err(format!(
                "the last good state of particle {} is not finite",
                g.id[k]
            ));
        }
    }
    Ok(())
}

/// Writes `bytes` to `path` through a temporary sibling and a rename.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    use std::io::Write;
    let name = path
        .file_name()
        .ok_or_else(|| Error::Io {
            path: path.display().to_string(),
            operation: "write",
            reason: "the path has no file name".into(),
        })?
        .to_string_lossy();
    let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp).map_err(|e| Error::io(&tmp, "write", e))?;
        f.write_all(bytes)
            .and_then(|_| f.sync_all())
            .map_err(|e| Error::io(&tmp, "write", e))?;
        std::fs::rename(&tmp, path).map_err(|e| Error::io(path, "rename", e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

impl Simulation {
    /// Saves the whole state to `path` (see [`crate::checkpoint`] for the format). The file is
    /// replaced atomically: readers see the old or the new checkpoint, never a torn one.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let bytes = to_bytes(self).map_err(|e| match e {
            Error::Checkpoint { reason, .. } => Error::Checkpoint {
                path: path.display().to_string(),
                reason,
            },
            e => e,
        })?;
        write_atomic(path, &bytes)
    }

    /// Loads a state saved by [`save`](Self::save). Stepping it gives the same trajectory, bit
    /// for bit, as the run that saved it. A missing file is [`Error::Io`], a file of another
    /// format version [`Error::CheckpointVersion`], a damaged, truncated or inconsistent one
    /// [`Error::Checkpoint`] (also a scene with user parts: use [`load_with`](Self::load_with)).
    pub fn load(path: impl AsRef<Path>) -> Result<Simulation> {
        Self::load_with(path, |b| b)
    }

    /// Loads a state saved by [`save`](Self::save) from a scene with user parts: `parts` adds
    /// them to the rebuilt builder (the same parts in the same order as when it was built;
    /// their saved states are then restored into them).
    pub fn load_with(
        path: impl AsRef<Path>,
        parts: impl FnOnce(SimulationBuilder) -> SimulationBuilder,
    ) -> Result<Simulation> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, "read", e))?;
        from_bytes_with(&bytes, &path.display().to_string(), parts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_matches_reference_values() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}
