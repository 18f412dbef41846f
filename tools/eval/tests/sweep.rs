//! The offline re-validation and the tables' per-view aggregate, against hand-counted cases.
use partialbigrasp_eval::run::{PairRecord, ViewRecord};
use partialbigrasp_eval::score::PairScore;
use partialbigrasp_eval::sweep::{default_grid, meets_goals, sweep, sweep_both, SweepRow};

fn pair(score: f32, occ: Option<[f32; 4]>, fc: bool, pc: bool) -> PairRecord {
    let eye = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]];
    PairRecord {
        score,
        a: eye,
        b: eye,
        outcome: PairScore { closed: true, fc, residual: 0.0, pc },
        gs: None,
        rise: None,
        tilt: None,
        occ,
        cost: None,
        cloud: None,
        contacts: None,
    }
}

fn view(object: &str, pairs: Vec<PairRecord>) -> ViewRecord {
    ViewRecord {
        method: "diag".into(),
        object: object.into(),
        category: "crate".into(),
        view: 0,
        n_cloud: 100,
        latency_s: 0.0,
        timings: vec![],
        reason: None,
        device: "test".into(),
        pairs,
        n_enclosed: 0,
        n_positive: 0,
        score_s: 0.0,
        com_error_m: None,
        valid_pairs: None,
        fallback: None,
        fingers: Vec::new(),
    }
}

fn two_views() -> Vec<ViewRecord> {
    vec![
        // best pair is good but its grasp A has outer 0.3; the second is clean but not FC
        view("v1", vec![pair(0.9, Some([0.3, 0.8, 0.1, 0.9]), true, false), pair(0.8, Some([0.1, 0.9, 0.1, 0.9]), false, false)]),
        // one good pair with a soft inner occupancy (0.5)
        view("v2", vec![pair(0.7, Some([0.5, 0.5, 0.1, 0.9]), true, false)]),
    ]
}

#[test]
fn thresholds_are_reapplied_as_the_engine_does_and_the_choice_is_hand_counted() {
    let grid = [(0.2, 0.7), (0.35, 0.7), (0.6, 0.4), (1.01, -1.0)];
    let s = sweep(&two_views(), &grid, 100, None).unwrap();
    let r: Vec<_> = s.grid.iter().map(|r| (r.views_with_pairs, r.scene_success, r.top_pair_success, r.pairs, r.fc)).collect();
    // paper thresholds: v1 keeps only its non-FC pair, v2 nothing
    assert_eq!(r[0], (1, 0.0, 0.0, 1, 0.0));
    // outer 0.35: v1 keeps both (half good, best first is good), v2 still nothing
    assert_eq!(r[1], (1, 25.0, 50.0, 2, 50.0));
    // outer 0.6, inner 0.4: everything; v1 half good, v2 all good, both tops good
    assert_eq!(r[2], (2, 75.0, 100.0, 3, 200.0 / 3.0));
    assert_eq!(r[3], r[2]);
    // (0.6, 0.4) and "off" tie on both criteria: the stricter one wins
    assert_eq!(s.best, 2);
    assert_eq!(s.views, 2);
    // the n_out cap applies after the filter
    let capped = sweep(&two_views(), &grid, 1, None).unwrap();
    assert_eq!(capped.grid[2].pairs, 2);
    assert_eq!((capped.grid[2].scene_success, capped.grid[2].top_pair_success), (100.0, 100.0));
}

#[test]
fn runs_without_occupancies_or_views_are_errors_and_the_grid_covers_the_paper_point() {
    let old = vec![view("v1", vec![pair(0.9, None, true, false)])];
    let e = sweep(&old, &default_grid(), 100, None).unwrap_err().to_string();
    assert!(e.contains("v1") && e.contains("occupancy"), "{e}");
    assert!(sweep(&[], &default_grid(), 100, None).is_err());
    let g = default_grid();
    assert!(g.iter().any(|&(o, i)| (o - 0.2).abs() < 1e-6 && (i - 0.7).abs() < 1e-6));
    assert!(g.contains(&(1.01, -1.0)));
}

