//! `tofu bench --data DIR --pairs FILE [--gt identity|vts] [--methods init,icp,zoomout] [--landmarks N]
//! [--jobs N] -o OUT`: map every pair of a benchmark with several methods and evaluate them.
//!
//! Every shape's basis is computed once however many pairs use it, and every target's heat-method
//! factorisation once. Per pair, the initial map (descriptors + Nogneng-Ovsjanikov solve) is computed
//! once and handed to every method; the geodesic errors of all methods are evaluated together, so each
//! needed distance field on the target is computed once per pair. Pairs run in parallel on `--jobs`
//! threads; results do not depend on the thread count.
//!
//! Ground truth: `identity` (vertex i of SOURCE corresponds to vertex i of TARGET; every vertex is
//! evaluated), or `vts` (`DIR/corres/NAME.vts`, 1-based, one line per sample point k: the sample's
//! vertex on that shape; point k of SOURCE corresponds to point k of TARGET and the error is evaluated
//! at every sample point).
//!
//! Landmarks are points of the ground truth: the first is the template vertex `--landmark-template`
//! (4661, the front of the right leg below the knee, as in the paper's 7.4) — for `vts` ground truth
//! the sample k with `DIR/corres/sampleID.vts[k] = 4661 + 1`, which only a dataset with a template
//! (FAUST_5k) has — or the ground-truth point `--landmark-point K` (line `K + 1` of every `.vts`,
//! any dataset: TOSCA, SHREC), and further ones are chosen by farthest-point sampling (Euclidean,
//! on the SOURCE) among the ground-truth points. `--landmark-file FILE` gives them per shape
//! instead: lines `NAME V1 [V2 ...]`, 0-based vertices of that shape, the same number on every line,
//! the `i`-th landmarks of two shapes corresponding.
//!
//! Means are over pairs of the per-pair mean error (all pairs have the same number of evaluated
//! points on FAUST); `seconds_per_pair` of a method includes the initial map it starts from.

mod journal;
pub mod merge;
mod summary;

use crate::error::CliError;
use crate::files::Outputs;
use crate::matching_args::MatchingArgs;
use crate::method_spec::method_by_name;
use clap::Args as ClapArgs;
use indicatif::{ProgressBar, ProgressStyle};
use journal::{resumed_rows, Journal, JOURNAL};
use rayon::prelude::*;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;
use summary::{print_summary, put_outputs, Context, Row, OUTPUTS};
use tofu_fmaps::eval::{cumulative_curve, default_thresholds};
use tofu_formats::dataset::{check_landmarks, read_landmark_file, read_pairs, read_vts, PairSpec};
use tofu_formats::records::{header, PairRecord};
use tofu_geometry::descriptors::MAX_SIGNATURE_VALUES;
use tofu_pipeline::cache::{fnv1a, BasisCache, FNV_OFFSET};
use tofu_pipeline::evaluate::batched_errors;
use tofu_pipeline::shard::{assign_shards, Shard};
use tofu_pipeline::{initial_map, Geodesics, Landmarks, Method, PipelineOptions, PreparedShape};

/// `tofu bench` runs a benchmark; `tofu bench merge` merges the outputs of its shards.
#[derive(ClapArgs)]
pub struct Command {
    /// `merge DIR... -o OUT`.
    #[command(subcommand)]
    merge: Option<Sub>,
    /// The benchmark's arguments.
    #[command(flatten)]
    run: Args,
}

/// The subcommands of `tofu bench`.
#[derive(clap::Subcommand)]
enum Sub {
    /// Merge the output folders of the shards of one benchmark (`--shard I/N`) into the output
    /// of the whole run: the same per-pair errors and means as one unsharded run.
    Merge(merge::Args),
}

/// Run the benchmark, or merge shards.
pub fn run_command(c: Command) -> Result<(), CliError> {
    match c.merge {
        Some(Sub::Merge(m)) => merge::run(m),
        None => run(c.run),
    }
}

