//! The drawing code at the edges of the numbers (issue 15): colour ranges whose width overflows,
//! degenerate and non-finite ranges, constant functions near the largest float, meshes at scales
//! near `1e308` and `1e-310`, sizes and marker radii beyond their limits. Every call runs under a
//! time bound (a thread and a timeout), so a hang fails its test instead of stalling the suite.

use proptest::prelude::*;
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;
use tofu_geometry::TriMesh;
use tofu_render::plot::diagram::MAX_POINT_RADIUS;
use tofu_render::plot::ticks::MAX_TICKS;
use tofu_render::plot::{text_image, MAX_FONT_SIZE};
use tofu_render::*;

/// Seconds any one call below may take (each takes milliseconds; the bound only catches hangs).
const BOUND: u64 = 30;

/// `f()` on its own thread; panics if it does not return within [`BOUND`] seconds or panics.
fn bounded<T: Send + 'static>(what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    match rx.recv_timeout(Duration::from_secs(BOUND)) {
        Ok(v) => v,
        Err(RecvTimeoutError::Timeout) => panic!("{what}: no answer within {BOUND} s (a hang)"),
        Err(RecvTimeoutError::Disconnected) => panic!("{what}: panicked"),
    }
}

/// The message of an error that must occur (without printing a whole image if it does not).
fn error_of<T>(r: Result<T, RenderError>, what: &str) -> String {
    match r {
        Ok(_) => panic!("{what}: accepted"),
        Err(e) => e.to_string(),
    }
}

fn near(p: [u8; 4], c: Rgb, tol: i32) -> bool {
    (0..3).all(|i| (p[i] as i32 - c[i] as i32).abs() <= tol)
}

#[test]
fn colour_bars_over_extreme_ranges_end_and_span_the_whole_map() {
    let ranges = [
        (-1e308, 1e308),
        (-f64::MAX, f64::MAX),
        (0.0, f64::MAX),
        (-f64::MAX, -1e308),
        (1e300, 1.0000000000001e300),
        (1.0, 1.0 + f64::EPSILON),
        (0.0, 5e-324),
        (-1e-310, 1e-310),
        (1e-320, 2e-320),
        (-3.0, 7.0),
    ];
    for (lo, hi) in ranges {
        for width in [160, 450] {
            let bar = bounded(&format!("colour bar [{lo:e}, {hi:e}]"), move || {
                colorbar(ColorMap::Viridis, lo, hi, "f.txt", width, 70)
            })
            .unwrap_or_else(|e| panic!("[{lo:e}, {hi:e}]: {e}"));
            assert_eq!((bar.width(), bar.height()), (width, 70));
            let row: Vec<[u8; 4]> = (0..width).map(|x| bar.get(x, 10).unwrap()).collect();
            assert!(
                row[..40].iter().any(|&p| near(p, viridis(0.0), 6)),
                "[{lo:e}, {hi:e}] at {width}: the low end is on the left: {:?}",
                &row[..40]
            );
            assert!(
                row[width as usize - 40..]
                    .iter()
                    .any(|&p| near(p, viridis(1.0), 6)),
                "[{lo:e}, {hi:e}] at {width}: the high end is on the right"
            );
            // Tick labels are drawn: dark pixels under the bar.
            let dark = (40..70)
                .flat_map(|y| (0..width).map(move |x| (x, y)))
                .filter(|&(x, y)| bar.get(x, y).unwrap()[0] < 100)
                .count();
            assert!(dark > 20, "[{lo:e}, {hi:e}] at {width}: tick labels");
        }
    }
}

#[test]
fn colour_bars_refuse_ranges_that_are_not_finite_with_low_below_high() {
    for (lo, hi) in [
        (1.0, 1.0),
        (2.0, 1.0),
        (f64::NAN, 1.0),
        (0.0, f64::NAN),
        (0.0, f64::INFINITY),
        (f64::NEG_INFINITY, 0.0),
    ] {
        let e = error_of(
            bounded("bad colour bar", move || {
                colorbar(ColorMap::Diverging, lo, hi, "", 300, 70)
            }),
            "bad colour bar",
        );
        assert!(e.contains("colour bar") && e.contains("range"), "{e}");
    }
}

