//! The learner's beliefs: for each factor, the candidate hypotheses, their prior and posterior
//! weights, and the groups of hypotheses that lead to the same plan for the scenario. Pure
//! arithmetic: entropy, Bayesian updates and information gain over groups.

use crate::preference::Preference;

#[derive(Clone, Debug)]
pub struct Group {
    /// Indices into the factor's hypotheses, most probable a priori first.
    pub members: Vec<usize>,
    /// Index of the plan this group's hypotheses lead to, in the session's library.
    pub plan: usize,
}

#[derive(Clone, Debug)]
pub struct FactorBelief {
    pub label: String,
    pub hypotheses: Vec<Preference>,
    pub prior: Vec<f64>,
    pub weight: Vec<f64>,
    pub groups: Vec<Group>,
}

impl FactorBelief {
    pub fn group_mass(&self, g: &Group) -> f64 {
        g.members.iter().map(|&h| self.weight[h]).sum()
    }

    /// The most probable hypothesis of the group (its representative in plans and reports).
    pub fn representative(&self, g: &Group) -> usize {
        g.members.iter().copied().max_by(|&a, &b| self.weight[a].total_cmp(&self.weight[b])).unwrap_or(0)
    }

    pub fn map_hypothesis(&self) -> usize {
        (0..self.weight.len()).max_by(|&a, &b| self.weight[a].total_cmp(&self.weight[b])).unwrap_or(0)
    }

    /// Multiplies in the likelihood of an answer; `p_yes[h]` is P(yes | hypothesis h).
    pub fn update(&mut self, p_yes: &[f64], yes: bool) {
        for (w, &p) in self.weight.iter_mut().zip(p_yes) {
            *w *= if yes { p } else { 1.0 - p };
        }
        let total: f64 = self.weight.iter().sum();
        if total > 0.0 {
            self.weight.iter_mut().for_each(|w| *w /= total);
        } else {
            // Every hypothesis contradicted with certainty: fall back to the prior rather than
            // divide by zero (only possible with a noise-free answer model).
            self.weight.clone_from(&self.prior);
        }
    }

    /// Expected reduction of the entropy over groups from asking a question.
    pub fn information_gain(&self, p_yes: &[f64]) -> f64 {
        let mut mass = Vec::with_capacity(self.groups.len());
        let mut yes = Vec::with_capacity(self.groups.len());
        for g in &self.groups {
            mass.push(self.group_mass(g));
            yes.push(g.members.iter().map(|&h| self.weight[h] * p_yes[h]).sum::<f64>());
        }
        let p = yes.iter().sum::<f64>();
        let no: Vec<f64> = mass.iter().zip(&yes).map(|(m, y)| m - y).collect();
        entropy(&mass) - p * entropy_normalized(&yes, p) - (1.0 - p) * entropy_normalized(&no, 1.0 - p)
    }
}

fn entropy(ps: &[f64]) -> f64 {
    ps.iter().filter(|&&p| p > 0.0).map(|&p| -p * p.ln()).sum()
}

fn entropy_normalized(ps: &[f64], total: f64) -> f64 {
    if total <= 0.0 {
        return 0.0;
    }
    entropy(&ps.iter().map(|p| p / total).collect::<Vec<_>>())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn belief(weights: &[f64]) -> FactorBelief {
        FactorBelief {
            label: "t".into(),
            hypotheses: vec![Preference::new(); weights.len()],
            prior: weights.to_vec(),
            weight: weights.to_vec(),
            groups: (0..weights.len()).map(|i| Group { members: vec![i], plan: i }).collect(),
        }
    }

    #[test]
    fn a_question_that_splits_evenly_gains_one_bit() {
        let b = belief(&[0.5, 0.5]);
        let gain = b.information_gain(&[1.0, 0.0]);
        assert!((gain - std::f64::consts::LN_2).abs() < 1e-12, "{gain}");
        assert!(b.information_gain(&[0.5, 0.5]).abs() < 1e-12);
    }

    #[test]
    fn update_is_bayes_rule() {
        let mut b = belief(&[0.5, 0.5]);
        b.update(&[0.9, 0.1], true);
        assert!((b.weight[0] - 0.9).abs() < 1e-12);
        b.update(&[0.9, 0.1], false);
        assert!((b.weight[0] - 0.5).abs() < 1e-12);
    }
}
