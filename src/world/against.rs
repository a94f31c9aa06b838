//! Where a plan goes against the preference it was made for, and why: each placement the
//! preference does not allow (judged as the reward judges it, in the order placed) with, for
//! each place the preference wanted the object on, the world model's reason it could not stand
//! there once the plan is carried out (`World::flush`: too tall, or no free stretch wide
//! enough). A wanted place that still has room says so: the plan left it unused.

use super::{NoRoom, Placement, World};
use crate::fridge::{Home, Item, Location};
use crate::preference::{Preference, judge_action};

/// A placement against the preference.
#[derive(Clone, Debug, PartialEq)]
pub struct Against {
    pub placement: Placement,
    /// Each place the preference wanted the object on, and why it is not there: `None` when
    /// the plan left room there for it.
    pub wanted: Vec<(Location, Option<NoRoom>)>,
}

impl Against {
    /// Why, in a few words: for each wanted place, "no room on the right side of the middle
    /// shelf" or "too tall for the left side of the top shelf"; with `short` place names ("no room on mid
    /// R") where the full ones do not fit.
    pub fn reason(&self, home: &Home, short: bool) -> String {
        if self.wanted.is_empty() {
            return "the preference allows no place for it".to_string();
        }
        let name = |l: Location| match short {
            true => home.layout.short(l).to_string(),
            false => format!("the {}", home.place_words(l)),
        };
        let said: Vec<String> = self
            .wanted
            .iter()
            .map(|(l, why)| match why {
                Some(NoRoom::TooTall { .. }) => format!("too tall for {}", name(*l)),
                Some(NoRoom::TooWide { .. }) => format!("no room on {}", name(*l)),
                None => format!("room left on {}, unused", name(*l)),
            })
            .collect();
        said.join("; ")
    }

    /// The same with the world model's numbers: how tall or wide the object is and how much
    /// room each wanted place has.
    pub fn detail(&self, home: &Home) -> String {
        if self.wanted.is_empty() {
            return "the preference allows no place for it".to_string();
        }
        let said: Vec<String> = self
            .wanted
            .iter()
            .map(|(l, why)| match why {
                Some(no) => no.to_string(),
                None => format!("the {} has room for it, but the plan left it unused", home.place_words(*l)),
            })
            .collect();
        said.join("; ")
    }
}

/// The placements of `placements` (made in this order into `world`) that go against
/// `preference`, with why. A placement of a category the preference has no rule for is never
/// against it.
pub fn against(world: &World, home: &Home, preference: &Preference, placements: &[Placement]) -> Vec<Against> {
    let mut state = world.state();
    let mut out = Vec::new();
    for (i, p) in placements.iter().enumerate() {
        let action = crate::plan::Action { object: p.object, region: crate::fridge::Region::Specific(p.location) };
        let c = home.category(p.object);
        if let (Some(false), Some(rule)) = (judge_action(home, preference, &state, &action), preference.rule(c)) {
            let allowed = rule.allowed(home, c, p.object, &state);
            // The fridge once the plan is carried out, without this object.
            let mut after = world.clone();
            after.placed.extend(placements.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, q)| *q));
            let info = home.get(p.object);
            let wanted = allowed.iter().map(|l| (l, after.flush(l, info.width, info.height).err())).collect();
            out.push(Against { placement: *p, wanted });
        }
        state.add(p.location, Item { object: p.object, position: Some([p.rect.x, p.rect.y]) });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::testing::*;
    use crate::preference::Rule;
    use crate::world::Rect;

    fn at(home: &Home, name: &str, location: Location, x: f64) -> Placement {
        let o = home.id(name).unwrap();
        let info = home.get(o);
        let floor = crate::world::area(&home.layout, location).floor;
        Placement { object: o, location, rect: Rect { x, y: floor, w: info.width, h: info.height } }
    }

    /// Two bananas fill the right side of the middle shelf; the third, elsewhere, is against the
    /// preference because there is no room left, as the world model measures it.
    #[test]
    fn an_object_put_elsewhere_because_its_place_is_full_is_marked_no_room() {
        let home = Home::paper();
        let world = World::empty(&home.layout);
        let pref = Preference::new().with(FRUITS, Rule::Specific(MIDDLE_RIGHT));
        let plan = [
            at(home, "banana", MIDDLE_RIGHT, 0.5),
            at(home, "banana", MIDDLE_RIGHT, 0.7),
            at(home, "banana", TOP_LEFT, 0.0),
        ];
        let marks = against(&world, home, &pref, &plan);
        assert_eq!(marks.len(), 1);
        assert_eq!(marks[0].placement, plan[2]);
        assert_eq!(marks[0].reason(home, false), "no room on the right side of the middle shelf");
        assert_eq!(marks[0].reason(home, true), "no room on mid R");
        assert!(marks[0].detail(home).contains("the widest free stretch on the right side of the middle shelf is 0.1"));
    }

    /// A place the plan left free is not blamed on the fridge: the mark says it was unused.
    #[test]
    fn a_wanted_place_with_room_left_is_said_unused_and_a_too_tall_object_too_tall() {
        let home = Home::paper();
        let world = World::empty(&home.layout);
        let pref = Preference::new().with(FRUITS, Rule::Specific(MIDDLE_RIGHT));
        let plan = [at(home, "banana", TOP_LEFT, 0.0)];
        let marks = against(&world, home, &pref, &plan);
        assert_eq!(marks[0].wanted, vec![(MIDDLE_RIGHT, None)]);
        assert_eq!(marks[0].reason(home, false), "room left on the right side of the middle shelf, unused");
        // No object of the paper's catalog is taller than a shelf; a 0.4-high box is.
        let tall = World::empty(&home.layout).flush(MIDDLE_RIGHT, 0.1, 0.4).unwrap_err();
        let mark = Against { placement: plan[0], wanted: vec![(MIDDLE_RIGHT, Some(tall))] };
        assert_eq!(mark.reason(home, false), "too tall for the right side of the middle shelf");
    }

    #[test]
    fn placements_the_preference_allows_or_has_no_rule_for_are_not_marked() {
        let home = Home::paper();
        let world = World::empty(&home.layout);
        let pref = Preference::new().with(FRUITS, Rule::General(TOP_SHELF));
        let plan = [at(home, "banana", TOP_RIGHT, 0.5), at(home, "whole milk", BOTTOM_LEFT, 0.0)];
        assert!(against(&world, home, &pref, &plan).is_empty());
    }
}