fn extreme() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(f64::MAX),
        Just(-f64::MAX),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(-5e-324),
        Just(1e308),
        Just(-1e308),
        Just(1.0),
        proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO,
        (-1e6f64..1e6),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Any finite range gets 2 to MAX_TICKS increasing ticks inside it, increasing positions in
    /// [0, 1] equal to the overflow-free (v - lo) / (hi - lo), and pairwise different labels.
    #[test]
    fn ticks_of_any_finite_range_are_ordered_inside_and_distinct(
        a in extreme(),
        b in extreme(),
        min in 2usize..6,
    ) {
        prop_assume!(a != b);
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        let t = bounded("ticks", move || linear_ticks(lo, hi, min)).unwrap();
        let n = t.values.len();
        prop_assert!((2..=MAX_TICKS).contains(&n), "{n} ticks");
        prop_assert_eq!(t.positions.len(), n);
        prop_assert_eq!(t.labels.len(), n);
        for i in 0..n {
            let v = t.values[i];
            prop_assert!(v >= lo && v <= hi, "tick {} outside [{}, {}]", v, lo, hi);
            let p = t.positions[i];
            prop_assert!((0.0..=1.0).contains(&p), "position {}", p);
            prop_assert_eq!(p, unit_position(v, lo, hi));
            if i > 0 {
                prop_assert!(t.values[i - 1] < v);
                prop_assert!(t.positions[i - 1] < p);
                prop_assert!(t.labels[i - 1] != t.labels[i], "{:?}", t.labels);
            }
        }
    }

    /// colorize never gives NaN positions: the colour of v is map(t) with t in [0, 1] computed
    /// without overflow; the ends of the range get the ends of the map.
    #[test]
    fn colours_of_any_finite_range_follow_the_unit_position(
        a in extreme(),
        b in extreme(),
        v in extreme(),
    ) {
        prop_assume!(a != b);
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        let c = colorize(&[lo, v, hi], ColorMap::Viridis, ValueRange::Given(lo, hi)).unwrap();
        prop_assert_eq!(c[0], viridis(0.0));
        prop_assert_eq!(c[2], viridis(1.0));
        let t = unit_position(v, lo, hi);
        prop_assert!(!t.is_nan());
        prop_assert_eq!(c[1], viridis(t));
    }
}

#[test]
fn colours_over_a_range_wider_than_the_largest_float_are_exact() {
    // hi - lo overflows to infinity for all of these.
    assert_eq!(unit_position(0.0, -1e308, 1e308), 0.5);
    assert_eq!(unit_position(1e308, -1e308, 1e308), 1.0);
    assert_eq!(unit_position(-f64::MAX, -f64::MAX, f64::MAX), 0.0);
    let f = [-1e308, -5e307, 0.0, 5e307, 1e308];
    let c = colorize(&f, ColorMap::Viridis, ValueRange::Auto).unwrap();
    let want: Vec<Rgb> = [0.0, 0.25, 0.5, 0.75, 1.0].map(viridis).to_vec();
    assert_eq!(c, want);
    let c = colorize(&f, ColorMap::Diverging, ValueRange::Symmetric).unwrap();
    assert_eq!(c[2], [247, 247, 247], "0 is white at the centre");
    assert_eq!(c[0], diverging(0.0));
    assert_eq!(c[4], diverging(1.0));
    let c = colorize(
        &[0.0],
        ColorMap::Viridis,
        ValueRange::Given(-f64::MAX, f64::MAX),
    )
    .unwrap();
    assert_eq!(c[0], viridis(0.5));
}

#[test]
fn constant_functions_map_to_the_centre_at_any_magnitude() {
    for v in [0.0, 1.0, -7.5, 1e300, 1e308, -1e308, 1e-310, 5e-324] {
        let (lo, hi) = ValueRange::Auto.resolve(&[v, v, v]).unwrap();
        assert!(
            lo.is_finite() && hi.is_finite() && lo < hi,
            "{v}: [{lo}, {hi}]"
        );
        let c = colorize(&[v], ColorMap::Viridis, ValueRange::Auto).unwrap();
        assert_eq!(c[0], viridis(0.5), "{v}");
        // Symmetric: [-|v|, |v|], so v is an end (0 the centre).
        let c = colorize(&[v], ColorMap::Diverging, ValueRange::Symmetric).unwrap();
        let t = if v == 0.0 {
            0.5
        } else if v > 0.0 {
            1.0
        } else {
            0.0
        };
        assert_eq!(c[0], diverging(t), "{v}");
    }
    // At the very top the range cannot be centred on a finite number: v is the top end.
    let (lo, hi) = ValueRange::Auto.resolve(&[f64::MAX]).unwrap();
    assert!(lo < hi && hi == f64::MAX);
    let c = colorize(&[f64::MAX], ColorMap::Viridis, ValueRange::Auto).unwrap();
    assert_eq!(c[0], viridis(1.0));
    let c = colorize(&[-f64::MAX], ColorMap::Viridis, ValueRange::Auto).unwrap();
    assert_eq!(c[0], viridis(0.0));
}

/// `2^k`, exact for every `k` from -1074 to 1023 (`powi` is not: `2f64.powi(-1040)` is 0).
fn pow2(k: i32) -> f64 {
    (k as f64).exp2()
}

