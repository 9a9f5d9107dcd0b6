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
    /// Mesh file: JSON mesh (default; with "segments" and "holes" for a
    /// domain), .off, .ele (with its .node, and the .poly of a domain), or .geojson.
    #[arg(value_name = "MESH")]
    mesh: PathBuf,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let mesh = input::read_mesh(&args.mesh)?;
    let t = mesh.into_triangulation().map_err(|e| CliError::check(format!("{}: invalid: {e}", args.mesh.display())))?;
    match t.domain() {
        // A domain's mesh: its boundary is the segments', not the hull's.
        Some(d) => println!(
            "valid: {}, {}, {}, {}, {}",
            count(t.points().len() as u64, "point"),
            count(t.num_triangles() as u64, "triangle"),
            count(t.hull_edge_count() as u64, "boundary edge"),
            count(d.segments().len() as u64, "constrained segment"),
            count(d.holes().len() as u64, "hole")
        ),
        None => println!(
            "valid: {}, {}, {}",
            count(t.points().len() as u64, "point"),
            count(t.num_triangles() as u64, "triangle"),
            count(t.hull_edge_count() as u64, "hull edge")
        ),
    }
    Ok(())
}
