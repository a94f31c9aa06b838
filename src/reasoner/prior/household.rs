//! The household prior: what holds in homes in general, and nothing of the benchmark's design.
//! Each category's rule kind is drawn from propensities π that the household's categories share
//! (a household that keeps one thing "wherever there is room" is likelier to keep another that
//! way too), with π ~ Dirichlet(α·m) unknown and integrated out. Within a kind every rule is
//! equally likely. Any number of categories may follow special rules, of any mix of kinds.
//!
//! Integrated over π, the kinds of n categories follow the Dirichlet-multinomial (Pólya urn):
//! P(k_1..k_n) = Π_i (α m_{k_i} + #{j < i : k_j = k_i}) / (α + i − 1). It is written exactly as
//! one mixture component per assignment of kinds to categories, each component holding every
//! category's rules of its assigned kind; an answer that confirms one category's kind then
//! raises that kind for the others through the components' weights.

use serde::Deserialize;

use super::push_normalized;
use crate::preference::{Rule, RuleKind};
use crate::reasoner::Component;

/// Most assignments of kinds to categories the prior mixes exactly (the paper's five categories
/// have at most 6⁵ = 7,776).
pub const MAX_COMPONENTS: usize = 20_000;

#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Household {
    /// α: how strongly a household's categories share kinds (small: strongly; large: the
    /// kinds of different categories are nearly independent draws from `m`).
    pub concentration: f64,
    /// m: the base frequency of each kind across households (normalized when read).
    pub specific: f64,
    pub general: f64,
    pub together: f64,
    pub next_to: f64,
    pub except: f64,
    pub if_space: f64,
}

impl Household {
    /// m_k, normalized.
    pub fn base(&self, k: RuleKind) -> f64 {
        let weights = self.weights();
        let total: f64 = weights.iter().sum();
        weights[kind_index(k)] / total
    }

    fn weights(&self) -> [f64; 6] {
        [self.specific, self.general, self.together, self.next_to, self.except, self.if_space]
    }

    pub fn check(&self) -> Result<(), String> {
        if !(self.concentration.is_finite() && self.concentration > 0.0) {
            return Err("household: concentration must be a positive number".into());
        }
        let weights = self.weights();
        if weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) || weights.iter().sum::<f64>() <= 0.0 {
            return Err("household: the kind weights must be non-negative numbers, not all zero".into());
        }
        Ok(())
    }

    /// The mixture components for the categories' `rows` (each rule's weight m_k/#rules of its
    /// kind times its evidence). A component's weight is P(kinds) times, per category, the
    /// evidence its kind's rules gather; kinds without a consistent rule are skipped.
    pub fn components(&self, rows: &[Vec<(Rule, f64)>]) -> Vec<Component> {
        // One component per assignment of kinds: with many categories that can be millions.
        // Past the cap the categories' kinds are taken as independent (the urn's α → ∞ limit:
        // no component, each category keeps its own prior), and the log says so.
        let assignments: f64 = rows
            .iter()
            .map(|row| {
                RuleKind::ALL.iter().filter(|&&k| row.iter().any(|(r, w)| r.kind() == k && *w > 0.0)).count() as f64
            })
            .product();
        if assignments > MAX_COMPONENTS as f64 {
            tracing::warn!(
                assignments,
                cap = MAX_COMPONENTS,
                "household prior: too many assignments of kinds to categories to mix exactly; kinds taken as independent"
            );
            return Vec::new();
        }
        let kinds: Vec<Vec<KindRow>> = rows
            .iter()
            .map(|row| {
                RuleKind::ALL
                    .iter()
                    .filter_map(|&k| {
                        let m = self.base(k);
                        let weights: Vec<f64> =
                            row.iter().map(|(r, w)| if r.kind() == k && m > 0.0 { w / m } else { 0.0 }).collect();
                        weights.iter().any(|w| *w > 0.0).then_some(KindRow { kind: kind_index(k), weights })
                    })
                    .collect()
            })
            .collect();
        let mut urn =
            Urn { household: self, kinds: &kinds, counts: [0; 6], chosen: vec![0; rows.len()], out: Vec::new() };
        urn.walk(0, 1.0);
        urn.out
    }
}

/// One category's rules of one kind, weighted.
struct KindRow {
    kind: usize,
    weights: Vec<f64>,
}

/// Enumerates the assignments of kinds to categories, weighing each by the Pólya urn.
struct Urn<'a> {
    household: &'a Household,
    kinds: &'a [Vec<KindRow>],
    counts: [usize; 6],
    chosen: Vec<usize>,
    out: Vec<Component>,
}

impl Urn<'_> {
    fn walk(&mut self, category: usize, weight: f64) {
        if category == self.kinds.len() {
            let rows = self.chosen.iter().enumerate().map(|(c, &j)| self.kinds[c][j].weights.clone()).collect();
            push_normalized(&mut self.out, weight, rows);
            return;
        }
        let alpha = self.household.concentration;
        for j in 0..self.kinds[category].len() {
            let k = self.kinds[category][j].kind;
            let p = (alpha * self.household.base(RuleKind::ALL[k]) + self.counts[k] as f64) / (alpha + category as f64);
            self.counts[k] += 1;
            self.chosen[category] = j;
            self.walk(category + 1, weight * p);
            self.counts[k] -= 1;
        }
    }
}

fn kind_index(k: RuleKind) -> usize {
    RuleKind::ALL.iter().position(|x| *x == k).unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::testing::*;

    fn household(alpha: f64) -> Household {
        Household {
            concentration: alpha,
            specific: 0.6,
            general: 0.4,
            together: 0.0,
            next_to: 0.0,
            except: 0.0,
            if_space: 0.0,
        }
    }

    /// With two kinds and no evidence, the components' weights are the Dirichlet-multinomial:
    /// P(both general) = m_g (α m_g + 1) / (α + 1), more than m_g² (kinds are shared).
    #[test]
    fn components_follow_the_polya_urn() {
        let h = household(2.0);
        let s = Rule::Specific(TOP_LEFT);
        let g = Rule::General(TOP_SHELF);
        let row = vec![(s, 0.6), (g, 0.4)];
        let comps = h.components(&[row.clone(), row]);
        assert_eq!(comps.len(), 4);
        let total: f64 = comps.iter().map(|c| c.weight).sum();
        let both_general =
            comps.iter().filter(|c| c.factor_weights.iter().all(|w| w[1] == 1.0)).map(|c| c.weight).sum::<f64>()
                / total;
        let expected = 0.4 * (2.0 * 0.4 + 1.0) / 3.0;
        assert!((both_general - expected).abs() < 1e-12, "{both_general} vs {expected}");
        assert!(both_general > 0.4 * 0.4);
    }

    /// A kind without a consistent rule for a category gets no component.
    #[test]
    fn kinds_the_evidence_rules_out_get_no_component() {
        let h = household(2.0);
        let s = Rule::Specific(TOP_LEFT);
        let comps = h.components(&[vec![(s, 1.0)], vec![(s, 0.5), (Rule::General(TOP_SHELF), 0.5)]]);
        assert_eq!(comps.len(), 2);
    }

    #[test]
    fn check_names_what_is_wrong() {
        assert!(household(0.0).check().unwrap_err().contains("concentration"));
        let mut h = household(1.0);
        h.general = f64::NAN;
        assert!(h.check().unwrap_err().contains("kind weights"));
    }
}
