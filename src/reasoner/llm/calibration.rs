//! Calibrating what the model says P(yes) is against the engine's exact answers. On a question
//! the engine can read, the true answer for a candidate in the rule language is known; asking the
//! model about the same candidate gives a pair (what the model said, what is true). From a case's
//! pairs a logistic map, P(true answer is yes | the model said m) = σ(a·logit m + b), is fitted
//! by maximum a posteriori with a prior at the identity (a = 1, b = 0, each with standard deviation
//! [`PRIOR_SD`]), so that two or three pairs move it only as far as they show. A model that says
//! 0.6 for yes and 0.4 for no gets a steeper map (its answers count for more than they say); one
//! whose answers are the wrong way round gets a negative slope; one that says the same whatever
//! is true gets a slope near zero (its answers count for nothing).

/// How far from the identity the prior lets a few pairs pull the map (for both a and b).
pub const PRIOR_SD: f64 = 2.0;

/// What the model says is kept this far from 0 and 1 before the logit is taken (a sampled P(yes)
/// of exactly 0 or 1 would otherwise be infinitely sure).
const EDGE: f64 = 0.01;

/// Newton steps; the objective is smooth and strictly convex, so a few suffice.
const STEPS: usize = 50;

/// A fitted map from what the model says to the probability that the true answer is yes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibration {
    pub slope: f64,
    pub offset: f64,
    /// How many pairs it was fitted on.
    pub pairs: usize,
}

fn logit(p: f64) -> f64 {
    let p = p.clamp(EDGE, 1.0 - EDGE);
    (p / (1.0 - p)).ln()
}

fn sigmoid(z: f64) -> f64 {
    1.0 / (1.0 + (-z).exp())
}

impl Calibration {
    /// The map fitted on `pairs` of (what the model said, whether the true answer is yes);
    /// `None` without pairs or when a value is not a probability.
    pub fn fit(pairs: &[(f64, bool)]) -> Option<Calibration> {
        if pairs.is_empty() || pairs.iter().any(|(m, _)| !(0.0..=1.0).contains(m)) {
            return None;
        }
        let prior = 1.0 / (PRIOR_SD * PRIOR_SD);
        let (mut a, mut b) = (1.0, 0.0);
        for _ in 0..STEPS {
            // Gradient and Hessian of the negative log posterior in (a, b).
            let (mut ga, mut gb) = (prior * (a - 1.0), prior * b);
            let (mut haa, mut hab, mut hbb) = (prior, 0.0, prior);
            for &(m, yes) in pairs {
                let z = logit(m);
                let s = sigmoid(a * z + b);
                let r = s - if yes { 1.0 } else { 0.0 };
                ga += r * z;
                gb += r;
                let w = s * (1.0 - s);
                haa += w * z * z;
                hab += w * z;
                hbb += w;
            }
            let det = haa * hbb - hab * hab;
            let (da, db) = ((hbb * ga - hab * gb) / det, (haa * gb - hab * ga) / det);
            a -= da;
            b -= db;
            if da.abs().max(db.abs()) < 1e-12 {
                break;
            }
        }
        (a.is_finite() && b.is_finite()).then_some(Calibration { slope: a, offset: b, pairs: pairs.len() })
    }

    /// The probability that the true answer is yes, given that the model said `said`.
    pub fn truth(&self, said: f64) -> f64 {
        sigmoid(self.slope * logit(said) + self.offset)
    }

    /// P(the person says yes): the true answer, said with the person's answer noise `eta`.
    pub fn likelihood(&self, said: f64, eta: f64) -> f64 {
        eta + (1.0 - 2.0 * eta) * self.truth(said)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_pairs_no_map() {
        assert_eq!(Calibration::fit(&[]), None);
        assert_eq!(Calibration::fit(&[(1.5, true)]), None);
    }

    #[test]
    fn a_timid_model_that_is_right_is_made_surer() {
        let pairs: Vec<(f64, bool)> = (0..6).flat_map(|_| [(0.6, true), (0.4, false)]).collect();
        let c = Calibration::fit(&pairs).unwrap();
        assert!(c.slope > 1.0, "{c:?}");
        assert!(c.truth(0.6) > 0.8 && c.truth(0.4) < 0.2, "{c:?}");
    }

    #[test]
    fn a_model_that_says_the_opposite_is_read_the_other_way() {
        let pairs: Vec<(f64, bool)> = (0..6).flat_map(|_| [(0.9, false), (0.1, true)]).collect();
        let c = Calibration::fit(&pairs).unwrap();
        assert!(c.slope < 0.0, "{c:?}");
        assert!(c.truth(0.9) < 0.3 && c.truth(0.1) > 0.7, "{c:?}");
    }

    #[test]
    fn a_model_that_says_the_same_whatever_is_true_counts_for_little() {
        let pairs: Vec<(f64, bool)> = (0..6).flat_map(|_| [(0.8, true), (0.8, false)]).collect();
        let c = Calibration::fit(&pairs).unwrap();
        // What it says no longer moves the answer much: 0.8 and 0.2 come out close together.
        assert!((c.truth(0.8) - c.truth(0.2)).abs() < 0.3, "{c:?}");
    }

    #[test]
    fn one_pair_moves_the_map_only_a_little() {
        let c = Calibration::fit(&[(0.7, true)]).unwrap();
        assert!((c.slope - 1.0).abs() < 0.6 && c.offset.abs() < 0.6, "{c:?}");
        assert!(c.truth(0.7) > 0.7);
    }

    #[test]
    fn the_likelihood_keeps_the_answer_noise_at_each_end() {
        let c = Calibration::fit(&(0..20).flat_map(|_| [(0.99, true), (0.01, false)]).collect::<Vec<_>>()).unwrap();
        let (yes, no) = (c.likelihood(0.99, 0.02), c.likelihood(0.01, 0.02));
        assert!(yes <= 0.98 && yes > 0.95 && (0.02..0.05).contains(&no), "{yes} {no}");
    }
}
