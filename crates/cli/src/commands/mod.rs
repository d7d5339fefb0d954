//! One module per subcommand: its arguments (clap) and its `run`.

pub mod align;
pub mod basis;
pub mod bench;
pub mod demo;
pub mod descriptor;
pub mod distance;
pub mod eval;
pub mod info;
pub mod match_cmd;
pub mod persistence;
pub mod render;
pub mod simplify;

use tofu_persistence::Diagram;

/// A few lines describing a diagram: its size and its most persistent points.
pub fn describe_diagram(d: &Diagram, max_points: usize) -> String {
    let mut s = format!("{} points", d.len());
    for p in d.points.iter().take(max_points) {
        s.push_str(&format!(
            "\n    birth {:>12.6}  death {:>12.6}  persistence {:>10.6}  (vertices {} -> {}){}",
            p.birth,
            p.death,
            p.persistence(),
            p.birth_vertex,
            p.death_vertex,
            if p.essential { "  essential" } else { "" }
        ));
    }
    if d.len() > max_points {
        s.push_str(&format!("\n    ... {} more", d.len() - max_points));
    }
    s
}
