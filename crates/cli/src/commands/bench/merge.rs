//! `tofu bench merge DIR... -o OUT`: the shards of one benchmark (`tofu bench --shard I/N`, one
//! output folder each) merged into the outputs of the whole run. Its `summary.json` (timings
//! aside), `pairs.csv`, `curves.csv` and `records.csv` equal those of one unsharded run: the means
//! are computed from the same per-pair records in the same order by the same code.
//!
//! Every folder's `records.csv` must come from the same settings (the settings line of the
//! records), together they must cover every pair exactly once (a pair in two folders must have the
//! same records), and `OUT` may not be one of the shards' folders.

use super::summary::{print_summary, put_outputs, rows_from_records, Context, OUTPUTS};
use crate::error::CliError;
use crate::files::Outputs;
use clap::Args as ClapArgs;
use std::path::PathBuf;
use tofu_fmaps::eval::default_thresholds;
use tofu_formats::records::read_records;

/// Arguments of `tofu bench merge`.
#[derive(ClapArgs)]
pub struct Args {
    /// The output folders of the shards.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output folder of the merged run.
    #[arg(short, long)]
    output: PathBuf,
}

/// Merge the shards.
pub fn run(a: Args) -> Result<(), CliError> {
    let inputs: Vec<PathBuf> = a.dirs.iter().map(|d| d.join("records.csv")).collect();
    if a.output.exists() && !a.output.is_dir() {
        return Err(CliError::new(format!(
            "{}: exists and is not a folder (-o names the output folder)",
            a.output.display()
        )));
    }
    let mut files = Outputs::new();
    for i in &inputs {
        files.input(i);
    }
    files.create_dir(&a.output);
    for name in OUTPUTS {
        files.declare(&a.output.join(name))?;
    }
    let mut settings: Option<(String, &PathBuf)> = None;
    let mut all = Vec::new();
    let mut shards = Vec::new();
    for path in &inputs {
        let r = read_records(path)?;
        match &settings {
            None => settings = Some((r.settings.clone(), path)),
            Some((s, first)) if *s != r.settings => {
                return Err(CliError::new(format!(
                    "{}: made with other settings than {}; only shards of one benchmark merge",
                    path.display(),
                    first.display()
                )))
            }
            _ => {}
        }
        shards.push(r.shard.unwrap_or_else(|| "all".into()));
        all.extend(r.records);
    }
    let (settings, _) = settings.expect("at least one folder (clap requires it)");
    let parsed: serde_json::Value = serde_json::from_str(&settings)
        .map_err(|e| CliError::new(format!("{}: settings line: {e}", inputs[0].display())))?;
    let methods: Vec<String> = parsed["methods"]
        .as_array()
        .map(|m| {
            m.iter()
                .filter_map(|x| x.as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default();
    let total = parsed["pairs"].as_u64().unwrap_or(0) as usize;
    let rows = rows_from_records(&methods, all, "merge")?;
    if rows.len() != total || rows.iter().enumerate().any(|(i, r)| r.index() != i) {
        let have: std::collections::HashSet<usize> = rows.iter().map(|r| r.index()).collect();
        let missing: Vec<usize> = (0..total).filter(|i| !have.contains(i)).collect();
        return Err(CliError::new(format!(
            "the folders hold {} of the benchmark's {total} pairs (missing pairs {:?}{}): a shard \
             has not finished; run it again with --resume, then merge",
            rows.len(),
            &missing[..missing.len().min(5)],
            if missing.len() > 5 { ", ..." } else { "" }
        )));
    }
    let context = Context {
        methods: &methods,
        settings: &settings,
        shard: None,
        title: "tofu bench merge".into(),
        intro: format!(
            "{total} pairs merged from {} shard folders ({}), every method from the same initial \
             map; error at a vertex = geodesic distance to the ground truth / sqrt(area) on the \
             target, averaged over the ground-truth points of a pair, then over pairs.",
            a.dirs.len(),
            shards.join(", ")
        ),
        seconds: None,
        shapes: None,
        geodesics: parsed["geodesics"].as_str().unwrap_or("").to_string(),
    };
    let summary = put_outputs(
        &mut files,
        &a.output,
        &rows,
        &context,
        &default_thresholds(),
    )?;
    files.commit()?;
    println!("{total} pairs merged from {} folders", a.dirs.len());
    print_summary(&summary, &methods);
    println!("wrote {}/{{{}}}", a.output.display(), OUTPUTS.join(","));
    Ok(())
}
