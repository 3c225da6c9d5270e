//! Pareto fronts and budget picks over (cost, error) pairs, both to be minimised, and the ranking of bench points by
//! them (GPU time against the unfitted AO error: [`pareto_front`], [`best_at_error`], [`unplottable`], points in time
//! order). No I/O: the report and the summary read the ranking from here.
//!
//! A pair with a non-finite cost or error (NaN, ±inf) is never on the front and never picked: a failed measurement
//! must not look like the best one.

use std::cmp::Ordering;

use super::point::{BenchPoint, Cost};
use crate::gpu::conditions::{MixedConditions, same_conditions};

/// Whether `(cost, error)` can take part: both finite.
pub fn is_finite_pair((cost, error): (f64, f64)) -> bool {
    cost.is_finite() && error.is_finite()
}

/// Indices of the pairs no other pair dominates, sorted by cost (then error, then index).
///
/// `a` dominates `b` when it is no worse in both and better in one. So of several pairs at one cost only the lowest
/// error stays, of several at one error only the cheapest stays, and exact duplicates all stay (neither dominates the
/// other; the report lists both rather than pick one arbitrarily).
pub fn front(pairs: &[(f64, f64)]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..pairs.len()).filter(|&i| is_finite_pair(pairs[i])).collect();
    order.sort_by(|&a, &b| by_cost_then_error(pairs, a, b));
    // Sweep in cost order: a pair survives when it lowers the best error seen so far, or exactly repeats the last
    // survivor. Equal cost with higher error sorts later, so it is caught as "not lower".
    let mut kept: Vec<usize> = Vec::new();
    for i in order {
        let (cost, error) = pairs[i];
        let keep = match kept.last() {
            None => true,
            Some(&last) => {
                let (last_cost, last_error) = pairs[last];
                error < last_error || (error == last_error && cost == last_cost)
            }
        };
        if keep {
            kept.push(i);
        }
    }
    kept
}

/// The cheapest pair with `error <= max_error` (ties on cost: lower error, then lower index); `None` when none
/// qualifies or `max_error` is NaN.
pub fn cheapest_within(pairs: &[(f64, f64)], max_error: f64) -> Option<usize> {
    (0..pairs.len())
        .filter(|&i| is_finite_pair(pairs[i]) && pairs[i].1 <= max_error)
        .min_by(|&a, &b| by_cost_then_error(pairs, a, b))
}

fn by_cost_then_error(pairs: &[(f64, f64)], a: usize, b: usize) -> Ordering {
    // `+ 0.0` turns -0.0 into 0.0: `total_cmp` would order them apart while `==` (used by the sweep) does not.
    let key = |i: usize| (pairs[i].0 + 0.0, pairs[i].1 + 0.0);
    let ((cost_a, error_a), (cost_b, error_b)) = (key(a), key(b));
    cost_a.total_cmp(&cost_b).then(error_a.total_cmp(&error_b)).then(a.cmp(&b))
}

/// `Ok` when every timed point was timed under the same conditions; else the first pair that differs.
pub fn comparable(points: &[BenchPoint]) -> Result<(), MixedConditions> {
    same_conditions(points.iter().map(|p| (p.label.as_str(), p.conditions.as_ref())))
}

/// Indices of the points no other point dominates in (lower `gpu_ms`, lower unfitted AO RMSE), sorted by time.
///
/// Of several points at one time only the lowest error stays, of several at one error only the cheapest; exact
/// duplicates all stay. Points with a non-finite time or error are never on the front.
pub fn pareto_front(points: &[BenchPoint]) -> Vec<usize> {
    front(&pairs(points))
}

/// The point cheapest in `cost` with an unfitted AO RMSE `<= max_error` (ties on time: lower error, then earlier
/// point); `None` when no finite point qualifies.
pub fn best_at_error(points: &[BenchPoint], max_error: f64, cost: Cost) -> Option<usize> {
    let pairs: Vec<(f64, f64)> = points.iter().map(|p| (p.cost(cost).0, p.ao.rmse)).collect();
    cheapest_within(&pairs, max_error)
}

