//! The matching pipeline on real FAUST pairs, held to the figures the README reports.
//!
//! These tests need the FAUST registrations (`$TOFU_DATA/faust`, by default `../shared/data/faust`
//! beside the repository; research data, never part of it) and take a minute or two each, so they
//! are `#[ignore]`d: `cargo test -p tofu --test faust_bench -- --ignored` runs them. When the data is
//! absent they say so and pass, unless `TOFU_REQUIRE_DATA=1`, which turns the absence into a failure
//! (for a machine that is meant to have it).

use std::path::{Path, PathBuf};
use std::process::Command;

fn faust() -> Option<PathBuf> {
    let dir = std::env::var_os("TOFU_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"))
        .join("faust");
    if dir.join("pairs_100.txt").is_file() {
        return Some(dir);
    }
    assert!(
        std::env::var_os("TOFU_REQUIRE_DATA").is_none(),
        "TOFU_REQUIRE_DATA is set but FAUST is not at {}",
        dir.display()
    );
    eprintln!(
        "FAUST not found at {} (set TOFU_DATA): skipped",
        dir.display()
    );
    None
}

/// The first `n` pairs of `pairs_100.txt`, written to `dir/pairs.txt`.
fn first_pairs(faust: &Path, dir: &Path, n: usize) -> PathBuf {
    let all = std::fs::read_to_string(faust.join("pairs_100.txt")).unwrap();
    let lines: Vec<&str> = all
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .take(n)
        .collect();
    assert_eq!(lines.len(), n);
    let p = dir.join("pairs.txt");
    std::fs::write(&p, lines.join("\n") + "\n").unwrap();
    p
}

/// `tofu bench` on `pairs` with `extra` options: (mean error, maps above 0.15) per method.
fn bench(faust: &Path, pairs: &Path, out: &Path, extra: &[&str]) -> serde_json::Value {
    let o = Command::new(env!("CARGO_BIN_EXE_tofu"))
        .args(["bench", "--data"])
        .arg(faust)
        .arg("--pairs")
        .arg(pairs)
        .args(["--methods", "init,icp,zoomout", "-o"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

fn mean(summary: &serde_json::Value, method: &str) -> f64 {
    summary["methods"][method]["mean_error"].as_f64().unwrap()
}

/// The first ten pairs of `pairs_100.txt` with the defaults (one ground-truth landmark, exact
/// geodesics): each method at most a little above what the 100-pair run gives on them.
#[test]
#[ignore = "needs FAUST; minutes"]
fn faust_defaults_reach_the_reported_errors() {
    let Some(faust) = faust() else { return };
    let dir = tempfile::tempdir().unwrap();
    let pairs = first_pairs(&faust, dir.path(), 10);
    let s = bench(&faust, &pairs, &dir.path().join("one"), &[]);
    assert_eq!(s["geodesics"], "exact");
    for (m, bound) in [("init", INIT_10), ("icp", ICP_10), ("zoomout", ZOOMOUT_10)] {
        let e = mean(&s, m);
        assert!(e <= bound, "{m}: {e} > {bound}");
    }
}

/// The same pairs with no ground-truth landmark at all (`--landmarks auto`: the tips of both
/// shapes, matched, the mirror ambiguity judged by the orientation score).
#[test]
#[ignore = "needs FAUST; minutes"]
fn faust_without_landmarks_finds_the_orientation() {
    let Some(faust) = faust() else { return };
    let dir = tempfile::tempdir().unwrap();
    let pairs = first_pairs(&faust, dir.path(), 10);
    let s = bench(
        &faust,
        &pairs,
        &dir.path().join("auto"),
        &["--landmarks", "auto"],
    );
    for (m, bound) in [("init", INIT_10_AUTO), ("zoomout", ZOOMOUT_10_AUTO)] {
        let e = mean(&s, m);
        assert!(e <= bound, "{m}: {e} > {bound}");
    }
}

// Bounds on the first ten pairs. With one landmark they are the targets the 100-pair run is held
// to (issue 12: init <= 0.045, ICP <= 0.035, ZoomOut <= 0.023); without landmarks, the figures
// measured on those ten pairs (init 0.0276, ZoomOut 0.0140) plus a tenth.
const INIT_10: f64 = 0.045;
const ICP_10: f64 = 0.035;
const ZOOMOUT_10: f64 = 0.023;
const INIT_10_AUTO: f64 = 0.030;
const ZOOMOUT_10_AUTO: f64 = 0.0155;
