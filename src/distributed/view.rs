//! The whole run on rank 0: every rank's state gathered into one [`Simulation`], the one a
//! single process would hold at the same step, for observers, summaries and checkpoints.
//!
//! What is gathered: every particle (all its fields), the parts' own states, the last good
//! state. The particles cross bit for bit and the view is sorted like one process' store, so
//! anything computed from them (profiles, shapes, momenta) is one process' value bit for bit.
//! The parts' states are combined field by field against their values when the run was
//! decomposed (the *base*, the same on every rank): a value equal on every rank stays; a
//! number that changed differently is a count or a sum over the ranks' particles (a part's
//! counters, the momentum it handed to the walls), so the view holds
//! `base + sum over ranks of (rank's value - base)`, added in rank order: counts exactly, sums
//! to rounding (the same terms as one process' sum, added in another order). A part whose
//! state holds anything else that differs between ranks cannot be combined (an error naming
//! the field): keep such state the same on every rank.
//! The cells' parts (membrane, contact, membrane viscosity, barrier) run on every rank on every
//! cell, so each rank holds their whole state: it is taken once. The beads, held by every rank
//! with the same bits, are gathered once.
//! The DPD force's sums of the last evaluation are not counts of the whole run: the view
//! evaluates them again over its particles when the force tracks its virials (with the
//! velocities the forces saw when the integrator keeps a prediction; with `lambda = 1/2`, the
//! end-of-step velocities, so the dissipative and random virials are then those of the
//! end-of-step state). Work counters (pair evaluations, noise draws) sum every rank's work,
//! halo pairs included.

use serde_json::Value;

use crate::checkpoint::{StateParts, assemble, update};
use crate::distributed::comm::Communicator;
use crate::error::{Error, Result};
use crate::forces::DpdForce;
use crate::guard::GoodState;
use crate::math::Vector;
use crate::particles::{ParticleId, Particles, SpeciesId};
use crate::simulation::Simulation;

/// The cells' parts: every rank runs them on every cell with the same data (`cells.rs`), so
/// each holds the whole run's state, taken once (from rank 0, checked equal on every rank).
const REPLICATED_PARTS: &[&str] = &[
    "membrane",
    "membrane-contact",
    "membrane-viscosity",
    "membrane-barrier",
];

/// The parts' states of a simulation, by list: forces, then boundaries.
pub(crate) type PartStates = [Vec<(String, Option<Value>)>; 2];

/// The parts' states of `sim` (what a checkpoint saves of them).
pub(crate) fn part_states(sim: &Simulation) -> PartStates {
    [
        sim.forces
            .iter()
            .map(|f| (f.name().to_string(), f.save_state()))
            .collect(),
        sim.boundaries
            .iter()
            .map(|b| (b.name().to_string(), b.save_state()))
            .collect(),
    ]
}

/// Appends particle `k` of `p`: a word of id and species, then position, velocity, force and
/// (when the store holds it) predicted velocity, as IEEE-754 bits.
fn put_particle(p: &Particles, k: usize, out: &mut Vec<u8>) {
    let word = u64::from(p.id[k].0) | (u64::from(p.species[k].0) << 32);
    out.extend_from_slice(&word.to_le_bytes());
    let mut vectors = vec![p.position[k], p.velocity[k], p.force[k]];
    if !p.predicted_velocity.is_empty() {
        vectors.push(p.predicted_velocity[k]);
    }
    for v in vectors {
        out.extend_from_slice(&v.x.to_bits().to_le_bytes());
        out.extend_from_slice(&v.y.to_bits().to_le_bytes());
    }
}

fn word(r: &[u8], i: usize) -> u64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&r[8 * i..8 * i + 8]);
    u64::from_le_bytes(b)
}

fn vector(r: &[u8], i: usize) -> Vector {
    Vector::new(f64::from_bits(word(r, i)), f64::from_bits(word(r, i + 1)))
}

