//! Reading files named by the user: the right format by extension, and every
//! error as "FILE:LINE: reason" (or "FILE: reason") for `main` to print.
//!
//! The readers of `trivolve_geom::formats` report lines; this module adds
//! the file name, and maps [`PointSetError`]'s input indices back to the
//! lines the points came from.

use std::path::{Path, PathBuf};

use trivolve_geom::formats::{self, Format, MeshData, MeshFormat, Origin, ParseError, ParsedPoints};
use trivolve_geom::{Deduplicated, Duplicate, DuplicatePolicy, PointSet, PointSetError};

use crate::CliError;

/// A file's whole text; unreadable or non-UTF-8 files are bad input.
pub fn read_text_file(path: &Path) -> Result<String, CliError> {
    let bytes = std::fs::read(path).map_err(|e| CliError::input(format!("{}: cannot read: {e}", path.display())))?;
    String::from_utf8(bytes).map_err(|e| {
        CliError::input(format!(
            "{}: not UTF-8 text (invalid byte at offset {})",
            path.display(),
            e.utf8_error().valid_up_to()
        ))
    })
}

/// "FILE:LINE: reason", or "FILE: reason" for an error without a line.
pub fn parse_error(path: &Path, e: &ParseError) -> CliError {
    match e.line {
        Some(line) => CliError::input(format!("{}:{line}: {}", path.display(), e.detail())),
        None => CliError::input(format!("{}: {}", path.display(), e.detail())),
    }
}

/// Points read from a file, remembering the file for later messages.
#[derive(Debug)]
pub struct PointFile {
    pub path: PathBuf,
    pub parsed: ParsedPoints,
}

impl PointFile {
    /// "points.txt:12", or "points.geojson:12 (feature 3)".
    pub fn locate(&self, index: usize) -> String {
        match self.parsed.origins.get(index) {
            Some(origin) => locate(&self.path, origin),
            None => format!("{}: point {index}", self.path.display()),
        }
    }
}

fn locate(path: &Path, origin: &Origin) -> String {
    match origin.feature {
        Some(f) => format!("{}:{} (feature {f})", path.display(), origin.line),
        None => format!("{}:{}", path.display(), origin.line),
    }
}

/// Reads a point file; the format follows the extension (`.node`,
/// `.geojson`/`.json`, anything else is text).
pub fn read_points(path: &Path) -> Result<PointFile, CliError> {
    let text = read_text_file(path)?;
    let format = Format::from_path_extension(&path.to_string_lossy()).unwrap_or(Format::Text);
    let parsed = formats::read_points(&text, format).map_err(|e| parse_error(path, &e))?;
    Ok(PointFile { path: path.to_path_buf(), parsed })
}

/// Validates the points as a [`PointSet`], naming points by their lines.
pub fn point_set(file: &PointFile, policy: DuplicatePolicy) -> Result<Deduplicated, CliError> {
    PointSet::with_policy(file.parsed.points.clone(), policy).map_err(|e| point_set_error(file, &e))
}

fn point_set_error(file: &PointFile, e: &PointSetError) -> CliError {
    let path = file.path.display();
    CliError::input(match *e {
        PointSetError::NotFinite { index, .. } => format!("{}: coordinate is not finite", file.locate(index)),
        PointSetError::TooFewPoints { found } => {
            format!("{path}: a triangulation needs at least 3 distinct points, found {found}")
        }
        PointSetError::AllCollinear { count } => {
            format!("{path}: all {count} distinct points lie on one line; there is no triangle")
        }
        PointSetError::DuplicateRefused { kept, dropped } => {
            format!("{}: duplicates {} (refused because of --strict)", file.locate(dropped), file.locate(kept))
        }
        PointSetError::DynamicRange { index } => format!(
            "{}: this point is too close to zero relative to the extent of the set \
             (more than 2^110 apart in magnitude) for exact predicates; rescale the data",
            file.locate(index)
        ),
    })
}

/// Merged duplicates named one by one before the rest are only counted.
pub const DUPLICATES_NAMED: usize = 20;

/// Reads a point file and validates it: duplicates are merged with a warning
/// on stderr naming their lines (unless `quiet`), or refused when `strict`.
pub fn read_point_set(path: &Path, strict: bool, quiet: bool) -> Result<PointSet, CliError> {
    let file = read_points(path)?;
    let policy = if strict { DuplicatePolicy::Refuse } else { DuplicatePolicy::Merge };
    let set = point_set(&file, policy)?;
    if !quiet {
        for warning in duplicate_warnings(&file, &set.duplicates, DUPLICATES_NAMED) {
            eprintln!("{warning}");
        }
    }
    Ok(set.points)
}

/// Warnings for merged duplicates, at most `limit` named one by one.
pub fn duplicate_warnings(file: &PointFile, duplicates: &[Duplicate], limit: usize) -> Vec<String> {
    let mut lines: Vec<String> = duplicates
        .iter()
        .take(limit)
        .map(|d| format!("warning: {} duplicates {}; merged", file.locate(d.dropped), file.locate(d.kept)))
        .collect();
    if duplicates.len() > limit {
        let more = duplicates.len() - limit;
        lines.push(format!("warning: {more} more duplicate point{} merged", if more == 1 { "" } else { "s" }));
    }
    lines
}

/// Reads a mesh; the format follows the extension (`.off`, `.ele` with its
/// `.node` beside it, `.geojson`; anything else is the JSON mesh).
pub fn read_mesh(path: &Path) -> Result<MeshData, CliError> {
    let format = MeshFormat::from_path_extension(&path.to_string_lossy()).unwrap_or(MeshFormat::Json);
    let text = read_text_file(path)?;
    let read = match format {
        MeshFormat::Json => formats::read_mesh_json(&text),
        MeshFormat::Off => formats::read_off(&text),
        MeshFormat::GeoJson => formats::read_geojson_mesh(&text),
        MeshFormat::NodeEle => {
            let node_path = path.with_extension("node");
            let node = formats::read_node(&read_text_file(&node_path)?).map_err(|e| parse_error(&node_path, &e))?;
            let (triangles, _) = formats::read_ele(&text, node.first_index, node.points.points.len())
                .map_err(|e| parse_error(path, &e))?;
            return Ok(MeshData { points: node.points.points, triangles, extra: Default::default() });
        }
    };
    read.map_err(|e| parse_error(path, &e))
}
