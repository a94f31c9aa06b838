//! How the learner's cost grows with the world: `apricot bench scaling --learner`. Synthetic
//! fridges of 6, 12, 24 and 32 places (split shelves) crossed with synthetic catalogs of 5, 9
//! and 16 categories, then the bundled fridges with their own catalogs; on each, generated
//! households cases timed as `apricot bench-speed` times them: preparing a case, choosing a
//! question, answering one. A measurement tool, not a test: the tests check the worlds only.

use std::fmt::Write as _;

use super::speed::{self, Size, Timing};
use crate::fridge::{Catalog, Home, Layout};
use crate::generator::{self, Profile};

/// The numbers of places of the synthetic fridges.
pub const PLACES: [usize; 4] = [6, 12, 24, 32];
/// The numbers of categories of the synthetic catalogs.
pub const CATEGORIES: [usize; 3] = [5, 9, 16];

/// One word per synthetic category, so that each reads as a name of its own.
const WORDS: [&str; 16] = [
    "alpha", "bravo", "charlie", "delta", "echo", "foxtrot", "golf", "hotel", "india", "juliet", "kilo", "lima",
    "mike", "november", "oscar", "papa",
];

/// Objects per synthetic category.
const OBJECTS: usize = 10;

/// (width, height) of the synthetic objects in metres, in turn: small packages (jars, tubs,
/// cans), each lower than a shelf's clear height, so that sixteen categories' demonstrations
/// (seven objects per five categories) still fit on six half-shelves.
const SIZES: [(f64, f64); 5] = [(0.05, 0.12), (0.06, 0.08), (0.04, 0.18), (0.07, 0.06), (0.05, 0.10)];

/// A fridge of `places` places (an even number): `places / 2` shelves 0.70 m wide, each split
/// into a left and a right side, grouped by shelf and by side.
pub fn synthetic_layout(places: usize) -> Result<Layout, String> {
    let shelves = places.div_ceil(2);
    let mut toml =
        format!("name = \"synthetic-{places}\"\ndescription = \"{shelves} split shelves\"\nmetres_per_unit = 1.0\n");
    let place = |side: &str, k: usize| format!("{side} side of shelf {k}");
    for k in 1..=shelves {
        let floor = 0.22 * (shelves - k) as f64;
        for (side, x) in [("left", "[0.0, 0.35]"), ("right", "[0.35, 0.7]")] {
            let _ = write!(
                toml,
                "\n[[place]]\nname = \"{}\"\nshort = \"s{k} {}\"\nkind = \"shelf\"\nx = {x}\nfloor = {floor:.2}\nheight = 0.2\ndepth = 0.5\n",
                place(side, k),
                &side[..1].to_uppercase(),
            );
        }
        let _ = write!(
            toml,
            "\n[[group]]\nname = \"shelf {k}\"\nplaces = [\"{}\", \"{}\"]\n",
            place("left", k),
            place("right", k)
        );
    }
    for side in ["left", "right"] {
        let all: Vec<String> = (1..=shelves).map(|k| format!("\"{}\"", place(side, k))).collect();
        let _ = write!(toml, "\n[[group]]\nname = \"{side} side of fridge\"\nplaces = [{}]\n", all.join(", "));
    }
    Layout::parse(&format!("synthetic-{places}.toml"), &toml).map_err(|e| e.to_string())
}

/// A catalog of `categories` categories (at most 16) of ten objects each; every category has
/// one attribute held by three of its objects, every other category a second one.
pub fn synthetic_catalog(categories: usize) -> Result<Catalog, String> {
    let words = WORDS.get(..categories).ok_or_else(|| format!("at most {} categories", WORDS.len()))?;
    let mut tsv = String::new();
    for w in words {
        let _ = writeln!(tsv, "category\t{w} items\tsingular={w} item");
    }
    for (i, w) in words.iter().enumerate() {
        let _ = writeln!(tsv, "attribute\tchilled {w} items\tof={w} items\tsingular=chilled {w} item");
        if i % 2 == 0 {
            let _ = writeln!(tsv, "attribute\tdried {w} items\tof={w} items\tsingular=dried {w} item");
        }
    }
    tsv += "name\tcategory\tsubcategory\twidth\theight\n";
    for (i, w) in words.iter().enumerate() {
        for n in 0..OBJECTS {
            let attribute = match n {
                0..3 => format!("chilled {w} items"),
                3..6 if i % 2 == 0 => format!("dried {w} items"),
                _ => String::new(),
            };
            let (width, height) = SIZES[(i + n) % SIZES.len()];
            let _ = writeln!(tsv, "{w} item {}\t{w} items\t{attribute}\t{width}\t{height}", n + 1);
        }
    }
    Catalog::parse(&format!("synthetic-{categories}.tsv"), &tsv).map_err(|e| e.to_string())
}

/// The learner's cost on one world.
pub struct Row {
    pub world: String,
    pub places: usize,
    pub categories: usize,
    /// What went wrong drawing or preparing its cases, if anything did.
    pub error: Option<String>,
    pub cases: usize,
    pub hypotheses: Size,
    pub questions: Size,
    pub prepare: Timing,
    pub next_question: Timing,
    pub answer: Timing,
}