/// A tetrahedron-like patch with dyadic coordinates (so scaling by `2^k` is exact, subnormals too).
fn triangle(s: f64) -> TriMesh {
    TriMesh::new(
        vec![
            [-1.5 * s, -1.5 * s, 0.125 * s],
            [1.5 * s, -1.5 * s, -0.25 * s],
            [0.0, 1.5 * s, 0.375 * s],
            [0.25 * s, 0.125 * s, 1.0 * s],
        ],
        vec![[0, 1, 2], [0, 1, 3], [1, 2, 3]],
    )
    .unwrap()
}

#[test]
fn meshes_at_extreme_scales_render_as_at_unit_scale() {
    let options = RenderOptions {
        width: 90,
        height: 70,
        views: vec![View::FRONT, View::new(30.0, 20.0).unwrap()],
        ..Default::default()
    };
    let colors = [[200, 40, 40], [40, 200, 40], [40, 40, 200], [200, 200, 40]];
    let unit = render(&triangle(1.0), &colors, &options).unwrap();
    assert!(unit.distinct_colors() > 50);
    // Powers of two: the scaled meshes are the unit mesh exactly, and so must their pictures be.
    // 2^1023: coordinates about 1.3e308, differences overflow; 2^-1040: subnormal coordinates,
    // squares underflow to 0.
    for k in [1023, 1000, 500, -500, -1000, -1040] {
        let s = pow2(k);
        let mesh = triangle(s);
        let o = options.clone();
        let im = bounded(&format!("render at 2^{k}"), move || {
            render(&mesh, &colors, &o)
        })
        .unwrap_or_else(|e| panic!("2^{k}: {e}"));
        assert!(
            im == unit,
            "2^{k}: the picture differs from the unit-scale one"
        );
        let (c, r) = raster::bounding_sphere(&triangle(s), UpAxis::Y);
        let (c1, r1) = raster::bounding_sphere(&triangle(1.0), UpAxis::Y);
        assert_eq!(r, r1 * s, "2^{k}: radius");
        assert_eq!(c.map(|x| x / s), c1, "2^{k}: centre");
    }
}

#[test]
fn textures_at_extreme_scales_are_those_at_unit_scale() {
    let unit = triangle(1.0);
    for k in [1023, -1040] {
        let m = triangle(pow2(k));
        assert_eq!(
            texture::coordinate_colors(&m),
            texture::coordinate_colors(&unit),
            "2^{k}"
        );
        assert_eq!(
            texture::checkerboard_xyz(&m, 7, texture::CHECKER_COLORS).unwrap(),
            texture::checkerboard_xyz(&unit, 7, texture::CHECKER_COLORS).unwrap(),
            "2^{k}"
        );
    }
    let u = [-1e308, 0.0, 1e308];
    let v = [0.0, 0.0, 0.0];
    let c = texture::checkerboard_uv(&u, &v, 2, texture::CHECKER_COLORS).unwrap();
    // u at 0, 1/2, 1: cells 0, 1, 1.
    assert_eq!(
        c,
        vec![
            texture::CHECKER_COLORS[0],
            texture::CHECKER_COLORS[1],
            texture::CHECKER_COLORS[1]
        ]
    );
}

#[test]
fn checkerboards_refuse_square_counts_beyond_the_limit() {
    let m = triangle(1.0);
    for squares in [0, texture::MAX_SQUARES + 1, usize::MAX] {
        let e = texture::checkerboard_xyz(&m, squares, texture::CHECKER_COLORS)
            .unwrap_err()
            .to_string();
        assert!(e.contains(&squares.to_string()), "{e}");
        assert!(
            texture::checkerboard_uv(&[0.0], &[0.0], squares, texture::CHECKER_COLORS).is_err()
        );
        assert!(texture::checkered_coordinates(&m, squares, 0.5).is_err());
    }
    assert!(texture::checkerboard_xyz(&m, texture::MAX_SQUARES, texture::CHECKER_COLORS).is_ok());
}

#[test]
fn images_beyond_the_pixel_limit_are_refused_before_allocation() {
    use tofu_render::image::{MAX_PIXELS, MAX_SIDE};
    let e = Image::filled(MAX_SIDE, MAX_SIDE, [0; 4])
        .unwrap_err()
        .to_string();
    assert!(e.contains(&MAX_PIXELS.to_string()), "{e}");
    assert!(Image::filled(MAX_SIDE, (MAX_PIXELS / MAX_SIDE as u64) as u32, [0; 4]).is_ok());
    // A PNG whose header claims 16384 x 16384 is refused from the header.
    let png = Image::filled(1, 1, [1, 2, 3, 255])
        .unwrap()
        .to_png()
        .unwrap();
    let lying = with_ihdr_size(&png, MAX_SIDE, MAX_SIDE);
    let e = Image::from_png(&lying).unwrap_err().to_string();
    assert!(e.contains("16384 x 16384"), "{e}");
}

