//! Free-text candidates against a scripted model on loopback: a proposal with one candidate the
//! rule language can say and one it cannot gives a belief over both kinds; the model plans,
//! scores, asks and answers for the free-text one; answers its likelihoods favour move the mass
//! onto it, and then its plan is the one chosen and the results say a free-text candidate won; a
//! free-text candidate the model cannot plan for is removed, and the log says so.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use crate::common::paper::*;
use apricot::bench::report::CaseRecord;
use apricot::bench::{Method, solve};
use apricot::dataset::{self, Case};
use apricot::fridge::Home;
use apricot::learner::{Answer, LearnerConfig, Session};
use apricot::llm::LlmConfig;
use apricot::llm::fault::{FaultServer, Logs, Recorded, Reply, Step};
use apricot::preference::text;
use apricot::reasoner::embedded::EmbeddedConfig;
use apricot::reasoner::llm::LlmReasoner;
use apricot::reasoner::{Candidate, Context, Reasoner, Role};
use apricot::user::{Gone, User};
use apricot::world::default_planner;

/// The candidate the rule language cannot say.
const WORDS: &str = "Whatever I buy goes where my grandmother kept it: all of it up top on the left.";
/// The model's question to tell the two apart (the engine cannot read it).
const QUESTION: &str = "Does everything you buy go where your grandmother kept it?";

fn case() -> Case {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/benchmark-seed1.json");
    dataset::load(&path, Home::paper()).unwrap().swap_remove(0)
}

fn config(url: &str) -> LlmConfig {
    LlmConfig { url: url.into(), cache_dir: None, timeout: Duration::from_secs(10), ..LlmConfig::default() }
}

fn block_on<T>(f: impl std::future::Future<Output = T>) -> T {
    tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().unwrap().block_on(f)
}

/// A model that proposes the truth and the grandmother's fridge, cannot read the latter into
/// rules, plans for it with `plan` (every object to the left of the top shelf, or garbage),
/// judges a placement good for it only on the left of the top shelf, asks one question, and
/// answers it yes for the grandmother and no for anyone else (with logprobs 0.9 / 0.1).
fn model(case: &Case, garbage_plans: bool) -> impl Fn(&Recorded) -> Step + Send + Sync + 'static {
    let home = apricot::fridge::Home::paper();
    let truth = text::render(home, &case.ground_truth(home).unwrap());
    let objects: Vec<String> =
        case.scenarios[0].objects_to_put_away.iter().map(|o| Home::paper().name(*o).to_string()).collect();
    move |req: &Recorded| {
        let asked = req.last_message();
        let json = |v: serde_json::Value| Reply::text(v.to_string());
        let reply = match req.role() {
            Some(Role::Propose) => json(serde_json::json!({ "preferences": [truth, WORDS] })),
            Some(Role::Read) => json(serde_json::json!({ "clauses": [] })),
            Some(Role::Plan) if garbage_plans => {
                json(serde_json::json!({ "placements": [{"object": "moon", "location": "sky"}] }))
            }
            Some(Role::Plan) => json(serde_json::json!({
                "placements": objects.iter().map(|o| serde_json::json!({"object": o, "location": "left side of top shelf"})).collect::<Vec<_>>()
            })),
            Some(Role::Score) => {
                // The placements are listed as "N. object on the place"; one judgement each.
                let judged: Vec<serde_json::Value> = asked
                    .lines()
                    .filter(|l| l.split_once(". ").is_some_and(|(n, _)| n.trim().parse::<usize>().is_ok()))
                    .map(|l| serde_json::json!({"satisfied": if l.ends_with("left side of top shelf") { "yes" } else { "no" }}))
                    .collect();
                json(serde_json::json!({ "judgements": judged }))
            }
            Some(Role::Questions) => json(serde_json::json!({ "questions": [QUESTION] })),
            Some(Role::Likelihood) => {
                let grandmother = asked.contains("grandmother kept it: all of it");
                let (yes, no) = if grandmother { (0.9f64, 0.1f64) } else { (0.1, 0.9) };
                Reply::text(if grandmother { "Yes" } else { "No" }).with_logprobs(&[("Yes", yes), ("No", no)])
            }
            other => Reply::status(400, format!("the scripted model has no answer for {other:?}")),
        };
        reply.into()
    }
}

fn ctx(case: &Case) -> Context<'_> {
    Context { home: Home::paper(), demonstrations: &case.demonstrations, scenario: &case.scenarios[0] }
}

