//! Cell list (Allen & Tildesley's linked-cell method) for the pairs within the cutoff `r_c`.
//!
//! The box is cut into `nx x ny` cells of side at least `r_c`, so every partner of a particle
//! lies in its own cell or one of the eight around it. Particles are stored sorted by
//! `(cell, id)`: a cell is then a contiguous range of the particle arrays, which is what makes the
//! force loop cache-friendly, and the order in which a particle meets its neighbours depends only
//! on positions and ids, never on how the particles were stored before. That is why a run is
//! bit-identical whatever the initial storage order (and, later, the thread count).
//!
//! Each cell has a *stencil* (computed on demand): its neighbour cells with the periodic shift that brings the
//! neighbour's particles next to it, so the force loop needs no minimum-image rounding.
//!
//! With Lees–Edwards boundaries the row above the top row is row 0 displaced by the sliding
//! offset `delta`, which is not a whole number of cells: the top row's stencil lists the four
//! cells of row 0 whose images can come within a cell of it (three when `delta` is a whole
//! number of cells, the periodic case), each with the shift `(delta + m L_x, L_y)` and the image
//! velocity `U` the dissipative force must see.

use serde::{Deserialize, Serialize};

use crate::domain::{Domain, Sliding};
use crate::math::Vector;
use crate::particles::{Particles, Scratch};

mod grid;
pub(crate) use grid::CellGrid;

/// Particles binned by cell: after each sort, cell `c` is the index range
/// `cell_start[c]..cell_start[c + 1]` of the particle arrays.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct CellList {
    grid: CellGrid,
    cell_start: Vec<u32>,
    cell_of: Vec<u32>,
    order: Vec<u32>,
    /// The next free slot of each cell while filling `order` (kept between sorts).
    #[serde(skip)]
    fill: Vec<u32>,
    /// Particles whose cell changed since the previous sort.
    #[serde(skip)]
    movers: Vec<u32>,
    /// Cells whose particles may be out of id order after placing (the others kept theirs).
    #[serde(skip)]
    unsorted: Vec<bool>,
    #[serde(skip)]
    scratch: Scratch,
    /// Per cell, `true` for a cell whose particles are another rank's (a distributed run's
    /// halo): the traversal skips the pairs between two such cells, whose forces only the
    /// other rank keeps. Empty: every cell is this process' own.
    #[serde(skip)]
    foreign: Vec<bool>,
}

impl CellList {
    /// An empty list over `grid`.
    pub fn new(grid: CellGrid) -> Self {
        let cells = grid.cell_count();
        Self {
            grid,
            cell_start: vec![0; cells + 1],
            cell_of: Vec::new(),
            order: Vec::new(),
            fill: Vec::new(),
            movers: Vec::new(),
            unsorted: Vec::new(),
            scratch: Scratch::default(),
            foreign: Vec::new(),
        }
    }

    /// Marks the cells another rank owns (one entry per cell; empty: none).
    pub(crate) fn set_foreign(&mut self, foreign: Vec<bool>) {
        debug_assert!(foreign.is_empty() || foreign.len() == self.grid.cell_count());
        self.foreign = foreign;
    }

    /// Per cell, `true` if another rank owns it (empty: none does).
    #[inline]
    pub(crate) fn foreign(&self) -> &[bool] {
        &self.foreign
    }

    /// The cell geometry.
    pub fn grid(&self) -> &CellGrid {
        &self.grid
    }

    /// Takes the sliding images' offset (Lees–Edwards) for the stencils across y.
    pub(crate) fn set_sliding(&mut self, sliding: Option<Sliding>) {
        self.grid.set_sliding(sliding);
    }

    /// Index range of the particles in cell `c`.
    #[inline]
    pub fn cell_range(&self, c: usize) -> std::ops::Range<usize> {
        self.cell_start[c] as usize..self.cell_start[c + 1] as usize
    }

    /// Start offsets of every cell, `cell_count() + 1` entries.
    pub fn cell_starts(&self) -> &[u32] {
        &self.cell_start
    }

    /// Forgets the previous sort: the next [`sort`](Self::sort) places every particle (for
    /// particles that are not in the order this list's previous sort left them).
    pub(crate) fn forget(&mut self) {
        self.cell_start.fill(0);
    }

