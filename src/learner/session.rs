//! One run of Algorithm 1 for a scenario: prepare candidates, plans, rewards, questions and
//! answer likelihoods through a `Reasoner`; then, answer by answer, update the posterior, test
//! termination (some plan's expected disadvantage ≤ ε) and choose the next question.

use std::cell::Cell;
use std::collections::{HashMap, HashSet};

use futures::future::join_all;

use super::belief::{FactorBelief, Group, GroupMasses, Likelihood, Mixture, borrowed};
use super::rewards::Rewards;
use super::{Answer, LearnerConfig, Selection, StopReason};
use crate::fridge::{Home, ObjectId};
use crate::joined::{self, Join};
use crate::plan::SemanticPlan;
use crate::preference::Preference;
use crate::reasoner::{Candidate, Context, ErrorKind, Provenance, Question, Reasoner, ReasonerError, Role};
use crate::rng::Rng;

#[derive(Clone, Debug)]
pub struct QuestionEntry {
    pub question: Question,
    /// The factor asked about (the first one, for a question about several).
    pub factor: usize,
    /// P(yes | hypothesis) for each hypothesis of the factor.
    pub p_yes: Likelihood,
    /// For a question about several categories at once (`crate::joined`), how the parts' answers
    /// make its answer and the single questions it joins.
    pub joins: Option<(Join, Vec<usize>)>,
}

/// The most categories one question asks about at once.
const MOST_PARTS: usize = 3;
/// Joined questions are made from up to this many categories' best questions.
const JOINABLE: usize = 4;
/// A part joins when its answer is expected with at least this probability.
const LIKELY: f64 = 0.8;
/// A factor whose weights move by at most this much (summed) in answering keeps its
/// disadvantages in the ending chance's first pass.
const BARELY_MOVED: f64 = 1e-3;
/// More than the rounding of any sum of disadvantages: within this of ε, the test is exact.
const ROUNDING: f64 = 1e-9;

/// A question the learner may ask next: one it holds, or a join of some it holds (made into an
/// entry only when asked).
#[derive(Clone, Debug, PartialEq)]
enum Offer {
    Single(usize),
    Joined(Join, Vec<usize>),
}

#[derive(Clone, Debug)]
struct LogEntry {
    question: usize,
    answer: Option<Answer>,
    library_before: usize,
    /// When the answer regrouped the factors: the groups before it, and the preference they
    /// were planned with.
    regrouped_from: Option<(Vec<Vec<Group>>, Candidate)>,
}

/// The plan the learner settles on, and the candidate (rules or free text) that produced it.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub plan: SemanticPlan,
    pub preference: Candidate,
    pub expected_disadvantage: f64,
}

#[derive(Clone, Debug)]
pub struct Session {
    pub factors: Vec<FactorBelief>,
    pub plans: Vec<SemanticPlan>,
    pub plan_preferences: Vec<Candidate>,
    /// The library index of the plan made for the most probable preference before any answer.
    map_plan: usize,
    /// R(plan j, hypothesis h of factor f) for every plan of the library.
    rewards: Rewards,
    pub questions: Vec<QuestionEntry>,
    mixture: Mixture,
    prior_mixture: Mixture,
    log: Vec<LogEntry>,
    config: LearnerConfig,
    rng: Rng,
    /// The other factors' hypotheses the groups were planned with: the MAP preference then.
    grouped_with: Candidate,
    /// Per factor, whether its questions are every question that tells its candidates apart.
    every_question: Vec<bool>,
    /// Who proposed the candidates.
    provenance: Provenance,
}

impl Session {
    /// Who proposed the candidates this session learns among.
    pub fn provenance(&self) -> &Provenance {
        &self.provenance
    }

    pub async fn prepare<R: Reasoner>(
        reasoner: &R,
        ctx: Context<'_>,
        config: LearnerConfig,
    ) -> Result<Session, ReasonerError> {
        let space = reasoner.propose(ctx).await?;
        if space.factors.is_empty() {
            return Err(ReasonerError::new(
                Role::Propose,
                ErrorKind::InvalidOutput,
                "no candidate preference was proposed",
            ));
        }
        for c in &space.components {
            checked(Role::Propose, "a mixture component's weight", c.weight, f64::INFINITY)?;
            for w in c.factor_weights.iter().flatten() {
                checked(Role::Propose, "a mixture component's hypothesis weight", *w, f64::INFINITY)?;
            }
        }
        let provenance = space.provenance;
        let mut factors: Vec<FactorBelief> = Vec::new();
        for f in space.factors {
            for h in &f.hypotheses {
                checked(Role::Propose, &format!("the prior of a candidate for {}", f.label), h.prior, f64::INFINITY)?;
            }
            let total: f64 = f.hypotheses.iter().map(|h| h.prior).sum();
            if f.hypotheses.is_empty() || !total.is_finite() || total <= 0.0 {
                return Err(ReasonerError::new(
                    Role::Propose,
                    ErrorKind::InvalidOutput,
                    format!("no candidate for {}", f.label),
                ));
            }
            let prior: Vec<f64> = f.hypotheses.iter().map(|h| h.prior / total).collect();
            factors.push(FactorBelief {
                label: f.label,
                hypotheses: f.hypotheses.into_iter().map(|h| h.candidate).collect(),
                weight: prior.clone(),
                prior,
                groups: Vec::new(),
            });
        }
        let mixture = prior_mixture(&space.components, &factors);
        let rng = Rng::new(match config.selection {
            Selection::Random { seed } => seed,
            Selection::InfoGain => 0,
        });
        let factor_count = factors.len();
        let mut session = Session {
            factors,
            plans: Vec::new(),
            plan_preferences: Vec::new(),
            map_plan: 0,
            rewards: Rewards::default(),
            questions: Vec::new(),
            prior_mixture: mixture.clone(),
            mixture,
            log: Vec::new(),
            config,
            rng,
            grouped_with: Candidate::Rules(Preference::new()),
            every_question: vec![false; factor_count],
            provenance,
        };
        session.refresh_marginals();
        for f in &mut session.factors {
            f.prior.clone_from(&f.weight);
        }
        session.rewards = Rewards::new(session.factors.iter().map(|f| f.hypotheses.len()));
        session.build_groups(reasoner, ctx).await?;
        let map = session.map_preference();
        let map_plan = reasoner.plan_for(ctx, &map, None).await?;
        session.map_plan = session.add_plan(reasoner, ctx, map_plan, map).await?;
        session.build_questions(reasoner, ctx).await?;
        session.extend_library(reasoner, ctx).await?;
        Ok(session)
    }

