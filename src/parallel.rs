//! Threads (feature `parallel`, on by default) without giving up bit-for-bit reproducibility.
//!
//! The pair loop is cut into fixed blocks of cells, one row of cells each, whatever the number
//! of threads. Each block writes only the forces of its own particles (a contiguous slice, since
//! particles are sorted by cell) and returns its own sums; the sums are then added in block
//! order. The blocks, the order of every floating-point addition and hence the result are the
//! same for one thread, many threads, or the feature switched off.

use crate::dpd::{DpdPairForces, HalfOut, PairInput, PairSums};
use crate::math::Vector;
use crate::neighbors::CellList;

/// Which terms the pair loop evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kernel {
    /// Every term the scene holds (the step's forces).
    Full,
    /// The conservative force alone (its virial on demand).
    ConservativeOnly,
}

/// Runs the DPD pair loop over all cells with the half stencil (each pair once), overwriting
/// `force` with the pair forces.
///
/// Block `r` is row `r` of cells; it writes the forces of its own row and of the row above.
/// Blocks run in phases (even rows, then odd rows, then the wrapped last row of a periodic
/// box with an odd number of rows) so that no two blocks of a phase write the same particle;
/// inside a phase the blocks are independent. Every particle therefore receives its
/// contributions in one fixed order (phase, then traversal order) for any thread count, and
/// the block sums are added in row order. The blocks of the first phase clear the forces they
/// own before adding (together they own every row but, at most, the last), so the reset
/// costs no pass of its own over the forces.
pub(crate) fn pair_forces(
    dpd: &DpdPairForces,
    input: &PairInput<'_>,
    list: &CellList,
    force: &mut [Vector],
    kernel: Kernel,
) -> PairSums {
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
    // What the first phase's blocks do not own (a wrapped odd last row, or a single wrapped
    // row) is cleared here.
    let first_owned_end = (0..ny)
        .rev()
        .find(|&r| phase_of(r) == 0)
        .map_or(0, block_end);
    force[first_owned_end..].fill(Vector::ZERO);
    let mut partial = vec![PairSums::default(); ny];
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
            if phase == 0 {
                out.a.fill(Vector::ZERO);
            }
            (
                r,
                match kernel {
                    Kernel::Full => {
                        dpd.accumulate_half(input, list, r * nx..(r + 1) * nx, &mut out)
                    }
                    Kernel::ConservativeOnly => dpd.accumulate_half_conservative(
                        input,
                        list,
                        r * nx..(r + 1) * nx,
                        &mut out,
                    ),
                },
            )
        };
        // One thread: no hand-off to the pool (a wake-up per phase).
        #[cfg(feature = "parallel")]
        let done: Vec<(usize, PairSums)> = if thread_count() > 1 {
            use rayon::prelude::*;
            // One row per task: rayon's adaptive split cut a phase into pieces of about a
            // quarter of the rows, and the threads finished up to 10 % apart.
            blocks.into_par_iter().with_max_len(1).map(run).collect()
        } else {
            blocks.into_iter().map(run).collect()
        };
        #[cfg(not(feature = "parallel"))]
        let done: Vec<(usize, PairSums)> = blocks.into_iter().map(run).collect();
        for (r, s) in done {
            partial[r] = s;
        }
    }
    let mut sums = PairSums::default();
    for p in partial {
        sums += p;
    }
    sums
}

/// Runs the DPD pair loop over all cells with the full stencil (each pair from both sides),
/// block by block, adding into `force`. Kept as the reference for the half traversal.
#[cfg(test)]
pub(crate) fn pair_forces_full(
    dpd: &DpdPairForces,
    input: &PairInput<'_>,
    list: &CellList,
    force: &mut [Vector],
) -> PairSums {
    let blocks = split_by_rows(list, force);
    #[cfg(feature = "parallel")]
    let partial: Vec<PairSums> = {
        use rayon::prelude::*;
        blocks
            .into_par_iter()
            .map(|(cells, out)| dpd.accumulate(input, list, cells, out))
            .collect()
    };
    #[cfg(not(feature = "parallel"))]
    let partial: Vec<PairSums> = blocks
        .into_iter()
        .map(|(cells, out)| dpd.accumulate(input, list, cells, out))
        .collect();
    let mut sums = PairSums::default();
    for p in partial {
        sums += p;
    }
    sums
}

