//! The generator's invariants (spec §4–§5) checked on every case of two seeds.

use super::layout::{EPS, pack, x_range};
use super::*;
use crate::dataset::format;
use crate::preference::{RuleKind, reward};
use std::collections::HashSet;
use std::sync::OnceLock;

const PER_GROUP: usize = 20;
const SEEDS: [u64; 2] = [7, 2024];

fn dataset(seed: u64) -> &'static [Case] {
    static SETS: OnceLock<Vec<Vec<Case>>> = OnceLock::new();
    let sets = SETS.get_or_init(|| SEEDS.iter().map(|&s| generate(s, PER_GROUP)).collect());
    &sets[SEEDS.iter().position(|&s| s == seed).expect("a seed of SEEDS")]
}

fn all_cases() -> impl Iterator<Item = &'static Case> {
    SEEDS.iter().flat_map(|&s| dataset(s).iter())
}

fn truth(case: &Case) -> Preference {
    case.ground_truth().unwrap_or_else(|e| panic!("case {}: {e}", case.id))
}

/// Every object has a position on its shelf floor, inside its half-shelf and under the shelf
/// above, and no two objects on a half-shelf overlap (touching is fine).
fn layout_problems(state: &FridgeState) -> Vec<String> {
    let catalog = Catalog::builtin();
    let mut problems = Vec::new();
    for l in Location::ALL {
        let (lo, hi) = x_range(l);
        let mut boxes = Vec::new();
        for it in state.at(l) {
            let info = catalog.get(it.object);
            let Some([x, y]) = it.position else {
                problems.push(format!("{} at {l} has no position", info.name));
                continue;
            };
            if (y - l.shelf().floor()).abs() > EPS || y + info.height > l.shelf().ceiling() + EPS {
                problems.push(format!("{} at {l} stands at y = {y}", info.name));
            }
            if x < lo - EPS || x + info.width > hi + EPS {
                problems.push(format!("{} at {l} spans {x}..{}", info.name, x + info.width));
            }
            boxes.push((x, x + info.width, &info.name));
        }
        for (i, a) in boxes.iter().enumerate() {
            for b in &boxes[i + 1..] {
                if a.0 < b.1 - EPS && b.0 < a.1 - EPS {
                    problems.push(format!("{} and {} overlap at {l}", a.2, b.2));
                }
            }
        }
    }
    problems
}

#[test]
fn cases_have_the_spec_shape_and_order() {
    let catalog = Catalog::builtin();
    for seed in SEEDS {
        let cases = dataset(seed);
        assert_eq!(cases.len(), 5 * PER_GROUP);
        for (i, case) in cases.iter().enumerate() {
            assert_eq!(case.id, i.to_string());
            assert_eq!(case.kind.unwrap(), Group::ALL[i / PER_GROUP]);
            assert_eq!(case.demonstrations.len(), 2);
            for d in &case.demonstrations {
                assert_eq!((d.initial.total(), d.final_state.total(), d.objects_to_put_away.len()), (3, 7, 4));
                let names: HashSet<ObjectId> = d.final_state.items().map(|(_, it)| it.object).collect();
                assert_eq!(names.len(), 7, "case {}: an object twice in a demonstration", case.id);
            }
            let s = &case.scenarios[0];
            assert_eq!((case.scenarios.len(), s.initial.total(), s.objects_to_put_away.len()), (1, 4, 6));
            let mut names: HashSet<ObjectId> = s.initial.items().map(|(_, it)| it.object).collect();
            names.extend(&s.objects_to_put_away);
            assert_eq!(names.len(), 10, "case {}: an object twice in the scenario", case.id);
            let shown: HashSet<Category> = case
                .demonstrations
                .iter()
                .flat_map(|d| d.final_state.items().map(|(_, it)| catalog.category(it.object)))
                .collect();
            assert_eq!(shown.len(), 5, "case {}: a category never shows", case.id);
        }
    }
}

#[test]
fn sub_variants_follow_the_spec_proportions() {
    for seed in SEEDS {
        let mut seen: Vec<(Group, Vec<RuleKind>)> = dataset(seed)
            .iter()
            .map(|case| {
                let mut kinds: Vec<RuleKind> =
                    truth(case).rules().map(|(_, r)| r.kind()).filter(|&k| k != RuleKind::Specific).collect();
                kinds.sort();
                (case.kind.unwrap(), kinds)
            })
            .collect();
        seen.sort();
        let count = |g: Group, kinds: &[RuleKind]| seen.iter().filter(|(sg, k)| *sg == g && k == kinds).count();
        use RuleKind as K;
        assert_eq!(count(Group::SpecificLocation, &[]), 20);
        assert_eq!(count(Group::GeneralLocation, &[K::General]), 10);
        assert_eq!(count(Group::GeneralLocation, &[K::General, K::General]), 10);
        assert_eq!(count(Group::RelativePosition, &[K::Together]), 10);
        assert_eq!(count(Group::RelativePosition, &[K::Together, K::Together]), 5);
        assert_eq!(count(Group::RelativePosition, &[K::NextTo]), 5);
        assert_eq!(count(Group::SubcategoryException, &[K::Except]), 10);
        assert_eq!(count(Group::SubcategoryException, &[K::Except, K::Except]), 10);
        assert_eq!(count(Group::Conditional, &[K::IfSpace]), 10);
        assert_eq!(count(Group::Conditional, &[K::IfSpace, K::IfSpace]), 10);
    }
}

