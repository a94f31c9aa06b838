//! The learner's beliefs: for each factor, the candidate hypotheses, their prior and posterior
//! weights, and the groups of hypotheses that lead to the same plan for the scenario. Pure
//! arithmetic: entropy, Bayesian updates and information gain over groups.

use std::collections::HashMap;

use crate::joined::Join;
pub use crate::likelihood::Likelihood;
use crate::reasoner::Candidate;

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
    pub hypotheses: Vec<Candidate>,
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
        first_max(g.members.iter().copied(), &self.weight)
    }

    pub fn map_hypothesis(&self) -> usize {
        first_max(0..self.weight.len(), &self.weight)
    }
}

/// The index with the greatest weight; among tied maxima, the first. Every "most probable"
/// choice breaks ties this way, so the MAP hypothesis, a group's representative and the order
/// groups are built in agree.
pub fn first_max(indices: impl Iterator<Item = usize>, weight: &[f64]) -> usize {
    indices
        .fold(None, |best: Option<usize>, i| match best {
            Some(b) if weight[b] >= weight[i] => Some(b),
            _ => Some(i),
        })
        .unwrap_or(0)
}

/// A row weighed by a part's P(yes) and by 1 − P(yes): each normalized, with its mass.
type Weighed = [(Vec<f64>, f64); 2];

/// The posterior as a mixture of factorized components: P(θ) = Σ_m π_m Π_f w[m][f](θ_f).
/// One component is an ordinary factorized belief; several let a reasoner state joint
/// knowledge ("at least one of these categories has a special rule") exactly, and let an
/// answer about one category move belief about the others (explaining away).
///
/// Components share rows: many hold the same weights for a factor (all the household
/// components that give a category the same kind), so each factor's distinct rows are stored
/// once, and an answer updates each distinct row once, whatever the number of components.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mixture {
    pub pi: Vec<f64>,
    /// `rows[f][c][h]`: factor f's distinct row c, a weight per hypothesis h (each sums to 1).
    rows: Vec<Vec<Vec<f64>>>,
    /// `class[m][f]`: which of factor f's rows component m holds.
    class: Vec<Vec<usize>>,
}

impl Mixture {
    /// A mixture from component weights and, per component, a row per factor; equal rows are
    /// stored once.
    pub fn new(pi: Vec<f64>, w: Vec<Vec<Vec<f64>>>) -> Mixture {
        let factors = w.first().map_or(0, Vec::len);
        let mut rows: Vec<Vec<Vec<f64>>> = vec![Vec::new(); factors];
        let mut seen: Vec<HashMap<Vec<u64>, usize>> = vec![HashMap::new(); factors];
        let class = w
            .into_iter()
            .map(|comp| {
                comp.into_iter()
                    .enumerate()
                    .map(|(f, row)| {
                        let key: Vec<u64> = row.iter().map(|x| x.to_bits()).collect();
                        *seen[f].entry(key).or_insert_with(|| {
                            rows[f].push(row);
                            rows[f].len() - 1
                        })
                    })
                    .collect()
            })
            .collect();
        Mixture { pi, rows, class }
    }

    /// Component m's weights for factor f.
    pub fn row(&self, m: usize, f: usize) -> &[f64] {
        &self.rows[f][self.class[m][f]]
    }

    /// The total component weight holding each of factor f's rows.
    fn row_weight(&self, f: usize) -> Vec<f64> {
        let mut weight = vec![0.0; self.rows[f].len()];
        for (p, classes) in self.pi.iter().zip(&self.class) {
            weight[classes[f]] += p;
        }
        weight
    }

    /// P(hypothesis h of factor f), summed over components.
    pub fn marginal(&self, f: usize) -> Vec<f64> {
        let mut out = vec![0.0; self.rows[f].first().map_or(0, Vec::len)];
        for (w, row) in self.row_weight(f).iter().zip(&self.rows[f]) {
            for (o, x) in out.iter_mut().zip(row) {
                *o += w * x;
            }
        }
        out
    }

    /// Bayes' rule for an answer to a question about factor f; `p_yes[h]` = P(yes | h).
    pub fn update(&mut self, f: usize, p_yes: &[f64], yes: bool) {
        let like = |p: f64| if yes { p } else { 1.0 - p };
        let evidence: Vec<f64> = self.rows[f]
            .iter_mut()
            .map(|row| {
                let l: f64 = row.iter().zip(p_yes).map(|(w, &p)| w * like(p)).sum();
                if l > 0.0 {
                    row.iter_mut().zip(p_yes).for_each(|(w, &p)| *w *= like(p) / l);
                }
                l
            })
            .collect();
        let total: f64 = self.pi.iter().zip(&self.class).map(|(p, c)| p * evidence[c[f]]).sum();
        if total > 0.0 {
            self.pi.iter_mut().zip(&self.class).for_each(|(p, c)| *p *= evidence[c[f]] / total);
        }
    }

