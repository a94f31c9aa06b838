//! The paper's baselines `llm-qa` and `cand-llm-qa` against a scripted server on loopback: the
//! model asks its own questions (only their text reaches the user) until it says it is done or
//! the limit is reached, then states the preference or picks a candidate, scored as said; an
//! unusable final answer falls back to the engine's and is counted; on the embedded engine they
//! are a configuration error, and `bench` runs them only with a person on a model.

use std::time::Duration;

use apricot::bench::Method;
use apricot::bench::solve_chosen;
use apricot::dataset::{self, Case};
use apricot::fridge::Home;
use apricot::learner::{Answer, LearnerConfig};
use apricot::llm::LlmConfig;
use apricot::llm::fault::{FaultServer, Reply};
use apricot::preference::text;
use apricot::reasoner::chosen::Chosen;
use apricot::reasoner::embedded::{Embedded, EmbeddedConfig};
use apricot::reasoner::llm::LlmReasoner;
use apricot::reasoner::{Context, ErrorKind, Role};
use apricot::user::{Gone, User};

fn case() -> Case {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/benchmark-seed1.json");
    dataset::load(&path, Home::paper()).unwrap().swap_remove(0)
}

fn llm(url: &str) -> Chosen {
    let config =
        LlmConfig { url: url.into(), cache_dir: None, timeout: Duration::from_secs(10), ..LlmConfig::default() };
    Chosen::Llm(std::sync::Arc::new(LlmReasoner::new(config, EmbeddedConfig::default()).unwrap()))
}

/// Says yes to everything and remembers what it was asked.
struct Recorder(Vec<String>);
impl User for Recorder {
    fn answer(&mut self, question: &str) -> Result<Option<Answer>, Gone> {
        self.0.push(question.to_string());
        Ok(Some(Answer::Yes))
    }
}

fn block_on<T>(f: impl std::future::Future<Output = T>) -> T {
    tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().unwrap().block_on(f)
}

/// `llm-qa` on `case`'s first scenario against `server`, with a user who says yes to all.
async fn llm_qa_on(server: &FaultServer, case: &Case) -> (apricot::bench::methods::Solved, Chosen, Recorder) {
    let ctx = Context { home: Home::paper(), demonstrations: &case.demonstrations, scenario: &case.scenarios[0] };
    let reasoner = llm(&server.url());
    let mut user = Recorder(Vec::new());
    let solved = solve_chosen(Method::LlmQa, &reasoner, LearnerConfig::default(), ctx, &mut user, 0).await.unwrap();
    (solved, reasoner, user)
}

