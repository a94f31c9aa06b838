//! The embedded offline reasoner, the default: exact and deterministic, no network. It does not
//! sample a handful of guesses: it enumerates every rule of the preference language for every
//! category, keeps those consistent with the demonstrations, and weighs them by a prior over
//! rule kinds (`assets/prior.toml`, see `prior`) times how well they explain what was seen (`evidence`).

use std::collections::BTreeMap;

use super::prior::Prior;
use super::{
    Candidate, Context, ErrorKind, Factor, Hypothesis, HypothesisSpace, Meter, PlanFeedback, Provenance, Question,
    Reasoner, ReasonerError, Role, Usage, evidence,
};
use crate::fridge::{Category, Item, Location, LocationSet, Region};
use crate::likelihood::Likelihood;
use crate::plan::{Action, SemanticPlan};
use crate::preference::{Judges, Preference, Rule, RuleKind, all_rules, rewards};
use crate::question::Query;

/// P(a person answers a question against their own preference), as the answer model assumes
/// unless told otherwise: a careful person, one slip in fifty. A larger value makes the learner
/// ask again what it was already told; docs/engine.md shows the trade-off with real noise.
pub const DEFAULT_ANSWER_NOISE: f64 = 0.02;

/// P(one placement in a demonstration is a slip: the object put anywhere, whatever the person's
/// rule), as the evidence assumes unless told otherwise (docs/engine.md measures the choice).
pub const DEFAULT_DEMO_SLIP: f64 = 0.01;

/// Rules that need a slip to explain the demonstrations are dropped when their weight falls
/// below this share of their category's best: what only a string of slips explains cannot move
/// a decision, and the hypothesis space stays small.
const SLIP_PRUNE: f64 = 1e-4;

#[derive(Clone, Debug)]
pub struct EmbeddedConfig {
    pub prior: Prior,
    /// P(a person answers against their own preference): the answer model's noise.
    pub answer_noise: f64,
    /// `None`: the full factored hypothesis space. `Some(n)`: the n most probable complete
    /// preferences as one factor with a uniform prior, as the paper samples N candidates.
    pub candidates: Option<usize>,
    /// P(a demonstrated placement is a slip): the evidence's tolerance for a person's mistake.
    pub demo_slip: f64,
}

impl Default for EmbeddedConfig {
    fn default() -> Self {
        EmbeddedConfig {
            prior: Prior::household(),
            answer_noise: DEFAULT_ANSWER_NOISE,
            candidates: None,
            demo_slip: DEFAULT_DEMO_SLIP,
        }
    }
}

#[derive(Clone, Debug, Default)]
pub struct Embedded {
    pub config: EmbeddedConfig,
    meter: Meter,
}

impl Embedded {
    pub fn new(config: EmbeddedConfig) -> Embedded {
        Embedded { config, meter: Meter::default() }
    }

    /// Runs one role's work (`calls` answers at once), timing it on the meter.
    fn metered<T>(&self, role: Role, calls: usize, work: impl FnOnce() -> T) -> T {
        let started = std::time::Instant::now();
        let out = work();
        self.meter.record(role, calls as u64, started.elapsed(), 0, 0);
        out
    }

    /// Every rule of category `c` the evidence leaves in reach (every placement explained, or
    /// a few as slips), with normalized posterior weights given the evidence.
    fn category_hypotheses(
        &self,
        ctx: Context<'_>,
        demos: &[(crate::dataset::Demonstration, SemanticPlan)],
        c: Category,
    ) -> Vec<(Rule, f64)> {
        // Rules that behave alike with this catalog's objects are one hypothesis.
        let mut seen = std::collections::HashSet::new();
        let rules: Vec<Rule> =
            all_rules(ctx.home, c).into_iter().map(|r| r.canonical(ctx.home, c)).filter(|r| seen.insert(*r)).collect();
        let mut per_kind: BTreeMap<RuleKind, usize> = BTreeMap::new();
        for r in &rules {
            *per_kind.entry(r.kind()).or_default() += 1;
        }
        let mut standing: Vec<&crate::fridge::FridgeState> = ctx.demonstrations.iter().map(|d| &d.initial).collect();
        standing.push(&ctx.scenario.initial);
        let weighted: Vec<(Rule, f64, usize)> = rules
            .into_iter()
            .map(|r| {
                let prior = self.config.prior.rule_weight(r.kind(), per_kind[&r.kind()], ctx.home.taxonomy().len());
                let e = evidence::likelihood(ctx.home, c, &r, demos, &standing, self.config.demo_slip);
                (r, prior * e.likelihood, e.slips)
            })
            .filter(|(_, w, _)| *w > 0.0)
            .collect();
        // A rule that explains every placement stays however light; one that needs slips only
        // while it is within reach of the best.
        let best = weighted.iter().map(|(_, w, _)| *w).fold(0.0, f64::max);
        let mut weighted: Vec<(Rule, f64)> = weighted
            .into_iter()
            .filter(|(_, w, slips)| *slips == 0 || *w >= best * SLIP_PRUNE)
            .map(|(r, w, _)| (r, w))
            .collect();
        normalize(&mut weighted);
        weighted
    }

