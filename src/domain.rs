//! The simulation box: its size, which axes are periodic, wrapping and the minimum image.
//!
//! The box spans `[0, Lx) x [0, Ly)` in units of the cutoff radius `r_c`. A periodic axis wraps
//! positions back into the box; a non-periodic axis (the y axis of a walled channel) leaves
//! them alone and relies on walls to keep particles inside. Every effect that needs periodicity
//! goes through [`Domain::wrap`] and [`Domain::minimum_image`], so the rule lives in one place.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, require_positive};
use crate::math::{Real, Vector};

/// A rectangular 2-D box `[0, Lx) x [0, Ly)` with per-axis periodicity. In a scene file
/// `domain = { size = [Lx, Ly], periodic = [x, y] }` (periodic in both by default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Domain {
    size: Vector,
    #[serde(default = "both_periodic")]
    periodic: [bool; 2],
}

fn both_periodic() -> [bool; 2] {
    [true, true]
}

impl Domain {
    /// A box periodic in both x and y, of `width` x `height` (units of `r_c`).
    pub fn periodic(width: Real, height: Real) -> Result<Self> {
        Self::new(width, height, [true, true])
    }

    /// A box periodic in x only (a channel whose y extent is bounded by walls).
    pub fn channel(width: Real, height: Real) -> Result<Self> {
        Self::new(width, height, [true, false])
    }

    /// A box with explicit periodicity per axis `[x, y]`.
    pub fn new(width: Real, height: Real, periodic: [bool; 2]) -> Result<Self> {
        require_positive("box width", width)?;
        require_positive("box height", height)?;
        Ok(Self {
            size: Vector::new(width, height),
            periodic,
        })
    }

    /// Checks the sides of a box that was read rather than built by [`Domain::new`].
    pub(crate) fn validate(&self) -> Result<()> {
        Self::new(self.size.x, self.size.y, self.periodic).map(|_| ())
    }

    /// Side lengths `(Lx, Ly)`.
    pub fn size(&self) -> Vector {
        self.size
    }

    /// Box area `Lx Ly` (units of `r_c^2`).
    pub fn area(&self) -> Real {
        self.size.x * self.size.y
    }

    /// Periodicity of the `[x, y]` axes.
    pub fn periodic_axes(&self) -> [bool; 2] {
        self.periodic
    }

    /// `true` if both axes are periodic.
    pub fn is_fully_periodic(&self) -> bool {
        self.periodic[0] && self.periodic[1]
    }

    /// Checks that every side is at least `2 r_c`, so that a particle sees at most one image of
    /// another within the cutoff.
    pub(crate) fn check_against_cutoff(&self, cutoff: Real) -> Result<()> {
        for (name, side) in [("box width", self.size.x), ("box height", self.size.y)] {
            if side < 2.0 * cutoff {
                return Err(Error::invalid(
                    name,
                    side,
                    format!("must be at least 2 r_c = {}", 2.0 * cutoff),
                ));
            }
        }
        Ok(())
    }

    /// Wraps a position into the box along periodic axes; non-periodic components are unchanged.
    #[inline]
    pub fn wrap(&self, p: Vector) -> Vector {
        Vector::new(
            wrap_axis(p.x, self.size.x, self.periodic[0]),
            wrap_axis(p.y, self.size.y, self.periodic[1]),
        )
    }

    /// The minimum-image form of a separation vector `d = r_i - r_j`.
    ///
    /// Exactly antisymmetric: `minimum_image(-d) == -minimum_image(d)` bit for bit, which keeps
    /// pair forces momentum-conserving.
    #[inline]
    pub fn minimum_image(&self, d: Vector) -> Vector {
        Vector::new(
            image_axis(d.x, self.size.x, self.periodic[0]),
            image_axis(d.y, self.size.y, self.periodic[1]),
        )
    }

    /// `true` if `p` lies in `[0, Lx) x [0, Ly)`.
    #[inline]
    pub fn contains(&self, p: Vector) -> bool {
        p.x >= 0.0 && p.x < self.size.x && p.y >= 0.0 && p.y < self.size.y
    }
}

#[inline]
fn wrap_axis(x: Real, l: Real, periodic: bool) -> Real {
    if !periodic || (0.0..l).contains(&x) {
        return x;
    }
    // Within two box lengths (every step of a stable run) the subtraction is what it always
    // was; beyond, `x - l floor(x / l)` loses all precision (a run gone unstable), so the exact
    // remainder keeps the position inside the box.
    let w = if x.abs() < 2.0 * l {
        x - l * (x / l).floor()
    } else {
        x.rem_euclid(l)
    };
    // Rounding can land exactly on `l` for tiny negative `x`.
    if w >= l { 0.0 } else { w }
}

#[inline]
fn image_axis(d: Real, l: Real, periodic: bool) -> Real {
    // Inside half a box `d` is its own image: no `round` (a libm call without SSE4.1) on the
    // common path. `round` is symmetric about zero, so either way the result is antisymmetric.
    if periodic && d.abs() >= 0.5 * l {
        d - l * (d / l).round()
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_lands_inside() {
        let d = Domain::periodic(4.0, 5.0).unwrap();
        for &x in &[
            -1e-17,
            -4.0,
            4.0,
            12.3,
            -7.9,
            3.999_999_999_999_999,
            1e300,
            -3e149,
        ] {
            let w = d.wrap(Vector::new(x, x));
            assert!(d.contains(w), "{x} -> {w}");
        }
    }

    #[test]
    fn minimum_image_is_antisymmetric() {
        let d = Domain::periodic(4.0, 5.0).unwrap();
        for &x in &[0.3, 2.0, 2.5, -3.7, 1.999, 7.1] {
            let v = Vector::new(x, -x * 1.3);
            assert_eq!(d.minimum_image(-v), -d.minimum_image(v));
            assert!(d.minimum_image(v).x.abs() <= 2.0);
        }
    }

    #[test]
    fn channel_does_not_wrap_y() {
        let d = Domain::channel(4.0, 5.0).unwrap();
        assert_eq!(d.wrap(Vector::new(-1.0, 6.0)), Vector::new(3.0, 6.0));
    }
}