    /// The MAP hypothesis of every factor, merged into one preference.
    pub fn map_preference(&self) -> Candidate {
        self.factors.iter().fold(Candidate::Rules(Preference::new()), |p, f| f.hypotheses[f.map_hypothesis()].over(&p))
    }

    /// Plans every hypothesis in the context of the others' most probable ones, groups the
    /// hypotheses of each factor by the placements they lead to, and puts each group's plan in
    /// the library.
    async fn build_groups<R: Reasoner>(&mut self, reasoner: &R, ctx: Context<'_>) -> Result<(), ReasonerError> {
        let base = self.map_preference();
        self.grouped_with = base.clone();
        for fi in 0..self.factors.len() {
            let prefs: Vec<Candidate> = self.factors[fi].hypotheses.iter().map(|h| h.over(&base)).collect();
            let mut plans: Vec<SemanticPlan> =
                reasoner.plan_many(ctx, &prefs).await.into_iter().collect::<Result<_, _>>()?;
            let mut by_signature: HashMap<Vec<(ObjectId, crate::fridge::Region)>, usize> = HashMap::new();
            let mut order: Vec<usize> = (0..prefs.len()).collect();
            let prior = &self.factors[fi].prior;
            order.sort_by(|&a, &b| prior[b].total_cmp(&prior[a]));
            let mut groups: Vec<Group> = Vec::new();
            // Each group's plan, in the order the groups were found, for the library.
            let mut group_plans: Vec<(SemanticPlan, Candidate)> = Vec::new();
            for h in order {
                let own = &self.factors[fi].hypotheses[h];
                let signature: Vec<_> = plans[h]
                    .actions
                    .iter()
                    // A free-text candidate speaks for every object.
                    .filter(|a| own.rules().is_none_or(|p| p.rule(ctx.home.category(a.object)).is_some()))
                    .map(|a| (a.object, a.region))
                    .collect();
                match by_signature.get(&signature) {
                    Some(&g) => groups[g].members.push(h),
                    None => {
                        by_signature.insert(signature, groups.len());
                        groups.push(Group { members: vec![h], plan: 0 });
                        group_plans.push((std::mem::take(&mut plans[h]), prefs[h].clone()));
                    }
                }
            }
            let at = self.add_plans(reasoner, ctx, group_plans).await?;
            groups.iter_mut().zip(at).for_each(|(g, j)| g.plan = j);
            self.factors[fi].groups = groups;
        }
        Ok(())
    }

    /// Adds a plan to the library (if new) with its rewards under every hypothesis.
    async fn add_plan<R: Reasoner>(
        &mut self,
        reasoner: &R,
        ctx: Context<'_>,
        plan: SemanticPlan,
        source: Candidate,
    ) -> Result<usize, ReasonerError> {
        Ok(self.add_plans(reasoner, ctx, vec![(plan, source)]).await?[0])
    }

    /// Adds plans to the library, each (if new) with its rewards under every hypothesis, all
    /// scored in one batch; returns where each one is in the library.
    async fn add_plans<R: Reasoner>(
        &mut self,
        reasoner: &R,
        ctx: Context<'_>,
        plans: Vec<(SemanticPlan, Candidate)>,
    ) -> Result<Vec<usize>, ReasonerError> {
        let mut at = Vec::with_capacity(plans.len());
        let mut fresh: Vec<(SemanticPlan, Candidate)> = Vec::new();
        for (plan, source) in plans {
            let known = self.plans.iter().chain(fresh.iter().map(|f| &f.0)).position(|p| *p == plan);
            at.push(known.unwrap_or(self.plans.len() + fresh.len()));
            if known.is_none() {
                fresh.push((plan, source));
            }
        }
        let to_score: Vec<&SemanticPlan> = fresh.iter().map(|f| &f.0).collect();
        let factors: Vec<&[Candidate]> = self.factors.iter().map(|f| &f.hypotheses[..]).collect();
        let scored = reasoner.score_many(ctx, &to_score, &factors).await?;
        if scored.len() != to_score.len() || scored.iter().any(|rows| rows.len() != self.factors.len()) {
            return Err(ReasonerError::new(
                Role::Score,
                ErrorKind::InvalidOutput,
                format!(
                    "rewards were not given for every plan ({}) and factor ({})",
                    to_score.len(),
                    self.factors.len()
                ),
            ));
        }
        for ((plan, source), rows) in fresh.into_iter().zip(scored) {
            for (f, row) in self.factors.iter().zip(&rows) {
                answers_for(Role::Score, "reward", row.len(), f.hypotheses.len())?;
                if let Some(&bad) = row.iter().find(|s| !(0.0..=1.0).contains(*s)) {
                    checked(Role::Score, "a plan's reward", bad, 1.0)?;
                }
            }
            self.rewards.push(rows);
            self.plans.push(plan);
            self.plan_preferences.push(source);
        }
        Ok(at)
    }

