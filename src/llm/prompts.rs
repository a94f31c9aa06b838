//! The prompts: one minijinja template per role in `prompts/` (built into the binary), rendered
//! strictly: a variable the caller did not give is an error naming the template and the
//! variable, never silent empty text. A template's output is the user message; the text it sets
//! as `system` is the system message. The typed helpers turn the fridge, plans and
//! demonstrations into the plain lists the templates read (names, never ids).

use minijinja::{Environment, UndefinedBehavior, Value as Jinja};
use serde::Serialize;
use serde_json::{Value, json};

use super::client::Message;
use super::{LlmError, Role};
use crate::dataset::{Demonstration, Scenario};
use crate::fridge::{Catalog, Category, FridgeState, GeneralLocation, Location, ObjectId, Subcategory};
use crate::plan::SemanticPlan;
use crate::preference::text::render_clause;
use crate::preference::{Rule, RuleKind};

/// Every template by name: the roles', the re-ask, and the shared pieces they include.
const TEMPLATES: [(&str, &str); 11] = [
    ("interview", include_str!("../../prompts/interview.j2")),
    ("propose", include_str!("../../prompts/propose.j2")),
    ("plan", include_str!("../../prompts/plan.j2")),
    ("score", include_str!("../../prompts/score.j2")),
    ("questions", include_str!("../../prompts/questions.j2")),
    ("likelihood", include_str!("../../prompts/likelihood.j2")),
    ("read", include_str!("../../prompts/read.j2")),
    ("user", include_str!("../../prompts/user.j2")),
    ("reask", include_str!("../../prompts/reask.j2")),
    ("_fridge.j2", include_str!("../../prompts/_fridge.j2")),
    ("_macros.j2", include_str!("../../prompts/_macros.j2")),
];

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("prompt template '{template}': {problem}")]
pub struct PromptError {
    pub template: String,
    pub problem: String,
}

impl From<PromptError> for LlmError {
    fn from(e: PromptError) -> LlmError {
        let fix = format!("fix prompts/{}.j2 or what the caller passes to it", e.template);
        LlmError::configuration(e.to_string(), fix)
    }
}

pub struct Prompts {
    env: Environment<'static>,
}

impl std::fmt::Debug for Prompts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Prompts")
    }
}

/// One side of a pair of candidates, for the question role.
pub struct Guess<'a> {
    pub preference: &'a str,
    pub plan: &'a SemanticPlan,
    /// R(this plan, candidate A) and R(this plan, candidate B).
    pub scores: [f64; 2],
}

impl Prompts {
    /// The templates shipped in `prompts/`.
    pub fn builtin() -> Prompts {
        let mut env = Environment::new();
        env.set_undefined_behavior(UndefinedBehavior::Strict);
        let syntax = minijinja::syntax::SyntaxConfig::builder().trim_blocks(true).lstrip_blocks(true).build();
        env.set_syntax(syntax.expect("the default delimiters are valid"));
        env.set_debug(true);
        for (name, source) in TEMPLATES {
            env.add_template(name, source).expect("the shipped templates parse (checked by a test)");
        }
        Prompts { env }
    }

    /// The role's template with `vars`: its system message (if it sets one) and its user message.
    pub fn render(&self, template: &str, vars: &Value) -> Result<Vec<Message>, PromptError> {
        let fail = |problem: String| PromptError { template: template.to_string(), problem };
        let tmpl = self.env.get_template(template).map_err(|e| fail(e.to_string()))?;
        let given = vars.as_object().ok_or_else(|| fail("the variables must be a JSON object".into()))?;
        let mut needed: Vec<String> = tmpl.undeclared_variables(false).into_iter().collect();
        needed.sort();
        if let Some(missing) =
            needed.iter().find(|v| !given.contains_key(*v) && self.env.globals().all(|(g, _)| g != v.as_str()))
        {
            return Err(fail(format!("needs the variable '{missing}', which was not given")));
        }
        let rendered =
            tmpl.render_captured(Jinja::from(minijinja::value::Serde(vars))).map_err(|e| fail(describe(&e)))?;
        let system = rendered.state().lookup("system").map(|s| s.to_string()).unwrap_or_default();
        let mut messages = Vec::new();
        if !system.trim().is_empty() {
            messages.push(Message::system(system.trim()));
        }
        messages.push(Message::user(rendered.output().trim()));
        Ok(messages)
    }