/// Arguments of `tofu bench`.
#[derive(ClapArgs)]
pub struct Args {
    /// Directory of the meshes (NAME.ply, NAME.off or NAME.obj).
    #[arg(long, required = true)]
    data: Option<PathBuf>,
    /// Pairs file: `SOURCE TARGET [CATEGORY]` per line, `#` starts a comment.
    #[arg(long, required = true)]
    pairs: Option<PathBuf>,
    /// Ground truth: identity or vts (DIR/corres/NAME.vts, 1-based).
    #[arg(long, default_value = "identity")]
    gt: String,
    /// Comma-separated methods: init, icp, zoomout, topo, proj, topo+zoomout, proj+zoomout (topo
    /// methods take settings after colons, e.g. topo:seed=2:rounds=10; see `tofu match --help`).
    #[arg(long, default_value = "init,icp,zoomout")]
    methods: String,
    /// Number of ground-truth landmarks (0 for none), or `auto` for the tips of both shapes (the
    /// most persistent maxima of their HKS, matched without the ground truth).
    #[arg(long, default_value = "1", value_parser = parse_landmark_count)]
    landmarks: LandmarkCount,
    /// The template vertex of the first landmark (for `--gt vts`, found in corres/sampleID.vts).
    #[arg(long, default_value_t = 4661)]
    landmark_template: usize,
    /// The first landmark as an index into the ground-truth points (for `--gt vts`, line K + 1 of
    /// every .vts file) instead of a template vertex: datasets without a template.
    #[arg(long, conflicts_with = "landmark_template")]
    landmark_point: Option<usize>,
    /// Landmarks per shape: lines `NAME V1 [V2 ...]` (0-based vertices, the same number on every
    /// line, corresponding in order); replaces --landmarks, --landmark-template and --landmark-point.
    #[arg(long, conflicts_with_all = ["landmark_template", "landmark_point"])]
    landmark_file: Option<PathBuf>,
    /// Number of pairs mapped at once (default and at most: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Map size, descriptor protocol and solve weights.
    #[command(flatten)]
    matching: MatchingArgs,
    /// Geodesic distances of the evaluation: exact (polyhedral, the protocol's) or heat.
    #[arg(long, default_value = "exact")]
    geodesics: Geodesics,
    /// Use only the first N pairs of the file.
    #[arg(long)]
    limit: Option<usize>,
    /// Run only shard I of N (0-based, as SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX): a
    /// deterministic split of the pairs, balanced by shape; merge the shards' folders with
    /// `tofu bench merge`.
    #[arg(long, value_name = "I/N")]
    shard: Option<Shard>,
    /// Keep the pairs an interrupted run with the same settings left in OUT (its journal of
    /// records) and run only the others.
    #[arg(long)]
    resume: bool,
    /// Keep every shape's basis in DIR, keyed by the mesh's content and the settings, and reuse it
    /// (shards and reruns that share shapes compute each basis once).
    #[arg(long, value_name = "DIR")]
    cache: Option<PathBuf>,
    /// Output directory: summary.json, curves.csv, pairs.csv, records.csv, curves.png,
    /// report.html.
    #[arg(short, long, required = true)]
    output: Option<PathBuf>,
}

impl Args {
    /// `--data` (clap requires it unless `merge` is given).
    fn data(&self) -> &Path {
        self.data.as_deref().expect("clap requires --data")
    }
    /// `--pairs`.
    fn pairs(&self) -> &Path {
        self.pairs.as_deref().expect("clap requires --pairs")
    }
    /// `-o`.
    fn output(&self) -> &Path {
        self.output.as_deref().expect("clap requires --output")
    }
}

/// `--landmarks`: a number of ground-truth landmarks, or the tips.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LandmarkCount {
    /// This many landmarks from the ground truth (0: none).
    Count(usize),
    /// The tips of both shapes ([`tofu_pipeline::Landmarks::Tips`]).
    Auto,
}