#[test]
fn the_cloud_check_is_reapplied_from_the_recorded_counts() {
    // v1's good best pair has 2 observed points in grasp B's gripper; its second
    // pair (not FC) has 1 in grasp A's; v2's good pair has none (B's count between
    // the fingers, index 3, does not count).
    let mut recs = two_views();
    recs[0].pairs[0].cloud = Some([0, 0, 2, 5]);
    recs[0].pairs[1].cloud = Some([1, 0, 0, 0]);
    recs[1].pairs[0].cloud = Some([0, 3, 0, 9]);
    let grid = [(1.01, -1.0)];
    let r = |s: &partialbigrasp_eval::sweep::SweepResult| (s.grid[0].views_with_pairs, s.grid[0].pairs, s.grid[0].scene_success);
    // no check: as before, 3 pairs, (0.5 + 1) / 2
    assert_eq!(r(&sweep(&recs, &grid, 100, None).unwrap()), (2, 3, 75.0));
    // at most 2 points: nothing removed
    assert_eq!(r(&sweep(&recs, &grid, 100, Some(2)).unwrap()), (2, 3, 75.0));
    // at most 1: v1 loses its good pair (B holds 2), keeps the non-FC one
    assert_eq!(r(&sweep(&recs, &grid, 100, Some(1)).unwrap()), (2, 2, 50.0));
    // at most 0: v1 keeps nothing, v2 its good pair: (0 + 1) / 2
    let s0 = sweep(&recs, &grid, 100, Some(0)).unwrap();
    assert_eq!(r(&s0), (1, 1, 50.0));
    assert!(partialbigrasp_eval::sweep::markdown(&s0).contains("at most 0 observed points"));
    // the check applies before the n_out cap: with one pair per view, v1's is its second
    let s1 = sweep(&recs, &grid, 1, Some(1)).unwrap();
    assert_eq!((s1.grid[0].pairs, s1.grid[0].fc), (2, 50.0));
    // runs without counts are an error that names the view, only when the check is asked for
    recs[1].pairs[0].cloud = None;
    assert!(sweep(&recs, &grid, 100, None).is_ok());
    let e = sweep(&recs, &grid, 100, Some(0)).unwrap_err().to_string();
    assert!(e.contains("v2") && e.contains("cloud counts"), "{e}");
}

#[test]
fn scene_success_in_the_tables_is_the_mean_per_view_share_with_empty_views_at_zero() {
    let mut recs = two_views();
    recs.push(view("v3", vec![]));
    let refs: Vec<&ViewRecord> = recs.iter().collect();
    let m = partialbigrasp_eval::report::metrics(&refs);
    // v1: 1 of 2 pairs good, v2: 1 of 1, v3: no pair -> (0.5 + 1 + 0) / 3
    assert!((m.scene_success.unwrap() - 50.0).abs() < 1e-9, "{:?}", m.scene_success);
    // pooled over pairs it is 2 of 3
    assert!((m.fc_free.unwrap() - 200.0 / 3.0).abs() < 1e-9);
    assert_eq!((m.views, m.empty_views, m.pairs), (3, 1, 3));
}

#[test]
fn the_tables_count_the_views_whose_pairs_are_the_unrefined_fallback() {
    use partialbigrasp_eval::report::{markdown, metrics, rows};
    let mut recs = two_views();
    recs.push(view("v3", vec![]));
    // v2's pairs are the fallback's; v3 ran it and it found nothing (empty, not a fallback view)
    (recs[1].fallback, recs[2].fallback, recs[0].fallback) = (Some(true), Some(true), Some(false));
    let m = metrics(&recs.iter().collect::<Vec<_>>());
    assert_eq!((m.views, m.empty_views, m.fallback_views), (3, 1, 1));
    let t = markdown(&rows(&recs, &["diag".to_string()], &Default::default()), &["diag".to_string()], &[], "t");
    assert!(t.contains("| 3 / 1 (1 unrefined fallback) |"), "{t}");
    recs[1].fallback = Some(false);
    let t = markdown(&rows(&recs, &["diag".to_string()], &Default::default()), &["diag".to_string()], &[], "t");
    assert!(t.contains("| 3 / 1 |") && !t.contains("fallback"), "{t}");
}

#[test]
fn a_run_that_wrote_part_of_the_validated_pool_is_refused_by_name() {
    let mut vs = two_views();
    // v1 wrote its 2 pairs of the 2 validated: fine; v2 wrote 1 of 5: refused
    vs[0].valid_pairs = Some(2);
    vs[1].valid_pairs = Some(5);
    let e = sweep(&vs, &default_grid(), 100, None).unwrap_err().to_string();
    assert!(e.contains("v2 view 0") && e.contains("wrote 1 of the 5") && e.contains("n_pairs_out=5"), "{e}");
    vs[1].valid_pairs = Some(1);
    assert!(sweep(&vs, &default_grid(), 100, None).is_ok());
}

/// A pair with contact indices (the key `sweep_both` joins runs by).
fn pc_pair(contacts: [usize; 2], outer: f32, fc: bool, pc: bool) -> PairRecord {
    let mut p = pair(0.5, Some([outer, 0.9, 0.1, 0.9]), fc, pc);
    p.contacts = Some(contacts);
    p
}