    /// Which hypotheses would move some of this scenario's objects away from the naive guess
    /// (each category at the half-shelf the demonstrations most often show it): the special
    /// rules that make a scenario discriminating. `moving[c][h]` for hypothesis h of category c.
    fn moving(
        &self,
        ctx: Context<'_>,
        per_category: &[(Category, Vec<(Rule, f64)>)],
    ) -> Result<Vec<Vec<bool>>, ReasonerError> {
        let base = per_category.iter().fold(Preference::new(), |p, (c, hyps)| p.with(*c, hyps[0].0));
        let naive_guess = crate::dataset::naive_guess(ctx.home, ctx.demonstrations);
        let habits = Embedded::habits(ctx);
        let tasks: Vec<(Category, Rule)> =
            per_category.iter().flat_map(|(c, hyps)| hyps.iter().map(|(r, _)| (*c, *r))).collect();
        let moved = shared_out(&tasks, PLAN_COST, |&(c, r)| match (r.kind(), naive_guess[c.index()].iter().next()) {
            (RuleKind::Specific, _) | (_, None) => Ok(false),
            (_, Some(naive)) => {
                let plan = self.plan_with(ctx, &base.with(c, r), None, &habits)?;
                Ok(plan.actions.iter().any(|a| ctx.home.category(a.object) == c && a.region != Region::Specific(naive)))
            }
        });
        let mut moved = moved.into_iter();
        per_category.iter().map(|(_, hyps)| moved.by_ref().take(hyps.len()).collect()).collect()
    }

    /// [`Embedded::habit`] of every category, for planning many candidates in one context.
    fn habits(ctx: Context<'_>) -> Vec<Vec<usize>> {
        ctx.home.categories().map(|c| Embedded::habit(ctx, c)).collect()
    }

    /// How often the evidence shows category `c` at each half-shelf: the planner's tie-break
    /// when a rule allows several places, so that plans agree with the habit seen.
    fn habit(ctx: Context<'_>, c: Category) -> Vec<usize> {
        let states = ctx.demonstrations.iter().map(|d| &d.final_state).chain(std::iter::once(&ctx.scenario.initial));
        category_counts(ctx, states, c)
    }
}

fn normalize(weighted: &mut [(Rule, f64)]) {
    let total: f64 = weighted.iter().map(|(_, w)| w).sum();
    if total > 0.0 {
        weighted.iter_mut().for_each(|(_, w)| *w /= total);
    }
}

/// Rounds of the mean-field approximation of the distinct-locations coupling; it settles in a few.
const COUPLING_ROUNDS: usize = 8;

/// Couples the categories through the prior that plain specific locations are distinct:
/// a mean-field approximation in which each category's `Specific(l)` weight is scaled by the
/// expected penalty from the other categories' current weights on `Specific(l)`. Exact joint
/// inference would multiply the factors together; this keeps them independent afterwards.
fn couple_specific_locations(base: &[(Category, Vec<(Rule, f64)>)], shared: f64) -> Vec<(Category, Vec<(Rule, f64)>)> {
    let specific_mass = |hyps: &[(Rule, f64)], l: Location| -> f64 {
        hyps.iter().filter(|(r, _)| *r == Rule::Specific(l)).map(|(_, w)| w).sum()
    };
    let mut current: Vec<(Category, Vec<(Rule, f64)>)> = base.to_vec();
    for _ in 0..COUPLING_ROUNDS {
        let next: Vec<(Category, Vec<(Rule, f64)>)> = base
            .iter()
            .enumerate()
            .map(|(ci, (c, hyps))| {
                let mut hyps = hyps.clone();
                for (r, w) in hyps.iter_mut() {
                    if let Rule::Specific(l) = *r {
                        for (di, (_, other)) in current.iter().enumerate() {
                            if di != ci {
                                *w *= 1.0 - (1.0 - shared) * specific_mass(other, l);
                            }
                        }
                    }
                }
                normalize(&mut hyps);
                (*c, hyps)
            })
            .collect();
        current = next;
    }
    for (_, hyps) in current.iter_mut() {
        hyps.retain(|(_, w)| *w > 0.0);
        hyps.sort_by(|a, b| b.1.total_cmp(&a.1));
    }
    current
}