/// Every world measured, in order: the synthetic grid, then each bundled fridge.
pub fn worlds() -> Vec<(String, Result<Home, String>)> {
    let mut out = Vec::new();
    for &places in &PLACES {
        for &categories in &CATEGORIES {
            let home = synthetic_layout(places)
                .and_then(|layout| Ok((layout, synthetic_catalog(categories)?)))
                .and_then(|(layout, catalog)| Home::new(layout, catalog));
            out.push((format!("synthetic {places} places, {categories} categories"), home));
        }
    }
    for name in Home::bundled_names() {
        let home = Home::bundled(name).cloned().ok_or_else(|| format!("no bundled fridge '{name}'"));
        out.push((format!("bundled {name}"), home));
    }
    out
}

/// Measures every world on `cases` generated households cases (one per design group in turn,
/// drawn with `seed`), reporting each world on `progress` as it finishes.
pub async fn measure(cases: usize, seed: u64, mut progress: impl FnMut(&Row)) -> Vec<Row> {
    let mut rows = Vec::new();
    for (world, home) in worlds() {
        let row = measure_world(world, home, cases.max(1), seed).await;
        progress(&row);
        rows.push(row);
    }
    rows
}

async fn measure_world(world: String, home: Result<Home, String>, cases: usize, seed: u64) -> Row {
    let mut row = Row {
        world,
        places: 0,
        categories: 0,
        error: None,
        cases: 0,
        hypotheses: Size::default(),
        questions: Size::default(),
        prepare: Timing::default(),
        next_question: Timing::default(),
        answer: Timing::default(),
    };
    let home = match home {
        Ok(home) => home,
        Err(e) => {
            row.error = Some(e);
            return row;
        }
    };
    (row.places, row.categories) = (home.layout.len(), home.taxonomy().len());
    let per_group = cases.div_ceil(generator::GROUPS);
    let drawn = match generator::generate(Profile::Households, seed, per_group, &home) {
        Ok(drawn) => drawn,
        Err(e) => {
            row.error = Some(format!("generating its cases: {e}"));
            return row;
        }
    };
    // One case of each design in turn, so that a small run still sees every design.
    let groups = generator::GROUPS;
    let picked: Vec<_> = (0..drawn.len())
        .map(|i| (i % groups) * per_group + i / groups)
        .filter_map(|i| drawn.get(i).cloned())
        .take(cases)
        .collect();
    match speed::measure(&home, &picked, 1).await {
        Ok(r) => {
            row.cases = r.cases;
            row.hypotheses = r.hypotheses;
            row.questions = r.questions;
            row.prepare = r.prepare;
            row.next_question = r.next_question;
            row.answer = r.answer;
        }
        Err(e) => row.error = Some(e.to_string()),
    }
    row
}

/// The table `apricot bench scaling --learner` prints: median and worst of each step, in ms.
pub fn table(rows: &[Row]) -> String {
    let mut out = String::from(
        "learner steps on generated households cases (embedded reasoner, default settings), ms: median / worst\n",
    );
    let _ = writeln!(
        out,
        "{:<38} {:>6} {:>5} {:>5} {:>10} {:>10} {:>17} {:>17} {:>17}",
        "world", "places", "cats", "cases", "hyps/case", "questions", "prepare", "choose question", "answer"
    );
    for r in rows {
        if let Some(e) = &r.error {
            let _ = writeln!(out, "{:<38} {:>6} {:>5}  not measured: {e}", r.world, r.places, r.categories);
            continue;
        }
        let ms = |t: &Timing| {
            if t.count == 0 { "-".to_string() } else { format!("{:.1} / {:.1}", t.median_us / 1e3, t.max_us / 1e3) }
        };
        let _ = writeln!(
            out,
            "{:<38} {:>6} {:>5} {:>5} {:>10.0} {:>10.0} {:>17} {:>17} {:>17}",
            r.world,
            r.places,
            r.categories,
            r.cases,
            r.hypotheses.mean,
            r.questions.mean,
            ms(&r.prepare),
            ms(&r.next_question),
            ms(&r.answer)
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_synthetic_world_is_a_valid_home_of_its_size() {
        for &places in &PLACES {
            for &categories in &CATEGORIES {
                let home = Home::new(synthetic_layout(places).unwrap(), synthetic_catalog(categories).unwrap())
                    .unwrap_or_else(|e| panic!("{places} places, {categories} categories: {e}"));
                assert_eq!(home.layout.len(), places);
                assert_eq!(home.taxonomy().len(), categories);
                assert_eq!(home.ids().count(), categories * OBJECTS);
            }
        }
        assert!(synthetic_catalog(17).is_err());
    }

    #[test]
    fn the_smallest_synthetic_fridge_draws_households_cases_of_every_catalog() {
        // The most crowded worlds: sixteen categories' demonstrations on six half-shelves.
        for &categories in &CATEGORIES {
            let home = Home::new(synthetic_layout(PLACES[0]).unwrap(), synthetic_catalog(categories).unwrap()).unwrap();
            let cases = generator::generate(Profile::Households, 1, 1, &home)
                .unwrap_or_else(|e| panic!("{categories} categories: {e}"));
            assert_eq!(cases.len(), generator::GROUPS);
        }
    }
}
