//! The messages a distributed run needs, behind one trait, and the in-process implementation
//! that runs ranks as threads of one program.

use std::sync::mpsc::{Receiver, Sender, channel};

use crate::error::{Error, Result};

/// The two message patterns of a distributed run: neighbours exchanging buffers, and every
/// rank's buffer gathered on every rank. Every rank calls the methods in the same order
/// (they are collective); a message is raw bytes, so values cross bit for bit.
pub trait Communicator: Send {
    /// This process' rank, `0..size()`.
    fn rank(&self) -> usize;
    /// Number of ranks.
    fn size(&self) -> usize;
    /// Sends every `(rank, bytes)` of `outgoing` and returns one message from each rank of
    /// `incoming`, in that order. Every rank of `incoming` sends exactly one message to this
    /// rank in the same call; a rank never sends to itself.
    fn exchange(
        &mut self,
        outgoing: Vec<(usize, Vec<u8>)>,
        incoming: &[usize],
    ) -> Result<Vec<Vec<u8>>>;
    /// Every rank's `data`, in rank order, on every rank.
    fn all_gather(&mut self, data: Vec<u8>) -> Result<Vec<Vec<u8>>>;
    /// `true` if the ranks are threads of one process sharing its thread pool: a rank then
    /// must not run its step as a pool job (blocked on a message, it would hold a worker that
    /// another rank's step waits for).
    fn shares_thread_pool(&self) -> bool {
        false
    }
}

/// One rank of a group of threads standing in for processes ([`thread_ranks`]): the same
/// decomposition and messages as MPI, in one program (for tests, and for running a
/// decomposition without an MPI library).
#[derive(Debug)]
pub struct ThreadComm {
    rank: usize,
    senders: Vec<Sender<Message>>,
    receiver: Receiver<Message>,
    /// Messages that arrived before they were asked for.
    pending: Vec<Message>,
    /// Number of collective calls so far: the tag of the next call's messages.
    calls: u64,
}

#[derive(Debug)]
struct Message {
    from: usize,
    call: u64,
    data: Vec<u8>,
}

/// `size` connected [`ThreadComm`]s, rank `k` at index `k`; give each to its own thread.
pub fn thread_ranks(size: usize) -> Vec<ThreadComm> {
    let (senders, receivers): (Vec<_>, Vec<_>) = (0..size).map(|_| channel()).unzip();
    receivers
        .into_iter()
        .enumerate()
        .map(|(rank, receiver)| ThreadComm {
            rank,
            senders: senders.clone(),
            receiver,
            pending: Vec::new(),
            calls: 0,
        })
        .collect()
}

/// Runs `job` on `size` threads, one rank each, and returns their results in rank order.
pub fn run_on_threads<T: Send>(size: usize, job: impl Fn(ThreadComm) -> T + Sync) -> Vec<T> {
    let job = &job;
    std::thread::scope(|scope| {
        let handles: Vec<_> = thread_ranks(size)
            .into_iter()
            .map(|comm| scope.spawn(move || job(comm)))
            .collect();
        handles
            .into_iter()
            .map(|h| match h.join() {
                Ok(v) => v,
                Err(panic) => std::panic::resume_unwind(panic),
            })
            .collect()
    })
}

impl ThreadComm {
    fn failure(&self, operation: &'static str, reason: impl Into<String>) -> Error {
        Error::Communication {
            rank: self.rank,
            operation,
            reason: reason.into(),
        }
    }

    fn send(&self, to: usize, call: u64, data: Vec<u8>, operation: &'static str) -> Result<()> {
        let sender = self
            .senders
            .get(to)
            .ok_or_else(|| self.failure(operation, format!("no rank {to}")))?;
        sender
            .send(Message {
                from: self.rank,
                call,
                data,
            })
            .map_err(|_| self.failure(operation, format!("rank {to} has stopped")))
    }

    fn receive(&mut self, from: usize, call: u64, operation: &'static str) -> Result<Vec<u8>> {
        if let Some(k) = self
            .pending
            .iter()
            .position(|m| m.from == from && m.call == call)
        {
            return Ok(self.pending.swap_remove(k).data);
        }
        loop {
            let m = self
                .receiver
                .recv()
                .map_err(|_| self.failure(operation, format!("rank {from} has stopped")))?;
            if m.from == from && m.call == call {
                return Ok(m.data);
            }
            self.pending.push(m);
        }
    }
}

impl Communicator for ThreadComm {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.senders.len()
    }

    fn shares_thread_pool(&self) -> bool {
        true
    }

    fn exchange(
        &mut self,
        outgoing: Vec<(usize, Vec<u8>)>,
        incoming: &[usize],
    ) -> Result<Vec<Vec<u8>>> {
        let call = self.calls;
        self.calls += 1;
        for (to, data) in outgoing {
            self.send(to, call, data, "exchange")?;
        }
        incoming
            .iter()
            .map(|&from| self.receive(from, call, "exchange"))
            .collect()
    }

    fn all_gather(&mut self, data: Vec<u8>) -> Result<Vec<Vec<u8>>> {
        let call = self.calls;
        self.calls += 1;
        for to in (0..self.size()).filter(|&r| r != self.rank) {
            self.send(to, call, data.clone(), "all-gather")?;
        }
        let mut all = Vec::with_capacity(self.size());
        for from in 0..self.size() {
            if from == self.rank {
                all.push(data.clone());
            } else {
                all.push(self.receive(from, call, "all-gather")?);
            }
        }
        Ok(all)
    }
}

/// A borrowed communicator is one: several runs of one program can take turns on the same
/// ranks (MPI is initialised once per process).
impl<C: Communicator + ?Sized> Communicator for &mut C {
    fn rank(&self) -> usize {
        (**self).rank()
    }

    fn size(&self) -> usize {
        (**self).size()
    }

    fn exchange(
        &mut self,
        outgoing: Vec<(usize, Vec<u8>)>,
        incoming: &[usize],
    ) -> Result<Vec<Vec<u8>>> {
        (**self).exchange(outgoing, incoming)
    }

    fn all_gather(&mut self, data: Vec<u8>) -> Result<Vec<Vec<u8>>> {
        (**self).all_gather(data)
    }

    fn shares_thread_pool(&self) -> bool {
        (**self).shares_thread_pool()
    }
}