/// How many objects of category `c` the given states show at each half-shelf.
fn category_counts<'a>(
    ctx: Context<'_>,
    states: impl Iterator<Item = &'a crate::fridge::FridgeState>,
    c: Category,
) -> Vec<usize> {
    let mut counts = vec![0usize; ctx.home.layout.len()];
    for s in states {
        for (l, it) in s.items() {
            if ctx.home.category(it.object) == c {
                counts[l.index()] += 1;
            }
        }
    }
    counts
}

/// The n most probable complete preferences from independent per-category weights.
fn top_joint(per_category: &[(Category, Vec<(Rule, f64)>)], n: usize) -> Vec<(Preference, f64)> {
    let mut beam = vec![(Preference::new(), 1.0)];
    for (c, hyps) in per_category {
        let mut next: Vec<(Preference, f64)> =
            beam.iter().flat_map(|(p, w)| hyps.iter().take(n).map(move |(r, wr)| (p.with(*c, *r), w * wr))).collect();
        next.sort_by(|a, b| b.1.total_cmp(&a.1));
        next.truncate(n);
        beam = next;
    }
    beam
}

/// The case cannot be reasoned about as given (the engine itself does not fail otherwise).
fn failed(role: Role, message: impl Into<String>) -> ReasonerError {
    ReasonerError::new(role, ErrorKind::Input, message)
}

