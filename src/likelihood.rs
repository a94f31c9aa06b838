//! One question's P(yes | h) for each hypothesis of a factor, stored sparsely: the value most
//! hypotheses share and the few that differ from it. A reasoner answers with it and the learner
//! keeps one per question, so a session's memory and a gain's cost grow with the hypotheses a
//! question tells apart, not with every hypothesis (thousands on a large fridge).

#[derive(Clone, Debug, PartialEq)]
pub struct Likelihood {
    len: usize,
    common: f64,
    /// (hypothesis, P(yes | it)) for each hypothesis whose value is not `common`, in order.
    differing: Vec<(usize, f64)>,
}

impl Likelihood {
    /// From one value per hypothesis. The common value is the first one if at least half the
    /// hypotheses share it, else the first other value: a baseline, not necessarily the mode.
    pub fn new(values: &[f64]) -> Likelihood {
        let first = values.first().copied().unwrap_or(0.5);
        let same = values.iter().filter(|&&p| p == first).count();
        let common = if 2 * same >= values.len() {
            first
        } else {
            values.iter().copied().find(|&p| p != first).unwrap_or(first)
        };
        let differing = values.iter().copied().enumerate().filter(|&(_, p)| p != common).collect();
        Likelihood { len: values.len(), common, differing }
    }

    /// [`Likelihood::new`] of `len` values, every one `default` but for `exceptions` (each
    /// hypothesis at most once, in order), without writing out the values when the default is
    /// the common one.
    pub fn with_default(len: usize, default: f64, mut exceptions: Vec<(usize, f64)>) -> Likelihood {
        exceptions.retain(|e| e.1 != default);
        let starts_with_default = exceptions.first().is_none_or(|e| e.0 > 0);
        if len > 0 && starts_with_default && 2 * (len - exceptions.len()) >= len {
            return Likelihood { len, common: default, differing: exceptions };
        }
        let mut values = vec![default; len];
        for (h, p) in exceptions {
            values[h] = p;
        }
        Likelihood::new(&values)
    }

    /// How many hypotheses it speaks for.
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The value every hypothesis not in `differing` has.
    pub fn common(&self) -> f64 {
        self.common
    }

    /// The hypotheses whose value is not the common one, with their values, in order.
    pub fn differing(&self) -> &[(usize, f64)] {
        &self.differing
    }

    /// Every distinct value it holds (the common one first), for checking a reasoner's answer.
    pub fn values(&self) -> impl Iterator<Item = f64> + '_ {
        std::iter::once(self.common)
            .filter(|_| self.len > self.differing.len())
            .chain(self.differing.iter().map(|d| d.1))
    }

    /// P(yes | h).
    pub fn get(&self, h: usize) -> f64 {
        match self.differing.binary_search_by_key(&h, |d| d.0) {
            Ok(i) => self.differing[i].1,
            Err(_) => self.common,
        }
    }

    /// Every hypothesis's value, in order.
    pub fn iter(&self) -> impl Iterator<Item = f64> + '_ {
        let mut next = self.differing.iter().peekable();
        (0..self.len).map(move |h| match next.next_if(|d| d.0 == h) {
            Some(d) => d.1,
            None => self.common,
        })
    }

    /// Σ_h weights[h] · P(yes | h) for weights that sum to one: the chance of a yes. It costs
    /// the hypotheses that differ from the common value, not all of them.
    pub fn expected(&self, weights: &[f64]) -> f64 {
        self.common
            + self.differing.iter().map(|&(h, p)| weights.get(h).map_or(0.0, |w| w * (p - self.common))).sum::<f64>()
    }

    /// Every hypothesis's value, in order, as one vector.
    pub fn dense(&self) -> Vec<f64> {
        self.iter().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_reads_back_every_value_it_was_given() {
        for values in [vec![], vec![0.3], vec![0.9, 0.1, 0.1, 0.1], vec![0.1, 0.9, 0.5, 0.9, 0.9], vec![0.2, 0.4, 0.6]]
        {
            let l = Likelihood::new(&values);
            assert_eq!(l.dense(), values);
            assert_eq!(l.len(), values.len());
            assert!((0..values.len()).all(|h| l.get(h) == values[h]));
            assert!(l.differing().iter().all(|&(h, p)| values[h] == p && p != l.common()));
            let mut distinct: Vec<f64> = l.values().collect();
            distinct.sort_by(f64::total_cmp);
            distinct.dedup();
            let mut expected = values.clone();
            expected.sort_by(f64::total_cmp);
            expected.dedup();
            assert_eq!(distinct, expected);
        }
    }

    #[test]
    fn the_common_value_is_the_first_when_half_share_it_else_the_first_other() {
        assert_eq!(Likelihood::new(&[0.9, 0.1, 0.9, 0.1]).common(), 0.9);
        assert_eq!(Likelihood::new(&[0.9, 0.1, 0.1]).common(), 0.1);
        assert_eq!(Likelihood::new(&[0.9, 0.1, 0.1]).differing(), &[(0, 0.9)]);
    }

    /// Every way the default can fall: common, not common, first or not, exceptions equal
    /// to it; the result is the one `new` gives for the written-out values.
    #[test]
    fn a_default_and_its_exceptions_are_the_values_they_describe() {
        type Case = (usize, f64, &'static [(usize, f64)]);
        let cases: &[Case] = &[
            (0, 0.1, &[]),
            (3, 0.1, &[]),
            (4, 0.1, &[(2, 0.9)]),
            (4, 0.1, &[(0, 0.9)]),
            (4, 0.1, &[(0, 0.9), (3, 0.9), (1, 0.9)]),
            (3, 0.1, &[(1, 0.9), (2, 0.5)]),
            (4, 0.1, &[(1, 0.1), (2, 0.5)]),
            (2, 0.1, &[(0, 0.9), (1, 0.9)]),
        ];
        for &(len, default, exceptions) in cases {
            let mut sorted = exceptions.to_vec();
            sorted.sort_by_key(|e| e.0);
            let mut values = vec![default; len];
            for &(h, p) in &sorted {
                values[h] = p;
            }
            assert_eq!(Likelihood::with_default(len, default, sorted), Likelihood::new(&values), "{values:?}");
        }
    }

    #[test]
    fn the_chance_of_a_yes_weighs_every_hypothesis() {
        let values = [0.98, 0.02, 0.02, 0.5, 0.02];
        let weights = [0.1, 0.2, 0.3, 0.25, 0.15];
        let direct: f64 = values.iter().zip(weights).map(|(p, w)| p * w).sum();
        assert!((Likelihood::new(&values).expected(&weights) - direct).abs() < 1e-12);
    }

    #[test]
    fn a_nan_is_never_common_and_so_always_checked() {
        let l = Likelihood::new(&[0.5, f64::NAN, 0.5]);
        assert!(l.values().any(f64::is_nan));
    }
}
