//! The prompts: one minijinja template per role in `prompts/` (built into the binary), rendered
//! strictly: a variable the caller did not give is an error naming the template and the
//! variable, never silent empty text. A template's output is the user message; the text it sets
//! as `system` is the system message. The typed helpers turn the fridge, plans and
//! demonstrations into the plain lists the templates read, in the home's words (names, never
//! ids): its layout's places and general locations and its taxonomy's categories and attributes.

use minijinja::{Environment, UndefinedBehavior, Value as Jinja};
use serde::Serialize;
use serde_json::{Value, json};

use super::message::Message;
use super::{LlmError, Role};
use crate::dataset::{Demonstration, Scenario};
use crate::fridge::{Category, FridgeState, Home, Location, ObjectId};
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

/// A strict environment with the templates' syntax, and no template yet.
fn environment() -> Environment<'static> {
    let mut env = Environment::new();
    env.set_undefined_behavior(UndefinedBehavior::Strict);
    let syntax = minijinja::syntax::SyntaxConfig::builder().trim_blocks(true).lstrip_blocks(true).build();
    env.set_syntax(syntax.expect("the default delimiters are valid"));
    env.set_debug(true);
    env
}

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
        let mut env = environment();
        for (name, source) in TEMPLATES {
            env.add_template(name, source).expect("the shipped templates parse (checked by a test)");
        }
        Prompts { env }
    }

    /// The templates of `dir` where it has them (`propose.j2`, `_fridge.j2`, … as in
    /// `prompts/`), the shipped ones for the rest (`APRICOT_PROMPTS_DIR`). A file that cannot be
    /// read or parsed, or one whose name is no template's, is an error naming it.
    pub fn with_overrides(dir: &std::path::Path) -> Result<Prompts, LlmError> {
        let file_of = |name: &str| if name.ends_with(".j2") { name.to_string() } else { format!("{name}.j2") };
        let bad = |path: &std::path::Path, problem: String| {
            LlmError::configuration(
                format!("APRICOT_PROMPTS_DIR: {}: {problem}", path.display()),
                "fix the file, or remove it to use the shipped template",
            )
        };
        let entries = std::fs::read_dir(dir).map_err(|e| bad(dir, format!("cannot read the folder ({e})")))?;
        for entry in entries.flatten() {
            let file = entry.file_name().to_string_lossy().to_string();
            if !TEMPLATES.iter().any(|(name, _)| file_of(name) == file) {
                let known: Vec<String> = TEMPLATES.iter().map(|(name, _)| file_of(name)).collect();
                return Err(bad(&entry.path(), format!("is no template's file (they are {})", known.join(", "))));
            }
        }
        let mut env = environment();
        for (name, shipped) in TEMPLATES {
            let path = dir.join(file_of(name));
            let source = match std::fs::read_to_string(&path) {
                Ok(text) => text,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => shipped.to_string(),
                Err(e) => return Err(bad(&path, format!("cannot be read ({e})"))),
            };
            env.add_template_owned(name, source).map_err(|e| bad(&path, describe(&e)))?;
        }
        Ok(Prompts { env })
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
        home: &Home,
        demonstrations: &[Demonstration],
        n: usize,
    ) -> Result<Vec<Message>, PromptError> {
        let mut vars = demonstration_vars(home, demonstrations);
        vars["n"] = json!(n);
        self.render(Role::Propose.name(), &vars)
    }

    /// The paper's question-asking baselines: the next question (or none), or with `decide` the
    /// preference (`candidates` empty: in words) or the chosen candidate. `transcript` holds each
    /// question asked and its answer ("yes", "no", "not sure").
    pub fn interview(
        &self,
        home: &Home,
        demonstrations: &[Demonstration],
        candidates: &[String],
        transcript: &[(String, &str)],
        decide: bool,
        questions_left: usize,
    ) -> Result<Vec<Message>, PromptError> {
        let mut vars = demonstration_vars(home, demonstrations);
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
fn demonstration_vars(home: &Home, demonstrations: &[Demonstration]) -> Value {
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
                "before": contents(home, &d.initial),
                "after": contents(home, &d.final_state),
                "put_away": names(home, &d.objects_to_put_away),
            })
        })
        .collect();
    let mut vars = language(home);
    vars["objects"] = json!(glossary(home, &shown));
    vars["demonstrations"] = json!(demos);
    vars
}

