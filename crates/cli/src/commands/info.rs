//! `tofu info MESH [--json]`.

use crate::error::CliError;
use clap::Args as ClapArgs;
use std::path::PathBuf;
use tofu_geometry::validate::validate;

/// Arguments of `tofu info`.
#[derive(ClapArgs)]
pub struct Args {
    /// The mesh (.off, .ply or .obj).
    mesh: PathBuf,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
}

/// Print the mesh's counts, topology and validation findings.
pub fn run(a: Args) -> Result<(), CliError> {
    let mesh = tofu_geometry::io::read_mesh(&a.mesh)?;
    let report = validate(&mesh);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("{}", a.mesh.display());
        println!("{report}");
    }
    Ok(())
}
