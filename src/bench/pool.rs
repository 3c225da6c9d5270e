//! Pooling a point's judgements over the scenes of a set, split or not: the headline error (the validation split's
//! when there is one, else the whole set's), the train split's beside it, the per-scene list, and the "no AO" rows
//! judged against the same references.

use super::BenchError;
use super::metrics::{AoError, ao_error};
use super::point::{BenchPoint, NO_AO, SceneError, Split};
use super::references::{ReferenceKey, References};
use crate::Error;

/// One point from its judgements on every scene of the set (`judged`, train split first, its first scene the one
/// the point keeps for timing): the error pooled over the headline scenes (the validation split's when there is one,
/// else every scene) with the train split's beside it, every scene listed, the raw AO and FLIP over the headline
/// scenes (FLIP: the mean of their means and the largest p99).
pub(super) fn pool_scenes(judged: Vec<BenchPoint>) -> BenchPoint {
    let per_scene: Vec<SceneError> = judged.iter().flat_map(|j| j.per_scene.clone()).collect();
    let split = judged.iter().any(|j| j.per_scene.iter().any(|s| s.split == Split::Validation));
    let is_headline = |j: &&BenchPoint| !split || j.per_scene.iter().all(|s| s.split == Split::Validation);
    let headline: Vec<&BenchPoint> = judged.iter().filter(is_headline).collect();
    let errors: Vec<AoError> = headline.iter().map(|j| j.ao).collect();
    let train: Vec<AoError> =
        judged.iter().filter(|j| j.per_scene.iter().all(|s| s.split == Split::Train)).map(|j| j.ao).collect();
    let raw: Option<Vec<AoError>> = headline.iter().map(|j| j.raw_ao).collect();
    let flips: Option<Vec<(f64, f64)>> = headline.iter().map(|j| j.flip_mean.zip(j.flip_p99)).collect();
    let mut judged = judged.into_iter();
    let Some(mut first) = judged.next() else { unreachable!("every point is judged on at least one scene") };
    first.ao = AoError::pooled(&errors);
    first.train = split.then(|| AoError::pooled(&train));
    first.per_scene = per_scene;
    first.raw_ao = raw.map(|r| AoError::pooled(&r));
    match flips {
        Some(flips) if !flips.is_empty() => {
            first.flip_mean = Some(flips.iter().map(|f| f.0).sum::<f64>() / flips.len() as f64);
            first.flip_p99 = flips.iter().map(|f| f.1).reduce(f64::max);
        }
        _ => (first.flip_mean, first.flip_p99) = (None, None),
    }
    first
}

/// The "no AO" rows: one per output size (sweeps over `scale` judge at other sizes), pooled like a point over the
/// scenes traced at that size (`used`, in the order points first used them, with their split).
pub(super) fn no_ao_rows(used: &[(ReferenceKey, Split)], references: &References) -> Result<Vec<BenchPoint>, Error> {
    let mut sizes: Vec<(u32, u32)> = Vec::new();
    for (key, _) in used {
        if !sizes.contains(&key.size) {
            sizes.push(key.size);
        }
    }
    let mut rows = Vec::new();
    for size in &sizes {
        let mut judged = Vec::new();
        for (key, split) in used.iter().filter(|(k, _)| k.size == *size) {
            let Some(reference) = references.get(key) else {
                return Err(BenchError::NotKept { label: key.label() }.into());
            };
            let error = ao_error(&vec![1.0; reference.ao.len()], reference)?;
            let mut row = BenchPoint::no_ao(error);
            row.per_scene = vec![SceneError { scene: key.name.clone(), split: *split, error }];
            judged.push(row);
        }
        // Train scenes first, as every point lists them.
        judged.sort_by_key(|j| j.per_scene.iter().any(|s| s.split == Split::Validation));
        let mut row = pool_scenes(judged);
        if sizes.len() > 1 {
            row.label = format!("{NO_AO}, {}x{}", size.0, size.1);
        }
        rows.push(row);
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::report::tests::{error, point};

    fn judged(scene: &str, split: Split, rmse: f64, flip: f64) -> BenchPoint {
        let mut p = point(scene, 1.0, rmse);
        p.per_scene = vec![SceneError { scene: scene.into(), split, error: error(rmse) }];
        p.flip_mean = Some(flip);
        p
    }

    #[test]
    fn the_headline_is_the_validation_split_and_the_train_split_stands_beside_it() {
        let parts = vec![
            judged("a", Split::Train, 0.1, 0.01),
            judged("b", Split::Train, 0.2, 0.02),
            judged("c", Split::Validation, 0.4, 0.04),
        ];
        let pooled = pool_scenes(parts);
        assert_eq!(pooled.ao.rmse, 0.4, "the validation scene alone");
        let train = pooled.train.expect("a train figure");
        assert!((train.rmse - ((0.01 + 0.04) / 2.0f64).sqrt()).abs() < 1e-12, "{}", train.rmse);
        assert_eq!(pooled.flip_mean, Some(0.04), "FLIP over the validation split");
        let splits: Vec<(&str, Split)> = pooled.per_scene.iter().map(|s| (s.scene.as_str(), s.split)).collect();
        assert_eq!(splits, [("a", Split::Train), ("b", Split::Train), ("c", Split::Validation)]);
        assert_eq!(pooled.label, "a", "the first train scene's point is the one timed");

        // Without a split: everything pooled, no train figure.
        let whole = pool_scenes(vec![judged("a", Split::Train, 0.1, 0.01), judged("b", Split::Train, 0.2, 0.03)]);
        assert!((whole.ao.rmse - ((0.01 + 0.04) / 2.0f64).sqrt()).abs() < 1e-12);
        assert_eq!(whole.train, None);
        assert_eq!(whole.flip_mean, Some(0.02));
    }
}