fn parse_landmark_count(s: &str) -> Result<LandmarkCount, String> {
    match s {
        "auto" => Ok(LandmarkCount::Auto),
        n => n
            .parse()
            .map(LandmarkCount::Count)
            .map_err(|_| format!("'{n}' is neither a number of landmarks nor 'auto'")),
    }
}

fn mesh_path(dir: &Path, name: &str) -> Result<PathBuf, CliError> {
    for ext in ["ply", "off", "obj"] {
        let p = dir.join(format!("{name}.{ext}"));
        if p.exists() {
            return Ok(p);
        }
    }
    Err(CliError::new(format!(
        "{}: no mesh named {name} (.ply, .off or .obj)",
        dir.display()
    )))
}

/// Ground-truth points of a shape: the vertex of each point of the ground truth.
fn gt_points(args: &Args, shape: &PreparedShape) -> Result<Vec<usize>, CliError> {
    match args.gt.as_str() {
        "identity" => Ok((0..shape.mesh.n_vertices()).collect()),
        "vts" => Ok(read_vts(
            &args
                .data()
                .join("corres")
                .join(format!("{}.vts", shape.name)),
            shape.mesh.n_vertices(),
        )?),
        g => Err(CliError::usage(format!(
            "--gt must be identity or vts, not '{g}'"
        ))),
    }
}

/// The ground-truth index of the first landmark: `--landmark-point`, or the template vertex itself
/// for identity ground truth, the sample k with `corres/sampleID.vts[k] = template + 1` for `vts`.
/// Read once per run.
fn first_landmark(args: &Args) -> Result<usize, CliError> {
    if let Some(k) = args.landmark_point {
        return Ok(k);
    }
    match args.gt.as_str() {
        "vts" => {
            let path = args.data().join("corres").join("sampleID.vts");
            if !path.exists() {
                return Err(CliError::new(format!(
                    "{}: not found, so the template vertex {} cannot be placed; give \
                     --landmark-point K (an index into the .vts points), --landmark-file FILE \
                     or --landmarks 0",
                    path.display(),
                    args.landmark_template
                )));
            }
            let ids = read_vts(&path, usize::MAX - 1)?;
            ids.iter()
                .position(|&v| v == args.landmark_template)
                .ok_or_else(|| {
                    CliError::new(format!(
                        "template vertex {} is not among the samples of corres/sampleID.vts",
                        args.landmark_template
                    ))
                })
        }
        _ => Ok(args.landmark_template),
    }
}

/// Every shape of the run has landmarks in `file`, each a vertex of its mesh.
fn check_landmark_file(
    path: &Path,
    file: &HashMap<String, Vec<usize>>,
    shapes: &HashMap<String, PreparedShape>,
) -> Result<(), CliError> {
    let mut names: Vec<&String> = shapes.keys().collect();
    names.sort();
    for name in names {
        check_landmarks(path, file, name, shapes[name].mesh.n_vertices())?;
    }
    Ok(())
}

