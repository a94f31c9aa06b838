//! The fridge's places as the console and the case editor lay them out, whatever the layout:
//! columns by x (places whose x ranges overlap or touch: the cabinet, a door beside it on either
//! side), left to right; in each column rows by floor (the highest first), each row left to
//! right; the name a row's floor shows; and where the arrow keys go from a place (beside it in
//! its row and on into the next column, or the nearest in x in the row above or below). Knows
//! the layout only.

use crate::fridge::{Layout, Location, LocationSet, PlaceKind};

/// Floors closer than this are one row, x ranges closer than this one column (layout units).
const SAME: f64 = 1e-6;

/// An arrow key's direction on the map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Arrow {
    Up,
    Down,
    Left,
    Right,
}

/// Places side by side in x, drawn as one column of the map.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// The x range its places span.
    pub left: f64,
    pub right: f64,
    /// Its places by floor, the highest first; within a row, the leftmost first.
    pub rows: Vec<Vec<Location>>,
    /// Whether every place of it is a door bin: a door, drawn narrow beside the cabinet.
    pub door: bool,
}

/// The places in columns, left to right: each a cluster of places whose x ranges overlap or
/// touch, in rows by floor.
pub fn columns(layout: &Layout) -> Vec<Column> {
    let mut places: Vec<Location> = layout.places().collect();
    places.sort_by(|&a, &b| layout.place(a).left.total_cmp(&layout.place(b).left));
    let mut clusters: Vec<(f64, f64, Vec<Location>)> = Vec::new();
    for l in places {
        let p = layout.place(l);
        match clusters.last_mut() {
            Some((_, right, members)) if p.left <= *right + SAME => {
                *right = right.max(p.right);
                members.push(l);
            }
            _ => clusters.push((p.left, p.right, vec![l])),
        }
    }
    clusters
        .into_iter()
        .map(|(left, right, members)| Column {
            left,
            right,
            door: members.iter().all(|&l| layout.place(l).kind == PlaceKind::DoorBin),
            rows: rows(layout, members),
        })
        .collect()
}

/// `places` in rows: one row per floor, the highest first; within a row, the leftmost first.
fn rows(layout: &Layout, mut places: Vec<Location>) -> Vec<Vec<Location>> {
    places.sort_by(|&a, &b| layout.place(b).floor.total_cmp(&layout.place(a).floor));
    let mut rows: Vec<Vec<Location>> = Vec::new();
    for l in places {
        match rows.last_mut() {
            Some(row) if (layout.place(row[0]).floor - layout.place(l).floor).abs() < SAME => row.push(l),
            _ => rows.push(vec![l]),
        }
    }
    for row in &mut rows {
        row.sort_by(|&a, &b| layout.place(a).left.total_cmp(&layout.place(b).left));
    }
    rows
}

/// How many rows the map has: the most of any column (the columns stand side by side).
pub fn depth(layout: &Layout) -> usize {
    columns(layout).iter().map(|c| c.rows.len()).max().unwrap_or(0)
}

/// The place the editor starts on: the top left of the first column that is not a door (of the
/// first column if all are).
pub fn first(layout: &Layout) -> Location {
    let columns = columns(layout);
    let column = columns.iter().find(|c| !c.door).or(columns.first());
    column.and_then(|c| c.rows.first()).and_then(|row| row.first().copied()).unwrap_or(Location(0))
}

/// What a row's floor may be called, the longest first (a view shows the first that fits): the
/// general location made of exactly its places (`top shelf`), else its one place's name; then
/// its places' short names.
pub fn row_names(layout: &Layout, row: &[Location]) -> Vec<String> {
    let members: LocationSet = row.iter().copied().collect();
    let shorts = row.iter().map(|&l| layout.short(l)).collect::<Vec<_>>().join(" · ");
    let group = layout.groups().find(|&g| layout.group(g).members == members);
    let name = match (group, row) {
        (Some(g), _) => layout.group_name(g),
        (None, [l]) => layout.name(*l),
        (None, _) => return vec![shorts],
    };
    vec![name.to_string(), shorts]
}

