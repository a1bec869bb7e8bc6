//! A step that fails on one rank fails on every rank, instead of leaving the others waiting.
//!
//! Every call of a step's messages is collective: a rank whose step stops early (an unstable
//! particle, a membrane that diverged) would leave its neighbours blocked in the next exchange.
//! [`StepComm`] therefore logs the calls of each step; a rank whose step failed makes the calls
//! it still owes (those of the last complete step, in order) with empty messages, and then every
//! rank takes part in one agreement: a gather of each rank's outcome. Every rank returns an
//! error if any rank failed: the failing rank its own, the others an [`Error::Communication`]
//! naming the rank, the step and the reason.

use crate::distributed::comm::Communicator;
use crate::error::{Error, Result};

/// One collective call of a step, as a rank owing it repeats it.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Call {
    /// An exchange: sent to `to`, received from `from`.
    Exchange { to: Vec<usize>, from: Vec<usize> },
    /// An all-gather.
    AllGather,
}

/// A communicator that logs the calls of the current step (see the module docs).
#[derive(Debug)]
pub(crate) struct StepComm<C> {
    pub(crate) inner: C,
    /// The calls of the step under way (`None` between steps).
    log: Option<Vec<Call>>,
    /// The calls of the last step that completed on this rank.
    plan: Vec<Call>,
}

impl<C: Communicator> StepComm<C> {
    /// `inner`, expecting a step to make `exchanges_per_step` exchanges with `neighbours`
    /// until a step has completed (and its calls are known).
    pub(crate) fn new(inner: C, neighbours: &[usize], exchanges_per_step: usize) -> Self {
        let plan = if neighbours.is_empty() {
            Vec::new()
        } else {
            vec![
                Call::Exchange {
                    to: neighbours.to_vec(),
                    from: neighbours.to_vec(),
                };
                exchanges_per_step
            ]
        };
        Self {
            inner,
            log: None,
            plan,
        }
    }

    /// Starts logging a step's calls.
    pub(crate) fn begin_step(&mut self) {
        self.log = Some(Vec::new());
    }

    /// Ends a step whose outcome on this rank was `outcome` (collective): makes the calls a
    /// failed step still owes, then gathers every rank's outcome. `Ok` only if every rank's
    /// step succeeded.
    pub(crate) fn end_step(&mut self, outcome: Result<()>, step: u64) -> Result<()> {
        let made = self.log.take().unwrap_or_default();
        if outcome.is_err() {
            // The neighbours' messages of these calls are received and dropped; a failure of
            // the messages themselves changes nothing: the step has failed already.
            for call in self.plan.iter().skip(made.len()) {
                let _ = match call {
                    Call::Exchange { to, from } => self
                        .inner
                        .exchange(to.iter().map(|&r| (r, Vec::new())).collect(), from)
                        .map(drop),
                    Call::AllGather => self.inner.all_gather(Vec::new()).map(drop),
                };
            }
        } else {
            self.plan = made;
        }
        self.agree(outcome, step, "step")
    }

    /// Gathers every rank's `outcome` of `operation` at `step` (collective): `Ok` only if every
    /// rank's is.
    pub(crate) fn agree(
        &mut self,
        outcome: Result<()>,
        step: u64,
        operation: &'static str,
    ) -> Result<()> {
        let status = match &outcome {
            Ok(()) => vec![0],
            Err(e) => {
                let mut s = vec![1];
                s.extend_from_slice(e.to_string().as_bytes());
                s
            }
        };
        let all = self.inner.all_gather(status)?;
        outcome?;
        match all.iter().enumerate().find(|(_, s)| s.first() != Some(&0)) {
            None => Ok(()),
            Some((rank, s)) => Err(Error::Communication {
                rank: self.inner.rank(),
                operation,
                reason: format!(
                    "rank {rank} stopped the run at step {step}: {}",
                    String::from_utf8_lossy(s.get(1..).unwrap_or_default())
                ),
            }),
        }
    }
}

impl<C: Communicator> Communicator for StepComm<C> {
    fn rank(&self) -> usize {
        self.inner.rank()
    }

    fn size(&self) -> usize {
        self.inner.size()
    }

    fn exchange(
        &mut self,
        outgoing: Vec<(usize, Vec<u8>)>,
        incoming: &[usize],
    ) -> Result<Vec<Vec<u8>>> {
        if let Some(log) = self.log.as_mut() {
            log.push(Call::Exchange {
                to: outgoing.iter().map(|(r, _)| *r).collect(),
                from: incoming.to_vec(),
            });
        }
        self.inner.exchange(outgoing, incoming)
    }

    fn all_gather(&mut self, data: Vec<u8>) -> Result<Vec<Vec<u8>>> {
        if let Some(log) = self.log.as_mut() {
            log.push(Call::AllGather);
        }
        self.inner.all_gather(data)
    }

    fn shares_thread_pool(&self) -> bool {
        self.inner.shares_thread_pool()
    }
}
