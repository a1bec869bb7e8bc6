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
use crate::math::Vector;
use crate::particles::Particles;
use crate::scene::Scene;
use crate::simulation::{Simulation, SimulationBuilder};

mod validate;
use validate::{check_part_names, check_particles, check_state, rebuild_cells};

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
    /// The Lees–Edwards offset of the sliding images (`r_c`; absent without them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sliding_offset: Option<f64>,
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
            sliding_offset: sim.system.domain.sliding().map(|s| s.offset),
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

/// A state given in parts (a distributed run's state gathered on one rank), as a checkpoint
/// would hold it.
pub(crate) struct StateParts {
    pub scene: Scene,
    pub step: u64,
    pub steps_taken: u64,
    /// Every particle (any order: the build sorts them).
    pub particles: Particles,
    pub cells: Vec<CellState>,
    pub good: Option<GoodState>,
    pub sliding_offset: Option<f64>,
    pub forces: Vec<(String, Option<serde_json::Value>)>,
    pub boundaries: Vec<(String, Option<serde_json::Value>)>,
}

/// The simulation of `parts`, rebuilt and checked as a loaded checkpoint is.
pub(crate) fn assemble(parts: StateParts) -> Result<Simulation> {
    let StateParts {
        scene,
        step,
        steps_taken,
        particles,
        cells,
        good,
        sliding_offset,
        forces,
        boundaries,
    } = parts;
    let payload = Payload {
        scene,
        state: State {
            step,
            steps_taken,
            particles,
            cells,
            good,
            sliding_offset,
        },
        forces,
        boundaries,
    };
    restore(payload, |b| b)
}

/// Puts the state `parts` into `sim`, a simulation of the same scene holding as many particles
/// and cells (a distributed run's view, refreshed): the particles in one process' storage
/// order (by cell, then id), the clock, the cells' membrane forces, the last good state and the
/// parts' states. `Err` if the counts differ (then [`assemble`] a new one).
pub(crate) fn update(sim: &mut Simulation, parts: StateParts) -> Result<()> {
    let StateParts {
        particles,
        cells,
        good,
        sliding_offset,
        step,
        steps_taken,
        forces,
        boundaries,
        ..
    } = parts;
    if particles.len() != sim.system.particles.len() || cells.len() != sim.system.cells.len() {
        return Err(Error::Checkpoint {
            path: String::new(),
            reason: format!(
                "{} particles and {} cells for a simulation of {} and {}",
                particles.len(),
                cells.len(),
                sim.system.particles.len(),
                sim.system.cells.len()
            ),
        });
    }
    sim.system.particles = particles;
    // Sorted already: the sort finds every particle in place and moves none (nor the forces).
    sim.system.cell_list.forget();
    sim.system.sort_by_cell();
    sim.system.rebuild_index();
    sim.system.step = step;
    sim.steps_taken = steps_taken;
    if let Some(offset) = sliding_offset {
        sim.system.set_sliding_offset(offset);
    }
    sim.good = good;
    for (cell, state) in sim.system.cells.iter_mut().zip(cells) {
        cell.membrane_force = state.membrane_force;
    }
    for (f, (_, state)) in sim.forces.iter_mut().zip(forces) {
        if let Some(state) = state {
            f.load_state(state)?;
        }
    }
    for (b, (_, state)) in sim.boundaries.iter_mut().zip(boundaries) {
        if let Some(state) = state {
            b.load_state(state)?;
        }
    }
    Ok(())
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
    if let Some(offset) = state.sliding_offset {
        sim.system.set_sliding_offset(offset);
    }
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
