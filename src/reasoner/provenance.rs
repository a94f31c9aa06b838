//! Where a case's candidate preferences came from: the embedded engine's own proposal, the
//! language model's candidates (each with how it was read and which categories the engine
//! completed), or the engine standing in for a model that proposed nothing usable. Carried by
//! the hypothesis space into the session, `results.json`, `learn`'s transcript and the console,
//! so that a number the engine produced is never reported as the model's.

use serde::Serialize;

/// How one of the model's sentences became a candidate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReadBy {
    /// Written in the rule language: the project's parser read it.
    Parser,
    /// Restated in the rule language by the model's `read` role.
    Model,
    /// Not sayable in the rule language: kept as free text, reasoned about by the model.
    FreeText,
}

/// One of the model's candidates, as it entered the case.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Origin {
    /// The model's own sentence.
    pub sentence: String,
    pub read_by: ReadBy,
    /// The categories the sentence said nothing about, which the engine's most probable rule
    /// filled (empty with `--llm-complete off`, or when it spoke for every category).
    pub completed: Vec<String>,
}

/// Where a case's candidates came from.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
#[serde(tag = "source", rename_all = "kebab-case")]
pub enum Provenance {
    /// The embedded engine's own proposal (the default back end): nothing stood in.
    #[default]
    Engine,
    /// The model's candidates, in the order it proposed them (duplicates and candidates the
    /// demonstrations rule out are not among them).
    Model { candidates: Vec<Origin> },
    /// The model proposed nothing usable; the engine's candidates stood in, for `why`.
    Fallback { why: String },
}

impl Provenance {
    /// Whether the engine stood in for the model.
    pub fn fell_back(&self) -> bool {
        matches!(self, Provenance::Fallback { .. })
    }

    /// How many categories the engine completed, over all the model's candidates.
    pub fn completed(&self) -> usize {
        match self {
            Provenance::Model { candidates } => candidates.iter().map(|c| c.completed.len()).sum(),
            _ => 0,
        }
    }

    /// A few words for the console's candidates panel (nothing for the engine's own).
    pub fn headline(&self) -> Option<String> {
        match self {
            Provenance::Engine => None,
            Provenance::Fallback { why } => Some(format!("⚠ the engine stood in for the model ({why})")),
            Provenance::Model { candidates } => {
                let n = crate::words::count(candidates.len(), "candidate");
                Some(match self.completed() {
                    0 => format!("the model's {n}"),
                    k => format!("the model's {n}, {} completed", crate::words::count(k, "category")),
                })
            }
        }
    }

    /// What the marks on the model's candidates mean, when some have one ([`Provenance::mark`]).
    pub fn legend(&self) -> Option<String> {
        let Provenance::Model { candidates } = self else { return None };
        let mut said = Vec::new();
        if candidates.iter().any(|c| c.read_by == ReadBy::Model) {
            said.push("[read] restated by the model");
        }
        if self.completed() > 0 {
            said.push("[+N] N categories the engine filled");
        }
        (!said.is_empty()).then(|| said.join(" · "))
    }

    /// The mark for the model's `index`th candidate, where the model did not give it alone in
    /// the rule language: `[read]` when its `read` role restated it, `[+N]` when the engine
    /// filled N categories, both as `[read +N]`. None for the engine's own candidates.
    pub fn mark(&self, index: usize) -> Option<String> {
        let Provenance::Model { candidates } = self else { return None };
        let origin = candidates.get(index)?;
        let read = origin.read_by == ReadBy::Model;
        match (read, origin.completed.len()) {
            (false, 0) => None,
            (true, 0) => Some("[read]".into()),
            (false, k) => Some(format!("[+{k}]")),
            (true, k) => Some(format!("[read +{k}]")),
        }
    }

    /// One line for a transcript or a log on a language model: who proposed the candidates, and
    /// what the engine did (nothing for the engine's own, where there is nothing to tell).
    pub fn summary(&self) -> Option<String> {
        Some(match self {
            Provenance::Engine => return None,
            Provenance::Fallback { why } => format!("candidates: the ENGINE STOOD IN for the model ({why})"),
            Provenance::Model { candidates } => {
                let count = |by: ReadBy| candidates.iter().filter(|c| c.read_by == by).count();
                let completed = self.completed();
                let mut line = format!(
                    "candidates: the model's {} ({} parsed, {} restated by the model, {} free text)",
                    candidates.len(),
                    count(ReadBy::Parser),
                    count(ReadBy::Model),
                    count(ReadBy::FreeText)
                );
                if completed > 0 {
                    let with = candidates.iter().filter(|c| !c.completed.is_empty()).count();
                    line += &format!("; the engine completed {completed} categories in {with} of them");
                }
                line
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn origin(read_by: ReadBy, completed: &[&str]) -> Origin {
        Origin { sentence: "s".into(), read_by, completed: completed.iter().map(|c| c.to_string()).collect() }
    }

    #[test]
    fn the_summary_says_who_proposed_and_what_the_engine_completed() {
        let p = Provenance::Model {
            candidates: vec![origin(ReadBy::Parser, &["fruits", "vegetables"]), origin(ReadBy::FreeText, &[])],
        };
        assert_eq!((p.fell_back(), p.completed()), (false, 2));
        assert_eq!(
            p.summary().unwrap(),
            "candidates: the model's 2 (1 parsed, 0 restated by the model, 1 free text); \
             the engine completed 2 categories in 1 of them"
        );
        let f = Provenance::Fallback { why: "no usable answer".into() };
        let said = f.summary().unwrap();
        assert!(f.fell_back() && said.contains("ENGINE STOOD IN") && said.contains("no usable answer"));
        assert_eq!(Provenance::Engine.summary(), None);
        assert_eq!(p.headline().unwrap(), "the model's 2 candidates, 2 categories completed");
        assert_eq!(p.legend().unwrap(), "[+N] N categories the engine filled");
        assert_eq!((p.mark(0).as_deref(), p.mark(1), p.mark(2)), (Some("[+2]"), None, None));
        let read =
            Provenance::Model { candidates: vec![origin(ReadBy::Model, &[]), origin(ReadBy::Model, &["dairy"])] };
        assert_eq!((read.mark(0).as_deref(), read.mark(1).as_deref()), (Some("[read]"), Some("[read +1]")));
        assert_eq!(read.legend().unwrap(), "[read] restated by the model · [+N] N categories the engine filled");
        assert_eq!((Provenance::Engine.legend(), f.legend()), (None, None));
        assert_eq!(f.mark(0), None);
        assert_eq!(Provenance::Engine.headline(), None);
        let json = serde_json::to_value(&p).unwrap();
        assert_eq!(json["source"], "model");
        assert_eq!(json["candidates"][0]["read_by"], "parser");
        assert_eq!(serde_json::to_value(&f).unwrap()["source"], "fallback");
    }
}
