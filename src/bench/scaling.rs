//! How the complete planner's cost grows with the number of objects: `apricot bench scaling`.
//! For n objects to put away the fridge is n/6 units wide (the benchmark fridge at n = 6), each
//! category owns one half-shelf, and objects already standing leave each half-shelf between 20%
//! less and 20% more room than the objects bound for it need: some objects must go elsewhere,
//! and the search has to prove how few.

use std::time::Instant;

use crate::fridge::{Home, Location, ObjectId};
use crate::preference::{Preference, Rule};
use crate::rng::Rng;
use crate::world::{Placement, Rect, World, complete};

/// The sizes measured.
pub const SIZES: [usize; 4] = [6, 12, 24, 48];

/// Spare floor left on each half-shelf beyond what its objects need, as a share of that need:
/// drawn uniformly from ±this.
const SPARE: f64 = 0.2;

#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub objects: usize,
    pub fridge_width: f64,
    pub instances: usize,
    /// Median and largest over instances.
    pub median_ms: f64,
    pub max_ms: f64,
    pub median_nodes: usize,
    pub max_nodes: usize,
    /// Instances searched to the end (the rest hit the node budget).
    pub exhaustive: usize,
    /// Share of objects placed where the preference allows, over all instances.
    pub satisfied: f64,
    /// Search nodes and milliseconds summed over the instances: what a node costs in time.
    pub total_nodes: usize,
    pub total_ms: f64,
}

/// One random instance with `n` objects to put away.
pub fn instance(home: &Home, n: usize, rng: &mut Rng) -> (World, Preference, Vec<ObjectId>) {
    let width = n as f64 / home.layout.len() as f64;
    let (left, _, right, _) = home.layout.extent();
    let fridge = std::sync::Arc::new(home.layout.widened(width / (right - left)));
    let mut homes: Vec<Location> = home.places().collect();
    rng.shuffle(&mut homes);
    let pref = home.categories().zip(&homes).fold(Preference::new(), |p, (c, &l)| p.with(c, Rule::Specific(l)));
    let all: Vec<ObjectId> = home.ids().collect();
    let objects: Vec<ObjectId> = (0..n).map(|_| *rng.pick(&all)).collect();
    let mut world = World::empty(&fridge);
    for l in home.places() {
        let need: f64 = objects
            .iter()
            .filter(|&&o| pref.rule(home.category(o)) == Some(Rule::Specific(l)))
            .map(|&o| home.get(o).width)
            .sum();
        let area = crate::world::area(&fridge, l);
        // One block of standing objects from the left end, then one filler of the exact width
        // left over, so that `need × (1 ± SPARE)` stays free.
        let free = (need * (1.0 + SPARE * (2.0 * rng.unit() - 1.0))).min(area.right - area.left);
        let end = area.right - free;
        let mut x = area.left;
        while let Some(&o) = (0..20).map(|_| rng.pick(&all)).find(|&&o| x + home.get(o).width <= end + 1e-9) {
            let info = home.get(o);
            world.placed.push(Placement {
                object: o,
                location: l,
                rect: Rect { x, y: area.floor, w: info.width, h: info.height },
            });
            x += info.width;
        }
        if end - x > 1e-9 {
            // The filler stands for whatever else is on the shelf: any object, cut to size.
            let o = *rng.pick(&all);
            world.placed.push(Placement {
                object: o,
                location: l,
                rect: Rect { x, y: area.floor, w: end - x, h: 0.1 },
            });
        }
    }
    (world, pref, objects)
}

