//! `tofu render MESH [--function FILE [--diverging]] [--map FILE --texture-from MESH2] [--view V ...]
//! [--width W --height H] -o FILE.png|FILE.svg`, and the figures the other commands draw (`--plot`,
//! `--render`).
//!
//! Every option is checked before any file is read, with an error naming the option and its limit;
//! the picture is computed in memory and written once at the end (a temporary file, then a rename),
//! so a failure leaves no file behind, and the output may not be one of the input files.

use super::eval::read_vertex_map;
use crate::error::CliError;
use crate::files::read_vector;
use clap::Args as ClapArgs;
use std::path::{Path, PathBuf};
use tofu_formats::output::Outputs;
use tofu_geometry::TriMesh;
use tofu_persistence::Diagram;
use tofu_render::image::{MAX_PIXELS, MAX_SIDE};
use tofu_render::raster::MAX_SAMPLES;
use tofu_render::texture::{
    checkerboard_xyz, checkered_coordinates, coordinate_colors, CHECKER_COLORS, MAX_SQUARES,
};
use tofu_render::{
    colorize, Background, ColorMap, DiagramPlot, DiagramSeries, EnergyPlot, EnergySeries, Image,
    PlotFormat, RenderError, RenderOptions, UpAxis, ValueRange, View, Wireframe,
};

/// Default width of one view (pixels).
const VIEW_WIDTH: u32 = 450;
/// Height of the title strip above each shape with --map (pixels).
const TITLE_HEIGHT: u32 = 36;
/// Height of the colour bar (pixels).
const COLORBAR_HEIGHT: u32 = 70;
/// Narrowest colour bar (pixels).
const COLORBAR_MIN_WIDTH: u32 = 160;

/// Arguments of `tofu render`.
#[derive(ClapArgs)]
pub struct Args {
    /// The mesh to draw (.off, .ply or .obj). With --map, the source of the map.
    mesh: PathBuf,
    /// Colour by this vertex function: .txt (one value per line) or .npy.
    #[arg(long, conflicts_with = "map")]
    function: Option<PathBuf>,
    /// Diverging colour map, symmetric about 0 (for signed functions) instead of viridis.
    #[arg(long, requires = "function")]
    diverging: bool,
    /// Colour range LO,HI: finite, LO < HI; values outside are clamped (default: the function's
    /// range, or symmetric with --diverging).
    #[arg(long, value_name = "LO,HI", requires = "function")]
    range: Option<String>,
    /// A point-to-point map: one line per vertex of MESH, the vertex of --texture-from it goes to.
    #[arg(long, requires = "texture_from")]
    map: Option<PathBuf>,
    /// The mesh the map goes to; it carries the texture, pulled back to MESH through --map.
    #[arg(long, requires = "map")]
    texture_from: Option<PathBuf>,
    /// Texture on --texture-from: checker-xyz (coordinate colours, every other cube darker),
    /// xyz (coordinate colours) or checker (grey checkerboard).
    #[arg(long, default_value = "checker-xyz")]
    texture: String,
    /// Number of checkerboard cubes along the longest side of the textured mesh (1 to 1048576).
    #[arg(long, default_value_t = 10)]
    squares: usize,
    /// The map file is 1-based (MATLAB, .vts).
    #[arg(long)]
    one_based: bool,
    /// Views, left to right: front, side, back, top or AZIMUTH,ELEVATION in degrees (finite,
    /// elevation in [-90, 90]).
    #[arg(long = "view", num_args = 1.., default_value = "front")]
    views: Vec<String>,
    /// The mesh's up axis: x, y or z.
    #[arg(long, default_value = "y")]
    up: String,
    /// Image width in pixels, at most 16384 (default 450 per view; with --map twice that, and
    /// rounded down to an even number: the two shapes get half each).
    #[arg(long)]
    width: Option<u32>,
    /// Image height in pixels, at most 16384 with the colour bar (and at most 2^26 pixels in all).
    #[arg(long, default_value_t = 600)]
    height: u32,
    /// Transparent background instead of white.
    #[arg(long)]
    transparent: bool,
    /// Draw the mesh's edges as thin dark lines.
    #[arg(long)]
    wireframe: bool,
    /// Anti-aliasing: samples per pixel along each axis (1 to 4; width x height x supersample^2
    /// at most 2^26).
    #[arg(long, default_value_t = 2)]
    supersample: u32,
    /// Add a colour bar (70 pixels) under the picture, labelled with the function's file name;
    /// needs --width of at least 160.
    #[arg(long, requires = "function")]
    colorbar: bool,
    /// Output: .png, or .svg (an SVG document holding the same PNG as an embedded image; the
    /// picture stays a raster). A FIFO or a device without an extension (/dev/stdout) gets PNG.
    #[arg(short, long)]
    output: PathBuf,
}

