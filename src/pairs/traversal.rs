//! The half-stencil pair traversal every pair force runs over.
//!
//! From each cell `c`: the home-cell pairs `j > i` (storage order, i.e. `(cell, id)`), then
//! the half stencil (right neighbour, then the row above from left to right) with the periodic
//! shift of each neighbour, so every image pair within the cell side is met exactly once. A
//! cell whose particles are all frozen skips its own pairs and its frozen neighbours; a cell
//! another rank owns (a distributed run's halo, [`CellList::foreign`]) skips its own pairs and
//! its neighbours that another rank owns, since those forces act only on the other rank's
//! particles.
//!
//! [`run`] cuts the cells into blocks, one row each; block `r` writes the forces of its own row
//! and of the row above, so the blocks run in phases (even rows, then odd rows, then the wrapped
//! last row of a periodic box with an odd number of rows) in which no two blocks write the same
//! particle. Every particle therefore receives its contributions in one fixed order (phase, then
//! traversal order) for any thread count, and the block sums are added in row order.
//!
//! What a block computes is a [`BlockKernel`]: the DPD kernel has its own fused per-cell loop
//! (module `dpd`); [`accumulate`] runs any [`PairEvaluator`] pair by pair.

use std::ops::Range;

use crate::math::{Real, Vector};
use crate::neighbors::CellList;
use crate::pairs::{Pair, PairEvaluator, PairInput, PairStep, PairTotals};
use crate::particles::SpeciesId;

/// The force slices one block writes: `a` holds global indices `a_base..a_base + a.len()`,
/// `b` (possibly empty) `b_base..`.
#[derive(Debug)]
pub(crate) struct HalfOut<'a> {
    /// First slice (the block's own rows and, unless it wraps, the row above).
    pub a: &'a mut [Vector],
    /// Global index of `a[0]`.
    pub a_base: usize,
    /// Second slice (the wrapped row above; empty otherwise).
    pub b: &'a mut [Vector],
    /// Global index of `b[0]`.
    pub b_base: usize,
}

impl HalfOut<'_> {
    /// The force of particle `k` (global index; must be covered by the block).
    #[inline(always)]
    pub(crate) fn at(&mut self, k: usize) -> &mut Vector {
        let o = k.wrapping_sub(self.a_base);
        if o < self.a.len() {
            &mut self.a[o]
        } else {
            &mut self.b[k - self.b_base]
        }
    }
}

/// One cell of the half traversal: its particles and its candidate ranges
/// `(first, end, shift, image_velocity)`, the separation of a candidate `j` being
/// `(r_i - r_j) - shift` and the relative velocity `(v_i - v_j) - image_velocity` (zero but
/// across a sliding, Lees–Edwards, boundary).
#[derive(Clone)]
pub(crate) struct CellWork<'a> {
    /// The home cell's particles.
    pub home: Range<usize>,
    /// `true` when the first range is the home cell, which particle `i` reads from `i + 1`
    /// on; `false` when the home cell's own pairs are skipped (all frozen) and the first range
    /// is a neighbour's, read whole.
    pub home_pairs: bool,
    /// The home cell and the half stencil as index ranges, merged where adjacent in memory
    /// with the same shift and image velocity (at most [`MAX_RANGES`]).
    pub ranges: &'a [(usize, usize, Vector, Vector)],
    /// Particles in all ranges (an upper bound on the partners of one particle).
    pub candidates: usize,
}

/// Most candidate ranges of one cell: the home cell, its right neighbour and four cells across
/// a sliding boundary that, in a box two cells wide, are all apart in memory.
pub(crate) const MAX_RANGES: usize = 6;

