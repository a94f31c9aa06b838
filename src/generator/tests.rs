//! The generator's invariants (spec §4) and each profile's group shapes (§5 for the benchmark,
//! households.rs for the households), checked on every case of two seeds.

use super::households::HouseholdGroup as H;
use super::layout::{EPS, pack};
use super::robustness::RobustnessGroup as Rb;
use super::*;
use crate::dataset::format;
use crate::preference::reward;
use std::collections::HashSet;
use std::sync::OnceLock;

const PER_GROUP: usize = 20;
/// Enough for every shape a households group promises (each of three_of_a_kind's five kinds
/// twice), few enough that the tests take a moment.
const HOUSEHOLDS_PER_GROUP: usize = 10;
const SEEDS: [u64; 2] = [7, 2024];

fn per_group(profile: Profile) -> usize {
    match profile {
        Profile::Benchmark => PER_GROUP,
        Profile::Households | Profile::Robustness => HOUSEHOLDS_PER_GROUP,
    }
}

fn dataset(profile: Profile, seed: u64) -> &'static [Case] {
    static SETS: OnceLock<Vec<Vec<Case>>> = OnceLock::new();
    let sets = SETS.get_or_init(|| {
        Profile::ALL
            .iter()
            .flat_map(|&p| SEEDS.iter().map(move |&s| generate(p, s, per_group(p), Home::paper()).unwrap()))
            .collect()
    });
    let p = Profile::ALL.iter().position(|&p| p == profile).expect("a profile");
    &sets[p * SEEDS.len() + SEEDS.iter().position(|&s| s == seed).expect("a seed of SEEDS")]
}

fn cases(profile: Profile) -> impl Iterator<Item = &'static Case> {
    SEEDS.iter().flat_map(move |&s| dataset(profile, s).iter())
}

fn all_cases() -> impl Iterator<Item = &'static Case> {
    Profile::ALL.into_iter().flat_map(cases)
}

fn in_group(group: H) -> impl Iterator<Item = &'static Case> {
    cases(Profile::Households).filter(move |c| c.label.as_deref() == Some(group.name()))
}

fn in_robustness_group(group: Rb) -> impl Iterator<Item = &'static Case> {
    cases(Profile::Robustness).filter(move |c| c.label.as_deref() == Some(group.name()))
}

/// How many placements of the case's demonstrations its group has slip (none outside the
/// robustness profile's slip groups).
fn slips_of(case: &Case) -> usize {
    match case.label.as_deref() {
        Some(l) if l == Rb::OneSlip.name() => 1,
        Some(l) if l == Rb::TwoSlips.name() => 2,
        _ => 0,
    }
}

/// A case named for messages: ids repeat across profiles.
fn who(case: &Case) -> String {
    format!("{} case {}", case.group_name(), case.id)
}

fn truth(case: &Case) -> Preference {
    let home = Home::paper();
    case.ground_truth(home).unwrap_or_else(|e| panic!("{}: {e}", who(case)))
}

/// The kinds of the case's special rules, sorted.
fn special_kinds(case: &Case) -> Vec<RuleKind> {
    let mut kinds: Vec<RuleKind> = special_rules(&truth(case)).into_iter().map(|(_, r)| r.kind()).collect();
    kinds.sort();
    kinds
}

/// The objects the case's demonstrations show in their final states.
fn shown(case: &Case) -> Vec<&'static ObjectInfo> {
    let home = Home::paper();
    case.demonstrations.iter().flat_map(|d| d.final_state.items().map(|(_, it)| home.get(it.object))).collect()
}

/// Every object has a position on its shelf floor, inside its half-shelf and under the shelf
/// above, and no two objects on a half-shelf overlap (touching is fine).
fn layout_problems(state: &FridgeState) -> Vec<String> {
    let home = Home::paper();
    let mut problems = Vec::new();
    for l in home.places() {
        let place = home.layout.place(l);
        let (lo, hi) = (place.left, place.right);
        let mut boxes = Vec::new();
        for it in state.at(l) {
            let l = &place.name;
            let info = home.get(it.object);
            let Some([x, y]) = it.position else {
                problems.push(format!("{} at {l} has no position", info.name));
                continue;
            };
            if (y - place.floor).abs() > EPS || y + info.height > place.top() + EPS {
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
                    problems.push(format!("{} and {} overlap at {}", a.2, b.2, place.name));
                }
            }
        }
    }
    problems
}

