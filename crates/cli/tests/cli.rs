//! The `tofu` binary end to end: outputs on procedural meshes, and bad input giving one clear line,
//! a non-zero exit code and no output file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use tofu_geometry::shapes::bumpy_sphere;

fn tofu(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tofu"))
        .args(args)
        .output()
        .expect("the tofu binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn write_mesh(dir: &Path, name: &str, seed: u64) -> PathBuf {
    let p = dir.join(name);
    tofu_geometry::io::write_off(&p, &bumpy_sphere(3, 4, seed)).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A two-shape benchmark folder `dir/data` (two bumpy spheres on one icosphere, `s1` and `s2`,
/// identity ground truth) and a pairs file `dir/pairs.txt` holding `pairs`.
fn bench_dataset(dir: &Path, pairs: &str) -> (PathBuf, PathBuf) {
    let data = dir.join("data");
    std::fs::create_dir(&data).unwrap();
    tofu_geometry::io::write_off(&data.join("s1.off"), &bumpy_sphere(3, 4, 21)).unwrap();
    tofu_geometry::io::write_off(&data.join("s2.off"), &bumpy_sphere(3, 4, 22)).unwrap();
    let file = dir.join("pairs.txt");
    std::fs::write(&file, pairs).unwrap();
    (data, file)
}

#[test]
fn info_reports_a_closed_sphere() {
    let dir = tempfile::tempdir().unwrap();
    let m = write_mesh(dir.path(), "a.off", 1);
    let o = tofu(&["info", s(&m), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["euler_characteristic"], 2);
    assert_eq!(v["n_components"], 1);
    assert_eq!(v["n_boundary_edges"], 0);
}

#[test]
fn persistence_csv_and_distance_to_itself() {
    let dir = tempfile::tempdir().unwrap();
    let m = write_mesh(dir.path(), "a.off", 2);
    let d = dir.path().join("d.csv");
    let o = tofu(&["persistence", s(&m), "--hks", "0.01", "-o", s(&d)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&d).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("birth,death,birth_vertex,death_vertex"));
    let pts: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert!(pts.len() >= 2, "a bumpy sphere has several maxima");
    // Most persistent first.
    for w in pts.windows(2) {
        assert!(w[0][0] - w[0][1] >= w[1][0] - w[1][1]);
    }
    let o = tofu(&["distance", s(&d), s(&d)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o).trim(), "distance: 0");
    let matching = dir.path().join("m.csv");
    let o = tofu(&[
        "distance",
        s(&d),
        s(&d),
        "--wasserstein",
        "2",
        "--matching",
        s(&matching),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o).trim(), "distance: 0");
    assert!(std::fs::read_to_string(&matching)
        .unwrap()
        .starts_with("a,b,cost"));
}

#[test]
fn distance_of_hand_written_diagrams() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.csv");
    let b = dir.path().join("b.csv");
    std::fs::write(&a, "birth,death\n1.0,0.0\n").unwrap();
    std::fs::write(&b, "birth,death\n").unwrap();
    // The point (1, 0) is 0.5 from the diagonal in L-infinity.
    let o = tofu(&["distance", s(&a), s(&b)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o).trim(), "distance: 0.5");
    // ... and 1/sqrt(2) in L2 for W1.
    let o = tofu(&[
        "distance",
        s(&a),
        s(&b),
        "--wasserstein",
        "1",
        "--ground",
        "2",
    ]);
    let v: f64 = stdout(&o)
        .trim()
        .trim_start_matches("distance: ")
        .parse()
        .unwrap();
    assert!((v - 0.5f64.sqrt()).abs() < 1e-12);
}

#[test]
fn simplify_and_align_write_functions() {
    let dir = tempfile::tempdir().unwrap();
    let m1 = write_mesh(dir.path(), "a.off", 3);
    let m2 = write_mesh(dir.path(), "b.off", 4);
    let out = dir.path().join("simple.txt");
    let o = tofu(&[
        "simplify",
        s(&m1),
        "--hks",
        "0.01",
        "-k",
        "30",
        "-o",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("L-BFGS"));
    let values = std::fs::read_to_string(&out).unwrap();
    assert_eq!(values.lines().count(), bumpy_sphere(3, 4, 3).n_vertices());
    let out2 = dir.path().join("aligned.npy");
    let o = tofu(&[
        "align",
        s(&m1),
        "hks:0.01",
        s(&m2),
        "hks:0.01",
        "-k",
        "30",
        "-o",
        s(&out2),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("bottleneck distance to the target"));
    assert!(out2.exists());
}

#[test]
fn basis_and_descriptor_write_npy() {
    let dir = tempfile::tempdir().unwrap();
    let m = write_mesh(dir.path(), "a.off", 5);
    let b = dir.path().join("basis.npy");
    let e = dir.path().join("evals.txt");
    let o = tofu(&[
        "basis",
        s(&m),
        "-k",
        "12",
        "-o",
        s(&b),
        "--eigenvalues",
        s(&e),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&e).unwrap().lines().count(), 12);
    let h = dir.path().join("hks.npy");
    let o = tofu(&[
        "descriptor",
        s(&m),
        "--hks",
        "0.01,0.1",
        "-k",
        "20",
        "-o",
        s(&h),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let w = dir.path().join("wks.txt");
    let o = tofu(&["descriptor", s(&m), "--wks", "5", "-k", "20", "-o", s(&w)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let first = std::fs::read_to_string(&w).unwrap();
    assert_eq!(first.lines().next().unwrap().split_whitespace().count(), 5);
}

/// Every bad input: exit code non-zero, one line starting with `error:` that names the culprit, and
/// no output file left behind.
#[test]
fn bad_input_fails_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let m = write_mesh(dir.path(), "a.off", 6);
    let bad_mesh = dir.path().join("bad.off");
    std::fs::write(&bad_mesh, "OFF\n3 1 0\n0 0 0\n1 0 0\n").unwrap();
    let short_fn = dir.path().join("short.txt");
    std::fs::write(&short_fn, "1\n2\n3\n").unwrap();
    let nan_fn = dir.path().join("nan.txt");
    let n = bumpy_sphere(3, 4, 6).n_vertices();
    let mut text: String = (0..n).map(|i| format!("{i}\n")).collect();
    text = text.replacen("7\n", "nan\n", 1);
    std::fs::write(&nan_fn, text).unwrap();
    let bad_diagram = dir.path().join("bad.csv");
    std::fs::write(&bad_diagram, "birth,death\n1.0,zero\n").unwrap();
    let good_diagram = dir.path().join("good.csv");
    std::fs::write(&good_diagram, "birth,death\n1.0,0.0\n").unwrap();
    let out = dir.path().join("out.csv");
    let match_dir = dir.path().join("m");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["persistence", s(&bad_mesh), "--hks", "0.01", "-o", s(&out)],
            "bad.off",
        ),
        (
            vec!["persistence", "missing.off", "--hks", "0.01", "-o", s(&out)],
            "missing.off",
        ),
        (
            vec![
                "persistence",
                s(&m),
                "--function",
                s(&short_fn),
                "-o",
                s(&out),
            ],
            "short.txt",
        ),
        (
            vec![
                "persistence",
                s(&m),
                "--function",
                s(&nan_fn),
                "-o",
                s(&out),
            ],
            "nan.txt",
        ),
        (
            vec!["persistence", s(&m), "--hks", "0", "-o", s(&out)],
            "HKS time",
        ),
        (
            vec![
                "distance",
                s(&bad_diagram),
                s(&bad_diagram),
                "--matching",
                s(&out),
            ],
            "line 2",
        ),
        (
            vec![
                "distance",
                s(&bad_diagram),
                s(&bad_diagram),
                "--wasserstein",
                "2",
            ],
            "bad.csv",
        ),
        (
            vec![
                "distance",
                s(&good_diagram),
                s(&good_diagram),
                "--wasserstein",
                "0.5",
                "--matching",
                s(&out),
            ],
            "order",
        ),
        (
            vec![
                "distance",
                s(&good_diagram),
                s(&good_diagram),
                "--wasserstein",
                "2",
                "--ground",
                "x",
            ],
            "--ground",
        ),
        (vec!["info", "mesh.stl"], "mesh.stl"),
        (
            vec![
                "align",
                s(&m),
                "hks:0.01",
                s(&bad_mesh),
                "hks:0.01",
                "-o",
                s(&out),
            ],
            "bad.off",
        ),
        (
            vec!["eval", s(&m), s(&m), "--map", s(&short_fn)],
            "short.txt",
        ),
        (
            vec!["match", s(&m), s(&bad_mesh), "-o", s(&match_dir)],
            "bad.off",
        ),
        (
            vec![
                "simplify",
                s(&m),
                "--hks",
                "0.01",
                "-k",
                "100000",
                "-o",
                s(&out),
            ],
            "k",
        ),
        (vec!["basis", s(&m), "-k", "0", "-o", s(&out)], "k"),
    ];
    for (args, needle) in cases {
        let o = tofu(&args);
        assert!(!o.status.success(), "{args:?} succeeded");
        let err = stderr(&o);
        // One `error:` line (clap adds a hint line after its own errors).
        let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error: ")).collect();
        assert_eq!(errors.len(), 1, "{args:?}: stderr {err:?}");
        let last = errors[0];
        assert!(
            last.contains(needle),
            "{args:?}: '{last}' does not mention '{needle}'"
        );
        assert!(!out.exists(), "{args:?} left {out:?} behind");
        assert!(
            !match_dir.join("p2p_21.txt").exists(),
            "{args:?} wrote a map"
        );
    }
}

/// `match`, `eval` and `bench` on two bumpy spheres built on the same icosphere: vertex i of one
/// corresponds to vertex i of the other (identity ground truth), and a shuffled copy whose ground
/// truth is the shuffle.
#[test]
fn match_eval_and_bench_on_procedural_shapes() {
    let dir = tempfile::tempdir().unwrap();
    let a = bumpy_sphere(3, 4, 21);
    let n = a.n_vertices();
    let order: Vec<usize> = (0..n).map(|i| (i * 37 + 11) % n).collect();
    let shuffled = a.permuted(&order).unwrap();
    let pa = dir.path().join("a.off");
    let pb = dir.path().join("b.off");
    tofu_geometry::io::write_off(&pa, &a).unwrap();
    tofu_geometry::io::write_off(&pb, &shuffled).unwrap();
    // MESH1 = a (target), MESH2 = b (source): p2p_21[y] is the vertex of a for vertex y of b.
    let out = dir.path().join("m");
    let o = tofu(&[
        "match",
        s(&pa),
        s(&pb),
        "-k",
        "20",
        "--zoomout-to",
        "40",
        "--refine",
        "zoomout",
        "-o",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let p2p: Vec<usize> = std::fs::read_to_string(out.join("p2p_21.txt"))
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    assert_eq!(p2p.len(), n);
    let fmap = std::fs::read_to_string(out.join("fmap_12.txt")).unwrap();
    assert_eq!(fmap.lines().count(), 40);
    // Ground truth of the map b -> a: vertex y of b is vertex order[y] of a.
    let gt = dir.path().join("gt.txt");
    std::fs::write(
        &gt,
        order.iter().map(|v| format!("{v}\n")).collect::<String>(),
    )
    .unwrap();
    let curve = dir.path().join("curve.csv");
    let o = tofu(&[
        "eval",
        s(&pb),
        s(&pa),
        "--map",
        s(&out.join("p2p_21.txt")),
        "--gt",
        s(&gt),
        "--curve",
        s(&curve),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e: f64 = stdout(&o)
        .trim()
        .trim_start_matches("mean error: ")
        .parse()
        .unwrap();
    // A shuffled copy is an exact isometry: the refined map recovers the shuffle (measured: 0).
    assert!(e < 1e-3, "mean error {e}");
    assert!(std::fs::read_to_string(&curve)
        .unwrap()
        .starts_with("threshold,fraction"));

    // bench: two bumpy spheres on one icosphere, identity ground truth.
    let (data, pairs) = bench_dataset(
        dir.path(),
        "# source target category\ns1 s2 near\ns2 s1 near\n",
    );
    let bench_out = dir.path().join("bench");
    let o = tofu(&[
        "bench",
        "--data",
        s(&data),
        "--pairs",
        s(&pairs),
        "-k",
        "20",
        "--zoomout-to",
        "30",
        "--descriptor-k",
        "30",
        "--landmark-template",
        "0",
        "-o",
        s(&bench_out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(bench_out.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["pairs"], 2);
    for m in ["init", "icp", "zoomout"] {
        let e = summary["methods"][m]["mean_error"].as_f64().unwrap();
        assert!(e.is_finite() && e >= 0.0, "{m}: {e}");
        assert!(summary["methods"][m]["by_category"]["near"].is_number());
    }
    let curves = std::fs::read_to_string(bench_out.join("curves.csv")).unwrap();
    assert!(curves.starts_with("threshold,init,icp,zoomout"));
    let plot = tofu_render::Image::from_png(&std::fs::read(bench_out.join("curves.png")).unwrap())
        .unwrap();
    assert!(plot.distinct_colors() > 20);
    let html = std::fs::read_to_string(bench_out.join("report.html")).unwrap();
    for text in [
        "Mean geodesic error",
        "near",
        "zoomout",
        "data:image/png;base64,",
    ] {
        assert!(html.contains(text), "{text}");
    }
    assert_eq!(
        std::fs::read_to_string(bench_out.join("pairs.csv"))
            .unwrap()
            .lines()
            .count(),
        1 + 2 * 3
    );
}

/// The topological refinement methods run in `bench` and `match` like the others, with settings after
/// colons, and a bad setting is an error naming it, with nothing written.
#[test]
fn topo_methods_in_bench_and_match() {
    let dir = tempfile::tempdir().unwrap();
    let (data, pairs) = bench_dataset(dir.path(), "s1 s2 near\n");
    let bench = |methods: &str, out: &Path| {
        tofu(&[
            "bench",
            "--data",
            s(&data),
            "--pairs",
            s(&pairs),
            "-k",
            "20",
            "--zoomout-to",
            "30",
            "--descriptor-k",
            "30",
            "--landmark-template",
            "0",
            "--methods",
            methods,
            "-o",
            s(out),
        ])
    };
    let out = dir.path().join("bench");
    let methods =
        "init,proj:rounds=2:regions=3,topo:rounds=2:regions=3,topo+zoomout:rounds=2:regions=3,\
         topo:rounds=2:regions=3:pick=1,topo+zoomout:rounds=2:regions=3:pick=1,\
         topo+zoomout:rounds=2:regions=3:pick=class,topo+zoomout:rounds=2:regions=3:pick=flip,\
         zoomout,topo+zoomout:rounds=2:regions=3:seed=1,topo+zoomout:rounds=2:regions=3:seed=2,\
         topo+zoomout:rounds=2:regions=3:draws=3,topo:rounds=2:regions=3:draws=2,\
         topo+zoomout:rounds=2:regions=3:pick=orient,topo+zoomout:rounds=2:regions=3:pick=energy,\
         topo:rounds=2:regions=3:pick=energy,topo:rounds=2:regions=3:pick=energy:draws=2,\
         topo:rounds=2:regions=3:seed=1";
    let o = bench(methods, &out);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for m in methods.split(',') {
        let e = summary["methods"][m]["mean_error"].as_f64().unwrap();
        assert!(e.is_finite() && e >= 0.0, "{m}: {e}");
    }
    let curves = std::fs::read_to_string(out.join("curves.csv")).unwrap();
    assert!(
        curves.starts_with(&format!("threshold,{methods}")),
        "{curves}"
    );
    // `draws=3` (seed 0: region seeds 0, 1, 2) returns one of its candidates: a single draw with
    // seed 0, 1 or 2, or plain ZoomOut.
    let pairs_csv = std::fs::read_to_string(out.join("pairs.csv")).unwrap();
    let error_of = |method: &str| -> f64 {
        let row = pairs_csv
            .lines()
            .find(|l| l.split(',').nth(3) == Some(method))
            .unwrap_or_else(|| panic!("no row for {method}"));
        row.split(',').nth(4).unwrap().parse().unwrap()
    };
    let consensus = error_of("topo+zoomout:rounds=2:regions=3:draws=3");
    let candidates = [
        "topo+zoomout:rounds=2:regions=3",
        "topo+zoomout:rounds=2:regions=3:seed=1",
        "topo+zoomout:rounds=2:regions=3:seed=2",
        "zoomout",
    ]
    .map(error_of);
    assert!(
        candidates.contains(&consensus),
        "{consensus} not in {candidates:?}"
    );
    // A pick returns the refined map or the map without the energy.
    for (pick, refined, ablation) in [
        (
            "topo+zoomout:rounds=2:regions=3:pick=orient",
            "topo+zoomout:rounds=2:regions=3",
            "zoomout",
        ),
        (
            "topo+zoomout:rounds=2:regions=3:pick=energy",
            "topo+zoomout:rounds=2:regions=3",
            "zoomout",
        ),
        (
            "topo:rounds=2:regions=3:pick=energy",
            "topo:rounds=2:regions=3",
            "proj:rounds=2:regions=3",
        ),
    ] {
        let (e, r, a) = (error_of(pick), error_of(refined), error_of(ablation));
        assert!(e == r || e == a, "{pick}: {e} is neither {r} nor {a}");
    }
    // With draws, the judge chooses among the draws (region seeds 0 and 1) and `proj`.
    let e = error_of("topo:rounds=2:regions=3:pick=energy:draws=2");
    let candidates = [
        "topo:rounds=2:regions=3",
        "topo:rounds=2:regions=3:seed=1",
        "proj:rounds=2:regions=3",
    ]
    .map(error_of);
    assert!(candidates.contains(&e), "{e} not in {candidates:?}");

    let bad_out = dir.path().join("bad");
    for (m, what) in [
        ("topo:rounds=x", "rounds=x"),
        ("topo:colour=red", "unknown setting 'colour'"),
        ("topo:energy=area", "energy=area"),
        ("topo:regions=0", "at least 1"),
        ("topo:draws=0", "at least 1"),
        ("topo:pick=2", "pick=2: 0, 1, class, flip, orient or energy"),
        ("flip", "unknown method 'flip'"),
    ] {
        let o = bench(m, &bad_out);
        // A method's settings are an option's value: a usage error.
        assert_eq!(o.status.code(), Some(2), "{m}");
        assert!(stderr(&o).contains(what), "{m}: {}", stderr(&o));
        assert!(!bad_out.join("summary.json").exists(), "{m}");
    }

    let m_out = dir.path().join("m");
    let o = tofu(&[
        "match",
        s(&data.join("s1.off")),
        s(&data.join("s2.off")),
        "-k",
        "20",
        "--refine",
        "topo:rounds=1:regions=4:seed=3",
        "-o",
        s(&m_out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let n2 = bumpy_sphere(3, 4, 22).n_vertices();
    assert_eq!(
        std::fs::read_to_string(m_out.join("p2p_21.txt"))
            .unwrap()
            .lines()
            .count(),
        n2
    );
}

/// The README's first command at low resolution: every picture, the self-contained report, and the
/// numbers it prints; a bad resolution is an error with nothing written.
#[test]
fn demo_writes_the_report_and_its_pictures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let o = tofu(&["demo", "--resolution", "low", "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    for m in ["init", "proj", "topo", "zoomout", "topo+zoomout"] {
        assert!(
            text.lines()
                .any(|l| l.trim_start().starts_with(m) && l.contains("mean geodesic error")),
            "{m} missing from:\n{text}"
        );
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    for heading in [
        "Simplification",
        "Alignment",
        "Functional maps",
        "Continuity",
    ] {
        assert!(html.contains(heading), "{heading}");
    }
    assert!(html.matches("data:image/png;base64,").count() >= 9);
    assert!(!html.contains("src=\"http"));
    for f in [
        "simplify.png",
        "simplify_diagrams.png",
        "simplify_energy.png",
        "align.png",
        "align_diagrams.png",
        "texture_transfer.png",
        "curves.png",
        "region.png",
        "region_diagrams.png",
    ] {
        let img = tofu_render::Image::from_png(&std::fs::read(out.join(f)).unwrap()).unwrap();
        assert!(img.width() >= 300 && img.height() >= 300, "{f}");
        assert!(img.distinct_colors() > 50, "{f} looks blank");
    }
    let curves = std::fs::read_to_string(out.join("curves.csv")).unwrap();
    assert!(curves.starts_with("threshold,init,proj,topo,zoomout,topo+zoomout"));

    let bad = dir.path().join("bad");
    let o = tofu(&["demo", "--resolution", "huge", "--out", s(&bad)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--resolution"));
    assert!(!bad.exists());
}

/// A dataset laid out like TOSCA or SHREC: meshes with `.vts` ground truth in `corres/` and no
/// template (`corres/sampleID.vts` is absent). Three bumpy spheres on one icosphere, each stored
/// with its vertices shuffled; the `.vts` files list the same 150 icosphere vertices in each
/// shape's numbering. Without a landmark option the run stops with an error naming the options;
/// with `--landmark-point` or `--landmark-file` it maps every pair, and an exact landmark gives a
/// near-exact map.
#[test]
fn bench_on_a_vts_dataset_without_template() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    std::fs::create_dir_all(data.join("corres")).unwrap();
    let base = bumpy_sphere(3, 4, 21);
    let n = base.n_vertices();
    let samples: Vec<usize> = (0..150).map(|k| (k * 41 + 7) % n).collect();
    let mut landmark_lines = String::new();
    for (i, name) in ["cat0", "cat1", "cat2"].iter().enumerate() {
        // Vertex y of the stored shape is vertex order[y] of the base.
        let order: Vec<usize> = (0..n).map(|y| (y * (13 + 6 * i) + 5 * i) % n).collect();
        let mesh = base.permuted(&order).unwrap();
        tofu_geometry::io::write_off(&data.join(format!("{name}.off")), &mesh).unwrap();
        let mut position = vec![0; n];
        for (y, &x) in order.iter().enumerate() {
            position[x] = y;
        }
        let vts: String = samples
            .iter()
            .map(|&x| format!("{}\n", position[x] + 1))
            .collect();
        std::fs::write(data.join("corres").join(format!("{name}.vts")), vts).unwrap();
        landmark_lines.push_str(&format!(
            "{name} {} {}\n",
            position[samples[3]], position[samples[90]]
        ));
    }
    let pairs = dir.path().join("pairs.txt");
    std::fs::write(&pairs, "cat0 cat1 cats\ncat2 cat0 cats\n").unwrap();
    let landmarks = dir.path().join("landmarks.txt");
    std::fs::write(&landmarks, &landmark_lines).unwrap();
    let bench = |extra: &[&str], out: &Path| {
        let mut a = vec![
            "bench",
            "--data",
            s(&data),
            "--pairs",
            s(&pairs),
            "--gt",
            "vts",
            "-k",
            "20",
            "--zoomout-to",
            "30",
            "--descriptor-k",
            "30",
            "--methods",
            "init,zoomout",
            "-o",
            s(out),
        ];
        a.extend_from_slice(extra);
        tofu(&a)
    };
    let out = dir.path().join("none");
    let o = bench(&[], &out);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("sampleID.vts")
            && e.contains("--landmark-point")
            && e.contains("--landmark-file"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(!out.exists());
    for (extra, name) in [
        (vec!["--landmark-point", "3"], "point"),
        (vec!["--landmark-point", "3", "--landmarks", "2"], "points"),
        (vec!["--landmark-file", s(&landmarks)], "file"),
    ] {
        let out = dir.path().join(name);
        let o = bench(&extra, &out);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["pairs"], 2);
        // Exact isometries (the same surface shuffled): ZoomOut recovers the correspondence.
        let e = summary["methods"]["zoomout"]["mean_error"]
            .as_f64()
            .unwrap();
        assert!(e < 0.01, "{extra:?}: zoomout error {e}");
    }
    // Bad landmark options are located errors.
    let out = dir.path().join("bad");
    let o = bench(&["--landmark-point", "150"], &out);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("--landmark-point 150"),
        "{}",
        stderr(&o)
    );
    let short = dir.path().join("short.txt");
    std::fs::write(&short, "cat0 1 2\ncat1 3\n").unwrap();
    let o = bench(&["--landmark-file", s(&short)], &out);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("short.txt: line 2"), "{}", stderr(&o));
    let missing = dir.path().join("missing.txt");
    std::fs::write(&missing, "cat0 1\ncat1 3\n").unwrap();
    let o = bench(&["--landmark-file", s(&missing)], &out);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("'cat2'"), "{}", stderr(&o));
    let far = dir.path().join("far.txt");
    std::fs::write(&far, format!("cat0 1\ncat1 3\ncat2 {n}\n")).unwrap();
    let o = bench(&["--landmark-file", s(&far)], &out);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("out of range"), "{}", stderr(&o));
}

/// `tofu match A B` with no landmarks on the built-in mannequin (mirror-symmetric, two poses, the
/// second shuffled): the default `--landmarks auto` finds the tips, picks the assignment that keeps
/// the orientation, and the map lands on the ground truth, not its mirror image; the tips are
/// reported on standard error. `--landmarks none` also runs; a missing landmark file is an error.
#[test]
fn match_without_landmarks_finds_the_orientation() {
    use tofu_geometry::body::{body_pair, BodyPairOptions, Resolution};
    let dir = tempfile::tempdir().unwrap();
    let pair = body_pair(&BodyPairOptions {
        resolution: Resolution::Low,
        ..BodyPairOptions::random_poses(5)
    })
    .unwrap();
    let (p1, p2) = (dir.path().join("rest.off"), dir.path().join("walk.off"));
    tofu_geometry::io::write_off(&p1, &pair.shape1).unwrap();
    tofu_geometry::io::write_off(&p2, &pair.shape2).unwrap();
    let run = |landmarks: &str, out: &Path| {
        tofu(&[
            "match",
            s(&p1),
            s(&p2),
            "-k",
            "40",
            "--descriptor-k",
            "60",
            "--zoomout-to",
            "60",
            "--landmarks",
            landmarks,
            "--refine",
            "zoomout",
            "-o",
            s(out),
        ])
    };
    let out = dir.path().join("auto");
    let o = run("auto", &out);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("landmarks from the tips: "),
        "{}",
        stderr(&o)
    );
    let p2p: Vec<usize> = std::fs::read_to_string(out.join("p2p_21.txt"))
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    let v = pair.shape1.vertices();
    let d = |a: usize, b: usize| {
        ((v[a][0] - v[b][0]).powi(2) + (v[a][1] - v[b][1]).powi(2) + (v[a][2] - v[b][2]).powi(2))
            .sqrt()
    };
    let scale = pair.shape1.area().sqrt();
    let n = p2p.len() as f64;
    let to_truth = p2p
        .iter()
        .enumerate()
        .map(|(y, &x)| d(x, pair.gt_21[y]))
        .sum::<f64>()
        / n;
    let to_mirror = p2p
        .iter()
        .enumerate()
        .map(|(y, &x)| d(x, pair.sym1[pair.gt_21[y]]))
        .sum::<f64>()
        / n;
    assert!(
        to_truth < 0.03 * scale && to_mirror > 3.0 * to_truth,
        "{to_truth} from the truth, {to_mirror} from the mirror"
    );
    let o = run("none", &dir.path().join("none"));
    assert!(o.status.success(), "{}", stderr(&o));
    let bad = dir.path().join("bad");
    let o = run(s(&dir.path().join("missing.txt")), &bad);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("missing.txt"), "{}", stderr(&o));
}

/// `tofu eval` measures exact geodesic errors by default (`--geodesics exact`), and the heat method
/// on request: on a flat grid with every vertex shifted by two columns, the exact mean is the
/// closed form and the heat method's is off by more than the 1% the default must hold.
#[test]
fn eval_is_exact_by_default() {
    let dir = tempfile::tempdir().unwrap();
    let n = 15;
    let mut off = format!("OFF\n{} {} 0\n", n * n, 2 * (n - 1) * (n - 1));
    for j in 0..n {
        for i in 0..n {
            off.push_str(&format!("{i} {j} 0\n"));
        }
    }
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let v = j * n + i;
            off.push_str(&format!(
                "3 {v} {} {}\n3 {v} {} {}\n",
                v + 1,
                v + n + 1,
                v + n + 1,
                v + n
            ));
        }
    }
    let mesh = dir.path().join("grid.off");
    std::fs::write(&mesh, off).unwrap();
    let map = dir.path().join("map.txt");
    let moved: String = (0..n * n)
        .map(|v| format!("{}\n", if v % n + 2 < n { v + 2 } else { v }))
        .collect();
    std::fs::write(&map, moved).unwrap();
    let eval = |extra: &[&str]| {
        let mut a = vec!["eval", s(&mesh), s(&mesh), "--map", s(&map)];
        a.extend_from_slice(extra);
        let o = tofu(&a);
        assert!(o.status.success(), "{}", stderr(&o));
        stdout(&o)
            .trim()
            .trim_start_matches("mean error: ")
            .parse::<f64>()
            .unwrap()
    };
    let expected = 2.0 / 14.0 * (n * (n - 2)) as f64 / (n * n) as f64;
    let default = eval(&[]);
    assert!(
        (default - expected).abs() < 1e-12,
        "{default} vs {expected}"
    );
    assert_eq!(default, eval(&["--geodesics", "exact"]));
    // The heat method reads 11% low here: smoothed distances over two edge lengths.
    let heat = eval(&["--geodesics", "heat"]);
    assert!(
        (heat / expected - 1.0).abs() < 0.15 && (heat / expected - 1.0).abs() > 0.01,
        "{heat} vs {expected}"
    );
    let o = tofu(&[
        "eval",
        s(&mesh),
        s(&mesh),
        "--map",
        s(&map),
        "--geodesics",
        "fast",
    ]);
    assert_eq!(o.status.code(), Some(2));
}

/// What `tofu descriptor` writes as `.npy`, `tofu persistence --function` reads: the diagram of
/// the HKS through the file equals the diagram of `--hks` itself.
#[test]
fn a_descriptor_written_as_npy_is_a_function_tofu_reads() {
    let dir = tempfile::tempdir().unwrap();
    let m = write_mesh(dir.path(), "a.off", 5);
    let h = dir.path().join("h.npy");
    let o = tofu(&["descriptor", s(&m), "--hks", "0.01", "-o", s(&h)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (d1, d2) = (dir.path().join("d1.csv"), dir.path().join("d2.csv"));
    let o = tofu(&["persistence", s(&m), "--function", s(&h), "-o", s(&d1)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = tofu(&["persistence", s(&m), "--hks", "0.01", "-o", s(&d2)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (a, b) = (
        std::fs::read_to_string(&d1).unwrap(),
        std::fs::read_to_string(&d2).unwrap(),
    );
    assert!(a.lines().count() >= 2);
    assert_eq!(a, b);
}

/// Regressions of issue 15: `--hks-k 0` panicked, `bench --limit 0` wrote a summary of no pair
/// (`"mean_error": -0.0`) and `--methods init,init` two rows per pair under one summary entry.
/// Each is now one `error:` line, exit 2 (a usage error), and nothing written.
#[test]
fn zero_eigenpairs_no_pairs_and_repeated_methods_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let m = write_mesh(dir.path(), "a.off", 3);
    let out = dir.path().join("d.csv");
    for cmd in [
        vec![
            "persistence",
            s(&m),
            "--hks",
            "0.01",
            "--hks-k",
            "0",
            "-o",
            s(&out),
        ],
        vec![
            "simplify",
            s(&m),
            "--hks",
            "0.01",
            "--hks-k",
            "0",
            "-o",
            s(&out),
        ],
    ] {
        let o = tofu(&cmd);
        // An option's value outside its domain: a usage error.
        assert_eq!(o.status.code(), Some(2), "{cmd:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("0 eigenpairs") && e.contains("a.off"), "{e}");
        assert_eq!(
            e.lines().filter(|l| l.starts_with("error:")).count(),
            1,
            "{e}"
        );
        assert!(!out.exists());
    }
    let (data, pairs) = bench_dataset(dir.path(), "s1 s2\n");
    let bench_out = dir.path().join("bench");
    for (extra, what) in [
        (["--limit", "0"], "--limit 0"),
        (["--jobs", "0"], "--jobs must be at least 1"),
        (
            ["--methods", "init,zoomout, init"],
            "'init' is listed twice",
        ),
    ] {
        let mut cmd = vec![
            "bench",
            "--data",
            s(&data),
            "--pairs",
            s(&pairs),
            "-o",
            s(&bench_out),
        ];
        cmd.extend(extra);
        let o = tofu(&cmd);
        assert_eq!(o.status.code(), Some(2), "{cmd:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(what), "{}", stderr(&o));
        assert!(!bench_out.exists(), "{what}: the output folder was created");
    }
}

/// `--jobs` above the number of cores is capped with a note (1000 workers on 2 cores took 15 times
/// as long as 2), and the run still succeeds.
#[test]
fn bench_caps_its_jobs_at_the_cores() {
    let dir = tempfile::tempdir().unwrap();
    let (data, pairs) = bench_dataset(dir.path(), "s1 s2\n");
    let out = dir.path().join("bench");
    let o = tofu(&[
        "bench",
        "--data",
        s(&data),
        "--pairs",
        s(&pairs),
        "--methods",
        "init",
        "-k",
        "20",
        "--zoomout-to",
        "30",
        "--descriptor-k",
        "30",
        "--landmark-template",
        "0",
        "--jobs",
        "1000",
        "-o",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("note: --jobs 1000 is more than the"),
        "{}",
        stderr(&o)
    );
    assert!(out.join("summary.json").is_file());
}