/// Calls `f` for every non-empty cell of `cells` with its [`CellWork`], in cell order.
/// `frozen` (per species index, empty: none) marks frozen species; a cell of frozen particles
/// skips its own pairs and its frozen neighbours, since forces between frozen particles move
/// nothing; a foreign cell of `list` (another rank's) skips its own pairs and its foreign
/// neighbours.
#[inline(always)]
pub(crate) fn each_cell(
    list: &CellList,
    cells: Range<usize>,
    species: &[SpeciesId],
    frozen: &[bool],
    mut f: impl FnMut(CellWork<'_>),
) {
    let grid = list.grid();
    let mut ranges: Vec<(usize, usize, Vector, Vector)> = Vec::with_capacity(MAX_RANGES);
    let any_frozen = frozen.contains(&true);
    // A distributed run's halo cells: pairs between two of them act only on particles that
    // another rank owns (and whose forces this rank drops), so they are skipped.
    let foreign = list.foreign();
    let is_foreign = |c: usize| foreign.get(c) == Some(&true);
    let all_frozen = |r: &Range<usize>| {
        any_frozen
            && species[r.clone()]
                .iter()
                .all(|s| frozen.get(s.index()) == Some(&true))
    };
    for c in cells {
        let home = list.cell_range(c);
        if home.is_empty() {
            continue;
        }
        let home_frozen = all_frozen(&home);
        let home_foreign = is_foreign(c);
        ranges.clear();
        let mut candidates = 0;
        let home_pairs = !(home_frozen || home_foreign);
        if home_pairs {
            candidates = home.len();
            ranges.push((home.start, home.end, Vector::ZERO, Vector::ZERO));
        }
        for e in grid.half_stencil(c) {
            let r = list.cell_range(e.cell as usize);
            if (home_foreign && is_foreign(e.cell as usize)) || (home_frozen && all_frozen(&r)) {
                continue;
            }
            candidates += r.len();
            let image_velocity = Vector::new(e.velocity, 0.0);
            match ranges.last_mut() {
                Some(last)
                    if last.1 == r.start && last.2 == e.shift && last.3 == image_velocity =>
                {
                    last.1 = r.end
                }
                _ => ranges.push((r.start, r.end, e.shift, image_velocity)),
            }
        }
        if ranges.is_empty() {
            continue;
        }
        f(CellWork {
            home,
            home_pairs,
            ranges: &ranges,
            candidates,
        });
    }
}

/// What one block of the traversal computes: the pair forces met from its cells, added `+F`
/// to `i` and `-F` to `j` through `out`, and the block's sums.
pub(crate) trait BlockKernel: Sync {
    /// Sums of one block (added in row order).
    type Sums: Copy + Default + std::ops::AddAssign + Send;

    /// Adds the forces of every pair met from the cells `cells` (one row) through the half
    /// stencil (use [`each_cell`]) into `out`, which covers every index the block may write.
    fn block(
        &self,
        input: &PairInput<'_>,
        list: &CellList,
        cells: Range<usize>,
        out: &mut HalfOut<'_>,
    ) -> Self::Sums;
}

/// Whether [`run`] replaces or adds to the forces it is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Write {
    /// `force` becomes the pair forces (the blocks of the first phase clear the forces they
    /// own before adding, so the reset costs no pass of its own).
    Overwrite,
    /// The pair forces are added to `force`.
    Add,
}

