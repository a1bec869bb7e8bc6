//! The membrane as a barrier: no fluid particle crosses it.
//!
//! Over one step every point moves on a straight line (beads from their old to their new
//! positions, fluid particles likewise), so a crossing is the first root in `[0, 1]` of the
//! collinearity quadratic of [`sweep_hit`]. A crossing particle's path is reflected off the
//! segment's motion, `v' = 2 u - v` with `u` the velocity of the segment point it hit, so it
//! ends the step on its own side. Its velocity changes by an elastic collision with that point,
//! an impulse `J = 2 mu v_rel` with `mu` the reduced mass of the particle and the hit point: the
//! relative velocity is reversed with the beads' recoil, the impulse is shared by the segment's
//! two beads in proportion to the hit's position along it (`1 - s`, `s`), and both total
//! momentum and kinetic energy are conserved.
//!
//! Then an independent check runs: every particle near the cell is tested by point in polygon
//! against the new membrane, cytosol of the cell must be inside and every other fluid particle
//! outside. A violation (a *leak*: the sweep missed it, e.g. two crossings in one step) is
//! counted and repaired by moving the particle just across the nearest segment, so the run can go
//! on; tests require zero leaks.

use serde::{Deserialize, Serialize};

use super::Cell;
use super::cell_bins::CellBins;
use super::geometry::{closest_on_segment, point_in_polygon, sweep_hit};
use super::segment_grid::SegmentGrid;
use crate::domain::Domain;
use crate::math::{Real, Vector, bounding_box, cross};
use crate::particles::{ParticleId, SpeciesId};

/// Counters of the barrier since the simulation was built.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct BarrierStats {
    /// Particle paths tested against a cell's segments (the crossing attempts examined).
    pub candidates: u64,
    /// Particle–segment sweeps solved (pairs whose boxes overlap).
    pub sweeps: u64,
    /// Crossings detected and bounced back.
    pub bounces: u64,
    /// Particles that were still bouncing after `MAX_BOUNCES` in one step (trapped in a closing
    /// corner) and were left on the membrane point they hit, on their own side.
    pub sticks: u64,
    /// Particles found on the wrong side by the independent check (should stay 0).
    pub leaks: u64,
    /// Beads of another cell found inside this cell's membrane at the end of a step (should
    /// stay 0: the contact repulsion keeps membranes apart; not repaired).
    #[serde(default)]
    pub bead_crossings: u64,
}

impl BarrierStats {
    /// The counters in their declaration order (candidates, sweeps, bounces, sticks, leaks,
    /// bead crossings), for fingerprints and messages.
    pub fn counts(&self) -> [u64; 6] {
        [
            self.candidates,
            self.sweeps,
            self.bounces,
            self.sticks,
            self.leaks,
            self.bead_crossings,
        ]
    }
}

impl std::ops::AddAssign for BarrierStats {
    fn add_assign(&mut self, o: Self) {
        self.candidates += o.candidates;
        self.sweeps += o.sweeps;
        self.bounces += o.bounces;
        self.sticks += o.sticks;
        self.leaks += o.leaks;
        self.bead_crossings += o.bead_crossings;
    }
}

/// Bounces followed within one step before a particle sticks to the membrane.
pub const MAX_BOUNCES: u32 = 3;

/// The particle arrays the barrier reads and corrects (storage order).
pub(crate) struct BarrierInput<'a> {
    pub domain: &'a Domain,
    pub dt: Real,
    pub position: &'a mut [Vector],
    pub velocity: &'a mut [Vector],
    pub predicted: &'a mut [Vector],
    pub previous: &'a [Vector],
    pub species: &'a [SpeciesId],
    pub id: &'a [ParticleId],
    /// Per species.
    pub inv_mass: &'a [Real],
    /// Per species: `true` for membrane beads (not fluid).
    pub is_membrane: &'a [bool],
    /// Storage index of each bead of each cell, ring order.
    pub bead_index: &'a [Vec<usize>],
}

