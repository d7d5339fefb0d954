//! Benchmark of the exact diagram distances (driven by `bench/distance.py`).
//!
//! Usage: `bench_distance A.npy B.npy [REPETITIONS] [--bottleneck-only | --w2-only]`. Reads two
//! diagrams (n x 2 and m x 2, float64, C order, rows `[birth, death]`) and prints one JSON object
//! with, for each distance, the median wall-clock time in seconds over the repetitions (input
//! already in memory) and its value (only the bottleneck distance or only W2 with the flags):
//!
//! * `bottleneck`: [`bottleneck()`] (L-infinity, exact);
//! * `w2`: [`wasserstein()`] with order 2, internal_p 2 (`value` = distance, `cost` = its square);
//! * `w1`: [`wasserstein()`] with order 1, internal_p = infinity.

use std::error::Error;
use std::fs::File;
use std::io::BufReader;
use std::path::Path;
use std::time::Instant;
use tofu_persistence::distance::{bottleneck, wasserstein};

fn read_diagram(path: &Path) -> Result<Vec<[f64; 2]>, Box<dyn Error>> {
    let file = BufReader::new(File::open(path).map_err(|e| format!("{}: {e}", path.display()))?);
    let npy = npyz::NpyFile::new(file)?;
    let shape = npy.shape().to_vec();
    if npy.order() != npyz::Order::C || shape.len() != 2 || shape[1] != 2 {
        return Err(format!(
            "{}: expected a C-ordered n x 2 array, got {shape:?}",
            path.display()
        )
        .into());
    }
    let flat: Vec<f64> = npy.into_vec()?;
    Ok(flat.chunks_exact(2).map(|c| [c[0], c[1]]).collect())
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

fn time_it<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut times = Vec::with_capacity(reps);
    let mut last = None;
    for _ in 0..reps {
        let t = Instant::now();
        let r = f();
        times.push(t.elapsed().as_secs_f64());
        last = Some(r);
    }
    (median(times), last.expect("reps > 0"))
}

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        return Err("usage: bench_distance A.npy B.npy [REPETITIONS]".into());
    }
    let a = read_diagram(Path::new(&args[1]))?;
    let b = read_diagram(Path::new(&args[2]))?;
    let reps: usize = match args.get(3) {
        Some(r) => r.parse()?,
        None => 5,
    };
    if reps == 0 {
        return Err("REPETITIONS must be positive".into());
    }
    if args.iter().any(|x| x == "--w2-only") {
        let (t2, r2) = time_it(reps, || wasserstein(&a, &b, 2.0, 2.0));
        let r2 = r2?;
        println!(
            "{{\"n_a\": {}, \"n_b\": {}, \"reps\": {reps}, \
             \"w2\": {{\"time_s\": {t2:e}, \"value\": {:e}, \"cost\": {:e}}}}}",
            a.len(),
            b.len(),
            r2.distance,
            r2.cost
        );
        return Ok(());
    }
    let (tb, rb) = time_it(reps, || bottleneck(&a, &b));
    let rb = rb?;
    if args.iter().any(|x| x == "--bottleneck-only") {
        println!(
            "{{\"n_a\": {}, \"n_b\": {}, \"reps\": {reps}, \
             \"bottleneck\": {{\"time_s\": {tb:e}, \"value\": {:e}}}}}",
            a.len(),
            b.len(),
            rb.distance
        );
        return Ok(());
    }
    let (t2, r2) = time_it(reps, || wasserstein(&a, &b, 2.0, 2.0));
    let r2 = r2?;
    let (t1, r1) = time_it(reps, || wasserstein(&a, &b, 1.0, f64::INFINITY));
    let r1 = r1?;
    println!(
        "{{\"n_a\": {}, \"n_b\": {}, \"reps\": {reps}, \
         \"bottleneck\": {{\"time_s\": {tb:e}, \"value\": {:e}}}, \
         \"w2\": {{\"time_s\": {t2:e}, \"value\": {:e}, \"cost\": {:e}}}, \
         \"w1\": {{\"time_s\": {t1:e}, \"value\": {:e}}}}}",
        a.len(),
        b.len(),
        rb.distance,
        r2.distance,
        r2.cost,
        r1.distance
    );
    Ok(())
}
