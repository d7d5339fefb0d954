//! Issue-15 regressions on outputs and sizes: every command checks its outputs before any work,
//! writes all of them or none, never over an input, writes through special files, and refuses sizes
//! its solvers cannot take with the option's name — each case a command that misbehaved before.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use tofu_geometry::shapes::bumpy_sphere;

fn tofu(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tofu"))
        .args(args)
        .output()
        .expect("the tofu binary runs")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn mesh(dir: &Path, name: &str, subdivisions: usize) -> PathBuf {
    let p = dir.join(name);
    tofu_geometry::io::write_off(&p, &bumpy_sphere(subdivisions, 4, 7)).unwrap();
    p
}

/// A failure: exit code 1, one `error:` line containing `want`.
fn fails_with(o: &Output, want: &str) {
    fails_with_code(o, want, 1);
}

/// A usage error (an option's value): exit code 2, one `error:` line containing `want`.
fn usage_error(o: &Output, want: &str) {
    fails_with_code(o, want, 2);
}

fn fails_with_code(o: &Output, want: &str, code: i32) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(code), "{err}");
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(lines[0].contains(want), "wanted '{want}' in: {err}");
}

/// The names in `dir`, sorted (temporaries included: none may be left).
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn no_output_overwrites_an_input() {
    let dir = tempfile::tempdir().unwrap();
    let m = mesh(dir.path(), "m.off", 2);
    let before = std::fs::read(&m).unwrap();
    fails_with(
        &tofu(&["basis", s(&m), "-k", "3", "-o", s(&m)]),
        "is also an input",
    );
    let f = dir.path().join("f.txt");
    let n = 162;
    std::fs::write(
        &f,
        (0..n).map(|i| format!("{}\n", i % 7)).collect::<String>(),
    )
    .unwrap();
    let f_before = std::fs::read(&f).unwrap();
    let o = tofu(&["persistence", s(&m), "--function", s(&f), "-o", s(&f)]);
    fails_with(&o, "is also an input");
    let o = tofu(&["simplify", s(&m), "--function", s(&f), "-o", s(&f)]);
    fails_with(&o, "is also an input");
    // Through another spelling of the same path.
    let dotted = dir.path().join(".").join("m.off");
    fails_with(
        &tofu(&[
            "descriptor",
            s(&m),
            "--hks",
            "0.1",
            "-k",
            "5",
            "-o",
            s(&dotted),
        ]),
        "is also an input",
    );
    assert_eq!(std::fs::read(&m).unwrap(), before);
    assert_eq!(std::fs::read(&f).unwrap(), f_before);
    assert_eq!(names(dir.path()), ["f.txt", "m.off"]);
}

#[test]
fn two_outputs_on_one_path_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let m = mesh(dir.path(), "m.off", 2);
    let p = dir.path().join("d.png");
    let o = tofu(&[
        "persistence",
        s(&m),
        "--hks",
        "0.1",
        "--hks-k",
        "10",
        "-o",
        s(&p),
        "--plot",
        s(&p),
    ]);
    fails_with(&o, "two outputs");
    let v = dir.path().join("v.txt");
    fails_with(
        &tofu(&[
            "basis",
            s(&m),
            "-k",
            "3",
            "-o",
            s(&v),
            "--eigenvalues",
            s(&v),
        ]),
        "two outputs",
    );
    assert_eq!(names(dir.path()), ["m.off"]);
}

