//! The HTML report: captions, images as data URIs, tables, escaping, no URL, atomic write.

use tofu_render::*;

fn sample() -> Report {
    let im = Image::filled(4, 3, [10, 20, 30, 255]).unwrap();
    let svg = DiagramPlot::new(vec![DiagramSeries::from_coordinates("d", &[[1.0, 0.0]])])
        .to_svg()
        .unwrap();
    Report::new("tofu <demo>")
        .intro("What the run did.")
        .section(
            Section::new("Simplification", "Only the most prominent maximum is kept.")
                .image("the function before and after", &im)
                .unwrap()
                .key_values([("energy", "1.0e-3"), ("iterations", "42")])
                .pre("L-BFGS: converged"),
        )
        .section(
            Section::new("Diagrams", "Both diagrams overlaid & compared.")
                .svg(svg)
                .table(
                    vec!["method".into(), "mean error".into()],
                    vec![vec!["ZoomOut".into(), "0.031".into()]],
                )
                .text("a < b"),
        )
}

#[test]
fn the_report_is_self_contained_and_shows_its_captions() {
    let html = sample().to_html();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.contains("<title>tofu &lt;demo&gt;</title>"));
    assert!(html.contains("Only the most prominent maximum is kept."));
    assert!(html.contains("Both diagrams overlaid &amp; compared."));
    assert!(
        html.contains("src=\"data:image/png;base64,iVBORw0KGgo"),
        "PNG as a data URI"
    );
    assert!(html.contains("<td>iterations</td><td>42</td>"));
    assert!(html.contains("<th>mean error</th>"));
    assert!(html.contains("<pre>L-BFGS: converged</pre>"));
    assert!(html.contains("<p>a &lt; b</p>"));
    assert!(html.contains("<svg") && html.contains("</svg>"));
    // Nothing to fetch: no URL at all, no external stylesheet or script.
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "a URL in the report"
    );
    assert!(!html.contains("<script") && !html.contains("<link"));
    // The embedded PNG decodes back to the image.
    let start = html.find("base64,").unwrap() + 7;
    let end = start + html[start..].find('"').unwrap();
    use base64::Engine;
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(&html[start..end])
        .unwrap();
    assert_eq!(
        Image::from_png(&bytes).unwrap().get(0, 0),
        Some([10, 20, 30, 255])
    );
}

#[test]
fn the_report_is_written_atomically() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("report.html");
    sample().write(&path).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), sample().to_html());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no temporary file left"
    );
    let missing = dir.path().join("no/such/dir/report.html");
    assert!(matches!(
        sample().write(&missing),
        Err(RenderError::Io { .. })
    ));
    assert!(!missing.exists());
    // A PNG file can be embedded from disk; a non-PNG cannot.
    let png = dir.path().join("a.png");
    Image::filled(2, 2, [0, 0, 0, 255])
        .unwrap()
        .write_png(&png)
        .unwrap();
    assert!(Section::new("a", "b").png_file("alt", &png).is_ok());
    assert!(Section::new("a", "b").png_file("alt", &path).is_err());
    assert!(Section::new("a", "b")
        .png_file("alt", &dir.path().join("none.png"))
        .is_err());
}