impl<'a> BarrierInput<'a> {
    /// The barrier's view of `system`'s particles, with `bead_index` the storage index of
    /// each cell's beads in ring order ([`System::bead_indices`](crate::system::System)).
    pub(crate) fn of_system(
        system: &'a mut crate::system::System,
        bead_index: &'a [Vec<usize>],
    ) -> (&'a [Cell], Self) {
        let crate::system::System {
            domain,
            dt,
            particles: p,
            inv_mass,
            is_membrane,
            cells,
            ..
        } = system;
        let input = BarrierInput {
            domain,
            dt: *dt,
            position: &mut p.position,
            velocity: &mut p.velocity,
            predicted: &mut p.predicted_velocity,
            previous: &p.previous_position,
            species: &p.species,
            id: &p.id,
            inv_mass,
            is_membrane,
            bead_index,
        };
        (cells, input)
    }
}

/// Old and new bead positions of a cell (storage indices `idx`, ring order) as one continuous
/// (unwrapped) chain, and each bead's frame velocity: the velocity of its image in the chain
/// across a sliding (Lees-Edwards) boundary (zero otherwise), by which that image also moved
/// further over the step.
pub(crate) fn bead_chains(
    input: &BarrierInput<'_>,
    idx: &[usize],
) -> (Vec<Vector>, Vec<Vector>, Vec<Vector>) {
    let d = input.domain;
    let dt = input.dt;
    let mut old = Vec::with_capacity(idx.len());
    let mut new = Vec::with_capacity(idx.len());
    let mut frame = Vec::with_capacity(idx.len());
    for (k, &i) in idx.iter().enumerate() {
        let o = if k == 0 {
            input.previous[i]
        } else {
            old[k - 1] + d.minimum_image(input.previous[i] - input.previous[idx[k - 1]])
        };
        old.push(o);
        let u = d.image_velocity_between(o, input.previous[i]);
        let n = o + d.minimum_image(input.position[i] - input.previous[i]);
        new.push(if u != Vector::ZERO { n + u * dt } else { n });
        frame.push(u);
    }
    (old, new, frame)
}

/// One cell's membrane over the step, in its own unwrapped frame.
struct Frame {
    old: Vec<Vector>,
    new: Vec<Vector>,
    /// Each bead's frame velocity (see [`bead_chains`]).
    frame: Vec<Vector>,
    lo: Vector,
    hi: Vector,
    origin: Vector,
    swept: Vec<(Vector, Vector)>,
    grid: SegmentGrid,
    inv_m_bead: Real,
}

impl Frame {
    fn new(input: &BarrierInput<'_>, cell: &Cell, bead_index: &[usize]) -> Self {
        let (old, new, frame) = bead_chains(input, bead_index);
        let n = old.len();
        let (lo, hi) = bounding_box(old.iter().chain(new.iter()).copied());
        // Particles are imaged next to the cell's centre: the cell spans less than the box minus
        // r_c (checked when it is placed), so every particle near it has exactly one such image.
        let origin = 0.5 * (lo + hi);
        // The box each segment sweeps over the step (its ends move on straight lines).
        let swept: Vec<(Vector, Vector)> = (0..n)
            .map(|k| {
                let k1 = (k + 1) % n;
                bounding_box([old[k], new[k], old[k1], new[k1]])
            })
            .collect();
        let grid = SegmentGrid::new(&swept, lo, hi);
        let inv_m_bead = input.inv_mass[cell.membrane.index()];
        Self {
            old,
            new,
            frame,
            lo,
            hi,
            origin,
            swept,
            grid,
            inv_m_bead,
        }
    }
}

/// Paths longer than this (`r_c`) in one step are tested against every cell, not only those
/// listed near their start (a particle that fast is stopped by the stability guard anyway: this
/// is its default bound on a step's displacement).
pub(crate) const BIN_MARGIN: Real = crate::defaults::MAX_DISPLACEMENT;

