//! `tofu demo [--out DIR] [--seed S] [--resolution low|medium|high]`: the whole system on a built-in
//! pair of shapes, with pictures and one self-contained HTML report.
//!
//! The pair is a procedural mannequin in two poses ([`tofu_geometry::body`]): near-isometric,
//! left-right mirror symmetric (so naive functional maps flip or blend the limbs), the second shape's
//! vertices shuffled, the ground-truth map known. On it the demo runs
//!
//! 1. the paper's section 7.1: simplify the heat kernel signature of the first shape to one prominent
//!    maximum;
//! 2. section 7.2: deform a function on the second shape until its persistence diagram matches the
//!    diagram of a function on the first, without any correspondence;
//! 3. functional maps (sections 6, 7.4): the Nogneng-Ovsjanikov map from WKS descriptors and one
//!    landmark, its projection loop (`proj`, the ablation), the paper's topological refinement
//!    (`topo`), ZoomOut and `topo+zoomout`, each scored against the ground truth, with texture
//!    transfer pictures and the cumulative error curves;
//! 4. Fig. 6: the image of one region's indicator function through the initial and the refined map,
//!    with their persistence diagrams (a continuous map gives one prominent maximum);
//!
//! and writes PNGs, CSVs and `DIR/report.html` (images embedded, no network needed).

use crate::error::CliError;
use crate::files::{diagram_csv, write_atomic, write_matrix};
use crate::matching_args::MatchingArgs;
use crate::method_spec::method_by_name;
use clap::Args as ClapArgs;
use faer::Mat;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tofu_fmaps::eval::{cumulative_curve, default_thresholds, mean};
use tofu_geometry::body::{body_pair, BodyPairOptions, Resolution};
use tofu_geometry::descriptors::{hks, Scaling};
use tofu_geometry::geodesic::{farthest_point_sampling, voronoi_regions};
use tofu_geometry::io::{write_ply, PlyFormat, VertexAttributes};
use tofu_persistence::filtration::{persistence, PersistenceOptions};
use tofu_persistence::{Diagram, Graph};
use tofu_pipeline::evaluate::batched_errors;
use tofu_pipeline::{initial_map, Geodesics, Landmarks, PreparedShape};
use tofu_render::plot::{
    CurveSeries, DiagramPlot, DiagramSeries, EnergyPlot, EnergySeries, ErrorCurvePlot,
};
use tofu_render::texture::checkered_coordinates;
use tofu_render::{
    function_row, texture_transfer_row, ColorMap, Image, RenderOptions, Report, Section,
    ValueRange, View,
};
use tofu_topo::align::{align, target_diagram, AlignOptions};
use tofu_topo::simplify::{simplify, SimplifyOptions};
use tofu_topo::spectral::SpectralFunction;

/// Arguments of `tofu demo`.
#[derive(ClapArgs)]
pub struct Args {
    /// Output directory (created if missing).
    #[arg(long, default_value = "tofu-demo")]
    out: PathBuf,
    /// Seed of the pair (vertex shuffle) and of the refinement's regions.
    #[arg(long, default_value_t = 7)]
    seed: u64,
    /// Mesh resolution: low (1.7k vertices), medium (6.7k) or high (27k).
    #[arg(long, default_value = "medium")]
    resolution: String,
    /// Map size, descriptor protocol and solve weights of the functional maps.
    #[command(flatten)]
    matching: MatchingArgs,
}

/// The methods compared in the report, in order.
const METHODS: [&str; 5] = ["init", "proj", "topo", "zoomout", "topo+zoomout"];

fn step(i: usize, what: &str, start: &Instant) {
    println!("[{i}/5] {what} (at {:.1} s)", start.elapsed().as_secs_f64());
}

fn render_error(e: tofu_render::RenderError) -> CliError {
    CliError::new(format!("rendering: {e}"))
}

/// Write `image` to `dir/name` and return it for the report.
fn save(image: Image, dir: &Path, name: &str) -> Result<Image, CliError> {
    image
        .write_png(&dir.join(name))
        .map_err(|e| CliError::new(format!("{}: {e}", dir.join(name).display())))?;
    Ok(image)
}