/// One rank's contribution: its particles, its last good state (both in binary: each is a
/// copy of every particle) and its parts' states (JSON).
fn encode(sim: &Simulation) -> Result<Vec<u8>> {
    let p = &sim.system.particles;
    let mut particles = Vec::with_capacity(p.len() * 64);
    for k in 0..p.len() {
        put_particle(p, k, &mut particles);
    }
    let mut good = Vec::new();
    if let Some(g) = &sim.good {
        good.extend_from_slice(&g.step.to_le_bytes());
        for k in 0..g.id.len() {
            good.extend_from_slice(&u64::from(g.id[k].0).to_le_bytes());
            for v in [g.position[k], g.velocity[k]] {
                good.extend_from_slice(&v.x.to_bits().to_le_bytes());
                good.extend_from_slice(&v.y.to_bits().to_le_bytes());
            }
        }
    }
    let parts = serde_json::to_vec(&part_states(sim)).map_err(|e| Error::Communication {
        rank: 0,
        operation: "gather",
        reason: format!("the parts' states do not serialise: {e}"),
    })?;
    let mut out = Vec::with_capacity(24 + particles.len() + good.len() + parts.len());
    out.extend_from_slice(&(particles.len() as u64).to_le_bytes());
    out.extend_from_slice(&particles);
    out.extend_from_slice(&(good.len() as u64).to_le_bytes());
    out.extend_from_slice(&good);
    out.extend_from_slice(&parts);
    Ok(out)
}

/// What one rank sent.
struct Contribution {
    particles: Vec<(ParticleId, SpeciesId, [Vector; 4])>,
    parts: PartStates,
    good: Option<GoodState>,
}

fn decode(data: &[u8], predicted: bool, rank: usize) -> Result<Contribution> {
    let bad = |reason: String| Error::Communication {
        rank,
        operation: "gather",
        reason,
    };
    if data.len() < 8 {
        return Err(bad(format!("a contribution of {} bytes", data.len())));
    }
    let n = word(data, 0) as usize;
    let size = 8 * (7 + if predicted { 2 } else { 0 });
    let body = data
        .get(8..8 + n)
        .filter(|b| b.len().is_multiple_of(size))
        .ok_or_else(|| bad(format!("{n} particle bytes do not fit the contribution")))?;
    let particles = body
        .chunks_exact(size)
        .map(|r| {
            let head = word(r, 0);
            let pred = if predicted {
                vector(r, 7)
            } else {
                Vector::ZERO
            };
            (
                ParticleId(head as u32),
                SpeciesId((head >> 32) as u16),
                [vector(r, 1), vector(r, 3), vector(r, 5), pred],
            )
        })
        .collect();
    let rest = &data[8 + n..];
    if rest.len() < 8 {
        return Err(bad("the last good state's length is missing".into()));
    }
    let g = word(rest, 0) as usize;
    let good_bytes = rest
        .get(8..8 + g)
        .filter(|b| b.is_empty() || (b.len() >= 8 && (b.len() - 8).is_multiple_of(40)))
        .ok_or_else(|| bad(format!("{g} bytes of the last good state do not fit")))?;
    let good = (!good_bytes.is_empty()).then(|| {
        let mut state = GoodState {
            step: word(good_bytes, 0),
            ..GoodState::default()
        };
        for r in good_bytes[8..].chunks_exact(40) {
            state.id.push(ParticleId(word(r, 0) as u32));
            state.position.push(vector(r, 1));
            state.velocity.push(vector(r, 3));
        }
        state
    });
    let parts: PartStates = serde_json::from_slice(&rest[8 + g..])
        .map_err(|e| bad(format!("the parts' states do not decode: {e}")))?;
    Ok(Contribution {
        particles,
        parts,
        good,
    })
}

