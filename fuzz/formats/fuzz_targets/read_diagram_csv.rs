//! Fuzz `tofu_formats::diagram::parse_diagram_csv`.
//!
//! Checked: no panic, no allocation above the cap; an error is a one-line `Parse` error naming
//! the file at a line of the input; a diagram has one line number per point, strictly increasing
//! and within the input, and no NaN; and the diagram written by `diagram_csv` reads back with the
//! same points.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use tofu_formats::diagram::{diagram_csv, parse_diagram_csv};
use tofu_formats_fuzz::{check_error, line_count};
use tofu_persistence::{Diagram, Filtration, PersistencePoint};

fuzz_target!(|data: &[u8]| {
    let name = Path::new("fuzz.csv");
    let d = match parse_diagram_csv(data, name) {
        Ok(d) => d,
        Err(e) => return check_error(&e, name, data),
    };
    assert_eq!(d.points.len(), d.lines.len());
    assert!(d.lines.windows(2).all(|w| w[0] < w[1]), "{:?}", d.lines);
    assert!(d.lines.iter().all(|&l| (1..=line_count(data)).contains(&l)));
    assert!(
        d.points.iter().flatten().all(|v| !v.is_nan()),
        "{:?}",
        d.points
    );

    let diagram = Diagram {
        points: d
            .points
            .iter()
            .enumerate()
            .map(|(i, &[birth, death])| PersistencePoint {
                birth,
                death,
                birth_vertex: i,
                death_vertex: i,
                essential: false,
            })
            .collect(),
        filtration: Filtration::Superlevel,
    };
    let again = parse_diagram_csv(diagram_csv(&diagram).as_bytes(), name)
        .unwrap_or_else(|e| panic!("a diagram written back does not read: {e}"));
    assert_eq!(again.points, d.points);
});
