//! `apricot bench llm`: what preparing a case costs on the language-model back end when every
//! request takes a fixed time, measured against the scripted server (`llm::fault`) on loopback.
//! The scripted model proposes the embedded engine's N most probable whole preferences (never
//! the case's truth), each put in other words so that the project's parser cannot read it and
//! the model's read role must: the path a real model takes. Every case is prepared twice with
//! one on-disk cache: the first run's calls, rounds and wall time, and the rerun's calls (none).

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::dataset::Case;
use crate::fridge::Home;
use crate::learner::{LearnerConfig, Session};
use crate::llm::LlmConfig;
use crate::llm::fault::{FaultServer, Reply};
use crate::preference::text;
use crate::reasoner::embedded::{Embedded, EmbeddedConfig};
use crate::reasoner::llm::LlmReasoner;
use crate::reasoner::{Context, Reasoner, ReasonerError};

/// What the scripted model says in front of each candidate: words the rule language has none of.
const OTHER_WORDS: &str = "As far as I can tell from watching, ";

/// One case, prepared on a cold cache and again on a warm one.
pub struct CaseCost {
    pub id: String,
    pub calls: u64,
    /// The most requests the server had in flight at once.
    pub peak_in_flight: usize,
    pub seconds: f64,
    pub rerun_calls: u64,
    /// The candidates the learner kept (after reading and checking against the demonstrations).
    pub candidates: usize,
}

/// Prepares each case's first scenario on the LLM back end against a server that answers every
/// request after `latency`. `n` candidates are asked for, at most `in_flight` requests at once.
pub async fn measure(
    home: &Home,
    cases: &[Case],
    latency: Duration,
    n: usize,
    in_flight: usize,
    cache: &std::path::Path,
) -> Result<Vec<CaseCost>, ReasonerError> {
    // What the scripted model proposes for the case being prepared: each candidate's sentence
    // with the clauses its read role gives for it.
    let said: Arc<Mutex<Vec<Said>>> = Arc::default();
    let script = said.clone();
    let server = FaultServer::respond_with(move |req| {
        let candidates = script.lock().map(|s| s.clone()).unwrap_or_default();
        reply(req.last_message(), &candidates).after(latency)
    })
    .await;
    let engine = Embedded::new(EmbeddedConfig { candidates: Some(n), ..EmbeddedConfig::default() });
    let mut out = Vec::with_capacity(cases.len());
    let bar = super::progress::Progress::new(cases.len());
    for (i, case) in cases.iter().enumerate() {
        bar.at(format!("case {}", case.id));
        let Some(scenario) = case.scenarios.first() else { continue };
        let ctx = Context { home, demonstrations: &case.demonstrations, scenario };
        let proposed = engine.propose(ctx).await?;
        let sentences: Vec<Said> = proposed
            .factors
            .iter()
            .flat_map(|f| &f.hypotheses)
            .map(|h| {
                let rules = h.candidate.rules().into_iter().flat_map(|p| p.rules());
                Said {
                    sentence: format!("{OTHER_WORDS}{}", h.candidate.sentence(home)),
                    clauses: rules.map(|(c, r)| text::render_clause(home, c, &r)).collect(),
                }
            })
            .collect();
        if let Ok(mut s) = said.lock() {
            *s = sentences;
        }
        let dir = cache.join(format!("case-{i}"));
        let _ = std::fs::remove_dir_all(&dir);
        let config = LlmConfig {
            url: server.url(),
            cache_dir: Some(dir.clone()),
            candidates: n,
            max_in_flight: in_flight,
            timeout: latency + Duration::from_secs(30),
            ..LlmConfig::default()
        };
        let before = server.count();
        let started = Instant::now();
        let cold = LlmReasoner::new(config.clone(), EmbeddedConfig::default())?;
        let session = Session::prepare(&cold, ctx, LearnerConfig::default()).await?;
        let seconds = started.elapsed().as_secs_f64();
        // Counted where they arrive: the server sees every request, retries included.
        let calls = (server.count() - before) as u64;
        let warm = LlmReasoner::new(config, EmbeddedConfig::default())?;
        Session::prepare(&warm, ctx, LearnerConfig::default()).await?;
        let _ = std::fs::remove_dir_all(&dir);
        out.push(CaseCost {
            id: case.id.clone(),
            calls,
            peak_in_flight: server.peak_in_flight(),
            seconds,
            rerun_calls: (server.count() - before) as u64 - calls,
            candidates: session.factors.iter().map(|f| f.hypotheses.len()).sum(),
        });
    }
    Ok(out)
}

/// One candidate the scripted model proposes: its sentence in other words, and the clauses of
/// the rule language it reads back as.
#[derive(Clone)]
struct Said {
    sentence: String,
    clauses: Vec<String>,
}

/// The scripted model's answer to one request: the candidates for a propose prompt, and for a
/// read prompt the clauses of the candidate it quotes.
fn reply(prompt: &str, candidates: &[Said]) -> Reply {
    if let Some(said) = candidates.iter().find(|s| prompt.contains(s.sentence.as_str())) {
        return Reply::text(serde_json::json!({ "clauses": said.clauses }).to_string());
    }
    let sentences: Vec<&str> = candidates.iter().map(|s| s.sentence.as_str()).collect();
    Reply::text(serde_json::json!({ "preferences": sentences }).to_string())
}

/// The table `apricot bench llm` prints, with the means and the worst case.
pub fn table(rows: &[CaseCost], latency: Duration) -> String {
    use std::fmt::Write;
    let mut s = format!(
        "preparing a case on the LLM back end, every request answered after {} ms\n{:<8} {:>6} {:>9} {:>7} {:>11} {:>11}\n",
        latency.as_millis(),
        "case",
        "calls",
        "in flight",
        "wall s",
        "rerun calls",
        "candidates"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{:<8} {:>6} {:>9} {:>7.2} {:>11} {:>11}",
            r.id, r.calls, r.peak_in_flight, r.seconds, r.rerun_calls, r.candidates
        );
    }
    let n = rows.len().max(1) as f64;
    let mean = |f: fn(&CaseCost) -> f64| rows.iter().map(f).sum::<f64>() / n;
    let worst = |f: fn(&CaseCost) -> f64| rows.iter().map(f).fold(0.0, f64::max);
    let _ = writeln!(
        s,
        "mean: {:.1} calls, {:.2} s wall; worst: {:.0} calls, {:.2} s wall; rerun calls in all: {}",
        mean(|r| r.calls as f64),
        mean(|r| r.seconds),
        worst(|r| r.calls as f64),
        worst(|r| r.seconds),
        rows.iter().map(|r| r.rerun_calls).sum::<u64>()
    );
    s
}