    /// Sorts `particles` in place by `(cell, id)` and records the cell ranges (a counting
    /// sort, O(N), then an insertion sort by id inside each small cell). When the particles
    /// are in the order of this list's previous sort (the simulation's case; otherwise call
    /// [`forget`](Self::forget) first), only the particles that changed cell are moved and only
    /// the cells that received one are re-sorted by id. The cell indices,
    /// the per-cell sorts and the permutation run in parallel for large systems; each is
    /// defined element by element (or cell by cell), so the order is the same for any split.
    pub(crate) fn sort(&mut self, particles: &mut Particles) {
        self.sort_impl(particles, None);
    }

    fn sort_impl(&mut self, particles: &mut Particles, wrap: Option<&Domain>) {
        let n = particles.len();
        let cells = self.grid.cell_count();
        let grid = &self.grid;
        let index = |r: &mut Vector| {
            if let Some(d) = wrap {
                *r = d.wrap(*r);
            }
            grid.cell_of(*r) as u32
        };
        self.cell_of.clear();
        #[cfg(feature = "parallel")]
        if crate::parallel::split(n) {
            use rayon::prelude::*;
            self.cell_of
                .par_extend(particles.position.par_iter_mut().map(index));
        }
        if self.cell_of.len() != n {
            self.cell_of
                .extend(particles.position.iter_mut().map(index));
        }
        // Particles arrive sorted by the cells of the previous sort, and few change cell per
        // step: only those movers are counted and placed one by one.
        if !self.place_movers(n) {
            self.place_all(n);
        }
        let ids = &particles.id;
        let starts = &self.cell_start;
        let unsorted = &self.unsorted;
        // Sorts cells `cs` of `order`, whose slice `slice` starts at particle `starts[cs.start]`.
        let sort_cells = |cs: std::ops::Range<usize>, slice: &mut [u32]| {
            let base = starts[cs.start] as usize;
            for c in cs {
                if !unsorted[c] {
                    continue;
                }
                let r = starts[c] as usize - base..starts[c + 1] as usize - base;
                let cell = &mut slice[r];
                // Cells hold a handful of particles: insertion sort beats a general sort here.
                for a in 1..cell.len() {
                    let mut b = a;
                    while b > 0 && ids[cell[b - 1] as usize] > ids[cell[b] as usize] {
                        cell.swap(b - 1, b);
                        b -= 1;
                    }
                }
            }
        };
        #[cfg(feature = "parallel")]
        let sorted = if crate::parallel::split(n) {
            use rayon::prelude::*;
            // Groups of cells of about `CHUNK` particles.
            let per_group = (crate::parallel::CHUNK * cells / n.max(1)).max(1);
            let mut groups = Vec::with_capacity(cells / per_group + 1);
            let mut rest: &mut [u32] = &mut self.order;
            for g in (0..cells).step_by(per_group) {
                let cs = g..(g + per_group).min(cells);
                let len = (starts[cs.end] - starts[cs.start]) as usize;
                let (head, tail) = std::mem::take(&mut rest).split_at_mut(len);
                groups.push((cs, head));
                rest = tail;
            }
            groups
                .into_par_iter()
                .for_each(|(cs, slice)| sort_cells(cs, slice));
            true
        } else {
            false
        };
        #[cfg(not(feature = "parallel"))]
        let sorted = false;
        if !sorted {
            sort_cells(0..cells, &mut self.order);
        }
        let already_sorted = crate::parallel::all(&self.order, |k, &o| k as u32 == o);
        if !already_sorted {
            particles.permute(&self.order, &mut self.scratch);
        }
    }