/// Measures `instances` random instances per size.
pub fn measure(home: &Home, instances: usize, seed: u64) -> Vec<Row> {
    let root = Rng::new(seed);
    SIZES
        .iter()
        .map(|&n| {
            let mut times = Vec::new();
            let mut nodes = Vec::new();
            let (mut exhaustive, mut ok, mut total) = (0, 0, 0);
            for i in 0..instances.max(1) {
                let mut rng = root.fork((n * 1000 + i) as u64);
                let (world, pref, objects) = instance(home, n, &mut rng);
                let start = Instant::now();
                let r = complete::plan(&world, home, &pref, &objects, None, complete::NODE_BUDGET);
                times.push(start.elapsed().as_secs_f64() * 1000.0);
                nodes.push(r.nodes);
                exhaustive += usize::from(r.verdict == complete::Verdict::Optimal);
                ok += r.satisfied;
                total += objects.len();
            }
            times.sort_by(f64::total_cmp);
            nodes.sort();
            Row {
                objects: n,
                fridge_width: n as f64 / 6.0,
                instances: times.len(),
                median_ms: times[times.len() / 2],
                max_ms: times[times.len() - 1],
                median_nodes: nodes[nodes.len() / 2],
                max_nodes: nodes[nodes.len() - 1],
                exhaustive,
                satisfied: ok as f64 / total.max(1) as f64,
                total_nodes: nodes.iter().sum(),
                total_ms: times.iter().sum(),
            }
        })
        .collect()
}

pub fn table(rows: &[Row]) -> String {
    let mut out = format!(
        "complete planner, node budget {}; fridge n/6 units wide, each half-shelf within ±{:.0}% of the room its objects need\n",
        complete::NODE_BUDGET,
        100.0 * SPARE
    );
    out += &format!(
        "{:>8} {:>7} {:>10} {:>10} {:>10} {:>12} {:>12} {:>11} {:>10} {:>8}\n",
        "objects",
        "width",
        "instances",
        "median ms",
        "max ms",
        "median nodes",
        "max nodes",
        "exhaustive",
        "satisfied",
        "µs/node"
    );
    for r in rows {
        out += &format!(
            "{:>8} {:>7.1} {:>10} {:>10.2} {:>10.2} {:>12} {:>12} {:>11} {:>9.1}% {:>8.2}\n",
            r.objects,
            r.fridge_width,
            r.instances,
            r.median_ms,
            r.max_ms,
            r.median_nodes,
            r.max_nodes,
            r.exhaustive,
            100.0 * r.satisfied,
            us_per_node(r.total_ms, r.total_nodes)
        );
    }
    // What the budget the console and the commands give the complete planner costs in time, at
    // the rate over every instance (the large ones, which search the most, weigh the most).
    let rate = us_per_node(rows.iter().map(|r| r.total_ms).sum(), rows.iter().map(|r| r.total_nodes).sum());
    let budget = crate::world::default_planner::BUDGET;
    out += &format!(
        "the default planner's budget of {budget} nodes: about {:.0} ms at {rate:.2} µs a node (all instances)\n",
        rate * budget as f64 / 1000.0
    );
    out
}

fn us_per_node(ms: f64, nodes: usize) -> f64 {
    1000.0 * ms / nodes.max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn instances_are_valid_worlds_with_the_requested_size_and_the_planner_solves_small_ones() {
        let home = Home::paper();
        for n in SIZES {
            let (world, pref, objects) = instance(home, n, &mut Rng::new(n as u64));
            assert_eq!(objects.len(), n);
            assert!(world.violations().is_empty());
            // Each half-shelf's free floor is within ±SPARE of what its objects need.
            for l in home.places() {
                let need: f64 = objects
                    .iter()
                    .filter(|&&o| pref.rule(home.category(o)) == Some(Rule::Specific(l)))
                    .map(|&o| home.get(o).width)
                    .sum();
                let free = world.widest_gap(l);
                assert!(
                    free <= need * (1.0 + SPARE) + 1e-9
                        && (free >= need * (1.0 - SPARE) - 1e-9
                            || need * (1.0 - SPARE) > world.area(l).right - world.area(l).left),
                    "{n} objects, {l:?}: free {free}, need {need}"
                );
            }
        }
        let rows = measure(Home::paper(), 2, 1);
        assert_eq!(rows.len(), SIZES.len());
        // Six objects are always searched to the end; most of them find their place.
        assert!(rows[0].exhaustive == 2 && rows[0].satisfied > 0.5, "{rows:?}");
        // The table says what the default budget costs at the measured rate.
        assert!(table(&rows).contains("the default planner's budget of 200000 nodes: about "), "{}", table(&rows));
    }
}
