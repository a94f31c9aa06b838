//! Questions mean to a person what they mean to the engine: for every rule of every category
//! and every question the engine can ask, a person holding the rule who reads the question's
//! words literally (the `literal` user, whose reading is its own and looks only at how the rule
//! behaves in sample fridges) gives the answer the engine takes as true.

use apricot::fridge::Home;
use apricot::learner::Answer;
use apricot::preference::{Preference, all_rules};
use apricot::question::Query;
use apricot::user::User;
use apricot::user::literal::LiteralUser;

#[test]
fn a_literal_reader_answers_every_question_as_the_engine_expects() {
    let home = Home::paper();
    let mut disagreements = Vec::new();
    for c in home.categories() {
        let questions: Vec<(Query, String)> = Query::all_for(home, c).into_iter().map(|q| (q, q.text(home))).collect();
        for rule in all_rules(home, c) {
            let mut person = LiteralUser::new(Preference::single(c, rule), home);
            for (q, text) in &questions {
                let said = person.answer(text).expect("a simulated person is never gone");
                assert!(said.is_some(), "the literal reader cannot read '{text}'");
                let engine = q.truth(home, &rule);
                if said != Some(if engine { Answer::Yes } else { Answer::No }) {
                    disagreements.push(format!(
                        "{}: {rule:?}: '{text}': person {said:?}, engine {engine}",
                        home.category_name(c)
                    ));
                }
            }
        }
    }
    assert!(
        disagreements.is_empty(),
        "{} disagreements, e.g.\n{}",
        disagreements.len(),
        disagreements[..disagreements.len().min(10)].join("\n")
    );
}