    /// Keeps only the particles of the cells for which `keep(cell)` holds (whole cells: a
    /// distributed run's halo), leaving the list a valid previous sort of what remains.
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) fn keep_cells(&mut self, particles: &mut Particles, keep: impl Fn(usize) -> bool) {
        let mut runs: Vec<std::ops::Range<usize>> = Vec::new();
        for c in (0..self.grid.cell_count()).filter(|&c| keep(c)) {
            match runs.last_mut() {
                Some(last) if last.end == c => last.end = c + 1,
                _ => runs.push(c..c + 1),
            }
        }
        self.keep_cell_runs(particles, &runs);
    }

    /// [`keep_cells`](Self::keep_cells) for the cells of `runs` (ascending, disjoint ranges of
    /// cell indices): the kept particles are a few contiguous stretches of storage (a rank's
    /// block is one stretch per row of cells, or one for a block of whole rows), moved down
    /// one stretch at a time.
    pub(crate) fn keep_cell_runs(
        &mut self,
        particles: &mut Particles,
        runs: &[std::ops::Range<usize>],
    ) {
        let cells = self.grid.cell_count();
        if self.cell_start.len() != cells + 1 || self.cell_start[cells] as usize != particles.len()
        {
            // No sort describes the storage: sort first.
            self.forget();
            self.sort(particles);
        }
        let starts = &self.cell_start;
        let mut ranges: Vec<std::ops::Range<usize>> = Vec::with_capacity(runs.len());
        for cs in runs {
            let r = starts[cs.start] as usize..starts[cs.end] as usize;
            if r.is_empty() {
                continue;
            }
            match ranges.last_mut() {
                Some(last) if last.end == r.start => last.end = r.end,
                _ => ranges.push(r),
            }
        }
        if ranges.len() == 1 && ranges[0] == (0..particles.len()) {
            return;
        }
        particles.keep_ranges(&ranges);
        // New starts: a kept cell keeps its count, a dropped one becomes empty (in place).
        let mut sum = 0u32;
        let mut runs = runs.iter().peekable();
        let mut prev = self.cell_start[0];
        for c in 0..cells {
            while runs.peek().is_some_and(|cs| cs.end <= c) {
                runs.next();
            }
            let count = self.cell_start[c + 1] - prev;
            prev = self.cell_start[c + 1];
            self.cell_start[c] = sum;
            if runs.peek().is_some_and(|cs| cs.start <= c) {
                sum += count;
            }
        }
        self.cell_start[cells] = sum;
    }

    /// Like [`keep_cells`](Self::keep_cells), but also keeps every particle `k` with
    /// `also(k)` in the cells it drops (the storage stays sorted by cell).
    pub(crate) fn keep_cells_or(
        &mut self,
        particles: &mut Particles,
        keep: impl Fn(usize) -> bool,
        also: impl Fn(&Particles, usize) -> bool,
    ) {
        let cells = self.grid.cell_count();
        if self.cell_start.len() != cells + 1 || self.cell_start[cells] as usize != particles.len()
        {
            self.forget();
            self.sort(particles);
        }
        let mut flags = vec![false; particles.len()];
        let mut counts = vec![0u32; cells];
        for (c, count) in counts.iter_mut().enumerate() {
            let range = self.cell_start[c] as usize..self.cell_start[c + 1] as usize;
            let kept = keep(c);
            for k in range {
                if kept || also(particles, k) {
                    flags[k] = true;
                    *count += 1;
                }
            }
        }
        if flags.iter().all(|&f| f) {
            return;
        }
        particles.retain(|k| flags[k]);
        let mut sum = 0u32;
        for (c, n) in counts.into_iter().enumerate() {
            self.cell_start[c] = sum;
            sum += n;
        }
        self.cell_start[cells] = sum;
    }

    /// Counting sort of every particle by `cell_of` into `order` and `cell_start` (the order
    /// inside a cell is then fixed by the id sort).
    fn place_all(&mut self, n: usize) {
        let cells = self.grid.cell_count();
        self.cell_start.clear();
        self.cell_start.resize(cells + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..cells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.order.clear();
        self.order.resize(n, 0);
        self.unsorted.clear();
        self.unsorted.resize(cells, true);
        self.fill.clear();
        self.fill.extend_from_slice(&self.cell_start[..cells]);
        for (k, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.fill[c as usize];
            self.order[*slot as usize] = k as u32;
            *slot += 1;
        }
    }

    /// The same result as [`place_all`](Self::place_all) when the particles are still in the
    /// storage order of the previous sort (`cell_start` describes it), possibly followed by
    /// particles appended since (a distributed run's arrivals and halo): each cell keeps the
    /// particles that stayed, in their order, and receives the movers and the appended after
    /// them. Returns `false`, touching nothing, when there is no previous sort to start from.
    fn place_movers(&mut self, n: usize) -> bool {
        let cells = self.grid.cell_count();
        if self.cell_start.len() != cells + 1 || self.cell_start[cells] as usize > n {
            return false;
        }
        let sorted_end = self.cell_start[cells] as usize;
        let starts = &self.cell_start;
        let cell_of = &self.cell_of;
        // Groups of cells of about `CHUNK` particles (one group without threads); each group
        // reads its old cells and writes only its own cells' entries.
        #[cfg(feature = "parallel")]
        let per_group = if crate::parallel::split(n) {
            (crate::parallel::CHUNK * cells / n.max(1)).max(1)
        } else {
            cells.max(1)
        };
        #[cfg(not(feature = "parallel"))]
        let per_group = cells.max(1);
        let groups: Vec<std::ops::Range<usize>> = (0..cells)
            .step_by(per_group)
            .map(|g| g..(g + per_group).min(cells))
            .collect();

        // Counts without the arrivals (old count minus leavers), and the movers in storage
        // order (groups in order, each ascending).
        self.fill.clear();
        self.fill.resize(cells, 0);
        let mut fill_parts = split_by_groups(&mut self.fill, &groups);
        let leavers = |(cs, fill): (&std::ops::Range<usize>, &mut &mut [u32])| {
            let mut movers = Vec::new();
            for (c, f) in cs.clone().zip(fill.iter_mut()) {
                let (lo, hi) = (starts[c] as usize, starts[c + 1] as usize);
                *f = (hi - lo) as u32;
                for (k, &to) in (lo..hi).zip(&cell_of[lo..hi]) {
                    if to as usize != c {
                        movers.push(k as u32);
                        *f -= 1;
                    }
                }
            }
            movers
        };
        #[cfg(feature = "parallel")]
        let movers: Vec<Vec<u32>> = if groups.len() > 1 {
            use rayon::prelude::*;
            groups
                .par_iter()
                .zip(fill_parts.par_iter_mut())
                .map(leavers)
                .collect()
        } else {
            groups
                .iter()
                .zip(fill_parts.iter_mut())
                .map(leavers)
                .collect()
        };
        #[cfg(not(feature = "parallel"))]
        let movers: Vec<Vec<u32>> = groups
            .iter()
            .zip(fill_parts.iter_mut())
            .map(leavers)
            .collect();
        drop(fill_parts);
        self.movers.clear();
        for m in &movers {
            self.movers.extend_from_slice(m);
        }
        self.movers.extend(sorted_end as u32..n as u32);
        for &k in &self.movers {
            self.fill[cell_of[k as usize] as usize] += 1;
        }
        // New starts (exclusive prefix sum of the counts).
        let mut sum = 0u32;
        for f in &mut self.fill {
            let count = *f;
            *f = sum;
            sum += count;
        }
        // Each cell's stayers, in their old order, from its new start (`place_stayers`).
        self.order.clear();
        self.order.resize(n, 0);
        let new_start: Vec<usize> = groups
            .iter()
            .map(|cs| self.fill[cs.start] as usize)
            .chain(std::iter::once(n))
            .collect();
        let mut order_parts = Vec::with_capacity(groups.len());
        let mut rest: &mut [u32] = &mut self.order;
        for w in new_start.windows(2) {
            let (head, tail) = std::mem::take(&mut rest).split_at_mut(w[1] - w[0]);
            order_parts.push((w[0], head));
            rest = tail;
        }
        let mut fill_parts = split_by_groups(&mut self.fill, &groups);
        let stayers =
            |((cs, fill), (base, order)): ((&Cells, &mut &mut [u32]), &mut GroupOrder)| {
                place_stayers(cs.clone(), starts, cell_of, fill, *base, order);
            };
        #[cfg(feature = "parallel")]
        if groups.len() > 1 {
            use rayon::prelude::*;
            groups
                .par_iter()
                .zip(fill_parts.par_iter_mut())
                .zip(order_parts.par_iter_mut())
                .for_each(stayers);
        } else {
            groups
                .iter()
                .zip(fill_parts.iter_mut())
                .zip(order_parts.iter_mut())
                .for_each(stayers);
        }
        #[cfg(not(feature = "parallel"))]
        groups
            .iter()
            .zip(fill_parts.iter_mut())
            .zip(order_parts.iter_mut())
            .for_each(stayers);
        drop(fill_parts);
        // The movers after the stayers of their new cell, which then needs its id sort (the
        // stayers of a cell are a subsequence of its old, id-sorted particles).
        self.unsorted.clear();
        self.unsorted.resize(cells, false);
        for &k in &self.movers {
            let to = cell_of[k as usize] as usize;
            let slot = &mut self.fill[to];
            self.order[*slot as usize] = k;
            *slot += 1;
            self.unsorted[to] = true;
        }
        // `fill[c]` is now the end of cell `c`.
        self.cell_start[0] = 0;
        self.cell_start[1..].copy_from_slice(&self.fill);
        true
    }
}