/// Side of the bins listing the cells near a particle (`r_c`): about the cell-list's, so a
/// particle away from every membrane finds an empty bin.
pub(crate) const BIN_SIDE: Real = 1.0;

/// A cell a particle's path may meet: its index, the shift from the working frame to the
/// cell's frame at the start of the step and the velocity of that frame relative to the working
/// one (non-zero only across a sliding boundary), and whether the expected side is inside.
#[derive(Clone, Copy)]
struct Active {
    cell: usize,
    shift: Vector,
    drift: Vector,
    inside: bool,
    near: bool,
}

impl Active {
    /// A working-frame point at time `t` (a fraction of the step) in the cell's frame.
    fn to_cell(self, p: Vector, t: Real, dt: Real) -> Vector {
        let q = shifted(p, self.shift);
        if self.drift == Vector::ZERO {
            q
        } else {
            q + self.drift * (t * dt)
        }
    }

    /// A working-frame path from time `t` to the end of the step, in the cell's frame.
    fn path(self, path: Vector, t: Real, dt: Real) -> Vector {
        if self.drift == Vector::ZERO {
            path
        } else {
            path + self.drift * ((1.0 - t) * dt)
        }
    }

    /// A working-frame velocity in the cell's frame.
    fn velocity(self, v: Vector) -> Vector {
        if self.drift == Vector::ZERO {
            v
        } else {
            v + self.drift
        }
    }

    /// A cell-frame point at time `t` in the working frame.
    fn to_working(self, p: Vector, t: Real, dt: Real) -> Vector {
        let q = shifted(p, -self.shift);
        if self.drift == Vector::ZERO {
            q
        } else {
            q - self.drift * (t * dt)
        }
    }
}

/// `p` moved by `shift`, exactly `p` when there is no shift.
fn shifted(p: Vector, shift: Vector) -> Vector {
    if shift == Vector::ZERO { p } else { p + shift }
}

/// Applies the barrier of every cell to every fluid particle: each path is followed through its
/// bounces off all the membranes it meets (the first hit among all cells' segments first), so
/// fluid caught between two close membranes is kept outside both. Adds each cell's counters of
/// this step to `stats[cell]`.
pub(crate) fn apply(cells: &[Cell], input: &mut BarrierInput<'_>, stats: &mut [BarrierStats]) {
    let frames: Vec<Frame> = cells
        .iter()
        .zip(input.bead_index)
        .map(|(c, idx)| Frame::new(input, c, idx))
        .collect();
    let d = *input.domain;
    let dt = input.dt;
    let boxes: Vec<(Vector, Vector)> = frames.iter().map(|f| (f.lo, f.hi)).collect();
    // The bins list cells by their plain periodic images; across a sliding boundary every cell
    // is tested instead.
    let bins = (cells.len() > 1 && d.sliding().is_none())
        .then(|| CellBins::new(&d, &boxes, BIN_SIDE, BIN_MARGIN));
    let all: Vec<usize> = (0..cells.len()).collect();
    let mut active: Vec<Active> = Vec::with_capacity(4);
    for i in 0..input.position.len() {
        let sp = input.species[i].index();
        let im = input.inv_mass[sp];
        if im == 0.0 || input.is_membrane[sp] {
            continue;
        }
        let p0_raw = input.previous[i];
        let dp = d.minimum_image(input.position[i] - p0_raw);
        let listed: &[usize] = match &bins {
            Some(b) if dp.abs().max_element() < BIN_MARGIN => b.at(p0_raw),
            _ => &all,
        };
        // The cells whose swept box the path's box meets; the first is the working frame.
        // Imaged across a sliding (Lees-Edwards) boundary, the particle's image moves at
        // `v + k U` in a cell's frame, like the beads' images (`bead_chains`).
        active.clear();
        let (mut off0, mut u0) = (Vector::ZERO, Vector::ZERO);
        for &c in listed {
            let f = &frames[c];
            let off = d.minimum_image(p0_raw - f.origin) - (p0_raw - f.origin);
            let p0 = p0_raw + off;
            let u = d.image_velocity_between(p0, p0_raw);
            let p1 = if u != Vector::ZERO {
                p0 + dp + u * dt
            } else {
                p0 + dp
            };
            if p0.max(p1).cmplt(f.lo).any() || p0.min(p1).cmpgt(f.hi).any() {
                continue;
            }
            stats[c].candidates += 1;
            if active.is_empty() {
                (off0, u0) = (off, u);
            }
            active.push(Active {
                cell: c,
                shift: off - off0,
                drift: u - u0,
                // Set below, and only for a path near a membrane (the only ones that use it).
                inside: false,
                near: false,
            });
        }
        if active.is_empty() {
            continue;
        }
        let slides = u0 != Vector::ZERO;
        let p0 = p0_raw + off0;
        let p1 = if slides { p0 + dp + u0 * dt } else { p0 + dp };
        if slides {
            input.velocity[i] += u0;
        }
        // A path whose box meets no square of a segment of any cell near it meets no segment
        // and is near none: `follow` would find nothing and leave it on its course, so it is
        // skipped (the same boxes as follow's first pass, so the same answer).
        let near_any = active.iter().any(|act| {
            let start_c = act.to_cell(p0, 0.0, dt);
            let final_c = start_c + act.path(p1 - p0, 0.0, dt);
            frames[act.cell]
                .grid
                .any(start_c.min(final_c), start_c.max(final_c))
        });
        let p_final = if near_any {
            for act in active.iter_mut() {
                act.inside = cells[act.cell].owns(input.id[i]);
            }
            follow(&frames, input, i, &mut active, p0, p1, im, stats)
        } else {
            p1
        };
        input.position[i] = if slides {
            input.velocity[i] -= u0;
            p_final - off0 - u0 * dt
        } else {
            p_final - off0
        };
    }
    if cells.len() > 1 {
        count_bead_crossings(&frames, &d, dt, stats);
    }
}

