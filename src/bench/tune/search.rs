//! The optimiser of `pipewright tune`: coordinate (compass) search on a lattice, with a constraint on cost.
//!
//! Every dimension is a lattice of `levels` values (a uniform's range in its declared steps, a repeat count, a
//! resolution scale in eighths) indexed 0..levels. From the start point, each dimension in turn is tried one step up
//! and one step down; the better of the two is taken when it beats the current point, otherwise that dimension's
//! step is halved. Steps start at a quarter of each range; the search has converged when every step is below one
//! level and no trade of one level between two dimensions (one up, one down: moving along a budget's edge)
//! improves either (a local optimum), or stops at the evaluation limit. Points already evaluated are never evaluated
//! again.
//!
//! "Better" puts every point within the budget before every point over it: among points within the budget, lower
//! error wins (an equal error is no improvement, so a setting that changes nothing stays as written); among points
//! over it, lower cost wins, so a start over the budget walks towards it. A failed evaluation (NaN error) loses to everything. Nothing here measures: the cost and error come from the
//! caller (the unit tests give fake ones).

use std::cmp::Ordering;
use std::collections::HashMap;

/// What one evaluation measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// The error minimised (the pooled MSE on the train split); NaN for a failed evaluation.
    pub error: f64,
    /// The cost the budget bounds (the AO passes' milliseconds).
    pub cost: f64,
}

/// One evaluation of the search, in the order made.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The lattice point.
    pub x: Vec<usize>,
    /// What it measured.
    pub outcome: Outcome,
    /// Whether the search moved to it (it was the best point so far when evaluated).
    pub accepted: bool,
}

/// A finished search.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchResult {
    /// Every evaluation, the start first.
    pub steps: Vec<Step>,
    /// The index in `steps` of the best point.
    pub best: usize,
    /// Whether it stopped because no single step or trade improves (rather than at the evaluation limit).
    pub converged: bool,
}

/// Whether `outcome` is within `budget` (no budget: always).
pub fn within_budget(outcome: &Outcome, budget: Option<f64>) -> bool {
    budget.is_none_or(|budget| outcome.cost <= budget)
}

/// How `a` compares with `b` under `budget`: `Less` when `a` is better (see the module).
pub fn compare(a: &Outcome, b: &Outcome, budget: Option<f64>) -> Ordering {
    let class = |o: &Outcome| match (o.error.is_nan(), within_budget(o, budget)) {
        (true, _) => 2,
        (false, true) => 0,
        (false, false) => 1,
    };
    // Within the budget the error alone decides: a change that leaves the error exactly as it was is no
    // improvement (it would be kept for timing noise alone).
    let key = |o: &Outcome| match class(o) {
        0 => (o.error, 0.0),
        1 => (o.cost, o.error),
        _ => (0.0, 0.0),
    };
    let (ka, kb) = (key(a), key(b));
    class(a).cmp(&class(b)).then(ka.0.total_cmp(&kb.0)).then(ka.1.total_cmp(&kb.1))
}

/// The evaluations made so far, and what may still be made.
struct Walk<F> {
    evaluate: F,
    steps: Vec<Step>,
    seen: HashMap<Vec<usize>, Outcome>,
    max_evaluations: usize,
    budget: Option<f64>,
}

impl<F: FnMut(&[usize]) -> Outcome> Walk<F> {
    /// The outcome of `y`, evaluated unless it was before; `None` at the evaluation limit. `current` decides whether
    /// a new evaluation is marked accepted.
    fn probe(&mut self, y: &[usize], current: Option<&Outcome>) -> Option<Outcome> {
        if let Some(outcome) = self.seen.get(y) {
            return Some(*outcome);
        }
        if self.steps.len() >= self.max_evaluations.max(1) {
            return None;
        }
        let outcome = (self.evaluate)(y);
        self.seen.insert(y.to_vec(), outcome);
        let accepted = current.is_none_or(|c| compare(&outcome, c, self.budget) == Ordering::Less);
        self.steps.push(Step { x: y.to_vec(), outcome, accepted });
        Some(outcome)
    }

    /// The result, its best the best point evaluated: usually `x`, but a limit reached between accepting a point
    /// and moving to it leaves `x` behind (converged or not, nothing evaluated may beat the chosen point).
    fn finish(self, x: &[usize], converged: bool) -> SearchResult {
        let at_x = self.steps.iter().position(|s| s.x == x).unwrap_or(0);
        let best = (0..self.steps.len()).fold(at_x, |best, i| {
            match compare(&self.steps[i].outcome, &self.steps[best].outcome, self.budget) {
                Ordering::Less => i,
                _ => best,
            }
        });
        SearchResult { steps: self.steps, best, converged }
    }
}

