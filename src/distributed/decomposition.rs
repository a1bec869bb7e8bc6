//! Which rank owns which cell of the cell list: a grid of ranks over the cells.

use crate::error::{Error, Result};

/// A grid of `columns x rows` ranks over the cell list's `nx x ny` cells: rank
/// `row * columns + column` owns the cells with `floor(cx columns / nx) = column` and
/// `floor(cy rows / ny) = row` (blocks as equal as whole cells allow).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RankGrid {
    /// Ranks along x.
    pub columns: usize,
    /// Ranks along y.
    pub rows: usize,
}

impl RankGrid {
    /// A grid of `columns x rows` ranks (each at least 1).
    pub fn new(columns: usize, rows: usize) -> Result<Self> {
        for (name, v) in [("columns", columns), ("rows", rows)] {
            if v == 0 {
                return Err(Error::invalid(
                    name,
                    v,
                    "a rank grid needs at least one rank per axis",
                ));
            }
        }
        Ok(Self { columns, rows })
    }

    /// The grid of `ranks` ranks over `nx x ny` cells whose blocks have the shortest edges
    /// (the least halo): of the factorisations `columns x rows = ranks` that give every rank at
    /// least two cells per axis, the one with the smallest `ny columns + nx rows`.
    pub fn for_ranks(ranks: usize, cells: (usize, usize)) -> Result<Self> {
        let (nx, ny) = cells;
        (1..=ranks)
            .filter(|c| ranks.is_multiple_of(*c))
            .map(|c| Self {
                columns: c,
                rows: ranks / c,
            })
            .filter(|g| g.fits(cells))
            .min_by_key(|g| ny * g.columns + nx * g.rows)
            .ok_or_else(|| {
                Error::invalid(
                    "ranks",
                    ranks,
                    format!(
                        "no grid of {ranks} ranks gives each rank at least 2 x 2 of the {nx} x {ny} cells"
                    ),
                )
            })
    }

    /// Number of ranks.
    pub fn ranks(&self) -> usize {
        self.columns * self.rows
    }

    /// `true` if every rank gets at least two cells along each axis (so that the halo on one
    /// side of a block never overlaps the halo on the other).
    pub fn fits(&self, (nx, ny): (usize, usize)) -> bool {
        nx >= 2 * self.columns && ny >= 2 * self.rows
    }
}

/// The owner of every cell and this rank's neighbours.
#[derive(Debug, Clone)]
pub(crate) struct Decomposition {
    nx: usize,
    ny: usize,
    periodic: [bool; 2],
    columns: usize,
    /// Rank column of each cell column.
    column_of: Vec<u32>,
    /// Rank row of each cell row.
    row_of: Vec<u32>,
    me: usize,
    /// The ranks that own a cell within one cell of one of ours, ascending.
    neighbours: Vec<usize>,
    /// Per cell: the indices into `neighbours` of the ranks whose cells lie within one cell of
    /// it (ours only; `halo_start[c]..halo_start[c + 1]` of `halo_targets`).
    halo_start: Vec<u32>,
    halo_targets: Vec<u16>,
    /// Our cells within two cells of another rank's, ascending: only their particles can
    /// leave or enter the halo in one step (a particle moves less than a cell per step).
    border: Vec<u32>,
    /// Our cells as ascending runs of consecutive cell indices (one per row of our block, or
    /// one for a block of whole rows): what dropping the halo keeps.
    owned_runs: Vec<std::ops::Range<usize>>,
    /// Per cell, `true` for a cell another rank owns (our halo, or nothing of ours).
    foreign: Vec<bool>,
}