#[test]
fn both_poses_join_the_runs_by_contacts_and_the_fallback_fills_empty_views() {
    // refined run: v1 p1 (good, its unrefined twin has outer 0.5), p2 (not FC, twin fine),
    // p3 (good, no twin); v2 q1 (good, but outer 0.5 at the refined pose)
    let refined = vec![
        view("v1", vec![pc_pair([1, 2], 0.1, true, false), pc_pair([3, 4], 0.1, false, false), pc_pair([5, 6], 0.1, true, false)]),
        view("v2", vec![pc_pair([1, 3], 0.5, true, false)]),
    ];
    // refine none run of the same views: the twins, t1 listed with its contacts swapped
    let unrefined = vec![
        view("v1", vec![pc_pair([2, 1], 0.5, true, false), pc_pair([3, 4], 0.1, false, true)]),
        view("v2", vec![pc_pair([1, 3], 0.1, true, false)]),
    ];
    let grid = [(0.35, -1.0), (1.01, -1.0)];
    let r = |s: &partialbigrasp_eval::sweep::SweepResult, k: usize| {
        let g = &s.grid[k];
        (g.views_with_pairs, g.pairs, g.scene_success, g.pc, g.fallback_views)
    };
    let s = sweep_both(&refined, &unrefined, &grid, 100, None, false).unwrap();
    assert_eq!(s.unmatched_pairs, 1);
    // 0.35: v1 keeps p2 only (p1's twin fails), v2 nothing (q1 fails at its refined pose)
    assert_eq!(r(&s, 0), (1, 1, 0.0, 0.0, 0));
    // off: v1 p1 and p2 (half good), v2 q1 (good): (0.5 + 1) / 2
    assert_eq!(r(&s, 1), (2, 3, 75.0, 0.0, 0));
    // refine none alone: 0.35 keeps t2 (collides) and u1 (good); off t1, t2 and u1
    let u = s.unrefined.as_ref().unwrap();
    assert_eq!((u[0].pairs, u[0].scene_success, u[0].pc), (2, 50.0, 50.0));
    assert_eq!((u[1].pairs, u[1].scene_success), (3, 75.0));
    assert!((u[1].pc - 100.0 / 3.0).abs() < 1e-9);
    // 0.35 has pairs on 1 of 2 views (goal 90 %): off is chosen, by the goals
    assert_eq!(s.best, 1);
    assert!(s.rule.contains("among the grid points"), "{}", s.rule);
    // with the fallback, v2 at 0.35 gets u1, at its unrefined pose
    let f = sweep_both(&refined, &unrefined, &grid, 100, None, true).unwrap();
    assert_eq!(r(&f, 0), (2, 2, 50.0, 0.0, 1));
    assert_eq!(r(&f, 1), r(&s, 1));
    let md = partialbigrasp_eval::sweep::markdown(&f);
    assert!(md.contains("unrefined fallback") && md.contains("1 refined pairs without an unrefined twin"), "{md}");
    assert!(md.contains("PC % minus refine none's"), "{md}");
    // runs without contacts, or a view missing from the unrefined runs, are errors that name the view
    let mut old = refined.clone();
    old[1].pairs[0].contacts = None;
    let e = sweep_both(&old, &unrefined, &grid, 100, None, false).unwrap_err().to_string();
    assert!(e.contains("v2") && e.contains("contact indices"), "{e}");
    let e = sweep_both(&refined, &unrefined[..1], &grid, 100, None, false).unwrap_err().to_string();
    assert!(e.contains("v2") && e.contains("no record"), "{e}");
}

#[test]
fn the_goals_need_pairs_pc_at_most_30_below_refine_none_and_90_percent_of_views() {
    let row = |views_with_pairs: usize, pairs: usize, pc: f64| SweepRow {
        max_outer: 0.2,
        min_inner: 0.3,
        views_with_pairs,
        scene_success: 10.0,
        top_pair_success: 10.0,
        pairs,
        fc: 10.0,
        pc,
        fc_not_pc: 10.0,
        fallback_views: 0,
    };
    let none = row(100, 500, 25.0);
    assert!(meets_goals(&row(90, 400, 20.0), &none, 100));
    // 89 of 100 views
    assert!(!meets_goals(&row(89, 400, 20.0), &none, 100));
    // not below refine none
    assert!(!meets_goals(&row(95, 400, 25.0), &none, 100));
    // below refine none but above 30 %
    assert!(!meets_goals(&row(95, 400, 31.0), &row(100, 500, 40.0), 100));
    // no pairs at all
    assert!(!meets_goals(&row(95, 0, 0.0), &none, 100));
}

#[test]
fn the_contact_metric_pools_the_fingers_of_every_view_split_by_seen() {
    use partialbigrasp_eval::run::FingerRecord;
    let f = |seen, contact_mm, normal_deg| FingerRecord { seen, contact_mm, normal_deg };
    let mut a = view("o1", vec![]);
    a.fingers = vec![f(true, 2.0, Some(10.0)), f(true, 85.0, None), f(false, 30.0, Some(50.0))];
    let mut b = view("o2", vec![]);
    b.fingers = vec![f(true, 4.0, Some(20.0))];
    let c = view("o3", vec![]); // a view without fingers (no model run) adds nothing
    let m = partialbigrasp_eval::report::metrics(&[&a, &b, &c]);
    let s = m.contact_seen.expect("seen fingers");
    assert_eq!(s.fingers, 3);
    assert!((s.contact_mm_median - 4.0).abs() < 1e-4, "{s:?}");
    assert!((s.within_5mm - 2.0 / 3.0).abs() < 1e-6);
    assert!((s.normal_deg_median - 15.0).abs() < 1e-4, "the two that cross");
    let h = m.contact_hidden.expect("hidden fingers");
    assert_eq!((h.fingers, h.contact_mm_median), (1, 30.0));
    assert!(partialbigrasp_eval::report::metrics(&[&c]).contact_seen.is_none());
}