/// Runs `kernel` over all cells with the half stencil (each pair once), in row blocks and
/// phases (see the module docs), writing the pair forces into `force` as `write` says.
/// Returns the block sums added in row order.
pub(crate) fn run<K: BlockKernel>(
    kernel: &K,
    input: &PairInput<'_>,
    list: &CellList,
    force: &mut [Vector],
    write: Write,
) -> K::Sums {
    let (nx, ny) = list.grid().dims();
    let wraps = list.grid().wraps_y();
    let starts = list.cell_starts();
    let row_start = |r: usize| starts[r * nx] as usize;
    let phase_of = |r: usize| {
        if wraps && ny % 2 == 1 && r == ny - 1 {
            2
        } else {
            r % 2
        }
    };
    let total = starts[ny * nx] as usize;
    let block_end = |r: usize| {
        if (wraps && r == ny - 1) || r + 1 == ny {
            total
        } else {
            row_start((r + 2).min(ny))
        }
    };
    let clear = write == Write::Overwrite;
    if clear {
        // What the first phase's blocks do not own (a wrapped odd last row, or a single
        // wrapped row) is cleared here.
        let first_owned_end = (0..ny)
            .rev()
            .find(|&r| phase_of(r) == 0)
            .map_or(0, block_end);
        force[first_owned_end..].fill(Vector::ZERO);
    }
    let mut partial = vec![K::Sums::default(); ny];
    for phase in 0..3 {
        let rows: Vec<usize> = (0..ny).filter(|&r| phase_of(r) == phase).collect();
        if rows.is_empty() {
            continue;
        }
        let mut rest: &mut [Vector] = force;
        let mut offset = 0;
        let mut b_wrap: &mut [Vector] = &mut [];
        if wraps && rows.last() == Some(&(ny - 1)) {
            let (head, tail) = rest.split_at_mut(row_start(1));
            b_wrap = head;
            rest = tail;
            offset = row_start(1);
        }
        let mut blocks = Vec::with_capacity(rows.len());
        for &r in &rows {
            let wrap_row = wraps && r == ny - 1;
            let begin = row_start(r);
            let end = block_end(r);
            let (_, tail) = std::mem::take(&mut rest).split_at_mut(begin - offset);
            let (a, tail) = tail.split_at_mut(end - begin);
            rest = tail;
            offset = end;
            let b = if wrap_row {
                std::mem::take(&mut b_wrap)
            } else {
                &mut []
            };
            let out = HalfOut {
                a,
                a_base: begin,
                b,
                b_base: 0,
            };
            blocks.push((r, out));
        }
        let run = |(r, mut out): (usize, HalfOut<'_>)| {
            if clear && phase == 0 {
                out.a.fill(Vector::ZERO);
            }
            // A row without particles meets no pair (in a distributed run, most rows of the
            // global grid belong to other ranks): skipped without visiting its cells.
            if starts[r * nx] == starts[(r + 1) * nx] {
                return (r, K::Sums::default());
            }
            (r, kernel.block(input, list, r * nx..(r + 1) * nx, &mut out))
        };
        // One thread: no hand-off to the pool (a wake-up per phase).
        #[cfg(feature = "parallel")]
        let done: Vec<(usize, K::Sums)> = if crate::parallel::thread_count() > 1 {
            use rayon::prelude::*;
            // One row per task: rayon's adaptive split cut a phase into pieces of about a
            // quarter of the rows, and the threads finished up to 10 % apart.
            blocks.into_par_iter().with_max_len(1).map(run).collect()
        } else {
            blocks.into_iter().map(run).collect()
        };
        #[cfg(not(feature = "parallel"))]
        let done: Vec<(usize, K::Sums)> = blocks.into_iter().map(run).collect();
        for (r, s) in done {
            partial[r] = s;
        }
    }
    let mut sums = K::Sums::default();
    for p in partial {
        sums += p;
    }
    sums
}

/// Adds the forces of `evaluator` on every particle to `force` (one entry per particle, in
/// storage order) and returns its energy, virial and pair count.
///
/// Every pair `(i, j)` with `0 < r^2 < evaluator.cutoff()^2` whose species the evaluator acts
/// on, and which is not a pair of two frozen particles, is evaluated once; `+F` goes to `i`,
/// exactly `-F` to `j`. The evaluator's cutoff must not exceed the cell side of `list`
/// (checked at set-up by [`check_cutoff`](crate::pairs::check_cutoff) against the
/// simulation's cutoff). Bit-identical for any thread count.
pub(crate) fn accumulate<E: PairEvaluator + ?Sized>(
    evaluator: &E,
    input: &PairInput<'_>,
    list: &CellList,
    force: &mut [Vector],
) -> PairTotals {
    let cutoff = evaluator.cutoff();
    debug_assert!(
        cutoff <= list.grid().cell_side().min_element(),
        "pair evaluator cutoff {cutoff} beyond the cell side"
    );
    // The species pairs to evaluate, tabulated once: per pair a lookup, not a call.
    let n = input
        .species
        .iter()
        .map(|s| s.index() + 1)
        .max()
        .unwrap_or(0);
    let frozen = |s: usize| input.frozen.get(s) == Some(&true);
    let mut active = vec![false; n * n];
    for a in 0..n {
        for b in 0..n {
            active[a * n + b] = !(frozen(a) && frozen(b))
                && evaluator.acts_on(SpeciesId(a as u16), SpeciesId(b as u16));
        }
    }
    if !active.contains(&true) {
        return PairTotals::default();
    }
    let kernel = PairByPair {
        evaluator,
        active,
        species_count: n,
        rc2: cutoff * cutoff,
        step: PairStep {
            noise: input.noise,
            inv_sqrt_dt: input.inv_sqrt_dt,
        },
    };
    run(&kernel, input, list, force, Write::Add)
}

