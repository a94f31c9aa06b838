//! The two replanning examples of the paper's appendix: a person adds vegetables where the bell
//! pepper was going, or takes out the bottles that kept the relish from its preferred place.

use apricot::fridge::{Catalog, Category, FridgeState, GeneralLocation, Item, Location};
use apricot::preference::{Preference, Rule};
use apricot::reasoner::embedded::Embedded;
use apricot::world::replan::replan;
use apricot::world::{Fridge2D, World};

fn put(state: &mut FridgeState, catalog: &Catalog, name: &str, at: Location, x: f64) {
    let object = catalog.id(name).unwrap_or_else(|| panic!("{name}"));
    state.add(at, Item { object, position: Some([x, at.shelf().floor()]) });
}

fn location_of(plan: &apricot::world::refine::Refined, catalog: &Catalog, name: &str) -> Location {
    let id = catalog.id(name).unwrap();
    plan.grounded
        .placements
        .iter()
        .find(|p| p.object == id)
        .map(|p| p.location)
        .unwrap_or_else(|| panic!("{name} not placed"))
}

fn assert_fits(now: &FridgeState, catalog: &Catalog, plan: &apricot::world::refine::Refined) {
    let mut world = World::from_state(Fridge2D::benchmark(), catalog, now).unwrap();
    world.placed.extend(plan.grounded.placements.iter().copied());
    assert!(world.violations().is_empty(), "{:?}", world.violations());
}

#[tokio::test]
async fn added_vegetables_push_the_bell_pepper_to_another_allowed_place() {
    let catalog = Catalog::builtin();
    let reasoner = Embedded::default();
    let pref = Preference::new()
        .with(Category::Vegetables, Rule::General(GeneralLocation::LeftSide))
        .with(Category::JuiceAndSoftDrinks, Rule::Specific(Location::TopLeft));
    let mut now = FridgeState::new();
    put(&mut now, catalog, "carrot", Location::MiddleLeft, 0.0);
    for (i, drink) in ["orange juice", "apple juice", "grape juice"].into_iter().enumerate() {
        put(&mut now, catalog, drink, Location::TopLeft, 0.15 * i as f64);
    }
    let pepper = catalog.id("bell pepper").unwrap();
    let (_, before) = replan(&reasoner, catalog, &[], &pref.into(), &now, &[pepper]).await.unwrap();
    assert_eq!(location_of(&before, catalog, "bell pepper"), Location::MiddleLeft);

    // The person fills the left side of the middle shelf with vegetables.
    for (i, veg) in ["lettuce", "cabbage"].into_iter().enumerate() {
        put(&mut now, catalog, veg, Location::MiddleLeft, 0.1 + 0.2 * i as f64);
    }
    let (_, after) = replan(&reasoner, catalog, &[], &pref.into(), &now, &[pepper]).await.unwrap();
    assert_eq!(location_of(&after, catalog, "bell pepper"), Location::BottomLeft);
    assert_eq!(after.reward, 1.0);
    assert_fits(&now, catalog, &after);
}

#[tokio::test]
async fn removed_bottles_free_the_preferred_place_for_the_relish() {
    let catalog = Catalog::builtin();
    let reasoner = Embedded::default();
    let pref = Preference::new().with(
        Category::Condiments,
        Rule::IfSpace { limit: 1, first: Location::TopRight, otherwise: Location::MiddleRight },
    );
    let mut now = FridgeState::new();
    put(&mut now, catalog, "coke bottle", Location::TopRight, 0.5);
    put(&mut now, catalog, "pepsi", Location::TopRight, 0.65);
    let (mustard, relish) = (catalog.id("mustard").unwrap(), catalog.id("relish").unwrap());
    let (_, before) = replan(&reasoner, catalog, &[], &pref.into(), &now, &[mustard, relish]).await.unwrap();
    assert_eq!(location_of(&before, catalog, "mustard"), Location::MiddleRight);
    assert_eq!(location_of(&before, catalog, "relish"), Location::MiddleRight);

    // The mustard goes in as planned; then the person takes the bottles out.
    let placed = before.grounded.placements.iter().find(|p| p.object == mustard).unwrap();
    now.add(placed.location, Item { object: mustard, position: Some([placed.rect.x, placed.rect.y]) });
    for bottle in ["coke bottle", "pepsi"] {
        now.remove(Location::TopRight, catalog.id(bottle).unwrap()).unwrap();
    }
    let (_, after) = replan(&reasoner, catalog, &[], &pref.into(), &now, &[relish]).await.unwrap();
    assert_eq!(location_of(&after, catalog, "relish"), Location::TopRight);
    assert_eq!(after.reward, 1.0);
    assert_fits(&now, catalog, &after);
}