#[test]
fn llm_qa_asks_until_done_then_its_stated_preference_is_read_and_planned() {
    let home = apricot::fridge::Home::paper();
    let case = case();
    let truth = case.ground_truth(home).unwrap();
    let stated = text::render(home, &truth);
    block_on(async {
        let server = FaultServer::respond_with(move |req| {
            let prompt = req.last_message();
            let asked = prompt.matches("- You asked:").count();
            let reply = if prompt.contains("{\"choice\"") || prompt.contains("{\"preference\"") {
                serde_json::json!({ "preference": stated }).to_string()
            } else if asked < 2 {
                format!(r#"{{"question": "Question number {asked}?"}}"#)
            } else {
                r#"{"done": true}"#.to_string()
            };
            Reply::text(reply).into()
        })
        .await;
        let (solved, reasoner, user) = llm_qa_on(&server, &case).await;
        assert_eq!(user.0, vec!["Question number 0?", "Question number 1?"], "only the questions reach the user");
        assert_eq!(solved.queries.len(), 2);
        assert_eq!(solved.preference, truth.into());
        assert_eq!(solved.plan.actions.len(), case.scenarios[0].objects_to_put_away.len());
        assert_eq!(reasoner.fallbacks(), 0);
        // Two questions, the "done", the stated preference: its sentence is in the rule language.
        assert_eq!(server.count(), 4);
        // All of it on the baselines' own role, its own line in the usage table.
        let usage = apricot::reasoner::Reasoner::usage(&reasoner);
        assert_eq!(usage.role(Role::Interview).calls, 4, "{usage:?}");
        assert_eq!(usage.role(Role::Questions).calls + usage.role(Role::Propose).calls, 0);
    });
}

#[test]
fn cand_llm_qa_picks_a_candidate_and_an_unusable_pick_falls_back_to_the_engine() {
    let home = apricot::fridge::Home::paper();
    let case = case();
    let truth = case.ground_truth(home).unwrap();
    let candidates = vec![text::render(home, &truth)];
    block_on(async {
        for pick in ["1", "seven"] {
            let (c, said) = (candidates.clone(), pick.to_string());
            let server = FaultServer::respond_with(move |req| {
                let prompt = req.last_message();
                let reply = if prompt.contains("{\"choice\"") {
                    format!(r#"{{"choice": {}}}"#, if said == "1" { "1".into() } else { format!("\"{said}\"") })
                } else if prompt.contains("# Your task") && prompt.contains("{\"done\": true}") {
                    r#"{"done": true}"#.to_string()
                } else {
                    serde_json::json!({ "preferences": c }).to_string()
                };
                Reply::text(reply).into()
            })
            .await;
            let ctx =
                Context { home: Home::paper(), demonstrations: &case.demonstrations, scenario: &case.scenarios[0] };
            let reasoner = llm(&server.url());
            let mut user = Recorder(Vec::new());
            let solved =
                solve_chosen(Method::CandLlmQa, &reasoner, LearnerConfig::default(), ctx, &mut user, 0).await.unwrap();
            assert!(solved.queries.is_empty(), "the model said it was done at once");
            if pick == "1" {
                assert_eq!((solved.preference, reasoner.fallbacks()), (truth.into(), 0));
            } else {
                assert_eq!(reasoner.fallbacks(), 1, "an unusable pick is the engine's preference, counted");
            }
        }
    });
}

#[test]
fn on_the_embedded_engine_the_baselines_name_the_flag_they_need() {
    let case = case();
    let ctx = Context { home: Home::paper(), demonstrations: &case.demonstrations, scenario: &case.scenarios[0] };
    let reasoner = Chosen::Embedded(Embedded::default());
    let mut user = Recorder(Vec::new());
    let err =
        block_on(solve_chosen(Method::LlmQa, &reasoner, LearnerConfig::default(), ctx, &mut user, 0)).unwrap_err();
    assert_eq!(err.kind, ErrorKind::Configuration);
    assert!(err.to_string().contains("--reasoner llm"), "{err}");
}

/// `llm-qa` is scored on what the model finally said, as said: a stated preference about fruits
/// only is learned as fruits only (nothing completed, the record says it was the model's
/// words), and one that is wrong about the case's categories is judged wrong.
#[test]
fn llm_qa_is_scored_on_its_final_words_as_said_and_a_wrong_answer_is_wrong() {
    use apricot::bench::report::CaseRecord;
    use apricot::reasoner::Provenance;
    let home = apricot::fridge::Home::paper();
    let case = case();
    // The first case's objects: juice and soft drinks, dairy, condiments and a vegetable; the
    // statement puts every one of those categories on a shelf the truth does not.
    let wrong = "I want fruits on the right side of top shelf, vegetables on the left side of top shelf, juice and \
                 soft drinks on the right side of bottom shelf, dairy products on the left side of bottom shelf, \
                 condiments on the right side of top shelf.";
    block_on(async {
        let server = FaultServer::respond_with(move |req| {
            let prompt = req.last_message();
            let reply = if prompt.contains("{\"preference\"") {
                serde_json::json!({ "preference": wrong }).to_string()
            } else {
                r#"{"done": true}"#.to_string()
            };
            Reply::text(reply).into()
        })
        .await;
        let (solved, reasoner, _) = llm_qa_on(&server, &case).await;
        let Provenance::Model { candidates } = &solved.provenance else { panic!("{:?}", solved.provenance) };
        assert_eq!((candidates.len(), candidates[0].sentence.as_str()), (1, wrong));
        assert!(candidates[0].completed.is_empty());
        assert_eq!(reasoner.fallbacks(), 0, "the model's own words, though the demonstrations contradict them");
        let record = CaseRecord::new(home, &case, 0, &solved, false).unwrap();
        assert!(!record.correct && record.reward < 1.0, "{record:?}");
    });
}

/// The baselines' questions are free-form: `bench` refuses them without a person on a model,
/// saying why and what to add.
#[test]
fn bench_refuses_the_llm_baselines_without_a_person_on_a_model() {
    let dir = crate::common::temp::temp_dir("llm-baselines-user");
    let dataset = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/benchmark-seed1.json");
    let args =
        ["bench", "--dataset", dataset, "--cases", "1", "--reasoner", "llm", "--llm-url", "http://127.0.0.1:9/v1"];
    let (ok, _, stderr) = crate::common::binary::run(&dir, &[&args[..], &["--methods", "llm-qa"]].concat(), "");
    assert!(!ok);
    assert!(stderr.contains("--methods llm-qa") && stderr.contains("--llm-user"), "{stderr}");
}
