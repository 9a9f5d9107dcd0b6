//! `trivolve validate`: checks every invariant of a mesh file.
//!
//! Exit 0 and a summary when the mesh is a valid triangulation of its
//! points; exit 1 naming the first broken invariant (duplicate, collinear or
//! too few points included: the mesh is read fine but is not a
//! triangulation); exit 2 when the file cannot be read or parsed.

use std::path::PathBuf;

use crate::output::count;
use crate::{input, CliError};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Mesh file: JSON mesh (default), .off, .ele (with its .node), or .geojson.
    #[arg(value_name = "MESH")]
    mesh: PathBuf,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let mesh = input::read_mesh(&args.mesh)?;
    let t = mesh.into_triangulation().map_err(|e| CliError::check(format!("{}: invalid: {e}", args.mesh.display())))?;
    println!(
        "valid: {}, {}, {}",
        count(t.points().len() as u64, "point"),
        count(t.num_triangles() as u64, "triangle"),
        count(t.hull_edge_count() as u64, "hull edge")
    );
    Ok(())
}
