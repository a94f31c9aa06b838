//! The two replanning examples of the paper's appendix: a person adds vegetables where the bell
//! pepper was going, or takes out the bottles that kept the relish from its preferred place.

use crate::common::paper::*;
use apricot::fridge::{FridgeState, Home, Item, Location};
use apricot::preference::{Preference, Rule};
use apricot::reasoner::embedded::Embedded;
use apricot::world::World;
use apricot::world::default_planner::{BUDGET, Planned};
use apricot::world::replan::replan;

fn put(state: &mut FridgeState, home: &Home, name: &str, at: Location, x: f64) {
    let object = home.id(name).unwrap_or_else(|| panic!("{name}"));
    state.add(at, Item { object, position: Some([x, home.layout.place(at).floor]) });
}

fn location_of(plan: &Planned, home: &Home, name: &str) -> Location {
    let id = home.id(name).unwrap();
    plan.placements.iter().find(|p| p.object == id).map(|p| p.location).unwrap_or_else(|| panic!("{name} not placed"))
}

/// Every placement fits, and each is where the preference allows.
fn assert_fits(now: &FridgeState, home: &Home, plan: &Planned) {
    let mut world = World::from_state(home, now).unwrap();
    world.placed.extend(plan.placements.iter().copied());
    assert!(plan.unplaced.is_empty() && plan.against.is_empty(), "{plan:?}");
    assert!(world.violations().is_empty(), "{:?}", world.violations());
}

#[tokio::test]
async fn added_vegetables_push_the_bell_pepper_to_another_allowed_place() {
    let home = Home::paper();
    let reasoner = Embedded::default();
    let pref = Preference::new().with(VEGETABLES, Rule::General(LEFT_SIDE)).with(DRINKS, Rule::Specific(TOP_LEFT));
    let mut now = FridgeState::new();
    put(&mut now, home, "carrot", MIDDLE_LEFT, 0.0);
    for (i, drink) in ["orange juice", "apple juice", "grape juice"].into_iter().enumerate() {
        put(&mut now, home, drink, TOP_LEFT, 0.15 * i as f64);
    }
    let pepper = home.id("bell pepper").unwrap();
    let (_, before) = replan(&reasoner, home, &[], &pref.into(), &now, &[pepper], BUDGET).await.unwrap();
    assert_eq!(location_of(&before, home, "bell pepper"), MIDDLE_LEFT);

    // The person fills the left side of the middle shelf with vegetables.
    for (i, veg) in ["lettuce", "cabbage"].into_iter().enumerate() {
        put(&mut now, home, veg, MIDDLE_LEFT, 0.1 + 0.2 * i as f64);
    }
    let (_, after) = replan(&reasoner, home, &[], &pref.into(), &now, &[pepper], BUDGET).await.unwrap();
    assert_eq!(location_of(&after, home, "bell pepper"), BOTTOM_LEFT);
    assert_fits(&now, home, &after);
}

#[tokio::test]
async fn removed_bottles_free_the_preferred_place_for_the_relish() {
    let home = Home::paper();
    let reasoner = Embedded::default();
    let pref =
        Preference::new().with(CONDIMENTS, Rule::IfSpace { limit: 1, first: TOP_RIGHT, otherwise: MIDDLE_RIGHT });
    let mut now = FridgeState::new();
    put(&mut now, home, "coke bottle", TOP_RIGHT, 0.5);
    put(&mut now, home, "pepsi", TOP_RIGHT, 0.65);
    let (mustard, relish) = (home.id("mustard").unwrap(), home.id("relish").unwrap());
    let (_, before) = replan(&reasoner, home, &[], &pref.into(), &now, &[mustard, relish], BUDGET).await.unwrap();
    assert_eq!(location_of(&before, home, "mustard"), MIDDLE_RIGHT);
    assert_eq!(location_of(&before, home, "relish"), MIDDLE_RIGHT);

    // The mustard goes in as planned; then the person takes the bottles out.
    let placed = before.placements.iter().find(|p| p.object == mustard).unwrap();
    now.add(placed.location, Item { object: mustard, position: Some([placed.rect.x, placed.rect.y]) });
    for bottle in ["coke bottle", "pepsi"] {
        now.remove(TOP_RIGHT, home.id(bottle).unwrap()).unwrap();
    }
    let (_, after) = replan(&reasoner, home, &[], &pref.into(), &now, &[relish], BUDGET).await.unwrap();
    assert_eq!(location_of(&after, home, "relish"), TOP_RIGHT);
    assert_fits(&now, home, &after);
}