/// One block per row of cells: `(cell range, the force slice of its particles)`.
#[cfg(test)]
fn split_by_rows<'a>(
    list: &CellList,
    mut force: &'a mut [Vector],
) -> Vec<(std::ops::Range<usize>, &'a mut [Vector])> {
    let (nx, ny) = list.grid().dims();
    let starts = list.cell_starts();
    let mut blocks = Vec::with_capacity(ny);
    for row in 0..ny {
        let cells = row * nx..(row + 1) * nx;
        let len = (starts[cells.end] - starts[cells.start]) as usize;
        let (head, tail) = std::mem::take(&mut force).split_at_mut(len);
        blocks.push((cells, head));
        force = tail;
    }
    blocks
}

/// Below this many particles the element-wise stages (integrator, wrap, guard, cell sort)
/// run on the calling thread: a parallel call costs a few microseconds.
#[cfg(feature = "parallel")]
pub(crate) const ELEMENTWISE_MIN: usize = 16 * 1024;

/// Chunk length of the element-wise stages when they run in parallel.
#[cfg(feature = "parallel")]
pub(crate) const CHUNK: usize = 4 * 1024;

/// `true` if element-wise work over `len` items should be split across threads.
#[cfg(feature = "parallel")]
#[inline]
pub(crate) fn split(len: usize) -> bool {
    len >= ELEMENTWISE_MIN && thread_count() > 1
}

/// `dst` becomes a copy of `src` (in parallel when large).
pub(crate) fn copy_into<T: Copy + Send + Sync>(dst: &mut Vec<T>, src: &[T]) {
    #[cfg(feature = "parallel")]
    if split(src.len()) {
        use rayon::prelude::*;
        dst.resize(src.len(), src[0]);
        dst.par_chunks_mut(CHUNK)
            .zip(src.par_chunks(CHUNK))
            .for_each(|(d, s)| d.copy_from_slice(s));
        return;
    }
    dst.clear();
    dst.extend_from_slice(src);
}

/// `dst[k] = src[order[k]]` for every `k` (in parallel when large); `dst` is overwritten.
pub(crate) fn gather_into<T: Copy + Send + Sync>(dst: &mut Vec<T>, src: &[T], order: &[u32]) {
    dst.clear();
    #[cfg(feature = "parallel")]
    if split(order.len()) {
        use rayon::prelude::*;
        dst.par_extend(order.par_iter().map(|&k| src[k as usize]));
        return;
    }
    dst.extend(order.iter().map(|&k| src[k as usize]));
}

/// Applies `f` to every element (in parallel when large).
pub(crate) fn for_each_mut<T: Send>(data: &mut [T], f: impl Fn(&mut T) + Sync + Send) {
    #[cfg(feature = "parallel")]
    if split(data.len()) {
        use rayon::prelude::*;
        data.par_chunks_mut(CHUNK)
            .for_each(|chunk| chunk.iter_mut().for_each(&f));
        return;
    }
    data.iter_mut().for_each(f);
}

/// `true` if `pred` holds for every element (in parallel when large).
pub(crate) fn all<T: Sync>(data: &[T], pred: impl Fn(usize, &T) -> bool + Sync + Send) -> bool {
    #[cfg(feature = "parallel")]
    if split(data.len()) {
        use rayon::prelude::*;
        return data.par_chunks(CHUNK).enumerate().all(|(c, chunk)| {
            let base = c * CHUNK;
            chunk.iter().enumerate().all(|(k, x)| pred(base + k, x))
        });
    }
    data.iter().enumerate().all(|(k, x)| pred(k, x))
}