/// What a round of trades found.
enum Trade {
    /// A better point.
    Better(Vec<usize>, Outcome),
    /// None better: a local optimum for single steps and trades.
    None,
    /// The evaluation limit was reached.
    Limit,
}

/// Searches the lattice of `levels` from `start` for the best point under `budget`, evaluating at most
/// `max_evaluations` distinct points (the start included) with `evaluate`. When no single step improves, pairs of
/// dimensions are traded one level against each other (one up, the other down): on a budget's edge, where a step
/// in any one dimension either costs too much or loses error, moving along the edge is a trade.
pub fn search(
    levels: &[usize],
    start: &[usize],
    budget: Option<f64>,
    max_evaluations: usize,
    evaluate: impl FnMut(&[usize]) -> Outcome,
) -> SearchResult {
    let mut walk = Walk { evaluate, steps: Vec::new(), seen: HashMap::new(), max_evaluations, budget };
    let mut x: Vec<usize> = start.iter().zip(levels).map(|(s, l)| (*s).min(l.saturating_sub(1))).collect();
    let Some(mut current) = walk.probe(&x, None) else { return walk.finish(&x, false) };
    let mut stride: Vec<usize> = levels.iter().map(|l| if *l > 1 { (l / 4).max(1) } else { 0 }).collect();
    loop {
        if stride.iter().all(|s| *s == 0) {
            match trade(&mut walk, &x, &current, levels) {
                Trade::Better(y, outcome) => {
                    for d in (0..x.len()).filter(|&d| y[d] != x[d]) {
                        stride[d] = 1;
                    }
                    (x, current) = (y, outcome);
                }
                Trade::None => return walk.finish(&x, true),
                Trade::Limit => return walk.finish(&x, false),
            }
        }
        for d in 0..levels.len() {
            if stride[d] == 0 {
                continue;
            }
            let up = (x[d] + stride[d]).min(levels[d] - 1);
            let down = x[d].saturating_sub(stride[d]);
            let mut moved = None;
            for candidate in [up, down].into_iter().filter(|c| *c != x[d]) {
                let mut y = x.clone();
                y[d] = candidate;
                let Some(outcome) = walk.probe(&y, Some(&current)) else { return walk.finish(&x, false) };
                if compare(&outcome, &current, budget) == Ordering::Less {
                    current = outcome;
                    moved = Some(y);
                }
            }
            match moved {
                Some(y) => x = y,
                None => stride[d] /= 2,
            }
        }
    }
}