/// Beads of one cell inside another's new membrane: counted for the cell crossed.
fn count_bead_crossings(frames: &[Frame], d: &Domain, dt: Real, stats: &mut [BarrierStats]) {
    for (b, fb) in frames.iter().enumerate() {
        for (a, fa) in frames.iter().enumerate() {
            if a == b {
                continue;
            }
            // Cell a's frame brought next to cell b's (at the end of the step: an image
            // across a sliding boundary has moved with it).
            let mut shift = d.minimum_image(fa.origin - fb.origin) - (fa.origin - fb.origin);
            let u = d.image_velocity_between(fa.origin + shift, fa.origin);
            if u != Vector::ZERO {
                shift += u * dt;
            }
            if (fa.hi + shift).cmplt(fb.lo).any() || (fa.lo + shift).cmpgt(fb.hi).any() {
                continue;
            }
            for &q in &fa.new {
                let q = q + shift;
                if q.cmpge(fb.lo).all() && q.cmple(fb.hi).all() && point_in_polygon(&fb.new, q) {
                    stats[b].bead_crossings += 1;
                }
            }
        }
    }
}

/// Follows particle `i`'s path from `p0` to `p1` (working frame) through up to `MAX_BOUNCES`
/// bounces off the membranes of `active`, then checks its side of each of them; returns where it
/// ends (working frame) and sets its velocity.
#[allow(clippy::too_many_arguments)]
fn follow(
    frames: &[Frame],
    input: &mut BarrierInput<'_>,
    i: usize,
    active: &mut [Active],
    p0: Vector,
    p1: Vector,
    im: Real,
    stats: &mut [BarrierStats],
) -> Vector {
    let dt = input.dt;
    // Follow the path through up to MAX_BOUNCES bounces: after a bounce the particle may meet
    // another (or the same, rotating) segment in the rest of the step. A particle still
    // bouncing then (trapped in a closing concave corner) sticks to the membrane point it hit.
    let mut start = p0;
    let mut t_start = 0.0;
    let mut v = input.velocity[i];
    let mut v_path_in = v;
    let mut last: Option<(usize, usize)> = None;
    let mut p_final = p1;
    for bounce_count in 1..=MAX_BOUNCES {
        let remaining = 1.0 - t_start;
        let path = p_final - start;
        // (tau, s, segment, index into active)
        let mut first: Option<(Real, Real, usize, usize)> = None;
        for (ai, act) in active.iter_mut().enumerate() {
            let f = &frames[act.cell];
            let (old, new, n) = (&f.old, &f.new, f.old.len());
            let start_c = act.to_cell(start, t_start, dt);
            let path = act.path(path, t_start, dt);
            let final_c = start_c + path;
            let (path_lo, path_hi) = (start_c.min(final_c), start_c.max(final_c));
            for k in f.grid.segments(path_lo, path_hi) {
                // A segment whose swept box misses the path's box cannot be hit.
                let (seg_lo, seg_hi) = f.swept[k];
                if path_hi.cmplt(seg_lo).any() || path_lo.cmpgt(seg_hi).any() {
                    continue;
                }
                act.near = true;
                let k1 = (k + 1) % n;
                let (da, db) = (new[k] - old[k], new[k1] - old[k1]);
                let (a, b) = (old[k] + da * t_start, old[k1] + db * t_start);
                stats[act.cell].sweeps += 1;
                let (da_r, db_r) = (da * remaining, db * remaining);
                // The segment just bounced off touches the particle at tau = 0: look past it.
                let mut t_min = if last == Some((act.cell, k)) {
                    1e-9
                } else {
                    0.0
                };
                // Only a crossing from the particle's own side to the other counts; a root where
                // it moves back to its own side (a rounding echo of a bounce) is passed over.
                for _ in 0..2 {
                    let Some((tau, s)) = sweep_hit(start_c, path, a, da_r, b, db_r, t_min) else {
                        break;
                    };
                    let at = a + da_r * tau;
                    let e = b + db_r * tau - at;
                    let q = start_c + path * tau - at;
                    let rate = cross(db_r - da_r, q) + cross(e, path - da_r);
                    if (rate < 0.0) == act.inside {
                        if first.is_none_or(|f| tau < f.0) {
                            first = Some((tau, s, k, ai));
                        }
                        break;
                    }
                    t_min = tau + 1e-12;
                }
            }
        }
        let Some((tau, s, k, ai)) = first else {
            break;
        };
        let act = active[ai];
        let c = act.cell;
        let f = &frames[c];
        let (old, new, n) = (&f.old, &f.new, f.old.len());
        let start_c = act.to_cell(start, t_start, dt);
        let path = act.path(path, t_start, dt);
        let k1 = (k + 1) % n;
        let (da, db) = ((new[k] - old[k]) / dt, (new[k1] - old[k1]) / dt);
        let u = da * (1.0 - s) + db * s;
        let hit = start_c + path * tau;
        let t_hit = t_start + tau * remaining;
        let a = old[k] + (new[k] - old[k]) * t_hit;
        let e = (old[k1] + (new[k1] - old[k1]) * t_hit) - a;
        let stick = bounce_count == MAX_BOUNCES;
        // The rest of the path: reflected off the segment's motion over the step (or riding
        // on it), so the particle ends on its own side of the new membrane.
        let v_path = if stick {
            u
        } else {
            bounce(act.velocity(v_path_in), u, da, e, hit - a, db - da)
        };
        let mut end_c = hit + v_path * ((1.0 - t_hit) * dt);
        if stick {
            // The point at s moves with u, so it ends on the new segment; step off it onto
            // the particle's side (the left normal of a counterclockwise ring points in).
            let t = (new[k1] - new[k]).normalize_or_zero();
            let left = Vector::new(-t.y, t.x);
            end_c += if act.inside { left } else { -left } * 1e-6;
            stats[c].sticks += 1;
        }
        // The velocities: a collision of the particle with the segment's material point,
        // whose beads recoil. Elastic for a bounce, perfectly inelastic for a stick.
        let (ia, ib) = (input.bead_index[c][k], input.bead_index[c][k1]);
        let (ua, ub) = (input.velocity[ia], input.velocity[ib]);
        let (ua, ub) = if f.frame[k] != Vector::ZERO || f.frame[k1] != Vector::ZERO {
            (ua + f.frame[k], ub + f.frame[k1])
        } else {
            (ua, ub)
        };
        let u_point = ua * (1.0 - s) + ub * s;
        let restitution = if stick { 0.0 } else { 1.0 };
        let j = collision_impulse(act.velocity(v) - u_point, im, f.inv_m_bead, s, restitution);
        let dv = -j * im;
        if !input.predicted.is_empty() {
            input.predicted[i] += dv;
        }
        for (bi, w) in [(ia, 1.0 - s), (ib, s)] {
            let kick = j * (w * f.inv_m_bead);
            input.velocity[bi] += kick;
            if !input.predicted.is_empty() {
                input.predicted[bi] += kick;
            }
        }
        v_path_in = if act.drift == Vector::ZERO {
            v_path
        } else {
            v_path - act.drift
        };
        stats[c].bounces += 1;
        v += dv;
        start = act.to_working(hit, t_hit, dt);
        p_final = act.to_working(end_c, 1.0, dt);
        t_start = t_hit;
        last = Some((c, k));
        if stick {
            break;
        }
    }
    input.velocity[i] = v;
    // Independent check of the side of each membrane, against the new membrane. A path that met
    // no segment's swept box of a cell keeps its side of it (neither it nor the membrane crossed
    // the other; the side at the start was checked the step before), so only the others are
    // tested.
    for act in active.iter() {
        if !act.near {
            continue;
        }
        let f = &frames[act.cell];
        let end_c = act.to_cell(p_final, 1.0, dt);
        if point_in_polygon(&f.new, end_c) != act.inside {
            stats[act.cell].leaks += 1;
            p_final = act.to_working(repair(&f.new, end_c, act.inside), 1.0, dt);
        }
    }
    p_final
}