    /// The questions about each factor, with their answer likelihoods: every question that
    /// tells some of its candidates apart when the back end can list them (then once), else
    /// those written for every pair of groups (again after a regrouping, for the new pairs).
    async fn build_questions<R: Reasoner>(&mut self, reasoner: &R, ctx: Context<'_>) -> Result<(), ReasonerError> {
        let mut seen: HashSet<String> = self.questions.iter().map(|e| e.question.text.clone()).collect();
        for fi in 0..self.factors.len() {
            if self.every_question[fi] {
                continue;
            }
            let f = &self.factors[fi];
            let listed =
                if self.config.every_question { reasoner.every_question(ctx, &f.hypotheses).await? } else { None };
            let asked = match listed {
                Some(all) => {
                    self.every_question[fi] = true;
                    all
                }
                None => {
                    let reps: Vec<Candidate> = f.groups.iter().map(|g| f.hypotheses[g.members[0]].clone()).collect();
                    let mut pairs = Vec::new();
                    for a in 0..reps.len() {
                        for b in a + 1..reps.len() {
                            pairs.push(reasoner.questions_for(ctx, &reps[a], &reps[b], self.config.questions_per_pair));
                        }
                    }
                    join_all(pairs).await.into_iter().collect::<Result<Vec<_>, _>>()?.concat()
                }
            };
            let fresh: Vec<Question> = asked.into_iter().filter(|q| seen.insert(q.text.clone())).collect();
            let hyps = &self.factors[fi].hypotheses;
            let likelihoods = reasoner.p_yes_many(ctx, &fresh, hyps).await;
            for (question, p_yes) in fresh.into_iter().zip(likelihoods) {
                let p_yes = p_yes?;
                answers_for(Role::Likelihood, "answer likelihood", p_yes.len(), hyps.len())?;
                for p in p_yes.values() {
                    checked(Role::Likelihood, "an answer likelihood", p, 1.0)?;
                }
                self.questions.push(QuestionEntry { question, factor: fi, p_yes, joins: None });
            }
        }
        Ok(())
    }

    /// Adds the plan of the currently best group of every factor, so that the library always
    /// holds a plan for the combination the posterior points to.
    async fn extend_library<R: Reasoner>(&mut self, reasoner: &R, ctx: Context<'_>) -> Result<(), ReasonerError> {
        if self.factors.len() < 2 {
            return Ok(());
        }
        let best = self.best_groups();
        let pref = self.factors.iter().zip(&best).fold(Candidate::Rules(Preference::new()), |p, (f, &g)| {
            f.hypotheses[f.representative(&f.groups[g])].over(&p)
        });
        let plan = reasoner.plan_for(ctx, &pref, None).await?;
        self.add_plan(reasoner, ctx, plan, pref).await?;
        Ok(())
    }

    /// Per factor, the group whose plan has the lowest expected disadvantage for that factor.
    fn best_groups(&self) -> Vec<usize> {
        (0..self.factors.len())
            .map(|fi| {
                let f = &self.factors[fi];
                let of = |g: &Group| self.rewards.disadvantage(fi, &f.weight, g.plan);
                (0..f.groups.len()).min_by(|&a, &b| of(&f.groups[a]).total_cmp(&of(&f.groups[b]))).unwrap_or(0)
            })
            .collect()
    }

    /// Σ_θ P(θ) DisAdv(ξ_j, θ) for every plan j. With several factors, max_ξ R(ξ, θ) is taken
    /// factor by factor, which equals the paper's definition whenever the library holds a
    /// perfect plan for θ and is conservative otherwise.
    pub fn expected_disadvantages(&self) -> Vec<f64> {
        let weights: Vec<&[f64]> = self.factors.iter().map(|f| &f.weight[..]).collect();
        self.rewards.disadvantages(&weights)
    }

    pub fn outcome(&self) -> Outcome {
        let eds = self.expected_disadvantages();
        let j = (0..eds.len()).min_by(|&a, &b| eds[a].total_cmp(&eds[b])).unwrap_or(0);
        Outcome {
            plan: self.plans[j].clone(),
            preference: self.plan_preferences[j].clone(),
            expected_disadvantage: eds[j],
        }
    }

    /// The plan made for the preference that was most probable before any question (the
    /// non-interactive answer).
    pub fn map_outcome(&self) -> Outcome {
        let j = self.map_plan;
        Outcome {
            plan: self.plans[j].clone(),
            preference: self.prior_map_preference(),
            expected_disadvantage: self.expected_disadvantages()[j],
        }
    }

    /// The most probable hypothesis of every factor under the prior, merged.
    fn prior_map_preference(&self) -> Candidate {
        self.factors.iter().fold(Candidate::Rules(Preference::new()), |p, f| {
            f.hypotheses[super::belief::first_max(0..f.prior.len(), &f.prior)].over(&p)
        })
    }

    pub fn asked_count(&self) -> usize {
        self.log.len()
    }

    /// Whether question `q` (or one with the same text) was asked.
    fn asked(&self, q: usize) -> bool {
        let text = &self.questions[q].question.text;
        self.log.iter().any(|e| e.question == q || self.questions[e.question].question.text == *text)
    }

    /// An entry's parts as the mixture takes them (through [`borrowed`]): (factor, P(yes |
    /// hypothesis) for each of its hypotheses).
    fn parts_of(&self, parts: &[usize]) -> Vec<(usize, Vec<f64>)> {
        parts.iter().map(|&i| (self.questions[i].factor, self.questions[i].p_yes.dense())).collect()
    }

    /// Questions about two or three categories at once. For each category, the learner's most
    /// informative question among those whose answer it nearly expects: nearly sure yes, those
    /// join as "are all of these so?"; nearly sure no, as "is at least one of these so?". When,
    /// as usual, every such category keeps its plain place, one answer settles them all. Each
    /// join is scored by its information gain, as a single question is.
    #[cfg(test)]
    fn joined_questions(&self) -> Vec<(Join, Vec<usize>, f64)> {
        self.joined_among(&self.scan(true))
    }

