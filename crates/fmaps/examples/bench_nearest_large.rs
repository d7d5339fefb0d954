//! Exact nearest neighbours at large sizes: `cargo run --release -p tofu-fmaps --example
//! bench_nearest_large -- N K` builds N points on a smooth torus-like surface in R^K (and N noisy
//! queries near it), groups both, and times the dual search against the all-centres pruned search
//! (N <= 60000) and the dense blocked search (on 2000 queries, extrapolated to all); all answers are
//! checked equal.

use faer::Mat;
use std::time::Instant;
use tofu_fmaps::nearest::*;
fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let (n, k) = (args[0], args[1]);
    let side = (n as f64).sqrt() as usize;
    let emb = |u: f64, v: f64, j: usize| {
        let (a, b, c) = (
            (j % 7) as f64 + 1.0,
            (j / 7 % 5) as f64 + 1.0,
            j as f64 * 0.37,
        );
        (a * u + b * v + c).sin() / (1.0 + j as f64).sqrt()
    };
    let p = Mat::from_fn(side * side, k, |i, j| {
        let (u, v) = (
            (i / side) as f64 / side as f64 * std::f64::consts::TAU,
            (i % side) as f64 / side as f64 * std::f64::consts::TAU,
        );
        emb(u, v, j)
    });
    let q = Mat::from_fn(side * side, k, |i, j| {
        let (u, v) = (
            (i / side) as f64 / side as f64 * std::f64::consts::TAU + 0.0011,
            (i % side) as f64 / side as f64 * std::f64::consts::TAU - 0.0007,
        );
        emb(u, v, j) + 1e-3 * (((i * 31 + j * 17) % 13) as f64 - 6.0) / 6.0
    });
    let t = Instant::now();
    let pc = PointClusters::from_points(p.as_ref()).unwrap();
    let t_pc = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let qc0 = PointClusters::from_points(q.as_ref()).unwrap();
    let t_q0 = t.elapsed().as_secs_f64();
    let qc = qc0.split(q.as_ref(), QUERY_GROUP).unwrap();
    let t_qc = t.elapsed().as_secs_f64();
    println!("query clusters {t_q0:.2}, split {:.2}", t_qc - t_q0);
    let t = Instant::now();
    let a = if n <= 60000 {
        nearest_rows_clustered(p.as_ref(), q.as_ref(), &pc).unwrap()
    } else {
        Vec::new()
    };
    let t_all = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let b = nearest_rows_dual(p.as_ref(), q.as_ref(), &pc, &qc).unwrap();
    let t_dual = t.elapsed().as_secs_f64();
    let sub = 2000.min(q.nrows());
    let t = Instant::now();
    let dense = nearest_rows(p.as_ref(), q.as_ref().subrows(0, sub)).unwrap();
    let t_dense = t.elapsed().as_secs_f64() * q.nrows() as f64 / sub as f64;
    assert_eq!(dense[..], b[..sub]);
    println!("dense blocked search, extrapolated from {sub} queries: {t_dense:.1} s");
    if !a.is_empty() {
        assert_eq!(a, b);
    }
    println!("n = {} k = {k}: clusters {t_pc:.2} s, query groups {t_qc:.2} s, search (all centres) {t_all:.2} s, dual {t_dual:.2} s", side * side);
}
