//! The statistical elimination tests of a race (spec §4.4), as irace 3.5's
//! `aux_friedman`, `aux2.friedman` and `aux.ttest`.
//!
//! A test sees a complete block design: `n` rows (instances, in race order)
//! by `k` columns (the alive configurations, in configuration order), all
//! costs (lower is better). It returns which columns survive.

use crate::stats;
use serde::{Deserialize, Serialize};

/// The elimination test of a race (irace's `testType`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum TestType {
    /// `F-test`: Friedman test with Conover's post-hoc comparison to the
    /// best; with two configurations, the paired Wilcoxon signed-rank test.
    #[default]
    FTest,
    /// `t-test`: paired t-tests of every configuration against the best
    /// (lowest mean), without p-value adjustment.
    TTest,
    /// `t-test-holm`: as [`TestType::TTest`] with Holm's adjustment.
    TTestHolm,
    /// `t-test-bonferroni`: as [`TestType::TTest`] with Bonferroni's adjustment.
    TTestBonferroni,
}

impl TestType {
    /// Parses irace's names (`F-test`, `friedman`, `t-test`, `t.none`,
    /// `t-test-holm`, `t.holm`, `t-test-bonferroni`, `t.bonferroni`),
    /// case-insensitively.
    pub fn from_irace_name(s: &str) -> Option<TestType> {
        match s.to_ascii_lowercase().as_str() {
            "f-test" | "friedman" => Some(TestType::FTest),
            "t-test" | "t.none" => Some(TestType::TTest),
            "t-test-holm" | "t.holm" => Some(TestType::TTestHolm),
            "t-test-bonferroni" | "t.bonferroni" => Some(TestType::TTestBonferroni),
            _ => None,
        }
    }

    /// irace's scenario name of the test (`F-test`, `t-test`, …).
    pub fn irace_name(self) -> &'static str {
        match self {
            TestType::FTest => "F-test",
            TestType::TTest => "t-test",
            TestType::TTestHolm => "t-test-holm",
            TestType::TTestBonferroni => "t-test-bonferroni",
        }
    }

    /// Whether races rank configurations by Friedman rank sums (F-test) or
    /// by mean cost (t-tests).
    pub fn ranks_by_friedman(self) -> bool {
        self == TestType::FTest
    }
}

/// The outcome of one elimination test.
#[derive(Clone, Debug, PartialEq)]
pub struct TestOutcome {
    /// For each of the `k` columns, whether it survives.
    pub alive: Vec<bool>,
    /// The p-value irace reports: Friedman's (k > 2), Wilcoxon's (k = 2,
    /// 0 when one configuration dominates the other on every row), or the
    /// smallest adjusted p-value of the t-tests. NaN when undefined.
    pub p_value: f64,
    /// Column of the best configuration according to the test.
    pub best: usize,
}

/// A complete block of costs, `n` rows by `k` columns, row-major.
#[derive(Clone, Copy, Debug)]
pub struct Block<'a> {
    data: &'a [f64],
    n: usize,
    k: usize,
}

impl<'a> Block<'a> {
    /// Wraps `data` (row-major, `n * k` values).
    ///
    /// # Panics
    /// If `data.len() != n * k`.
    pub fn new(data: &'a [f64], n: usize, k: usize) -> Self {
        assert_eq!(data.len(), n * k, "block size mismatch");
        Block { data, n, k }
    }

    /// Number of rows (instances).
    pub fn rows(&self) -> usize {
        self.n
    }

    /// Number of columns (configurations).
    pub fn cols(&self) -> usize {
        self.k
    }

    /// The cost at row `i`, column `j`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.data[i * self.k + j]
    }

    /// Column `j` as a vector.
    pub fn column(&self, j: usize) -> Vec<f64> {
        (0..self.n).map(|i| self.get(i, j)).collect()
    }
}

/// Runs the elimination test `test` on `block` at confidence level
/// `confidence` (irace's default 0.95; `alpha = 1 - confidence`).
///
/// Requires `k >= 2` and `n >= 1`.
pub fn eliminate(test: TestType, block: &Block<'_>, confidence: f64) -> TestOutcome {
    assert!(block.k >= 2, "an elimination test needs two configurations");
    let alpha = 1.0 - confidence;
    match test {
        TestType::FTest => {
            if block.k == 2 {
                wilcoxon_two(block, alpha)
            } else {
                friedman(block, alpha)
            }
        }
        TestType::TTest => ttest(block, alpha, Adjust::None),
        TestType::TTestHolm => ttest(block, alpha, Adjust::Holm),
        TestType::TTestBonferroni => ttest(block, alpha, Adjust::Bonferroni),
    }
}