    /// [`Self::joined_questions`] from a scan made with pruning.
    fn joined_among(&self, scan: &Scan) -> Vec<(Join, Vec<usize>, f64)> {
        let mut out = Vec::new();
        let now = self.mixture.marginals();
        // The learner's chance of a yes to each question, worked out once for both kinds of join.
        let expected_yes = |q: usize| {
            let known = scan.expected_yes[q].get();
            if !known.is_nan() {
                return known;
            }
            let e = &self.questions[q];
            let p = e.p_yes.expected(&self.factors[e.factor].weight);
            scan.expected_yes[q].set(p);
            p
        };
        for mode in [Join::All, Join::Any] {
            let expected = self.candidates_among(scan, 0.0, |q| {
                let p = expected_yes(q);
                match mode {
                    Join::All => p >= LIKELY,
                    Join::Any => p <= 1.0 - LIKELY,
                }
            });
            // (question, its gain), one per factor
            let mut best: Vec<(usize, f64)> = self.best_per_factor(&expected).into_iter().flatten().collect();
            best.sort_by(|a, b| b.1.total_cmp(&a.1));
            best.truncate(JOINABLE);
            let n = best.len();
            for mask in 1u32..(1 << n) {
                let chosen: Vec<usize> = (0..n).filter(|i| mask & (1 << i) != 0).map(|i| best[i].0).collect();
                if (2..=MOST_PARTS).contains(&chosen.len()) {
                    let gain = self.mixture.information_gain_joined(
                        &self.factors,
                        &now,
                        mode,
                        &borrowed(&self.parts_of(&chosen)),
                    );
                    out.push((mode, chosen, gain));
                }
            }
        }
        out
    }

    /// Each factor's most informative question among `options` (on a tie, the first), if any.
    fn best_per_factor(&self, options: &[(usize, f64)]) -> Vec<Option<(usize, f64)>> {
        (0..self.factors.len())
            .map(|fi| {
                options
                    .iter()
                    .filter(|(q, _)| self.questions[*q].factor == fi)
                    .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
                    .copied()
            })
            .collect()
    }

    /// The entry for a question joining `parts`, made (and kept) the first time it is asked.
    fn joined_entry(&mut self, mode: Join, parts: Vec<usize>) -> usize {
        let texts: Vec<String> = parts.iter().map(|&i| self.questions[i].question.text.clone()).collect();
        let question = Question { text: joined::join(mode, &texts), query: None };
        if let Some(i) = self.questions.iter().position(|e| e.question == question) {
            return i;
        }
        let first = &self.questions[parts[0]];
        let entry =
            QuestionEntry { question, factor: first.factor, p_yes: first.p_yes.clone(), joins: Some((mode, parts)) };
        self.questions.push(entry);
        self.questions.len() - 1
    }

    /// The learner's chance that the person answers yes to entry `q`, under the posterior now.
    pub fn p_yes(&self, q: usize) -> f64 {
        self.p_yes_of(&self.offer_of(q))
    }

    /// Bayes' rule for an answer to entry `q`.
    fn update_for(&mut self, q: usize, yes: bool) {
        let (mode, parts) = self.answer_parts(&self.offer_of(q));
        self.mixture.update_joined_as(mode, &borrowed(&parts), yes);
    }

    /// Entry `q` as an offer.
    fn offer_of(&self, q: usize) -> Offer {
        match &self.questions[q].joins {
            None => Offer::Single(q),
            Some((mode, parts)) => Offer::Joined(*mode, parts.clone()),
        }
    }

    /// What the mixture takes for an answer to `offer`: a single question is a join of one part
    /// ("all of these", which for one part is that part).
    fn answer_parts(&self, offer: &Offer) -> (Join, Vec<(usize, Vec<f64>)>) {
        match offer {
            Offer::Single(q) => (Join::All, self.parts_of(&[*q])),
            Offer::Joined(mode, parts) => (*mode, self.parts_of(parts)),
        }
    }

    /// P(yes) to `offer` under the posterior now.
    fn p_yes_of(&self, offer: &Offer) -> f64 {
        let (mode, parts) = self.answer_parts(offer);
        self.mixture.p_yes_joined(mode, &borrowed(&parts))
    }

    /// The chance that, after its answer, some plan's expected disadvantage is at most ε, so
    /// that the learner stops; `now` is every factor's marginal now.
    /// `now_rows` is each factor's [`Rewards::row_disadvantages`] under `now`.
    ///
    /// Only whether the least disadvantage is within ε matters, so a factor the answer barely
    /// moves keeps its disadvantages from `now`: they differ from its new ones by at most how
    /// far its weights moved (the sum of the moves, as every reward gap is at most 1), and when
    /// that slack could decide the test the disadvantages are worked out exactly. The answer is
    /// always the one the exact sums give.
    fn ending_chance(&self, offer: &Offer, now: &[Vec<f64>], now_rows: &[Vec<f64>]) -> f64 {
        let epsilon = self.config.epsilon;
        let least =
            |per_row: &[&[f64]]| self.rewards.disadvantages_from(per_row).into_iter().fold(f64::INFINITY, f64::min);
        let ends = |weights: &[Vec<f64>]| {
            let mut slack = 0.0;
            let fresh: Vec<Option<Vec<f64>>> = (0..weights.len())
                .map(|f| {
                    let moved: f64 = weights[f].iter().zip(&now[f]).map(|(w, m)| (w - m).abs()).sum();
                    if moved <= BARELY_MOVED {
                        slack += moved;
                        None
                    } else {
                        Some(self.rewards.row_disadvantages(f, &weights[f]))
                    }
                })
                .collect();
            let per_row: Vec<&[f64]> = fresh.iter().zip(now_rows).map(|(d, now)| d.as_deref().unwrap_or(now)).collect();
            let near = least(&per_row);
            if slack == 0.0 || (near - epsilon).abs() > slack + ROUNDING {
                return near <= epsilon;
            }
            let exact: Vec<Vec<f64>> =
                (0..weights.len()).map(|f| self.rewards.row_disadvantages(f, &weights[f])).collect();
            least(&exact.iter().map(|d| &d[..]).collect::<Vec<_>>()) <= epsilon
        };
        let (mode, parts) = self.answer_parts(offer);
        let (p_yes, [yes, no]) = self.mixture.answer_marginals(now, mode, &borrowed(&parts));
        (if p_yes > 0.0 && ends(&yes) { p_yes } else { 0.0 }) + if p_yes < 1.0 && ends(&no) { 1.0 - p_yes } else { 0.0 }
    }