impl Prompts {
    /// A plan for the scenario under a preference; after a failed attempt, what did not fit and
    /// which places to leave to objects without a choice.
    pub fn plan(
        &self,
        home: &Home,
        scenario: &Scenario,
        preference: &str,
        did_not_fit: &[(ObjectId, Location)],
        keep_free: &[Location],
    ) -> Result<Vec<Message>, PromptError> {
        let mut vars = language(home);
        vars["preference"] = json!(preference);
        vars["initial"] = json!(contents(home, &scenario.initial));
        vars["objects"] = json!(described(home, &scenario.objects_to_put_away));
        vars["did_not_fit"] = json!(
            did_not_fit
                .iter()
                .map(|(o, l)| json!({"object": home.name(*o), "location": home.place_name(*l)}))
                .collect::<Vec<_>>()
        );
        vars["keep_free"] = json!(keep_free.iter().map(|l| home.place_name(*l)).collect::<Vec<_>>());
        self.render(Role::Plan.name(), &vars)
    }

    /// Whether each placement of `plan`, made from `initial`, satisfies the preference.
    pub fn score(
        &self,
        home: &Home,
        initial: &FridgeState,
        preference: &str,
        plan: &SemanticPlan,
    ) -> Result<Vec<Message>, PromptError> {
        let vars = json!({
            "preference": preference,
            "initial": contents(home, initial),
            "placements": steps(home, plan),
        });
        self.render(Role::Score.name(), &vars)
    }

    /// `n` questions that tell candidates A and B apart, shown with their plans in the scenario.
    pub fn questions(
        &self,
        home: &Home,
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
                    "plan": steps(home, g.plan),
                    "score_a": format!("{:.2}", g.scores[0]),
                    "score_b": format!("{:.2}", g.scores[1]),
                })
            })
            .collect();
        let mut vars = language(home);
        vars["initial"] = json!(contents(home, &scenario.initial));
        vars["objects"] = json!(names(home, &scenario.objects_to_put_away));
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
    pub fn read(&self, home: &Home, sentence: &str) -> Result<Vec<Message>, PromptError> {
        let mut vars = language(home);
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

/// The vocabulary of the preference language in the home's words, for the templates that
/// explain it: every place, every general location with its places, every category and
/// attribute, and an example clause of each rule form.
fn language(home: &Home) -> Value {
    let place_names = |l: Location| home.place_name(l).to_string();
    let group = |g| {
        let places: Vec<String> = home.layout.group(g).members.iter().map(place_names).collect();
        json!({"name": home.group_name(g), "places": places})
    };
    let general: Vec<Value> = home.layout.groups().map(group).collect();
    let kind = |k: RuleKind| match k {
        RuleKind::Specific => "specific",
        RuleKind::General => "general",
        RuleKind::Together => "together",
        RuleKind::NextTo => "next_to",
        RuleKind::Except => "except",
        RuleKind::IfSpace => "if_space",
    };
    let forms: Vec<Value> = examples(home)
        .iter()
        .map(|(c, r)| json!({"kind": kind(r.kind()), "example": render_clause(home, *c, r)}))
        .collect();
    json!({
        "locations": home.places().map(place_names).collect::<Vec<_>>(),
        "general": general,
        "categories": home.categories().map(|c| home.category_name(c)).collect::<Vec<_>>(),
        "attributes": home.taxonomy().all_attributes().map(|a| home.attribute_name(a)).collect::<Vec<_>>(),
        "rule_forms": forms,
    })
}

/// An example of each rule form (a category and its rule), built from the home so that it holds
/// for any layout and taxonomy: the simple forms take the first categories and the first place,
/// the others the last categories and places (on the paper's fridge: fruits on the left side of
/// top shelf, vegetables on the bottom shelf, …, condiments on the two halves of the bottom
/// shelf). A form the home cannot show is left out: `general` without general locations,
/// `next_to` with one category, `except` without an attribute, `except` and `if_space` with one
/// place.
fn examples(home: &Home) -> Vec<(Category, Rule)> {
    let categories: Vec<Category> = home.categories().collect();
    let places: Vec<Location> = home.places().collect();
    let (n, m) = (categories.len(), places.len());
    let first = categories[0];
    let second = categories[1.min(n - 1)];
    let late = categories[n.saturating_sub(2)];
    let last = categories[n - 1];
    let mut forms = vec![(first, Rule::Specific(places[0]))];
    // A general location that holds the last place, else the last one.
    let groups = || home.layout.groups();
    let around_last = groups().find(|&g| home.layout.group(g).members.contains(places[m - 1]));
    if let Some(g) = around_last.or_else(|| groups().last()) {
        forms.push((second, Rule::General(g)));
    }
    forms.push((late, Rule::Together));
    if n > 1 {
        forms.push((first, Rule::NextTo(second)));
    }
    if m > 1 {
        let tax = home.taxonomy();
        let with_attribute =
            std::iter::once(late).chain(categories.iter().copied()).find(|&c| !tax.subcategories(c).is_empty());
        if let Some(c) = with_attribute {
            let attribute = *tax.subcategories(c).last().expect("the category has an attribute");
            let usual = places[if m > 2 { 2 } else { 0 }];
            forms.push((c, Rule::Except { usual, attribute, other: places[1] }));
        }
        forms.push((last, Rule::IfSpace { limit: 3, first: places[m - 2], otherwise: places[m - 1] }));
    }
    forms
}

/// One place and what stands on it, as the templates list a fridge.
#[derive(Serialize)]
struct Contents<'a> {
    location: &'a str,
    objects: Vec<String>,
}

