//! The per-pair records of a benchmark run (`OUT/records.csv`): what a shard hands to the merge,
//! and what an interrupted run resumes from.
//!
//! ```text
//! # tofu bench records 1
//! # settings {"methods":["init","zoomout"],"pairs":100,...}
//! # shard 0/4
//! index,source,target,category,method,mean_error,seconds,curve
//! 3,tr_reg_080,tr_reg_081,all,init,0.0351,2.03,0;0.01;...;1
//! ```
//!
//! One line per pair and method: the pair's 0-based position in the pairs file (after `--limit`),
//! its names and category, the method, the mean geodesic error over the pair's ground-truth points,
//! the seconds, and the pair's cumulative error curve at the run's thresholds (`;`-separated).
//! Numbers are written in Rust's shortest round-trip form and read back exactly, so that a summary
//! computed from records equals the one computed in the run, to the last digit. `settings` is an
//! opaque one-line description of everything the numbers depend on; runs merge or resume only when
//! it is equal. A last line without its newline (a job killed mid-write) is ignored.

use crate::error::{read_bytes, text};
use crate::FormatError;
use std::path::Path;

/// The first line of a records file.
pub const MAGIC: &str = "# tofu bench records 1";

/// The column header.
pub const COLUMNS: &str = "index,source,target,category,method,mean_error,seconds,curve";

/// One pair and method of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct PairRecord {
    /// The pair's 0-based position in the pairs file.
    pub index: usize,
    /// Source shape.
    pub source: String,
    /// Target shape.
    pub target: String,
    /// Category.
    pub category: String,
    /// Method name.
    pub method: String,
    /// Mean geodesic error of the pair.
    pub mean_error: f64,
    /// Seconds (the initial map's included).
    pub seconds: f64,
    /// Cumulative error curve at the run's thresholds.
    pub curve: Vec<f64>,
}

/// A records file: its settings, its shard (`I/N`, or `None` for a whole run) and its records.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Records {
    /// The run's settings line.
    pub settings: String,
    /// The shard, as `I/N`.
    pub shard: Option<String>,
    /// The records, in file order.
    pub records: Vec<PairRecord>,
}

/// The header of a records file.
pub fn header(settings: &str, shard: Option<&str>) -> String {
    format!(
        "{MAGIC}\n# settings {settings}\n# shard {}\n{COLUMNS}\n",
        shard.unwrap_or("all")
    )
}

/// One record's line (with its newline).
pub fn line(r: &PairRecord) -> String {
    let curve: Vec<String> = r.curve.iter().map(|v| v.to_string()).collect();
    format!(
        "{},{},{},{},{},{},{},{}\n",
        r.index,
        r.source,
        r.target,
        r.category,
        r.method,
        r.mean_error,
        r.seconds,
        curve.join(";")
    )
}

/// Read a records file.
///
/// # Errors
/// [`FormatError::Io`] if it cannot be read; [`FormatError::Parse`] naming the line of a wrong
/// header or a malformed record.
pub fn read_records(path: &Path) -> Result<Records, FormatError> {
    parse_records(&read_bytes(path)?, path)
}

/// [`read_records`] on bytes; `name` is the file named in errors.
///
/// # Errors
/// As [`read_records`].
pub fn parse_records(bytes: &[u8], name: &Path) -> Result<Records, FormatError> {
    let text = text(bytes, name)?;
    // A last line without its newline was cut by an interruption: ignore it.
    let complete = match text.rfind('\n') {
        Some(i) => &text[..=i],
        None => "",
    };
    let mut lines = complete.lines().enumerate();
    let mut want = |prefix: &str| -> Result<String, FormatError> {
        match lines.next() {
            Some((_, l)) if l.starts_with(prefix) => Ok(l[prefix.len()..].to_string()),
            Some((i, _)) => Err(FormatError::parse(
                name,
                Some(i + 1),
                format!("expected '{prefix}...' (a tofu bench records file)"),
            )),
            None => Err(FormatError::parse(
                name,
                None,
                "truncated: not a tofu bench records file",
            )),
        }
    };
    want(MAGIC)?;
    let settings = want("# settings ")?;
    let shard = want("# shard ")?;
    want(COLUMNS)?;
    let mut records = Vec::new();
    for (i, l) in lines {
        let at = |m: String| FormatError::parse(name, Some(i + 1), m);
        let cells: Vec<&str> = l.split(',').collect();
        if cells.len() != 8 {
            return Err(at(format!("expected 8 fields, found {}", cells.len())));
        }
        let num = |c: &str, what: &str| -> Result<f64, FormatError> {
            c.parse::<f64>()
                .map_err(|_| at(format!("{what} '{c}' is not a number")))
        };
        let curve = if cells[7].is_empty() {
            Vec::new()
        } else {
            cells[7]
                .split(';')
                .map(|c| num(c, "curve value"))
                .collect::<Result<_, _>>()?
        };
        records.push(PairRecord {
            index: cells[0]
                .parse()
                .map_err(|_| at(format!("index '{}' is not a pair index", cells[0])))?,
            source: cells[1].to_string(),
            target: cells[2].to_string(),
            category: cells[3].to_string(),
            method: cells[4].to_string(),
            mean_error: num(cells[5], "mean error")?,
            seconds: num(cells[6], "seconds")?,
            curve,
        });
    }
    Ok(Records {
        settings,
        shard: (shard != "all").then_some(shard),
        records,
    })
}