    /// `Some(reason)` when the learner should stop asking.
    pub fn stop_reason(&self) -> Option<StopReason> {
        // Whether any question is left does not depend on which are near the best.
        self.stop_unless(|| self.candidates_among(&self.scan(true), 0.0, |_| true)).err()
    }

    /// The stop test. The informative questions are needed only when the cheap tests (ε, the
    /// question cap) pass, so they come from `options` on demand and are returned for choosing.
    fn stop_unless(&self, options: impl FnOnce() -> Vec<(usize, f64)>) -> Result<Vec<(usize, f64)>, StopReason> {
        let ed = self.outcome().expected_disadvantage;
        if ed <= self.config.epsilon {
            return Err(StopReason::Confident { expected_disadvantage: ed, epsilon: self.config.epsilon });
        }
        if self.log.len() >= self.config.max_questions {
            return Err(StopReason::QuestionCap { asked: self.log.len(), expected_disadvantage: ed });
        }
        let options = options();
        if options.is_empty() {
            return Err(StopReason::NothingToAsk { expected_disadvantage: ed });
        }
        Ok(options)
    }

    /// The unasked single questions with their information gains, those above zero. With `prune`,
    /// only those that may be their factor's most informative or within `near_best` of the most
    /// informative of all: questions are taken in order of an upper bound on their gain, and one
    /// whose bound is below both its factor's best gain so far and (1 − `near_best`) times the
    /// best gain so far is skipped without computing the gain. Every factor's best question and
    /// every question near the best (what the choice and the joined questions use) are the same
    /// either way.
    #[cfg(test)]
    fn candidate_questions(&self, prune: bool) -> Vec<(usize, f64)> {
        self.candidates_among(&self.scan(prune), self.config.near_best, |_| true)
    }