/// One level of one dimension against one level of another, for every pair: the first that beats `current`.
fn trade<F: FnMut(&[usize]) -> Outcome>(walk: &mut Walk<F>, x: &[usize], current: &Outcome, levels: &[usize]) -> Trade {
    for i in 0..x.len() {
        for j in (i + 1)..x.len() {
            for (a, b) in [(i, j), (j, i)] {
                if x[a] + 1 >= levels[a] || x[b] == 0 {
                    continue;
                }
                let mut y = x.to_vec();
                y[a] += 1;
                y[b] -= 1;
                match walk.probe(&y, Some(current)) {
                    None => return Trade::Limit,
                    Some(outcome) if compare(&outcome, current, walk.budget) == Ordering::Less => {
                        return Trade::Better(y, outcome);
                    }
                    Some(_) => {}
                }
            }
        }
    }
    Trade::None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quadratic(target: (f64, f64)) -> impl Fn(&[usize]) -> f64 {
        move |x| (x[0] as f64 - target.0).powi(2) + (x[1] as f64 - target.1).powi(2)
    }

    #[test]
    fn a_limit_reached_right_after_an_accepted_step_still_chooses_that_step() {
        // From (0, 0) towards (9, 0): the first pass probes x up (accepted) and then x down is skipped (level 0),
        // so stop counts where the accepted point was the last evaluated; whatever the limit, nothing evaluated
        // may beat the chosen point.
        let bowl = quadratic((9.0, 0.0));
        for limit in 1..12 {
            let result = search(&[16, 4], &[0, 0], None, limit, |x| Outcome { error: bowl(x), cost: 1.0 });
            let chosen = result.steps[result.best].outcome.error;
            assert!(result.steps.iter().all(|s| s.outcome.error >= chosen), "limit {limit}: {:?}", result.steps);
        }
    }

    #[test]
    fn it_finds_the_minimum_of_a_bowl_without_evaluating_a_point_twice() {
        let error = quadratic((7.0, 3.0));
        let mut calls = 0;
        let result = search(&[21, 21], &[0, 0], None, 100, |x| {
            calls += 1;
            Outcome { error: error(x), cost: 1.0 }
        });
        let best = &result.steps[result.best];
        assert_eq!(best.x, [7, 3], "{:?}", result.steps);
        assert!(result.converged);
        assert_eq!(calls, result.steps.len());
        let mut points: Vec<&Vec<usize>> = result.steps.iter().map(|s| &s.x).collect();
        points.sort();
        points.dedup();
        assert_eq!(points.len(), result.steps.len(), "a point evaluated twice");
        // Far fewer than the 441 points of the grid.
        assert!(result.steps.len() < 60, "{} evaluations", result.steps.len());
    }

    #[test]
    fn it_stops_at_the_evaluation_limit() {
        let error = quadratic((17.0, 13.0));
        let result = search(&[21, 21], &[0, 0], None, 5, |x| Outcome { error: error(x), cost: 1.0 });
        assert_eq!(result.steps.len(), 5);
        assert!(!result.converged);
        let best = result.steps[result.best].outcome.error;
        assert!(result.steps.iter().all(|s| s.outcome.error >= best), "the best of what was evaluated");
    }

    /// The fake cost: x0 + x1 milliseconds; the error a bowl whose bottom (15, 15) costs 30.
    fn constrained(budget: f64, start: [usize; 2]) -> SearchResult {
        let error = quadratic((15.0, 15.0));
        search(&[21, 21], &start, Some(budget), 200, |x| Outcome { error: error(x), cost: (x[0] + x[1]) as f64 })
    }

    #[test]
    fn the_chosen_point_keeps_to_the_budget_at_the_lowest_error_within_it() {
        let result = constrained(10.0, [0, 0]);
        let best = &result.steps[result.best];
        assert!(best.outcome.cost <= 10.0, "{best:?}");
        // Within x0 + x1 <= 10 the bowl is lowest at (5, 5): error 200.
        assert_eq!(best.outcome.error, 200.0, "{best:?}");
        // Points over the budget were evaluated (the walk tried them) but never chosen, however low their error.
        assert!(result.steps.iter().any(|s| s.outcome.cost > 10.0 && s.outcome.error < 200.0));
        for step in result.steps.iter().filter(|s| s.outcome.cost <= 10.0) {
            assert!(step.outcome.error >= best.outcome.error, "{step:?} beats the chosen point");
        }
    }

    #[test]
    fn a_start_over_the_budget_walks_back_within_it() {
        let result = constrained(6.0, [20, 20]);
        let best = &result.steps[result.best];
        assert!(best.outcome.cost <= 6.0, "{best:?}");
        assert_eq!(best.outcome.error, 2.0 * 144.0, "(3, 3) is the lowest error within 6 ms: {best:?}");
        // Without a budget the same walk goes to the bottom of the bowl.
        let free = search(&[21, 21], &[20, 20], None, 200, |x| Outcome {
            error: quadratic((15.0, 15.0))(x),
            cost: (x[0] + x[1]) as f64,
        });
        assert_eq!(free.steps[free.best].x, [15, 15]);
    }

    #[test]
    fn failures_and_overspends_rank_last() {
        let ok = Outcome { error: 0.5, cost: 2.0 };
        let over = Outcome { error: 0.1, cost: 9.0 };
        let cheaper_over = Outcome { error: 0.9, cost: 5.0 };
        let failed = Outcome { error: f64::NAN, cost: 1.0 };
        let budget = Some(4.0);
        assert_eq!(compare(&ok, &over, budget), Ordering::Less);
        assert_eq!(compare(&cheaper_over, &over, budget), Ordering::Less, "over the budget: the cheaper");
        assert_eq!(compare(&over, &failed, budget), Ordering::Less);
        assert_eq!(compare(&over, &ok, None), Ordering::Less, "no budget: error alone");
        let same_error_cheaper = Outcome { error: 0.5, cost: 1.0 };
        assert_eq!(compare(&same_error_cheaper, &ok, budget), Ordering::Equal, "an equal error is no improvement");
        // A failed start is left for the first point that works.
        let result = search(&[5], &[0], None, 10, |x| Outcome {
            error: if x[0] == 0 { f64::NAN } else { x[0] as f64 },
            cost: 1.0,
        });
        assert_eq!(result.steps[result.best].x, [1]);
    }
}
