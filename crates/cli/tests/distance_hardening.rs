//! Issue-15 regressions of `tofu distance`: values at large orders and grounds and at coordinates
//! near the limits of `f64` (which printed 0, inf or a wrong value), errors about a diagram's
//! points naming the file and the line, options checked with their names (exit 2), and the
//! `--matching` output never written when the distance fails nor over one of the diagrams.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tofu(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tofu"))
        .args(args)
        .output()
        .expect("the tofu binary runs")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn diagram(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The printed distance of a successful run.
fn distance(o: &Output) -> f64 {
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let out = String::from_utf8_lossy(&o.stdout);
    out.trim()
        .strip_prefix("distance: ")
        .unwrap_or_else(|| panic!("no distance in {out:?}"))
        .parse()
        .unwrap()
}

/// A failure with exit code `code` and one `error:` line containing every string of `want`.
fn fails(o: &Output, code: i32, want: &[&str]) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(code), "{err}");
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(lines.len(), 1, "{err}");
    for w in want {
        assert!(lines[0].contains(w), "wanted '{w}' in: {err}");
    }
    assert!(
        o.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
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

fn close(x: f64, want: f64) -> bool {
    (x - want).abs() <= 1e-14 * want.abs()
}

#[test]
fn large_orders_and_grounds_give_the_exact_values() {
    let dir = tempfile::tempdir().unwrap();
    let empty = diagram(dir.path(), "empty.csv", "birth,death\n");
    // (0, 0.5) is 0.25 sqrt 2 from the diagonal in L2, whatever the order: 0.3536^1000 printed 0.
    let a = diagram(dir.path(), "a.csv", "birth,death\n0,0.5\n");
    let want = 0.25 * 2f64.sqrt();
    for p in ["1", "2", "200", "1000", "1e6", "inf"] {
        let o = tofu(&["distance", s(&a), s(&empty), "--wasserstein", p]);
        assert!(close(distance(&o), want), "p = {p}");
    }
    // A persistent point: (50 sqrt 2)^200 overflowed and printed inf.
    let b = diagram(dir.path(), "b.csv", "birth,death\n0,100\n");
    for p in ["200", "1000", "1e6"] {
        let o = tofu(&["distance", s(&b), s(&empty), "--wasserstein", p]);
        assert!(close(distance(&o), 50.0 * 2f64.sqrt()), "p = {p}");
    }
    // Offset (10, 10) between two points: L_q distance 10 * 2^(1/q); 10^500 overflowed.
    let c = diagram(dir.path(), "c.csv", "birth,death\n10,110\n");
    for q in ["1", "2", "500", "1e6", "inf"] {
        let qv: f64 = q.parse().unwrap();
        for p in ["1", "3", "1000", "inf"] {
            let o = tofu(&["distance", s(&b), s(&c), "--wasserstein", p, "--ground", q]);
            assert!(
                close(distance(&o), 10.0 * 2f64.powf(1.0 / qv)),
                "p = {p}, q = {q}"
            );
        }
    }
    // The bottleneck distance is the order infinity in the L-infinity ground.
    let o = tofu(&["distance", s(&b), s(&c)]);
    assert_eq!(distance(&o), 10.0);
}

#[test]
fn coordinates_near_the_limits_of_f64() {
    let dir = tempfile::tempdir().unwrap();
    let empty = diagram(dir.path(), "empty.csv", "birth,death\n");
    // death - birth overflowed to inf: half of it is 1e308.
    let big = diagram(dir.path(), "big.csv", "birth,death\n-1e308,1e308\n");
    let o = tofu(&["distance", s(&big), s(&empty)]);
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), "distance: 1e308");
    let o = tofu(&["distance", s(&big), s(&empty), "--wasserstein", "2"]);
    assert!(close(distance(&o), 2f64.sqrt() * 1e308));
    // Squares of 1e300 overflowed, of 1e-300 underflowed.
    for c in [1e300, 1e-300] {
        let a = diagram(
            dir.path(),
            "x.csv",
            &format!("birth,death\n0,{}\n", 10.0 * c),
        );
        let b = diagram(
            dir.path(),
            "y.csv",
            &format!("birth,death\n{c},{}\n", 11.0 * c),
        );
        let o = tofu(&["distance", s(&a), s(&b), "--wasserstein", "2"]);
        assert!(close(distance(&o), 2f64.sqrt() * c), "c = {c}");
    }
}

#[test]
fn a_distance_beyond_f64_is_an_error_and_writes_no_matching() {
    let dir = tempfile::tempdir().unwrap();
    let empty = diagram(dir.path(), "empty.csv", "birth,death\n");
    let big = diagram(dir.path(), "big.csv", "birth,death\n-1e308,1e308\n");
    let before = names(dir.path());
    let m = dir.path().join("m.csv");
    // The L1 distance of (-1e308, 1e308) to the diagonal is 2e308.
    let o = tofu(&[
        "distance",
        s(&big),
        s(&empty),
        "--wasserstein",
        "1",
        "--ground",
        "1",
        "--matching",
        s(&m),
    ]);
    fails(
        &o,
        1,
        &[
            "big.csv",
            "empty.csv",
            "2.000e308",
            "beyond the largest finite",
        ],
    );
    assert_eq!(names(dir.path()), before);
}

