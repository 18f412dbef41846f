//! Ranking metrics of a scored list of labelled items (pairs of one view):
//! the order, the share of positives in the top k, and average precision.
//! One definition for the trainer's critic curve, the evaluator's ceiling
//! and the pair ranker's stage.

/// Labels in the order of their scores, best first; ties keep input order.
pub fn ranked<L: Copy>(scores: &[f32], labels: &[L]) -> Vec<L> {
    let mut idx: Vec<usize> = (0..scores.len().min(labels.len())).collect();
    idx.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]));
    idx.into_iter().map(|i| labels[i]).collect()
}

/// Average precision of `ranked` labels (best first): the mean, over the
/// positives, of the precision at each one's rank. `None` without a positive.
pub fn average_precision(ranked: &[bool]) -> Option<f64> {
    let (mut hits, mut sum) = (0usize, 0.0);
    for (i, &y) in ranked.iter().enumerate() {
        if y {
            hits += 1;
            sum += hits as f64 / (i + 1) as f64;
        }
    }
    (hits > 0).then(|| sum / hits as f64)
}

/// Share of positives among the first `min(k, len)` of `ranked`; 0 for an empty list.
pub fn precision_at(ranked: &[bool], k: usize) -> f64 {
    let top = ranked.len().min(k);
    if top == 0 {
        return 0.0;
    }
    ranked[..top].iter().filter(|&&y| y).count() as f64 / top as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn average_precision_by_hand() {
        assert!((average_precision(&[true, false, true]).unwrap() - (1.0 + 2.0 / 3.0) / 2.0).abs() < 1e-12);
        assert!((average_precision(&[false, false, false, true]).unwrap() - 0.25).abs() < 1e-12);
        assert_eq!(average_precision(&[false, false]), None, "no positive: undefined, not 0");
    }

    #[test]
    fn ranking_is_by_score_then_input_order_and_precision_counts_the_top() {
        let r = ranked(&[0.1, 0.9, 0.5, 0.9], &[0, 1, 2, 3]);
        assert_eq!(r, vec![1, 3, 2, 0]);
        assert_eq!(precision_at(&[true, false, true, true], 2), 0.5);
        assert_eq!(precision_at(&[true, false], 100), 0.5, "fewer items than k: the share of all");
        assert_eq!(precision_at(&[], 100), 0.0);
    }
}
