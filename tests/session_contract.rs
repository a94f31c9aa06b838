//! What the learner promises whatever the reasoner does: the non-interactive answer is the plan
//! of the most probable preference, and a reasoner's bad numbers or empty proposals are clear
//! errors naming the role, never a panic or a silent NaN.

use std::path::Path;

use apricot::bench::Method;
use apricot::dataset::{self, Case};
use apricot::fridge::Home;
use apricot::learner::{LearnerConfig, Session};
use apricot::plan::SemanticPlan;
use apricot::preference::Preference;
use apricot::reasoner::embedded::{Embedded, EmbeddedConfig};
use apricot::reasoner::{Context, ErrorKind, HypothesisSpace, PlanFeedback, Question, Reasoner, ReasonerError, Usage};

fn shipped() -> Vec<Case> {
    dataset::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/benchmark-seed1.json"), Home::paper()).unwrap()
}

fn block_on<T>(f: impl std::future::Future<Output = T>) -> T {
    tokio::runtime::Builder::new_current_thread().build().unwrap().block_on(f)
}

/// With the paper's five uniform candidates every prior weight ties; the non-interactive answer
/// must still be the plan the reasoner makes for the preference it reports.
#[test]
fn the_map_outcome_is_the_plan_of_the_map_preference() {
    for method in [Method::ApricotPaper, Method::Apricot] {
        let reasoner = method.reasoner(&EmbeddedConfig::default());
        for case in shipped().iter().step_by(5) {
            let ctx =
                Context { home: Home::paper(), demonstrations: &case.demonstrations, scenario: &case.scenarios[0] };
            let config = method.learner(LearnerConfig::default(), 0);
            let session = block_on(Session::prepare(&reasoner, ctx, config)).unwrap();
            let outcome = session.map_outcome();
            assert_eq!(outcome.preference, session.map_preference(), "case {}", case.id);
            let direct = block_on(reasoner.plan_for(ctx, &outcome.preference, None)).unwrap();
            assert_eq!(outcome.plan, direct, "{} case {}", method.name(), case.id);
        }
    }
}

/// The embedded engine, with one role's numbers replaced.
struct Faulty {
    inner: Embedded,
    fault: Fault,
}

#[derive(Clone, Copy)]
enum Fault {
    NoFactors,
    NanPrior,
    ScoreAboveOne,
    ShortBatch,
    NanLikelihood,
}

impl Reasoner for Faulty {
    async fn propose(&self, ctx: Context<'_>) -> Result<HypothesisSpace, ReasonerError> {
        let mut space = self.inner.propose(ctx).await?;
        match self.fault {
            Fault::NoFactors => space = HypothesisSpace::default(),
            Fault::NanPrior => space.factors[0].hypotheses[0].prior = f64::NAN,
            _ => {}
        }
        Ok(space)
    }

    async fn plan(
        &self,
        ctx: Context<'_>,
        pref: &Preference,
        feedback: Option<&PlanFeedback>,
    ) -> Result<SemanticPlan, ReasonerError> {
        self.inner.plan(ctx, pref, feedback).await
    }

    async fn score(
        &self,
        ctx: Context<'_>,
        plan: &SemanticPlan,
        prefs: &[&Preference],
    ) -> Result<Vec<f64>, ReasonerError> {
        let s = self.inner.score(ctx, plan, prefs).await?;
        Ok(match self.fault {
            Fault::ScoreAboveOne => s.into_iter().map(|s| s + 1.5).collect(),
            Fault::ShortBatch => s[1..].to_vec(),
            _ => s,
        })
    }

    async fn questions(
        &self,
        ctx: Context<'_>,
        a: &Preference,
        b: &Preference,
        max: usize,
    ) -> Result<Vec<Question>, ReasonerError> {
        self.inner.questions(ctx, a, b, max).await
    }

    async fn p_yes(
        &self,
        ctx: Context<'_>,
        question: &Question,
        prefs: &[&Preference],
    ) -> Result<Vec<f64>, ReasonerError> {
        let p = self.inner.p_yes(ctx, question, prefs).await?;
        Ok(if matches!(self.fault, Fault::NanLikelihood) { vec![f64::NAN; p.len()] } else { p })
    }

    fn usage(&self) -> Usage {
        self.inner.usage()
    }
}

#[test]
fn a_reasoners_bad_numbers_are_errors_that_name_the_role() {
    let cases = shipped();
    let case = &cases[0];
    let ctx = Context { home: Home::paper(), demonstrations: &case.demonstrations, scenario: &case.scenarios[0] };
    for (fault, role, words) in [
        (Fault::NoFactors, "propose", "no candidate"),
        (Fault::NanPrior, "propose", "NaN"),
        (Fault::ScoreAboveOne, "score", "between 0 and 1"),
        (Fault::ShortBatch, "score", "for"),
        (Fault::NanLikelihood, "likelihood", "NaN"),
    ] {
        let reasoner = Faulty { inner: Embedded::new(EmbeddedConfig::default()), fault };
        let err = match block_on(Session::prepare(&reasoner, ctx, LearnerConfig::default())) {
            Ok(_) => panic!("{role}: a bad number was accepted"),
            Err(e) => e.to_string(),
        };
        assert!(err.starts_with(role) && err.contains(words), "{err}");
        let kind = block_on(Session::prepare(&reasoner, ctx, LearnerConfig::default())).err().map(|e| e.kind);
        assert_eq!(kind, Some(ErrorKind::InvalidOutput));
    }
}

/// Preparing a session is a `Send` future, so it can be spawned on a multi-threaded runtime, and
/// the reasoner's meter counts what it cost.
#[test]
fn preparing_is_send_and_metered() {
    fn assert_send<T: Send>(t: T) -> T {
        t
    }
    let cases = shipped();
    let case = cases[0].clone();
    let rt = tokio::runtime::Builder::new_multi_thread().worker_threads(2).build().unwrap();
    let reasoner = std::sync::Arc::new(Embedded::new(EmbeddedConfig::default()));
    let spawned = reasoner.clone();
    let prepared = rt.block_on(async move {
        tokio::spawn(assert_send(async move {
            let ctx =
                Context { home: Home::paper(), demonstrations: &case.demonstrations, scenario: &case.scenarios[0] };
            Session::prepare(spawned.as_ref(), ctx, LearnerConfig::default()).await.map(|s| s.plans.len())
        }))
        .await
        .unwrap()
    });
    assert!(prepared.unwrap() > 0);
    let usage = reasoner.usage();
    assert_eq!(usage.roles[&apricot::reasoner::Role::Propose].calls, 1);
    assert!(usage.roles[&apricot::reasoner::Role::Score].calls > 0);
}