    /// Bayes' rule for an answer to a question about several factors at once, yes only if every
    /// part is: P(yes | θ) = Π_i p_i(θ_{f_i}), one `(f_i, p_i)` per part. A yes is each part's
    /// yes in turn. A no is "part j is the first to fail" for some j, so each component splits
    /// into one per part: rows before j weighed by p, row j by 1 − p, the rest unchanged.
    pub fn update_all(&mut self, parts: &[(usize, &[f64])], yes: bool) {
        self.update_joined(parts, yes);
    }

    /// Bayes' rule for a joined question (`crate::joined`): "all of these" as `update_all`; "at
    /// least one of these" is "not all of their negations".
    pub fn update_joined_as(&mut self, mode: Join, parts: &[(usize, &[f64])], yes: bool) {
        match mode {
            Join::All => self.update_joined(parts, yes),
            Join::Any => {
                let negated = negations(parts);
                self.update_joined(&borrowed(&negated), !yes);
            }
        }
    }

    fn update_joined(&mut self, parts: &[(usize, &[f64])], yes: bool) {
        if yes || parts.len() < 2 {
            parts.iter().for_each(|(f, p)| self.update(*f, p, yes));
            return;
        }
        // For each part, each row of its factor weighed by p (index 0) and by 1 − p (index 1):
        // the weighed row, normalized, and its mass.
        let weighed: Vec<Vec<Weighed>> = parts
            .iter()
            .map(|(f, p)| {
                self.rows[*f]
                    .iter()
                    .map(|row| {
                        let side = |yes: bool| {
                            let w: Vec<f64> =
                                row.iter().zip(p.iter()).map(|(w, &q)| w * if yes { q } else { 1.0 - q }).collect();
                            let mass: f64 = w.iter().sum();
                            let w = if mass > 0.0 { w.iter().map(|x| x / mass).collect() } else { w };
                            (w, mass)
                        };
                        [side(true), side(false)]
                    })
                    .collect()
            })
            .collect();
        // New rows are appended per (part, side, old row), so they are shared as before.
        let mut new_class: Vec<Vec<[usize; 2]>> = Vec::with_capacity(parts.len());
        for (i, (f, _)) in parts.iter().enumerate() {
            let mut classes = Vec::with_capacity(weighed[i].len());
            for pair in &weighed[i] {
                let mut c = [0; 2];
                for (side, (row, _)) in pair.iter().enumerate() {
                    self.rows[*f].push(row.clone());
                    c[side] = self.rows[*f].len() - 1;
                }
                classes.push(c);
            }
            new_class.push(classes);
        }
        let (mut pi, mut class) = (Vec::new(), Vec::new());
        for (m, classes) in self.class.iter().enumerate() {
            for j in 0..parts.len() {
                let mut weight = self.pi[m];
                let mut row_of = classes.clone();
                for (i, (f, _)) in parts.iter().enumerate().take(j + 1) {
                    let side = usize::from(i == j);
                    let old = classes[*f];
                    weight *= weighed[i][old][side].1;
                    row_of[*f] = new_class[i][old][side];
                }
                if weight > 0.0 {
                    pi.push(weight);
                    class.push(row_of);
                }
            }
        }
        let total: f64 = pi.iter().sum();
        if total > 0.0 {
            pi.iter_mut().for_each(|p| *p /= total);
            // Branches that carry nothing could never change a decision.
            let keep: Vec<bool> = pi.iter().map(|p| *p > 1e-12).collect();
            self.pi = pi.into_iter().zip(&keep).filter(|(_, k)| **k).map(|(p, _)| p).collect();
            self.class = class.into_iter().zip(&keep).filter(|(_, k)| **k).map(|(c, _)| c).collect();
        }
    }

    /// P(yes) for a joined question.
    pub fn p_yes_joined(&self, mode: Join, parts: &[(usize, &[f64])]) -> f64 {
        match mode {
            Join::All => self.p_yes_all(parts),
            Join::Any => {
                let negated = negations(parts);
                1.0 - self.p_yes_all(&borrowed(&negated))
            }
        }
    }

    /// P(yes) for a question about several factors (see `update_all`).
    pub fn p_yes_all(&self, parts: &[(usize, &[f64])]) -> f64 {
        let masses: Vec<Vec<f64>> = parts
            .iter()
            .map(|(f, p)| self.rows[*f].iter().map(|row| row.iter().zip(p.iter()).map(|(w, q)| w * q).sum()).collect())
            .collect();
        self.pi
            .iter()
            .zip(&self.class)
            .map(|(pi, c)| pi * parts.iter().enumerate().map(|(i, (f, _))| masses[i][c[*f]]).product::<f64>())
            .sum()
    }