/// The impulse (momentum taken from the particle, given to the segment) of a collision between
/// a particle of inverse mass `inv_m` and the point at `s` along a segment of two beads of inverse
/// mass `inv_m_bead`, at relative velocity `v_rel = v - u_point`. The point's effective mass is
/// `1 / M = ((1 - s)^2 + s^2) / m_bead` (the beads take the impulse in shares `1 - s`, `s`), the
/// reduced mass `mu = 1 / (1/m + 1/M)`, and
///
/// ```text
/// J = (1 + e) mu v_rel
/// ```
///
/// reverses the relative velocity for `e = 1` (kinetic energy conserved exactly) and cancels it
/// for `e = 0` (energy lost `mu v_rel^2 / 2`). Reflecting as off an infinitely heavy wall and
/// charging the beads for it would add `2 m^2 / M v_rel^2` of energy per bounce.
fn collision_impulse(v_rel: Vector, inv_m: Real, inv_m_bead: Real, s: Real, e: Real) -> Vector {
    let inv_point = ((1.0 - s) * (1.0 - s) + s * s) * inv_m_bead;
    v_rel * ((1.0 + e) / (inv_m + inv_point))
}

/// The velocity after a bounce-back off a moving, rotating segment `e` (rate of change `de`,
/// first end moving at `ua`) whose material point at the hit (offset `q` from the first end)
/// moves at `u`. Along the
/// segment the velocity relative to `u` is reversed (no slip); across it, the rate at which the
/// particle's distance to the *line* changes is reversed, which includes the line's rotation
/// (reversing `v - u` alone would let a fast-turning segment sweep over the particle again).
fn bounce(v: Vector, u: Vector, ua: Vector, e: Vector, q: Vector, de: Vector) -> Vector {
    let len = e.length();
    if len == 0.0 {
        return 2.0 * u - v;
    }
    let t = e / len;
    let m = Vector::new(-t.y, t.x);
    // d/dt of cross(e, p - a) / |e| at a point on the line.
    let rate = (cross(de, q) + cross(e, v - ua)) / len;
    let tangential = (2.0 * u.dot(t) - v.dot(t)) * t;
    let normal = (v.dot(m) - 2.0 * rate) * m;
    tangential + normal
}

