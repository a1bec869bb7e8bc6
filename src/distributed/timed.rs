//! A communicator that counts its traffic and the time spent in it: how many messages and
//! bytes a rank sends per step, and how long it waits at the exchanges (the time another rank
//! needs to reach the same exchange, plus the transfer itself).

use std::time::Instant;

use crate::distributed::comm::Communicator;
use crate::error::Result;

/// What a [`Timed`] communicator counted since it was made (or since
/// [`Timed::reset`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CommStats {
    /// Calls of [`Communicator::exchange`] (two per step: migration, then the halo).
    pub exchanges: u64,
    /// Messages this rank sent in those exchanges (one per neighbour rank and exchange).
    pub messages: u64,
    /// Bytes this rank sent in those exchanges (particles on the wire: 40 bytes each, 56 when
    /// the integrator predicts a velocity).
    pub bytes: u64,
    /// Wall time inside the exchanges (s): sending, waiting for the neighbours to reach the
    /// same exchange, receiving.
    pub exchange_seconds: f64,
    /// Calls of [`Communicator::all_gather`].
    pub gathers: u64,
    /// Wall time inside the gathers (s).
    pub gather_seconds: f64,
}

/// `C` with its traffic counted ([`CommStats`]); messages pass through unchanged.
#[derive(Debug)]
pub struct Timed<C> {
    inner: C,
    stats: CommStats,
}

impl<C: Communicator> Timed<C> {
    /// Wraps `inner`, counting from zero.
    pub fn new(inner: C) -> Self {
        Self {
            inner,
            stats: CommStats::default(),
        }
    }

    /// What was counted so far.
    pub fn stats(&self) -> CommStats {
        self.stats
    }

    /// Starts counting again from zero (e.g. after the equilibration steps).
    pub fn reset(&mut self) {
        self.stats = CommStats::default();
    }

    /// The wrapped communicator.
    pub fn inner(&self) -> &C {
        &self.inner
    }
}

impl<C: Communicator> Communicator for Timed<C> {
    fn rank(&self) -> usize {
        self.inner.rank()
    }

    fn size(&self) -> usize {
        self.inner.size()
    }

    fn shares_thread_pool(&self) -> bool {
        self.inner.shares_thread_pool()
    }

    fn exchange(
        &mut self,
        outgoing: Vec<(usize, Vec<u8>)>,
        incoming: &[usize],
    ) -> Result<Vec<Vec<u8>>> {
        self.stats.exchanges += 1;
        self.stats.messages += outgoing.len() as u64;
        self.stats.bytes += outgoing.iter().map(|(_, d)| d.len() as u64).sum::<u64>();
        let t = Instant::now();
        let r = self.inner.exchange(outgoing, incoming);
        self.stats.exchange_seconds += t.elapsed().as_secs_f64();
        r
    }

    fn all_gather(&mut self, data: Vec<u8>) -> Result<Vec<Vec<u8>>> {
        self.stats.gathers += 1;
        let t = Instant::now();
        let r = self.inner.all_gather(data);
        self.stats.gather_seconds += t.elapsed().as_secs_f64();
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distributed::comm::run_on_threads;

    /// Two ranks swap 10 and 20 bytes twice: each counts its own two messages and bytes.
    #[test]
    fn counts_messages_and_bytes_sent() {
        let stats = run_on_threads(2, |comm| {
            let mut t = Timed::new(comm);
            let me = t.rank();
            for _ in 0..2 {
                let got = t
                    .exchange(vec![(1 - me, vec![7u8; 10 * (me + 1)])], &[1 - me])
                    .unwrap();
                assert_eq!(got[0].len(), 10 * (2 - me));
            }
            t.all_gather(vec![me as u8]).unwrap();
            t.stats()
        });
        for (me, s) in stats.iter().enumerate() {
            assert_eq!((s.exchanges, s.messages, s.gathers), (2, 2, 1));
            assert_eq!(s.bytes, 2 * 10 * (me as u64 + 1));
            assert!(s.exchange_seconds >= 0.0);
        }
    }
}