    /// The single questions not asked yet.
    fn open_questions(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.questions.len()).filter(|&q| self.questions[q].joins.is_none() && !self.asked(q))
    }

    /// The open single questions in order of the bound on their gain (with `prune`; else in
    /// order), for one choice of question.
    fn scan(&self, prune: bool) -> Scan {
        let masses = self.mixture.group_masses(&self.factors);
        let mut open: Vec<(usize, f64)> = self
            .open_questions()
            .map(|q| {
                let e = &self.questions[q];
                (
                    q,
                    if prune {
                        self.mixture.information_gain_bound(&masses, e.factor, &e.p_yes)
                    } else {
                        f64::INFINITY
                    },
                )
            })
            .collect();
        open.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        let unknown = || (0..self.questions.len()).map(|_| Cell::new(f64::NAN)).collect();
        Scan { masses, open, gains: unknown(), expected_yes: unknown() }
    }

    /// [`Self::candidate_questions`] among the single questions `keep` accepts, keeping those
    /// within `near` of the best. A question is skipped on its bound before `keep` is asked,
    /// which changes nothing: a question `keep` refuses moves no best.
    fn candidates_among(&self, scan: &Scan, near: f64, keep: impl Fn(usize) -> bool) -> Vec<(usize, f64)> {
        let mut best = vec![0.0f64; self.factors.len()];
        let mut top = 0.0f64;
        let mut out = Vec::new();
        for &(q, bound) in &scan.open {
            let f = self.questions[q].factor;
            if bound <= 1e-9 || (bound + 1e-12 < best[f] && bound + 1e-12 < top * (1.0 - near)) || !keep(q) {
                continue;
            }
            let mut gain = scan.gains[q].get();
            if gain.is_nan() {
                gain = self.mixture.information_gain(&self.factors, &scan.masses, f, &self.questions[q].p_yes);
                scan.gains[q].set(gain);
            }
            if gain > 1e-9 {
                best[f] = best[f].max(gain);
                top = top.max(gain);
                out.push((q, gain));
            }
        }
        out
    }

    /// The factors' weights are the mixture's marginals.
    fn refresh_marginals(&mut self) {
        for fi in 0..self.factors.len() {
            self.factors[fi].weight = self.mixture.marginal(fi);
        }
    }

    /// The next question to ask, or `None` when the learner should stop.
    pub fn next_question(&mut self) -> Option<usize> {
        let prune = matches!(self.config.selection, Selection::InfoGain);
        let mut scanned = None;
        let options = self
            .stop_unless(|| {
                let scan = self.scan(prune);
                let options = self.candidates_among(&scan, self.config.near_best, |_| true);
                scanned = Some(scan);
                options
            })
            .ok()?;
        match self.config.selection {
            Selection::InfoGain => match self.choose(&options, scanned.as_ref()?)? {
                Offer::Single(q) => Some(q),
                Offer::Joined(mode, parts) => Some(self.joined_entry(mode, parts)),
            },
            Selection::Random { .. } => Some(self.rng.pick(&options).0),
        }
    }

    /// The question to ask among the informative single questions `options` and, when allowed,
    /// the joins: the most informative; or, with `near_best`, among those whose gain is within
    /// that share of the best, the one most likely to let the learner stop after its answer.
    fn choose(&self, options: &[(usize, f64)], scan: &Scan) -> Option<Offer> {
        let single = options.iter().max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0))).copied()?;
        let mut offers = vec![(Offer::Single(single.0), single.1)];
        if self.config.join_questions {
            let joined = self.joined_among(scan).into_iter().map(|(mode, parts, g)| (Offer::Joined(mode, parts), g));
            // The most informative join goes first only when it gains more than the best single.
            let mut joined: Vec<(Offer, f64)> = joined.collect();
            let top = (0..joined.len()).max_by(|&a, &b| joined[a].1.total_cmp(&joined[b].1));
            if let Some(top) = top.filter(|&t| joined[t].1 > single.1 + 1e-12) {
                offers.insert(0, joined.remove(top));
            }
            offers.extend(joined);
        }
        if self.config.near_best > 0.0 {
            let floor = offers[0].1 * (1.0 - self.config.near_best);
            let others = options.iter().filter(|o| o.0 != single.0 && o.1 >= floor);
            offers.extend(others.map(|&(q, g)| (Offer::Single(q), g)));
            let near: Vec<(Offer, f64)> = offers.into_iter().filter(|o| o.1 >= floor).collect();
            let now = self.mixture.marginals();
            let now_rows: Vec<Vec<f64>> = (0..now.len()).map(|f| self.rewards.row_disadvantages(f, &now[f])).collect();
            // On equal chances, the higher gain; on equal gains too, the one offered first.
            let mut best: Option<(f64, f64, Offer)> = None;
            for (offer, gain) in near {
                let chance = self.ending_chance(&offer, &now, &now_rows);
                if best.as_ref().is_none_or(|b| (chance, gain) > (b.0, b.1)) {
                    best = Some((chance, gain, offer));
                }
            }
            return best.map(|b| b.2);
        }
        offers.into_iter().next().map(|o| o.0)
    }

    /// Records the person's answer (`None` = skipped), updates the posterior and the library.
    pub async fn answer<R: Reasoner>(
        &mut self,
        reasoner: &R,
        ctx: Context<'_>,
        q: usize,
        answer: Option<Answer>,
    ) -> Result<(), ReasonerError> {
        self.log.push(LogEntry { question: q, answer, library_before: self.plans.len(), regrouped_from: None });
        if let Some(a) = answer {
            self.update_for(q, a == Answer::Yes);
            self.refresh_marginals();
        }
        let before = self.regroup_if_stale(reasoner, ctx).await?;
        if let Some(entry) = self.log.last_mut() {
            entry.regrouped_from = before;
        }
        self.extend_library(reasoner, ctx).await
    }

    /// A factor's groups hold the hypotheses that lead to the same placements with the other
    /// factors at their most probable rules. When an answer changes those, the groups are
    /// planned again: a conditional that counts another category's objects may now overflow
    /// where it did not, and the learner must be able to ask about it. Returns the groups it
    /// replaced, and the preference they were planned with.
    async fn regroup_if_stale<R: Reasoner>(
        &mut self,
        reasoner: &R,
        ctx: Context<'_>,
    ) -> Result<Option<(Vec<Vec<Group>>, Candidate)>, ReasonerError> {
        if self.factors.len() < 2 || self.map_preference() == self.grouped_with {
            return Ok(None);
        }
        let before = (self.factors.iter().map(|f| f.groups.clone()).collect(), self.grouped_with.clone());
        self.build_groups(reasoner, ctx).await?;
        self.build_questions(reasoner, ctx).await?;
        Ok(Some(before))
    }

    /// Takes back the last answer: the posterior and the library return exactly to before it.
    pub fn undo(&mut self) -> Option<usize> {
        let last = self.log.pop()?;
        self.rewards.truncate(last.library_before);
        self.plans.truncate(last.library_before);
        if let Some((groups, grouped_with)) = last.regrouped_from {
            for (f, groups) in self.factors.iter_mut().zip(groups) {
                f.groups = groups;
            }
            self.grouped_with = grouped_with;
        }
        self.plan_preferences.truncate(last.library_before);
        self.mixture = self.prior_mixture.clone();
        let replay: Vec<(usize, Answer)> = self.log.iter().filter_map(|e| e.answer.map(|a| (e.question, a))).collect();
        for (q, a) in replay {
            self.update_for(q, a == Answer::Yes);
        }
        self.refresh_marginals();
        Some(last.question)
    }

    /// A factor's groups as (description, posterior mass), most probable first. A group is
    /// described by its most probable hypothesis: its clauses, or its words after the `[text]` mark;
    /// one of the model's candidates after its provenance mark (`[read]`, `[+N]`), if any.
    pub fn candidates(&self, home: &Home, factor: usize) -> Vec<(String, f64)> {
        let f = &self.factors[factor];
        let described = |h: usize| {
            let text = f.hypotheses[h].describe(home);
            // The model's candidates form the one factor; their marks say what was not the model's.
            match self.provenance().mark(h).filter(|_| factor == 0) {
                Some(mark) => format!("{mark} {text}"),
                None => text,
            }
        };
        let mut out: Vec<(String, f64)> =
            f.groups.iter().map(|g| (described(f.representative(g)), f.group_mass(g))).collect();
        out.sort_by(|a, b| b.1.total_cmp(&a.1));
        out
    }
}