/// Moves `p` just across the segment of `ring` nearest to it, onto the expected side.
fn repair(ring: &[Vector], p: Vector, inside: bool) -> Vector {
    let n = ring.len();
    let mut best = (Real::INFINITY, Vector::ZERO, Vector::ZERO);
    for k in 0..n {
        let (a, b) = (ring[k], ring[(k + 1) % n]);
        let (q, _) = closest_on_segment(a, b, p);
        let d2 = (p - q).length_squared();
        if d2 < best.0 {
            let e = (b - a).normalize_or_zero();
            // Outward normal of a counterclockwise ring.
            best = (d2, q, Vector::new(e.y, -e.x));
        }
    }
    let (_, q, normal) = best;
    let mut step = 1e-3;
    loop {
        let candidate = if inside {
            q - normal * step
        } else {
            q + normal * step
        };
        if point_in_polygon(ring, candidate) == inside || step > 1.0 {
            return candidate;
        }
        step *= 2.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::abs_diff_eq;
    use proptest::prelude::*;

    proptest! {
        /// An elastic bounce conserves the momentum and kinetic energy of particle + two beads
        /// and reverses the relative velocity at the hit point; a stick conserves momentum, loses
        /// energy and leaves no relative velocity.
        #[test]
        fn collisions_conserve_momentum_and_energy(
            m in 0.1f64..10.0, mb in 0.1f64..10.0, s in 0.0f64..1.0,
            vx in -5.0f64..5.0, vy in -5.0f64..5.0,
            ax in -5.0f64..5.0, ay in -5.0f64..5.0, bx in -5.0f64..5.0, by in -5.0f64..5.0,
            stick in any::<bool>(),
        ) {
            let (v, va, vb) = (Vector::new(vx, vy), Vector::new(ax, ay), Vector::new(bx, by));
            let u = va * (1.0 - s) + vb * s;
            let e = if stick { 0.0 } else { 1.0 };
            let j = collision_impulse(v - u, 1.0 / m, 1.0 / mb, s, e);
            let (v2, va2, vb2) = (v - j / m, va + j * (1.0 - s) / mb, vb + j * s / mb);
            let p = |v: Vector, a: Vector, b: Vector| v * m + (a + b) * mb;
            let ke = |v: Vector, a: Vector, b: Vector| {
                0.5 * m * v.length_squared() + 0.5 * mb * (a.length_squared() + b.length_squared())
            };
            // Exact in arithmetic: the tolerances are rounding, 1e-10 of the energy scale for
            // momentum and energy, 1e-9 for the velocities derived from them.
            let scale = 1.0 + ke(v, va, vb);
            prop_assert!(abs_diff_eq!(
                p(v2, va2, vb2).distance(p(v, va, vb)),
                0.0,
                epsilon = 1e-10 * scale
            ));
            let rel = v2 - (va2 * (1.0 - s) + vb2 * s);
            if stick {
                // A one-sided bound: a stick may lose energy, never gain it.
                prop_assert!(ke(v2, va2, vb2) <= ke(v, va, vb) + 1e-10 * scale);
                prop_assert!(abs_diff_eq!(rel.length(), 0.0, epsilon = 1e-9 * scale));
            } else {
                prop_assert!(abs_diff_eq!(
                    ke(v2, va2, vb2),
                    ke(v, va, vb),
                    epsilon = 1e-10 * scale
                ));
                prop_assert!(abs_diff_eq!(
                    (rel + (v - u)).length(),
                    0.0,
                    epsilon = 1e-9 * scale
                ));
            }
        }
    }
}