    /// Every factor's marginal (`marginal`).
    pub fn marginals(&self) -> Vec<Vec<f64>> {
        (0..self.rows.len()).map(|f| self.marginal(f)).collect()
    }

    /// Σ_f H(groups of f): the uncertainty the questions are chosen to reduce.
    pub fn group_entropy(&self, factors: &[FactorBelief]) -> f64 {
        groups_entropy(factors, &self.marginals())
    }

    /// The expected reduction of Σ_f H(groups of f) from a question about several factors.
    pub fn information_gain_all(&self, factors: &[FactorBelief], mode: Join, parts: &[(usize, &[f64])]) -> f64 {
        self.information_gain_joined(factors, &self.marginals(), mode, parts)
    }

    /// `information_gain_all` given every factor's marginal now (`marginals`), which a caller
    /// scoring many joined questions computes once.
    pub fn information_gain_joined(
        &self,
        factors: &[FactorBelief],
        now: &[Vec<f64>],
        mode: Join,
        parts: &[(usize, &[f64])],
    ) -> f64 {
        let entropy_now = groups_entropy(factors, now);
        let (p_yes, [given_yes, given_no]) = self.answer_marginals(now, mode, parts);
        let mut expected = 0.0;
        if p_yes > 0.0 {
            expected += p_yes * groups_entropy(factors, &given_yes);
        }
        if p_yes < 1.0 {
            expected += (1.0 - p_yes) * groups_entropy(factors, &given_no);
        }
        entropy_now - expected
    }

    /// For a question about `parts` (one part: a single question), given every factor's
    /// marginal now (`marginals`): P(yes), and every factor's marginal after a yes and after a
    /// no. Computed from the distinct rows without updating a copy of the mixture, except when
    /// two parts ask about one factor: then by updating a copy for each answer (the definition).
    pub fn answer_marginals(
        &self,
        now: &[Vec<f64>],
        mode: Join,
        parts: &[(usize, &[f64])],
    ) -> (f64, [Vec<Vec<f64>>; 2]) {
        let distinct = parts.iter().enumerate().all(|(i, (f, _))| parts[..i].iter().all(|(g, _)| g != f));
        if !distinct {
            let after = |yes: bool| {
                let mut copy = self.clone();
                copy.update_joined_as(mode, parts, yes);
                copy.marginals()
            };
            return (self.p_yes_joined(mode, parts), [after(true), after(false)]);
        }
        // "At least one of these" is "not all of their negations": work with "all".
        let negated: Vec<(usize, Vec<f64>)>;
        let all: Vec<(usize, &[f64])> = match mode {
            Join::All => parts.to_vec(),
            Join::Any => {
                negated = negations(parts);
                borrowed(&negated)
            }
        };
        let (p_all, given_all) = self.marginals_if_all(&all);
        // P(θ | not all) = (P(θ) − P(all) · P(θ | all)) / P(not all), factor by factor.
        let given_not: Vec<Vec<f64>> = now
            .iter()
            .zip(&given_all)
            .map(|(m, a)| m.iter().zip(a).map(|(m, a)| ((m - p_all * a) / (1.0 - p_all)).max(0.0)).collect())
            .collect();
        match mode {
            Join::All => (p_all, [given_all, given_not]),
            Join::Any => (1.0 - p_all, [given_not, given_all]),
        }
    }

    /// P(every part holds) and, given that it does, every factor's marginal: computed from the
    /// distinct rows, without updating a copy of the mixture.
    fn marginals_if_all(&self, parts: &[(usize, &[f64])]) -> (f64, Vec<Vec<f64>>) {
        // Per part, each distinct row's mass under P(yes | h).
        let evidence: Vec<Vec<f64>> = parts
            .iter()
            .map(|(f, p)| self.rows[*f].iter().map(|row| row.iter().zip(p.iter()).map(|(w, q)| w * q).sum()).collect())
            .collect();
        // Each distinct row's weight after the answer, summed over the components holding it.
        let mut weight: Vec<Vec<f64>> = self.rows.iter().map(|rows| vec![0.0; rows.len()]).collect();
        let mut total = 0.0;
        let all_weight: f64 = self.pi.iter().sum();
        for (pi, classes) in self.pi.iter().zip(&self.class) {
            let w = pi * parts.iter().enumerate().map(|(i, (f, _))| evidence[i][classes[*f]]).product::<f64>();
            total += w;
            for (f, &c) in classes.iter().enumerate() {
                weight[f][c] += w;
            }
        }
        let marginals = (0..self.rows.len())
            .map(|f| {
                let part = parts.iter().position(|(g, _)| *g == f);
                let mut out = vec![0.0; self.rows[f].first().map_or(0, Vec::len)];
                if total <= 0.0 {
                    return out;
                }
                for (c, row) in self.rows[f].iter().enumerate() {
                    let w = weight[f][c] / total;
                    if w == 0.0 {
                        continue;
                    }
                    match part {
                        // This factor's row, reweighed by the part's P(yes | h) and normalized.
                        Some(i) if evidence[i][c] > 0.0 => {
                            let (_, p) = parts[i];
                            let scale = w / evidence[i][c];
                            out.iter_mut().zip(row).zip(p.iter()).for_each(|((o, x), q)| *o += scale * x * q);
                        }
                        Some(_) => {}
                        None => out.iter_mut().zip(row).for_each(|(o, x)| *o += w * x),
                    }
                }
                out
            })
            .collect();
        (if all_weight > 0.0 { total / all_weight } else { 0.0 }, marginals)
    }