#[test]
fn homes_are_distinct_and_special_rules_well_formed() {
    for case in all_cases() {
        let t = truth(case);
        let mut homes = Vec::new();
        for (c, rule) in t.rules() {
            assert!(rule.is_valid_for(c), "case {}: {rule:?}", case.id);
            match rule {
                Rule::Specific(l) | Rule::Except { usual: l, .. } | Rule::IfSpace { first: l, .. } => homes.push(l),
                Rule::NextTo(d) => assert!(matches!(t.rule(d), Some(Rule::Specific(_))), "case {}", case.id),
                _ => {}
            }
            if let Rule::IfSpace { limit, otherwise, .. } = rule {
                assert!((1..=3).contains(&limit));
                let first_of_other =
                    t.rules().any(|(d, r)| d != c && matches!(r, Rule::IfSpace { first, .. } if first == otherwise));
                assert!(!first_of_other, "case {}: overflow onto another conditional", case.id);
            }
        }
        let distinct: HashSet<Location> = homes.iter().copied().collect();
        assert_eq!(distinct.len(), homes.len(), "case {}: two categories share a home", case.id);
    }
}

#[test]
fn demonstrations_replay_with_full_reward() {
    let catalog = Catalog::builtin();
    for case in all_cases() {
        let t = truth(case);
        for (i, d) in case.demonstrations.iter().enumerate() {
            let plan = d.as_plan(catalog).unwrap_or_else(|e| panic!("case {} demo {i}: {e}", case.id));
            assert_eq!(reward(catalog, &t, &d.initial, &plan), 1.0, "case {} demo {i}", case.id);
        }
    }
}

#[test]
fn every_scenario_has_a_witness_that_scores_one_and_fits() {
    let catalog = Catalog::builtin();
    for case in all_cases() {
        let s = &case.scenarios[0];
        let w = witness(case, 0).unwrap_or_else(|| panic!("case {}: no witness", case.id));
        assert_eq!(w.plan.actions.len(), s.objects_to_put_away.len());
        assert_eq!(reward(catalog, &truth(case), &s.initial, &w.plan), 1.0, "case {}", case.id);
        assert_eq!(w.final_state.total(), s.initial.total() + s.objects_to_put_away.len());
        assert_eq!(layout_problems(&w.final_state), Vec::<String>::new(), "case {}", case.id);
        assert_eq!(witness_plan(case, 0), Some(w.plan));
    }
}

#[test]
fn every_state_is_laid_out_without_overlaps() {
    for case in all_cases() {
        for state in case.states() {
            assert_eq!(layout_problems(state), Vec::<String>::new(), "case {}", case.id);
        }
    }
}

#[test]
fn scenarios_defeat_the_naive_guess() {
    for case in all_cases().filter(|c| c.kind != Some(Group::SpecificLocation)) {
        assert!(is_discriminating(case, 0), "case {} ({})", case.id, case.gt_preference.as_deref().unwrap_or(""));
    }
    // Where every rule is a specific location the demonstrations show it exactly.
    for case in all_cases().filter(|c| c.kind == Some(Group::SpecificLocation)) {
        assert!(!is_discriminating(case, 0), "case {}", case.id);
    }
}

#[test]
fn ground_truth_sentences_round_trip() {
    for case in all_cases() {
        let t = truth(case);
        assert!(t.is_complete(), "case {}", case.id);
        assert_eq!(Some(text::render(&t)), case.gt_preference);
    }
}

#[test]
fn same_seed_same_cases_other_seed_differs() {
    assert_eq!(generate(SEEDS[0], PER_GROUP), dataset(SEEDS[0]));
    assert_ne!(dataset(SEEDS[0]), dataset(SEEDS[1]));
}

#[test]
fn written_cases_read_back_equal() {
    for seed in SEEDS {
        let text = format::to_json(dataset(seed)).to_string();
        let back = format::parse("generated.json", &text).expect("the written dataset parses");
        assert_eq!(back, dataset(seed));
    }
}

#[test]
fn other_group_sizes_scale_the_proportions() {
    assert!(generate(1, 0).is_empty());
    assert_eq!(variants(Group::RelativePosition, 1), vec![Variant::Together(1)]);
    assert_eq!(
        variants(Group::RelativePosition, 4),
        vec![Variant::Together(1), Variant::Together(1), Variant::Together(2), Variant::NextTo]
    );
    let cases = generate(3, 3);
    assert_eq!(cases.len(), 15);
    assert_eq!(cases.iter().map(|c| c.kind).collect::<Vec<_>>()[3..6], [Some(Group::GeneralLocation); 3]);
}

#[test]
fn packing_is_exact_and_rejects_what_cannot_fit() {
    // 0.2 + 0.3 fill a 0.5 span exactly; a third object cannot join them.
    assert_eq!(pack(&[(0.0, 0.5)], &[0.2, 0.3]), Some(vec![0.0, 0.2]));
    assert_eq!(pack(&[(0.0, 0.5)], &[0.2, 0.3, 0.1]), None);
    // Two gaps of 0.2 hold two objects of 0.2 but not one of 0.3.
    assert!(pack(&[(0.5, 0.7), (0.8, 1.0)], &[0.2, 0.2]).is_some());
    assert_eq!(pack(&[(0.5, 0.7), (0.8, 1.0)], &[0.3]), None);
}
