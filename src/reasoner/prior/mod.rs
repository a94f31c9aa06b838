//! The embedded engine's prior over whole preferences: how special rules come together in one
//! person's preference. The default is the household prior (`assets/prior.toml`, `household`):
//! kind propensities shared by a household's categories. The benchmark's own design
//! (`assets/prior-benchmark.toml`) is available as structures with a tilt for how the benchmark
//! chooses scenarios. Pure arithmetic over per-category rule weights, written as the mixture
//! components the learner updates; the engine supplies the rules, their evidence and which of
//! them would move a scenario's objects.

use serde::Deserialize;

mod household;

pub use household::Household;

use super::Component;
use crate::preference::{Rule, RuleKind};

/// Which categories of a preference follow something other than a plain specific location.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Special {
    /// Every category has a specific location.
    None,
    General,
    Together,
    NextTo,
    Except,
    IfSpace,
    /// Any category may follow any kind of rule, independently, with the kinds' overall
    /// probabilities: keeps every preference possible, whatever the structures say.
    Any,
}

impl Special {
    fn kind(self) -> Option<RuleKind> {
        match self {
            Special::None | Special::Any => None,
            Special::General => Some(RuleKind::General),
            Special::Together => Some(RuleKind::Together),
            Special::NextTo => Some(RuleKind::NextTo),
            Special::Except => Some(RuleKind::Except),
            Special::IfSpace => Some(RuleKind::IfSpace),
        }
    }
}

/// "`count` categories, chosen uniformly, follow rules of kind `special`; the others have
/// specific locations", with prior probability `weight`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Structure {
    pub special: Special,
    #[serde(default)]
    pub count: usize,
    pub weight: f64,
}

#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Prior {
    /// How special rules come together. Empty: no structure, every rule equally likely.
    #[serde(default)]
    pub structure: Vec<Structure>,
    /// Relative prior weight of two categories having the same specific location.
    pub shared_location: f64,
    /// P(some special rule changes where this scenario's objects go), as scenarios are chosen.
    pub discriminating: f64,
    /// Kind propensities shared by a household's categories (replaces `structure`).
    #[serde(default)]
    pub household: Option<Household>,
}

/// Components lighter than this share of the total are dropped: they cannot move a decision.
const NEGLIGIBLE: f64 = 1e-6;

impl Prior {
    /// The default: a prior for households, which assumes no benchmark design
    /// (`assets/prior.toml`; see `household`).
    pub fn household() -> Prior {
        toml::from_str(include_str!("../../../assets/prior.toml"))
            .expect("assets/prior.toml is valid (checked by a test)")
    }

    /// The benchmark's own design (spec §5) as a prior, for reproducing results on sets drawn
    /// that way: exactly one kind of special rule for one or two categories, plain categories
    /// on distinct half-shelves, scenarios chosen to be discriminating.
    pub fn benchmark() -> Prior {
        toml::from_str(include_str!("../../../assets/prior-benchmark.toml"))
            .expect("assets/prior-benchmark.toml is valid (checked by a test)")
    }

    /// A prior by name (`household`, `benchmark`, `uniform`) or from a file.
    pub fn named(name: &str) -> Result<Prior, String> {
        match name {
            "household" => Ok(Prior::household()),
            "benchmark" => Ok(Prior::benchmark()),
            "uniform" => Ok(Prior::uniform()),
            path if !std::path::Path::new(path).exists() => {
                Err(format!("'{path}' is not a prior: expected household, benchmark, uniform or a TOML file"))
            }
            path => Prior::load(std::path::Path::new(path)),
        }
    }

    /// Every rule equally likely, whatever its kind, as the paper's uniform prior.
    pub fn uniform() -> Prior {
        Prior { structure: Vec::new(), shared_location: 1.0, discriminating: 0.0, household: None }
    }

