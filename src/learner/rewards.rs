//! The plan library's rewards: R(plan j, hypothesis h) for every factor, and what the learner
//! derives from them (the best reward of each hypothesis, each plan's expected disadvantage).
//!
//! A factor's reward row for a plan depends only on how the plan treats that factor's
//! categories, so most plans of a large library share their rows with others. Each distinct
//! row is stored once and every sum over a row is taken once per distinct row: the expected
//! disadvantages cost the distinct rows, not the plans, and come out bit for bit as summing
//! plan by plan would. For those sums the shortfalls max_ξ R(ξ, h) − R(row, h) are also kept
//! hypothesis by hypothesis across the rows, so that all rows are summed at once (the
//! processor adds several rows in one instruction) while each row is still summed in order.

use std::collections::HashMap;

/// The rewards of every plan in the library, per factor.
#[derive(Clone, Debug, Default)]
pub struct Rewards {
    factors: Vec<FactorRewards>,
    plans: usize,
}

#[derive(Clone, Debug, Default)]
struct FactorRewards {
    /// The distinct reward rows, one value per hypothesis, in the order first seen.
    rows: Vec<Vec<f64>>,
    /// Each plan's row, an index into `rows`.
    row_of: Vec<usize>,
    /// max_j R(plan j, h) for every hypothesis h (0 with no plan).
    best: Vec<f64>,
    /// The distinct rows (indices into `rows`) by a digest of their values.
    index: HashMap<u64, Vec<usize>>,
    /// `best[h] − rows[k][h]` for `LANES` rows at a time: row k at `[k / LANES * hypotheses +
    /// h][k % LANES]` (0 past the last row), kept up to date as rows come and the best rises.
    shortfalls: Vec<[f64; LANES]>,
}

impl FactorRewards {
    /// Where `row` is among the distinct rows, adding it (and raising the best rewards) if new.
    fn add(&mut self, row: Vec<f64>) -> usize {
        let same = self.index.entry(digest(&row)).or_default();
        if let Some(k) = same.iter().copied().find(|&k| self.rows[k] == row) {
            return k;
        }
        let k = self.rows.len();
        same.push(k);
        let hypotheses = self.best.len();
        if k.is_multiple_of(LANES) {
            self.shortfalls.resize(self.shortfalls.len() + hypotheses, [0.0; LANES]);
        }
        for h in 0..hypotheses {
            if row[h] > self.best[h] {
                self.best[h] = row[h];
                // Every row's shortfall at h is measured from the new best.
                for (j, earlier) in self.rows.iter().enumerate() {
                    self.shortfalls[j / LANES * hypotheses + h][j % LANES] = self.best[h] - earlier[h];
                }
            }
            self.shortfalls[k / LANES * hypotheses + h][k % LANES] = self.best[h] - row[h];
        }
        self.rows.push(row);
        k
    }
}

/// How many rows' sums are taken side by side.
const LANES: usize = 4;

/// A cheap digest of a row's values (FNV-1a over their bits, four lanes at a time so that the
/// multiplications do not wait on each other): equal rows have equal digests.
fn digest(row: &[f64]) -> u64 {
    const PRIME: u64 = 0x0100_0000_01b3;
    let mut lanes = [0xcbf2_9ce4_8422_2325u64; 4];
    let mut chunks = row.chunks_exact(4);
    for chunk in &mut chunks {
        for (h, r) in lanes.iter_mut().zip(chunk) {
            *h = (*h ^ r.to_bits()).wrapping_mul(PRIME);
        }
    }
    let tail = chunks.remainder().iter().fold(lanes[0], |h, r| (h ^ r.to_bits()).wrapping_mul(PRIME));
    lanes[1..].iter().fold(tail, |h, &l| (h ^ l).wrapping_mul(PRIME))
}

impl Rewards {
    /// An empty library for factors with these numbers of hypotheses.
    pub fn new(hypotheses: impl IntoIterator<Item = usize>) -> Rewards {
        let factors =
            hypotheses.into_iter().map(|n| FactorRewards { best: vec![0.0; n], ..FactorRewards::default() }).collect();
        Rewards { factors, plans: 0 }
    }

    /// Adds a plan with its reward row for every factor (each as long as its factor has
    /// hypotheses).
    pub fn push(&mut self, rows: Vec<Vec<f64>>) {
        debug_assert_eq!(rows.len(), self.factors.len());
        for (f, row) in self.factors.iter_mut().zip(rows) {
            let k = f.add(row);
            f.row_of.push(k);
        }
        self.plans += 1;
    }

    /// Keeps the first `plans` plans only (taking back an answer).
    pub fn truncate(&mut self, plans: usize) {
        if plans >= self.plans {
            return;
        }
        let kept: Vec<Vec<Vec<f64>>> =
            (0..plans).map(|j| self.factors.iter().map(|f| f.rows[f.row_of[j]].clone()).collect()).collect();
        *self = Rewards::new(self.factors.iter().map(|f| f.best.len()));
        kept.into_iter().for_each(|rows| self.push(rows));
    }

    /// R(plan j, h) for every hypothesis h of factor `f`.
    pub fn row(&self, f: usize, j: usize) -> &[f64] {
        let f = &self.factors[f];
        &f.rows[f.row_of[j]]
    }

    /// max_j R(plan j, h) over the library, for every hypothesis h of factor `f`.
    pub fn best(&self, f: usize) -> &[f64] {
        &self.factors[f].best
    }

    /// Factor `f`'s part of plan j's expected disadvantage with its hypotheses weighed by
    /// `weights`: Σ_h w_h (max_ξ R(ξ, h) − R(plan j, h)).
    pub fn disadvantage(&self, f: usize, weights: &[f64], j: usize) -> f64 {
        disadvantage(weights, self.best(f), self.row(f, j))
    }

