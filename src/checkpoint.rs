//! Checkpoints: the whole state of a [`Simulation`] in one file, restored bit for bit.
//!
//! A resumed run is bit-identical to an uninterrupted one: the file holds every per-particle
//! field in storage order (positions, velocities, forces, ids, species, the integrator's
//! predicted velocities and the barrier's previous positions), the step counter and seed (the
//! noise is a hash of both), the cells with their last membrane forces and references, the
//! counters, walls, body force, integrator, species and resolved pair table. Only the wall-time
//! [`Timings`](crate::effects::Timings) start again from zero.
//!
//! # Format (version 1)
//!
//! ```text
//! DPD-RBC CHECKPOINT v1 <payload bytes> <FNV-1a 64 of the payload, 16 hex digits>\n
//! <payload: the state as JSON>
//! ```
//!
//! The payload is JSON written by `serde_json`: its float formatting (ryu) writes the shortest
//! decimal that parses back to the same `f64`, and the crate enables `serde_json`'s
//! `float_roundtrip` so that parsing is exact too (`tests/checkpoint.rs` checks random bit
//! patterns). The length and checksum catch truncated and damaged files; a file that passes them
//! is still checked for consistency (array lengths, species indices, bead ids) before it is
//! accepted. A file is written to a temporary sibling and renamed over the target, so a crash
//! never leaves a torn checkpoint.

use std::path::Path;

use crate::error::{Error, Result};
use crate::math::Real;
use crate::neighbors::{CellGrid, CellList};
use crate::simulation::Simulation;

/// The format version this build writes and reads.
pub const FORMAT_VERSION: u32 = 1;

/// First bytes of every checkpoint file.
pub const MAGIC: &str = "DPD-RBC CHECKPOINT v";

/// The derived tables of a simulation that a loaded state must agree with.
pub(crate) struct View<'a> {
    pub inv_mass: &'a [Real],
    pub is_membrane: &'a [bool],
    pub drift: &'a [bool],
    pub index_of: &'a [u32],
    pub cell_list: &'a CellList,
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
                    "cell {c} has the user membrane term `{name}`; checkpoints cannot store user \
                     terms yet (a resumed run would lose it), so this state is not saved"
                ),
            });
        }
    }
    let payload = serde_json::to_vec(sim).map_err(|e| Error::Checkpoint {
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

/// Restores a simulation from checkpoint bytes; `path` names the source in errors.
pub fn from_bytes(bytes: &[u8], path: &str) -> Result<Simulation> {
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
    let sim: Simulation = serde_json::from_slice(payload)
        .map_err(|e| bad(format!("payload does not decode: {e}")))?;
    validate(&sim).map_err(bad)?;
    Ok(sim)
}

/// Checks that a decoded state is one the step loop can run without indexing out of bounds.
fn validate(sim: &Simulation) -> std::result::Result<(), String> {
    let p = sim.particles();
    let n = p.len();
    let s = sim.species().len();
    for (name, len) in [
        ("velocity", p.velocity.len()),
        ("force", p.force.len()),
        ("id", p.id.len()),
        ("species", p.species.len()),
    ] {
        if len != n {
            return Err(format!("{len} particle {name}s for {n} positions"));
        }
    }
    let predicted = if sim.integrator().needs_prediction() {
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
    let previous = if sim.cells().is_empty() { 0 } else { n };
    if p.previous_position.len() != previous {
        return Err(format!(
            "{} previous positions, expected {previous}",
            p.previous_position.len()
        ));
    }
    if let Some(k) = p.species.iter().position(|sp| sp.index() >= s) {
        return Err(format!(
            "particle {} has species {} of {s}",
            p.id[k], p.species[k].0
        ));
    }
    let v = sim.checkpoint_view();
    if v.inv_mass.len() != s || v.is_membrane.len() != s || v.drift.len() != s {
        return Err(format!("per-species tables do not cover the {s} species"));
    }
    if !sim.dpd().table().is_dense(s) {
        return Err(format!("the pair table does not cover the {s} species"));
    }
    if *v.cell_list.grid() != CellGrid::new(sim.domain(), sim.dpd().cutoff()) {
        return Err("the cell grid does not match the box and cutoff".into());
    }
    if !sim.cells().is_empty() {
        // Every particle id maps to its storage index (bead lookups rely on it).
        for (k, id) in p.id.iter().enumerate() {
            if v.index_of.get(id.0 as usize) != Some(&(k as u32)) {
                return Err(format!("particle index does not match particle {id}"));
            }
        }
        for (c, cell) in sim.cells().iter().enumerate() {
            if cell.membrane_force.len() != cell.beads.len() {
                return Err(format!("cell {c}: membrane forces do not match its beads"));
            }
            if cell.membrane.index() >= s {
                return Err(format!("cell {c}: membrane species out of range"));
            }
            if let Some(b) = cell.beads.iter().find(|b| {
                v.index_of
                    .get(b.0 as usize)
                    .is_none_or(|&i| i as usize >= n)
            }) {
                return Err(format!("cell {c}: bead {b} is not a particle"));
            }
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
    /// [`Error::Checkpoint`].
    pub fn load(path: impl AsRef<Path>) -> Result<Simulation> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, "read", e))?;
        from_bytes(&bytes, &path.display().to_string())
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
