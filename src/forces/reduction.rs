//! The crate-private hook through which a part of the step reduces a sum over particles over
//! every rank of a distributed run, so that it sees one process' value bit for bit.
//!
//! A part that accumulates over the particles (the adaptive near-wall force counts them by
//! distance from the wall and relearns its potential from the counts) sees, on one rank of a
//! distributed run, only that rank's share, plus halo copies of its neighbours' particles.
//! It therefore counts only the particles this rank owns ([`GlobalReduction::owns`]: every
//! particle is owned by exactly one rank) and sums the counts over the ranks
//! ([`GlobalReduction::sum_counts`]). The counts are integers: their sum is exact in any order,
//! so every rank ends with the number one process counts, and whatever the part computes from
//! it (a potential, in floating point) is the same on every rank and equal to one process'.
//! Floating-point partial sums would instead have to be gathered and added in one canonical
//! order (rank order is not one process' order); no part needs that today.
//!
//! The engine reaches the hook through the distributed run's `Exchange` (the simulation's
//! crate-private trait for what a rank does inside the step): when a step runs with one, the
//! forces' `prepare` stage is given the exchange's reduction; without one, [`OneProcess`] (owns
//! every particle, sums nothing) takes its place in the same code, so one process runs the same
//! arithmetic as before.

use crate::error::Result;
use crate::system::System;

/// A global reduction inside the step (see the module docs). Collective: every rank calls
/// [`sum_counts`](Self::sum_counts) at the same point of the step with a slice of the same
/// length.
pub(crate) trait GlobalReduction {
    /// `true` if particle `k` of `system` (after the cell sort, halo included) is this rank's
    /// own, not a copy of a neighbour's.
    fn owns(&self, system: &System, k: usize) -> bool;
    /// Replaces each of `counts` by its sum over all ranks (exact: integers).
    fn sum_counts(&mut self, counts: &mut [u64]) -> Result<()>;
}

/// One process: every particle is its own and a sum over ranks is the value itself.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct OneProcess;

impl GlobalReduction for OneProcess {
    #[inline]
    fn owns(&self, _: &System, _: usize) -> bool {
        true
    }

    #[inline]
    fn sum_counts(&mut self, _: &mut [u64]) -> Result<()> {
        Ok(())
    }
}