#[test]
fn a_later_output_that_cannot_be_written_leaves_no_earlier_one() {
    let dir = tempfile::tempdir().unwrap();
    let m = mesh(dir.path(), "m.off", 2);
    let out = dir.path().join("h.txt");
    let plot = dir.path().join("missing/d.png");
    let o = tofu(&[
        "persistence",
        s(&m),
        "--hks",
        "0.1",
        "--hks-k",
        "10",
        "-o",
        s(&out),
        "--plot",
        s(&plot),
    ]);
    fails_with(&o, "does not exist");
    let o = tofu(&[
        "simplify",
        s(&m),
        "--hks",
        "0.1",
        "--hks-k",
        "10",
        "-k",
        "10",
        "-o",
        s(&out),
        "--diagrams",
        s(&dir.path().join("missing/d")),
    ]);
    fails_with(&o, "does not exist");
    let o = tofu(&[
        "basis",
        s(&m),
        "-k",
        "3",
        "-o",
        s(&out),
        "--eigenvalues",
        s(&dir.path().join("no/e.txt")),
    ]);
    fails_with(&o, "does not exist");
    assert_eq!(names(dir.path()), ["m.off"]);
    // With every folder present, all outputs appear.
    let o = tofu(&[
        "simplify",
        s(&m),
        "--hks",
        "0.1",
        "--hks-k",
        "10",
        "-k",
        "10",
        "-o",
        s(&out),
        "--diagrams",
        s(&dir.path().join("d")),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        names(dir.path()),
        ["d_after.csv", "d_before.csv", "h.txt", "m.off"]
    );
}

#[test]
fn outputs_to_devices_are_written_through() {
    let dir = tempfile::tempdir().unwrap();
    let m = mesh(dir.path(), "m.off", 2);
    let o = tofu(&[
        "persistence",
        s(&m),
        "--hks",
        "0.1",
        "--hks-k",
        "10",
        "-o",
        "/dev/stdout",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("birth,death"));
    // The link itself is still there, not replaced by a regular file (where it points depends on
    // this test's own stdout, a file under a redirection).
    let link = std::fs::symlink_metadata("/dev/stdout").unwrap();
    assert!(
        !link.file_type().is_file(),
        "/dev/stdout was replaced by a file"
    );
    let o = tofu(&["basis", s(&m), "-k", "3", "-o", "/dev/null"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!Path::new("/dev/null").is_file());
}

#[test]
fn match_checks_everything_before_creating_its_folder() {
    let dir = tempfile::tempdir().unwrap();
    let a = mesh(dir.path(), "a.off", 3);
    let b = mesh(dir.path(), "b.off", 3);
    let out = dir.path().join("x/y/z");
    let missing = dir.path().join("nope.off");
    fails_with(
        &tofu(&["match", s(&a), s(&missing), "-o", s(&out)]),
        "nope.off",
    );
    // ZoomOut to a smaller size wrote the unrefined map under ZoomOut's name.
    let o = tofu(&[
        "match",
        s(&a),
        s(&b),
        "--refine",
        "zoomout",
        "-k",
        "50",
        "--zoomout-to",
        "20",
        "-o",
        s(&out),
    ]);
    usage_error(&o, "--zoomout-to: 20 is below -k 50");
    // The dense solve's limit is named at once, not after the bases.
    usage_error(
        &tofu(&["match", s(&a), s(&b), "-k", "200", "-o", s(&out)]),
        "-k: 200 is too large",
    );
    fails_with(
        &tofu(&[
            "match",
            s(&a),
            s(&b),
            "--landmarks",
            s(&missing),
            "-o",
            s(&out),
        ]),
        "nope.off",
    );
    assert_eq!(names(dir.path()), ["a.off", "b.off"]);
    // -o naming a file is refused before any work.
    let file = dir.path().join("a.off");
    fails_with(
        &tofu(&["match", s(&a), s(&b), "-o", s(&file)]),
        "is not a folder",
    );
}

#[test]
fn match_on_a_small_mesh_names_the_settings_to_lower() {
    let dir = tempfile::tempdir().unwrap();
    let a = mesh(dir.path(), "a.off", 1);
    let b = mesh(dir.path(), "b.off", 1);
    let out = dir.path().join("out");
    let o = tofu(&["match", s(&a), s(&b), "--landmarks", "none", "-o", s(&out)]);
    fails_with(
        &o,
        "the mesh has 42 vertices, too few for the 100 eigenpairs",
    );
    assert!(!out.exists());
    let o = tofu(&[
        "match",
        s(&a),
        s(&b),
        "--landmarks",
        "none",
        "-k",
        "10",
        "--zoomout-to",
        "20",
        "--descriptor-k",
        "20",
        "--refine",
        "zoomout",
        "-o",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(names(&out), ["fmap_12.txt", "p2p_21.txt"]);
}

#[test]
fn simplify_refuses_a_non_finite_energy() {
    let dir = tempfile::tempdir().unwrap();
    let m = mesh(dir.path(), "m.off", 2);
    let f = dir.path().join("f.txt");
    std::fs::write(
        &f,
        (0..162)
            .map(|i| format!("{}e300\n", 1 + i % 5))
            .collect::<String>(),
    )
    .unwrap();
    let out = dir.path().join("g.txt");
    let o = tofu(&[
        "simplify",
        s(&m),
        "--function",
        s(&f),
        "-k",
        "10",
        "-o",
        s(&out),
    ]);
    fails_with(&o, "non-finite energy");
    assert!(!out.exists());
}

#[test]
fn bench_writes_all_its_files_or_no_folder() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    std::fs::create_dir(&data).unwrap();
    mesh(&data, "s1.off", 2);
    let pairs = dir.path().join("pairs.txt");
    std::fs::write(&pairs, "s1 s1\n").unwrap();
    let out = dir.path().join("runs/one");
    for bad in [["-k", "0"], ["--zoomout-to", "3"]] {
        let mut args = vec![
            "bench",
            "--data",
            s(&data),
            "--pairs",
            s(&pairs),
            "-o",
            s(&out),
        ];
        args.extend(bad);
        let o = tofu(&args);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(
            !dir.path().join("runs").exists(),
            "{bad:?} created the folder"
        );
    }
}

#[test]
fn bench_refuses_more_landmarks_than_ground_truth_points() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    std::fs::create_dir(&data).unwrap();
    mesh(&data, "s1.off", 2);
    let pairs = dir.path().join("pairs.txt");
    std::fs::write(&pairs, "s1 s1\n").unwrap();
    let out = dir.path().join("out");
    let o = tofu(&[
        "bench",
        "--data",
        s(&data),
        "--pairs",
        s(&pairs),
        "--landmark-template",
        "3",
        "--landmarks",
        "100000",
        "-k",
        "8",
        "--zoomout-to",
        "16",
        "--descriptor-k",
        "16",
        "-o",
        s(&out),
    ]);
    usage_error(
        &o,
        "--landmarks 100000: more than the 162 ground-truth points of s1",
    );
    assert!(!out.exists());
}

/// `eval --one-based` on the smallest 64-bit integer panicked on `v - 1` (issue 15, found while
/// hardening render, which reads maps the same way).
#[test]
fn one_based_maps_with_the_smallest_integer_are_out_of_range() {
    let dir = tempfile::tempdir().unwrap();
    let m = mesh(dir.path(), "m.off", 0);
    let map = dir.path().join("map.txt");
    std::fs::write(&map, "-9223372036854775808\n").unwrap();
    let o = tofu(&["eval", s(&m), s(&m), "--map", s(&map), "--one-based"]);
    fails_with(
        &o,
        "map.txt: line 1: vertex -9223372036854775808 is out of range",
    );
}
