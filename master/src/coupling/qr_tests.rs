use super::*;

/// A deterministic pseudo-random vector (a linear congruential generator): entries in (−1, 1).
fn noise(seed: u64, n: usize) -> Vec<f64> {
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (0..n)
        .map(|_| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        })
        .collect()
}

fn max_abs_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn the_filter_drops_dependent_columns() {
    let qr = Qr::build([vec![1.0, 0.0], vec![2.0, 1e-14]].into_iter(), Filter::qr3(1e-10));
    assert_eq!(qr.ages(), &[0]);
    assert_eq!(qr.solve(&[1.0, 1.0]), vec![-1.0]);
}

#[test]
fn updating_column_by_column_matches_building_afresh_while_no_drop_is_undone() {
    // Thirty columns arrive one by one, newest first, at most eight used. Every fifth nearly
    // repeats a mix of the two before it (1e-3 off), so the filter (1e-2) has columns to
    // drop, and it drops them from the updated factorization as from a fresh one. (Here no
    // fresh build would readmit a dropped column; where one would, the two differ: qr.rs.)
    let (n, max_columns, filter) = (40, 8, Filter::qr3(1e-2));
    let mut columns: Vec<Vec<f64>> = Vec::new();
    let mut qr = Qr::default();
    let r = noise(999, n);
    let mut dropped = 0;
    for k in 0..30u64 {
        let v = if k % 5 == 4 {
            let mix: Vec<f64> = columns[0].iter().zip(&columns[1]).map(|(a, b)| 2.0 * a - b).collect();
            mix.iter().zip(noise(k, n)).map(|(m, e)| m + 1e-3 * e).collect()
        } else {
            noise(k, n)
        };
        columns.insert(0, v.clone());
        assert!(qr.insert_newest(&v, filter, max_columns), "column {k}");
        let fresh = Qr::build(columns.iter().take(max_columns).cloned(), filter);
        assert_eq!(qr.ages(), fresh.ages(), "after column {k}");
        let (a, b) = (qr.solve(&r), fresh.solve(&r));
        let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(max_abs_difference(&a, &b) < 1e-10 * scale, "after column {k}: {a:?} against {b:?}");
        // Q stays orthonormal and Q R reproduces the kept columns.
        for i in 0..qr.len() {
            for j in 0..qr.len() {
                let expected = if i == j { 1.0 } else { 0.0 };
                assert!((dot(&qr.q[i], &qr.q[j]) - expected).abs() < 1e-12, "QᵀQ ({i}, {j}) after column {k}");
            }
            let rebuilt: Vec<f64> = (0..n).map(|e| (0..=i).map(|l| qr.q[l][e] * qr.r[l][i]).sum()).collect();
            assert!(max_abs_difference(&rebuilt, &columns[qr.ages()[i]]) < 1e-12, "Q R column {i} after column {k}");
        }
        dropped = dropped.max(max_columns.min(columns.len()) - qr.len());
    }
    assert!(dropped > 0, "the filter never dropped a column: the test does not test it");
}

#[test]
fn a_column_in_the_span_of_the_kept_ones_is_refused() {
    let mut qr = Qr::build([vec![1.0, 0.0, 0.0], vec![0.0, 1.0, 0.0]].into_iter(), Filter::qr3(1e-3));
    assert!(!qr.insert_newest(&[3.0, -2.0, 0.0], Filter::qr3(1e-3), 10));
    assert_eq!(qr.ages(), &[0, 1], "unchanged");
    assert!(qr.insert_newest(&[3.0, -2.0, 1.0], Filter::qr3(1e-3), 10));
    assert_eq!(qr.ages(), &[0, 1, 2]);
}

#[test]
fn qr1_deletes_the_columns_small_against_the_whole_factorization() {
    // Three independent columns, the middle one short: its R_jj (1e-4 of ‖R‖_F) is above
    // 1e-6 and it stays; at 1e-3 it goes, and what is left factors the other two exactly.
    let columns = [vec![1.0, 0.0, 0.0], vec![0.0, 1e-4, 0.0], vec![1.0, 0.0, 2.0]];
    let qr1 = |limit| Qr::build(columns.iter().cloned(), Filter { kind: FilterKind::Qr1, limit });
    assert_eq!(qr1(1e-6).ages(), &[0, 1, 2]);
    let kept = qr1(1e-3);
    assert_eq!(kept.ages(), &[0, 2]);
    for i in 0..kept.len() {
        let rebuilt: Vec<f64> = (0..3).map(|e| (0..=i).map(|l| kept.q[l][e] * kept.r[l][i]).sum()).collect();
        assert!(max_abs_difference(&rebuilt, &columns[kept.ages()[i]]) < 1e-14, "column {i}");
    }
    // QR2's test, against each column's own norm, keeps the short column: it is orthogonal.
    assert_eq!(Qr::build(columns.iter().cloned(), Filter::qr3(1e-3)).ages(), &[0, 1, 2]);
    // The same deletion when the short column arrives by update.
    let mut updated = Qr::build([columns[2].clone()].into_iter(), Filter { kind: FilterKind::Qr1, limit: 1e-3 });
    assert!(updated.insert_newest(&columns[1], Filter { kind: FilterKind::Qr1, limit: 1e-3 }, 10));
    assert_eq!(updated.ages(), &[1], "the newest, short against ‖R‖_F, is deleted");
}