    /// Group masses per component, with the components that agree on a factor pooled; computed
    /// once per choice of question.
    pub fn group_masses(&self, factors: &[FactorBelief]) -> GroupMasses {
        let per_factor: Vec<FactorMasses> = (0..factors.len())
            .map(|f| {
                let row_masses: Vec<Vec<f64>> = self.rows[f]
                    .iter()
                    .map(|row| factors[f].groups.iter().map(|g| g.members.iter().map(|&h| row[h]).sum()).collect())
                    .collect();
                let mass_classes = classes(row_masses.iter());
                let masses = Classes {
                    class_of: self.class.iter().map(|c| mass_classes.class_of[c[f]]).collect(),
                    vectors: mass_classes.vectors,
                };
                let mut group_of = vec![usize::MAX; factors[f].hypotheses.len()];
                for (k, g) in factors[f].groups.iter().enumerate() {
                    g.members.iter().for_each(|&h| group_of[h] = k);
                }
                let marginal = self.marginal(f);
                let grouped_mass =
                    (0..marginal.len()).filter(|&h| group_of[h] != usize::MAX).map(|h| marginal[h]).sum();
                FactorMasses {
                    class_of: self.class.iter().map(|c| c[f]).collect(),
                    masses,
                    row_masses,
                    group_of,
                    row_weight: self.row_weight(f),
                    marginal,
                    grouped_mass,
                }
            })
            .collect();
        let entropy_now = per_factor.iter().map(|fm| entropy(&fm.masses.mix(&self.pi))).collect();
        let joint = per_factor
            .iter()
            .map(|ff| {
                per_factor
                    .iter()
                    .map(|fg| {
                        let mut table = vec![vec![0.0; fg.masses.vectors.len()]; ff.row_masses.len()];
                        for (m, p) in self.pi.iter().enumerate() {
                            table[ff.class_of[m]][fg.masses.class_of[m]] += p;
                        }
                        table
                    })
                    .collect()
            })
            .collect();
        GroupMasses { per_factor, entropy_now, joint }
    }

    /// An upper bound on `information_gain`, at a fraction of its cost, so that the learner can
    /// skip questions that cannot be the best. The gain is Σ_g I(groups of g; A) over f and the
    /// factors coupled to it, and each term is at most H(groups of g) and at most
    /// H(A) − H(A | groups of g) ≤ H(A) − H_b(ρ), where every P(yes | h) lies in [ρ, 1 − ρ].
    pub fn information_gain_bound(&self, masses: &GroupMasses, f: usize, p_yes: &Likelihood) -> f64 {
        let fm = &masses.per_factor[f];
        let mass = fm.grouped_mass;
        if mass <= 0.0 {
            return 0.0;
        }
        let common = p_yes.common();
        let (mut yes, mut rho) = (common * mass, common.min(1.0 - common));
        for &(h, p) in p_yes.differing() {
            if fm.group_of[h] != usize::MAX {
                yes += fm.marginal[h] * (p - common);
                rho = rho.min(p.min(1.0 - p));
            }
        }
        let p = (yes / mass).clamp(0.0, 1.0);
        let cap = (entropy(&[p, 1.0 - p]) - entropy(&[rho, 1.0 - rho])).max(0.0);
        (0..masses.per_factor.len())
            .filter(|&g| g == f || masses.per_factor[g].masses.vectors.len() > 1)
            .map(|g| masses.entropy_now[g].min(cap))
            .sum()
    }