/// Combines the ranks' values of one part's state against its `base` (see the module docs);
/// `Err` names the first field that is not a count and differs between ranks.
fn combine(base: &Value, ranks: &[&Value], path: &str) -> std::result::Result<Value, String> {
    let first = ranks[0];
    if ranks.iter().all(|v| v.is_u64() || v.is_i64()) {
        let b = base
            .as_i64()
            .map(i128::from)
            .or(base.as_u64().map(i128::from));
        let b = b.unwrap_or(0);
        let total: i128 = ranks
            .iter()
            .map(|v| {
                v.as_i64()
                    .map(i128::from)
                    .or(v.as_u64().map(i128::from))
                    .unwrap_or(0)
                    - b
            })
            .sum::<i128>()
            + b;
        return Ok(if let Ok(u) = u64::try_from(total) {
            Value::from(u)
        } else {
            Value::from(i64::try_from(total).map_err(|_| format!("{path}: the sum overflows"))?)
        });
    }
    match first {
        Value::Object(map) if ranks.iter().all(|v| v.is_object()) => {
            let mut out = serde_json::Map::new();
            for key in map.keys() {
                let values: Vec<&Value> = ranks.iter().map(|v| &v[key.as_str()]).collect();
                out.insert(
                    key.clone(),
                    combine(&base[key.as_str()], &values, &format!("{path}.{key}"))?,
                );
            }
            Ok(Value::Object(out))
        }
        Value::Array(items)
            if ranks
                .iter()
                .all(|v| v.as_array().is_some_and(|a| a.len() == items.len())) =>
        {
            let mut out = Vec::with_capacity(items.len());
            for k in 0..items.len() {
                let values: Vec<&Value> = ranks.iter().map(|v| &v[k]).collect();
                let b = base.get(k).unwrap_or(&Value::Null);
                out.push(combine(b, &values, &format!("{path}[{k}]"))?);
            }
            Ok(Value::Array(out))
        }
        _ if ranks.iter().all(|v| *v == first) => Ok(first.clone()),
        // A number that changed differently on the ranks is a sum over their particles.
        _ if ranks.iter().all(|v| v.is_number()) => {
            let b = base.as_f64().unwrap_or(0.0);
            let total = ranks
                .iter()
                .fold(b, |acc, v| acc + (v.as_f64().unwrap_or(0.0) - b));
            serde_json::Number::from_f64(total)
                .map(Value::Number)
                .ok_or_else(|| format!("{path}: the sum over the ranks is not finite"))
        }
        _ => Err(format!(
            "{path} differs between ranks and is neither a count nor a sum"
        )),
    }
}

/// The combined states of every part; the DPD force's sums may differ (they are evaluated
/// again on the view).
fn combine_parts(base: &PartStates, all: &[PartStates]) -> Result<PartStates> {
    let mut out: PartStates = [Vec::new(), Vec::new()];
    for (list, base_list) in base.iter().enumerate() {
        for (k, (name, base_state)) in base_list.iter().enumerate() {
            let states: Vec<Option<&Value>> = all
                .iter()
                .map(|r| r[list].get(k).and_then(|(_, s)| s.as_ref()))
                .collect();
            let combined = if states.iter().all(Option::is_none) {
                None
            } else {
                let values: Vec<&Value> =
                    states.iter().map(|s| s.unwrap_or(&Value::Null)).collect();
                let base_value = base_state.clone().unwrap_or(Value::Null);
                let value = if REPLICATED_PARTS.contains(&name.as_str()) {
                    if values.iter().all(|v| *v == values[0]) {
                        Ok(values[0].clone())
                    } else {
                        Err(
                            "it runs on every rank on the same data, but the ranks' states differ"
                                .to_string(),
                        )
                    }
                } else if name == "dpd" {
                    // Counts combine; the last evaluation's sums are evaluated again.
                    combine_dpd(&base_value, &values)
                } else {
                    combine(&base_value, &values, name)
                };
                Some(value.map_err(|reason| Error::Communication {
                    rank: 0,
                    operation: "gather",
                    reason: format!("the state of part `{name}`: {reason}"),
                })?)
            };
            out[list].push((name.clone(), combined));
        }
    }
    Ok(out)
}