/// The roles' work, done at once (the engine never waits on anything).
impl Embedded {
    fn propose_now(&self, ctx: Context<'_>) -> Result<HypothesisSpace, ReasonerError> {
        let demos = ctx
            .demonstrations
            .iter()
            .enumerate()
            .map(|(i, d)| {
                d.as_plan(ctx.home)
                    .map(|p| (d.clone(), p))
                    .map_err(|e| failed(Role::Propose, format!("demonstration {i}: {e}")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut per_category = Vec::new();
        for c in ctx.home.categories() {
            let hyps = self.category_hypotheses(ctx, &demos, c);
            if hyps.is_empty() {
                let c = ctx.home.category_name(c);
                // With slips allowed every rule keeps some weight, so this is the infallible
                // evidence's refusal, and the flag that asked for it is named.
                let why = if self.config.demo_slip > 0.0 {
                    "even with slips".to_string()
                } else {
                    "(--demo-slip 0 takes every placement as intended)".to_string()
                };
                return Err(failed(Role::Propose, format!("no rule for {c} explains the demonstrations {why}")));
            }
            per_category.push((c, hyps));
        }
        let mut per_category = couple_specific_locations(&per_category, self.config.prior.shared_location);
        let prior = &self.config.prior;
        let rows: Vec<Vec<(Rule, f64)>> = per_category.iter().map(|(_, hyps)| hyps.clone()).collect();
        let eligible: Vec<bool> = per_category
            .iter()
            .map(|(c, _)| ctx.scenario.objects_to_put_away.iter().any(|&o| ctx.home.category(o) == *c))
            .collect();
        let moving = if prior.discriminating > 0.0 { self.moving(ctx, &per_category)? } else { Vec::new() };
        let mut components = prior.components(&rows, &eligible, &moving);
        if components.len() == 1 {
            components.clear();
        }
        if !components.is_empty() {
            // Each hypothesis' own prior becomes its marginal under the mixture.
            let total: f64 = components.iter().map(|c| c.weight).sum();
            for (ci, (_, hyps)) in per_category.iter_mut().enumerate() {
                for (h, (_, w)) in hyps.iter_mut().enumerate() {
                    *w = components.iter().map(|c| c.weight * c.factor_weights[ci][h]).sum::<f64>() / total;
                }
            }
        }
        let factors = match self.config.candidates {
            None => per_category
                .into_iter()
                .map(|(c, hyps)| Factor {
                    label: ctx.home.category_name(c).to_string(),
                    hypotheses: hyps
                        .into_iter()
                        .map(|(r, w)| Hypothesis { candidate: Preference::single(c, r).into(), prior: w })
                        .collect(),
                })
                .collect::<Vec<_>>(),
            Some(n) => {
                for (_, hyps) in per_category.iter_mut() {
                    hyps.sort_by(|a, b| b.1.total_cmp(&a.1));
                }
                let joint = top_joint(&per_category, n.max(1));
                let uniform = 1.0 / joint.len() as f64;
                vec![Factor {
                    label: "preference".into(),
                    hypotheses: joint
                        .into_iter()
                        .map(|(p, _)| Hypothesis { candidate: p.into(), prior: uniform })
                        .collect(),
                }]
            }
        };
        let components = if self.config.candidates.is_some() { Vec::new() } else { components };
        Ok(HypothesisSpace { factors, components, provenance: Provenance::Engine })
    }

    pub fn plan_now(
        &self,
        ctx: Context<'_>,
        pref: &Preference,
        feedback: Option<&PlanFeedback>,
    ) -> Result<SemanticPlan, ReasonerError> {
        self.plan_with(ctx, pref, feedback, &Embedded::habits(ctx))
    }

    /// [`Embedded::plan_now`] with the context's [`Embedded::habits`] worked out.
    fn plan_with(
        &self,
        ctx: Context<'_>,
        pref: &Preference,
        feedback: Option<&PlanFeedback>,
        habits: &[Vec<usize>],
    ) -> Result<SemanticPlan, ReasonerError> {
        let home = ctx.home;
        // A next-to rule is easiest to honour once its anchor category is in the fridge.
        let anchors: Vec<Category> =
            pref.rules().filter_map(|(_, r)| if let Rule::NextTo(d) = r { Some(d) } else { None }).collect();
        let mut order = ctx.scenario.objects_to_put_away.clone();
        order.sort_by_key(|&o| {
            let c = home.category(o);
            (!anchors.contains(&c), matches!(pref.rule(c), Some(Rule::NextTo(_))))
        });
        // With feedback, the room the world model reported, used up as this plan fills it, and
        // the width of each category's objects still to place.
        let mut room = feedback.map(|fb| fb.room.clone());
        let mut pending = vec![0.0f64; home.taxonomy().len()];
        order.iter().for_each(|&o| pending[home.category(o).index()] += home.get(o).width);
        let mut state = ctx.scenario.initial.clone();
        let mut actions = Vec::with_capacity(order.len());
        for object in order {
            let c = home.category(object);
            let mut allowed = pref.rule(c).map_or(home.all_places(), |r| r.allowed(home, c, object, &state));
            if let (Some(fb), Some(room)) = (feedback, room.as_ref()) {
                let untried = |set: LocationSet| -> LocationSet {
                    set.iter().filter(|&l| !fb.did_not_fit.contains(&(object, l))).collect()
                };
                // Move to another allowed place when one is left, leaving free the places others
                // need; when every allowed place is full, to the roomiest other place (in the
                // fridge, though not where wanted).
                let fits = untried(allowed);
                let spare: LocationSet = fits.iter().filter(|&l| !fb.keep_free.contains(l)).collect();
                if !spare.is_empty() {
                    allowed = spare;
                } else if !fits.is_empty() {
                    allowed = fits;
                } else if let Some(roomiest) =
                    untried(home.all_places()).iter().max_by(|a, b| room[a.index()].total_cmp(&room[b.index()]))
                {
                    allowed = LocationSet::single(roomiest);
                }
            }
            // Among the places left: one with room for the rest of the category (when the room is
            // known), then the habit seen in the evidence.
            let habit = &habits[c.index()];
            let roomy = |l: Location| room.as_ref().is_none_or(|r| r[l.index()] + 1e-9 >= pending[c.index()]);
            let at = allowed
                .iter()
                .max_by_key(|&l| (roomy(l), habit[l.index()], std::cmp::Reverse(l.index())))
                .unwrap_or(Location(0));
            let width = home.get(object).width;
            if let Some(r) = room.as_mut() {
                r[at.index()] -= width;
            }
            pending[c.index()] -= width;
            state.add(at, Item { object, position: None });
            actions.push(Action { object, region: Region::Specific(at) });
        }
        Ok(SemanticPlan { actions })
    }

    fn questions_now(
        &self,
        ctx: Context<'_>,
        a: &Preference,
        b: &Preference,
        max: usize,
    ) -> Result<Vec<Question>, ReasonerError> {
        let mut out = Vec::new();
        for c in ctx.home.categories() {
            let (Some(ra), Some(rb)) = (a.rule(c), b.rule(c)) else { continue };
            if ra == rb {
                continue;
            }
            for q in Query::all_for(ctx.home, c) {
                if out.len() >= max {
                    return Ok(out);
                }
                if q.truth(ctx.home, &ra) != q.truth(ctx.home, &rb) {
                    out.push(Question::from_query(ctx.home, q));
                }
            }
        }
        Ok(out)
    }

    /// The whole question language about the candidates' categories, less the questions
    /// every candidate answers alike. `None` when a candidate is free text. Each candidate's
    /// rule is put in canonical form once per category, and the questions are shared out among
    /// the machine's cores.
    fn every_question_now(&self, ctx: Context<'_>, candidates: &[Candidate]) -> Option<Vec<Question>> {
        let home = ctx.home;
        let rules: Vec<&Preference> = candidates.iter().map(Candidate::rules).collect::<Option<_>>()?;
        let mut out = Vec::new();
        for c in home.categories().filter(|&c| rules.iter().any(|p| p.rule(c).is_some())) {
            let index = RulesByPlace::new(home, canonical_rules(home, &rules, c));
            let tells_apart = |q: &Query| match index.answers(home, q) {
                Answers::Every(all) => all.iter().any(|a| *a != all[0]),
                Answers::Some(some) => {
                    let no = (some.len() < rules.len()).then_some(Some(false));
                    let mut answers = some.iter().map(|s| s.1).chain(no);
                    let first = answers.next();
                    answers.any(|a| Some(a) != first)
                }
            };
            let all = Query::all_for(home, c);
            let kept = shared_out(&all, rules.len(), tells_apart);
            out.extend(all.into_iter().zip(kept).filter(|(_, k)| *k).map(|(q, _)| Question::from_query(home, q)));
        }
        Some(out)
    }

    fn p_yes_now(&self, ctx: Context<'_>, question: &Question, pref: &Preference) -> f64 {
        self.likelihood(question.meaning(ctx.home).and_then(|q| q.truth_for(ctx.home, pref)))
    }

    /// P(yes) of a person whose truthful answer is `truth` (`None`: the question is not about
    /// anything their preference decides).
    fn likelihood(&self, truth: Option<bool>) -> f64 {
        let eta = self.config.answer_noise;
        match truth {
            Some(true) => 1.0 - eta,
            Some(false) => eta,
            None => 0.5,
        }
    }

    /// [`Embedded::p_yes_now`] for every question and preference: each preference's rule for a
    /// category is put in canonical form once for all the questions about that category, a
    /// question about one place is worked out only for the rules that name it or none (every
    /// other rule answers no), and the questions are shared out among the machine's cores.
    fn p_yes_many_now(&self, ctx: Context<'_>, questions: &[Question], prefs: &[&Preference]) -> Vec<Likelihood> {
        let home = ctx.home;
        let meanings: Vec<Option<Query>> = questions.iter().map(|q| q.meaning(home)).collect();
        let mut rules: Vec<Option<RulesByPlace>> = home.categories().map(|_| None).collect();
        for c in meanings.iter().flatten().map(Query::category) {
            rules[c.index()].get_or_insert_with(|| RulesByPlace::new(home, canonical_rules(home, prefs, c)));
        }
        let one = |meaning: &Option<Query>| {
            let Some(q) = meaning else { return Likelihood::new(&vec![self.likelihood(None); prefs.len()]) };
            let Some(rules) = &rules[q.category().index()] else {
                // Every question's category is indexed above; this is the long way round.
                return Likelihood::new(
                    &prefs.iter().map(|p| self.likelihood(q.truth_for(home, p))).collect::<Vec<_>>(),
                );
            };
            match rules.answers(home, q) {
                Answers::Every(all) => {
                    Likelihood::new(&all.into_iter().map(|a| self.likelihood(a)).collect::<Vec<_>>())
                }
                Answers::Some(some) => Likelihood::with_default(
                    prefs.len(),
                    self.likelihood(Some(false)),
                    some.into_iter().map(|(h, a)| (h, self.likelihood(a))).collect(),
                ),
            }
        };
        shared_out(&meanings, prefs.len(), one)
    }
}

/// One category's candidate rules in canonical form, indexed by their kind and the places
/// they name ([`Rule::anchors`]).
struct RulesByPlace {
    canonical: Vec<Option<Rule>>,
    /// Per kind of rule and place (at `kind × places + place`), the candidates whose rule is
    /// of that kind and names it.
    naming: Vec<Vec<usize>>,
    places: usize,
    /// The candidates with no rule for the category.
    absent: Vec<usize>,
}

impl RulesByPlace {
    fn new(home: &crate::fridge::Home, canonical: Vec<Option<Rule>>) -> RulesByPlace {
        let places = home.places().count();
        let mut naming = vec![Vec::new(); RuleKind::ALL.len() * places];
        let mut absent = Vec::new();
        for (h, rule) in canonical.iter().enumerate() {
            match rule {
                None => absent.push(h),
                Some(r) => {
                    for l in r.anchors().into_iter().flatten() {
                        naming[r.kind() as usize * places + l.index()].push(h);
                    }
                }
            }
        }
        RulesByPlace { canonical, naming, places, absent }
    }

    /// The candidates whose rule could make true a question about `at` that only rules of
    /// `kinds` can make true ([`Query::anchor`]), in order.
    fn could_say_yes(&self, at: Location, kinds: &[RuleKind]) -> Vec<usize> {
        let naming = |k: RuleKind| self.naming.get(k as usize * self.places + at.index());
        let mut out: Vec<usize> = kinds.iter().filter_map(|&k| naming(k)).flatten().copied().collect();
        out.sort_unstable();
        out
    }

    /// Every candidate's answer to `q`, unless it is one about one place: then only those of
    /// the candidates that could say yes or have no rule, in order (every other says no).
    fn answers(&self, home: &crate::fridge::Home, q: &Query) -> Answers {
        let answer = |h: usize| self.canonical[h].map(|r| q.truth_of_canonical(home, r));
        match q.anchor() {
            None => Answers::Every((0..self.canonical.len()).map(answer).collect()),
            Some((at, kinds)) => {
                let mut worked_out = self.could_say_yes(at, kinds);
                worked_out.extend(&self.absent);
                worked_out.sort_unstable();
                Answers::Some(worked_out.into_iter().map(|h| (h, answer(h))).collect())
            }
        }
    }
}

/// One question's truthful answers under a category's candidate rules (`None`: no rule).
enum Answers {
    Every(Vec<Option<bool>>),
    /// The candidates worked out, in order; every other answers no.
    Some(Vec<(usize, Option<bool>)>),
}

/// Each preference's rule for category `c` in canonical form (`None` where it has none).
fn canonical_rules(home: &crate::fridge::Home, prefs: &[&Preference], c: Category) -> Vec<Option<Rule>> {
    prefs.iter().map(|p| p.rule(c).map(|r| r.canonical(home, c))).collect()
}

/// `work` on each of `items`, in order, the items shared out among the machine's cores when
/// there is enough to share (`cost` is the work per item, in the units of [`SHARED_OUT_FROM`]).
fn shared_out<I: Sync, T: Send>(items: &[I], cost: usize, work: impl Fn(&I) -> T + Sync) -> Vec<T> {
    if items.len() < 2 || items.len() * cost < SHARED_OUT_FROM || cores() < 2 {
        return items.iter().map(&work).collect();
    }
    let cores = cores();
    let chunk = items.len().div_ceil(cores);
    std::thread::scope(|s| {
        let work = &work;
        let parts: Vec<_> =
            items.chunks(chunk).map(|part| s.spawn(move || part.iter().map(work).collect::<Vec<T>>())).collect();
        parts.into_iter().flat_map(|p| p.join().unwrap_or_else(|e| std::panic::resume_unwind(e))).collect()
    })
}

/// The machine's cores, found once: finding them reads the control-group files, which costs
/// more than a small batch of work.
fn cores() -> usize {
    static CORES: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, usize::from))
}

/// Below this much work (questions × candidates), sharing out costs more than it saves.
const SHARED_OUT_FROM: usize = 20_000;

/// Planning one candidate costs about this many of [`SHARED_OUT_FROM`]'s units.
const PLAN_COST: usize = 200;

/// Each role runs the work at once and meters it.
impl Reasoner for Embedded {
    async fn propose(&self, ctx: Context<'_>) -> Result<HypothesisSpace, ReasonerError> {
        self.metered(Role::Propose, 1, || self.propose_now(ctx))
    }

    async fn plan(
        &self,
        ctx: Context<'_>,
        pref: &Preference,
        feedback: Option<&PlanFeedback>,
    ) -> Result<SemanticPlan, ReasonerError> {
        self.metered(Role::Plan, 1, || self.plan_now(ctx, pref, feedback))
    }

    async fn score(
        &self,
        ctx: Context<'_>,
        plan: &SemanticPlan,
        prefs: &[&Preference],
    ) -> Result<Vec<f64>, ReasonerError> {
        self.metered(Role::Score, prefs.len(), || Ok(rewards(ctx.home, prefs, &ctx.scenario.initial, plan)))
    }

    async fn plan_many(&self, ctx: Context<'_>, candidates: &[Candidate]) -> Vec<Result<SemanticPlan, ReasonerError>> {
        let habits = Embedded::habits(ctx);
        self.metered(Role::Plan, candidates.len(), || {
            shared_out(candidates, PLAN_COST, |c| {
                self.plan_with(ctx, super::rules_only(Role::Plan, [c])?[0], None, &habits)
            })
        })
    }

    async fn score_many(
        &self,
        ctx: Context<'_>,
        plans: &[&SemanticPlan],
        factors: &[&[Candidate]],
    ) -> Result<Vec<Vec<Vec<f64>>>, ReasonerError> {
        let prefs: Vec<Vec<&Preference>> =
            factors.iter().map(|f| super::rules_only(Role::Score, f.iter())).collect::<Result<_, _>>()?;
        let per_plan: usize = prefs.iter().map(Vec::len).sum();
        let judges: Vec<Judges> = prefs.iter().map(|p| Judges::new(ctx.home, p)).collect();
        Ok(self.metered(Role::Score, plans.len() * per_plan, || {
            shared_out(plans, per_plan, |plan| Judges::rewards_of_each(&judges, ctx.home, &ctx.scenario.initial, plan))
        }))
    }

    async fn questions(
        &self,
        ctx: Context<'_>,
        a: &Preference,
        b: &Preference,
        max: usize,
    ) -> Result<Vec<Question>, ReasonerError> {
        self.metered(Role::Questions, 1, || self.questions_now(ctx, a, b, max))
    }

    async fn p_yes(
        &self,
        ctx: Context<'_>,
        question: &Question,
        prefs: &[&Preference],
    ) -> Result<Vec<f64>, ReasonerError> {
        self.metered(Role::Likelihood, prefs.len(), || {
            Ok(prefs.iter().map(|p| self.p_yes_now(ctx, question, p)).collect())
        })
    }

    async fn p_yes_many(
        &self,
        ctx: Context<'_>,
        questions: &[Question],
        candidates: &[Candidate],
    ) -> Vec<Result<Likelihood, ReasonerError>> {
        match super::rules_only(Role::Likelihood, candidates) {
            Ok(prefs) => self
                .metered(Role::Likelihood, questions.len() * prefs.len(), || {
                    self.p_yes_many_now(ctx, questions, &prefs)
                })
                .into_iter()
                .map(Ok)
                .collect(),
            Err(e) => questions.iter().map(|_| Err(e.clone())).collect(),
        }
    }

    async fn every_question(
        &self,
        ctx: Context<'_>,
        candidates: &[Candidate],
    ) -> Result<Option<Vec<Question>>, ReasonerError> {
        self.metered(Role::Questions, 1, || Ok(self.every_question_now(ctx, candidates)))
    }

    fn usage(&self) -> Usage {
        self.meter.snapshot()
    }
}
