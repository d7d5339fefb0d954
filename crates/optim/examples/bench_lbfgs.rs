//! Benchmark of L-BFGS against scipy's L-BFGS-B (driven by `bench/optim_lbfgs.py`).
//!
//! Usage: `bench_lbfgs DIR [REPETITIONS]`. Reads from `DIR`:
//!
//! * `rosen_x0.npy` (n): start of the chained Rosenbrock function;
//! * `quad_a.npy` (n x n, C order), `quad_b.npy` (n), `quad_x0.npy` (n): `E = x^T A x / 2 + b^T x`;
//! * `gaps_x0.npy` (n): start of the piecewise quadratic "sorted gaps" energy (see below);
//! * `options.json`: `{"memory", "gradient_tolerance", "energy_tolerance", "max_iterations"}`.
//!
//! Each problem is run with the default (weak Wolfe) and the strong Wolfe condition (names
//! suffixed `_strong`). Prints one JSON object per problem and condition: iterations, evaluations, final energy, stop reason,
//! whether the energy history is strictly decreasing, the median wall time of the whole
//! `minimize` call and of the part spent inside the objective (so that the optimiser's own
//! overhead, `total - objective`, can be compared with scipy's), and writes the final point to
//! `DIR/<problem>_ours.npy`.

use npyz::WriterBuilder;
use std::error::Error;
use std::fs::File;
use std::io::{BufReader, BufWriter};
use std::path::Path;
use std::time::Instant;
use tofu_optim::{minimize, LbfgsOptions, LineSearchCondition};

fn read_npy(path: &Path) -> Result<(Vec<u64>, Vec<f64>), Box<dyn Error>> {
    let file = BufReader::new(File::open(path).map_err(|e| format!("{}: {e}", path.display()))?);
    let npy = npyz::NpyFile::new(file)?;
    let shape = npy.shape().to_vec();
    if npy.order() != npyz::Order::C {
        return Err(format!("{}: expected a C-ordered array", path.display()).into());
    }
    Ok((shape, npy.into_vec::<f64>()?))
}

fn write_npy(path: &Path, data: &[f64]) -> Result<(), Box<dyn Error>> {
    let mut w = npyz::WriteOptions::<f64>::new()
        .default_dtype()
        .shape(&[data.len() as u64])
        .writer(BufWriter::new(File::create(path)?))
        .begin_nd()?;
    w.extend(data.iter().copied())?;
    w.finish()?;
    Ok(())
}

fn rosenbrock(x: &[f64], g: &mut [f64]) -> f64 {
    let mut f = 0.0;
    for i in 0..x.len() - 1 {
        let a = x[i + 1] - x[i] * x[i];
        let b = 1.0 - x[i];
        f += 100.0 * a * a + b * b;
        g[i] += -400.0 * a * x[i] - 2.0 * b;
        g[i + 1] += 200.0 * a;
    }
    f
}

/// Sum of squared gaps between consecutive sorted values except the largest gap, plus
/// `0.01 (x_i - (i mod 3))^2`: the pairing changes across kinks, as in a persistence energy.
fn sorted_gaps(x: &[f64], g: &mut [f64]) -> f64 {
    let n = x.len();
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&a, &b| x[a].total_cmp(&x[b]).then(a.cmp(&b)));
    let gaps: Vec<f64> = (0..n - 1).map(|k| x[idx[k + 1]] - x[idx[k]]).collect();
    let kmax = (0..n - 1).fold(0, |b, k| if gaps[k] > gaps[b] { k } else { b });
    let mut f = 0.0;
    for k in 0..n - 1 {
        if k != kmax {
            f += gaps[k] * gaps[k];
            g[idx[k + 1]] += 2.0 * gaps[k];
            g[idx[k]] -= 2.0 * gaps[k];
        }
    }
    for i in 0..n {
        let t = (i % 3) as f64;
        f += 0.01 * (x[i] - t).powi(2);
        g[i] += 0.02 * (x[i] - t);
    }
    f
}