/// Indices (into the ground-truth points) of the landmarks: `first`, then farthest points.
fn landmark_indices(
    args: &Args,
    options: &PipelineOptions,
    first: usize,
    source: &PreparedShape,
    points: &[usize],
) -> Result<Vec<usize>, CliError> {
    let count = match args.landmarks {
        LandmarkCount::Count(0) | LandmarkCount::Auto => return Ok(Vec::new()),
        LandmarkCount::Count(c) => c,
    };
    if first >= points.len() {
        return Err(CliError::new(match args.landmark_point {
            Some(k) => format!(
                "--landmark-point {k}: the ground truth of {} has {} points",
                source.name,
                points.len()
            ),
            None => format!(
                "landmark template {} is not a ground-truth point ({} points)",
                args.landmark_template,
                points.len()
            ),
        }));
    }
    if count > points.len() {
        return Err(CliError::usage(format!(
            "--landmarks {count}: more than the {} ground-truth points of {}",
            points.len(),
            source.name
        )));
    }
    // Each landmark adds a block of wave-kernel-map columns on every vertex.
    let columns = (count + 1).saturating_mul(options.descriptors.columns_per_block());
    let values = columns.saturating_mul(source.mesh.n_vertices());
    if values > MAX_SIGNATURE_VALUES {
        return Err(CliError::usage(format!(
            "--landmarks {count}: the descriptors of {} would hold {values} values, more than \
             {MAX_SIGNATURE_VALUES}",
            source.name
        )));
    }
    let x = source.mesh.vertices();
    let mut chosen = vec![first];
    let d2 = |a: usize, b: usize| {
        let (p, q) = (x[points[a]], x[points[b]]);
        (0..3).map(|i| (p[i] - q[i]).powi(2)).sum::<f64>()
    };
    let mut nearest: Vec<f64> = (0..points.len()).map(|i| d2(i, first)).collect();
    while chosen.len() < count.min(points.len()) {
        let (best, _) =
            nearest
                .iter()
                .enumerate()
                .fold((0, -1.0), |b, (i, &d)| if d > b.1 { (i, d) } else { b });
        chosen.push(best);
        for (i, n) in nearest.iter_mut().enumerate() {
            *n = n.min(d2(i, best));
        }
    }
    Ok(chosen)
}

struct PairResult {
    errors: Vec<Vec<f64>>,
    seconds: Vec<f64>,
}

/// What every pair of a run shares, prepared once.
struct Prepared<'a> {
    args: &'a Args,
    /// Ground-truth index of the first landmark.
    first: usize,
    shapes: HashMap<String, PreparedShape>,
    gt: HashMap<String, Vec<usize>>,
    methods: &'a [Box<dyn Method>],
    options: &'a tofu_pipeline::PipelineOptions,
    /// `--landmark-file`'s landmarks per shape.
    landmark_file: Option<HashMap<String, Vec<usize>>>,
}

fn run_pair(ctx: &Prepared<'_>, spec: &PairSpec) -> Result<PairResult, CliError> {
    let Prepared {
        args,
        first,
        shapes,
        gt,
        methods,
        options,
        landmark_file,
    } = ctx;
    let first = *first;
    let context = |e: &dyn std::fmt::Display| {
        CliError::new(format!("pair {} -> {}: {e}", spec.source, spec.target))
    };
    let source = &shapes[&spec.source];
    let target = &shapes[&spec.target];
    let (ps, pt) = (&gt[&spec.source], &gt[&spec.target]);
    if ps.len() != pt.len() {
        return Err(context(&format!(
            "the ground truth has {} points on the source and {} on the target",
            ps.len(),
            pt.len()
        )));
    }
    let (l_target, l_source) = match landmark_file {
        Some(file) => (file[&spec.target].clone(), file[&spec.source].clone()),
        None => {
            let lm = landmark_indices(args, options, first, source, ps)
                .map_err(|e| e.within(&format!("pair {} -> {}", spec.source, spec.target)))?;
            (
                lm.iter().map(|&i| pt[i]).collect(),
                lm.iter().map(|&i| ps[i]).collect(),
            )
        }
    };
    // Shape 1 = TARGET, shape 2 = SOURCE: p2p_21 maps source vertices to target vertices.
    let landmarks = if args.landmarks == LandmarkCount::Auto && landmark_file.is_none() {
        Landmarks::Tips
    } else {
        Landmarks::Given(&l_target, &l_source)
    };
    let pair = initial_map(target, source, landmarks, options).map_err(|e| context(&e))?;
    let mut seconds = Vec::new();
    let mut maps = Vec::with_capacity(methods.len());
    for m in methods.iter() {
        let t = Instant::now();
        let out = m.run(&pair).map_err(|e| context(&e))?;
        seconds.push(pair.init_seconds + t.elapsed().as_secs_f64());
        maps.push(out.p2p_21);
    }
    let maps: Vec<&[usize]> = maps.iter().map(Vec::as_slice).collect();
    let errors = batched_errors(target, args.geodesics, ps, pt, &maps).map_err(|e| context(&e))?;
    Ok(PairResult { errors, seconds })
}

