//! Input checks (SPEC §4 step 1) and seeded resampling.
use crate::error::{Error, Result};
use crate::kernels::rng::SplitMix64;

/// Fewest points accepted.
pub const MIN_POINTS: usize = 64;
/// Most points accepted.
pub const MAX_POINTS: usize = 10_000_000;
/// Largest accepted |coordinate| (m) in the world frame.
pub const MAX_COORD: f32 = 50.0;

/// Check a world-frame cloud: at least 64 and at most 10^7 points, all finite,
/// all within ±50 m. The error names the first offending point.
pub fn validate_cloud(cloud: &[[f32; 3]]) -> Result<()> {
    if cloud.is_empty() {
        return Err(Error::Input("the point cloud is empty".into()));
    }
    if cloud.len() < MIN_POINTS {
        return Err(Error::Input(format!("the cloud has {} points; at least {MIN_POINTS} are needed", cloud.len())));
    }
    if cloud.len() > MAX_POINTS {
        return Err(Error::Input(format!("the cloud has {} points; at most {MAX_POINTS} are accepted (downsample it first)", cloud.len())));
    }
    for (i, p) in cloud.iter().enumerate() {
        if p.iter().any(|c| !c.is_finite()) {
            return Err(Error::Input(format!("point {i} is not finite: {p:?}")));
        }
        if p.iter().any(|c| c.abs() > MAX_COORD) {
            return Err(Error::Input(format!(
                "point {i} = {p:?} is more than {MAX_COORD} m from the origin: is the cloud in metres, in a robot-base frame?"
            )));
        }
    }
    Ok(())
}

/// Resample to exactly `n` points: a seeded uniform subsample (partial
/// Fisher–Yates) when there are more, cyclic repetition when fewer.
pub fn resample(cloud: &[[f32; 3]], n: usize, seed: u64) -> Vec<[f32; 3]> {
    if cloud.len() <= n {
        return (0..n).map(|i| cloud[i % cloud.len()]).collect();
    }
    let mut idx: Vec<usize> = (0..cloud.len()).collect();
    let mut rng = SplitMix64::new(seed ^ 0x5EED_C10D);
    for i in 0..n {
        let j = i + rng.below(cloud.len() - i);
        idx.swap(i, j);
    }
    idx[..n].iter().map(|&i| cloud[i]).collect()
}