/// The places in canonical order, each with its objects from left to right.
fn contents<'a>(home: &'a Home, state: &FridgeState) -> Vec<Contents<'a>> {
    home.places()
        .map(|l| {
            let mut items: Vec<_> = state.at(l).iter().enumerate().collect();
            // Objects with positions in left-to-right order; the rest as they were added.
            items.sort_by(|(i, a), (j, b)| match (a.position, b.position) {
                (Some(p), Some(q)) => p[0].total_cmp(&q[0]),
                _ => i.cmp(j),
            });
            Contents {
                location: home.place_name(l),
                objects: items.into_iter().map(|(_, it)| home.name(it.object).to_string()).collect(),
            }
        })
        .collect()
}

fn names(home: &Home, objects: &[ObjectId]) -> Vec<String> {
    objects.iter().map(|o| home.name(*o).to_string()).collect()
}

/// Each distinct object once, with its category and attribute, in order of appearance.
fn glossary(home: &Home, objects: &[ObjectId]) -> Vec<Value> {
    let mut seen: Vec<ObjectId> = Vec::new();
    for o in objects {
        if !seen.contains(o) {
            seen.push(*o);
        }
    }
    described(home, &seen)
}

/// Every object in order (repeats kept), with its category and attribute.
fn described(home: &Home, objects: &[ObjectId]) -> Vec<Value> {
    objects
        .iter()
        .map(|o| {
            let info = home.get(*o);
            let attribute = info.subcategory.map(|a| home.attribute_name(a));
            json!({"name": info.name, "category": home.category_name(info.category), "attribute": attribute})
        })
        .collect()
}

