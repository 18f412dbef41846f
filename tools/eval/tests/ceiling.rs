//! The ceiling table on hand-counted cases (the ranking metrics themselves:
//! `partialbigrasp_data::ranking`'s tests).
use partialbigrasp_eval::ceiling::{table, CeilingView};

#[test]
fn the_table_pools_counts_and_averages_shares_per_view() {
    let v = |cat: &str, grasps, closed, fc, p100, best| CeilingView {
        object: "o".into(),
        category: cat.into(),
        grasps,
        closed,
        fc,
        critic_p100: p100,
        best_p100: best,
        critic_ap: (fc > 0).then_some(0.5),
        ..Default::default()
    };
    let t = table(&[v("crate", 100, 50, 0, 0.0, 0.0), v("tray", 100, 100, 30, 0.1, 0.3)]);
    let all = t.lines().nth(2).unwrap();
    // 150 of 200 grasps close = 75.0 %; best top-100 mean of 0 and 30 % = 15.0; critic mean of 0 and 10 % = 5.0; AP over 1 view
    assert!(all.starts_with("| all | 2 | 200 | 75.0 |"), "{all}");
    assert!(all.contains("| 15.0 | 5.0 |"), "{all}");
    assert!(all.ends_with("| 0.500 (1) |"), "{all}");
    assert_eq!(t.lines().count(), 5, "header, rule, all, one row per category");
}
