//! The one error type of the membrane model.
//!
//! Every fallible call in [`crate::membrane`] returns `Result<_, MembraneError>`. A variant names
//! what went wrong precisely: the parameter with its value and the reason, or the bead / bond
//! index where the geometry is degenerate, so that a caller can act on it without parsing text.

use crate::math::Real;

/// Errors of the membrane model: bad parameters, degenerate rings, failed minimisation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MembraneError {
    /// A physical or numerical parameter is out of its valid range.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Name of the parameter as spelled in the API (for example `k_s`, `l0`).
        name: &'static str,
        /// The rejected value.
        value: Real,
        /// Why it was rejected (for example "must be finite and > 0").
        reason: &'static str,
    },
    /// A ring needs at least three beads to enclose an area and to bend.
    #[error("a ring needs at least 3 beads, got {n}")]
    TooFewBeads {
        /// Number of beads given.
        n: usize,
    },
    /// Two entries of a ring's id list are equal.
    #[error("particle id {id} appears twice in the ring (positions {first} and {second})")]
    DuplicateId {
        /// The repeated id.
        id: u32,
        /// First ring position holding it.
        first: usize,
        /// Second ring position holding it.
        second: usize,
    },
    /// A slice of positions or forces does not have one entry per bead.
    #[error("`{what}` has {got} entries, the ring has {expected} beads")]
    LengthMismatch {
        /// Which slice (`positions` or `forces`).
        what: &'static str,
        /// Number of beads of the term or ring.
        expected: usize,
        /// Length of the slice given.
        got: usize,
    },
    /// A membrane term was built for another bead count than the model or ring it is put in.
    #[error("membrane term `{term}` was built for {got} beads, the ring has {expected}")]
    TermBeadCount {
        /// The term's name.
        term: String,
        /// Number of beads of the ring (or of the model's first term).
        expected: usize,
        /// Number of beads the term was built for.
        got: usize,
    },
    /// A bead position has a NaN or infinite coordinate.
    #[error("bead {bead} has a non-finite position ({x}, {y})")]
    NonFinitePosition {
        /// Ring index of the bead.
        bead: usize,
        /// Its x coordinate.
        x: Real,
        /// Its y coordinate.
        y: Real,
    },
    /// Two consecutive beads coincide (to the precision of their coordinates), so the bond has
    /// no direction.
    #[error("bond {bond} (beads {bond} -> {next}) has zero length ({length}): coincident beads")]
    ZeroLengthBond {
        /// Index of the bond, equal to the index of its first bead.
        bond: usize,
        /// Index of its second bead, `(bond + 1) % N`.
        next: usize,
        /// The length found.
        length: Real,
    },
    /// Two bonds of the ring cross or touch (this includes two non-consecutive coincident beads
    /// and a bond folding back onto its neighbour).
    #[error("self-intersecting ring: bond {bond_a} and bond {bond_b} cross or touch")]
    SelfIntersection {
        /// Index of the first bond (bond k joins bead k to bead k+1).
        bond_a: usize,
        /// Index of the second bond.
        bond_b: usize,
    },
    /// The ring runs clockwise (or encloses no area); the convention is counterclockwise.
    #[error("ring encloses signed area {area} <= 0: beads must run counterclockwise")]
    NotCounterclockwise {
        /// The signed (shoelace) area found, in r_c^2.
        area: Real,
    },
    /// A computed quantity overflowed or became NaN.
    #[error("non-finite {quantity} at bead {bead}")]
    NonFinite {
        /// What was computed (`force`, `energy`).
        quantity: &'static str,
        /// Ring index of the bead (0 for a global quantity such as the energy).
        bead: usize,
    },
    /// The minimiser hit its step limit before the largest force fell below the tolerance.
    #[error(
        "minimiser did not converge in {steps} steps: largest force {max_force} > tolerance {tolerance}"
    )]
    NotConverged {
        /// Steps taken.
        steps: usize,
        /// Largest bead force at the end, in kT / r_c.
        max_force: Real,
        /// The requested tolerance, in kT / r_c.
        tolerance: Real,
    },
    /// A size the parameters ask for exceeds its [`Limits`](crate::limits::Limits) entry
    /// (converted to [`Error::TooLarge`](crate::Error::TooLarge) by `?` into the crate's error).
    #[error(
        "{quantity}: the parameters ask for {}, more than the limit {limit} (`{setting}` of \
         dpd_rbc::limits::Limits; raise it if this is intended)",
        crate::error::estimate_text(*estimate)
    )]
    TooLarge {
        /// What is counted.
        quantity: String,
        /// The estimate (rounded up; `u64::MAX` for anything beyond).
        estimate: u64,
        /// The limit in force.
        limit: u64,
        /// The `Limits` field that sets it.
        setting: &'static str,
    },
}

impl MembraneError {
    /// The membrane form of a crate [`Error::TooLarge`](crate::Error::TooLarge) (other errors
    /// cannot come from a limit check and are kept as their text in `quantity`).
    pub(crate) fn from_limit(e: crate::Error) -> Self {
        match e {
            crate::Error::TooLarge {
                quantity,
                estimate,
                limit,
                setting,
            } => MembraneError::TooLarge {
                quantity,
                estimate,
                limit,
                setting,
            },
            other => MembraneError::TooLarge {
                quantity: other.to_string(),
                estimate: 0,
                limit: 0,
                setting: "",
            },
        }
    }
}

/// Validate that `value` is finite and strictly positive.
pub(crate) fn positive(name: &'static str, value: Real) -> Result<Real, MembraneError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(MembraneError::InvalidParameter {
            name,
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// Validate that `value` is finite and not negative.
pub(crate) fn non_negative(name: &'static str, value: Real) -> Result<Real, MembraneError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(MembraneError::InvalidParameter {
            name,
            value,
            reason: "must be finite and >= 0",
        })
    }
}

/// Validate that `value` is finite.
pub(crate) fn finite(name: &'static str, value: Real) -> Result<Real, MembraneError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(MembraneError::InvalidParameter {
            name,
            value,
            reason: "must be finite",
        })
    }
}