/// Friedman rank sums of the columns (each row ranked with ties averaged).
pub fn friedman_rank_sums(block: &Block<'_>) -> Vec<f64> {
    let mut sums = vec![0.0; block.k];
    let mut row = vec![0.0; block.k];
    for i in 0..block.n {
        for (j, v) in row.iter_mut().enumerate() {
            *v = block.get(i, j);
        }
        for (s, r) in sums.iter_mut().zip(stats::rank_average(&row)) {
            *s += r;
        }
    }
    sums
}

/// Column means.
pub fn column_means(block: &Block<'_>) -> Vec<f64> {
    (0..block.k).map(|j| mean(&block.column(j))).collect()
}

/// Index of the first minimum (R's `which.min`).
pub(crate) fn which_min(v: &[f64]) -> usize {
    let mut best = 0;
    for (i, &x) in v.iter().enumerate() {
        if x < v[best] {
            best = i;
        }
    }
    best
}

fn friedman(block: &Block<'_>, alpha: f64) -> TestOutcome {
    let (n, k) = (block.n, block.k);
    let nf = n as f64;
    let kf = k as f64;
    let mut r_sum = vec![0.0; k];
    let mut sum_sq = 0.0; // A = Σ r_ij²
    let mut ties = 0.0; // Σ (g³ - g)
    let mut row = vec![0.0; k];
    for i in 0..n {
        for (j, v) in row.iter_mut().enumerate() {
            *v = block.get(i, j);
        }
        let ranks = stats::rank_average(&row);
        for (j, &r) in ranks.iter().enumerate() {
            r_sum[j] += r;
            sum_sq += r * r;
        }
        let mut sorted = ranks.clone();
        sorted.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let mut a = 0;
        while a < k {
            let mut b = a + 1;
            while b < k && sorted[b] == sorted[a] {
                b += 1;
            }
            let g = (b - a) as f64;
            ties += g * g * g - g;
            a = b;
        }
    }
    let center = nf * (kf + 1.0) / 2.0;
    let num: f64 = 12.0
        * r_sum
            .iter()
            .map(|r| (r - center) * (r - center))
            .sum::<f64>();
    let den = nf * kf * (kf + 1.0) - ties / (kf - 1.0);
    let statistic = num / den;
    let p_value = stats::chisq_sf(statistic, kf - 1.0);
    // order(R): ascending, ties by column order.
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&a, &b| r_sum[a].partial_cmp(&r_sum[b]).unwrap());
    let best = order[0];
    let mut alive = vec![true; k];
    if !p_value.is_nan() && p_value < alpha {
        let df = (nf - 1.0) * (kf - 1.0);
        let sum_r2: f64 = r_sum.iter().map(|r| r * r).sum();
        let t =
            stats::t_quantile(1.0 - alpha / 2.0, df) * (2.0 * (nf * sum_sq - sum_r2) / df).sqrt();
        let mut keep = vec![false; k];
        keep[best] = true;
        for &j in &order[1..] {
            if (r_sum[j] - r_sum[best]).abs() > t {
                break;
            }
            keep[j] = true;
        }
        alive = keep;
    }
    TestOutcome {
        alive,
        p_value,
        best,
    }
}