    /// Every plan's expected disadvantage, summed over the factors, each factor's hypotheses
    /// weighed by `weights[f]`.
    pub fn disadvantages(&self, weights: &[&[f64]]) -> Vec<f64> {
        let per_row: Vec<Vec<f64>> = (0..self.factors.len()).map(|f| self.row_disadvantages(f, weights[f])).collect();
        self.disadvantages_from(&per_row.iter().map(|d| &d[..]).collect::<Vec<_>>())
    }

    /// Factor `f`'s part of the expected disadvantage of each of its distinct rows, its
    /// hypotheses weighed by `weights`: what [`Rewards::disadvantages_from`] sums.
    pub fn row_disadvantages(&self, f: usize, weights: &[f64]) -> Vec<f64> {
        let f = &self.factors[f];
        let hypotheses = f.best.len();
        if hypotheses == 0 {
            return vec![-0.0; f.rows.len()];
        }
        // Row by row this is `disadvantage`: the same products added in the same order from the
        // same start, so the same bits.
        let mut sums = Vec::with_capacity(f.rows.len());
        for (b, block) in f.shortfalls.chunks_exact(hypotheses).enumerate() {
            let mut acc = [-0.0; LANES];
            for (w, d) in weights.iter().zip(block) {
                acc.iter_mut().zip(d).for_each(|(a, d)| *a += w * d);
            }
            sums.extend_from_slice(&acc[..LANES.min(f.rows.len() - b * LANES)]);
        }
        sums
    }

    /// Every plan's expected disadvantage from each factor's [`Rewards::row_disadvantages`]:
    /// a caller weighing many posteriors that share some factors' weights works those out once.
    pub fn disadvantages_from(&self, per_row: &[&[f64]]) -> Vec<f64> {
        (0..self.plans).map(|j| self.factors.iter().zip(per_row).map(|(f, d)| d[f.row_of[j]]).sum()).collect()
    }
}

fn disadvantage(weights: &[f64], best: &[f64], plan_reward: &[f64]) -> f64 {
    weights.iter().zip(best).zip(plan_reward).fold(-0.0, |s, ((w, b), r)| s + w * (b - r))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Plan by plan, as the learner summed before rows were shared.
    fn naive(rows: &[Vec<Vec<f64>>], weights: &[&[f64]]) -> Vec<f64> {
        let best: Vec<Vec<f64>> = (0..weights.len())
            .map(|f| (0..weights[f].len()).map(|h| rows.iter().map(|r| r[f][h]).fold(0.0, f64::max)).collect())
            .collect();
        rows.iter().map(|r| (0..weights.len()).map(|f| disadvantage(weights[f], &best[f], &r[f])).sum()).collect()
    }

    fn library() -> Vec<Vec<Vec<f64>>> {
        // Three plans over two factors (3 and 2 hypotheses); plans 0 and 2 share factor 0's row.
        vec![
            vec![vec![1.0, 0.5, 0.0], vec![0.25, 1.0]],
            vec![vec![0.0, 1.0, 0.75], vec![0.25, 1.0]],
            vec![vec![1.0, 0.5, 0.0], vec![1.0, 0.0]],
        ]
    }

    #[test]
    fn shared_rows_give_the_same_disadvantages_as_plan_by_plan() {
        let rows = library();
        let mut r = Rewards::new([3, 2]);
        rows.iter().for_each(|p| r.push(p.clone()));
        let weights: [&[f64]; 2] = [&[0.2, 0.3, 0.5], &[0.6, 0.4]];
        assert_eq!(r.disadvantages(&weights), naive(&rows, &weights));
        assert_eq!(r.best(0), &[1.0, 1.0, 0.75]);
        assert_eq!(r.row(0, 2), r.row(0, 0));
        assert_eq!(r.factors[0].rows.len(), 2, "plans 0 and 2 share factor 0's row");
        assert_eq!(r.disadvantage(1, weights[1], 2), disadvantage(weights[1], r.best(1), &rows[2][1]));
    }

    #[test]
    fn all_rows_at_once_are_each_row_summed_in_order() {
        // Irregular values, more hypotheses than a processor lane holds, rows added after sums.
        let mut rng = crate::rng::Rng::new(7);
        let mut r = Rewards::new([37]);
        let weights: Vec<f64> = (0..37).map(|_| rng.unit()).collect();
        for round in 0..3 {
            for _ in 0..5 {
                r.push(vec![(0..37).map(|_| (rng.unit() * 7.0).floor() / 7.0).collect()]);
            }
            let at_once = r.row_disadvantages(0, &weights);
            assert_eq!(at_once.len(), r.factors[0].rows.len(), "round {round}");
            for (k, row) in r.factors[0].rows.iter().enumerate() {
                assert_eq!(at_once[k].to_bits(), disadvantage(&weights, r.best(0), row).to_bits(), "row {k}");
            }
        }
    }

    #[test]
    fn truncating_returns_to_the_library_before() {
        let rows = library();
        let mut r = Rewards::new([3, 2]);
        rows.iter().for_each(|p| r.push(p.clone()));
        r.truncate(1);
        let weights: [&[f64]; 2] = [&[0.2, 0.3, 0.5], &[0.6, 0.4]];
        assert_eq!(r.disadvantages(&weights), naive(&rows[..1], &weights));
        assert_eq!(r.best(1), &[0.25, 1.0]);
        r.truncate(5);
        assert_eq!(r.disadvantages(&weights).len(), 1);
    }
}
