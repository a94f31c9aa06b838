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

}

/// The posterior as a mixture of factorized components: P(θ) = Σ_m π_m Π_f w[m][f](θ_f).
/// One component is an ordinary factorized belief; several let a reasoner state joint
/// knowledge ("at least one of these categories has a special rule") exactly, and let an
/// answer about one category move belief about the others (explaining away).
#[derive(Clone, Debug, PartialEq)]
pub struct Mixture {
    pub pi: Vec<f64>,
    /// `w[m][f][h]`: component m's weight on hypothesis h of factor f (each row sums to 1).
    pub w: Vec<Vec<Vec<f64>>>,
}

impl Mixture {
    /// P(hypothesis h of factor f), summed over components.
    pub fn marginal(&self, f: usize) -> Vec<f64> {
        let mut out = vec![0.0; self.w[0][f].len()];
        for (pi, comp) in self.pi.iter().zip(&self.w) {
            for (o, w) in out.iter_mut().zip(&comp[f]) {
                *o += pi * w;
            }
        }
        out
    }

    /// Bayes' rule for an answer to a question about factor f; `p_yes[h]` = P(yes | h).
    pub fn update(&mut self, f: usize, p_yes: &[f64], yes: bool) {
        let like = |p: f64| if yes { p } else { 1.0 - p };
        let mut evidence = Vec::with_capacity(self.pi.len());
        for comp in &mut self.w {
            let row = &mut comp[f];
            let l: f64 = row.iter().zip(p_yes).map(|(w, &p)| w * like(p)).sum();
            if l > 0.0 {
                row.iter_mut().zip(p_yes).for_each(|(w, &p)| *w *= like(p) / l);
            }
            evidence.push(l);
        }
        let total: f64 = self.pi.iter().zip(&evidence).map(|(p, l)| p * l).sum();
        if total > 0.0 {
            self.pi.iter_mut().zip(&evidence).for_each(|(p, l)| *p *= l / total);
        }
    }

    /// Group masses per component: `[m][f][g]`.
    pub fn group_masses(&self, factors: &[FactorBelief]) -> Vec<Vec<Vec<f64>>> {
        self.w
            .iter()
            .map(|comp| {
                factors
                    .iter()
                    .zip(comp)
                    .map(|(fb, row)| fb.groups.iter().map(|g| g.members.iter().map(|&h| row[h]).sum()).collect())
                    .collect()
            })
            .collect()
    }

    /// Expected reduction of Σ_f H(groups of f) from asking a question about factor `f`.
    /// `masses` is `group_masses(factors)`, computed once per choice.
    pub fn information_gain(&self, factors: &[FactorBelief], masses: &[Vec<Vec<f64>>], f: usize, p_yes: &[f64]) -> f64 {
        let total_entropy = |pi: &[f64], own: &[f64]| -> f64 {
            (0..factors.len())
                .map(|g| {
                    if g == f {
                        entropy(own)
                    } else {
                        let n = masses[0][g].len();
                        let m: Vec<f64> = (0..n).map(|k| pi.iter().zip(masses).map(|(p, c)| p * c[g][k]).sum()).collect();
                        entropy(&m)
                    }
                })
                .sum()
        };
        let own_now: Vec<f64> = (0..factors[f].groups.len()).map(|k| self.pi.iter().zip(masses).map(|(p, c)| p * c[f][k]).sum()).collect();
        let before = total_entropy(&self.pi, &own_now);
        let mut after = 0.0;
        for yes in [true, false] {
            let like = |p: f64| if yes { p } else { 1.0 - p };
            let mut pi = Vec::with_capacity(self.pi.len());
            let mut own = vec![0.0; factors[f].groups.len()];
            for (m, comp) in self.w.iter().enumerate() {
                let mut l = 0.0;
                for (k, g) in factors[f].groups.iter().enumerate() {
                    let part: f64 = g.members.iter().map(|&h| comp[f][h] * like(p_yes[h])).sum();
                    own[k] += self.pi[m] * part;
                    l += part;
                }
                pi.push(self.pi[m] * l);
            }
            let p_answer: f64 = pi.iter().sum();
            if p_answer <= 0.0 {
                continue;
            }
            pi.iter_mut().for_each(|p| *p /= p_answer);
            own.iter_mut().for_each(|o| *o /= p_answer);
            after += p_answer * total_entropy(&pi, &own);
        }
        before - after
    }
}

fn entropy(ps: &[f64]) -> f64 {
    ps.iter().filter(|&&p| p > 0.0).map(|&p| -p * p.ln()).sum()
}


#[cfg(test)]
mod tests {
    use super::*;

    fn factor(n: usize) -> FactorBelief {
        FactorBelief {
            label: "t".into(),
            hypotheses: vec![Preference::new(); n],
            prior: vec![1.0 / n as f64; n],
            weight: vec![1.0 / n as f64; n],
            groups: (0..n).map(|i| Group { members: vec![i], plan: i }).collect(),
        }
    }

    #[test]
    fn a_question_that_splits_evenly_gains_one_bit() {
        let factors = vec![factor(2)];
        let m = Mixture { pi: vec![1.0], w: vec![vec![vec![0.5, 0.5]]] };
        let masses = m.group_masses(&factors);
        let gain = m.information_gain(&factors, &masses, 0, &[1.0, 0.0]);
        assert!((gain - std::f64::consts::LN_2).abs() < 1e-12, "{gain}");
        assert!(m.information_gain(&factors, &masses, 0, &[0.5, 0.5]).abs() < 1e-12);
    }

    #[test]
    fn update_is_bayes_rule() {
        let mut m = Mixture { pi: vec![1.0], w: vec![vec![vec![0.5, 0.5]]] };
        m.update(0, &[0.9, 0.1], true);
        assert!((m.marginal(0)[0] - 0.9).abs() < 1e-12);
        m.update(0, &[0.9, 0.1], false);
        assert!((m.marginal(0)[0] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn an_answer_about_one_factor_explains_away_the_other() {
        // "At least one of A, B is special (h = 1)": components A special, or A plain and B special.
        let factors = vec![factor(2), factor(2)];
        let mut m = Mixture {
            pi: vec![0.5, 0.5],
            w: vec![vec![vec![0.0, 1.0], vec![0.5, 0.5]], vec![vec![1.0, 0.0], vec![0.0, 1.0]]],
        };
        let before = m.marginal(1)[1];
        let masses = m.group_masses(&factors);
        assert!(m.information_gain(&factors, &masses, 0, &[0.0, 1.0]) > 0.0);
        m.update(0, &[0.0, 1.0], false); // A is not special…
        assert!(m.marginal(1)[1] > before); // …so B must be.
        assert!((m.marginal(1)[1] - 1.0).abs() < 1e-12);
    }
}
