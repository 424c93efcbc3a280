//! The run's single random stream and the few distributions irace draws
//! from. Everything is built on `ChaCha8Rng::next_u64` with our own
//! transformations, so that a run's results depend only on the seed (not on
//! the version of `rand`'s distribution code).

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The random stream of a run.
#[derive(Clone, Debug)]
pub(crate) struct Rng(ChaCha8Rng);

impl Rng {
    pub(crate) fn new(seed: u64) -> Rng {
        Rng(ChaCha8Rng::seed_from_u64(seed))
    }

    /// Uniform in [0, 1), 53 random bits.
    pub(crate) fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [a, b).
    pub(crate) fn uniform_in(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.uniform()
    }

    /// Uniform integer in 0..n (n > 0), unbiased (rejection).
    pub(crate) fn below(&mut self, n: u64) -> u64 {
        assert!(n > 0);
        let zone = u64::MAX - (u64::MAX % n) - 1;
        loop {
            let v = self.0.next_u64();
            if v <= zone {
                return v % n;
            }
        }
    }

    /// A random permutation of 0..n (Fisher–Yates).
    pub(crate) fn permutation(&mut self, n: usize) -> Vec<usize> {
        let mut v: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let j = self.below(i as u64 + 1) as usize;
            v.swap(i, j);
        }
        v
    }

    /// Index drawn with probability proportional to `weights` (by inversion).
    pub(crate) fn weighted(&mut self, weights: &[f64]) -> usize {
        let total: f64 = weights.iter().sum();
        let mut u = self.uniform() * total;
        for (i, &w) in weights.iter().enumerate() {
            if u < w {
                return i;
            }
            u -= w;
        }
        // Rounding: the last index with positive weight.
        weights
            .iter()
            .rposition(|&w| w > 0.0)
            .unwrap_or(weights.len() - 1)
    }

    /// Standard normal (Marsaglia's polar method; one value per call).
    pub(crate) fn normal(&mut self) -> f64 {
        loop {
            let u = 2.0 * self.uniform() - 1.0;
            let v = 2.0 * self.uniform() - 1.0;
            let s = u * u + v * v;
            if s > 0.0 && s < 1.0 {
                return u * (-2.0 * s.ln() / s).sqrt();
            }
        }
    }

    /// Exponential with the given rate.
    fn exponential(&mut self, rate: f64) -> f64 {
        -(1.0 - self.uniform()).ln() / rate
    }

    /// A normal(mean, sd) truncated to [lower, upper], by Robert's (1995)
    /// exact rejection samplers, chosen as R package msm's `rtnorm` (which
    /// irace uses) chooses them. A non-positive or non-finite `sd` gives the
    /// mean clamped to the interval.
    pub(crate) fn truncated_normal(&mut self, mean: f64, sd: f64, lower: f64, upper: f64) -> f64 {
        if sd <= 0.0 || !sd.is_finite() || !mean.is_finite() {
            return mean.clamp(lower, upper);
        }
        let a = (lower - mean) / sd;
        let b = (upper - mean) / sd;
        if a > b {
            return f64::NAN;
        }
        let two_sqrt_e = 2.0 * std::f64::consts::E.sqrt();
        let z = if (a < 0.0 && b == f64::INFINITY)
            || (a == f64::NEG_INFINITY && b > 0.0)
            || (a.is_finite()
                && b.is_finite()
                && a < 0.0
                && b > 0.0
                && b - a > (2.0 * std::f64::consts::PI).sqrt())
        {
            loop {
                let y = self.normal();
                if y >= a && y <= b {
                    break y;
                }
            }
        } else if a >= 0.0
            && b > a + two_sqrt_e / (a + (a * a + 4.0).sqrt())
                * ((a * 2.0 - a * (a * a + 4.0).sqrt()) / 4.0).exp()
        {
            let alpha = (a + (a * a + 4.0).sqrt()) / 2.0;
            loop {
                let z = self.exponential(alpha) + a;
                let u = self.uniform();
                if u <= (-(z - alpha) * (z - alpha) / 2.0).exp() && z <= b {
                    break z;
                }
            }
        } else if b <= 0.0
            && -a
                > -b + two_sqrt_e / (-b + (b * b + 4.0).sqrt())
                    * ((b * 2.0 + b * (b * b + 4.0).sqrt()) / 4.0).exp()
        {
            let alpha = (-b + (b * b + 4.0).sqrt()) / 2.0;
            loop {
                let z = self.exponential(alpha) - b;
                let u = self.uniform();
                if u <= (-(z - alpha) * (z - alpha) / 2.0).exp() && z <= -a {
                    break -z;
                }
            }
        } else {
            loop {
                let z = self.uniform_in(a, b);
                let rho = if a > 0.0 {
                    ((a * a - z * z) / 2.0).exp()
                } else if b < 0.0 {
                    ((b * b - z * z) / 2.0).exp()
                } else {
                    (-z * z / 2.0).exp()
                };
                if self.uniform() <= rho {
                    break z;
                }
            }
        };
        (z * sd + mean).clamp(lower, upper)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn truncated_normal_moments() {
        // Mean of N(0,1) truncated to [a, b] is (φ(a) − φ(b)) / (Φ(b) − Φ(a)).
        let phi = |x: f64| (-x * x / 2.0).exp() / (2.0 * std::f64::consts::PI).sqrt();
        let cdf = crate::stats::norm_cdf;
        let mut rng = Rng::new(7);
        for (a, b) in [
            (-1.0, 1.0),
            (0.5, 3.0),
            (2.0, 2.5),
            (-4.0, -3.0),
            (-0.1, 0.2),
            (-3.0, 10.0),
        ] {
            let want = (phi(a) - phi(b)) / (cdf(b) - cdf(a));
            let n = 200_000;
            let mut s = 0.0;
            for _ in 0..n {
                let x = rng.truncated_normal(0.0, 1.0, a, b);
                assert!(x >= a && x <= b);
                s += x;
            }
            let got = s / n as f64;
            assert!(
                (got - want).abs() < 0.01,
                "[{a}, {b}]: mean {got}, want {want}"
            );
        }
    }

    #[test]
    fn below_and_permutation() {
        let mut rng = Rng::new(1);
        let mut counts = [0usize; 5];
        for _ in 0..50_000 {
            counts[rng.below(5) as usize] += 1;
        }
        assert!(
            counts.iter().all(|&c| (9_000..11_000).contains(&c)),
            "{counts:?}"
        );
        let mut p = rng.permutation(10);
        p.sort();
        assert_eq!(p, (0..10).collect::<Vec<_>>());
    }
}