    /// What to say when an answer could not be used: the problem, to be fixed.
    pub fn reask(&self, problem: &str) -> Result<Message, PromptError> {
        let mut messages = self.render("reask", &json!({ "problem": problem.trim_end_matches('.') }))?;
        Ok(messages.pop().expect("a rendering has a user message"))
    }

    /// Candidate preferences from the demonstrations (the paper's N = `n`).
    pub fn propose(
        &self,
        catalog: &Catalog,
        demonstrations: &[Demonstration],
        n: usize,
    ) -> Result<Vec<Message>, PromptError> {
        let mut vars = demonstration_vars(catalog, demonstrations);
        vars["n"] = json!(n);
        self.render(Role::Propose.name(), &vars)
    }

    /// The paper's question-asking baselines: the next question (or none), or with `decide` the
    /// preference (`candidates` empty: in words) or the chosen candidate. `transcript` holds each
    /// question asked and its answer ("yes", "no", "not sure").
    pub fn interview(
        &self,
        catalog: &Catalog,
        demonstrations: &[Demonstration],
        candidates: &[String],
        transcript: &[(String, &str)],
        decide: bool,
        questions_left: usize,
    ) -> Result<Vec<Message>, PromptError> {
        let mut vars = demonstration_vars(catalog, demonstrations);
        vars["candidates"] = json!(candidates);
        vars["transcript"] =
            json!(transcript.iter().map(|(q, a)| json!({"question": q, "answer": a})).collect::<Vec<_>>());
        vars["decide"] = json!(decide);
        vars["questions_left"] = json!(questions_left);
        self.render("interview", &vars)
    }
}

/// The rule language and the demonstrations (their objects glossed), as every prompt that reads
/// the demonstrations shows them.
fn demonstration_vars(catalog: &Catalog, demonstrations: &[Demonstration]) -> Value {
    let shown: Vec<ObjectId> = demonstrations
        .iter()
        .flat_map(|d| {
            d.initial
                .items()
                .chain(d.final_state.items())
                .map(|(_, it)| it.object)
                .chain(d.objects_to_put_away.iter().copied())
        })
        .collect();
    let demos: Vec<Value> = demonstrations
        .iter()
        .map(|d| {
            json!({
                "before": shelves(catalog, &d.initial),
                "after": shelves(catalog, &d.final_state),
                "put_away": names(catalog, &d.objects_to_put_away),
            })
        })
        .collect();
    let mut vars = language();
    vars["objects"] = json!(glossary(catalog, &shown));
    vars["demonstrations"] = json!(demos);
    vars
}

impl Prompts {
    /// A plan for the scenario under a preference; after a failed attempt, what did not fit and
    /// which half-shelves to leave to objects without a choice.
    pub fn plan(
        &self,
        catalog: &Catalog,
        scenario: &Scenario,
        preference: &str,
        did_not_fit: &[(ObjectId, Location)],
        keep_free: &[Location],
    ) -> Result<Vec<Message>, PromptError> {
        let mut vars = language();
        vars["preference"] = json!(preference);
        vars["initial"] = json!(shelves(catalog, &scenario.initial));
        vars["objects"] = json!(described(catalog, &scenario.objects_to_put_away));
        vars["did_not_fit"] = json!(
            did_not_fit
                .iter()
                .map(|(o, l)| json!({"object": catalog.name(*o), "location": l.name()}))
                .collect::<Vec<_>>()
        );
        vars["keep_free"] = json!(keep_free.iter().map(|l| l.name()).collect::<Vec<_>>());
        self.render(Role::Plan.name(), &vars)
    }