/// The PNG with its IHDR width and height replaced (and the chunk's CRC recomputed).
fn with_ihdr_size(png: &[u8], w: u32, h: u32) -> Vec<u8> {
    let mut out = png.to_vec();
    // Signature (8), length (4), "IHDR" (4), then width and height.
    assert_eq!(&out[12..16], b"IHDR");
    out[16..20].copy_from_slice(&w.to_be_bytes());
    out[20..24].copy_from_slice(&h.to_be_bytes());
    let crc = crc32(&out[12..29]);
    out[29..33].copy_from_slice(&crc.to_be_bytes());
    out
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

#[test]
fn plots_whose_axis_width_overflows_are_refused_not_hung() {
    let d = DiagramPlot::new(vec![DiagramSeries::from_coordinates(
        "wide",
        &[[0.85e308, -0.85e308], [0.1, 0.0]],
    )]);
    let e = error_of(bounded("diagram", move || d.to_image()), "diagram");
    assert!(e.contains("persistence diagram"), "{e}");
    let p = EnergyPlot::new(vec![EnergySeries::new("e", vec![0.85e308, -0.85e308])]);
    let e = error_of(bounded("energy", move || p.to_image()), "energy");
    assert!(e.contains("energy plot"), "{e}");
    // A constant energy of any size is drawn (a band of +-0.5 vanished at 1e305, and the error
    // printed both ends in 306 digits).
    for c in [9.9e305, -3e307, 1e-300, 0.0] {
        let p = EnergyPlot::new(vec![EnergySeries::new("e", vec![c, c, c])]);
        assert!(bounded("energy", move || p.to_image()).is_ok(), "{c}");
    }
    // Up to the limit, wide diagrams are drawn.
    let d = DiagramPlot::new(vec![DiagramSeries::from_coordinates(
        "wide",
        &[[0.7e308, -0.7e308]],
    )]);
    assert!(bounded("diagram", move || d.to_image()).is_ok());
}

#[test]
fn marker_radii_and_font_sizes_beyond_their_limits_are_refused() {
    let series = vec![DiagramSeries::from_coordinates("d", &[[1.0, 0.0]])];
    for r in [MAX_POINT_RADIUS + 1, i32::MAX as u32, u32::MAX] {
        let mut d = DiagramPlot::new(series.clone());
        d.point_radius = r;
        let e = error_of(bounded("radius", move || d.to_image()), "radius");
        assert!(e.contains("radius"), "{e}");
    }
    let mut d = DiagramPlot::new(series);
    d.point_radius = MAX_POINT_RADIUS;
    assert!(bounded("radius", move || d.to_image()).is_ok());
    for size in [MAX_FONT_SIZE * 2.0, 1e6, f64::INFINITY, f64::NAN, 0.0, -1.0] {
        let e = error_of(
            bounded("font", move || text_image("x", 200, 40, size)),
            "font",
        );
        assert!(e.contains("font size"), "{e}");
    }
}

#[test]
fn view_and_file_name_errors_say_what_is_wrong() {
    let e = View::parse("0,91").unwrap_err().to_string();
    assert!(e.contains("'0,91'") && e.contains("[-90, 90]"), "{e}");
    for bad in ["nan,0", "inf,0", "0,-inf", "1e400,0"] {
        let e = View::parse(bad).unwrap_err().to_string();
        assert!(
            e.contains(&format!("'{bad}'")) && e.contains("finite"),
            "{e}"
        );
    }
    let e = PlotFormat::from_path(std::path::Path::new("a/r.jpg"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("r.jpg") && e.contains("'.jpg'") && e.contains(".png or .svg"),
        "{e}"
    );
}

#[test]
fn an_image_as_svg_holds_its_png() {
    let dir = tempfile::tempdir().unwrap();
    let im = render(
        &triangle(1.0),
        &[[9, 99, 199]; 4],
        &RenderOptions {
            width: 40,
            height: 30,
            ..Default::default()
        },
    )
    .unwrap();
    let svg = im.to_svg().unwrap();
    assert!(svg.contains("width=\"40\" height=\"30\""), "{svg}");
    let start = svg.find("href=\"data:image/png;base64,").unwrap() + 28;
    let end = start + svg[start..].find('"').unwrap();
    use base64::Engine;
    let png = base64::engine::general_purpose::STANDARD
        .decode(&svg[start..end])
        .unwrap();
    assert_eq!(Image::from_png(&png).unwrap(), im);
    let p = dir.path().join("a.SVG");
    im.write(&p).unwrap();
    assert_eq!(std::fs::read_to_string(&p).unwrap(), svg);
    let p = dir.path().join("a.png");
    im.write(&p).unwrap();
    assert_eq!(Image::from_png(&std::fs::read(&p).unwrap()).unwrap(), im);
    let p = dir.path().join("a.jpg");
    assert!(im.write(&p).is_err());
    assert!(!p.exists());
}