/// A pair's row of records from its results.
fn row_of(
    index: usize,
    spec: &PairSpec,
    methods: &[String],
    r: &PairResult,
    thresholds: &[f64],
) -> Row {
    let records = methods
        .iter()
        .enumerate()
        .map(|(mi, m)| PairRecord {
            index,
            source: spec.source.clone(),
            target: spec.target.clone(),
            category: spec.category.clone(),
            method: m.clone(),
            mean_error: mean(&r.errors[mi]),
            seconds: r.seconds[mi],
            curve: cumulative_curve(&r.errors[mi], thresholds),
        })
        .collect();
    Row { records }
}

/// Everything a run's numbers depend on, as one line of JSON: shards merge, and runs resume, only
/// when it is equal. Paths are left out (shards on other machines see other paths); the files'
/// contents are in, by hash.
fn settings_line(
    args: &Args,
    options: &PipelineOptions,
    methods: &[String],
    pairs: usize,
    thresholds: &[f64],
) -> Result<String, CliError> {
    let hash = |p: &Path| -> Result<String, CliError> {
        let bytes = std::fs::read(p).map_err(|e| CliError::new(format!("{}: {e}", p.display())))?;
        Ok(format!("{:016x}", fnv1a(FNV_OFFSET, &bytes)))
    };
    let landmarks = match args.landmarks {
        LandmarkCount::Auto => "auto".to_string(),
        LandmarkCount::Count(c) => c.to_string(),
    };
    let line = serde_json::json!({
        "pairs": pairs,
        "pairs_file": hash(args.pairs())?,
        "methods": methods,
        "gt": args.gt,
        "landmarks": landmarks,
        "landmark_template": args.landmark_template,
        "landmark_point": args.landmark_point,
        "landmark_file": args.landmark_file.as_deref().map(hash).transpose()?,
        "geodesics": format!("{:?}", args.geodesics).to_lowercase(),
        "options": format!("{options:?}"),
        "thresholds": thresholds.len(),
    });
    Ok(serde_json::to_string(&line)?)
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// Run the benchmark.
pub fn run(args: Args) -> Result<(), CliError> {
    let start = Instant::now();
    let listed: Vec<&str> = args.methods.split(',').map(str::trim).collect();
    // One row per pair and method, one summary entry per method: a method listed twice would give
    // two rows and one entry.
    if let Some(m) = listed
        .iter()
        .enumerate()
        .find_map(|(i, m)| listed[..i].contains(m).then_some(m))
    {
        return Err(CliError::usage(format!("--methods: '{m}' is listed twice")));
    }
    let methods: Vec<Box<dyn Method>> = listed
        .iter()
        .map(|m| method_by_name(m))
        .collect::<Result<_, _>>()?;
    // More workers than cores only oversubscribes them (each pair's solves are parallel too).
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = match args.jobs {
        Some(0) => return Err(CliError::usage("--jobs must be at least 1")),
        Some(j) if j > cores => {
            eprintln!("note: --jobs {j} is more than the {cores} cores here; using {cores}");
            cores
        }
        Some(j) => j,
        None => cores,
    };
    if args.limit == Some(0) {
        return Err(CliError::usage(
            "--limit 0 leaves no pair to run (give at least 1, or leave it out for all pairs)",
        ));
    }
    if !matches!(args.gt.as_str(), "identity" | "vts") {
        return Err(CliError::usage(format!(
            "--gt must be identity or vts, not '{}'",
            args.gt
        )));
    }
    let mut pairs = read_pairs(args.pairs())?;
    let landmark_file = match &args.landmark_file {
        Some(p) => Some(read_landmark_file(p)?),
        None => None,
    };
    let first = if matches!(
        args.landmarks,
        LandmarkCount::Count(0) | LandmarkCount::Auto
    ) || landmark_file.is_some()
    {
        0
    } else {
        first_landmark(&args)?
    };
    if let Some(l) = args.limit {
        pairs.truncate(l);
    }
    let options = args.matching.options()?;
    if let Some(p) = pairs.iter().find(|p| {
        [&p.source, &p.target, &p.category]
            .iter()
            .any(|n| n.contains(','))
    }) {
        return Err(CliError::new(format!(
            "{}: the pair '{} {} {}' has a comma in a name, which the CSV outputs cannot hold",
            args.pairs().display(),
            p.source,
            p.target,
            p.category
        )));
    }
    let method_names: Vec<String> = methods.iter().map(|m| m.name().to_string()).collect();
    let thresholds = default_thresholds();
    let settings = settings_line(&args, &options, &method_names, pairs.len(), &thresholds)?;
    // This run's pairs: its shard of the file, without those an interrupted run already did.
    let in_shard: Vec<usize> = match args.shard {
        Some(shard) => {
            let sources: Vec<&str> = pairs.iter().map(|p| p.source.as_str()).collect();
            let assigned = assign_shards(&sources, shard.count);
            (0..pairs.len())
                .filter(|&i| assigned[i] == shard.index)
                .collect()
        }
        None => (0..pairs.len()).collect(),
    };
    let journal_path = args.output().join(JOURNAL);
    let done: Vec<Row> = if args.resume {
        resumed_rows(&args, &settings, &method_names, &in_shard)?
    } else {
        Vec::new()
    };
    let done_indices: HashSet<usize> = done.iter().map(Row::index).collect();
    let todo: Vec<usize> = in_shard
        .iter()
        .copied()
        .filter(|i| !done_indices.contains(i))
        .collect();
    let mut names: Vec<String> = todo
        .iter()
        .flat_map(|&i| [pairs[i].source.clone(), pairs[i].target.clone()])
        .collect();
    names.sort();
    names.dedup();
    let paths: Vec<PathBuf> = names
        .iter()
        .map(|n| {
            mesh_path(args.data(), n).map_err(|e| {
                // Name the pair that asks for the shape, in the pairs file.
                let i = pairs
                    .iter()
                    .position(|p| p.source == *n || p.target == *n)
                    .unwrap_or(0);
                e.within(&format!(
                    "{}: pair {} ('{} {}')",
                    args.pairs().display(),
                    i + 1,
                    pairs[i].source,
                    pairs[i].target
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    // Every output is declared now and written at the end, all together; the folder (nested
    // ones too) is created only then, or when the first pair's records are journaled.
    if args.output().exists() && !args.output().is_dir() {
        return Err(CliError::new(format!(
            "{}: exists and is not a folder (-o names the output folder)",
            args.output().display()
        )));
    }
    let mut files = Outputs::new();
    files.input(args.pairs());
    if let Some(p) = &args.landmark_file {
        files.input(p);
    }
    for p in &paths {
        files.input(p);
    }
    files.create_dir(args.output());
    for name in OUTPUTS {
        files.declare(&args.output().join(name))?;
    }
    let cache = match &args.cache {
        Some(dir) => Some(BasisCache::new(dir)?),
        None => None,
    };
    let journal = Journal::new(
        journal_path.clone(),
        header(&settings, args.shard.map(|s| s.to_string()).as_deref()),
        &done,
    )?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| CliError::new(format!("cannot start {jobs} threads: {e}")))?;
    let style = ProgressStyle::with_template("{msg:>8} [{bar:40}] {pos}/{len} ETA {eta}")
        .expect("valid template")
        .progress_chars("=> ");

    let bar = ProgressBar::new(names.len() as u64).with_style(style.clone());
    bar.set_message("shapes");
    let targets: HashSet<&str> = todo.iter().map(|&i| pairs[i].target.as_str()).collect();
    let all_geodesics = methods.iter().any(|m| m.needs_geodesics());
    let prepared: Vec<PreparedShape> = pool.install(|| {
        names
            .par_iter()
            .zip(&paths)
            .map(|(name, path)| {
                let mesh = tofu_geometry::io::read_mesh(path)?;
                let mut s =
                    PreparedShape::new_cached(name.clone(), mesh, &options, cache.as_ref())?;
                // Methods with regions need the heat method on every shape; targets carry the
                // evaluation's distances.
                if all_geodesics {
                    s = s.with_geodesics()?;
                }
                if targets.contains(name.as_str()) {
                    s = s.for_evaluation(args.geodesics)?;
                }
                bar.inc(1);
                Ok(s)
            })
            .collect::<Result<Vec<_>, CliError>>()
    })?;
    bar.finish_and_clear();
    let shapes: HashMap<String, PreparedShape> =
        prepared.into_iter().map(|s| (s.name.clone(), s)).collect();
    let mut gt = HashMap::new();
    for (name, s) in &shapes {
        gt.insert(name.clone(), gt_points(&args, s)?);
    }
    if let (Some(p), Some(file)) = (&args.landmark_file, &landmark_file) {
        check_landmark_file(p, file, &shapes)?;
    }

    let bar = ProgressBar::new(todo.len() as u64).with_style(style);
    bar.set_message("pairs");
    let ctx = Prepared {
        args: &args,
        first,
        shapes,
        gt,
        methods: &methods,
        options: &options,
        landmark_file,
    };
    // Each finished pair is journaled at once, so that a preempted job resumes from it.
    let new_rows = Mutex::new(Vec::with_capacity(todo.len()));
    pool.install(|| {
        todo.par_iter()
            .map(|&i| {
                let spec = &pairs[i];
                let r = run_pair(&ctx, spec)?;
                let row = row_of(i, spec, &method_names, &r, &thresholds);
                journal.append(&row)?;
                new_rows.lock().expect("no worker panicked").push(row);
                bar.inc(1);
                Ok(())
            })
            .collect::<Result<(), CliError>>()
    })?;
    bar.finish_and_clear();

    let seconds = start.elapsed().as_secs_f64();
    drop(journal);
    let mut rows = done;
    rows.extend(new_rows.into_inner().expect("no worker panicked"));
    rows.sort_by_key(Row::index);
    let basis_seconds: Vec<f64> = ctx.shapes.values().map(|s| s.basis_seconds).collect();
    let context = Context {
        methods: &method_names,
        settings: &settings,
        shard: args.shard.map(|s| s.to_string()),
        title: format!("tofu bench: {}", args.pairs().display()),
        intro: format!(
            "{} pairs of {}{}, every method from the same initial map; error at a vertex = \
             geodesic distance to the ground truth / sqrt(area) on the target, averaged over \
             the ground-truth points of a pair, then over pairs.",
            rows.len(),
            args.data().display(),
            args.shard
                .map_or(String::new(), |s| format!(" (shard {s})")),
        ),
        seconds: Some(seconds),
        shapes: Some((basis_seconds.len(), mean(&basis_seconds))),
        geodesics: format!("{:?}", args.geodesics).to_lowercase(),
    };
    let summary = put_outputs(&mut files, args.output(), &rows, &context, &thresholds)?;
    files.commit()?;
    // records.csv now holds every record: the journal has served.
    let _ = std::fs::remove_file(&journal_path);
    println!(
        "{} pairs ({} run now), {} shapes, {:.1} s",
        rows.len(),
        todo.len(),
        basis_seconds.len(),
        seconds
    );
    print_summary(&summary, &method_names);
    println!(
        "wrote {}/{{{}}}",
        args.output().display(),
        OUTPUTS.join(",")
    );
    Ok(())
}