/// The adapter that runs a [`PairEvaluator`] over the traversal one pair at a time.
struct PairByPair<'e, E: ?Sized> {
    evaluator: &'e E,
    /// `active[a * species_count + b]`: evaluate pairs of species `a`, `b`.
    active: Vec<bool>,
    species_count: usize,
    rc2: Real,
    step: PairStep,
}

impl<E: PairEvaluator + ?Sized> BlockKernel for PairByPair<'_, E> {
    type Sums = PairTotals;

    fn block(
        &self,
        input: &PairInput<'_>,
        list: &CellList,
        cells: Range<usize>,
        out: &mut HalfOut<'_>,
    ) -> PairTotals {
        let mut totals = PairTotals::default();
        let (position, velocity, species, id) =
            (input.position, input.velocity, input.species, input.id);
        let n = self.species_count;
        each_cell(list, cells, species, input.frozen, |cell| {
            for i in cell.home.clone() {
                let pi = position[i];
                let si = species[i];
                let row = &self.active[si.index() * n..(si.index() + 1) * n];
                let mut fi = Vector::ZERO;
                for (q, &(lo, hi, shift, image_velocity)) in cell.ranges.iter().enumerate() {
                    let lo = if q == 0 && cell.home_pairs { i + 1 } else { lo };
                    let slides = image_velocity != Vector::ZERO;
                    for j in lo..hi {
                        let d = (pi - position[j]) - shift;
                        let r2 = d.length_squared();
                        if r2 >= self.rc2 || r2 == 0.0 || !row[species[j].index()] {
                            continue;
                        }
                        let pair = Pair {
                            d,
                            r2,
                            species: [si, species[j]],
                            id: [id[i], id[j]],
                            // Across a sliding boundary, the velocity of j's image.
                            velocity: [
                                velocity[i],
                                if slides {
                                    velocity[j] + image_velocity
                                } else {
                                    velocity[j]
                                },
                            ],
                        };
                        let t = self.evaluator.evaluate(&pair, &self.step);
                        fi += t.force;
                        *out.at(j) -= t.force;
                        totals.energy += t.energy;
                        totals.virial += t.virial;
                        totals.pairs += 1;
                    }
                }
                *out.at(i) += fi;
            }
        });
        totals
    }
}

