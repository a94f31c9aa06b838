//! The plan library's rewards: R(plan j, hypothesis h) for every factor, and what the learner
//! derives from them (the best reward of each hypothesis, each plan's expected disadvantage).
//!
//! A factor's reward row for a plan depends only on how the plan treats that factor's
//! categories, so most plans of a large library share their rows with others. Each distinct
//! row is stored once and every sum over a row is taken once per distinct row: the expected
//! disadvantages cost the distinct rows, not the plans, and come out bit for bit as summing
//! plan by plan would.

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
}

/// A cheap digest of a row's values (FNV-1a over their bits): equal rows have equal digests.
fn digest(row: &[f64]) -> u64 {
    row.iter().fold(0xcbf2_9ce4_8422_2325, |h, r| (h ^ r.to_bits()).wrapping_mul(0x0100_0000_01b3))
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
            f.best.iter_mut().zip(&row).for_each(|(b, r)| *b = b.max(*r));
            let same = f.index.entry(digest(&row)).or_default();
            let k = match same.iter().copied().find(|&k| f.rows[k] == row) {
                Some(k) => k,
                None => {
                    same.push(f.rows.len());
                    f.rows.push(row);
                    f.rows.len() - 1
                }
            };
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
        f.rows.iter().map(|row| disadvantage(weights, &f.best, row)).collect()
    }

    /// Every plan's expected disadvantage from each factor's [`Rewards::row_disadvantages`]:
    /// a caller weighing many posteriors that share some factors' weights works those out once.
    pub fn disadvantages_from(&self, per_row: &[&[f64]]) -> Vec<f64> {
        (0..self.plans).map(|j| self.factors.iter().zip(per_row).map(|(f, d)| d[f.row_of[j]]).sum()).collect()
    }
}

fn disadvantage(weights: &[f64], best: &[f64], plan_reward: &[f64]) -> f64 {
    weights.iter().zip(best).zip(plan_reward).map(|((w, b), r)| w * (b - r)).sum()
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