    /// Expected reduction of Σ_f H(groups of f) from asking a question about factor `f`.
    /// An answer reweighs the components only through their rows for factor f, so everything is
    /// computed per distinct row of f (see `GroupMasses`); a factor on which all components
    /// agree is skipped: its entropy cannot change.
    pub fn information_gain(
        &self,
        factors: &[FactorBelief],
        masses: &GroupMasses,
        f: usize,
        p_yes: &Likelihood,
    ) -> f64 {
        let coupled: Vec<usize> =
            (0..factors.len()).filter(|&g| g != f && masses.per_factor[g].masses.vectors.len() > 1).collect();
        let before: f64 = masses.entropy_now[f] + coupled.iter().map(|&g| masses.entropy_now[g]).sum::<f64>();
        let fm = &masses.per_factor[f];
        // P(yes | h) takes one common value for most hypotheses: start every group from that
        // value times its mass and correct only for the hypotheses that differ.
        let common = p_yes.common();
        let differing: Vec<(usize, f64)> =
            p_yes.differing().iter().copied().filter(|&(h, _)| fm.group_of[h] != usize::MAX).collect();
        let mut after = 0.0;
        let mut own = vec![0.0; factors[f].groups.len()];
        let mut part = vec![0.0; own.len()];
        let mut evidence = vec![0.0; fm.row_masses.len()];
        for yes in [true, false] {
            let like = |p: f64| if yes { p } else { 1.0 - p };
            own.iter_mut().for_each(|o| *o = 0.0);
            for (c, (row, mass)) in self.rows[f].iter().zip(&fm.row_masses).enumerate() {
                part.iter_mut().zip(mass).for_each(|(p, m)| *p = m * like(common));
                for &(h, p) in &differing {
                    part[fm.group_of[h]] += row[h] * (like(p) - like(common));
                }
                evidence[c] = part.iter().sum();
                own.iter_mut().zip(&part).for_each(|(o, p)| *o += fm.row_weight[c] * p);
            }
            let p_answer: f64 = own.iter().sum();
            if p_answer <= 0.0 {
                continue;
            }
            own.iter_mut().for_each(|o| *o /= p_answer);
            let mut h = entropy(&own);
            for &g in &coupled {
                let classes = &masses.per_factor[g].masses;
                let joint = &masses.joint[f][g];
                let mut marginal = vec![0.0; classes.vectors[0].len()];
                for (d, v) in classes.vectors.iter().enumerate() {
                    let w: f64 = joint.iter().zip(&evidence).map(|(row, e)| row[d] * e).sum::<f64>() / p_answer;
                    marginal.iter_mut().zip(v).for_each(|(o, x)| *o += w * x);
                }
                h += entropy(&marginal);
            }
            after += p_answer * h;
        }
        before - after
    }
}

/// Per factor, the components' distinct rows and distinct group masses: what an information-gain
/// computation needs, pooled so that its cost grows with the distinct ones, not the components.
pub struct GroupMasses {
    per_factor: Vec<FactorMasses>,
    /// Each factor's group entropy under the current component weights.
    entropy_now: Vec<f64>,
    /// `joint[f][g][c][d]`: the weight of the components whose row for f is f's distinct row c
    /// and whose group masses for g are g's distinct masses d.
    joint: Vec<Vec<Vec<Vec<f64>>>>,
}

struct FactorMasses {
    /// Each component's row of this factor.
    class_of: Vec<usize>,
    masses: Classes,
    /// Group masses of each distinct row.
    row_masses: Vec<Vec<f64>>,
    /// The group of each hypothesis (`usize::MAX` for one in no group).
    group_of: Vec<usize>,
    /// The weight of the components sharing each distinct row.
    row_weight: Vec<f64>,
    /// The factor's marginal over its hypotheses.
    marginal: Vec<f64>,
    /// The marginal mass of the hypotheses in some group.
    grouped_mass: f64,
}

/// Σ_f H(groups of f) for the factors' marginals `marginals`.
fn groups_entropy(factors: &[FactorBelief], marginals: &[Vec<f64>]) -> f64 {
    factors
        .iter()
        .zip(marginals)
        .map(|(f, m)| entropy(&f.groups.iter().map(|g| g.members.iter().map(|&h| m[h]).sum()).collect::<Vec<_>>()))
        .sum()
}

/// Each part's question negated: P(no | h) in place of P(yes | h).
fn negations(parts: &[(usize, &[f64])]) -> Vec<(usize, Vec<f64>)> {
    parts.iter().map(|(f, p)| (*f, p.iter().map(|x| 1.0 - x).collect())).collect()
}

/// Parts as the mixture takes them.
pub fn borrowed(parts: &[(usize, Vec<f64>)]) -> Vec<(usize, &[f64])> {
    parts.iter().map(|(f, p)| (*f, &p[..])).collect()
}

/// Vectors, one per component, stored once per distinct value.
struct Classes {
    class_of: Vec<usize>,
    vectors: Vec<Vec<f64>>,
}