    /// Reads a prior in the format of `assets/prior.toml`; the error names the file and what
    /// is wrong.
    pub fn load(path: &std::path::Path) -> Result<Prior, String> {
        let name = path.display();
        let text = std::fs::read_to_string(path).map_err(|e| format!("{name}: {e}"))?;
        let prior: Prior =
            toml::from_str(&text).map_err(|e| format!("{name}: {}", crate::toml_error::explain(&text, &e)))?;
        prior.check(crate::fridge::taxonomy::MAX_CATEGORIES).map_err(|e| format!("{name}: {e}"))?;
        Ok(prior)
    }

    /// Says what is wrong with a prior read from a file, if anything.
    pub fn check(&self, categories: usize) -> Result<(), String> {
        for (i, s) in self.structure.iter().enumerate() {
            let wants_count = s.special.kind().is_some();
            if !(s.weight >= 0.0 && s.weight.is_finite()) {
                return Err(format!("structure {}: weight must be a non-negative number", i + 1));
            }
            if (wants_count && !(1..=categories).contains(&s.count)) || (!wants_count && s.count != 0) {
                return Err(format!("structure {}: count {} does not fit special = {:?}", i + 1, s.count, s.special));
            }
        }
        if !self.structure.is_empty() && self.structure.iter().map(|s| s.weight).sum::<f64>() <= 0.0 {
            return Err("structure: the weights sum to zero".into());
        }
        if !(0.0..=1.0).contains(&self.shared_location) || !(0.0..1.0).contains(&self.discriminating) {
            return Err("shared_location must be in [0, 1] and discriminating in [0, 1)".into());
        }
        if let Some(h) = &self.household {
            if !self.structure.is_empty() {
                return Err("household and structure cannot both be given: choose one model".into());
            }
            h.check()?;
        }
        Ok(())
    }

    /// P(one given category's rule is of kind k) implied by the structures, or `None` when
    /// there are none (then every rule is equally likely).
    fn kind_marginal(&self, k: RuleKind, categories: usize) -> Option<f64> {
        if let Some(h) = &self.household {
            return Some(h.base(k));
        }
        let total: f64 = self.structure.iter().filter(|s| s.special != Special::Any).map(|s| s.weight).sum();
        if total <= 0.0 {
            return None;
        }
        let share = |s: &Structure| -> f64 {
            match (s.special.kind(), k) {
                (None, RuleKind::Specific) => 1.0,
                (None, _) => 0.0,
                (Some(sk), RuleKind::Specific) if sk != RuleKind::Specific => 1.0 - s.count as f64 / categories as f64,
                (Some(sk), _) if sk == k => s.count as f64 / categories as f64,
                _ => 0.0,
            }
        };
        let structured = self.structure.iter().filter(|s| s.special != Special::Any);
        Some(structured.map(|s| s.weight * share(s)).sum::<f64>() / total)
    }

    /// A rule's weight before evidence: its kind's probability spread evenly over the
    /// `rules_of_kind` rules of that kind the category has.
    pub fn rule_weight(&self, k: RuleKind, rules_of_kind: usize, categories: usize) -> f64 {
        self.kind_marginal(k, categories).unwrap_or(1.0) / rules_of_kind.max(1) as f64
    }