fn column(m: &Mat<f64>, j: usize) -> Vec<f64> {
    m.col(j).iter().copied().collect()
}

/// Points with persistence above `fraction` of the largest finite one (plus the essential ones).
fn prominent(d: &Diagram, fraction: f64) -> usize {
    let top = d
        .points
        .iter()
        .map(|p| p.persistence())
        .filter(|p| p.is_finite())
        .fold(0.0, f64::max);
    d.points
        .iter()
        .filter(|p| !p.persistence().is_finite() || p.persistence() > fraction * top)
        .count()
}

/// Run the demo.
pub fn run(a: Args) -> Result<(), CliError> {
    let start = Instant::now();
    let resolution = match a.resolution.as_str() {
        "low" => Resolution::Low,
        "medium" => Resolution::Medium,
        "high" => Resolution::High,
        other => {
            return Err(CliError::new(format!(
                "--resolution must be low, medium or high, not '{other}'"
            )))
        }
    };
    let out = &a.out;
    std::fs::create_dir_all(out)
        .map_err(|e| CliError::new(format!("{}: cannot create ({e})", out.display())))?;

    // The pair: shape 1 = TARGET (rest pose), shape 2 = SOURCE (walking, shuffled); gt_21[y] is
    // the vertex of shape 1 under vertex y of shape 2.
    let pair = body_pair(&BodyPairOptions {
        seed: a.seed,
        resolution,
        ..BodyPairOptions::default()
    })?;
    println!(
        "tofu demo: a mannequin in two poses ({} and {} vertices, the second shuffled), seed {}",
        pair.shape1.n_vertices(),
        pair.shape2.n_vertices(),
        a.seed
    );
    step(1, "eigenbases and geodesics of both shapes", &start);
    let options = a.matching.options()?;
    let s1 = PreparedShape::new("rest".into(), pair.shape1.clone(), &options)?
        .with_geodesics()?
        .with_exact_geodesics()?;
    let s2 =
        PreparedShape::new("walking".into(), pair.shape2.clone(), &options)?.with_geodesics()?;
    let view = RenderOptions {
        width: 260,
        height: 420,
        views: vec![View::FRONT],
        ..RenderOptions::default()
    };
    let mut report = Report::new("tofu demo: topological function optimisation on a built-in pair")
        .intro(format!(
            "A procedural mannequin (tofu_geometry::body) in a rest pose (shape 1, {} vertices) and \
             walking (shape 2, {} vertices, vertex order shuffled), left-right mirror symmetric, \
             ground-truth correspondence known. Seed {}. Everything below was computed by \
             `tofu demo` in this run; the numbers are this run's.",
            s1.mesh.n_vertices(),
            s2.mesh.n_vertices(),
            a.seed
        ));

    // 1. Section 7.1: simplification of the HKS of shape 1.
    step(
        2,
        "section 7.1: simplification of the heat kernel signature",
        &start,
    );
    let f1 = column(&hks(&s1.basis, &[0.01], Scaling::UnitArea)?, 0);
    let popts = PersistenceOptions::default();
    let simp = simplify(
        &s1.graph,
        &s1.basis,
        &f1,
        &SimplifyOptions::default(),
        |_| true,
    )?;
    let before_raw = persistence(&s1.graph, &f1, popts)?;
    let img = function_row(
        &[
            ("HKS t = 0.01", &s1.mesh, &f1),
            ("in 40 eigenfunctions", &s1.mesh, &simp.function_before),
            ("simplified", &s1.mesh, &simp.function),
        ],
        ColorMap::Viridis,
        ValueRange::Auto,
        &view,
        Some("HKS value"),
    )
    .map_err(render_error)?;
    let img = save(img, out, "simplify.png")?;
    let dplot = DiagramPlot::new(vec![
        DiagramSeries::from_diagram("in 40 eigenfunctions", &simp.diagram_before),
        DiagramSeries::from_diagram("simplified", &simp.diagram_after),
    ])
    .with_title("super-level persistence diagrams");
    let dimg = save(
        dplot.to_image().map_err(render_error)?,
        out,
        "simplify_diagrams.png",
    )?;
    let eplot = EnergyPlot::new(vec![EnergySeries::new(
        "Pers_1",
        simp.report.history.iter().map(|h| h.energy).collect(),
    )])
    .log()
    .with_title("energy against L-BFGS iteration");
    let eimg = save(
        eplot.to_image().map_err(render_error)?,
        out,
        "simplify_energy.png",
    )?;
    report.push(
        Section::new(
            "1. Simplification (paper section 7.1)",
            "Minimising Pers_1 (the squared persistence of all but the most persistent maximum) \
             over the first 40 eigenfunction coefficients leaves one prominent maximum and \
             flattens the others, without a correspondence or a threshold.",
        )
        .image("HKS before and after simplification", &img)
        .map_err(render_error)?
        .image("diagrams before and after", &dimg)
        .map_err(render_error)?
        .image("energy", &eimg)
        .map_err(render_error)?
        .key_values([
            (
                "diagram points (raw HKS / projected / simplified)",
                format!(
                    "{} / {} / {}",
                    before_raw.len(),
                    simp.diagram_before.len(),
                    simp.diagram_after.len()
                ),
            ),
            (
                "maxima above 5% of the largest persistence",
                format!(
                    "{} -> {}",
                    prominent(&simp.diagram_before, 0.05),
                    prominent(&simp.diagram_after, 0.05)
                ),
            ),
            (
                "Pers_1",
                format!(
                    "{:.4e} -> {:.4e}",
                    simp.report.initial_energy, simp.report.energy
                ),
            ),
            (
                "L-BFGS",
                format!(
                    "{} iterations, {} evaluations, {:.3} s",
                    simp.report.iterations, simp.report.evaluations, simp.report.seconds
                ),
            ),
        ]),
    );
    write_atomic(
        &out.join("diagram_hks.csv"),
        diagram_csv(&simp.diagram_before).as_bytes(),
    )?;
    write_atomic(
        &out.join("diagram_simplified.csv"),
        diagram_csv(&simp.diagram_after).as_bytes(),
    )?;
    write_matrix(&out.join("hks.txt"), &f1, f1.len(), None)?;
    write_matrix(
        &out.join("simplified.txt"),
        &simp.function,
        simp.function.len(),
        None,
    )?;
    for (name, values) in [("hks.ply", &f1), ("simplified.ply", &simp.function)] {
        let colors = tofu_render::colorize(values, ColorMap::Viridis, ValueRange::Auto)
            .map_err(render_error)?;
        write_ply(
            &out.join(name),
            &s1.mesh,
            &VertexAttributes {
                colors: Some(&colors),
                scalars: vec![("value", values.as_slice())],
            },
            PlyFormat::BinaryLittleEndian,
        )?;
    }
    println!(
        "      Pers_1 {:.3e} -> {:.3e} in {} iterations; prominent maxima {} -> {}",
        simp.report.initial_energy,
        simp.report.energy,
        simp.report.iterations,
        prominent(&simp.diagram_before, 0.05),
        prominent(&simp.diagram_after, 0.05)
    );

    // 2. Section 7.2: alignment of a function on shape 2 to the diagram of one on shape 1.
    step(
        3,
        "section 7.2: alignment of diagrams across the shapes",
        &start,
    );
    let aopts = AlignOptions::default();
    let g1 = column(&hks(&s1.basis, &[0.05], Scaling::UnitArea)?, 0);
    let g2 = column(&hks(&s2.basis, &[0.02], Scaling::UnitArea)?, 0);
    let target = target_diagram(&s1.graph, &s1.basis, &g1, aopts.k, popts)?;
    let target_xy: Vec<[f64; 2]> = target
        .points
        .iter()
        .filter(|p| p.death.is_finite())
        .map(|p| [p.birth, p.death])
        .collect();
    let al = align(&s2.graph, &s2.basis, &g2, &target_xy, &aopts, |_| true)?;
    let smooth1 = {
        let sf = SpectralFunction::new(&s1.graph, &s1.basis, aopts.k, popts)?;
        sf.reconstruct(&sf.project(&g1)?)?
    };
    let img = function_row(
        &[
            ("shape 1: HKS t = 0.05", &s1.mesh, &smooth1),
            ("shape 2: HKS t = 0.02", &s2.mesh, &al.function_before),
            ("shape 2 aligned", &s2.mesh, &al.function),
        ],
        ColorMap::Viridis,
        ValueRange::Auto,
        &view,
        Some("function value"),
    )
    .map_err(render_error)?;
    let img = save(img, out, "align.png")?;
    let dimg = save(
        DiagramPlot::new(vec![
            DiagramSeries::from_diagram("target (shape 1)", &target),
            DiagramSeries::from_diagram("shape 2 before", &al.diagram_before),
            DiagramSeries::from_diagram("shape 2 aligned", &al.diagram_after),
        ])
        .with_title("diagrams: target, before, after")
        .to_image()
        .map_err(render_error)?,
        out,
        "align_diagrams.png",
    )?;
    report.push(
        Section::new(
            "2. Alignment without correspondence (paper section 7.2)",
            "The HKS at t = 0.02 on shape 2 is deformed, in 40 eigenfunctions, until its \
             persistence diagram matches that of the HKS at t = 0.05 on shape 1 in bottleneck \
             distance: the diagrams move together although no point of one shape is matched to \
             a point of the other.",
        )
        .image("functions before and after alignment", &img)
        .map_err(render_error)?
        .image("diagrams", &dimg)
        .map_err(render_error)?
        .key_values([
            (
                "bottleneck distance to the target",
                format!("{:.4} -> {:.4}", al.report.initial_energy, al.report.energy),
            ),
            (
                "L-BFGS",
                format!(
                    "{} iterations, {} evaluations, {:.3} s, stop: {:?}",
                    al.report.iterations, al.report.evaluations, al.report.seconds, al.report.stop
                ),
            ),
        ]),
    );
    println!(
        "      bottleneck distance {:.4} -> {:.4} in {} iterations",
        al.report.initial_energy, al.report.energy, al.report.iterations
    );

    // 3. Functional maps: init, proj, topo, zoomout, topo+zoomout.
    step(
        4,
        "functional maps: init, proj, topo, zoomout, topo+zoomout",
        &start,
    );
    // One landmark: the vertex of shape 1 farthest along +x (the left hand) and its ground-truth
    // partner on shape 2 — it tells left from right, as the paper's one landmark does.
    let l1 = (0..s1.mesh.n_vertices())
        .max_by(|&i, &j| s1.mesh.vertices()[i][0].total_cmp(&s1.mesh.vertices()[j][0]))
        .unwrap_or(0);
    let l2 = pair.gt_21.iter().position(|&v| v == l1).ok_or_else(|| {
        CliError::new("the landmark has no ground-truth partner (internal error)")
    })?;
    let input = initial_map(&s1, &s2, Landmarks::Given(&[l1], &[l2]), &options)?;
    let mut maps = Vec::new();
    let mut seconds = Vec::new();
    for name in METHODS {
        let spec = if name.starts_with("topo") || name == "proj" {
            format!("{name}:seed={}", a.seed)
        } else {
            name.to_string()
        };
        let method = method_by_name(&spec)?;
        let t = Instant::now();
        maps.push(method.run(&input)?);
        seconds.push(input.init_seconds + t.elapsed().as_secs_f64());
    }
    // Geodesic errors of every method in one batch of distance fields.
    let sources: Vec<usize> = (0..s2.mesh.n_vertices()).collect();
    let p2p: Vec<&[usize]> = maps.iter().map(|m| m.p2p_21.as_slice()).collect();
    let errors = batched_errors(&s1, Geodesics::Exact, &sources, &pair.gt_21, &p2p)?;
    let thresholds = default_thresholds();
    let curves: Vec<Vec<f64>> = errors
        .iter()
        .map(|e| cumulative_curve(e, &thresholds))
        .collect();
    let mut csv = format!("threshold,{}\n", METHODS.join(","));
    for (i, t) in thresholds.iter().enumerate() {
        csv.push_str(&format!("{t}"));
        for c in &curves {
            csv.push_str(&format!(",{}", c[i]));
        }
        csv.push('\n');
    }
    write_atomic(&out.join("curves.csv"), csv.as_bytes())?;
    let cimg = save(
        ErrorCurvePlot::new(
            METHODS
                .iter()
                .zip(&curves)
                .map(|(m, c)| CurveSeries::new(*m, thresholds.clone(), c.clone()))
                .collect(),
        )
        .with_title("cumulative geodesic error")
        .to_image()
        .map_err(render_error)?,
        out,
        "curves.png",
    )?;
    let texture = checkered_coordinates(&s1.mesh, 10, 0.55).map_err(render_error)?;
    let shown = [
        ("ground truth", pair.gt_21.as_slice()),
        ("init", maps[0].p2p_21.as_slice()),
        ("topo", maps[2].p2p_21.as_slice()),
        ("topo+zoomout", maps[4].p2p_21.as_slice()),
    ];
    let timg = save(
        texture_transfer_row(
            ("shape 1 texture", &s1.mesh, &texture),
            &s2.mesh,
            &shown,
            &view,
        )
        .map_err(render_error)?,
        out,
        "texture_transfer.png",
    )?;
    let rows: Vec<Vec<String>> = METHODS
        .iter()
        .zip(&errors)
        .zip(&seconds)
        .map(|((m, e), s)| {
            let exact = e.iter().filter(|v| **v == 0.0).count() as f64 / e.len() as f64;
            vec![
                m.to_string(),
                format!("{:.4}", mean(e)),
                format!("{:.1}%", 100.0 * exact),
                format!("{s:.2}"),
            ]
        })
        .collect();
    for r in &rows {
        println!(
            "      {:<13} mean geodesic error {}  ({} exact, {} s)",
            r[0], r[1], r[2], r[3]
        );
    }
    report.push(
        Section::new(
            "3. Functional maps and their refinements (paper sections 6, 7.4)",
            "The texture of shape 1 pulled back to shape 2 through each map: the initial map \
             (WKS and one landmark, 50 x 50) blends the limbs; proj is the paper's rounds with the \
             energy switched off (regions drawn, C -> point map -> C), topo the same rounds with \
             12 L-BFGS iterations of E_persist each; ZoomOut grows the map to 100 x 100. Errors \
             are geodesic distances to the ground truth over sqrt(area), at every vertex.",
        )
        .image("texture transfer", &timg)
        .map_err(render_error)?
        .image("cumulative error curves", &cimg)
        .map_err(render_error)?
        .table(
            vec![
                "method".into(),
                "mean geodesic error".into(),
                "vertices mapped exactly".into(),
                "seconds".into(),
            ],
            rows,
        ),
    );

    // 4. Fig. 6: the image of one region's indicator through the initial and the refined map.
    step(
        5,
        "Fig. 6: a region's indicator through the initial and refined maps",
        &start,
    );
    let k = options.k;
    // Ten farthest-point geodesic Voronoi regions of shape 1; show the one whose image through the
    // initial map is least continuous (largest Pers_1), as the paper's Fig. 6 shows a bad case.
    let geo1 = s1.geodesics()?;
    let seeds = farthest_point_sampling(geo1, 10, l1)?;
    let labels = voronoi_regions(geo1, &seeds)?;
    let sf1 = SpectralFunction::new(&s1.graph, &s1.basis, k, popts)?;
    let sf2 = SpectralFunction::new(&s2.graph, &s2.basis, k, popts)?;
    let image_through = |c: &Mat<f64>, coeff: &[f64]| -> Result<Vec<f64>, CliError> {
        let b: Vec<f64> = (0..k)
            .map(|i| (0..k).map(|j| c[(i, j)] * coeff[j]).sum())
            .collect();
        Ok(sf2.reconstruct(&b)?)
    };
    let pers1 = |d: &Diagram| {
        tofu_persistence::energy::pers::pers_k(d, 1)
            .map(|(e, _)| e)
            .unwrap_or(f64::NAN)
    };
    let mut worst = (f64::NEG_INFINITY, 0);
    for r in 0..seeds.len() {
        let ind: Vec<f64> = labels
            .iter()
            .map(|&l| f64::from(u8::from(l == r)))
            .collect();
        let coeff = sf1.project(&ind)?;
        let e = pers1(&persistence(
            &s2.graph,
            &image_through(&maps[0].fmap_12, &coeff)?,
            popts,
        )?);
        if e > worst.0 {
            worst = (e, r);
        }
    }
    let region: Vec<f64> = labels
        .iter()
        .map(|&l| f64::from(u8::from(l == worst.1)))
        .collect();
    let coeff = sf1.project(&region)?;
    let smooth_region = sf1.reconstruct(&coeff)?;
    let g_init = image_through(&maps[0].fmap_12, &coeff)?;
    let g_topo = image_through(&maps[2].fmap_12, &coeff)?;
    let diag = |g: &Graph, f: &[f64]| persistence(g, f, popts);
    let d_region = diag(&s1.graph, &smooth_region)?;
    let d_init = diag(&s2.graph, &g_init)?;
    let d_topo = diag(&s2.graph, &g_topo)?;
    let rimg = save(
        function_row(
            &[
                ("region on shape 1", &s1.mesh, &smooth_region),
                ("image through init", &s2.mesh, &g_init),
                ("image through topo", &s2.mesh, &g_topo),
            ],
            ColorMap::Viridis,
            ValueRange::Auto,
            &view,
            Some("indicator (50 eigenfunctions)"),
        )
        .map_err(render_error)?,
        out,
        "region.png",
    )?;
    let rdimg = save(
        DiagramPlot::new(vec![
            DiagramSeries::from_diagram("region", &d_region),
            DiagramSeries::from_diagram("through init", &d_init),
            DiagramSeries::from_diagram("through topo", &d_topo),
        ])
        .with_title("diagrams of the indicator's images")
        .to_image()
        .map_err(render_error)?,
        out,
        "region_diagrams.png",
    )?;
    report.push(
        Section::new(
            "4. Continuity of the map (paper Fig. 6)",
            "The indicator of a geodesic Voronoi region of shape 1 (of ten farthest-point regions, \
             the one whose image through the initial map has the largest Pers_1), carried to \
             shape 2 by the initial and the refined functional maps. A continuous map carries a \
             connected region to a function with one prominent maximum; E_persist is the squared \
             persistence of the other maxima.",
        )
        .image("indicator images", &rimg)
        .map_err(render_error)?
        .image("their diagrams", &rdimg)
        .map_err(render_error)?
        .key_values([
            (
                "maxima above 10% of the largest (init / topo)",
                format!("{} / {}", prominent(&d_init, 0.1), prominent(&d_topo, 0.1)),
            ),
            (
                "Pers_1 of the image (init / topo)",
                format!("{:.4e} / {:.4e}", pers1(&d_init), pers1(&d_topo)),
            ),
        ]),
    );
    for (name, f) in [("region_init.txt", &g_init), ("region_topo.txt", &g_topo)] {
        write_matrix(&out.join(name), f, f.len(), None)?;
    }

    report.push(
        Section::new("Run", "How this report was made.").key_values([
            (
                "command",
                format!(
                    "tofu demo --out {} --seed {} --resolution {}",
                    out.display(),
                    a.seed,
                    a.resolution
                ),
            ),
            (
                "total time",
                format!("{:.1} s", start.elapsed().as_secs_f64()),
            ),
        ]),
    );
    let path = out.join("report.html");
    report
        .write(&path)
        .map_err(|e| CliError::new(format!("{}: {e}", path.display())))?;
    println!(
        "\nwrote {} (and the PNGs, CSVs and PLYs beside it) in {:.1} s",
        path.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
