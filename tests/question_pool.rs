//! What the learner can ask, and that it stays able to ask what matters: the embedded engine's
//! pool is every question of the language that tells some of a factor's candidates apart, and
//! a factor's groups follow the other factors' most probable rules as answers change them.
//! Runs on cases of the shipped dataset (`assets/benchmark-seed1.json`).

use std::path::Path;

use apricot::dataset::{self, Case};
use apricot::fridge::Home;
use apricot::learner::{LearnerConfig, Session};
use apricot::question::Query;
use apricot::reasoner::Context;
use apricot::reasoner::embedded::{Embedded, EmbeddedConfig};
use apricot::user::{SimulatedUser, User};

fn shipped(id: &str) -> Case {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/benchmark-seed1.json");
    dataset::load(&path, Home::paper()).unwrap().into_iter().find(|c| c.id == id).unwrap()
}

fn context(case: &Case) -> Context<'_> {
    Context { home: Home::paper(), demonstrations: &case.demonstrations, scenario: &case.scenarios[0] }
}

fn prepare(case: &Case, config: LearnerConfig) -> (tokio::runtime::Runtime, Embedded, Session) {
    let rt = tokio::runtime::Builder::new_current_thread().build().unwrap();
    let reasoner = Embedded::new(EmbeddedConfig::default());
    let session = rt.block_on(Session::prepare(&reasoner, context(case), config)).unwrap();
    (rt, reasoner, session)
}

/// Asks the oracle until the learner stops; returns the questions asked.
fn run_to_the_end(
    case: &Case,
    rt: &tokio::runtime::Runtime,
    reasoner: &Embedded,
    session: &mut Session,
) -> Vec<String> {
    let home = apricot::fridge::Home::paper();
    let mut user = SimulatedUser::oracle(case.ground_truth(home).unwrap(), Home::paper());
    let mut asked = Vec::new();
    while let Some(q) = session.next_question() {
        let text = session.questions[q].question.text.clone();
        let answer = user.answer(&text).unwrap();
        rt.block_on(session.answer(reasoner, context(case), q, answer)).unwrap();
        asked.push(text);
    }
    asked
}

#[test]
fn the_embedded_pool_holds_every_question_that_tells_candidates_apart() {
    let home = apricot::fridge::Home::paper();
    let case = shipped("97");
    let (_rt, _reasoner, session) = prepare(&case, LearnerConfig::default());
    for (fi, f) in session.factors.iter().enumerate() {
        let rules: Vec<_> = f.hypotheses.iter().map(|h| h.rules().unwrap()).collect();
        let answers = |q: &Query| rules.iter().map(|p| q.truth_for(Home::paper(), p)).collect::<Vec<_>>();
        let category = home.categories().find(|&c| rules[0].rule(c).is_some()).unwrap();
        // Every question of the language that some candidates answer differently...
        let separating: Vec<String> = Query::all_for(home, category)
            .into_iter()
            .filter(|q| {
                let a = answers(q);
                a.iter().any(|x| *x != a[0])
            })
            .map(|q| q.text(home))
            .collect();
        // ...is in the pool, and the pool holds nothing else.
        let mut pool: Vec<String> = session
            .questions
            .iter()
            .filter(|e| e.joins.is_none() && e.factor == fi)
            .map(|e| e.question.text.clone())
            .collect();
        let mut wanted = separating;
        pool.sort();
        wanted.sort();
        assert_eq!(pool, wanted, "{}", f.label);
    }
}

#[test]
fn the_paper_method_keeps_questions_written_for_pairs() {
    let case = shipped("97");
    let every = prepare(&case, LearnerConfig::default()).2.questions.len();
    let pairs = prepare(&case, LearnerConfig { questions_per_pair: 2, every_question: false, ..Default::default() })
        .2
        .questions
        .len();
    assert!(pairs < every, "two per pair of groups ({pairs}) is fewer than every question ({every})");
}

/// Case 97: vegetables stay on the left of the middle shelf until it holds two objects. The
/// demonstrations cannot tell a limit of 2 from 3, and the question that can is not one any
/// pair of the groups' first members would give; the learner must find and ask it.
#[test]
fn a_limit_the_demonstrations_cannot_settle_is_asked_about() {
    let home = apricot::fridge::Home::paper();
    let case = shipped("97");
    let (rt, reasoner, mut session) = prepare(&case, LearnerConfig::default());
    let asked = run_to_the_end(&case, &rt, &reasoner, &mut session);
    assert!(
        asked.iter().any(|q| q.contains("vegetables normally go on the left side of the middle shelf")
            && q.contains("two or more objects")),
        "asked: {asked:#?}"
    );
    let plan = session.outcome().plan;
    let truth = case.ground_truth(home).unwrap();
    let reward = apricot::preference::reward(Home::paper(), &truth, &case.scenarios[0].initial, &plan);
    assert_eq!(reward, 1.0, "the plan follows the person's rule: {plan:?}");
}

/// Case 86: once the answers say dairy products overflow to the left of the bottom shelf,
/// the fruits that go there may find it full. Grouped with dairy's first guess, every fruit
/// rule made one plan and nothing about fruits could be asked; grouped again, the learner
/// asks whether the fruits move when their place is full (alone or as part of a joined question).
#[test]
fn groups_follow_the_other_factors_most_probable_rules() {
    let case = shipped("86");
    let (rt, reasoner, mut session) = prepare(&case, LearnerConfig::default());
    let fruits = session.factors.iter().position(|f| f.label == "fruits").unwrap();
    assert_eq!(session.factors[fruits].groups.len(), 1, "before any answer every fruit rule makes one plan");
    let asked = run_to_the_end(&case, &rt, &reasoner, &mut session);
    assert!(session.factors[fruits].groups.len() > 1, "after dairy's overflow is known, fruit rules differ");
    assert!(
        asked.iter().any(|q| q.contains("Do your fruits normally go on the left side of the bottom shelf")),
        "asked: {asked:#?}"
    );
}

/// Undo takes back a regrouping with its answer: after undoing every answer of case 86 the
/// groups, the candidates and the expected disadvantage are those before the first question.
#[test]
fn undo_takes_back_a_regrouping() {
    let home = apricot::fridge::Home::paper();
    let case = shipped("86");
    let (rt, reasoner, mut session) = prepare(&case, LearnerConfig::default());
    let groups = |s: &Session| s.factors.iter().map(|f| f.groups.len()).collect::<Vec<_>>();
    let candidates = |s: &Session| (0..s.factors.len()).map(|f| s.candidates(home, f)).collect::<Vec<_>>();
    let before = (groups(&session), candidates(&session), session.outcome().expected_disadvantage);
    let asked = run_to_the_end(&case, &rt, &reasoner, &mut session);
    assert_ne!(groups(&session), before.0, "the answers regrouped some factor");
    for _ in &asked {
        assert!(session.undo().is_some());
    }
    assert_eq!((groups(&session), candidates(&session), session.outcome().expected_disadvantage), before);
}