    /// The prior as mixture components over the categories' rules. `rows[c]` holds category c's
    /// rules with weights proportional to `rule_weight` times their evidence; `eligible[c]` says
    /// whether the scenario puts away an object of c. Without structures: one component, the
    /// rows themselves. With `discriminating` > 0, the benchmark's choice of scenario shapes the
    /// structures that have special rules: their special categories must include an eligible
    /// one (some object to put away falls under a special rule), and they are tilted towards
    /// the rules flagged in `moving` (see `tilt`).
    pub fn components(&self, rows: &[Vec<(Rule, f64)>], eligible: &[bool], moving: &[Vec<bool>]) -> Vec<Component> {
        let n = rows.len();
        let plain = |ci: usize| -> Vec<f64> { rows[ci].iter().map(|(_, w)| *w).collect() };
        let chosen = self.discriminating > 0.0;
        if let Some(h) = &self.household {
            return prune(h.components(rows));
        }
        if self.structure.is_empty() {
            let only = vec![Component { weight: 1.0, factor_weights: (0..n).map(plain).collect() }];
            return if chosen { self.tilt(only, moving) } else { only };
        }
        let restricted = |ci: usize, k: RuleKind| -> Vec<f64> {
            let scale = self.kind_marginal(k, n).unwrap_or(0.0);
            rows[ci].iter().map(|(r, w)| if r.kind() == k && scale > 0.0 { w / scale } else { 0.0 }).collect()
        };
        let (mut specific_only, mut special) = (Vec::new(), Vec::new());
        for s in &self.structure {
            if s.special == Special::Any {
                push_normalized(&mut special, s.weight, (0..n).map(plain).collect());
                continue;
            }
            let subsets: Vec<u32> = (0u32..1 << n).filter(|m| m.count_ones() as usize == s.count).collect();
            for mask in &subsets {
                let in_set = |ci: usize| mask & (1 << ci) != 0;
                if s.count > 0 && chosen && !(0..n).any(|ci| in_set(ci) && eligible[ci]) {
                    continue;
                }
                let factor_weights = (0..n)
                    .map(|ci| match s.special.kind() {
                        Some(k) if in_set(ci) => restricted(ci, k),
                        _ => restricted(ci, RuleKind::Specific),
                    })
                    .collect();
                let out = if s.special == Special::None { &mut specific_only } else { &mut special };
                push_normalized(out, s.weight / subsets.len() as f64, factor_weights);
            }
        }
        if chosen {
            special = self.tilt(special, moving);
        }
        specific_only.extend(special);
        prune(specific_only)
    }

    /// The benchmark's scenario selection: a preference with special rules is shown a scenario
    /// chosen so that some special rule moves an object away from the naive guess. With `moving[c][h]` saying whether hypothesis h of
    /// category c does so, the tilted prior P(θ) ∝ B(θ)·(α if some category's rule moves, else 1)
    /// is written exactly as disjoint components: for each component, "c is the first category
    /// whose rule moves" for each c, and "none moves". α is set so that P(some moves) reaches
    /// `discriminating` within `components` (never lowered).
    fn tilt(&self, components: Vec<Component>, moving: &[Vec<bool>]) -> Vec<Component> {
        let target = self.discriminating;
        let d = |c: &Component| -> Vec<f64> {
            c.factor_weights
                .iter()
                .zip(moving)
                .map(|(row, m)| row.iter().zip(m).filter(|(_, m)| **m).map(|(w, _)| w).sum())
                .collect()
        };
        let total: f64 = components.iter().map(|c| c.weight).sum();
        if total <= 0.0 {
            return components;
        }
        let some: f64 =
            components.iter().map(|c| c.weight * (1.0 - d(c).iter().map(|x| 1.0 - x).product::<f64>())).sum::<f64>()
                / total;
        if target <= 0.0 || some <= 0.0 || some >= target || some >= 1.0 {
            return components;
        }
        let alpha = target * (1.0 - some) / ((1.0 - target) * some);
        let mut out = Vec::new();
        for comp in &components {
            let dm = d(comp);
            let keep = |ci: usize, want: bool| -> Vec<f64> {
                comp.factor_weights[ci]
                    .iter()
                    .zip(&moving[ci])
                    .map(|(w, &m)| if m == want { *w } else { 0.0 })
                    .collect()
            };
            for first in 0..dm.len() {
                if dm[first] <= 0.0 {
                    continue;
                }
                // push_normalized multiplies in the rows' sums: d[first] and (1 - d[j]) for j < first.
                let weight = comp.weight * alpha;
                let rows = (0..dm.len())
                    .map(|j| match j.cmp(&first) {
                        std::cmp::Ordering::Less => keep(j, false),
                        std::cmp::Ordering::Equal => keep(j, true),
                        std::cmp::Ordering::Greater => comp.factor_weights[j].clone(),
                    })
                    .collect();
                push_normalized(&mut out, weight, rows);
            }
            push_normalized(&mut out, comp.weight, (0..dm.len()).map(|j| keep(j, false)).collect());
        }
        prune(out)
    }
}

