//! Benchmark of the 0-dimensional super-level persistence (driven by `bench/persistence.py`).
//!
//! Usage: `bench_persistence DIR [REPETITIONS]`. Reads `DIR/edges.npy` (E x 2, int64) and
//! `DIR/values.npy` (N, float64), prints one JSON object with median wall-clock times in seconds (and
//! the minimum over the repetitions as `*_min_s`, less sensitive to other load on the machine):
//!
//! * `graph_build_s`: `Graph::from_edges` from the edge list already in memory (not file reading);
//! * `persistence_s`: `PersistenceWorkspace::compute` with a workspace reused across repetitions (after
//!   one warm-up call): validation, sort, union-find sweep, building and sorting the output diagram;
//! * `sort_floor_s`: `sort_unstable_by(f64::total_cmp)` of a copy of the N values (the copy is made
//!   before the clock starts) — the floor any sort-based algorithm has to pay.
//!
//! It also writes the diagram to `DIR/ours_birth.npy`, `DIR/ours_death.npy` and
//! `DIR/ours_essential.npy` (1.0 for essential points) for the script to compare with gudhi.

use std::error::Error;
use std::fs::File;
use std::io::BufReader;
use std::path::Path;
use std::time::Instant;
use tofu_persistence::filtration::{PersistenceOptions, PersistenceWorkspace};
use tofu_persistence::Graph;

fn read_npy<T: npyz::Deserialize>(path: &Path) -> Result<(Vec<u64>, Vec<T>), Box<dyn Error>> {
    let file = BufReader::new(File::open(path).map_err(|e| format!("{}: {e}", path.display()))?);
    let npy = npyz::NpyFile::new(file)?;
    let shape = npy.shape().to_vec();
    if npy.order() != npyz::Order::C {
        return Err(format!("{}: expected a C-ordered array", path.display()).into());
    }
    Ok((shape, npy.into_vec::<T>()?))
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

/// `(median, minimum)` of a list of times.
fn summary(xs: Vec<f64>) -> (f64, f64) {
    let min = xs.iter().copied().fold(f64::INFINITY, f64::min);
    (median(xs), min)
}

fn time_it(reps: usize, mut f: impl FnMut()) -> (f64, f64) {
    summary(
        (0..reps)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().collect();
    let dir = Path::new(
        args.get(1)
            .ok_or("usage: bench_persistence DIR [REPETITIONS]")?,
    );
    let reps: usize = match args.get(2) {
        Some(r) => r.parse()?,
        None => 11,
    };
    if reps == 0 {
        return Err("REPETITIONS must be at least 1".into());
    }
    let (eshape, flat) = read_npy::<i64>(&dir.join("edges.npy"))?;
    if eshape.len() != 2 || eshape[1] != 2 {
        return Err(format!("edges.npy must be E x 2, got shape {eshape:?}").into());
    }
    let edges: Vec<[usize; 2]> = flat
        .chunks_exact(2)
        .map(|c| Ok([usize::try_from(c[0])?, usize::try_from(c[1])?]))
        .collect::<Result<_, std::num::TryFromIntError>>()?;
    let (_, values) = read_npy::<f64>(&dir.join("values.npy"))?;
    let n = values.len();

    let mut graph = Graph::from_edges(n, &edges)?;
    let (graph_build_s, graph_build_min_s) = time_it(reps, || {
        graph = Graph::from_edges(n, &edges).expect("validated above");
    });

    let options = PersistenceOptions::default();
    let mut ws = PersistenceWorkspace::new();
    let mut diagram = ws.compute(&graph, &values, options)?;
    let (persistence_s, persistence_min_s) = time_it(reps, || {
        diagram = ws
            .compute(&graph, &values, options)
            .expect("validated above");
    });

    let mut sort_times = Vec::with_capacity(reps);
    for _ in 0..reps {
        let mut copy = values.clone();
        let t = Instant::now();
        copy.sort_unstable_by(f64::total_cmp);
        sort_times.push(t.elapsed().as_secs_f64());
        std::hint::black_box(&copy);
    }
    let (sort_floor_s, sort_floor_min_s) = summary(sort_times);

    npyz::to_file_1d(
        dir.join("ours_birth.npy"),
        diagram.points.iter().map(|p| p.birth),
    )?;
    npyz::to_file_1d(
        dir.join("ours_death.npy"),
        diagram.points.iter().map(|p| p.death),
    )?;
    npyz::to_file_1d(
        dir.join("ours_essential.npy"),
        diagram
            .points
            .iter()
            .map(|p| if p.essential { 1.0f64 } else { 0.0 }),
    )?;

    println!(
        "{{\"n_vertices\": {n}, \"n_edges\": {}, \"n_points\": {}, \"repetitions\": {reps}, \
         \"graph_build_s\": {graph_build_s:e}, \"persistence_s\": {persistence_s:e}, \
         \"sort_floor_s\": {sort_floor_s:e}, \"graph_build_min_s\": {graph_build_min_s:e}, \
         \"persistence_min_s\": {persistence_min_s:e}, \"sort_floor_min_s\": {sort_floor_min_s:e}}}",
        graph.n_edges(),
        diagram.len()
    );
    Ok(())
}