    /// Whether each placement of `plan`, made from `initial`, satisfies the preference.
    pub fn score(
        &self,
        catalog: &Catalog,
        initial: &FridgeState,
        preference: &str,
        plan: &SemanticPlan,
    ) -> Result<Vec<Message>, PromptError> {
        let vars = json!({
            "preference": preference,
            "initial": shelves(catalog, initial),
            "placements": steps(catalog, plan),
        });
        self.render(Role::Score.name(), &vars)
    }

    /// `n` questions that tell candidates A and B apart, shown with their plans in the scenario.
    pub fn questions(
        &self,
        catalog: &Catalog,
        scenario: &Scenario,
        guesses: [Guess<'_>; 2],
        n: usize,
    ) -> Result<Vec<Message>, PromptError> {
        let guesses: Vec<Value> = guesses
            .iter()
            .zip(["A", "B"])
            .map(|(g, name)| {
                json!({
                    "name": name,
                    "preference": g.preference,
                    "plan": steps(catalog, g.plan),
                    "score_a": format!("{:.2}", g.scores[0]),
                    "score_b": format!("{:.2}", g.scores[1]),
                })
            })
            .collect();
        let mut vars = language();
        vars["initial"] = json!(shelves(catalog, &scenario.initial));
        vars["objects"] = json!(names(catalog, &scenario.objects_to_put_away));
        vars["guesses"] = json!(guesses);
        vars["n"] = json!(n);
        self.render(Role::Questions.name(), &vars)
    }

    /// Would a person holding `preference` answer yes: the answer's first word carries P(yes).
    pub fn likelihood(&self, preference: &str, question: &str) -> Result<Vec<Message>, PromptError> {
        self.render(Role::Likelihood.name(), &json!({"preference": preference, "question": question}))
    }

    /// The simulated user: a person holding `preference` answers `question`.
    pub fn user(&self, preference: &str, question: &str) -> Result<Vec<Message>, PromptError> {
        self.render(Role::User.name(), &json!({"preference": preference, "question": question}))
    }

    /// A preference sentence restated as clauses of the rule language.
    pub fn read(&self, sentence: &str) -> Result<Vec<Message>, PromptError> {
        let mut vars = language();
        vars["sentence"] = json!(sentence);
        self.render(Role::Read.name(), &vars)
    }
}

/// What a render error says, with the expression that failed when the template source shows it.
fn describe(e: &minijinja::Error) -> String {
    let place = match (e.name(), e.line()) {
        (Some(name), Some(line)) => format!(" ({name} line {line})"),
        _ => String::new(),
    };
    let expression = e.range().zip(e.template_source()).and_then(|(r, src)| src.get(r)).map(str::trim);
    match (e.kind(), expression) {
        (minijinja::ErrorKind::UndefinedError, Some(expr)) => {
            format!("'{expr}' is undefined: a variable or field the caller did not give{place}")
        }
        _ => format!("{}{place}", e.detail().unwrap_or("cannot be rendered")),
    }
}

/// The vocabulary of the preference language, for the templates that explain it.
fn language() -> Value {
    let forms = [
        (RuleKind::Specific, Category::Fruits, Rule::Specific(Location::TopLeft)),
        (RuleKind::General, Category::Vegetables, Rule::General(GeneralLocation::BottomShelf)),
        (RuleKind::Together, Category::DairyProducts, Rule::Together),
        (RuleKind::NextTo, Category::Fruits, Rule::NextTo(Category::Vegetables)),
        (
            RuleKind::Except,
            Category::DairyProducts,
            Rule::Except { usual: Location::MiddleLeft, attribute: Subcategory::Cheese, other: Location::TopRight },
        ),
        (
            RuleKind::IfSpace,
            Category::Condiments,
            Rule::IfSpace { limit: 3, first: Location::BottomLeft, otherwise: Location::BottomRight },
        ),
    ];
    let kind = |k: RuleKind| match k {
        RuleKind::Specific => "specific",
        RuleKind::General => "general",
        RuleKind::Together => "together",
        RuleKind::NextTo => "next_to",
        RuleKind::Except => "except",
        RuleKind::IfSpace => "if_space",
    };
    json!({
        "locations": Location::ALL.map(Location::name),
        "general": GeneralLocation::ALL.map(GeneralLocation::name),
        "categories": Category::ALL.map(Category::name),
        "attributes": Subcategory::ALL.map(Subcategory::name),
        "rule_forms": forms.iter().map(|(k, c, r)| json!({"kind": kind(*k), "example": render_clause(*c, r)})).collect::<Vec<_>>(),
    })
}

#[derive(Serialize)]
struct Shelf {
    location: &'static str,
    objects: Vec<String>,
}

/// The half-shelves in canonical order, each with its objects from left to right.
fn shelves(catalog: &Catalog, state: &FridgeState) -> Vec<Shelf> {
    Location::ALL
        .into_iter()
        .map(|l| {
            let mut items: Vec<_> = state.at(l).iter().enumerate().collect();
            // Objects with positions in left-to-right order; the rest as they were added.
            items.sort_by(|(i, a), (j, b)| match (a.position, b.position) {
                (Some(p), Some(q)) => p[0].total_cmp(&q[0]),
                _ => i.cmp(j),
            });
            Shelf {
                location: l.name(),
                objects: items.into_iter().map(|(_, it)| catalog.name(it.object).to_string()).collect(),
            }
        })
        .collect()
}

fn names(catalog: &Catalog, objects: &[ObjectId]) -> Vec<String> {
    objects.iter().map(|o| catalog.name(*o).to_string()).collect()
}

/// Each distinct object once, with its category and attribute, in order of appearance.
fn glossary(catalog: &Catalog, objects: &[ObjectId]) -> Vec<Value> {
    let mut seen: Vec<ObjectId> = Vec::new();
    for o in objects {
        if !seen.contains(o) {
            seen.push(*o);
        }
    }
    described(catalog, &seen)
}

/// Every object in order (repeats kept), with its category and attribute.
fn described(catalog: &Catalog, objects: &[ObjectId]) -> Vec<Value> {
    objects
        .iter()
        .map(|o| {
            let info = catalog.get(*o);
            json!({"name": info.name, "category": info.category.name(), "attribute": info.subcategory.map(Subcategory::name)})
        })
        .collect()
}

fn steps(catalog: &Catalog, plan: &SemanticPlan) -> Vec<Value> {
    plan.actions.iter().map(|a| json!({"object": catalog.name(a.object), "location": a.region.name()})).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::Region;
    use crate::plan::Action;

    fn case() -> crate::dataset::Case {
        let text = include_str!("../../assets/benchmark-seed1.json");
        crate::dataset::format::parse("benchmark-seed1.json", text, crate::fridge::Catalog::builtin())
            .unwrap()
            .remove(0)
    }

    fn user_text(messages: &[Message]) -> &str {
        assert_eq!(messages.last().unwrap().role, "user");
        &messages.last().unwrap().content
    }

    #[test]
    fn every_role_renders_with_sample_inputs() {
        let prompts = Prompts::builtin();
        let catalog = Catalog::builtin();
        let case = case();
        let scenario = &case.scenarios[0];
        let first = scenario.objects_to_put_away[0];
        let plan = SemanticPlan {
            actions: scenario
                .objects_to_put_away
                .iter()
                .map(|o| Action { object: *o, region: Region::Specific(Location::TopLeft) })
                .collect(),
        };
        let pref = "I want fruits on the top shelf.";

        let m = prompts.propose(catalog, &case.demonstrations, 5).unwrap();
        assert_eq!(m.len(), 2);
        assert_eq!(m[0].role, "system");
        let text = user_text(&m);
        assert!(
            text.contains("## Demonstration 2")
                && text.contains("\"preferences\"")
                && text.contains("write 5 candidate")
        );
        assert!(text.contains(catalog.name(case.demonstrations[0].objects_to_put_away[0])));
        assert!(
            text.contains("\"fruits on the left side of top shelf\""),
            "rule forms come from the parser's own clauses"
        );
        assert!(!text.contains("{{") && !text.contains("{%"));

        let m = prompts.plan(catalog, scenario, pref, &[(first, Location::BottomLeft)], &[Location::TopRight]).unwrap();
        let text = user_text(&m);
        assert!(
            text.contains(pref)
                && text.contains("did not fit")
                && text.contains("found no room on the left side of bottom shelf")
        );
        assert!(text.contains("leave them to those objects where you can: right side of top shelf"));
        let calm = prompts.plan(catalog, scenario, pref, &[], &[]).unwrap();
        assert!(!user_text(&calm).contains("did not fit"));
        assert_eq!(
            user_text(&calm).matches(&format!("- {}:", catalog.name(first))).count(),
            scenario.objects_to_put_away.iter().filter(|o| **o == first).count(),
            "every object to put away is listed, repeats too"
        );

        let m = prompts.score(catalog, &scenario.initial, pref, &plan).unwrap();
        let text = user_text(&m);
        assert!(
            text.contains(&format!("1. {} on the left side of top shelf", catalog.name(first)))
                && text.contains("judgements")
        );

        let guesses = [
            Guess { preference: pref, plan: &plan, scores: [1.0, 0.5] },
            Guess { preference: "I want fruits on the bottom shelf.", plan: &plan, scores: [0.25, 1.0] },
        ];
        let m = prompts.questions(catalog, scenario, guesses, 2).unwrap();
        let text = user_text(&m);
        assert!(
            text.contains("# Guess A") && text.contains("# Guess B") && text.contains("guess A accepts: 0.25"),
            "{text}"
        );
        assert!(text.contains("write 2 yes-or-no questions"));

        for m in [
            prompts.likelihood(pref, "Do you keep fruits on top?").unwrap(),
            prompts.user(pref, "Do you keep fruits on top?").unwrap(),
        ] {
            let text = user_text(&m);
            assert!(text.contains(pref) && text.contains("Do you keep fruits on top?") && text.contains("narrower"));
        }
        let text = user_text(&prompts.read("Fruit goes up top.").unwrap()).to_string();
        assert!(
            text.contains("Fruit goes up top.") && text.contains("left side of bottom shelf if it holds fewer than 3")
        );

        let again = prompts.reask("\"freezer\" is not a place.").unwrap();
        assert_eq!(again.role, "user");
        assert!(
            again.content.starts_with("That answer could not be used: \"freezer\" is not a place."),
            "{}",
            again.content
        );
    }

    #[test]
    fn a_missing_variable_is_an_error_naming_the_template_and_the_variable() {
        let prompts = Prompts::builtin();
        let e = prompts.render("likelihood", &json!({"preference": "x"})).unwrap_err();
        assert_eq!(e.template, "likelihood");
        assert!(e.problem.contains("'question'"), "{e}");
        // A field missing inside a list the template walks: caught while rendering.
        let mut vars = language();
        vars["sentence"] = json!("s");
        vars["rule_forms"] = json!([{"kind": "specific"}]);
        let e = prompts.render("read", &vars).unwrap_err();
        assert!(e.to_string().contains("form.example") && e.to_string().contains("undefined"), "{e}");
        let e = prompts.render("no-such-role", &json!({})).unwrap_err();
        assert!(e.to_string().contains("no-such-role"));
        let as_llm: LlmError = e.into();
        assert!(as_llm.to_string().contains("prompts/no-such-role.j2"));
    }
}