/// Adds a component with weight `weight × Π row sums` and its rows normalized, unless some row
/// is empty (the component is impossible).
pub(super) fn push_normalized(out: &mut Vec<Component>, weight: f64, mut rows: Vec<Vec<f64>>) {
    let mut weight = weight;
    for row in rows.iter_mut() {
        let z: f64 = row.iter().sum();
        if z <= 0.0 {
            return;
        }
        row.iter_mut().for_each(|w| *w /= z);
        weight *= z;
    }
    if weight > 0.0 {
        out.push(Component { weight, factor_weights: rows });
    }
}

fn prune(mut components: Vec<Component>) -> Vec<Component> {
    let total: f64 = components.iter().map(|c| c.weight).sum();
    components.retain(|c| c.weight > NEGLIGIBLE * total);
    components
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::testing::*;

    #[test]
    fn shipped_priors_are_valid_and_their_kind_marginals_sum_to_one() {
        for (p, discriminating) in [(Prior::household(), false), (Prior::benchmark(), true)] {
            p.check(CATEGORIES.len()).unwrap();
            let total: f64 = RuleKind::ALL.iter().map(|&k| p.kind_marginal(k, 5).unwrap()).sum();
            assert!((total - 1.0).abs() < 1e-9, "{total}");
            assert_eq!(p.discriminating > 0.0, discriminating);
        }
        // The household prior assumes nothing of the benchmark's design.
        let h = Prior::household();
        assert!(h.structure.is_empty() && h.shared_location == 1.0 && h.household.is_some());
    }

    #[test]
    fn priors_are_named_and_an_unknown_name_says_what_is_expected() {
        assert_eq!(Prior::named("benchmark").unwrap(), Prior::benchmark());
        assert_eq!(Prior::named("household").unwrap(), Prior::household());
        let err = Prior::named("builtin").unwrap_err();
        assert!(err.contains("household, benchmark, uniform or a TOML file"), "{err}");
    }

    #[test]
    fn check_names_the_bad_structure() {
        let p: Prior = toml::from_str("shared_location = 0.5\ndiscriminating = 0.0\n[[structure]]\nspecial = \"general\"\ncount = 0\nweight = 1\n").unwrap();
        assert!(p.check(5).unwrap_err().starts_with("structure 1"));
    }

    /// Two categories, one structure "exactly one of them is general": a component per choice,
    /// and within each the other category keeps only its specific rules.
    #[test]
    fn structure_components_restrict_kinds_per_subset() {
        let p = Prior {
            structure: vec![Structure { special: Special::General, count: 1, weight: 1.0 }],
            shared_location: 1.0,
            discriminating: 0.0,
            household: None,
        };
        let g = Rule::General(TOP_SHELF);
        let s = Rule::Specific(TOP_LEFT);
        let rows = vec![vec![(s, 0.5), (g, 0.5)], vec![(s, 0.9), (g, 0.1)]];
        let comps = p.components(&rows, &[true, true], &[]);
        assert_eq!(comps.len(), 2);
        assert_eq!(comps[0].factor_weights, vec![vec![0.0, 1.0], vec![1.0, 0.0]]);
        assert_eq!(comps[1].factor_weights, vec![vec![1.0, 0.0], vec![0.0, 1.0]]);
        // Category 0 is the likelier general one: its general weight is larger relative to its
        // specific weight than category 1's.
        assert!(comps[0].weight > comps[1].weight);
    }

    #[test]
    fn tilt_raises_moving_mass_to_the_target_and_keeps_components_disjoint() {
        let p = Prior { structure: Vec::new(), shared_location: 1.0, discriminating: 0.8, household: None };
        let rows = vec![vec![(Rule::Specific(TOP_LEFT), 0.9), (Rule::Together, 0.1)]];
        let comps = p.components(&rows, &[true], &[vec![false, true]]);
        let total: f64 = comps.iter().map(|c| c.weight).sum();
        let moving: f64 = comps.iter().map(|c| c.weight * c.factor_weights[0][1]).sum::<f64>() / total;
        assert!((moving - 0.8).abs() < 1e-9, "{moving}");
    }
}
