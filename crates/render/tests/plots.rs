//! Plots: sizes, not blank, the series' colours and labels present, the markers counted in the SVG,
//! and text drawn from the embedded font.

use tofu_persistence::{Diagram, Filtration, PersistencePoint};
use tofu_render::*;

fn has_color(im: &Image, c: Rgb) -> bool {
    im.pixels()
        .iter()
        .any(|p| p[0] == c[0] && p[1] == c[1] && p[2] == c[2])
}

fn two_diagrams() -> Vec<DiagramSeries> {
    let d = Diagram {
        points: vec![
            PersistencePoint {
                birth: 1.0,
                death: -0.5,
                birth_vertex: 0,
                death_vertex: 9,
                essential: true,
            },
            PersistencePoint {
                birth: 0.8,
                death: 0.1,
                birth_vertex: 3,
                death_vertex: 4,
                essential: false,
            },
            PersistencePoint {
                birth: 0.4,
                death: 0.3,
                birth_vertex: 5,
                death_vertex: 6,
                essential: false,
            },
        ],
        filtration: Filtration::Superlevel,
    };
    vec![
        DiagramSeries::from_diagram("HKS", &d),
        DiagramSeries::from_coordinates(
            "simplified",
            &[
                [0.9, 0.0],
                [0.5, 0.45],
                [0.2, 0.1],
                [0.7, f64::NEG_INFINITY],
            ],
        ),
    ]
}

#[test]
fn diagram_png_has_its_size_colours_and_text() {
    let plot = DiagramPlot::new(two_diagrams()).with_title("diagrams");
    let im = plot.to_image().unwrap();
    assert_eq!((im.width(), im.height()), (520, 520));
    assert!(
        im.distinct_colors() > 20,
        "{} colours",
        im.distinct_colors()
    );
    assert!(has_color(&im, qualitative(0)) && has_color(&im, qualitative(1)));
    // The title's glyphs come from the embedded DejaVu: dark pixels in the top band.
    let dark_top = (0..30u32)
        .flat_map(|y| (0..520u32).map(move |x| (x, y)))
        .filter(|&(x, y)| im.get(x, y).unwrap()[0] < 100)
        .count();
    assert!(dark_top > 30, "no title text ({dark_top} dark pixels)");
    let untitled = DiagramPlot::new(two_diagrams()).to_image().unwrap();
    assert_ne!(untitled, im);
    let png = plot.to_png().unwrap();
    assert_eq!(Image::from_png(&png).unwrap(), im);
}

#[test]
fn diagram_svg_has_the_legend_and_one_marker_per_point() {
    let svg = DiagramPlot::new(two_diagrams()).to_svg().unwrap();
    assert!(svg.starts_with("<svg") || svg.contains("<svg"));
    assert!(
        svg.contains("HKS (3 points)")
            && svg.contains("simplified (4 points)")
            && svg.contains("essential")
    );
    assert!(svg.contains("\nbirth\n") && svg.contains("\ndeath\n"));
    // Circles: 2 + 3 finite non-essential points, plus one legend marker per diagram.
    assert_eq!(svg.matches("<circle").count(), 5 + 2);
    // Essential points are triangles (outline + fill) plus the legend's: 2 * 2 + 1 polygons at least.
    assert!(svg.matches("<polygon").count() >= 5);
}