/// The CLI's error for a rendering error.
pub fn render_err(e: RenderError) -> CliError {
    CliError::new(e.to_string())
}

/// An option of `tofu render` whose value is out of its domain; the message names the option and
/// the limit. A usage error (exit code 2), as in every command.
fn option_err(message: String) -> CliError {
    CliError::usage(message)
}

/// Check that `path` names a `.png`, before any work is done (the figures of `simplify --render`
/// and `align --render` are PNG only).
pub fn check_png(path: &Path) -> Result<(), CliError> {
    match path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .as_deref()
    {
        Some("png") => Ok(()),
        _ => Err(CliError::new(format!(
            "{}: this figure is written as .png only",
            path.display()
        ))),
    }
}

/// Check that `path` names a `.png` or `.svg` plot, before any work is done.
pub fn check_plot(path: &Path) -> Result<(), CliError> {
    PlotFormat::from_path(path).map(|_| ()).map_err(render_err)
}

/// The format of `tofu render`'s output: by the extension (`.png` or `.svg`); a stream without an
/// extension (`/dev/stdout`, a FIFO) gets PNG.
fn output_format(path: &Path) -> Result<PlotFormat, CliError> {
    if let Ok(f) = PlotFormat::from_path(path) {
        return Ok(f);
    }
    if path.extension().is_none() && is_stream(path) {
        return Ok(PlotFormat::Png);
    }
    Err(option_err(format!(
        "-o {}: tofu render writes .png or .svg (the PNG inside an SVG), not {}",
        path.display(),
        match path.extension() {
            Some(e) => format!("'.{}'", e.to_string_lossy()),
            None => "a name without an extension".into(),
        }
    )))
}

/// Whether `path` is (a link to) a FIFO or a character device.
#[cfg(unix)]
fn is_stream(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::metadata(path)
        .map(|m| m.file_type().is_fifo() || m.file_type().is_char_device())
        .unwrap_or(false)
}

#[cfg(not(unix))]
fn is_stream(_path: &Path) -> bool {
    false
}

fn parse_up(s: &str) -> Result<UpAxis, CliError> {
    match s.to_ascii_lowercase().as_str() {
        "x" => Ok(UpAxis::X),
        "y" => Ok(UpAxis::Y),
        "z" => Ok(UpAxis::Z),
        _ => Err(option_err(format!("--up must be x, y or z, not '{s}'"))),
    }
}

fn parse_range(s: &str) -> Result<ValueRange, CliError> {
    let bad = |why: &str| option_err(format!("--range '{s}': {why}"));
    let form = "expected LO,HI: two finite numbers with LO < HI";
    let (a, b) = s.split_once(',').ok_or_else(|| bad(form))?;
    let (a, b): (f64, f64) = (
        a.trim().parse().map_err(|_| bad(form))?,
        b.trim().parse().map_err(|_| bad(form))?,
    );
    if !(a.is_finite() && b.is_finite()) {
        return Err(bad("LO and HI must be finite numbers"));
    }
    if a >= b {
        return Err(bad("LO must be below HI"));
    }
    Ok(ValueRange::Given(a, b))
}

/// The texture on the target, by name.
fn texture(mesh: &TriMesh, name: &str, squares: usize) -> Result<Vec<[u8; 3]>, CliError> {
    match name {
        "checker-xyz" => checkered_coordinates(mesh, squares, 0.55).map_err(render_err),
        "xyz" => Ok(coordinate_colors(mesh)),
        "checker" => checkerboard_xyz(mesh, squares, CHECKER_COLORS).map_err(render_err),
        t => Err(option_err(format!(
            "--texture must be checker-xyz, xyz or checker, not '{t}'"
        ))),
    }
}

/// Read a mesh and check that it can be drawn, naming the file.
fn read_drawable(path: &Path) -> Result<TriMesh, CliError> {
    let mesh = tofu_geometry::io::read_mesh(path)?;
    tofu_render::raster::check_drawable(&mesh)
        .map_err(|e| CliError::new(format!("{}: {e}", path.display())))?;
    Ok(mesh)
}

/// The sizes of the picture, checked against every limit before anything is read.
struct Layout {
    /// Width of the rendering (with --map: of each of the two shapes).
    panel_width: u32,
    /// Height of the rendering (with --map: below the titles).
    panel_height: u32,
    /// Width and height of the output.
    output: (u32, u32),
}