#[test]
fn cases_have_their_shape_and_order() {
    for profile in Profile::ALL {
        for seed in SEEDS {
            let n = per_group(profile);
            let cases = dataset(profile, seed);
            assert_eq!(cases.len(), 5 * n);
            for (i, case) in cases.iter().enumerate() {
                assert_eq!(case.id, i.to_string());
                let (kind, label) = match profile {
                    Profile::Benchmark => (Some(Group::ALL[i / n]), None),
                    Profile::Households => (None, Some(H::ALL[i / n].name())),
                    Profile::Robustness => (None, Some(Rb::ALL[i / n].name())),
                };
                assert_eq!((case.kind, case.label.as_deref()), (kind, label));
                let sparse = label == Some(H::SparseDemonstrations.name());
                let lone = label == Some(Rb::OneDemonstration.name());
                assert_eq!(case.demonstrations.len(), if lone { 1 } else { 2 }, "{}", who(case));
                for d in &case.demonstrations {
                    let sizes = (d.initial.total(), d.final_state.total(), d.objects_to_put_away.len());
                    if sparse {
                        let (before, after, put) = sizes;
                        assert!((4..=5).contains(&after) && (2..=3).contains(&put), "{}: {sizes:?}", who(case));
                        assert_eq!(before + put, after, "{}", who(case));
                    } else {
                        assert_eq!(sizes, (3, 7, 4), "{}", who(case));
                    }
                    let names: HashSet<ObjectId> = d.final_state.items().map(|(_, it)| it.object).collect();
                    assert_eq!(names.len(), sizes.1, "{}: an object twice in a demonstration", who(case));
                }
                let s = &case.scenarios[0];
                assert_eq!((case.scenarios.len(), s.initial.total(), s.objects_to_put_away.len()), (1, 4, 6));
                let mut names: HashSet<ObjectId> = s.initial.items().map(|(_, it)| it.object).collect();
                names.extend(&s.objects_to_put_away);
                assert_eq!(names.len(), 10, "{}: an object twice in the scenario", who(case));
                let categories: HashSet<Category> = shown(case).iter().map(|o| o.category).collect();
                assert!(sparse || categories.len() == 5, "{}: a category never shows", who(case));
            }
        }
    }
}