#[test]
fn plots_write_png_or_svg_by_extension_atomically() {
    let dir = tempfile::tempdir().unwrap();
    let plot = DiagramPlot::new(two_diagrams());
    plot.write(&dir.path().join("d.png")).unwrap();
    plot.write(&dir.path().join("d.svg")).unwrap();
    let png = std::fs::read(dir.path().join("d.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"));
    let svg = std::fs::read_to_string(dir.path().join("d.svg")).unwrap();
    assert!(svg.contains("<svg"));
    assert!(matches!(
        plot.write(&dir.path().join("d.jpg")),
        Err(RenderError::InvalidInput(_))
    ));
    assert!(matches!(
        plot.write(&dir.path().join("missing/d.png")),
        Err(RenderError::Io { .. })
    ));
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn bad_diagrams_are_errors() {
    let mut s = DiagramSeries::from_coordinates("bad", &[[0.5, 0.1], [f64::NAN, 0.0]]);
    let e = DiagramPlot::new(vec![s.clone()])
        .to_image()
        .unwrap_err()
        .to_string();
    assert!(e.contains("'bad'") && e.contains("point 1"), "{e}");
    s.points.pop();
    assert!(
        DiagramPlot::new(vec![s]).to_image().is_err(),
        "flags and points differ in length"
    );
    // An empty plot is still a plot (axes only).
    let empty = DiagramPlot::new(vec![]).to_image().unwrap();
    assert!(empty.distinct_colors() > 2);
    let tiny = DiagramPlot {
        width: 0,
        ..DiagramPlot::new(vec![])
    };
    assert!(tiny.to_image().is_err());
}

#[test]
fn error_curves_have_legend_axes_and_one_line_per_method() {
    let th: Vec<f64> = (0..=25).map(|i| i as f64 * 0.01).collect();
    let a: Vec<f64> = th.iter().map(|t| (t * 8.0).min(1.0)).collect();
    let b: Vec<f64> = th.iter().map(|t| (t * 4.0).min(1.0)).collect();
    let plot = ErrorCurvePlot::new(vec![
        CurveSeries::new("ZoomOut", th.clone(), a),
        CurveSeries::new("ICP", th.clone(), b),
    ]);
    let im = plot.to_image().unwrap();
    assert_eq!((im.width(), im.height()), (600, 440));
    assert!(has_color(&im, qualitative(0)) && has_color(&im, qualitative(1)));
    let svg = plot.to_svg().unwrap();
    assert!(
        svg.contains("ZoomOut") && svg.contains("ICP") && svg.contains("geodesic error threshold")
    );
    assert!(svg.contains("fraction of vertices"));
    // One polyline per method plus one legend line each.
    assert!(svg.matches("<polyline").count() >= 4);
    let bad = ErrorCurvePlot::new(vec![CurveSeries::new("x", th, vec![0.0; 3])]);
    assert!(bad.to_image().unwrap_err().to_string().contains("'x'"));
}

#[test]
fn energy_plots_linear_and_log() {
    let e: Vec<f64> = (0..40).map(|i| 5.0 * 0.8f64.powi(i)).collect();
    let mut with_zero = e.clone();
    with_zero.push(0.0);
    let lin = EnergyPlot::new(vec![EnergySeries::new("Pers_k", e.clone())]);
    let log = EnergyPlot::new(vec![
        EnergySeries::new("Pers_k", with_zero),
        EnergySeries::new("W2", e),
    ])
    .log();
    for p in [&lin, &log] {
        let im = p.to_image().unwrap();
        assert_eq!((im.width(), im.height()), (600, 400));
        assert!(has_color(&im, qualitative(0)));
        let svg = p.to_svg().unwrap();
        assert!(svg.contains("Pers_k") && svg.contains("iteration") && svg.contains("energy"));
    }
    assert_ne!(
        lin.to_image().unwrap(),
        EnergyPlot {
            log_y: true,
            ..lin.clone()
        }
        .to_image()
        .unwrap()
    );
    let bad = EnergyPlot::new(vec![EnergySeries::new("e", vec![1.0, f64::INFINITY])]);
    assert!(bad
        .to_image()
        .unwrap_err()
        .to_string()
        .contains("iteration 1"));
}

mod robustness {
    use super::*;
    use proptest::prelude::*;

    fn value() -> impl Strategy<Value = f64> {
        prop_oneof![
            -10.0f64..10.0,
            Just(0.0),
            Just(1e300),
            Just(-1e300),
            Just(1e-300),
            Just(f64::NEG_INFINITY),
            Just(f64::INFINITY),
            Just(f64::NAN),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(40))]
        /// Whatever the data and size, a plot is drawn or refused with an error, never a panic.
        #[test]
        fn plots_never_panic(
            pts in prop::collection::vec((value(), value()), 0..12),
            w in 0u32..700,
            h in 0u32..500,
            log in any::<bool>(),
        ) {
            let coords: Vec<[f64; 2]> = pts.iter().map(|&(a, b)| [a, b]).collect();
            let d = DiagramPlot { width: w, height: h, ..DiagramPlot::new(vec![DiagramSeries::from_coordinates("d", &coords)]) };
            let _ = d.to_image();
            let _ = d.to_svg();
            let ys: Vec<f64> = pts.iter().map(|p| p.1).collect();
            let xs: Vec<f64> = (0..ys.len()).map(|i| i as f64 * 0.02).collect();
            let c = ErrorCurvePlot { width: w, height: h, ..ErrorCurvePlot::new(vec![CurveSeries::new("c", xs, ys.clone())]) };
            let _ = c.to_image();
            let e = EnergyPlot { width: w, height: h, log_y: log, ..EnergyPlot::new(vec![EnergySeries::new("e", ys)]) };
            let _ = e.to_image();
        }
    }

    /// Found by `plots_never_panic` in CI: a log axis over about 300 decades sent plotters' key points
    /// into an endless loop. The axis now stops `MAX_DECADES` below the largest energy.
    #[test]
    fn log_energy_over_three_hundred_decades_is_drawn() {
        for low in [1e-290, 1e-300, 1e-320, f64::MIN_POSITIVE] {
            let e = EnergyPlot {
                width: 200,
                height: 150,
                ..EnergyPlot::new(vec![EnergySeries::new("e", vec![1.0, 0.5, low])]).log()
            };
            let img = e.to_image().unwrap();
            assert_eq!((img.width(), img.height()), (200, 150));
        }
        // Both ends far out: 1e300 down to 1e-300.
        let e = EnergyPlot::new(vec![EnergySeries::new("e", vec![1e300, 1e-300])]).log();
        assert!(e.to_image().is_ok());
    }

    #[test]
    fn small_plots_are_refused() {
        let d = DiagramPlot {
            width: 100,
            height: 100,
            ..DiagramPlot::new(vec![])
        };
        assert!(d.to_image().unwrap_err().to_string().contains("at least"));
    }
}