/// Where `arrow` goes from `from`: the neighbouring place in its row, past the row's end the
/// nearest place of the same row of the next column; up or down, the place nearest in x in the
/// row above or below in its column; `from` itself where there is none.
pub fn step(layout: &Layout, from: Location, arrow: Arrow) -> Location {
    let columns = columns(layout);
    let found = columns.iter().enumerate().find_map(|(c, column)| {
        column.rows.iter().enumerate().find_map(|(r, row)| row.iter().position(|&l| l == from).map(|i| (c, r, i)))
    });
    let Some((c, r, i)) = found else { return from };
    let rows = &columns[c].rows;
    let centre = |l: Location| {
        let p = layout.place(l);
        (p.left + p.right) / 2.0
    };
    let off = |l: Location| (centre(l) - centre(from)).abs();
    let nearest = |row: &Vec<Location>| row.iter().copied().min_by(|&a, &b| off(a).total_cmp(&off(b))).unwrap_or(from);
    // The row of `column` drawn beside row `r` (the columns' rows stand top-aligned).
    let beside = |column: &Column| column.rows.get(r).or(column.rows.last()).map_or(from, nearest);
    match arrow {
        Arrow::Left if i > 0 => rows[r][i - 1],
        Arrow::Right if i + 1 < rows[r].len() => rows[r][i + 1],
        Arrow::Left => c.checked_sub(1).map_or(from, |d| beside(&columns[d])),
        Arrow::Right => columns.get(c + 1).map_or(from, beside),
        Arrow::Up => r.checked_sub(1).map_or(from, |above| nearest(&rows[above])),
        Arrow::Down => rows.get(r + 1).map_or(from, nearest),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::Home;
    use crate::fridge::testing::*;

    fn names(layout: &Layout, column: &Column) -> Vec<String> {
        column.rows.iter().map(|r| row_names(layout, r).swap_remove(0)).collect()
    }

    #[test]
    fn the_paper_fridge_is_three_rows_of_two_named_by_their_shelves() {
        let layout = &Home::paper().layout;
        let columns = columns(layout);
        assert_eq!(columns.len(), 1);
        let rows = &columns[0].rows;
        assert_eq!(rows, &[[TOP_LEFT, TOP_RIGHT], [MIDDLE_LEFT, MIDDLE_RIGHT], [BOTTOM_LEFT, BOTTOM_RIGHT]]);
        assert_eq!(names(layout, &columns[0]), ["top shelf", "middle shelf", "bottom shelf"]);
        assert_eq!((depth(layout), first(layout)), (3, TOP_LEFT));
        assert_eq!(step(layout, MIDDLE_RIGHT, Arrow::Up), TOP_RIGHT);
        assert_eq!(step(layout, TOP_RIGHT, Arrow::Up), TOP_RIGHT);
        assert_eq!(step(layout, TOP_RIGHT, Arrow::Right), TOP_RIGHT);
        assert_eq!(step(layout, MIDDLE_LEFT, Arrow::Down), BOTTOM_LEFT);
        assert_eq!(step(layout, BOTTOM_LEFT, Arrow::Left), BOTTOM_LEFT);
        assert_eq!(step(layout, BOTTOM_LEFT, Arrow::Right), BOTTOM_RIGHT);
    }

    #[test]
    fn any_layout_is_rows_by_floor_and_the_arrows_go_to_the_nearest_place() {
        let layout = &testing::home().layout;
        let at = |name: &str| layout.find(name).unwrap();
        let columns = columns(layout);
        assert_eq!(columns.len(), 1, "the door bin touches the shelf: one column");
        let rows = &columns[0].rows;
        assert_eq!(rows, &[vec![at("upper left"), at("upper right"), at("door bin")], vec![at("crisper")]]);
        assert_eq!(row_names(layout, &rows[1]), ["crisper", "drawer"]);
        assert_eq!(row_names(layout, &rows[0]), ["UL · UR · bin"], "no group is exactly the row");
        assert_eq!(first(layout), at("upper left"), "the top left, not the first in the file");
        assert_eq!(step(layout, at("crisper"), Arrow::Up), at("upper left"));
        assert_eq!(step(layout, at("door bin"), Arrow::Down), at("crisper"));
        assert_eq!(step(layout, at("upper right"), Arrow::Right), at("door bin"));
        assert_eq!(step(layout, at("crisper"), Arrow::Down), at("crisper"));
    }

    #[test]
    fn a_door_beside_the_cabinet_is_a_column_of_its_own_and_the_arrows_cross_to_it() {
        let layout = &Home::bundled("top-freezer").unwrap().layout;
        let at = |name: &str| layout.find(name).unwrap();
        let [cabinet, door] = &columns(layout)[..] else { panic!("{:?}", columns(layout)) };
        assert_eq!((cabinet.door, door.door), (false, true));
        assert_eq!(names(layout, cabinet), ["top shelf", "middle shelf", "bottom shelf", "crisper drawers"]);
        assert_eq!(names(layout, door), ["top door bin", "upper door bin", "lower door bin", "bottom door bin"]);
        assert_eq!(depth(layout), 4);
        assert_eq!(step(layout, at("right side of top shelf"), Arrow::Right), at("top door bin"));
        assert_eq!(step(layout, at("top door bin"), Arrow::Right), at("top door bin"));
        assert_eq!(step(layout, at("lower door bin"), Arrow::Left), at("right side of bottom shelf"));
        assert_eq!(step(layout, at("lower door bin"), Arrow::Down), at("bottom door bin"));
        assert_eq!(step(layout, at("right side of bottom shelf"), Arrow::Down), at("right crisper drawer"));
        assert_eq!(step(layout, at("left crisper drawer"), Arrow::Down), at("left crisper drawer"));

        let layout = &Home::bundled("french-door").unwrap().layout;
        let at = |name: &str| layout.find(name).unwrap();
        let [left, cabinet, right] = &columns(layout)[..] else { panic!("{:?}", columns(layout)) };
        assert_eq!((left.door, cabinet.door, right.door), (true, false, true));
        assert_eq!(names(layout, cabinet)[3..], ["deli drawer", "crisper drawers"]);
        assert_eq!((depth(layout), first(layout)), (5, at("left side of top shelf")), "the cabinet's top left");
        assert_eq!(step(layout, at("left side of top shelf"), Arrow::Left), at("top bin of left door"));
        assert_eq!(step(layout, at("top bin of left door"), Arrow::Right), at("left side of top shelf"));
        assert_eq!(step(layout, at("right crisper drawer"), Arrow::Right), at("bottom bin of right door"));
        assert_eq!(step(layout, at("left crisper drawer"), Arrow::Up), at("deli drawer"));
        assert_eq!(step(layout, at("upper bin of right door"), Arrow::Up), at("top bin of right door"));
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