/// A range of cells.
type Cells = std::ops::Range<usize>;

/// A group's slice of the new order and the index of its first entry.
type GroupOrder<'a> = (usize, &'a mut [u32]);

/// The stayers of cells `cs` (old ranges from `starts`) into `order` (global index `base` at
/// its start) from the new starts in `fill`, which then point past them. Every old particle
/// is written and only stayers advance: a write past the stayers lands in a slot a later
/// write fills, or past the slice and is dropped.
fn place_stayers(
    cs: Cells,
    starts: &[u32],
    cell_of: &[u32],
    fill: &mut [u32],
    base: usize,
    order: &mut [u32],
) {
    for (c, f) in cs.zip(fill.iter_mut()) {
        let (lo, hi) = (starts[c] as usize, starts[c + 1] as usize);
        let mut w = *f as usize - base;
        for (k, &to) in (lo..hi).zip(&cell_of[lo..hi]) {
            if let Some(slot) = order.get_mut(w) {
                *slot = k as u32;
            }
            w += (to as usize == c) as usize;
        }
        *f = (w + base) as u32;
    }
}

/// `data` (one entry per cell) cut into the slices of consecutive cell groups.
fn split_by_groups<'a>(
    data: &'a mut [u32],
    groups: &[std::ops::Range<usize>],
) -> Vec<&'a mut [u32]> {
    let mut parts = Vec::with_capacity(groups.len());
    let mut rest = data;
    for cs in groups {
        let (head, tail) = std::mem::take(&mut rest).split_at_mut(cs.len());
        parts.push(head);
        rest = tail;
    }
    parts
}

