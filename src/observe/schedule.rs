//! When an observer looks: every `k` steps, starting at a given step.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The steps an [`Observer`](super::Observer) is due at: after every step `n` with
/// `n >= phase` and `(n - phase) mod every == 0` (HOOMD-blue's periodic trigger). With the
/// default phase 0 these are the multiples of `every`; an observer created after `s` steps of
/// equilibration that should look at the first production step and every `k`-th after it
/// uses `Schedule::every(k)?.starting_at(s + 1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Schedule {
    every: u64,
    phase: u64,
}

impl Default for Schedule {
    /// After every step.
    fn default() -> Self {
        Self { every: 1, phase: 0 }
    }
}

impl Schedule {
    /// Due every `every` steps (at the multiples of `every`); `every` must be at least 1.
    pub fn every(every: u64) -> Result<Self> {
        if every == 0 {
            return Err(Error::invalid("observer every", every, "must be >= 1"));
        }
        Ok(Self { every, phase: 0 })
    }

    /// The same interval, first due after step `step` (then `step + every`, ...).
    pub fn starting_at(self, step: u64) -> Self {
        Self {
            every: self.every,
            phase: step,
        }
    }

    /// The interval in steps (at least 1).
    pub fn interval(&self) -> u64 {
        self.every
    }

    /// The first step the schedule is due at (0: the multiples of the interval).
    pub fn phase(&self) -> u64 {
        self.phase
    }

    /// `true` after step `step` if the schedule is due then.
    pub fn is_due(&self, step: u64) -> bool {
        step >= self.phase && (step - self.phase).is_multiple_of(self.every.max(1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn due_steps_start_at_the_phase() {
        let s = Schedule::every(5).unwrap();
        let due: Vec<u64> = (0..21).filter(|&n| s.is_due(n)).collect();
        assert_eq!(due, vec![0, 5, 10, 15, 20]);
        let s = s.starting_at(7);
        let due: Vec<u64> = (0..21).filter(|&n| s.is_due(n)).collect();
        assert_eq!(due, vec![7, 12, 17]);
        assert!(Schedule::every(0).is_err());
        assert!((1..4).all(|n| Schedule::default().is_due(n)));
    }
}