impl Decomposition {
    /// The decomposition of `nx x ny` cells (periodic per axis) over `grid`, seen by `me`.
    pub(crate) fn new(
        grid: RankGrid,
        (nx, ny): (usize, usize),
        periodic: [bool; 2],
        me: usize,
    ) -> Result<Self> {
        if !grid.fits((nx, ny)) {
            return Err(Error::invalid(
                "rank grid",
                format!("{} x {}", grid.columns, grid.rows),
                format!("each rank needs at least 2 x 2 cells of the {nx} x {ny} cell list"),
            ));
        }
        if me >= grid.ranks() {
            return Err(Error::invalid(
                "rank",
                me,
                format!("the grid has {} ranks", grid.ranks()),
            ));
        }
        let column_of = (0..nx).map(|c| (c * grid.columns / nx) as u32).collect();
        let row_of = (0..ny).map(|r| (r * grid.rows / ny) as u32).collect();
        let mut d = Self {
            nx,
            ny,
            periodic,
            columns: grid.columns,
            column_of,
            row_of,
            me,
            neighbours: Vec::new(),
            halo_start: Vec::new(),
            halo_targets: Vec::new(),
            border: Vec::new(),
            owned_runs: Vec::new(),
            foreign: Vec::new(),
        };
        let cells = nx * ny;
        let mut neighbours = Vec::new();
        for c in (0..cells).filter(|&c| d.owner(c) == me) {
            d.each_neighbour_owner(c, 1, |r| neighbours.push(r));
        }
        neighbours.sort_unstable();
        neighbours.dedup();
        d.neighbours = neighbours;
        let mut halo_start = Vec::with_capacity(cells + 1);
        let mut halo_targets = Vec::new();
        let mut border = Vec::new();
        let mut ranks = Vec::new();
        for c in 0..cells {
            halo_start.push(halo_targets.len() as u32);
            if d.owner(c) != me {
                continue;
            }
            ranks.clear();
            d.each_neighbour_owner(c, 1, |r| ranks.push(r));
            ranks.sort_unstable();
            ranks.dedup();
            for r in &ranks {
                if let Ok(k) = d.neighbours.binary_search(r) {
                    halo_targets.push(k as u16);
                }
            }
            let mut near = false;
            d.each_neighbour_owner(c, 2, |_| near = true);
            if near {
                border.push(c as u32);
            }
        }
        halo_start.push(halo_targets.len() as u32);
        d.halo_start = halo_start;
        d.halo_targets = halo_targets;
        d.border = border;
        d.foreign = (0..cells).map(|c| d.owner(c) != me).collect();
        for c in (0..cells).filter(|&c| !d.foreign[c]) {
            match d.owned_runs.last_mut() {
                Some(last) if last.end == c => last.end = c + 1,
                _ => d.owned_runs.push(c..c + 1),
            }
        }
        Ok(d)
    }

    /// The neighbour indices (into [`neighbours`](Self::neighbours)) that need a copy of a
    /// particle in our cell `c`.
    #[inline]
    pub(crate) fn halo_targets(&self, c: usize) -> &[u16] {
        &self.halo_targets[self.halo_start[c] as usize..self.halo_start[c + 1] as usize]
    }

    /// Our cells within two cells of another rank's, ascending.
    pub(crate) fn border(&self) -> &[u32] {
        &self.border
    }

    /// Our cells, as ascending runs of consecutive cell indices.
    pub(crate) fn owned_runs(&self) -> &[std::ops::Range<usize>] {
        &self.owned_runs
    }

    /// Per cell, `true` if another rank owns it.
    pub(crate) fn foreign(&self) -> &[bool] {
        &self.foreign
    }

    /// The rank that owns cell `c`.
    #[inline]
    pub(crate) fn owner(&self, c: usize) -> usize {
        let (cx, cy) = (c % self.nx, c / self.nx);
        self.row_of[cy] as usize * self.columns + self.column_of[cx] as usize
    }

    /// This rank.
    pub(crate) fn me(&self) -> usize {
        self.me
    }

    /// The neighbour ranks, ascending.
    pub(crate) fn neighbours(&self) -> &[usize] {
        &self.neighbours
    }

    /// Calls `f` with every rank other than this one that owns a cell within `reach` cells of
    /// `c` along each axis (periodic axes wrap), possibly more than once.
    fn each_neighbour_owner(&self, c: usize, reach: i64, mut f: impl FnMut(usize)) {
        let (nx, ny) = (self.nx as i64, self.ny as i64);
        let (cx, cy) = ((c % self.nx) as i64, (c / self.nx) as i64);
        for dy in -reach..=reach {
            let y = cy + dy;
            if !(0..ny).contains(&y) && !self.periodic[1] {
                continue;
            }
            let y = y.rem_euclid(ny);
            for dx in -reach..=reach {
                let x = cx + dx;
                if !(0..nx).contains(&x) && !self.periodic[0] {
                    continue;
                }
                let x = x.rem_euclid(nx);
                let o = self.owner((y * nx + x) as usize);
                if o != self.me {
                    f(o);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_with_the_least_halo_is_chosen() {
        assert_eq!(
            RankGrid::for_ranks(4, (40, 10)).unwrap(),
            RankGrid {
                columns: 4,
                rows: 1
            }
        );
        assert_eq!(
            RankGrid::for_ranks(4, (20, 20)).unwrap(),
            RankGrid {
                columns: 2,
                rows: 2
            }
        );
        assert!(RankGrid::for_ranks(7, (10, 10)).is_err());
    }

    #[test]
    fn every_cell_has_one_owner_and_neighbours_are_mutual() {
        let grid = RankGrid::new(3, 2).unwrap();
        let ds: Vec<_> = (0..6)
            .map(|me| Decomposition::new(grid, (9, 6), [true, false], me).unwrap())
            .collect();
        let mut count = [0usize; 6];
        for c in 0..54 {
            count[ds[0].owner(c)] += 1;
        }
        assert_eq!(count, [9; 6]);
        for a in 0..6 {
            for &b in ds[a].neighbours() {
                assert!(ds[b].neighbours().contains(&a), "{a} -> {b}");
            }
        }
    }
}