#[test]
fn sub_variants_follow_the_spec_proportions() {
    for seed in SEEDS {
        let mut seen: Vec<(Group, Vec<RuleKind>)> =
            dataset(Profile::Benchmark, seed).iter().map(|case| (case.kind.unwrap(), special_kinds(case))).collect();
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
fn household_groups_draw_the_preferences_they_promise() {
    for case in in_group(H::MixedKinds) {
        let kinds = special_kinds(case);
        let distinct: HashSet<RuleKind> = kinds.iter().copied().collect();
        assert!((2..=3).contains(&kinds.len()) && distinct.len() == kinds.len(), "{}: {kinds:?}", who(case));
    }
    for case in in_group(H::SharedHomes) {
        assert!(special_kinds(case).len() <= 1, "{}", who(case));
        let specific: Vec<Location> =
            truth(case).rules().filter_map(|(_, r)| if let Rule::Specific(l) = r { Some(l) } else { None }).collect();
        let distinct: HashSet<Location> = specific.iter().copied().collect();
        assert_eq!(specific.len() - distinct.len(), 1, "{}: not one shared half-shelf", who(case));
    }
    let with_special = in_group(H::SharedHomes).filter(|c| !special_kinds(c).is_empty()).count();
    assert_eq!(with_special, SEEDS.len() * HOUSEHOLDS_PER_GROUP.div_ceil(2));
    let mut kinds_seen = HashSet::new();
    for case in in_group(H::ThreeOfAKind) {
        let kinds = special_kinds(case);
        assert!(kinds.len() == 3 && kinds.iter().all(|&k| k == kinds[0]), "{}: {kinds:?}", who(case));
        kinds_seen.insert(kinds[0]);
    }
    assert_eq!(kinds_seen.len(), 5, "three_of_a_kind covers every kind");
    let benchmark_shapes: Vec<&[RuleKind]> =
        Group::ALL.into_iter().flat_map(|g| variant_weights(g).iter().map(|&(kinds, _)| kinds)).collect();
    for case in in_group(H::RandomScenarios).chain(in_group(H::SparseDemonstrations)) {
        assert!(benchmark_shapes.contains(&special_kinds(case).as_slice()), "{}", who(case));
    }
}

#[test]
fn sparse_demonstrations_still_show_every_special_rule() {
    for case in in_group(H::SparseDemonstrations) {
        let shown = shown(case);
        for (c, rule) in special_rules(&truth(case)) {
            assert!(shown.iter().any(|o| o.category == c), "{}: {c:?} never shows", who(case));
            if let Rule::Except { attribute, .. } = rule {
                assert!(shown.iter().any(|o| o.subcategory == Some(attribute)), "{}: {attribute:?}", who(case));
            }
        }
    }
}

#[test]
fn homes_are_distinct_and_special_rules_well_formed() {
    for case in all_cases() {
        let t = truth(case);
        let mut homes = Vec::new();
        let mut generals = HashSet::new();
        let every_special = special_kinds(case).len() == Home::paper().taxonomy().len();
        for (c, rule) in t.rules() {
            assert!(rule.is_valid_for(c), "{}: {rule:?}", who(case));
            match rule {
                Rule::Specific(l) | Rule::Except { usual: l, .. } | Rule::IfSpace { first: l, .. } => homes.push(l),
                // A plain category, or where every category is special one not itself next-to.
                Rule::NextTo(d) => match t.rule(d) {
                    Some(Rule::Specific(_)) => {}
                    Some(r) if every_special => assert_ne!(r.kind(), RuleKind::NextTo, "{}", who(case)),
                    other => panic!("{}: next to {d:?}, whose rule is {other:?}", who(case)),
                },
                Rule::General(g) => assert!(generals.insert(g), "{}: two rules on {g:?}", who(case)),
                Rule::Together => {}
            }
            if let Rule::IfSpace { limit, otherwise, .. } = rule {
                assert!((1..=3).contains(&limit));
                let first_of_other =
                    t.rules().any(|(d, r)| d != c && matches!(r, Rule::IfSpace { first, .. } if first == otherwise));
                assert!(!first_of_other, "{}: overflow onto another conditional", who(case));
            }
        }
        let distinct: HashSet<Location> = homes.iter().copied().collect();
        let shared = usize::from(case.label.as_deref() == Some(H::SharedHomes.name()));
        assert_eq!(homes.len() - distinct.len(), shared, "{}: categories sharing a home", who(case));
    }
}

/// Every placement of a demonstration satisfies the ground truth (R = 1), but for the slips
/// of the robustness profile's slip groups: exactly their number of placements does not.
#[test]
fn demonstrations_replay_with_full_reward_but_for_their_slips() {
    let home = Home::paper();
    for case in all_cases() {
        let t = truth(case);
        for (i, d) in case.demonstrations.iter().enumerate() {
            let plan = d.as_plan(home).unwrap_or_else(|e| panic!("{} demo {i}: {e}", who(case)));
            if slips_of(case) == 0 {
                assert_eq!(reward(home, &t, &d.initial, &plan), 1.0, "{} demo {i}", who(case));
            }
        }
        assert_eq!(slips::against(home, &t, &case.demonstrations), slips_of(case), "{}", who(case));
    }
}

/// The robustness groups draw what they promise: slip groups and the lone demonstration keep
/// a benchmark preference; the habit groups four or five special categories.
#[test]
fn robustness_groups_draw_the_cases_they_promise() {
    let benchmark_shapes: Vec<&[RuleKind]> =
        Group::ALL.into_iter().flat_map(|g| variant_weights(g).iter().map(|&(kinds, _)| kinds)).collect();
    for group in [Rb::OneSlip, Rb::TwoSlips, Rb::OneDemonstration] {
        for case in in_robustness_group(group) {
            let mut kinds = special_kinds(case);
            kinds.sort();
            assert!(benchmark_shapes.iter().any(|s| s == &kinds.as_slice()), "{}: {kinds:?}", who(case));
        }
    }
    for (group, k) in [(Rb::FourHabits, 4), (Rb::FiveHabits, 5)] {
        for case in in_robustness_group(group) {
            assert_eq!(special_kinds(case).len(), k, "{}", who(case));
        }
    }
    assert!(in_robustness_group(Rb::FiveHabits).any(|c| special_kinds(c).contains(&RuleKind::NextTo)));
}

#[test]
fn every_scenario_has_a_witness_that_scores_one_and_fits() {
    let home = Home::paper();
    for case in all_cases() {
        let s = &case.scenarios[0];
        let w = witness(home, case, 0).unwrap_or_else(|| panic!("{}: no witness", who(case)));
        assert_eq!(w.plan.actions.len(), s.objects_to_put_away.len());
        assert_eq!(reward(home, &truth(case), &s.initial, &w.plan), 1.0, "{}", who(case));
        assert_eq!(w.final_state.total(), s.initial.total() + s.objects_to_put_away.len());
        assert_eq!(layout_problems(&w.final_state), Vec::<String>::new(), "{}", who(case));
        assert_eq!(witness_plan(home, case, 0), Some(w.plan));
    }
}

#[test]
fn every_state_is_laid_out_without_overlaps() {
    for case in all_cases() {
        for state in case.states() {
            assert_eq!(layout_problems(state), Vec::<String>::new(), "{}", who(case));
        }
    }
}

#[test]
fn scenarios_defeat_the_naive_guess() {
    let random = |c: &Case| c.label.as_deref() == Some(H::RandomScenarios.name());
    for case in all_cases().filter(|c| !special_kinds(c).is_empty() && !random(c)) {
        assert!(
            is_discriminating(Home::paper(), case, 0),
            "{} ({})",
            who(case),
            case.gt_preference.as_deref().unwrap_or("")
        );
    }
    // Where every rule is a specific location the demonstrations show it exactly (or, for a
    // category they never show, leave every half-shelf a guess).
    for case in all_cases().filter(|c| special_kinds(c).is_empty()) {
        assert!(!is_discriminating(Home::paper(), case, 0), "{}", who(case));
    }
    // Scenarios not chosen to discriminate sometimes do not, even with a special rule.
    assert!(
        in_group(H::RandomScenarios).any(|c| !special_kinds(c).is_empty() && !is_discriminating(Home::paper(), c, 0))
    );
}

#[test]
fn ground_truth_sentences_round_trip() {
    let home = Home::paper();
    for case in all_cases() {
        let t = truth(case);
        assert!(t.is_complete(home), "{}", who(case));
        assert_eq!(Some(text::render(home, &t)), case.gt_preference);
    }
}

#[test]
fn same_seed_same_cases_other_seed_differs() {
    for profile in Profile::ALL {
        assert_eq!(generate(profile, SEEDS[0], per_group(profile), Home::paper()).unwrap(), dataset(profile, SEEDS[0]));
        assert_ne!(dataset(profile, SEEDS[0]), dataset(profile, SEEDS[1]));
    }
}

/// The benchmark profile writes the shipped set byte for byte, as `dataset generate` does
/// (tests/shipped_data.rs checks the command; this catches a change without building it).
#[test]
fn the_benchmark_profile_still_draws_the_shipped_set() {
    let cases = generate(Profile::Benchmark, 1, PER_GROUP, Home::paper()).unwrap();
    let written = serde_json::to_string_pretty(&format::to_json(&cases, Home::paper())).expect("JSON") + "\n";
    assert!(written == include_str!("../../assets/benchmark-seed1.json"), "assets/benchmark-seed1.json differs");
}

#[test]
fn written_cases_read_back_equal() {
    for profile in Profile::ALL {
        for seed in SEEDS {
            let text = format::to_json(dataset(profile, seed), Home::paper()).to_string();
            let back = format::parse("generated.json", &text, Home::paper()).expect("the written dataset parses");
            assert_eq!(back, dataset(profile, seed));
        }
    }
}

#[test]
fn other_group_sizes_scale_the_proportions() {
    use RuleKind as K;
    assert!(generate(Profile::Benchmark, 1, 0, Home::paper()).unwrap().is_empty());
    assert_eq!(variants(Group::RelativePosition, 1), vec![Variant::of(&[K::Together])]);
    assert_eq!(
        variants(Group::RelativePosition, 4),
        [&[K::Together][..], &[K::Together], &[K::Together; 2], &[K::NextTo]].map(Variant::of)
    );
    let cases = generate(Profile::Benchmark, 3, 3, Home::paper()).unwrap();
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