fn layout(a: &Args, n_views: usize) -> Result<Layout, CliError> {
    let shapes: u64 = if a.map.is_some() { 2 } else { 1 };
    let default_width = VIEW_WIDTH as u64 * n_views as u64 * shapes;
    let (width, given) = match a.width {
        Some(w) => (w as u64, true),
        None => (default_width, false),
    };
    let name = if given {
        format!("--width {width}")
    } else {
        format!(
            "the default width {width} ({VIEW_WIDTH} per view{})",
            if shapes == 2 { ", two shapes" } else { "" }
        )
    };
    if width == 0 || width > MAX_SIDE as u64 {
        return Err(option_err(format!(
            "{name}: the image size must be 1 to {MAX_SIDE} pixels a side"
        )));
    }
    let height = a.height;
    if height == 0 || height > MAX_SIDE {
        return Err(option_err(format!(
            "--height {height}: the image size must be 1 to {MAX_SIDE} pixels a side"
        )));
    }
    if !(1..=4).contains(&a.supersample) {
        return Err(option_err(format!(
            "--supersample {}: must be 1 to 4",
            a.supersample
        )));
    }
    let panel_width = width / shapes;
    if panel_width < n_views as u64 {
        let panels = n_views as u64 * shapes;
        return Err(option_err(format!(
            "{name}: {panels} panels side by side ({n_views} per shape) need at least {panels} pixels"
        )));
    }
    let (panel_height, out_height) = if a.map.is_some() {
        if height <= TITLE_HEIGHT {
            return Err(option_err(format!(
                "--height {height} leaves no room under the {TITLE_HEIGHT}-pixel titles"
            )));
        }
        (height - TITLE_HEIGHT, height as u64)
    } else if a.colorbar {
        if width < COLORBAR_MIN_WIDTH as u64 {
            return Err(option_err(format!(
                "{name}: the colour bar needs at least {COLORBAR_MIN_WIDTH} pixels"
            )));
        }
        let total = height as u64 + COLORBAR_HEIGHT as u64;
        if total > MAX_SIDE as u64 {
            return Err(option_err(format!(
                "--height {height} with --colorbar: the image would be {total} pixels high, \
                 above the limit of {MAX_SIDE}"
            )));
        }
        (height, total)
    } else {
        (height, height as u64)
    };
    let samples = panel_width * panel_height as u64 * (a.supersample as u64).pow(2);
    if samples > MAX_SAMPLES {
        return Err(option_err(format!(
            "{name}, --height {height}, --supersample {}: {samples} samples per shape, above the \
             limit of {MAX_SAMPLES}",
            a.supersample
        )));
    }
    let out_width = panel_width * shapes;
    if out_width * out_height > MAX_PIXELS {
        return Err(option_err(format!(
            "{name}, --height {height}: {out_width} x {out_height} is {} pixels, above the limit \
             of {MAX_PIXELS}",
            out_width * out_height
        )));
    }
    Ok(Layout {
        panel_width: panel_width as u32,
        panel_height,
        output: (out_width as u32, out_height as u32),
    })
}