/// Sets the number of worker threads of the global pool (call once, before the first step;
/// examples take `--threads N`, otherwise rayon honours `RAYON_NUM_THREADS`). Without the
/// `parallel` feature only `threads = 1` is accepted.
pub fn set_thread_count(threads: usize) -> crate::Result<()> {
    if threads == 0 {
        return Err(crate::Error::invalid("threads", threads, "must be >= 1"));
    }
    #[cfg(feature = "parallel")]
    {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build_global()
            .map_err(|e| crate::Error::invalid("threads", threads, e.to_string()))
    }
    #[cfg(not(feature = "parallel"))]
    {
        if threads == 1 {
            Ok(())
        } else {
            Err(crate::Error::invalid(
                "threads",
                threads,
                "this build has no `parallel` feature; rebuild with it to use threads",
            ))
        }
    }
}

/// Number of threads the pair loop may use (1 without the `parallel` feature).
pub fn thread_count() -> usize {
    #[cfg(feature = "parallel")]
    {
        rayon::current_num_threads()
    }
    #[cfg(not(feature = "parallel"))]
    {
        1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::Domain;
    use crate::dpd::noise::{Seed, StepNoise};
    use crate::neighbors::CellGrid;
    use crate::particles::{ParticleId, Particles, SpeciesId};
    use crate::species::{InteractionMatrix, PairParams, Species, SpeciesTable};

    /// The half traversal gives the full traversal's forces and virials to round-off
    /// (overwriting what the force array held), on boxes with one, two, three and many cells
    /// per axis, periodic or not, odd and even row counts, and two species with different
    /// coefficients.
    #[test]
    fn half_traversal_matches_full_traversal() {
        let mut species = SpeciesTable::new();
        let a = species.add(Species::new("a"));
        let b = species.add(Species::new("b"));
        let table = InteractionMatrix::new()
            .with(a, a, PairParams::new(25.0, 45.0))
            .with(a, b, PairParams::new(40.0, 10.0))
            .with(b, b, PairParams::new(15.0, 4.5))
            .resolve(&species, 1.0)
            .unwrap();
        let dpd = DpdPairForces::new(table, 1.0, 1.0);
        let mut state = 0x1234_5678_9abc_def0u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for (w, h, periodic) in [
            (1.5, 1.7, [true, true]),
            (2.5, 2.2, [true, true]),
            (3.3, 5.1, [true, true]),
            (6.2, 7.4, [true, true]),
            (4.1, 3.6, [false, true]),
            (5.0, 4.0, [true, false]),
            (2.4, 1.3, [false, false]),
        ] {
            let domain = Domain::new(w, h, periodic).unwrap();
            let mut p = Particles::default();
            let n = (6.0 * w * h) as u32;
            for k in 0..n {
                let r = Vector::new(next() * w, next() * h);
                let v = Vector::new(next() - 0.5, next() - 0.5);
                p.push(ParticleId(k), SpeciesId((k % 2) as u16), r, v);
            }
            let mut list = CellList::new(CellGrid::new(&domain, 1.0));
            list.sort(&mut p);
            let input = PairInput {
                position: &p.position,
                velocity: &p.velocity,
                id: &p.id,
                species: &p.species,
                frozen: &[],
                virial: true,
                noise: StepNoise::new(Seed(9), 4),
                inv_sqrt_dt: 10.0,
            };
            let mut full = vec![Vector::ZERO; p.len()];
            // Stale values: the half traversal overwrites, it does not add.
            let mut half = vec![Vector::new(7.0, -3.0); p.len()];
            let sf = pair_forces_full(&dpd, &input, &list, &mut full);
            let sh = pair_forces(&dpd, &input, &list, &mut half, Kernel::Full);
            assert_eq!(sf.pair_evaluations, sh.pair_evaluations, "{w} x {h}");
            let scale = full.iter().map(|f| f.length()).fold(1.0, f64::max);
            for (f, g) in full.iter().zip(&half) {
                assert!((*f - *g).length() < 1e-12 * scale, "{w} x {h}: {f} vs {g}");
            }
            let rel = |x: f64, y: f64| (x - y).abs() <= 1e-12 * x.abs().max(1.0);
            assert!(rel(sf.virial_conservative, sh.virial_conservative));
            assert!(rel(sf.virial_total, sh.virial_total));
            let total: Vector = half.iter().copied().sum();
            assert!(total.length() < 1e-12 * scale * p.len() as f64);
        }
    }
}
