//! `tofu`: topological function optimisation and continuous shape matching from the command line.
//!
//! Each subcommand lives in its own module under `commands/`; this file only parses arguments and
//! turns any error into one line on standard error and exit code 1, or 2 for usage errors (a
//! command line clap refuses, or an option value outside its domain).

mod commands;
mod error;
mod files;
mod matching_args;
mod method_spec;
mod shape;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "tofu",
    version,
    about = "Topological function optimisation and continuous shape matching",
    long_about = "Persistence diagrams of functions on triangle meshes with their gradients, diagram \
distances, Laplace-Beltrami bases and descriptors, and the topological simplification and alignment \
of Poulenard, Skraba and Ovsjanikov (SGP 2018)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the built-in example: persistence and topological simplification on a procedural shape.
    Demo(commands::demo::Args),
    /// Counts, components, boundary, Euler characteristic, area and validation findings of a mesh.
    Info(commands::info::Args),
    /// The k smallest eigenpairs of the cotangent Laplacian (mass-orthonormal basis) to .npy.
    Basis(commands::basis::Args),
    /// Heat or wave kernel signatures of a mesh to .npy (n x T).
    Descriptor(commands::descriptor::Args),
    /// The 0-dimensional persistence diagram of a vertex function, with birth and death vertices.
    Persistence(commands::persistence::Args),
    /// Bottleneck or Wasserstein distance between two diagrams, with the optimal matching.
    Distance(commands::distance::Args),
    /// Topological simplification (paper 7.1): keep only the most prominent maxima of a function.
    Simplify(commands::simplify::Args),
    /// Topological alignment (paper 7.2): match a function's diagram to another shape's function.
    Align(commands::align::Args),
    /// A functional map between two meshes (Nogneng-Ovsjanikov), optionally refined (ICP, ZoomOut).
    Match(commands::match_cmd::Args),
    /// Mean geodesic error (and cumulative curve) of a point-to-point map against ground truth.
    Eval(commands::eval::Args),
    /// Map and evaluate every pair of a benchmark with several methods (`bench merge`: merge the
    /// output folders of its shards).
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Bench(commands::bench::Command),
    /// Draw a mesh to PNG: plain, coloured by a function, or with a texture pulled back through a map.
    Render(commands::render::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Demo(a) => commands::demo::run(a),
        Command::Info(a) => commands::info::run(a),
        Command::Basis(a) => commands::basis::run(a),
        Command::Descriptor(a) => commands::descriptor::run(a),
        Command::Persistence(a) => commands::persistence::run(a),
        Command::Distance(a) => commands::distance::run(a),
        Command::Simplify(a) => commands::simplify::run(a),
        Command::Align(a) => commands::align::run(a),
        Command::Match(a) => commands::match_cmd::run(a),
        Command::Eval(a) => commands::eval::run(a),
        Command::Bench(a) => commands::bench::run_command(a),
        Command::Render(a) => commands::render::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
