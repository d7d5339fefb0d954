//! `tofu distance A.csv B.csv [--bottleneck | --wasserstein P] [--ground inf|Q] [--matching OUT.csv]`.

use crate::error::CliError;
use crate::files::outputs;
use clap::Args as ClapArgs;
use std::path::{Path, PathBuf};
use tofu_formats::diagram::{read_diagram_csv, DiagramFile};
use tofu_persistence::distance::{
    bottleneck, bottleneck_lq, validate_diagram, wasserstein, Matching,
};
use tofu_persistence::PersistenceError;

/// Arguments of `tofu distance`.
#[derive(ClapArgs)]
pub struct Args {
    /// First diagram (CSV with birth,death columns, as `tofu persistence` writes).
    a: PathBuf,
    /// Second diagram.
    b: PathBuf,
    /// Bottleneck distance (L-infinity ground metric; the default).
    #[arg(long, conflicts_with = "wasserstein")]
    bottleneck: bool,
    /// p-Wasserstein distance of this order: a number P >= 1 (any size: computed without
    /// overflow), or `inf` for the bottleneck distance in the --ground metric (the limit P -> inf).
    #[arg(long, value_name = "P", allow_hyphen_values = true)]
    wasserstein: Option<String>,
    /// Ground metric of the Wasserstein distance: `inf` or a number Q >= 1 (default 2, as in the
    /// paper's Eq. 8; gudhi's `internal_p`).
    #[arg(
        long,
        value_name = "Q",
        default_value = "2",
        allow_hyphen_values = true
    )]
    ground: String,
    /// Write the optimal matching as CSV (index in A, index in B, cost; -1 is the diagonal). Not
    /// written if the distance fails; refused if it is one of the diagrams.
    #[arg(long)]
    matching: Option<PathBuf>,
}

/// `--OPTION`'s value, the exponent `what`: `inf` (or `infinity`) or a number `>= 1`; NaN
/// refused. A usage error naming the option otherwise.
fn exponent(option: &str, what: &str, s: &str) -> Result<f64, CliError> {
    let bad = |why: String| CliError::usage(format!("--{option}: {why}"));
    let v: f64 = match s.trim() {
        "inf" | "infinity" => f64::INFINITY,
        t => t
            .parse()
            .map_err(|_| bad(format!("{what} must be a number or 'inf', not '{s}'")))?,
    };
    if v.is_nan() {
        return Err(bad(format!(
            "{what} must be a number >= 1 or 'inf', not NaN"
        )));
    }
    if v < 1.0 {
        return Err(bad(format!(
            "{what} must be at least 1 (or 'inf'), got {s}"
        )));
    }
    Ok(v)
}

/// Compute and print the distance.
pub fn run(a: Args) -> Result<(), CliError> {
    let order = a
        .wasserstein
        .as_deref()
        .map(|s| exponent("wasserstein", "the order P", s))
        .transpose()?;
    let ground = exponent("ground", "the ground exponent Q", &a.ground)?;
    // The matching is declared before any work: refused if it is one of the diagrams (the same
    // file through any path or link), written only once the distance is known.
    let mut out = outputs([a.a.as_path(), a.b.as_path()], a.matching.as_deref())?;
    let da = read_diagram_csv(&a.a)?;
    let db = read_diagram_csv(&a.b)?;
    check_points(&a.a, &da)?;
    check_points(&a.b, &db)?;
    let (pa, pb) = (&da.points, &db.points);
    let result = match order {
        None => bottleneck(pa, pb).map(|r| (r.distance, r.matching)),
        Some(p) if p == f64::INFINITY => {
            bottleneck_lq(pa, pb, ground).map(|r| (r.distance, r.matching))
        }
        Some(p) => wasserstein(pa, pb, p, ground).map(|r| (r.distance, r.matching)),
    };
    let (distance, matching) = result.map_err(|e| match e {
        // The order and the ground are checked above and the points by check_points: what is
        // left is a distance beyond the range of f64.
        PersistenceError::InvalidArgument(m) => {
            CliError::new(format!("{} and {}: {m}", a.a.display(), a.b.display()))
        }
        e => CliError::from(e),
    })?;
    if let Some(path) = &a.matching {
        out.put(path, matching_csv(&matching).into_bytes())?;
    }
    out.commit()?;
    println!("distance: {}", number(distance));
    Ok(())
}

/// The diagram's points are ones the distances accept, else an error naming the file, the line
/// and the point.
fn check_points(path: &Path, d: &DiagramFile) -> Result<(), CliError> {
    match validate_diagram(&d.points) {
        Ok(()) => Ok(()),
        Err(PersistenceError::InvalidPoint {
            index,
            birth,
            death,
        }) => {
            let why = if birth.is_nan() || death.is_nan() {
                "has a NaN coordinate"
            } else {
                "has an infinite birth (only a death may be infinite, for an essential class)"
            };
            let line = d
                .lines
                .get(index)
                .map_or(String::new(), |l| format!("line {l}: "));
            Err(CliError::new(format!(
                "{}: {line}point ({birth}, {death}) {why}",
                path.display()
            )))
        }
        Err(e) => Err(CliError::new(format!("{}: {e}", path.display()))),
    }
}

fn matching_csv(m: &Matching) -> String {
    let mut s = String::from("a,b,cost\n");
    let idx = |i: Option<usize>| i.map_or(-1, |v| v as i64);
    for p in &m.pairs {
        s.push_str(&format!("{},{},{}\n", idx(p.a), idx(p.b), number(p.cost)));
    }
    s
}

/// A number as printed: Rust's shortest round-trip form, in scientific notation outside
/// `[1e-5, 1e16)` (`1e308` rather than 309 digits).
fn number(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}