fn steps(home: &Home, plan: &SemanticPlan) -> Vec<Value> {
    plan.actions
        .iter()
        .map(|a| json!({"object": home.name(a.object), "location": home.region_name(a.region)}))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::Region;
    use crate::fridge::testing::*;
    use crate::plan::Action;

    fn case() -> crate::dataset::Case {
        let text = include_str!("../../assets/benchmark-seed1.json");
        crate::dataset::format::parse("benchmark-seed1.json", text, crate::fridge::Home::paper()).unwrap().remove(0)
    }

    fn user_text(messages: &[Message]) -> &str {
        assert_eq!(messages.last().unwrap().role, "user");
        &messages.last().unwrap().content
    }

    /// `APRICOT_PROMPTS_DIR`: a template there replaces the shipped one of its name, the others
    /// stay; a template that does not parse, or a file that is no template's, names the file.
    #[test]
    fn a_prompts_folder_overrides_the_templates_it_has() {
        let dir = std::env::temp_dir().join(format!("apricot-prompts-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("reask.j2");
        std::fs::write(&path, "MINE: {{ problem }}").unwrap();
        let prompts = Prompts::with_overrides(&dir).unwrap();
        assert_eq!(prompts.reask("too long").unwrap().content, "MINE: too long");
        let home = Home::paper();
        let shipped = Prompts::builtin().read(home, "Fruit goes up top.").unwrap();
        assert_eq!(prompts.read(home, "Fruit goes up top.").unwrap(), shipped, "the others are the shipped ones");
        std::fs::write(&path, "{% if %}").unwrap();
        let e = Prompts::with_overrides(&dir).unwrap_err().to_string();
        assert!(e.contains("reask.j2"), "{e}");
        std::fs::remove_file(&path).unwrap();
        std::fs::write(dir.join("propse.j2"), "typo").unwrap();
        let e = Prompts::with_overrides(&dir).unwrap_err().to_string();
        assert!(e.contains("propse.j2") && e.contains("propose.j2"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn every_role_renders_with_sample_inputs() {
        let prompts = Prompts::builtin();
        let home = Home::paper();
        let case = case();
        let scenario = &case.scenarios[0];
        let first = scenario.objects_to_put_away[0];
        let plan = SemanticPlan {
            actions: scenario
                .objects_to_put_away
                .iter()
                .map(|o| Action { object: *o, region: Region::Specific(TOP_LEFT) })
                .collect(),
        };
        let pref = "I want fruits on the top shelf.";

        let m = prompts.propose(home, &case.demonstrations, 5).unwrap();
        assert_eq!(m.len(), 2);
        assert_eq!(m[0].role, "system");
        let text = user_text(&m);
        assert!(
            text.contains("## Demonstration 2")
                && text.contains("\"preferences\"")
                && text.contains("write 5 candidate")
        );
        assert!(text.contains(home.name(case.demonstrations[0].objects_to_put_away[0])));
        assert!(
            text.contains("\"fruits on the left side of top shelf\""),
            "rule forms come from the parser's own clauses"
        );
        assert!(text.contains("- top shelf: left side of top shelf, right side of top shelf\n"), "{text}");
        assert!(!text.contains("{{") && !text.contains("{%"));

        let m = prompts.plan(home, scenario, pref, &[(first, BOTTOM_LEFT)], &[TOP_RIGHT]).unwrap();
        let text = user_text(&m);
        assert!(
            text.contains(pref)
                && text.contains("did not fit")
                && text.contains("found no room on the left side of bottom shelf")
        );
        assert!(text.contains("leave them to those objects where you can: right side of top shelf"));
        let calm = prompts.plan(home, scenario, pref, &[], &[]).unwrap();
        assert!(!user_text(&calm).contains("did not fit"));
        assert_eq!(
            user_text(&calm).matches(&format!("- {}:", home.name(first))).count(),
            scenario.objects_to_put_away.iter().filter(|o| **o == first).count(),
            "every object to put away is listed, repeats too"
        );

        let m = prompts.score(home, &scenario.initial, pref, &plan).unwrap();
        let text = user_text(&m);
        assert!(
            text.contains(&format!("1. {} on the left side of top shelf", home.name(first)))
                && text.contains("judgements")
        );

        let guesses = [
            Guess { preference: pref, plan: &plan, scores: [1.0, 0.5] },
            Guess { preference: "I want fruits on the bottom shelf.", plan: &plan, scores: [0.25, 1.0] },
        ];
        let m = prompts.questions(home, scenario, guesses, 2).unwrap();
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
        let text = user_text(&prompts.read(home, "Fruit goes up top.").unwrap()).to_string();
        assert!(
            text.contains("Fruit goes up top.") && text.contains("left side of bottom shelf if it holds fewer than 3")
        );
        assert!(
            text.contains(
                "\"dairy products on the left side of middle shelf but cheese on the right side of top shelf\""
            ),
            "{text}"
        );

        let again = prompts.reask("\"freezer\" is not a place.").unwrap();
        assert_eq!(again.role, "user");
        assert!(
            again.content.starts_with("That answer could not be used: \"freezer\" is not a place."),
            "{}",
            again.content
        );
    }

    /// A fridge unlike the paper's: a shelf over a drawer, no general locations.
    fn shelf_and_drawer() -> Home {
        let places = "name = \"two\"\nmetres_per_unit = 1.0\n\
            [[place]]\nname = \"upper shelf\"\nkind = \"shelf\"\nx = [0.0, 0.5]\nfloor = 0.4\nheight = 0.3\ndepth = 0.4\n\
            [[place]]\nname = \"crisper\"\nkind = \"drawer\"\nx = [0.0, 0.5]\nfloor = 0.0\nheight = 0.3\ndepth = 0.4\n";
        let layout = crate::fridge::Layout::parse("two.toml", places).unwrap();
        Home::new(layout, Home::paper().catalog.clone()).unwrap()
    }

    #[test]
    fn the_language_is_the_homes_own_and_its_examples_read_back() {
        let other = shelf_and_drawer();
        for home in [Home::paper(), &other] {
            let vars = language(home);
            let kinds: Vec<&str> =
                vars["rule_forms"].as_array().unwrap().iter().map(|f| f["kind"].as_str().unwrap()).collect();
            let expected = if home.layout.groups().next().is_some() { 6 } else { 5 };
            assert_eq!(kinds.len(), expected, "{kinds:?}");
            for form in vars["rule_forms"].as_array().unwrap() {
                let example = form["example"].as_str().unwrap();
                assert!(crate::preference::text::parse_clause(home, example).is_ok(), "{example}");
            }
        }
        let vars = language(&other);
        assert_eq!(vars["locations"], json!(["upper shelf", "crisper"]));
        assert_eq!(vars["general"], json!([]));
        let text = user_text(&Prompts::builtin().read(&other, "Fruit goes up top.").unwrap()).to_string();
        assert!(text.contains("- upper shelf\n- crisper\n") && !text.contains("general location"), "{text}");
        assert!(text.contains("on the upper shelf but cheese on the crisper"), "{text}");
        assert!(!text.contains("left side") && !text.contains("half"), "{text}");
    }

    #[test]
    fn a_missing_variable_is_an_error_naming_the_template_and_the_variable() {
        let prompts = Prompts::builtin();
        let e = prompts.render("likelihood", &json!({"preference": "x"})).unwrap_err();
        assert_eq!(e.template, "likelihood");
        assert!(e.problem.contains("'question'"), "{e}");
        // A field missing inside a list the template walks: caught while rendering.
        let mut vars = language(Home::paper());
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
