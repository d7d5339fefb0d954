//! The outputs of a benchmark — `summary.json`, `curves.csv`, `pairs.csv`, `records.csv`,
//! `curves.png`, `report.html` — computed from per-pair records, by the same code for one run and
//! for a merge of shards, so that both give the same numbers to the last digit.
//!
//! A method's mean error is the mean over pairs (in the pairs file's order) of the per-pair mean
//! error; its curve the mean over pairs of the per-pair cumulative curves; by category likewise.

use crate::error::CliError;
use crate::files::Outputs;
use std::collections::BTreeMap;
use std::path::Path;
use tofu_formats::records::{header, line, PairRecord};

/// The files a benchmark writes into its output folder.
pub const OUTPUTS: [&str; 6] = [
    "summary.json",
    "curves.csv",
    "pairs.csv",
    "records.csv",
    "curves.png",
    "report.html",
];

/// One pair's results: per method (in the run's order) its record.
#[derive(Debug, Clone)]
pub struct Row {
    /// The pair's records, one per method.
    pub records: Vec<PairRecord>,
}

impl Row {
    /// The pair's position in the pairs file.
    pub fn index(&self) -> usize {
        self.records[0].index
    }
}

/// Group records into rows: every pair must have exactly one record per method of `methods`.
/// Rows are sorted by pair index.
pub fn rows_from_records(
    methods: &[String],
    records: Vec<PairRecord>,
    what: &str,
) -> Result<Vec<Row>, CliError> {
    let mut by_pair: BTreeMap<usize, Vec<Option<PairRecord>>> = BTreeMap::new();
    for r in records {
        let m = methods.iter().position(|m| *m == r.method).ok_or_else(|| {
            CliError::new(format!(
                "{what}: pair {} has a record of method '{}', which the run does not list",
                r.index, r.method
            ))
        })?;
        let slot = &mut by_pair
            .entry(r.index)
            .or_insert_with(|| vec![None; methods.len()])[m];
        match slot {
            Some(old) if *old != r => {
                return Err(CliError::new(format!(
                    "{what}: pair {} ({} -> {}), method {}: two different records",
                    r.index, r.source, r.target, r.method
                )))
            }
            _ => *slot = Some(r),
        }
    }
    let mut rows = Vec::with_capacity(by_pair.len());
    for (index, slots) in by_pair {
        if slots.iter().any(Option::is_none) {
            // A pair cut between two methods' lines: not complete, run again.
            continue;
        }
        let records: Vec<PairRecord> = slots.into_iter().flatten().collect();
        debug_assert!(records.iter().all(|r| r.index == index));
        rows.push(Row { records });
    }
    Ok(rows)
}

/// What the report says about the run besides the numbers.
pub struct Context<'a> {
    /// The methods, in order.
    pub methods: &'a [String],
    /// The settings line of the records.
    pub settings: &'a str,
    /// The shard, `I/N`, if the run is one.
    pub shard: Option<String>,
    /// The intro of the report: what was benchmarked.
    pub intro: String,
    /// The report's title.
    pub title: String,
    /// Wall seconds of the run (`None` for a merge).
    pub seconds: Option<f64>,
    /// Shapes prepared, and the mean basis seconds per shape (`None` for a merge).
    pub shapes: Option<(usize, f64)>,
    /// `exact` or `heat`.
    pub geodesics: String,
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// Stage every output of [`OUTPUTS`] into `files`, under `out`; returns the summary.
pub fn put_outputs(
    files: &mut Outputs,
    out: &Path,
    rows: &[Row],
    ctx: &Context<'_>,
    thresholds: &[f64],
) -> Result<serde_json::Value, CliError> {
    let mut summary_methods = serde_json::Map::new();
    let mut curves: Vec<Vec<f64>> = Vec::new();
    let mut pairs_csv = String::from("source,target,category,method,mean_error,seconds\n");
    for (mi, name) in ctx.methods.iter().enumerate() {
        let recs: Vec<&PairRecord> = rows.iter().map(|r| &r.records[mi]).collect();
        let per_pair: Vec<f64> = recs.iter().map(|r| r.mean_error).collect();
        let mut by_cat: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
        for r in &recs {
            by_cat
                .entry(r.category.as_str())
                .or_default()
                .push(r.mean_error);
        }
        let secs: Vec<f64> = recs.iter().map(|r| r.seconds).collect();
        let mut curve = vec![0.0; thresholds.len()];
        for r in &recs {
            for (c, v) in curve.iter_mut().zip(&r.curve) {
                *c += v / recs.len() as f64;
            }
        }
        curves.push(curve);
        let cats: serde_json::Map<String, serde_json::Value> = by_cat
            .iter()
            .map(|(c, v)| (c.to_string(), serde_json::json!(mean(v))))
            .collect();
        summary_methods.insert(
            name.to_string(),
            serde_json::json!({
                "mean_error": mean(&per_pair),
                "by_category": cats,
                "seconds_per_pair": mean(&secs),
            }),
        );
        for r in &recs {
            pairs_csv.push_str(&format!(
                "{},{},{},{name},{},{}\n",
                r.source, r.target, r.category, r.mean_error, r.seconds
            ));
        }
    }
    let mut summary = serde_json::json!({
        "pairs": rows.len(),
        "seconds": ctx.seconds,
        "shapes": ctx.shapes.map(|s| s.0),
        "basis_seconds_per_shape": ctx.shapes.map(|s| s.1),
        "geodesics": ctx.geodesics,
        "methods": summary_methods,
    });
    if let Some(s) = &ctx.shard {
        summary["shard"] = serde_json::json!(s);
    }
    let mut curves_csv = format!("threshold,{}\n", ctx.methods.join(","));
    for (i, t) in thresholds.iter().enumerate() {
        let row: Vec<String> = curves.iter().map(|c| c[i].to_string()).collect();
        curves_csv.push_str(&format!("{t},{}\n", row.join(",")));
    }
    let mut records = header(ctx.settings, ctx.shard.as_deref());
    for r in rows.iter().flat_map(|r| &r.records) {
        records.push_str(&line(r));
    }
    files.put(
        &out.join("summary.json"),
        (serde_json::to_string_pretty(&summary)? + "\n").into_bytes(),
    )?;
    files.put(&out.join("curves.csv"), curves_csv.into_bytes())?;
    files.put(&out.join("pairs.csv"), pairs_csv.into_bytes())?;
    files.put(&out.join("records.csv"), records.into_bytes())?;
    put_pictures(files, out, rows, ctx, thresholds, &curves, &summary)?;
    Ok(summary)
}

