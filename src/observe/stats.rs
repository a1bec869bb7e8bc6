//! Mean and standard error of a correlated time series by block averaging
//! (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461 (1989)).

use serde::{Deserialize, Serialize};

use crate::math::Real;

/// Collects samples of one observable; reports the mean and its standard error from the
/// scatter of the means of `blocks` equal consecutive blocks (which absorbs the correlation
/// between samples that are closer than a block).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct BlockAverage {
    samples: Vec<Real>,
}

impl BlockAverage {
    /// An empty series.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds one sample.
    pub fn push(&mut self, x: Real) {
        self.samples.push(x);
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// `true` without samples.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// The samples in order.
    pub fn samples(&self) -> &[Real] {
        &self.samples
    }

    /// Mean of all samples (NaN without samples).
    pub fn mean(&self) -> Real {
        self.samples.iter().sum::<Real>() / self.samples.len() as Real
    }

    /// Standard error of the mean from `blocks` blocks: `sqrt(var(block means) / (blocks - 1))`.
    /// NaN with fewer than `2 * blocks` samples or fewer than two blocks.
    pub fn standard_error(&self, blocks: usize) -> Real {
        if blocks < 2 || self.samples.len() < 2 * blocks {
            return Real::NAN;
        }
        let per = self.samples.len() / blocks;
        let means: Vec<Real> = (0..blocks)
            .map(|b| self.samples[b * per..(b + 1) * per].iter().sum::<Real>() / per as Real)
            .collect();
        let m = means.iter().sum::<Real>() / blocks as Real;
        let var = means.iter().map(|x| (x - m) * (x - m)).sum::<Real>() / (blocks - 1) as Real;
        (var / blocks as Real).sqrt()
    }

    /// Standard error of the mean with the spread of the block means taken about the mean of
    /// all samples: `sqrt(sum_b (m_b - mean)^2 / ((B - 1) B))` with `B = min(blocks, len)`
    /// blocks of `len / B` consecutive samples (the remainder enters `mean` but no block).
    /// [`standard_error`](Self::standard_error) takes the spread about the mean of the block
    /// means instead, and the two agree exactly only in exact arithmetic and when `B` divides
    /// `len`. NaN with fewer than two blocks.
    pub fn standard_error_about_mean(&self, blocks: usize) -> Real {
        let n = self.samples.len();
        let blocks = blocks.min(n.max(1));
        let per = n / blocks.max(1);
        if blocks < 2 || per == 0 {
            return Real::NAN;
        }
        let m = self.mean();
        let means: Vec<Real> = (0..blocks)
            .map(|b| self.samples[b * per..(b + 1) * per].iter().sum::<Real>() / per as Real)
            .collect();
        let var = means.iter().map(|b| (b - m).powi(2)).sum::<Real>() / (blocks as Real - 1.0);
        (var / blocks as Real).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn independent_samples_give_sigma_over_sqrt_n() {
        // Alternating +-1: mean 0; each block of even length has mean exactly 0.
        let mut b = BlockAverage::new();
        for k in 0..1000 {
            b.push(if k % 2 == 0 { 1.0 } else { -1.0 });
        }
        assert_eq!(b.mean(), 0.0);
        assert_eq!(b.standard_error(10), 0.0);
        assert!(b.standard_error(1).is_nan());
    }

    /// Independent Gaussian samples of unit variance: the error of the mean of `n` is
    /// `1 / sqrt(n)`. Tolerance: each estimate from 20 blocks is uncertain by
    /// `1 / sqrt(2 * 19)` (16 %); the mean of 100 estimates by 1.6 %; 5 % is three of those.
    #[test]
    fn standard_error_of_independent_samples_is_sigma_over_sqrt_n() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(11);
        let mut gauss = || {
            let u1: Real = 1.0 - rng.random::<Real>();
            let u2: Real = rng.random::<Real>();
            (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        };
        let n = 2000;
        let (mut sum, mut sum_about) = (0.0, 0.0);
        for _ in 0..100 {
            let mut b = BlockAverage::new();
            for _ in 0..n {
                b.push(gauss());
            }
            sum += b.standard_error(20);
            sum_about += b.standard_error_about_mean(20);
            // 20 blocks divide 2000 samples: the two centres differ by rounding only.
            approx::assert_relative_eq!(
                b.standard_error(20),
                b.standard_error_about_mean(20),
                max_relative = 1e-9
            );
        }
        let expected = 1.0 / (n as Real).sqrt();
        approx::assert_relative_eq!(sum / 100.0, expected, max_relative = 0.05);
        approx::assert_relative_eq!(sum_about / 100.0, expected, max_relative = 0.05);
    }

    #[test]
    fn standard_error_about_mean_counts_blocks_like_its_definition() {
        // 5 samples in 10 requested blocks: 5 blocks of one; the remainder-free case of 2
        // blocks of 2 from 5 samples leaves the fifth in the mean only.
        let mut b = BlockAverage::new();
        for x in [1.0, 2.0, 3.0, 4.0, 10.0] {
            b.push(x);
        }
        // mean 4; block means 1, 2, 3, 4, 10: sum of squares 9 + 4 + 1 + 0 + 36 = 50.
        approx::assert_relative_eq!(
            b.standard_error_about_mean(10),
            (50.0 / 4.0 / 5.0 as Real).sqrt(),
            max_relative = 1e-15
        );
        // Block means 1.5 and 3.5 about 4: (6.25 + 0.25) / 1 / 2.
        approx::assert_relative_eq!(
            b.standard_error_about_mean(2),
            (6.5 / 2.0 as Real).sqrt(),
            max_relative = 1e-15
        );
        assert!(b.standard_error_about_mean(1).is_nan());
        assert!(BlockAverage::new().standard_error_about_mean(10).is_nan());
    }
}