mod reference;

pub use reference::{brute_force_pairs, cell_list_pairs};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::{ParticleId, SpeciesId};
    use proptest::prelude::*;

    /// Uniform numbers in [0, 1) from a xorshift generator seeded with `seed`.
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed | 1;
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn ids_and_starts(list: &CellList, p: &Particles) -> (Vec<u32>, Vec<u32>) {
        (
            p.id.iter().map(|i| i.0).collect(),
            list.cell_starts().to_vec(),
        )
    }

    /// Moves every particle a little (and one in fifty far), re-sorts incrementally and from
    /// scratch, and requires the same ids in storage order and the same cell ranges.
    fn check_incremental(domain: &Domain, p: &mut Particles, list: &mut CellList, seed: u64) {
        let mut next = uniform(seed);
        for r in &mut p.position {
            let step = if next() < 0.02 { 5.0 } else { 0.3 };
            *r = domain.wrap(*r + Vector::new(next() - 0.5, next() - 0.5) * step);
        }
        let mut fresh = p.clone();
        let mut fresh_list = CellList::new(CellGrid::new(domain, 1.0));
        fresh_list.sort(&mut fresh);
        list.sort(p);
        assert_eq!(ids_and_starts(list, p), ids_and_starts(&fresh_list, &fresh));
        assert_eq!(p.position, fresh.position);
    }

    /// The half stencil's shortcut for inner cells gives the general construction's entries.
    #[test]
    fn inner_half_stencils_equal_the_general_ones() {
        for (w, h, periodic) in [
            (5.5, 4.2, [true, true]),
            (7.0, 3.0, [false, true]),
            (3.2, 6.0, [true, false]),
        ] {
            let grid = CellGrid::new(&Domain::new(w, h, periodic).unwrap(), 1.0);
            for c in 0..grid.cell_count() {
                let general = grid.stencil_of(c, &[(1, 0), (-1, 1), (0, 1), (1, 1)]);
                assert_eq!(&*grid.half_stencil(c), &*general, "cell {c} of {w} x {h}");
            }
        }
    }

    /// The parallel path of the incremental sort (large enough to be split into groups when
    /// the pool has more than one thread, as on a two-core machine).
    #[test]
    fn incremental_sort_of_a_large_system_equals_a_fresh_sort() {
        let domain = Domain::periodic(60.0, 60.0).unwrap();
        let mut p = Particles::default();
        let n = 21_600u32;
        for k in 0..n {
            let (x, y) = ((k * 37 % 600) as f64 / 10.0, (k * 101 % 599) as f64 / 9.99);
            p.push(
                ParticleId(n - 1 - k),
                SpeciesId(0),
                domain.wrap(Vector::new(x, y)),
                Vector::ZERO,
            );
        }
        let mut list = CellList::new(CellGrid::new(&domain, 1.0));
        list.sort(&mut p);
        for seed in 1..4 {
            check_incremental(&domain, &mut p, &mut list, seed);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Keeping some cells (a distributed run's halo dropped) leaves exactly the particles
        /// and cell ranges of sorting the kept particles from scratch, and the list a valid
        /// previous sort (the next incremental sort equals a fresh one).
        #[test]
        fn keeping_cells_equals_sorting_what_is_kept(
            w in 1.5f64..9.0, h in 1.5f64..9.0, n in 0usize..300, seed in any::<u64>(),
            modulus in 1usize..5, offset in 0usize..5,
        ) {
            let domain = Domain::periodic(w, h).unwrap();
            let mut next = uniform(seed);
            let mut p = Particles::default();
            for k in 0..n {
                let id = ((k * 7919) % n.max(1)) as u32;
                p.push(ParticleId(id), SpeciesId(0), Vector::new(next() * w, next() * h), Vector::ZERO);
            }
            let mut list = CellList::new(CellGrid::new(&domain, 1.0));
            list.sort(&mut p);
            let keep = |c: usize| !(c / 2 + offset).is_multiple_of(modulus);
            let mut fresh = p.clone();
            let grid = list.grid().clone();
            fresh.retain(|k| keep(grid.cell_of(p.position[k])));
            let mut fresh_list = CellList::new(CellGrid::new(&domain, 1.0));
            fresh_list.sort(&mut fresh);
            list.keep_cells(&mut p, keep);
            prop_assert_eq!(ids_and_starts(&list, &p), ids_and_starts(&fresh_list, &fresh));
            prop_assert_eq!(&p.position, &fresh.position);
            check_incremental(&domain, &mut p, &mut list, seed ^ 1);
        }

        /// Re-sorting after moves (the movers path) gives exactly the order and cell ranges of
        /// sorting from scratch, for small steps, jumps across the box, and many sorts in a row.
        #[test]
        fn incremental_sort_equals_a_fresh_sort(
            w in 1.5f64..9.0, h in 1.5f64..9.0, n in 0usize..300, seed in any::<u64>(),
            jump in 0.0f64..1.0, rounds in 1usize..4,
        ) {
            let domain = Domain::periodic(w, h).unwrap();
            let mut next = uniform(seed);
            let mut p = Particles::default();
            for k in 0..n {
                // Ids not in storage order, as after an earlier sort.
                let id = ((k * 7919) % n.max(1)) as u32;
                p.push(ParticleId(id), SpeciesId(0), Vector::new(next() * w, next() * h), Vector::ZERO);
            }
            let mut list = CellList::new(CellGrid::new(&domain, 1.0));
            list.sort(&mut p);
            for _ in 0..rounds {
                for r in &mut p.position {
                    let step = if next() < jump * 0.1 { 5.0 } else { 0.3 };
                    *r = domain.wrap(*r + Vector::new(next() - 0.5, next() - 0.5) * step);
                }
                let mut fresh = p.clone();
                let mut fresh_list = CellList::new(CellGrid::new(&domain, 1.0));
                fresh_list.sort(&mut fresh);
                list.sort(&mut p);
                prop_assert_eq!(ids_and_starts(&list, &p), ids_and_starts(&fresh_list, &fresh));
                prop_assert_eq!(&p.position, &fresh.position);
            }
        }
    }
}