/// Dot product in 8 partial sums (vectorisable), as numpy's BLAS does.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0_f64; 8];
    let (ac, bc) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f64 = ac
        .remainder()
        .iter()
        .zip(bc.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ac.zip(bc) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    acc.iter().sum::<f64>() + tail
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

fn run<F: FnMut(&[f64], &mut [f64]) -> f64 + Clone>(
    name: &str,
    f: F,
    x0: &[f64],
    opts: &LbfgsOptions,
    reps: usize,
    dir: &Path,
) -> Result<serde_json::Value, Box<dyn Error>> {
    let mut totals = Vec::new();
    let mut inside = Vec::new();
    let mut last = None;
    for _ in 0..reps {
        let mut t_obj = 0.0;
        let mut inner = f.clone();
        let t0 = Instant::now();
        let r = minimize(
            |x: &[f64], g: &mut [f64]| {
                let t = Instant::now();
                let e = inner(x, g);
                t_obj += t.elapsed().as_secs_f64();
                e
            },
            x0,
            opts,
        )?;
        totals.push(t0.elapsed().as_secs_f64());
        inside.push(t_obj);
        last = Some(r);
    }
    let r = last.ok_or("no repetition")?;
    write_npy(&dir.join(format!("{name}_ours.npy")), &r.x)?;
    let monotone = r.history.windows(2).all(|w| w[1].energy < w[0].energy);
    Ok(serde_json::json!({
        "problem": name,
        "n": x0.len(),
        "iterations": r.iterations,
        "evaluations": r.evaluations,
        "energy": r.energy,
        "gradient_norm": r.history.last().map(|h| h.gradient_norm),
        "stop": format!("{:?}", r.stop),
        "strictly_decreasing": monotone,
        "total_s": median(totals),
        "objective_s": median(inside),
    }))
}

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().collect();
    let dir = Path::new(args.get(1).ok_or("usage: bench_lbfgs DIR [REPETITIONS]")?);
    let reps: usize = args
        .get(2)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(5)
        .max(1);
    let o: serde_json::Value = serde_json::from_reader(File::open(dir.join("options.json"))?)?;
    let get = |k: &str| o[k].as_f64().ok_or(format!("options.json: missing {k}"));
    let opts = LbfgsOptions {
        memory: get("memory")? as usize,
        gradient_tolerance: get("gradient_tolerance")?,
        energy_tolerance: get("energy_tolerance")?,
        ..LbfgsOptions::default().with_max_iterations(get("max_iterations")? as usize)
    };

    let (_, rosen_x0) = read_npy(&dir.join("rosen_x0.npy"))?;
    let (shape, a) = read_npy(&dir.join("quad_a.npy"))?;
    let (_, b) = read_npy(&dir.join("quad_b.npy"))?;
    let (_, quad_x0) = read_npy(&dir.join("quad_x0.npy"))?;
    let (_, gaps_x0) = read_npy(&dir.join("gaps_x0.npy"))?;
    let n = b.len();
    if shape != [n as u64, n as u64] || quad_x0.len() != n {
        return Err("quad_a.npy must be n x n with n = len(quad_b) = len(quad_x0)".into());
    }
    let quad = |x: &[f64], g: &mut [f64]| {
        let mut f = 0.0;
        for i in 0..n {
            let row = &a[i * n..(i + 1) * n];
            let ax = dot(row, x);
            g[i] = ax + b[i];
            f += x[i] * (0.5 * ax + b[i]);
        }
        f
    };
    let strong = LbfgsOptions {
        line_search: LineSearchCondition::StrongWolfe,
        ..opts.clone()
    };
    let mut results = Vec::new();
    for (suffix, o) in [("", &opts), ("_strong", &strong)] {
        results.push(run(
            &format!("rosenbrock{suffix}"),
            rosenbrock,
            &rosen_x0,
            o,
            reps,
            dir,
        )?);
        results.push(run(
            &format!("quadratic{suffix}"),
            quad,
            &quad_x0,
            o,
            reps,
            dir,
        )?);
        results.push(run(
            &format!("sorted_gaps{suffix}"),
            sorted_gaps,
            &gaps_x0,
            o,
            reps,
            dir,
        )?);
    }
    println!("{}", serde_json::to_string(&results)?);
    Ok(())
}