/// The case's first scenario prepared on the scripted model (the server lives as long as it is kept).
async fn prepared(case: &Case, garbage_plans: bool) -> (FaultServer, LlmReasoner, Session) {
    let server = FaultServer::respond_with(model(case, garbage_plans)).await;
    let reasoner = LlmReasoner::new(config(&server.url()), EmbeddedConfig::default()).unwrap();
    let session = Session::prepare(&reasoner, ctx(case), LearnerConfig::default()).await.unwrap();
    (server, reasoner, session)
}

/// Says yes to every question, and records what it was asked.
struct SaysYes(Arc<Mutex<Vec<String>>>);

impl User for SaysYes {
    fn answer(&mut self, question: &str) -> Result<Option<Answer>, Gone> {
        self.0.lock().unwrap().push(question.to_string());
        Ok(Some(Answer::Yes))
    }
}

#[test]
fn one_readable_and_one_unreadable_candidate_give_a_belief_over_both_kinds() {
    let home = apricot::fridge::Home::paper();
    let case = case();
    let truth = case.ground_truth(home).unwrap();
    block_on(async {
        let (_server, reasoner, session) = prepared(&case, false).await;
        assert_eq!(session.factors.len(), 1);
        let f = &session.factors[0];
        assert_eq!(f.hypotheses, vec![Candidate::Rules(truth), Candidate::text(WORDS)]);
        // Each of the model's two candidates is a priori one in two.
        assert!(f.weight.iter().all(|w| (w - 0.5).abs() < 1e-12), "{:?}", f.weight);
        assert_eq!(f.groups.len(), 2, "the two plans differ");
        // The free-text candidate's plan came from the model: everything on the left of the top shelf.
        let words_plan = session.plan_preferences.iter().position(|c| c.is_text()).unwrap();
        assert!(session.plans[words_plan].actions.iter().all(|a| home.members(a.region).iter().eq([TOP_LEFT])));
        // The model's question, with likelihoods from the model for both candidates (the
        // engine cannot read it): yes for the grandmother's fridge, no for the truth.
        let q = session.questions.iter().find(|e| e.question.text == QUESTION).expect("the model's question");
        assert_eq!(q.p_yes.len(), 2);
        assert!((q.p_yes.get(0) - 0.1).abs() < 1e-9 && (q.p_yes.get(1) - 0.9).abs() < 1e-9, "{:?}", q.p_yes);
        let listed = session.candidates(home, 0);
        assert!(listed.iter().any(|(text, _)| text == &format!("[text] {WORDS}")), "{listed:?}");
        let usage = reasoner.usage();
        // One plan and two scores (its own plan and the truth's) for the free text, asked once
        // each however often the learner and the question role need them.
        let calls = |r| usage.role(r).calls;
        assert_eq!((calls(Role::Propose), calls(Role::Read), calls(Role::Plan), calls(Role::Score)), (1, 1, 1, 2));
        assert_eq!((calls(Role::Questions), calls(Role::Likelihood)), (1, 2));
        assert_eq!(reasoner.unplannable(), 0);
    });
}

#[test]
fn answers_move_the_mass_onto_the_free_text_candidate_whose_likelihoods_say_so() {
    let case = case();
    block_on(async {
        let (_server, reasoner, mut session) = prepared(&case, false).await;
        let ctx = ctx(&case);
        let q = session.questions.iter().position(|e| e.question.text == QUESTION).unwrap();
        assert_eq!(session.next_question(), Some(q), "the one informative question");
        session.answer(&reasoner, ctx, q, Some(Answer::Yes)).await.unwrap();
        let w = &session.factors[0].weight;
        // Bayes' rule: 0.5·0.9 / (0.5·0.9 + 0.5·0.1).
        assert!((w[1] - 0.9).abs() < 1e-9, "{w:?}");
        let outcome = session.outcome();
        assert_eq!(outcome.preference, Candidate::text(WORDS));
        assert_eq!(outcome.plan, session.plans[session.plan_preferences.iter().position(|c| c.is_text()).unwrap()]);

        // The same through the benchmark's loop: the person says yes, the free text wins, and
        // the case's record says so (and is judged against the truth, which it breaks).
        let asked = Arc::new(Mutex::new(Vec::new()));
        let mut user = SaysYes(asked.clone());
        let solved = solve(Method::Apricot, &reasoner, LearnerConfig::default(), ctx, &mut user, 0).await.unwrap();
        assert_eq!(*asked.lock().unwrap(), vec![QUESTION.to_string()], "only the question's words reach the person");
        assert_eq!(solved.preference, Candidate::text(WORDS));
        let record = CaseRecord::new(Home::paper(), &case, 0, &solved, false).unwrap();
        assert_eq!((record.preference_kind, record.preference.as_str()), ("text", WORDS));
        let json = serde_json::to_value(&record).unwrap();
        assert_eq!(json["preference_kind"], "text");
        assert!(!record.correct, "the grandmother's fridge is not this person's");

        // Where the objects go: the default planner cannot search free text, so beam search with
        // refinement plans it on the model's words alone, says so, and judges nothing.
        let world = apricot::world::World::from_state(Home::paper(), &case.scenarios[0].initial).unwrap();
        let planned =
            default_planner::plan(&reasoner, ctx, &solved.preference, &world, default_planner::BUDGET).await.unwrap();
        assert_eq!(planned.made, default_planner::Made::FreeText);
        assert!(!planned.placements.is_empty() && planned.placements.iter().all(|p| p.location == TOP_LEFT));
        assert!(planned.against.is_empty());
        assert!(
            planned.report(Home::paper())[0].contains("the preference is free text"),
            "{:?}",
            planned.report(Home::paper())
        );
    });
}

