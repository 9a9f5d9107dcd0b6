//! `trivolve render`: a mesh file as an SVG picture, optionally coloured by a
//! per-triangle measure (area, min angle, and for terrains height, slope or
//! the largest angle between normals at its edges).
//! A domain's constrained segments are drawn heavier; its holes stay empty.

use std::path::PathBuf;

use clap::ValueEnum;
use trivolve_geom::svg::{self, SvgOptions};

use crate::args::ColorBy;
use crate::{input, output, CliError};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Mesh file: JSON mesh (default), .off, .ele (with its .node), or .geojson.
    #[arg(value_name = "MESH")]
    mesh: PathBuf,
    /// The SVG file to write.
    #[arg(short = 'o', long, value_name = "OUT.svg")]
    output: PathBuf,
    /// Fill triangles by a measure.
    #[arg(long, value_enum, default_value_t = ColorBy::None)]
    color_by: ColorBy,
    /// Title above the picture.
    #[arg(long)]
    title: Option<String>,
}

pub fn run(args: Args) -> Result<(), CliError> {
    output::OutputPlan::new().file("-o", Some(&args.output), output::FileKind::Svg).check()?;
    let mesh = input::read_mesh(&args.mesh)?;
    let t = mesh
        .into_triangulation()
        .map_err(|e| CliError::input(format!("{}: not a valid triangulation: {e}", args.mesh.display())))?;
    if args.color_by.needs_heights() && t.points().heights().is_none() {
        return Err(CliError::input(format!(
            "{}: --color-by {} needs heights, and this mesh has none (give points as [x, y, z] or x y z)",
            args.mesh.display(),
            args.color_by.to_possible_value().map_or_else(String::new, |v| v.get_name().to_string())
        )));
    }
    let fill = args.color_by.fill(&t);
    let options = fill.apply(SvgOptions { title: args.title, ..SvgOptions::default() });
    output::write_file(&args.output, &svg::render(&t, &options))
}
