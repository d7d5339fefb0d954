//! `tofu distance A.csv B.csv [--bottleneck | --wasserstein P] [--ground inf|Q] [--matching OUT.csv]`.

use crate::error::CliError;
use crate::files::{read_diagram_csv, write_atomic};
use clap::Args as ClapArgs;
use std::path::PathBuf;
use tofu_persistence::distance::{bottleneck, wasserstein, Matching};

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
    /// p-Wasserstein distance of this order p >= 1.
    #[arg(long, value_name = "P")]
    wasserstein: Option<f64>,
    /// Ground metric of the Wasserstein distance: `inf` or a number q >= 1 (default 2, as in the
    /// paper's Eq. 8; gudhi's `internal_p`).
    #[arg(long, default_value = "2")]
    ground: String,
    /// Write the optimal matching as CSV (index in A, index in B, cost; -1 is the diagonal).
    #[arg(long)]
    matching: Option<PathBuf>,
}

/// Compute and print the distance.
pub fn run(a: Args) -> Result<(), CliError> {
    let da = read_diagram_csv(&a.a)?;
    let db = read_diagram_csv(&a.b)?;
    let (distance, matching) = match a.wasserstein {
        None => {
            let r = bottleneck(&da, &db)?;
            (r.distance, r.matching)
        }
        Some(p) => {
            let q = match a.ground.as_str() {
                "inf" | "infinity" => f64::INFINITY,
                s => s.parse::<f64>().map_err(|_| {
                    CliError::new(format!("--ground must be 'inf' or a number, not '{s}'"))
                })?,
            };
            let r = wasserstein(&da, &db, p, q)?;
            (r.distance, r.matching)
        }
    };
    if let Some(path) = &a.matching {
        write_atomic(path, matching_csv(&matching).as_bytes())?;
    }
    println!("distance: {distance}");
    Ok(())
}

fn matching_csv(m: &Matching) -> String {
    let mut s = String::from("a,b,cost\n");
    let idx = |i: Option<usize>| i.map_or(-1, |v| v as i64);
    for p in &m.pairs {
        s.push_str(&format!("{},{},{}\n", idx(p.a), idx(p.b), p.cost));
    }
    s
}