/// Indices of the measured points the plot leaves out: non-finite time or error (the "no AO" row is drawn as a
/// line, not a point, and is not counted). Lets the caller warn on the console too.
pub fn unplottable(points: &[BenchPoint]) -> Vec<usize> {
    (0..points.len()).filter(|&i| !points[i].is_no_ao && !is_finite_pair(pair(&points[i]))).collect()
}

/// What the front and the picks rank by: GPU time and the unfitted AO RMSE (the error a user gets).
fn pair(point: &BenchPoint) -> (f64, f64) {
    (point.gpu_ms, point.ao.rmse)
}

fn pairs(points: &[BenchPoint]) -> Vec<(f64, f64)> {
    points.iter().map(pair).collect()
}

/// Indices sorted by time; non-finite times last, then by label so the order is stable across runs.
pub(super) fn by_time(points: &[BenchPoint]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| {
        let (pa, pb) = (&points[a], &points[b]);
        (!pa.gpu_ms.is_finite())
            .cmp(&!pb.gpu_ms.is_finite())
            .then(pa.gpu_ms.total_cmp(&pb.gpu_ms))
            .then(pa.label.cmp(&pb.label))
            .then(a.cmp(&b))
    });
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_and_single() {
        assert!(front(&[]).is_empty());
        assert_eq!(front(&[(1.0, 0.5)]), vec![0]);
        assert_eq!(cheapest_within(&[], 1.0), None);
        assert_eq!(cheapest_within(&[(1.0, 0.5)], 0.5), Some(0));
        assert_eq!(cheapest_within(&[(1.0, 0.5)], 0.4), None);
    }

    #[test]
    fn dominated_points_drop_out() {
        // 0: fast, bad. 1: slow, good. 2: slower and worse than 1. 3: between 0 and 1 on both, stays.
        let pairs = [(1.0, 0.30), (4.0, 0.05), (5.0, 0.06), (2.0, 0.10)];
        assert_eq!(front(&pairs), vec![0, 3, 1]);
    }

    #[test]
    fn result_is_sorted_by_cost_not_input_order() {
        let pairs = [(3.0, 0.1), (1.0, 0.3), (2.0, 0.2)];
        assert_eq!(front(&pairs), vec![1, 2, 0]);
    }

    #[test]
    fn ties() {
        // Same cost: only the lower error stays. Same error: only the cheaper stays.
        assert_eq!(front(&[(2.0, 0.2), (2.0, 0.1)]), vec![1]);
        assert_eq!(front(&[(3.0, 0.1), (2.0, 0.1)]), vec![1]);
        // Exact duplicates dominate nothing: both stay, in index order.
        assert_eq!(front(&[(2.0, 0.1), (1.0, 0.5), (2.0, 0.1)]), vec![1, 0, 2]);
        // A duplicate of a dominated pair stays dominated.
        assert_eq!(front(&[(1.0, 0.1), (2.0, 0.2), (2.0, 0.2)]), vec![0]);
    }

    #[test]
    fn non_finite_never_on_front() {
        let pairs = [(f64::NAN, 0.0), (1.0, f64::NAN), (0.0, f64::NEG_INFINITY), (2.0, 0.3), (f64::INFINITY, 0.0)];
        assert_eq!(front(&pairs), vec![3]);
        assert_eq!(cheapest_within(&pairs, 1.0), Some(3));
    }

    #[test]
    fn cheapest_within_budget() {
        let pairs = [(1.0, 0.30), (4.0, 0.05), (2.0, 0.10), (2.0, 0.08)];
        assert_eq!(cheapest_within(&pairs, 1.0), Some(0));
        // Inclusive bound.
        assert_eq!(cheapest_within(&pairs, 0.10), Some(3));
        assert_eq!(cheapest_within(&pairs, 0.09), Some(3));
        assert_eq!(cheapest_within(&pairs, 0.05), Some(1));
        assert_eq!(cheapest_within(&pairs, 0.01), None);
        assert_eq!(cheapest_within(&pairs, f64::NAN), None);
        // Equal cost: the lower error wins even when both qualify.
        assert_eq!(cheapest_within(&[(2.0, 0.10), (2.0, 0.08)], 0.2), Some(1));
    }
}