#[test]
fn a_no_keeps_the_mass_on_the_candidate_in_the_rule_language() {
    let home = apricot::fridge::Home::paper();
    let case = case();
    let truth = case.ground_truth(home).unwrap();
    block_on(async {
        let (_server, reasoner, mut session) = prepared(&case, false).await;
        let ctx = ctx(&case);
        let q = session.questions.iter().position(|e| e.question.text == QUESTION).unwrap();
        session.answer(&reasoner, ctx, q, Some(Answer::No)).await.unwrap();
        assert!((session.factors[0].weight[0] - 0.9).abs() < 1e-9, "{:?}", session.factors[0].weight);
        assert_eq!(session.outcome().preference, Candidate::Rules(truth));
    });
}

#[test]
fn a_free_text_candidate_whose_plans_are_garbage_is_removed_and_the_log_says_so() {
    let home = apricot::fridge::Home::paper();
    let case = case();
    let truth = case.ground_truth(home).unwrap();
    let (logs, _guard) = Logs::capture();
    block_on(async {
        let (_server, reasoner, session) = prepared(&case, true).await;
        assert_eq!(session.factors[0].hypotheses, vec![Candidate::Rules(truth)]);
        assert_eq!((reasoner.unplannable(), reasoner.fallbacks()), (1, 0));
        // The plan and its two re-asks, and nothing more for a candidate that is gone.
        let usage = reasoner.usage();
        assert_eq!((usage.role(Role::Plan).calls, usage.role(Role::Score).calls), (3, 0));
        assert_eq!(usage.role(Role::Likelihood).calls, 0);
    });
    let text = logs.text();
    let line = text.lines().find(|l| l.contains("removed from the candidates")).unwrap_or_else(|| panic!("{text}"));
    assert!(line.contains("WARN") && line.contains("plan:") && line.contains("grandmother kept it"), "{line}");
    assert!(text.contains("\"moon\" is not one of the objects to put away"), "the re-asks say what was wrong: {text}");
}

/// The model cannot say whether the grandmother would answer yes: that likelihood carries no
/// evidence (the other candidate's value for the question), not ½, and the health line counts it.
#[test]
fn a_likelihood_the_model_cannot_give_carries_no_evidence() {
    let case = case();
    block_on(async {
        let scripted = model(&case, false);
        let server = FaultServer::respond_with(move |req: &Recorded| {
            let unsure =
                req.role() == Some(Role::Likelihood) && req.last_message().contains("grandmother kept it: all of it");
            if unsure { Reply::text("Hard to say, really.").into() } else { scripted(req) }
        })
        .await;
        let reasoner = LlmReasoner::new(config(&server.url()), EmbeddedConfig::default()).unwrap();
        let session = Session::prepare(&reasoner, ctx(&case), LearnerConfig::default()).await.unwrap();
        let q = session.questions.iter().find(|e| e.question.text == QUESTION).expect("the model's question");
        assert!((q.p_yes.get(0) - 0.1).abs() < 1e-9, "the truth's, from the model: {:?}", q.p_yes);
        assert_eq!(q.p_yes.get(1), q.p_yes.get(0), "no evidence either way, where ½ would be: {:?}", q.p_yes);
        let health = reasoner.health();
        assert_eq!(health.likelihoods_unestimated, 1, "{health}");
        assert!(health.to_string().contains("1 likelihood"), "{health}");
    });
}
