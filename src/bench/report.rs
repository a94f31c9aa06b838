//! Benchmark results: per-case records in the `results.json` shape, and the per-method,
//! per-group summary table.

use std::collections::BTreeMap;

use serde::Serialize;

use super::methods::Solved;
use crate::dataset::{Case, TruthError};
use crate::fridge::Home;
use crate::preference::reward;
use crate::reasoner::Provenance;

#[derive(Clone, Debug, Serialize)]
pub struct QueryRecord {
    pub question: String,
    /// The learner's chance of a yes before the answer (absent for methods without a posterior).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub expected_yes: Option<f64>,
    pub answer: String,
    /// The asked-about category's candidates and their probabilities after the answer.
    pub posterior: Vec<(String, f64)>,
}

#[derive(Clone, Debug, Serialize)]
pub struct PlacementRecord {
    pub object: String,
    pub location: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct CaseRecord {
    pub id: String,
    #[serde(rename = "type")]
    pub group: String,
    pub scenario: usize,
    pub num_queries: usize,
    pub queries: Vec<QueryRecord>,
    pub preference: String,
    /// Which kind of candidate won: `rules` (the rule language) or `text` (free text).
    pub preference_kind: &'static str,
    pub plan: Vec<PlacementRecord>,
    pub correct: bool,
    pub reward: f64,
    pub expected_disadvantage: f64,
    pub stop: String,
    pub seconds: f64,
    /// Who proposed the candidates: the engine, the model (each candidate's sentence, how it
    /// was read, what the engine completed), or the engine standing in for the model.
    pub provenance: Provenance,
    /// The plan was right (R = 1) but the engine stood in for the model, so the case counts as a
    /// failure (`correct` false) unless the run allowed fallbacks (`bench --allow-fallback`).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub fallback_counted_as_failure: bool,
    /// The demonstrated placements the learner took for slips (absent when none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub slips: Vec<crate::reasoner::evidence::Slip>,
}

impl CaseRecord {
    /// Judges the plan against the ground truth: correct when R(plan, θ*) = 1 and, unless
    /// `allow_fallback`, the candidates were not the engine's standing in for the model.
    pub fn new(
        home: &Home,
        case: &Case,
        scenario: usize,
        solved: &Solved,
        allow_fallback: bool,
    ) -> Result<CaseRecord, TruthError> {
        let truth = case.ground_truth(home)?;
        let r = reward(home, &truth, &case.scenarios[scenario].initial, &solved.plan);
        let refused = solved.provenance.fell_back() && !allow_fallback;
        Ok(CaseRecord {
            id: case.id.clone(),
            group: case.group_name().to_string(),
            scenario,
            num_queries: solved.queries.len(),
            queries: solved
                .queries
                .iter()
                .map(|s| QueryRecord {
                    question: s.question.clone(),
                    expected_yes: s.expected_yes,
                    answer: s.answer.map_or("skipped", |a| a.word()).to_string(),
                    posterior: s.posterior.clone(),
                })
                .collect(),
            preference: solved.preference.sentence(home),
            preference_kind: solved.preference.kind(),
            plan: solved
                .plan
                .actions
                .iter()
                .map(|a| PlacementRecord {
                    object: home.name(a.object).to_string(),
                    location: home.region_name(a.region).to_string(),
                })
                .collect(),
            correct: r == 1.0 && !refused,
            reward: r,
            expected_disadvantage: solved.expected_disadvantage,
            stop: match (solved.stop, solved.queries.is_empty()) {
                (Some(s), _) => s.to_string(),
                (None, true) => "no questions asked".to_string(),
                // The language-model baselines stop when the model says it knows enough.
                (None, false) => "the method's own judgement".to_string(),
            },
            seconds: solved.seconds,
            provenance: solved.provenance.clone(),
            fallback_counted_as_failure: refused && r == 1.0,
            slips: solved.slips.clone(),
        })
    }
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct MethodRecord {
    pub cases: Vec<CaseRecord>,
    /// What the reasoning cost over all cases, per role.
    pub usage: crate::usage::Usage,
    /// How the language model fared over all cases (absent on the embedded engine).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub health: Option<crate::reasoner::llm::health::Health>,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct Results {
    pub methods: BTreeMap<String, MethodRecord>,
    /// Why the run stopped before every scenario was done (absent when it finished).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stopped: Option<String>,
}

/// One row of the summary: accuracy, mean questions and time over some cases.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub cases: usize,
    pub accuracy: f64,
    pub mean_queries: f64,
    pub seconds: f64,
    /// Cases where the engine stood in for the model.
    pub fallbacks: usize,
    /// Categories the engine completed in the model's candidates, over the cases.
    pub completed: usize,
}

pub fn summarize<'a>(records: impl Iterator<Item = &'a CaseRecord>) -> Summary {
    let rs: Vec<&CaseRecord> = records.collect();
    let n = rs.len().max(1) as f64;
    Summary {
        cases: rs.len(),
        accuracy: rs.iter().filter(|r| r.correct).count() as f64 / n,
        mean_queries: rs.iter().map(|r| r.num_queries as f64).sum::<f64>() / n,
        seconds: rs.iter().map(|r| r.seconds).sum(),
        fallbacks: rs.iter().filter(|r| r.provenance.fell_back()).count(),
        completed: rs.iter().map(|r| r.provenance.completed()).sum(),
    }
}

/// The table printed after a run: per method, per group and overall; when a language model
/// proposed candidates, also how many cases the engine stood in for it (`fallback`) and how many
/// categories it completed in the model's candidates (`completed`).
pub fn table(results: &Results) -> String {
    let llm = results.methods.values().flat_map(|m| &m.cases).any(|r| r.provenance != Provenance::Engine);
    let mut out =
        format!("{:<18} {:<22} {:>5} {:>9} {:>9} {:>9}", "method", "group", "cases", "accuracy", "queries", "time (s)");
    if llm {
        out += &format!(" {:>8} {:>9}", "fallback", "completed");
    }
    out += "\n";
    for (name, m) in &results.methods {
        let mut names: Vec<&str> = Vec::new();
        for r in &m.cases {
            if !names.contains(&r.group.as_str()) {
                names.push(&r.group);
            }
        }
        let groups = names.into_iter().map(Some).chain(std::iter::once(None));
        for g in groups {
            let label = g.unwrap_or("all");
            let s = summarize(m.cases.iter().filter(|r| g.is_none_or(|g| r.group == g)));
            if s.cases == 0 {
                continue;
            }
            out += &format!(
                "{:<18} {:<22} {:>5} {:>8.1}% {:>9.2} {:>9.3}",
                name,
                label,
                s.cases,
                100.0 * s.accuracy,
                s.mean_queries,
                s.seconds
            );
            if llm {
                out += &format!(" {:>8} {:>9}", s.fallbacks, s.completed);
            }
            out += "\n";
        }
    }
    out
}