fn wilcoxon_two(block: &Block<'_>, alpha: f64) -> TestOutcome {
    let v1 = block.column(0);
    let v2 = block.column(1);
    let mut alive = vec![true, true];
    let mut p_value = 0.0;
    let first_best;
    if v1.iter().zip(&v2).all(|(a, b)| a <= b) {
        first_best = true;
        alive[1] = false;
    } else if v1.iter().zip(&v2).all(|(a, b)| b <= a) {
        first_best = false;
        alive[0] = false;
    } else {
        let d: Vec<f64> = v1.iter().zip(&v2).map(|(a, b)| a - b).collect();
        let w = stats::wilcoxon_paired(&d);
        p_value = w.p_value;
        // R: `ranks <- if (res$estimate <= 0) c(1, 2) else c(2, 1)`; NaN
        // would be an error in R, we treat it as "second is better".
        first_best = w.estimate <= 0.0;
        if p_value < alpha {
            alive[if first_best { 1 } else { 0 }] = false;
        }
    }
    TestOutcome {
        alive,
        p_value,
        best: if first_best { 0 } else { 1 },
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Adjust {
    None,
    Holm,
    Bonferroni,
}

fn mean(x: &[f64]) -> f64 {
    // R's mean(): sum/n, then one refinement pass.
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    if !m.is_finite() {
        return m;
    }
    m + x.iter().map(|v| v - m).sum::<f64>() / n
}

fn var(x: &[f64]) -> f64 {
    let n = x.len();
    if n < 2 {
        return f64::NAN;
    }
    let m = mean(x);
    x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n as f64 - 1.0)
}

/// R's `isTRUE(all.equal.numeric(target, current))` for scalars.
fn all_equal(target: f64, current: f64) -> bool {
    const TOL: f64 = 1.5e-8;
    if target.is_nan() || current.is_nan() {
        return target.is_nan() && current.is_nan();
    }
    if target == current {
        return true;
    }
    let xy = (target - current).abs();
    let xn = target.abs();
    let diff = if xn.is_finite() && xn > TOL {
        xy / xn
    } else {
        xy
    };
    diff <= TOL
}

/// Paired two-sided t-test p-value, as `t.test(x, y, paired = TRUE)`;
/// `None` where R stops with "data are essentially constant".
fn paired_t_p(x: &[f64], y: &[f64]) -> Option<f64> {
    let d: Vec<f64> = x.iter().zip(y).map(|(a, b)| a - b).collect();
    let n = d.len() as f64;
    let mx = mean(&d);
    let stderr = (var(&d) / n).sqrt();
    if stderr < 10.0 * f64::EPSILON * mx.abs() {
        return None;
    }
    let t = mx / stderr;
    Some(stats::t_two_sided_p(t, n - 1.0))
}

fn ttest(block: &Block<'_>, alpha: f64, adjust: Adjust) -> TestOutcome {
    let k = block.k;
    let cols: Vec<Vec<f64>> = (0..k).map(|j| block.column(j)).collect();
    let means: Vec<f64> = cols.iter().map(|c| mean(c)).collect();
    let best = which_min(&means);
    let mut p: Vec<f64> = means
        .iter()
        .map(|&m| if all_equal(means[best], m) { 1.0 } else { 0.0 })
        .collect();
    let var_best = var(&cols[best]);
    for j in 0..k {
        if p[j] == 1.0 {
            continue;
        }
        if var_best.min(var(&cols[j])) < 10.0 * f64::EPSILON {
            continue; // p stays 0: eliminated
        }
        if cols[best].iter().zip(&cols[j]).all(|(b, x)| b <= x) {
            continue; // dominated: eliminated
        }
        if let Some(pv) = paired_t_p(&cols[best], &cols[j]) {
            p[j] = pv;
        }
    }
    let p = match adjust {
        Adjust::None => p,
        Adjust::Bonferroni => p.iter().map(|v| (v * k as f64).min(1.0)).collect(),
        Adjust::Holm => holm(&p),
    };
    // NaN p-values never eliminate.
    let alive = p.iter().map(|&v| v >= alpha || v.is_nan()).collect();
    let p_value = p.iter().cloned().fold(f64::INFINITY, f64::min);
    TestOutcome {
        alive,
        p_value,
        best,
    }
}

/// R's `p.adjust(p, "holm")`.
fn holm(p: &[f64]) -> Vec<f64> {
    let n = p.len();
    let mut o: Vec<usize> = (0..n).collect();
    o.sort_by(|&a, &b| p[a].partial_cmp(&p[b]).unwrap());
    let mut out = vec![0.0; n];
    let mut cum: f64 = 0.0;
    for (i, &idx) in o.iter().enumerate() {
        let v = (n - i) as f64 * p[idx];
        cum = cum.max(v);
        out[idx] = cum.min(1.0);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn holm_matches_r() {
        // p.adjust(c(0.01, 0.04, 0.03, 0.5), "holm") = 0.04 0.09 0.09 0.5
        let h = holm(&[0.01, 0.04, 0.03, 0.5]);
        let want = [0.04, 0.09, 0.09, 0.5];
        for (a, b) in h.iter().zip(want) {
            assert!((a - b).abs() < 1e-15);
        }
    }

    #[test]
    fn all_equal_tolerance() {
        assert!(all_equal(1.0, 1.0 + 1e-9));
        assert!(!all_equal(1.0, 1.0 + 1e-7));
        assert!(all_equal(0.0, 1e-9));
    }
}