/// `OUT/curves.png` (the mean cumulative error curve of every method) and `OUT/report.html` (the
/// summary table by category, the curves, the command line), self-contained.
fn put_pictures(
    files: &mut Outputs,
    out: &Path,
    rows: &[Row],
    ctx: &Context<'_>,
    thresholds: &[f64],
    curves: &[Vec<f64>],
    summary: &serde_json::Value,
) -> Result<(), CliError> {
    use tofu_render::plot::{CurveSeries, ErrorCurvePlot};
    use tofu_render::{Report, Section};
    let plot = ErrorCurvePlot::new(
        ctx.methods
            .iter()
            .zip(curves)
            .map(|(m, c)| CurveSeries::new(m.as_str(), thresholds.to_vec(), c.clone()))
            .collect(),
    )
    .with_title(format!("cumulative geodesic error, {} pairs", rows.len()));
    let image = plot.to_image()?;
    files.put(&out.join("curves.png"), image.to_png()?)?;
    let mut categories: Vec<&str> = rows
        .iter()
        .map(|r| r.records[0].category.as_str())
        .collect();
    categories.sort();
    categories.dedup();
    let mut header = vec!["method".to_string(), "mean error".to_string()];
    header.extend(categories.iter().map(|c| c.replace('_', " ")));
    header.push("s / pair".into());
    let table = ctx
        .methods
        .iter()
        .map(|m| {
            let v = &summary["methods"][m];
            let num = |x: &serde_json::Value| x.as_f64().map_or("-".into(), |e| format!("{e:.4}"));
            let mut row = vec![m.to_string(), num(&v["mean_error"])];
            row.extend(categories.iter().map(|c| num(&v["by_category"][c])));
            row.push(
                v["seconds_per_pair"]
                    .as_f64()
                    .map_or("-".into(), |s| format!("{s:.2}")),
            );
            row
        })
        .collect();
    let command: Vec<String> = std::env::args().collect();
    let seconds = ctx.seconds.map_or("-".into(), |s| format!("{s:.1}"));
    let report = Report::new(ctx.title.clone())
        .intro(ctx.intro.clone())
        .section(
            Section::new(
                "Mean geodesic error",
                "By method and category of pair (seconds per pair include the initial map).",
            )
            .table(header, table),
        )
        .section(
            Section::new(
                "Cumulative error curves",
                "Fraction of points whose error is below each threshold, mean over pairs.",
            )
            .image("cumulative error curves", &image)?,
        )
        .section(
            Section::new("Run", "How this report was made.").key_values([
                ("command", command.join(" ")),
                ("pairs", rows.len().to_string()),
                ("seconds", seconds),
            ]),
        )
        .to_html();
    files.put(&out.join("report.html"), report.into_bytes())?;
    Ok(())
}

/// Print the summary table.
pub fn print_summary(summary: &serde_json::Value, methods: &[String]) {
    println!("{:<12} {:>10} {:>12}", "method", "mean error", "s / pair");
    for name in methods {
        let m = &summary["methods"][name];
        println!(
            "{:<12} {:>10.4} {:>12.3}",
            name,
            m["mean_error"].as_f64().unwrap_or(f64::NAN),
            m["seconds_per_pair"].as_f64().unwrap_or(f64::NAN)
        );
    }
}