/// The open single questions for one choice of question, with what is worked out about them
/// (each at most once however many times the choice looks at it).
struct Scan {
    masses: GroupMasses,
    /// (question, upper bound on its gain), the highest bound first.
    open: Vec<(usize, f64)>,
    /// By question: its information gain, NaN until computed.
    gains: Vec<Cell<f64>>,
    /// By question: the learner's chance of a yes now, NaN until computed.
    expected_yes: Vec<Cell<f64>>,
}

/// A number a reasoner returned, checked to be finite and in [0, `max`]: a bad value is a
/// clear error naming the role, never a panic or a silent NaN further on.
fn checked(role: Role, what: &str, value: f64, max: f64) -> Result<f64, ReasonerError> {
    if value.is_finite() && (0.0..=max).contains(&value) {
        Ok(value)
    } else {
        let range = if max.is_finite() { format!("between 0 and {max}") } else { "finite and not negative".into() };
        Err(ReasonerError::new(role, ErrorKind::InvalidOutput, format!("{what} is {value}; it must be {range}")))
    }
}

/// A batched role's answers, checked to be one per candidate asked about.
fn answers_for(role: Role, what: &str, answered: usize, asked: usize) -> Result<(), ReasonerError> {
    if answered == asked {
        Ok(())
    } else {
        Err(ReasonerError::new(
            role,
            ErrorKind::InvalidOutput,
            format!("{} for {}", crate::words::count(answered, what), crate::words::count(asked, "candidate")),
        ))
    }
}

