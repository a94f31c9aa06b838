//! The planner benchmark: five task planners side by side on every scenario of a dataset, for
//! a given preference per case. Reported per method and level: the share of objects with a
//! collision-free placement, and the share placed where the preference allows (judged
//! placement by placement, in the order placed). Writes per-case placements in the
//! `planner.json` shape so that feasibility can be checked again outside this program.

use std::collections::BTreeMap;
use std::time::Instant;

use serde::Serialize;

use crate::dataset::{Case, Scenario};
use crate::fridge::{Home, LocationSet, ObjectId};
use crate::generator::planner::Level;
use crate::preference::{Preference, judge};
use crate::reasoner::{Context, Reasoner, ReasonerError};
use crate::world::{Placement, World, WorldError, complete, default_planner, grounding, refine};

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum PlannerMethod {
    /// Beam search over every half-shelf, the preference ignored.
    FeasibilityOnly,
    /// The reasoner's semantic plan straight to coordinates, no feedback.
    PreferenceOnly,
    /// Beam search plus refinement with feedback (the paper's planner).
    Apricot,
    /// The complete search of `world::complete`.
    Complete,
    /// The planner the console and the commands use (`world::default_planner`): the complete
    /// search within its budget, beam search with refinement where that runs out.
    Default,
}

impl PlannerMethod {
    pub const ALL: [PlannerMethod; 5] = [
        PlannerMethod::FeasibilityOnly,
        PlannerMethod::PreferenceOnly,
        PlannerMethod::Apricot,
        PlannerMethod::Complete,
        PlannerMethod::Default,
    ];

