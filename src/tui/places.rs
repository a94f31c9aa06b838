//! The fridge's places as the console and the case editor lay them out, whatever the layout:
//! rows by floor (the highest first), each row left to right; the name a row's floor shows; and
//! where the arrow keys go from a place (beside it in its row, or the nearest in x in the row
//! above or below). Knows the layout only.

use crate::fridge::{Layout, Location, LocationSet};

/// Floors closer than this are one row (layout units).
const SAME_FLOOR: f64 = 1e-6;

/// An arrow key's direction on the map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Arrow {
    Up,
    Down,
    Left,
    Right,
}

/// The places in rows: one row per floor, the highest first; within a row, the leftmost first.
pub fn rows(layout: &Layout) -> Vec<Vec<Location>> {
    let mut places: Vec<Location> = layout.places().collect();
    places.sort_by(|&a, &b| layout.place(b).floor.total_cmp(&layout.place(a).floor));
    let mut rows: Vec<Vec<Location>> = Vec::new();
    for l in places {
        match rows.last_mut() {
            Some(row) if (layout.place(row[0]).floor - layout.place(l).floor).abs() < SAME_FLOOR => row.push(l),
            _ => rows.push(vec![l]),
        }
    }
    for row in &mut rows {
        row.sort_by(|&a, &b| layout.place(a).left.total_cmp(&layout.place(b).left));
    }
    rows
}

/// The place at the top left: the first of the first row.
pub fn first(layout: &Layout) -> Location {
    rows(layout).first().and_then(|row| row.first().copied()).unwrap_or(Location(0))
}

/// What a row's floor is called: the general location made of exactly its places (`top
/// shelf`), else its one place's name, else its places' short names.
pub fn row_name(layout: &Layout, row: &[Location]) -> String {
    let members: LocationSet = row.iter().copied().collect();
    if let Some(g) = layout.groups().find(|&g| layout.group(g).members == members) {
        return layout.group_name(g).to_string();
    }
    match row {
        [l] => layout.name(*l).to_string(),
        _ => row.iter().map(|&l| layout.short(l)).collect::<Vec<_>>().join(" · "),
    }
}

/// Where `arrow` goes from `from`: the neighbouring place in its row, or in the row above or
/// below the place nearest in x; `from` itself where there is none.
pub fn step(layout: &Layout, from: Location, arrow: Arrow) -> Location {
    let rows = rows(layout);
    let found = rows.iter().enumerate().find_map(|(r, row)| row.iter().position(|&l| l == from).map(|i| (r, i)));
    let Some((r, i)) = found else { return from };
    let centre = |l: Location| {
        let p = layout.place(l);
        (p.left + p.right) / 2.0
    };
    let off = |l: Location| (centre(l) - centre(from)).abs();
    let nearest = |row: &Vec<Location>| row.iter().copied().min_by(|&a, &b| off(a).total_cmp(&off(b))).unwrap_or(from);
    match arrow {
        Arrow::Left => rows[r][i.saturating_sub(1)],
        Arrow::Right => rows[r][(i + 1).min(rows[r].len() - 1)],
        Arrow::Up => r.checked_sub(1).map_or(from, |above| nearest(&rows[above])),
        Arrow::Down => rows.get(r + 1).map_or(from, nearest),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::Home;
    use crate::fridge::testing::*;

    #[test]
    fn the_paper_fridge_is_three_rows_of_two_named_by_their_shelves() {
        let layout = &Home::paper().layout;
        let rows = rows(layout);
        assert_eq!(rows, [[TOP_LEFT, TOP_RIGHT], [MIDDLE_LEFT, MIDDLE_RIGHT], [BOTTOM_LEFT, BOTTOM_RIGHT]]);
        let names: Vec<String> = rows.iter().map(|r| row_name(layout, r)).collect();
        assert_eq!(names, ["top shelf", "middle shelf", "bottom shelf"]);
        assert_eq!(first(layout), TOP_LEFT);
        assert_eq!(step(layout, MIDDLE_RIGHT, Arrow::Up), TOP_RIGHT);
        assert_eq!(step(layout, TOP_RIGHT, Arrow::Up), TOP_RIGHT);
        assert_eq!(step(layout, MIDDLE_LEFT, Arrow::Down), BOTTOM_LEFT);
        assert_eq!(step(layout, BOTTOM_LEFT, Arrow::Left), BOTTOM_LEFT);
        assert_eq!(step(layout, BOTTOM_LEFT, Arrow::Right), BOTTOM_RIGHT);
    }

    #[test]
    fn any_layout_is_rows_by_floor_and_the_arrows_go_to_the_nearest_place() {
        let layout = &testing::home().layout;
        let at = |name: &str| layout.find(name).unwrap();
        let rows = rows(layout);
        assert_eq!(rows, [vec![at("upper left"), at("upper right"), at("door bin")], vec![at("crisper")]]);
        assert_eq!(row_name(layout, &rows[1]), "crisper");
        assert_eq!(row_name(layout, &rows[0]), "UL · UR · bin", "no group is exactly the row");
        assert_eq!(first(layout), at("upper left"), "the top left, not the first in the file");
        assert_eq!(step(layout, at("crisper"), Arrow::Up), at("upper left"));
        assert_eq!(step(layout, at("door bin"), Arrow::Down), at("crisper"));
        assert_eq!(step(layout, at("upper right"), Arrow::Right), at("door bin"));
        assert_eq!(step(layout, at("crisper"), Arrow::Down), at("crisper"));
    }
}

/// A layout unlike the paper's, for the views' tests: two shelf halves and a door bin beside
/// them on one floor (1.2 units wide in all), and a drawer below as wide as the shelves.
#[cfg(test)]
pub(crate) mod testing {
    use crate::fridge::{Home, Layout};

    pub fn home() -> &'static Home {
        static HOME: std::sync::OnceLock<Home> = std::sync::OnceLock::new();
        HOME.get_or_init(|| {
            let place = |name: &str, short: &str, kind: &str, x: [f64; 2], floor: f64| {
                format!(
                    "[[place]]\nname = \"{name}\"\nshort = \"{short}\"\nkind = \"{kind}\"\nx = [{:?}, {:?}]\n\
                     floor = {floor:?}\nheight = 0.35\ndepth = 0.5\n",
                    x[0], x[1]
                )
            };
            let text = [
                "name = \"mine\"\nmetres_per_unit = 0.6\n".to_string(),
                place("crisper", "drawer", "drawer", [0.0, 1.0], 0.0),
                place("upper left", "UL", "shelf", [0.0, 0.5], 0.4),
                place("upper right", "UR", "shelf", [0.5, 1.0], 0.4),
                place("door bin", "bin", "door_bin", [1.0, 1.2], 0.4),
                "[[group]]\nname = \"upper shelf\"\nplaces = [\"upper left\", \"upper right\"]\n".to_string(),
            ]
            .concat();
            let layout = Layout::parse("mine.toml", &text).expect("the test layout is valid");
            Home::new(layout, Home::paper().catalog.clone()).expect("the paper's objects fit it")
        })
    }
}