/// Calls `f(i, j, d, u)` once for every pair of storage indices `i != j` with
/// `|d|^2 < cutoff^2` (coincident pairs included, `d = 0`), `d = r_i - r_j` at the nearest
/// image and `u` the velocity of that image of `j` relative to `j` (zero but across a
/// sliding, Lees–Edwards, boundary: the pair's relative velocity is `v_i - v_j - u`),
/// through the same half stencil as the force passes, cell by cell on the calling
/// thread (a read-only pass: observables). Which of the two is `i` is the traversal's choice.
/// `cutoff` must not exceed the cell side of `list`, sorted for `position`.
pub(crate) fn visit_pairs(
    list: &CellList,
    position: &[Vector],
    cutoff: Real,
    mut f: impl FnMut(usize, usize, Vector, Vector),
) {
    debug_assert!(cutoff <= list.grid().cell_side().min_element());
    let rc2 = cutoff * cutoff;
    each_cell(list, 0..list.grid().cell_count(), &[], &[], |cell| {
        for i in cell.home.clone() {
            let pi = position[i];
            for (q, &(lo, hi, shift, image_velocity)) in cell.ranges.iter().enumerate() {
                let lo = if q == 0 && cell.home_pairs { i + 1 } else { lo };
                for (j, &pj) in position.iter().enumerate().take(hi).skip(lo) {
                    let d = (pi - pj) - shift;
                    if d.length_squared() < rc2 {
                        f(i, j, d, image_velocity);
                    }
                }
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::Domain;
    use crate::dpd::noise::{Seed, StepNoise};
    use crate::neighbors::{CellGrid, brute_force_pairs};
    use crate::pairs::{Morse, SpeciesPairs, check_cutoff};
    use crate::particles::{ParticleId, Particles};
    use approx::{assert_abs_diff_eq, assert_relative_eq};
    use proptest::prelude::*;

    /// Uniform numbers in [0, 1) (a 64-bit LCG, top 53 bits).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// `n` particles of species `k % 3` at random positions in `domain`, sorted by a cell list
    /// of side 1.
    fn scene(domain: &Domain, n: u32, seed: u64) -> (Particles, CellList) {
        let mut next = uniform(seed);
        let size = domain.size();
        let mut p = Particles::default();
        for k in 0..n {
            let r = Vector::new(next() * size.x, next() * size.y);
            let v = Vector::new(next() - 0.5, next() - 0.5);
            p.push(ParticleId(k), SpeciesId((k % 3) as u16), r, v);
        }
        let mut list = CellList::new(CellGrid::new(domain, 1.0));
        list.sort(&mut p);
        (p, list)
    }

    fn input<'a>(p: &'a Particles, frozen: &'a [bool]) -> PairInput<'a> {
        PairInput {
            position: &p.position,
            velocity: &p.velocity,
            id: &p.id,
            species: &p.species,
            frozen,
            noise: StepNoise::new(Seed(3), 11),
            inv_sqrt_dt: 10.0,
            virial: true,
        }
    }

    /// Morse adhesion between species 0 and 1 and between 1 and 2.
    fn morse() -> Morse {
        let pairs = SpeciesPairs::only([
            (SpeciesId(0), SpeciesId(1)),
            (SpeciesId(2), SpeciesId(1)),
            (SpeciesId(2), SpeciesId(2)),
        ]);
        Morse::new(1.5, 2.0, 0.5, 1.0, pairs).unwrap()
    }

    /// The boxes of the tests: one, two, three and many cells per axis, periodic or not, odd
    /// and even row counts.
    const BOXES: [(f64, f64, [bool; 2]); 7] = [
        (2.0, 2.2, [true, true]),
        (2.5, 3.3, [true, true]),
        (3.3, 5.1, [true, true]),
        (9.2, 7.4, [true, true]),
        (4.1, 3.6, [false, true]),
        (5.0, 4.0, [true, false]),
        (2.4, 1.3, [false, false]),
    ];

    fn morse_forces(p: &Particles, list: &CellList, frozen: &[bool]) -> (Vec<Vector>, PairTotals) {
        let mut f = vec![Vector::ZERO; p.len()];
        let t = accumulate(&morse(), &input(p, frozen), list, &mut f);
        (f, t)
    }

    /// Forces and totals are the same bits on one and on three threads.
    #[test]
    fn user_evaluator_is_bit_identical_for_1_and_3_threads() {
        for (k, &(w, h, periodic)) in BOXES.iter().enumerate() {
            let domain = Domain::new(w, h, periodic).unwrap();
            let (p, list) = scene(&domain, (5.0 * w * h) as u32, k as u64);
            let frozen = [false, false, true];
            let on = |threads: usize| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap()
                    .install(|| morse_forces(&p, &list, &frozen))
            };
            let (f1, t1) = on(1);
            let (f3, t3) = on(3);
            assert!(t1.pairs > 0, "{w} x {h}");
            assert_eq!(t1.energy.to_bits(), t3.energy.to_bits(), "{w} x {h}");
            assert_eq!(t1.virial.to_bits(), t3.virial.to_bits(), "{w} x {h}");
            assert_eq!(t1.pairs, t3.pairs);
            for (a, b) in f1.iter().zip(&f3) {
                assert_eq!(
                    (a.x.to_bits(), a.y.to_bits()),
                    (b.x.to_bits(), b.y.to_bits())
                );
            }
        }
    }

    /// Energy, virial and pair count equal an O(N^2) sum over minimum-image pairs (the pairs
    /// the evaluator acts on, without frozen-frozen pairs), and the forces sum to zero up to
    /// the rounding of the per-particle sums.
    #[test]
    fn user_evaluator_matches_brute_force_and_conserves_momentum() {
        let m = morse();
        for (k, &(w, h, periodic)) in BOXES.iter().enumerate() {
            let domain = Domain::new(w, h, periodic).unwrap();
            let (p, list) = scene(&domain, (5.0 * w * h) as u32, 100 + k as u64);
            let frozen = [false, false, true];
            let (f, t) = morse_forces(&p, &list, &frozen);
            let (mut energy, mut virial, mut pairs) = (0.0, 0.0, 0u64);
            let mut force = vec![Vector::ZERO; p.len()];
            for i in 0..p.len() {
                for j in i + 1..p.len() {
                    let (si, sj) = (p.species[i], p.species[j]);
                    if !m.acts_on(si, sj) || (frozen[si.index()] && frozen[sj.index()]) {
                        continue;
                    }
                    let d = domain.minimum_image(p.position[i] - p.position[j]);
                    let r = d.length();
                    if r >= 1.0 || r == 0.0 {
                        continue;
                    }
                    let fr = 2.0 * m.beta() * m.de() * {
                        let e = (m.beta() * (m.r0() - r)).exp();
                        e * e - e
                    };
                    energy += m.energy(r);
                    virial += fr * r;
                    pairs += 1;
                    force[i] += d * (fr / r);
                    force[j] -= d * (fr / r);
                }
            }
            assert_eq!(t.pairs, pairs, "{w} x {h}");
            // Both sums hold the same terms to one rounding each, in another order: a few
            // ulps of the sum of |terms| (about 1e-16 each), well below 1e-12.
            assert_relative_eq!(t.energy, energy, max_relative = 1e-12, epsilon = 1e-12);
            assert_relative_eq!(t.virial, virial, max_relative = 1e-12, epsilon = 1e-12);
            // The forces likewise, to 1e-12 of the sum of |F| (absolute below 1).
            let scale: f64 = f.iter().map(|x| x.length()).sum();
            for (a, b) in f.iter().zip(&force) {
                assert_abs_diff_eq!(a.distance(*b), 0.0, epsilon = 1e-12 * (1.0 + scale));
            }
            // Each pair adds +F and -F exactly; what is left is the rounding of each
            // particle's sum, some ulps of |F| per particle.
            let total: Vector = f.iter().copied().sum();
            assert_abs_diff_eq!(total.length(), 0.0, epsilon = 1e-14 * scale);
        }
    }

    /// One pair alone: the force on `j` is exactly the negation of the force on `i`, inside a
    /// cell, between neighbour cells and across each periodic side and corner.
    #[test]
    fn one_pair_gets_exactly_opposite_forces() {
        let domain = Domain::periodic(6.0, 5.0).unwrap();
        let pairs = [
            (Vector::new(2.2, 2.3), Vector::new(2.7, 2.6)),
            (Vector::new(2.9, 2.3), Vector::new(3.3, 2.1)),
            (Vector::new(2.5, 2.95), Vector::new(2.8, 3.4)),
            (Vector::new(0.1, 2.5), Vector::new(5.6, 2.7)),
            (Vector::new(3.0, 0.2), Vector::new(3.3, 4.6)),
            (Vector::new(5.8, 4.9), Vector::new(0.2, 0.1)),
            (Vector::new(0.3, 4.8), Vector::new(5.7, 0.3)),
        ];
        let m = morse();
        for (a, b) in pairs {
            let mut p = Particles::default();
            p.push(ParticleId(0), SpeciesId(0), a, Vector::ZERO);
            p.push(ParticleId(1), SpeciesId(1), b, Vector::ZERO);
            let mut list = CellList::new(CellGrid::new(&domain, 1.0));
            list.sort(&mut p);
            let (f, t) = morse_forces(&p, &list, &[]);
            assert_eq!(t.pairs, 1, "{a} {b}");
            assert_ne!(f[0], Vector::ZERO);
            assert_eq!(f[0], -f[1], "{a} {b}");
            let r = domain.minimum_image(a - b).length();
            assert_relative_eq!(t.energy, m.energy(r), max_relative = 1e-14);
        }
    }

    /// `accumulate` adds to the forces it is given (a DPD pass before it is kept).
    #[test]
    fn accumulate_adds() {
        let domain = Domain::periodic(4.0, 5.0).unwrap();
        let (p, list) = scene(&domain, 80, 7);
        let (f, _) = morse_forces(&p, &list, &[]);
        let mut g = vec![Vector::new(1.0, -2.0); p.len()];
        // Through a trait object, as a force list holds it.
        let boxed: Box<dyn PairEvaluator> = Box::new(morse());
        accumulate(&*boxed, &input(&p, &[]), &list, &mut g);
        for (a, b) in f.iter().zip(&g) {
            // The stale value enters each sum first instead of last: round-off only.
            assert_abs_diff_eq!(
                (*a + Vector::new(1.0, -2.0)).distance(*b),
                0.0,
                epsilon = 1e-12 * (1.0 + a.length())
            );
        }
    }

    /// An evaluator acting on no pair present does nothing.
    #[test]
    fn species_pairs_select_the_pairs() {
        let domain = Domain::periodic(4.0, 5.0).unwrap();
        let (p, list) = scene(&domain, 80, 8);
        let none = Morse::new(
            1.0,
            1.0,
            0.5,
            1.0,
            SpeciesPairs::only([(SpeciesId(7), SpeciesId(7))]),
        );
        let mut f = vec![Vector::ZERO; p.len()];
        let t = accumulate(&none.unwrap(), &input(&p, &[]), &list, &mut f);
        assert_eq!(t, PairTotals::default());
        assert!(f.iter().all(|x| *x == Vector::ZERO));
        let all = Morse::new(1.0, 1.0, 0.5, 1.0, SpeciesPairs::All).unwrap();
        let t = accumulate(&all, &input(&p, &[]), &list, &mut f);
        let (_, some) = morse_forces(&p, &list, &[]);
        assert!(t.pairs > some.pairs);
        assert!(
            SpeciesPairs::only([(SpeciesId(2), SpeciesId(0))]).contains(SpeciesId(0), SpeciesId(2))
        );
    }

    /// A cutoff beyond the cell list's is refused with a typed error naming it.
    #[test]
    fn a_cutoff_beyond_the_cell_list_is_refused() {
        let wide = Morse::new(1.0, 1.0, 0.5, 1.2, SpeciesPairs::All).unwrap();
        match check_cutoff(&wide, 1.0) {
            Err(crate::Error::InvalidParameter { name, value, .. }) => {
                assert_eq!(name, "pair evaluator cutoff");
                assert_eq!(value, "1.2");
            }
            other => panic!("{other:?}"),
        }
        assert!(check_cutoff(&morse(), 1.0).is_ok());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// The read-only pass meets every pair within the cutoff exactly once, with the
        /// nearest-image separation, as the O(N^2) search does.
        #[test]
        fn visit_pairs_meets_every_pair_once(
            w in 2.0f64..9.0, h in 2.0f64..9.0, n in 0u32..200, seed in any::<u64>(),
            px in any::<bool>(), py in any::<bool>(), cutoff in 0.3f64..1.0,
        ) {
            let domain = Domain::new(w, h, [px, py]).unwrap();
            let (p, list) = scene(&domain, n, seed);
            let mut met = Vec::new();
            visit_pairs(&list, &p.position, cutoff, |i, j, d, _| {
                // The same separation by another route (cell offsets against the minimum
                // image of the difference): equal up to the rounding of box-sized coordinates.
                let dm = domain.minimum_image(p.position[i] - p.position[j]);
                assert_abs_diff_eq!(d.distance(dm), 0.0, epsilon = 1e-12);
                met.push((i.min(j), i.max(j)));
            });
            met.sort_unstable();
            prop_assert_eq!(met, brute_force_pairs(&domain, &p.position, cutoff));
        }
    }
}