#[test]
fn an_invalid_point_names_its_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let a = diagram(dir.path(), "a.csv", "birth,death\n0,1\n");
    // Line 5, after a comment and a blank line: an infinite birth.
    let bad = diagram(
        dir.path(),
        "bad.csv",
        "birth,death\n# a comment\n0,1\n\ninf,2\n",
    );
    let before = names(dir.path());
    let m = dir.path().join("m.csv");
    for extra in [&[][..], &["--wasserstein", "2"][..]] {
        let mut args = vec!["distance", s(&a), s(&bad), "--matching", s(&m)];
        args.extend_from_slice(extra);
        fails(
            &tofu(&args),
            1,
            &["bad.csv: line 5: point (inf, 2) has an infinite birth"],
        );
        assert_eq!(names(dir.path()), before);
    }
    // In the first file, with the columns in another order.
    let swapped = diagram(dir.path(), "swapped.csv", "death,birth\n1,0\n3,-inf\n");
    let o = tofu(&["distance", s(&swapped), s(&a)]);
    fails(
        &o,
        1,
        &["swapped.csv: line 3: point (-inf, 3) has an infinite birth"],
    );
}

#[test]
fn bad_orders_and_grounds_are_usage_errors_naming_the_option() {
    let dir = tempfile::tempdir().unwrap();
    let a = diagram(dir.path(), "a.csv", "birth,death\n0,1\n");
    let before = names(dir.path());
    let m = dir.path().join("m.csv");
    for p in ["nan", "NaN", "0.5", "0", "-1", "-inf", "abc", ""] {
        let o = tofu(&[
            "distance",
            s(&a),
            s(&a),
            "--wasserstein",
            p,
            "--matching",
            s(&m),
        ]);
        fails(&o, 2, &["--wasserstein"]);
    }
    for q in ["nan", "0.99", "-inf", "-2", "x"] {
        let o = tofu(&[
            "distance",
            s(&a),
            s(&a),
            "--wasserstein",
            "2",
            "--ground",
            q,
        ]);
        fails(&o, 2, &["--ground"]);
        let o = tofu(&["distance", s(&a), s(&a), &format!("--ground={q}")]);
        fails(&o, 2, &["--ground"]);
    }
    assert_eq!(names(dir.path()), before);
    // The edges of the domain are accepted.
    for (p, q) in [
        ("1", "1"),
        ("inf", "inf"),
        ("1e308", "1e308"),
        ("infinity", "2"),
    ] {
        let o = tofu(&["distance", s(&a), s(&a), "--wasserstein", p, "--ground", q]);
        assert_eq!(distance(&o), 0.0, "p = {p}, q = {q}");
    }
}

#[test]
fn the_matching_is_never_written_over_a_diagram() {
    let dir = tempfile::tempdir().unwrap();
    let a = diagram(dir.path(), "a.csv", "birth,death\n0,1\n");
    let b = diagram(dir.path(), "b.csv", "birth,death\n0,2\n");
    let (a_text, b_text) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let dotted = dir.path().join(".").join("b.csv");
    let mut outs = vec![a.clone(), b.clone(), dotted];
    #[cfg(unix)]
    {
        let link = dir.path().join("link.csv");
        std::os::unix::fs::symlink(&a, &link).unwrap();
        outs.push(link);
    }
    let before = names(dir.path());
    for out in &outs {
        for extra in [&[][..], &["--wasserstein", "2"][..]] {
            let mut args = vec!["distance", s(&a), s(&b), "--matching", s(out)];
            args.extend_from_slice(extra);
            fails(&tofu(&args), 1, &["is also an input"]);
            assert_eq!(std::fs::read(&a).unwrap(), a_text);
            assert_eq!(std::fs::read(&b).unwrap(), b_text);
            assert_eq!(names(dir.path()), before);
        }
    }
}

#[test]
fn the_matching_is_written_when_the_distance_succeeds() {
    let dir = tempfile::tempdir().unwrap();
    let a = diagram(dir.path(), "a.csv", "birth,death\n0,100\n3,3.1\n");
    let b = diagram(dir.path(), "b.csv", "birth,death\n0,100.5\n");
    let m = dir.path().join("m.csv");
    let o = tofu(&[
        "distance",
        s(&a),
        s(&b),
        "--wasserstein",
        "1000",
        "--matching",
        s(&m),
    ]);
    assert!(close(distance(&o), 0.5));
    let text = std::fs::read_to_string(&m).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.remove(0), "a,b,cost");
    lines.sort();
    assert_eq!(lines[0], "0,0,0.5");
    assert!(lines[1].starts_with("1,-1,0.0707106781186"), "{text}");
    assert_eq!(
        names(dir.path()),
        ["a.csv", "b.csv", "m.csv"].map(String::from).to_vec()
    );
}