fn classes<'a, V: AsRef<[f64]> + 'a>(per_component: impl Iterator<Item = V>) -> Classes {
    let mut vectors: Vec<Vec<f64>> = Vec::new();
    let mut seen: HashMap<Vec<u64>, usize> = HashMap::new();
    let class_of = per_component
        .map(|v| {
            let key: Vec<u64> = v.as_ref().iter().map(|x| x.to_bits()).collect();
            *seen.entry(key).or_insert_with(|| {
                vectors.push(v.as_ref().to_vec());
                vectors.len() - 1
            })
        })
        .collect();
    Classes { class_of, vectors }
}

impl Classes {
    /// Σ_m pi[m] · vector(m).
    fn mix(&self, pi: &[f64]) -> Vec<f64> {
        let mut weight = vec![0.0; self.vectors.len()];
        for (p, &c) in pi.iter().zip(&self.class_of) {
            weight[c] += p;
        }
        let mut out = vec![0.0; self.vectors[0].len()];
        for (w, v) in weight.iter().zip(&self.vectors) {
            for (o, x) in out.iter_mut().zip(v) {
                *o += w * x;
            }
        }
        out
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
            hypotheses: vec![Candidate::Rules(crate::preference::Preference::new()); n],
            prior: vec![1.0 / n as f64; n],
            weight: vec![1.0 / n as f64; n],
            groups: (0..n).map(|i| Group { members: vec![i], plan: i }).collect(),
        }
    }

    #[test]
    fn a_question_that_splits_evenly_gains_one_bit() {
        let factors = vec![factor(2)];
        let m = Mixture::new(vec![1.0], vec![vec![vec![0.5, 0.5]]]);
        let masses = m.group_masses(&factors);
        let gain = m.information_gain(&factors, &masses, 0, &Likelihood::new(&[1.0, 0.0]));
        assert!((gain - std::f64::consts::LN_2).abs() < 1e-12, "{gain}");
        assert!(m.information_gain(&factors, &masses, 0, &Likelihood::new(&[0.5, 0.5])).abs() < 1e-12);
    }

    #[test]
    fn update_is_bayes_rule() {
        let mut m = Mixture::new(vec![1.0], vec![vec![vec![0.5, 0.5]]]);
        m.update(0, &[0.9, 0.1], true);
        assert!((m.marginal(0)[0] - 0.9).abs() < 1e-12);
        m.update(0, &[0.9, 0.1], false);
        assert!((m.marginal(0)[0] - 0.5).abs() < 1e-12);
    }

    /// The chance of a yes and the marginals after each answer, as `answer_marginals` computes
    /// them from the distinct rows, are those of updating a copy: for a single question, for
    /// joins of both modes, and for two parts about one factor, on a mixture whose components
    /// disagree.
    #[test]
    fn answer_marginals_are_those_of_updating_a_copy() {
        let m = Mixture::new(
            vec![0.3, 0.7],
            vec![vec![vec![0.2, 0.8], vec![0.5, 0.25, 0.25]], vec![vec![0.6, 0.4], vec![0.1, 0.1, 0.8]]],
        );
        let (a, b) = (vec![0.95, 0.05], vec![0.05, 0.95, 0.5]);
        let single: Vec<(usize, &[f64])> = vec![(1, &b)];
        let both: Vec<(usize, &[f64])> = vec![(0, &a), (1, &b)];
        let same_factor: Vec<(usize, &[f64])> = vec![(0, &a), (0, &a[..])];
        let cases = [(Join::All, &single), (Join::All, &both), (Join::Any, &both), (Join::All, &same_factor)];
        for (mode, parts) in cases {
            let (p, after) = m.answer_marginals(&m.marginals(), mode, parts);
            assert!((p - m.p_yes_joined(mode, parts)).abs() < 1e-12, "{mode:?}");
            for (i, yes) in [true, false].into_iter().enumerate() {
                let mut copy = m.clone();
                copy.update_joined_as(mode, parts, yes);
                for (want, got) in copy.marginals().iter().flatten().zip(after[i].iter().flatten()) {
                    assert!((want - got).abs() < 1e-9, "{mode:?}, yes {yes}: {want} vs {got}");
                }
                assert_ne!(after[i], m.marginals(), "the answer moves the marginals");
            }
        }
    }

    #[test]
    fn an_answer_about_one_factor_explains_away_the_other() {
        // "At least one of A, B is special (h = 1)": components A special, or A plain and B special.
        let factors = vec![factor(2), factor(2)];
        let mut m = Mixture::new(
            vec![0.5, 0.5],
            vec![vec![vec![0.0, 1.0], vec![0.5, 0.5]], vec![vec![1.0, 0.0], vec![0.0, 1.0]]],
        );
        let before = m.marginal(1)[1];
        let masses = m.group_masses(&factors);
        assert!(m.information_gain(&factors, &masses, 0, &Likelihood::new(&[0.0, 1.0])) > 0.0);
        m.update(0, &[0.0, 1.0], false); // A is not special…
        assert!(m.marginal(1)[1] > before); // …so B must be.
        assert!((m.marginal(1)[1] - 1.0).abs() < 1e-12);
    }

    /// A question about two factors updates exactly as the joint likelihood Π p_i says, for
    /// either answer, and its gain is computed from those updates.
    #[test]
    fn a_question_about_two_factors_is_bayes_rule_on_the_joint() {
        let factors = vec![factor(2), factor(3)];
        let m = Mixture::new(
            vec![0.6, 0.4],
            vec![vec![vec![0.7, 0.3], vec![0.2, 0.5, 0.3]], vec![vec![0.1, 0.9], vec![0.6, 0.2, 0.2]]],
        );
        let (p0, p1) = ([0.95, 0.05], [0.9, 0.1, 0.2]);
        let parts: [(usize, &[f64]); 2] = [(0, &p0), (1, &p1)];
        // The joint over (h0, h1) before, and the likelihood of each answer.
        let joint = |m: &Mixture| -> Vec<Vec<f64>> {
            (0..2)
                .map(|a| {
                    (0..3).map(|b| (0..m.pi.len()).map(|k| m.pi[k] * m.row(k, 0)[a] * m.row(k, 1)[b]).sum()).collect()
                })
                .collect()
        };
        let before = joint(&m);
        for yes in [true, false] {
            let mut after = m.clone();
            after.update_all(&parts, yes);
            let got = joint(&after);
            let like = |a: usize, b: usize| if yes { p0[a] * p1[b] } else { 1.0 - p0[a] * p1[b] };
            let z: f64 = (0..2).flat_map(|a| (0..3).map(move |b| (a, b))).map(|(a, b)| before[a][b] * like(a, b)).sum();
            for a in 0..2 {
                for b in 0..3 {
                    let want = before[a][b] * like(a, b) / z;
                    assert!((got[a][b] - want).abs() < 1e-12, "{yes} {a} {b}: {} vs {want}", got[a][b]);
                }
            }
        }
        let p = m.p_yes_all(&parts);
        let direct: f64 =
            (0..2).flat_map(|a| (0..3).map(move |b| (a, b))).map(|(a, b)| before[a][b] * p0[a] * p1[b]).sum();
        assert!((p - direct).abs() < 1e-12);
        assert!(m.information_gain_all(&factors, Join::All, &parts) > 0.0);
        // "At least one" is "not all of the negations".
        let mut any = m.clone();
        any.update_joined_as(Join::Any, &parts, false);
        let (q0, q1) = (p0.map(|x| 1.0 - x), p1.map(|x| 1.0 - x));
        let mut all = m.clone();
        all.update_all(&[(0, &q0), (1, &q1)], true);
        assert_eq!(joint(&any), joint(&all));
        let p_any = m.p_yes_joined(Join::Any, &parts);
        assert!((p_any - (1.0 - m.p_yes_all(&[(0, &q0), (1, &q1)]))).abs() < 1e-12);
    }

    /// The expected Σ_f H(groups of f) after a joined question, by updating a copy of the
    /// mixture for each answer (the definition).
    fn expected_entropy_by_updating(
        m: &Mixture,
        factors: &[FactorBelief],
        mode: Join,
        parts: &[(usize, &[f64])],
    ) -> f64 {
        let p = m.p_yes_joined(mode, parts);
        let after = |yes: bool| {
            let mut copy = m.clone();
            copy.update_joined_as(mode, parts, yes);
            copy.group_entropy(factors)
        };
        (if p > 0.0 { p * after(true) } else { 0.0 }) + if p < 1.0 { (1.0 - p) * after(false) } else { 0.0 }
    }

    /// A joined question's gain, computed from the rows, is the definition's: updating a copy
    /// of the mixture for each answer, in both modes, with parts on two of three factors.
    #[test]
    fn joined_information_gain_matches_updating_for_each_answer() {
        let mut factors = vec![factor(3), factor(2), factor(3)];
        factors[0].groups = vec![Group { members: vec![0, 1], plan: 0 }, Group { members: vec![2], plan: 1 }];
        let m = Mixture::new(
            vec![0.5, 0.3, 0.2],
            vec![
                vec![vec![0.2, 0.3, 0.5], vec![0.6, 0.4], vec![0.1, 0.1, 0.8]],
                vec![vec![0.7, 0.2, 0.1], vec![0.5, 0.5], vec![0.3, 0.3, 0.4]],
                vec![vec![0.2, 0.3, 0.5], vec![0.1, 0.9], vec![0.6, 0.2, 0.2]],
            ],
        );
        let (p0, p2) = ([0.9, 0.2, 0.05], [0.1, 0.95, 0.5]);
        for parts in [vec![(0, &p0[..]), (2, &p2[..])], vec![(2, &p2[..]), (0, &p0[..]), (2, &p2[..])]] {
            for mode in [Join::All, Join::Any] {
                let got = m.information_gain_joined(&factors, &m.marginals(), mode, &parts);
                let want = m.group_entropy(&factors) - expected_entropy_by_updating(&m, &factors, mode, &parts);
                assert!((got - want).abs() < 1e-12, "{mode:?} {}: {got} vs {want}", parts.len());
                assert!(got > 0.0);
            }
        }
    }

    /// The pooled computation agrees with the definition: updating a copy of the mixture for
    /// each answer and measuring the groups' entropy afterwards.
    #[test]
    fn information_gain_matches_updating_for_each_answer() {
        let mut factors = vec![factor(3), factor(3)];
        factors[1].groups = vec![Group { members: vec![0, 1], plan: 0 }, Group { members: vec![2], plan: 1 }];
        let m = Mixture::new(
            vec![0.5, 0.3, 0.2],
            vec![
                vec![vec![0.2, 0.3, 0.5], vec![0.6, 0.2, 0.2]],
                vec![vec![0.2, 0.3, 0.5], vec![0.1, 0.1, 0.8]],
                vec![vec![0.7, 0.2, 0.1], vec![0.6, 0.2, 0.2]],
            ],
        );
        let group_entropy = |m: &Mixture| -> f64 {
            (0..2)
                .map(|f| {
                    let marg = m.marginal(f);
                    entropy(
                        &factors[f]
                            .groups
                            .iter()
                            .map(|g| g.members.iter().map(|&h| marg[h]).sum())
                            .collect::<Vec<f64>>(),
                    )
                })
                .sum()
        };
        let p_yes = [0.9, 0.1, 0.1];
        let p_answer_yes: f64 = (0..3).map(|h| m.marginal(0)[h] * p_yes[h]).sum();
        let mut after = 0.0;
        for (yes, p) in [(true, p_answer_yes), (false, 1.0 - p_answer_yes)] {
            let mut copy = m.clone();
            copy.update(0, &p_yes, yes);
            after += p * group_entropy(&copy);
        }
        let expected = group_entropy(&m) - after;
        let masses = m.group_masses(&factors);
        let gain = m.information_gain(&factors, &masses, 0, &Likelihood::new(&p_yes));
        assert!(expected > 0.0 && (gain - expected).abs() < 1e-12, "{gain} vs {expected}");
    }

    /// The bound the learner prunes with holds: over random mixtures of three coupled factors and
    /// random questions (noisy or not), no question gains more than its bound, and a noiseless
    /// question that splits one factor evenly, with nothing coupled, meets it.
    #[test]
    fn the_gain_never_exceeds_its_bound() {
        let mut rng = crate::rng::Rng::new(7);
        let mut draw = |n: usize| -> Vec<f64> {
            let v: Vec<f64> = (0..n).map(|_| rng.unit() + 1e-3).collect();
            let z: f64 = v.iter().sum();
            v.into_iter().map(|x| x / z).collect()
        };
        for trial in 0..200 {
            let mut factors = vec![factor(4), factor(3), factor(2)];
            factors[0].groups = vec![Group { members: vec![0, 1], plan: 0 }, Group { members: vec![2, 3], plan: 1 }];
            let pi = draw(3);
            let w = (0..3).map(|_| vec![draw(4), draw(3), draw(2)]).collect();
            let m = Mixture::new(pi, w);
            let masses = m.group_masses(&factors);
            for f in 0..3 {
                let n = factors[f].hypotheses.len();
                let noise = if trial % 2 == 0 { 0.02 } else { 0.0 };
                let p_yes = Likelihood::new(
                    &draw(n).iter().map(|&x| if x > 1.0 / n as f64 { 1.0 - noise } else { noise }).collect::<Vec<_>>(),
                );
                let gain = m.information_gain(&factors, &masses, f, &p_yes);
                let bound = m.information_gain_bound(&masses, f, &p_yes);
                assert!(gain <= bound + 1e-12, "trial {trial}, factor {f}: gain {gain} > bound {bound}");
            }
        }
        let factors = vec![factor(2)];
        let m = Mixture::new(vec![1.0], vec![vec![vec![0.5, 0.5]]]);
        let masses = m.group_masses(&factors);
        let bound = m.information_gain_bound(&masses, 0, &Likelihood::new(&[1.0, 0.0]));
        assert!((bound - m.information_gain(&factors, &masses, 0, &Likelihood::new(&[1.0, 0.0]))).abs() < 1e-12);
    }
}
