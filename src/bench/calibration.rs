//! `apricot bench calibration`: how well a language model's P(yes) matches the truth, as it said
//! it and calibrated the way the learner calibrates it (`reasoner::llm::calibration`). For each
//! case: the engine's most probable candidates of each category it is unsure about, and the
//! engine's questions that tell them apart, so that the true answer of every (candidate,
//! question) is known; the model is asked P(yes) for each, from the candidate's sentence. Each
//! pair is then scored as said (kept within the answer noise η of 0 and 1, as the learner keeps
//! it without pairs) and calibrated on the case's *other* pairs (leave one out, so no pair is
//! scored by a map fitted on itself), by Brier score, log loss and how often it is on the side of
//! the truth. The learner fits on fewer pairs (two per question it can read), so its calibration
//! sits between the two columns.

use crate::dataset::Case;
use crate::fridge::Home;
use crate::reasoner::llm::LlmReasoner;
use crate::reasoner::llm::calibration::Calibration;
use crate::reasoner::{Context, Reasoner, ReasonerError};

/// Candidates asked about per category, the most probable first.
pub const CANDIDATES_PER_FACTOR: usize = 3;
/// Questions per pair of candidates.
const QUESTIONS_PER_PAIR: usize = 2;

/// Likelihoods against the truth.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scores {
    pub pairs: usize,
    /// Mean (p − truth)², 0 is perfect, 0.25 is a coin.
    pub brier: f64,
    /// Mean −ln P(the truth), ln 2 ≈ 0.69 is a coin.
    pub log_loss: f64,
    /// Share of pairs on the side of the truth (p > ½ for a yes).
    pub right: f64,
}

impl Scores {
    fn of(values: &[(f64, bool)]) -> Scores {
        let n = values.len().max(1) as f64;
        let truth = |yes: bool| if yes { 1.0 } else { 0.0 };
        Scores {
            pairs: values.len(),
            brier: values.iter().map(|&(p, yes)| (p - truth(yes)).powi(2)).sum::<f64>() / n,
            log_loss: values.iter().map(|&(p, yes)| -(if yes { p } else { 1.0 - p }).ln()).sum::<f64>() / n,
            right: values.iter().filter(|&&(p, yes)| (p > 0.5) == yes && p != 0.5).count() as f64 / n,
        }
    }
}

/// The whole run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CalibrationReport {
    pub cases: usize,
    /// Pairs the model's answers gave no P(yes) for (left out of both columns).
    pub unanswered: usize,
    pub said: Scores,
    pub calibrated: Scores,
    /// The slope of each case's map fitted on all its pairs: above 1 a model too timid, between
    /// 0 and 1 too sure, below 0 the wrong way round.
    pub slopes: Vec<f64>,
}

/// The (what the model said, true answer) pairs of one case.
async fn pairs_of(reasoner: &LlmReasoner, ctx: Context<'_>) -> Result<(Vec<(f64, bool)>, usize), ReasonerError> {
    let engine = reasoner.exact();
    let space = engine.propose(ctx).await?;
    let (mut pairs, mut unanswered) = (Vec::new(), 0);
    for factor in space.factors.iter().filter(|f| f.hypotheses.len() > 1) {
        let top: Vec<_> = factor.hypotheses.iter().take(CANDIDATES_PER_FACTOR).collect();
        let rules: Vec<_> = top.iter().filter_map(|h| h.candidate.rules()).collect();
        if rules.len() < 2 {
            continue;
        }
        let mut questions = Vec::new();
        for a in 0..rules.len() {
            for b in a + 1..rules.len() {
                questions.extend(engine.questions(ctx, rules[a], rules[b], QUESTIONS_PER_PAIR).await?);
            }
        }
        questions.dedup_by(|x, y| x.text == y.text);
        for q in &questions {
            let truth = engine.p_yes(ctx, q, &rules).await?;
            for (h, p) in top.iter().zip(truth) {
                match reasoner.p_yes_said(ctx, &q.text, &h.candidate).await? {
                    Some(said) => pairs.push((said, p > 0.5)),
                    None => unanswered += 1,
                }
            }
        }
    }
    Ok((pairs, unanswered))
}

/// The model's P(yes) against the truth on each case's first scenario.
pub async fn measure(home: &Home, cases: &[Case], reasoner: &LlmReasoner) -> Result<CalibrationReport, ReasonerError> {
    let eta = reasoner.exact().config.answer_noise;
    let mut report = CalibrationReport::default();
    let (mut said, mut calibrated) = (Vec::new(), Vec::new());
    let bar = super::progress::Progress::new(cases.len());
    for case in cases {
        bar.at(format!("case {}", case.id));
        let Some(scenario) = case.scenarios.first() else { continue };
        let ctx = Context { home, demonstrations: &case.demonstrations, scenario };
        let (pairs, unanswered) = pairs_of(reasoner, ctx).await?;
        report.cases += 1;
        report.unanswered += unanswered;
        report.slopes.extend(Calibration::fit(&pairs).map(|c| c.slope));
        for (i, &(m, yes)) in pairs.iter().enumerate() {
            let others: Vec<(f64, bool)> = pairs.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, p)| *p).collect();
            said.push((m.clamp(eta, 1.0 - eta), yes));
            let map = Calibration::fit(&others);
            calibrated.push((map.map_or(m.clamp(eta, 1.0 - eta), |c| c.likelihood(m, eta)), yes));
        }
    }
    report.said = Scores::of(&said);
    report.calibrated = Scores::of(&calibrated);
    Ok(report)
}

impl std::fmt::Display for CalibrationReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{} over {}; {} without an answer",
            crate::words::count(self.said.pairs, "pair"),
            crate::words::count(self.cases, "case"),
            self.unanswered
        )?;
        writeln!(f, "{:<12} {:>7} {:>9} {:>13}", "P(yes)", "Brier", "log loss", "truth's side")?;
        for (name, s) in [("as said", &self.said), ("calibrated", &self.calibrated)] {
            writeln!(f, "{name:<12} {:>7.3} {:>9.3} {:>12.1}%", s.brier, s.log_loss, 100.0 * s.right)?;
        }
        let mut slopes = self.slopes.clone();
        slopes.sort_by(f64::total_cmp);
        if let (Some(lo), Some(hi)) = (slopes.first(), slopes.last()) {
            let median = slopes[slopes.len() / 2];
            writeln!(f, "fitted slope per case: median {median:.2} (from {lo:.2} to {hi:.2}; 1 = as said)")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scores_are_zero_when_perfect_and_a_coin_at_a_half() {
        let perfect = Scores::of(&[(1.0 - 1e-12, true), (1e-12, false)]);
        assert!(perfect.brier < 1e-9 && perfect.log_loss < 1e-9 && perfect.right == 1.0);
        let coin = Scores::of(&[(0.5, true), (0.5, false)]);
        assert!((coin.brier - 0.25).abs() < 1e-12 && (coin.log_loss - 2f64.ln()).abs() < 1e-12 && coin.right == 0.0);
    }
}