/// Draw the picture and write it.
pub fn run(a: Args) -> Result<(), CliError> {
    // Every option first, then the output path, then the inputs.
    let format = output_format(&a.output)?;
    let views = a
        .views
        .iter()
        .map(|v| View::parse(v).map_err(|e| option_err(format!("--view: {e}"))))
        .collect::<Result<Vec<_>, _>>()?;
    let up = parse_up(&a.up)?;
    let range = a.range.as_deref().map(parse_range).transpose()?;
    if a.map.is_some() {
        if !["checker-xyz", "xyz", "checker"].contains(&a.texture.as_str()) {
            return Err(option_err(format!(
                "--texture must be checker-xyz, xyz or checker, not '{}'",
                a.texture
            )));
        }
        if a.squares == 0 || a.squares > MAX_SQUARES {
            return Err(option_err(format!(
                "--squares {}: must be 1 to {MAX_SQUARES}",
                a.squares
            )));
        }
    }
    let lay = layout(&a, views.len())?;
    // The output is declared before any input is read: refused if it is one of the inputs (through
    // any path or link) or its folder does not exist; written only at the commit.
    let mut out = Outputs::new();
    for input in [
        Some(&a.mesh),
        a.function.as_ref(),
        a.map.as_ref(),
        a.texture_from.as_ref(),
    ]
    .into_iter()
    .flatten()
    {
        out.input(input);
    }
    out.declare(&a.output)?;

    let mesh = read_drawable(&a.mesh)?;
    let options = |width: u32, height: u32| RenderOptions {
        width,
        height,
        views: views.clone(),
        up,
        supersample: a.supersample,
        wireframe: a.wireframe.then_some(Wireframe {
            color: [40, 40, 40],
            half_width: 0.5,
        }),
        background: if a.transparent {
            Background::Transparent
        } else {
            Background::White
        },
        ..Default::default()
    };
    let name = |p: &Path| {
        p.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    let image = match (&a.map, &a.texture_from) {
        (Some(map), Some(target)) => {
            let mesh2 = read_drawable(target)?;
            let p2p = read_vertex_map(map, mesh.n_vertices(), mesh2.n_vertices(), a.one_based)?;
            let colors2 = texture(&mesh2, &a.texture, a.squares)?;
            let o = options(lay.panel_width, lay.panel_height);
            let target_title = format!("texture on {}", name(target));
            let source_title = format!("pulled back to {} through the map", name(&a.mesh));
            tofu_render::texture_transfer_row(
                (&target_title, &mesh2, &colors2),
                &mesh,
                &[(&source_title, &p2p)],
                &o,
            )
            .map_err(render_err)?
        }
        _ => {
            let o = options(lay.panel_width, lay.panel_height);
            let mut bar = None;
            let colors = match &a.function {
                Some(f) => {
                    let values = read_vector(f, Some(mesh.n_vertices()))?;
                    let map = if a.diverging {
                        ColorMap::Diverging
                    } else {
                        ColorMap::Viridis
                    };
                    let range = range.unwrap_or(if a.diverging {
                        ValueRange::Symmetric
                    } else {
                        ValueRange::Auto
                    });
                    let (lo, hi) = range
                        .resolve(&values)
                        .map_err(|e| CliError::new(format!("{}: {e}", f.display())))?;
                    if a.colorbar {
                        bar = Some(
                            tofu_render::colorbar(map, lo, hi, &name(f), o.width, COLORBAR_HEIGHT)
                                .map_err(render_err)?,
                        );
                    }
                    colorize(&values, map, ValueRange::Given(lo, hi)).map_err(render_err)?
                }
                None => vec![[200, 200, 200]; mesh.n_vertices()],
            };
            let im = tofu_render::render(&mesh, &colors, &o).map_err(render_err)?;
            match bar {
                Some(bar) => {
                    let bg = if a.transparent { [0; 4] } else { [255; 4] };
                    Image::vstack(&[im, bar], bg).map_err(render_err)?
                }
                None => im,
            }
        }
    };
    debug_assert_eq!((image.width(), image.height()), lay.output);
    let bytes = match format {
        PlotFormat::Png => image.to_png(),
        PlotFormat::Svg => image.to_svg().map(String::into_bytes),
    }
    .map_err(render_err)?;
    out.put(&a.output, bytes)?;
    out.commit()?;
    let note = format!(
        "wrote {} ({} x {})",
        a.output.display(),
        image.width(),
        image.height()
    );
    // The picture may be going to standard output: the note must not go into it.
    if is_stream(&a.output) {
        eprintln!("{note}");
    } else {
        println!("{note}");
    }
    Ok(())
}

/// The figure of `simplify --render` and `align --render`: each `(title, mesh, function)` panel
/// rendered (front and side views) with one colour range over all of them, then the diagrams
/// overlaid, then the energy against iteration (log scale if it spans more than a factor 30);
/// written as one PNG to `path` (typically the staged temporary of the command's commit step, so
/// nothing is printed here: the caller reports its outputs under their own names).
pub fn optimization_figure(
    panels: &[(&str, &TriMesh, &[f64])],
    diagrams: &[(&str, &Diagram)],
    energies: &[f64],
    path: &Path,
) -> Result<(), CliError> {
    let height = 480;
    let options = RenderOptions {
        width: 520,
        height: height - 70,
        views: vec![View::FRONT, View::new(60.0, 20.0).map_err(render_err)?],
        ..Default::default()
    };
    let row = tofu_render::function_row(
        panels,
        ColorMap::Viridis,
        ValueRange::Auto,
        &options,
        Some("function value"),
    )
    .map_err(render_err)?;
    let mut images = vec![row];
    let series: Vec<DiagramSeries> = diagrams
        .iter()
        .map(|(label, d)| DiagramSeries::from_diagram(*label, d))
        .collect();
    let mut dp = DiagramPlot::new(series).with_title("persistence diagrams");
    dp.width = height + 36;
    dp.height = height + 36;
    images.push(dp.to_image().map_err(render_err)?);
    // A log axis only when the energy falls by more than a factor 30 (below that, a log axis has
    // at most one labelled tick).
    let positive = energies.iter().copied().filter(|&e| e > 0.0);
    let (lo, hi) = positive.fold((f64::INFINITY, 0.0f64), |(l, h), e| (l.min(e), h.max(e)));
    let log = hi > 0.0 && hi / lo > 30.0;
    let mut ep = EnergyPlot::new(vec![EnergySeries::new("energy", energies.to_vec())])
        .with_title("energy against L-BFGS iteration");
    ep.log_y = log;
    ep.width = 520;
    ep.height = height + 36;
    images.push(ep.to_image().map_err(render_err)?);
    let figure = Image::hstack(&images, [255; 4]).map_err(render_err)?;
    figure.write_png(path).map_err(render_err)
}