    pub fn name(self) -> &'static str {
        match self {
            PlannerMethod::FeasibilityOnly => "feasibility-only",
            PlannerMethod::PreferenceOnly => "preference-only",
            PlannerMethod::Apricot => "apricot",
            PlannerMethod::Complete => "complete",
            PlannerMethod::Default => "default",
        }
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct PlacementOut {
    pub object: String,
    pub location: String,
    pub x: f64,
    pub y: f64,
    pub width: f64,
    pub height: f64,
    /// Whether this placement satisfies the preference planned for when it is made.
    pub satisfies: bool,
    /// The same, judged against the case's ground truth.
    pub satisfies_truth: bool,
    /// Whether it is collision-free, inside the fridge and inside its half-shelf, checked here
    /// again against everything placed before it.
    pub feasible: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct PlannerCase {
    pub id: String,
    pub scenario: usize,
    pub level: String,
    pub placements: Vec<PlacementOut>,
    pub unplaced: Vec<String>,
    /// Only for `complete` and `default`: whether the complete search was exhaustive.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exhaustive: Option<bool>,
    pub seconds: f64,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct MethodCases {
    pub cases: Vec<PlannerCase>,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct PlannerResults {
    pub methods: BTreeMap<String, MethodCases>,
}

/// What a method made of one scenario.
pub struct Outcome {
    pub placements: Vec<Placement>,
    pub unplaced: Vec<ObjectId>,
    /// Only for `complete` and `default`: whether the complete search was exhaustive.
    pub exhaustive: Option<bool>,
}

/// One method's plan for one scenario.
pub async fn run(
    method: PlannerMethod,
    reasoner: &impl Reasoner,
    home: &Home,
    case: &Case,
    scenario: &Scenario,
    preference: &Preference,
) -> Result<Outcome, PlanError> {
    let world = World::from_state(home, &scenario.initial)?;
    let ctx = Context { home, demonstrations: &case.demonstrations, scenario };
    let (placements, unplaced, exhaustive) = match method {
        PlannerMethod::FeasibilityOnly => {
            let steps: Vec<(ObjectId, LocationSet)> =
                scenario.objects_to_put_away.iter().map(|&o| (o, home.all_places())).collect();
            let g = grounding::ground_steps(&world, home, &steps, grounding::BEAM, grounding::SAMPLES);
            (g.placements, g.unplaced, None)
        }
        PlannerMethod::PreferenceOnly => {
            let plan = reasoner.plan(ctx, preference, None).await?;
            let g = grounding::ground(&world, home, &plan, grounding::BEAM, grounding::SAMPLES);
            (g.placements, g.unplaced, None)
        }
        PlannerMethod::Apricot => {
            let r = refine::plan_and_ground(reasoner, ctx, &(*preference).into(), &world, refine::ATTEMPTS).await?;
            (r.grounded.placements, r.grounded.unplaced, None)
        }
        PlannerMethod::Complete => {
            let hint = reasoner.plan(ctx, preference, None).await?;
            let r = complete::plan(
                &world,
                home,
                preference,
                &scenario.objects_to_put_away,
                Some(&hint),
                complete::NODE_BUDGET,
            );
            let exhaustive = r.verdict == complete::Verdict::Optimal;
            (r.placements, r.unplaced, Some(exhaustive))
        }
        PlannerMethod::Default => {
            let r =
                default_planner::plan(reasoner, ctx, &(*preference).into(), &world, default_planner::BUDGET).await?;
            let exhaustive = matches!(r.made, default_planner::Made::Complete { .. });
            (r.placements, r.unplaced, Some(exhaustive))
        }
    };
    Ok(Outcome { placements, unplaced, exhaustive })
}

#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error("the scenario's fridge: {0}")]
    World(#[from] WorldError),
    #[error(transparent)]
    Reasoner(#[from] ReasonerError),
}

/// The record of one method's plan: positions, and whether each placement satisfies the
/// preference when made.
pub fn record(
    home: &Home,
    case: &Case,
    si: usize,
    level: &str,
    preference: &Preference,
    outcome: &Outcome,
    seconds: f64,
) -> PlannerCase {
    let Outcome { placements, unplaced, exhaustive } = outcome;
    let initial = &case.scenarios[si].initial;
    let plan = crate::world::as_plan(placements);
    let verdicts = judge(home, preference, initial, &plan);
    let truth = case
        .ground_truth(home)
        .map(|t| judge(home, &t, initial, &plan))
        .unwrap_or_else(|_| vec![None; plan.actions.len()]);
    let feasible = feasibility(home, initial, placements);
    PlannerCase {
        id: case.id.clone(),
        scenario: si,
        level: level.to_string(),
        placements: placements
            .iter()
            .zip(verdicts)
            .zip(truth.into_iter().zip(feasible))
            .map(|((p, v), (t, f))| PlacementOut {
                object: home.name(p.object).to_string(),
                location: home.place_name(p.location).to_string(),
                x: p.rect.x,
                y: p.rect.y,
                width: p.rect.w,
                height: p.rect.h,
                satisfies: v == Some(true),
                satisfies_truth: t == Some(true),
                feasible: f,
            })
            .collect(),
        unplaced: unplaced.iter().map(|&o| home.name(o).to_string()).collect(),
        exhaustive: *exhaustive,
        seconds,
    }
}

/// Per placement, in order: whether it fits where it was put, given the fridge and everything
/// placed before it, and stays inside its named half-shelf.
fn feasibility(home: &Home, initial: &crate::fridge::FridgeState, placements: &[Placement]) -> Vec<bool> {
    let Ok(mut world) = World::from_state(home, initial) else {
        return vec![false; placements.len()];
    };
    placements
        .iter()
        .map(|p| {
            let area = world.area(p.location);
            let inside = p.rect.x >= area.left - 1e-9
                && p.rect.x + p.rect.w <= area.right + 1e-9
                && (p.rect.y - area.floor).abs() < 1e-9;
            let ok = inside && world.fits(&p.rect);
            world.placed.push(*p);
            ok
        })
        .collect()
}

/// Runs every method on every scenario, case i planned for `preferences[i]`.
pub async fn bench(
    cases: &[Case],
    levels: &std::collections::HashMap<String, Level>,
    methods: &[PlannerMethod],
    reasoner: &impl Reasoner,
    home: &Home,
    preferences: &[Preference],
) -> Result<PlannerResults, (String, PlanError)> {
    let mut results = PlannerResults::default();
    let scenarios: usize = cases.iter().map(|c| c.scenarios.len()).sum();
    let bar = super::progress::Progress::new(methods.len() * scenarios);
    for &method in methods {
        let out = results.methods.entry(method.name().to_string()).or_default();
        for (case, preference) in cases.iter().zip(preferences) {
            let level = levels.get(&case.id).map_or("all", |l| l.name());
            for (si, scenario) in case.scenarios.iter().enumerate() {
                bar.at(format!("{}: case {} scenario {si}", method.name(), case.id));
                let start = Instant::now();
                let outcome = run(method, reasoner, home, case, scenario, preference)
                    .await
                    .map_err(|e| (format!("case {} scenario {si}: {}", case.id, method.name()), e))?;
                let seconds = start.elapsed().as_secs_f64();
                out.cases.push(record(home, case, si, level, preference, &outcome, seconds));
            }
        }
    }
    Ok(results)
}

/// Per method and level: objects, % with a collision-free placement, % where the preference
/// allows, time; then how many scenarios the complete planner proved have a fitting R = 1 plan.
pub fn table(results: &PlannerResults) -> String {
    let mut out = format!(
        "{:<18} {:<8} {:>6} {:>8} {:>12} {:>7} {:>9}\n",
        "method", "level", "cases", "feasible", "preference", "truth", "time (s)"
    );
    for (name, m) in &results.methods {
        let mut by_level: BTreeMap<String, Vec<&PlannerCase>> = BTreeMap::new();
        for c in &m.cases {
            by_level.entry(c.level.clone()).or_default().push(c);
        }
        if by_level.len() > 1 {
            by_level.insert("~all".into(), m.cases.iter().collect());
        }
        for (level, cs) in &by_level {
            let placed: usize = cs.iter().map(|c| c.placements.iter().filter(|p| p.feasible).count()).sum();
            let total: usize = cs.iter().map(|c| c.placements.len() + c.unplaced.len()).sum();
            let ok: usize = cs.iter().map(|c| c.placements.iter().filter(|p| p.satisfies && p.feasible).count()).sum();
            let true_ok: usize =
                cs.iter().map(|c| c.placements.iter().filter(|p| p.satisfies_truth && p.feasible).count()).sum();
            let secs: f64 = cs.iter().map(|c| c.seconds).sum();
            let pct = |n: usize| if total == 0 { 0.0 } else { 100.0 * n as f64 / total as f64 };
            out += &format!(
                "{name:<18} {:<8} {:>6} {:>7.1}% {:>11.1}% {:>6.1}% {:>9.3}\n",
                level.trim_start_matches('~'),
                cs.len(),
                pct(placed),
                pct(ok),
                pct(true_ok),
                secs
            );
        }
    }
    if let Some(c) = results.methods.get(PlannerMethod::Complete.name()) {
        let full = c.cases.iter().filter(|k| everything_allowed(k)).count();
        let open = c.cases.iter().filter(|k| k.exhaustive == Some(false) && !everything_allowed(k)).count();
        out += &format!(
            "scenarios with a collision-free plan that has R = 1: {full} of {} (found by the complete planner; {open} undecided when its budget ran out)\n",
            c.cases.len()
        );
        // The default planner against the complete one, scenario by scenario.
        if let Some(d) = results.methods.get(PlannerMethod::Default.name()) {
            let both = c
                .cases
                .iter()
                .filter(|k| everything_allowed(k))
                .filter(|k| d.cases.iter().any(|j| (&j.id, j.scenario) == (&k.id, k.scenario) && everything_allowed(j)))
                .count();
            out += &format!(
                "the default planner places every object where the preference allows on {both} of those {full}\n"
            );
        }
    }
    out
}

/// Whether a method placed every object of the scenario where the preference allows.
pub fn everything_allowed(c: &PlannerCase) -> bool {
    c.unplaced.is_empty() && c.placements.iter().all(|p| p.satisfies)
}
