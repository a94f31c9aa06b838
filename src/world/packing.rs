//! One-dimensional packing: which free stretch of floor each object goes to so that none
//! overflows. Objects stand side by side on a shelf, so this decides exactly whether a set of
//! objects fits on a half-shelf. Used by the complete planner and the dataset generators.

/// Assigns each of `widths` to one of the stretches of length `room` (exact backtracking, widest
/// first), or `None` when they cannot all fit. Within a stretch, objects then stand side by side.
pub fn assign(room: &[f64], widths: &[f64]) -> Option<Vec<usize>> {
    let mut order: Vec<usize> = (0..widths.len()).collect();
    order.sort_by(|&a, &b| widths[b].total_cmp(&widths[a]));
    let mut left = room.to_vec();
    let mut slot = vec![0usize; widths.len()];
    fill(0, &order, widths, &mut left, &mut slot).then_some(slot)
}

fn fill(k: usize, order: &[usize], widths: &[f64], left: &mut [f64], slot: &mut [usize]) -> bool {
    let Some(&i) = order.get(k) else { return true };
    let mut tried: Vec<f64> = Vec::new();
    for s in 0..left.len() {
        // A stretch with the same room left as one already tried fails the same way.
        if widths[i] > left[s] + 1e-9 || tried.iter().any(|t| (t - left[s]).abs() < 1e-12) {
            continue;
        }
        tried.push(left[s]);
        left[s] -= widths[i];
        slot[i] = s;
        if fill(k + 1, order, widths, left, slot) {
            return true;
        }
        left[s] += widths[i];
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packing_is_exact() {
        assert!(assign(&[0.5], &[0.2, 0.2, 0.1]).is_some());
        assert!(assign(&[0.5], &[0.2, 0.2, 0.15]).is_none());
        // Two stretches of 0.3: 0.2 + 0.1 in one, 0.15 + 0.15 in the other.
        let slots = assign(&[0.3, 0.3], &[0.2, 0.15, 0.15, 0.1]).unwrap();
        assert_eq!(slots[0], slots[3]);
        assert_eq!(slots[1], slots[2]);
        assert!(assign(&[], &[0.1]).is_none() && assign(&[], &[]).is_some());
    }
}