/// The reasoner's mixture prior, or one component holding every factor's own prior.
fn prior_mixture(components: &[crate::reasoner::Component], factors: &[FactorBelief]) -> Mixture {
    let normalized = |row: &[f64]| {
        let t: f64 = row.iter().sum();
        row.iter().map(|w| if t > 0.0 { w / t } else { 0.0 }).collect::<Vec<f64>>()
    };
    let usable: Vec<&crate::reasoner::Component> = components
        .iter()
        .filter(|c| c.weight > 0.0 && c.factor_weights.len() == factors.len())
        .filter(|c| {
            c.factor_weights
                .iter()
                .zip(factors)
                .all(|(w, f)| w.len() == f.hypotheses.len() && w.iter().sum::<f64>() > 0.0)
        })
        .collect();
    if usable.is_empty() {
        return Mixture::new(vec![1.0], vec![factors.iter().map(|f| f.prior.clone()).collect()]);
    }
    Mixture::new(
        normalized(&usable.iter().map(|c| c.weight).collect::<Vec<_>>()),
        usable.iter().map(|c| c.factor_weights.iter().map(|w| normalized(w)).collect()).collect(),
    )
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::fridge::Home;
    use crate::reasoner::embedded::{Embedded, EmbeddedConfig};
    use crate::user::{SimulatedUser, User};

    /// Runs an oracle session on every `step`-th case of the shipped `set` with the default
    /// settings, calling `check` with the case, the session and the question it chose, before
    /// that question is answered.
    fn on_every_question(set: &str, step: usize, mut check: impl FnMut(&crate::dataset::Case, &Session, usize)) {
        let home = Home::paper();
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(set);
        let cases = crate::dataset::load(&path, Home::paper()).unwrap();
        let rt = tokio::runtime::Builder::new_current_thread().build().unwrap();
        let reasoner = Embedded::new(EmbeddedConfig::default());
        for case in cases.iter().step_by(step) {
            let ctx =
                Context { home: Home::paper(), demonstrations: &case.demonstrations, scenario: &case.scenarios[0] };
            let mut session = rt.block_on(Session::prepare(&reasoner, ctx, LearnerConfig::default())).unwrap();
            let mut user = SimulatedUser::oracle(case.ground_truth(home).unwrap(), Home::paper());
            while let Some(q) = session.next_question() {
                check(case, &session, q);
                let answer = user.answer(&session.questions[q].question.text.clone()).unwrap();
                rt.block_on(session.answer(&reasoner, ctx, q, answer)).unwrap();
            }
        }
    }

    /// [`on_every_question`] on the shipped benchmark set, then the shipped households set.
    fn on_both_shipped_sets(step: usize, mut check: impl FnMut(&crate::dataset::Case, &Session, usize)) {
        for set in ["assets/benchmark-seed1.json", "assets/households-seed1.json"] {
            on_every_question(set, step, &mut check);
        }
    }

    /// Skipping questions by their bound changes nothing the learner uses: at every step of
    /// oracle sessions on shipped cases of every group, each factor's best question and its gain
    /// are the same with and without pruning, and pruning does skip questions.
    #[test]
    fn pruning_by_the_bound_keeps_every_factors_best_question() {
        let (mut steps, mut skipped) = (0, 0);
        on_every_question("assets/benchmark-seed1.json", 10, |case, session, _| {
            let (pruned, all) = (session.candidate_questions(true), session.candidate_questions(false));
            assert_eq!(session.best_per_factor(&pruned), session.best_per_factor(&all), "case {}", case.id);
            steps += 1;
            skipped += all.len() - pruned.len();
        });
        assert!(steps >= 10 && skipped > steps, "{steps} steps, {skipped} questions skipped");
    }

    /// The chance of a yes that the learner states before a question (and the benchmark
    /// records) is the one its update divides by: after a yes, each hypothesis of the asked
    /// factor has its probability times its likelihood over that chance, and after a no, times
    /// one minus its likelihood over one minus that chance (Bayes' rule). Joined questions'
    /// chances lie between 0 and 1 and are not those of their first part.
    #[test]
    fn the_stated_chance_of_a_yes_is_the_one_bayes_rule_uses() {
        let (mut singles, mut joins) = (0, 0);
        on_every_question("assets/households-seed1.json", 7, |case, session, q| {
            let p = session.p_yes(q);
            let entry = &session.questions[q];
            match &entry.joins {
                None => {
                    singles += 1;
                    let before = session.mixture.marginal(entry.factor);
                    for yes in [true, false] {
                        let mut after = session.clone();
                        after.update_for(q, yes);
                        let (chance, lik): (f64, Box<dyn Fn(f64) -> f64>) =
                            if yes { (p, Box::new(|l| l)) } else { (1.0 - p, Box::new(|l| 1.0 - l)) };
                        for (h, (b, a)) in before.iter().zip(after.mixture.marginal(entry.factor)).enumerate() {
                            let expected = b * lik(entry.p_yes.get(h)) / chance;
                            assert!((a - expected).abs() < 1e-9, "case {}: {} vs {expected}", case.id, a);
                        }
                    }
                }
                Some((_, parts)) => {
                    joins += 1;
                    let first = session.p_yes(parts[0]);
                    assert!((0.0..=1.0).contains(&p) && (p - first).abs() > 1e-9, "case {}: {p}", case.id);
                }
            }
        });
        assert!(singles >= 10 && joins >= 1, "{singles} single and {joins} joined questions checked");
    }

    /// The chance that answering `entry` of `session` (yes or no, by the learner's own chances)
    /// leaves some plan with an expected disadvantage of at most ε: updated on a copy and read
    /// from `outcome`, not from the choice's own arithmetic.
    fn chance_to_end(session: &Session, entry: usize) -> f64 {
        let p = session.p_yes(entry);
        [(true, p), (false, 1.0 - p)]
            .into_iter()
            .filter(|&(yes, chance)| {
                let mut after = session.clone();
                after.update_for(entry, yes);
                after.refresh_marginals();
                chance > 0.0 && after.outcome().expected_disadvantage <= after.config.epsilon
            })
            .map(|(_, chance)| chance)
            .sum()
    }

    /// The learner asks, among the questions whose gain is within `NEAR_BEST` of the most
    /// informative one's (single questions, unpruned, and joins), one that is the most likely to
    /// let it stop after its answer. The test counts the questions that are not the most
    /// informative, so that choosing by gain alone fails it.
    #[test]
    fn the_learner_asks_the_likeliest_to_end_of_the_nearly_most_informative_questions() {
        let (mut steps, mut not_the_most_informative) = (0, 0);
        on_both_shipped_sets(9, |case, session, q| {
            let singles = session.candidate_questions(false);
            let joins = session.joined_questions();
            let best = singles.iter().map(|s| s.1).chain(joins.iter().map(|j| j.2)).fold(0.0, f64::max);
            let floor = best * (1.0 - crate::learner::NEAR_BEST);
            let mut scratch = session.clone();
            let mut near: Vec<(usize, f64)> = singles.iter().copied().filter(|s| s.1 >= floor).collect();
            for (mode, parts, gain) in joins.iter().filter(|j| j.2 >= floor) {
                near.push((scratch.joined_entry(*mode, parts.clone()), *gain));
            }
            let gain = match &session.questions[q].joins {
                None => singles.iter().find(|s| s.0 == q).map(|s| s.1),
                Some((mode, parts)) => joins.iter().find(|j| j.0 == *mode && j.1 == *parts).map(|j| j.2),
            };
            let gain = gain.unwrap_or_else(|| panic!("case {}: the chosen question is not offered", case.id));
            assert!(gain >= floor - 1e-12, "case {}: gain {gain} below {floor}", case.id);
            let mine = chance_to_end(session, q);
            for &(other, _) in &near {
                let theirs = chance_to_end(&scratch, other);
                assert!(mine >= theirs - 1e-9, "case {}: chance {mine} to end, another has {theirs}", case.id);
            }
            steps += 1;
            not_the_most_informative += usize::from(gain < best - 1e-12);
        });
        assert!(
            steps >= 10 && not_the_most_informative >= 1,
            "{steps} steps, {not_the_most_informative} not the most informative"
        );
    }

    /// A joined question's parts are, for each category, its most informative question among
    /// those whose answer the learner nearly expects (yes for "are all of these so?", no for "is
    /// at least one so?"), for the categories whose such questions inform most. A category whose
    /// most informative question is uncertain still joins by its expected ones: the test counts
    /// those, so that joining only categories whose best question is expected fails it.
    #[test]
    fn a_join_takes_each_categorys_best_question_among_those_it_expects() {
        let (mut checked, mut widened) = (0, 0);
        on_both_shipped_sets(9, |case, session, _| {
            let all = session.candidate_questions(false);
            let overall = session.best_per_factor(&all);
            let joins = session.joined_questions();
            for mode in [Join::All, Join::Any] {
                let expected: Vec<(usize, f64)> = all
                    .iter()
                    .copied()
                    .filter(|&(q, _)| match mode {
                        Join::All => session.p_yes(q) >= LIKELY - 1e-9,
                        Join::Any => session.p_yes(q) <= 1.0 - LIKELY + 1e-9,
                    })
                    .collect();
                let mut tops: Vec<(usize, f64)> = session.best_per_factor(&expected).into_iter().flatten().collect();
                tops.sort_by(|a, b| b.1.total_cmp(&a.1));
                tops.truncate(JOINABLE);
                let mut want: Vec<usize> = tops.iter().map(|t| t.0).collect();
                let mut used: Vec<usize> =
                    joins.iter().filter(|j| j.0 == mode).flat_map(|j| j.1.iter().copied()).collect();
                want.sort();
                used.sort();
                used.dedup();
                if want.len() >= 2 {
                    assert_eq!(used, want, "case {}", case.id);
                    checked += 1;
                    widened += tops.iter().filter(|t| !overall.contains(&Some(**t))).count();
                } else {
                    assert!(used.is_empty(), "case {}", case.id);
                }
            }
        });
        assert!(checked >= 10 && widened >= 1, "{checked} joins checked, {widened} parts not their category's best");
    }
}