/// The DPD force's state: the counts combined, the float sums of rank 0 (replaced on the view).
fn combine_dpd(base: &Value, ranks: &[&Value]) -> std::result::Result<Value, String> {
    let mut first = ranks[0].clone();
    if let Some(map) = first.as_object_mut() {
        for (key, value) in map.iter_mut() {
            if key == "sums" {
                continue;
            }
            let values: Vec<&Value> = ranks.iter().map(|v| &v[key.as_str()]).collect();
            *value = combine(&base[key.as_str()], &values, &format!("dpd.{key}"))?;
        }
    }
    Ok(first)
}

/// Every rank's state gathered into the simulation one process would hold (on rank 0; `None`
/// on the others). `base` is the parts' states when the run was decomposed. Collective.
pub(crate) fn gather_view(
    local: &Simulation,
    base: &PartStates,
    comm: &mut impl Communicator,
    last: Option<Simulation>,
) -> Result<Option<Simulation>> {
    // Every rank takes part in the gather, even one whose contribution failed to encode.
    let mine = encode(local);
    let all = comm.all_gather(mine.as_ref().cloned().unwrap_or_default())?;
    mine?;
    if comm.rank() != 0 {
        return Ok(None);
    }
    let predicted = !local.system.particles.predicted_velocity.is_empty();
    let mut rows = Vec::new();
    let mut states = Vec::with_capacity(all.len());
    let mut good: Option<GoodState> = None;
    for (rank, data) in all.iter().enumerate() {
        let c = decode(data, predicted, rank)?;
        rows.extend(c.particles);
        states.push(c.parts);
        if let Some(g) = c.good {
            let total = good.get_or_insert_with(|| GoodState {
                step: g.step,
                ..GoodState::default()
            });
            total.id.extend(g.id);
            total.position.extend(g.position);
            total.velocity.extend(g.velocity);
        }
    }
    // One process' storage order (by cell, then id): the build's sort then keeps it, and with
    // it the forces, which a sort does not move.
    let grid = local.system.cell_list.grid();
    rows.sort_unstable_by_key(|r| (grid.cell_of(r.2[0]), r.0));
    // Beads are on every rank, the same bits everywhere: each once.
    rows.dedup_by_key(|r| r.0);
    let mut particles = Particles::default();
    for (id, species, [r, v, f, pred]) in rows {
        particles.push(id, species, r, v);
        particles.force.pop();
        particles.force.push(f);
        if predicted {
            particles.predicted_velocity.push(pred);
        }
    }
    // The last good state in one process' storage order: by cell, then id.
    if let Some(g) = good.as_mut() {
        let mut order: Vec<usize> = (0..g.id.len()).collect();
        order.sort_unstable_by_key(|&k| (grid.cell_of(g.position[k]), g.id[k]));
        order.dedup_by_key(|k| g.id[*k]);
        g.id = order.iter().map(|&k| g.id[k]).collect();
        g.position = order.iter().map(|&k| g.position[k]).collect();
        g.velocity = order.iter().map(|&k| g.velocity[k]).collect();
    }
    let [forces, boundaries] = combine_parts(base, &states)?;
    let parts = StateParts {
        scene: local.scene.clone(),
        step: local.system.step,
        steps_taken: local.steps_taken,
        particles,
        cells: local
            .system
            .cells
            .iter()
            .map(crate::cells::Cell::state)
            .collect(),
        good,
        sliding_offset: local.system.domain.sliding().map(|s| s.offset),
        forces,
        boundaries,
    };
    // The last view of the same run is refreshed in place (no rebuild of the scene's parts).
    let mut view = match last {
        Some(mut view) if view.particles().len() == parts.particles.len() => {
            update(&mut view, parts)?;
            view
        }
        _ => assemble(parts)?,
    };
    let Simulation { system, forces, .. } = &mut view;
    for f in forces.iter_mut() {
        if let Some(d) = (f.as_mut() as &mut dyn std::any::Any).downcast_mut::<DpdForce>() {
            d.refresh_sums(system);
        }
    }
    Ok(Some(view))
}
