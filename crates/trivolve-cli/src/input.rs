//! Reading files named by the user: the right format by extension, and every
//! error as "FILE:LINE: reason" (or "FILE: reason") for `main` to print.
//!
//! The readers of `trivolve_geom::formats` report lines; this module adds
//! the file name, and maps [`PointSetError`]'s input indices back to the
//! lines the points came from.

use std::path::{Path, PathBuf};

use trivolve_geom::formats::{self, Format, MeshData, MeshFormat, Origin, ParseError, ParsedDomain, ParsedPoints};
use trivolve_geom::{
    constrained_delaunay, Deduplicated, DomainError, DomainSpec, Duplicate, DuplicatePolicy, PointSet, PointSetError,
    Triangulation,
};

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

/// A domain read from a file: its points (as a [`PointFile`], for messages)
/// and its segments and holes.
#[derive(Debug)]
pub struct DomainFile {
    pub file: PointFile,
    pub domain: ParsedDomain,
}

/// Reads a point file, which may describe a domain; the format follows the
/// extension: `.poly` (segments, holes), `.node`, `.geojson`/`.json` (points,
/// polygons with holes, line breaklines), anything else is text (`x y` or
/// `x y z`).
pub fn read_domain(path: &Path) -> Result<DomainFile, CliError> {
    let text = read_text_file(path)?;
    let format = Format::from_path_extension(&path.to_string_lossy()).unwrap_or(Format::Text);
    let domain = formats::read_domain(&text, format).map_err(|e| parse_error(path, &e))?;
    Ok(DomainFile { file: PointFile { path: path.to_path_buf(), parsed: domain.points.clone() }, domain })
}

/// The point set of a domain file, with its heights when the file gives them.
pub fn domain_point_set(file: &DomainFile, policy: DuplicatePolicy) -> Result<Deduplicated, CliError> {
    let mut set = point_set(&file.file, policy)?;
    if let Some(z) = &file.file.parsed.heights {
        set.points = set.with_input_heights(z).map_err(|e| point_set_error(&file.file, &e))?;
    }
    Ok(set)
}

/// The constrained Delaunay triangulation of a domain file, errors naming
/// the lines of the segments, holes and points at fault.
pub fn triangulate_domain(file: &DomainFile, set: &Deduplicated) -> Result<Triangulation, CliError> {
    let spec = file.domain.spec(&set.index_map);
    constrained_delaunay(&set.points, &spec).map_err(|e| domain_error(file, set, &e))
}

fn domain_error(file: &DomainFile, set: &Deduplicated, e: &DomainError) -> CliError {
    let path = file.file.path.display();
    let segment = |k: usize| match file.domain.segment_origins.get(k) {
        Some(o) => format!("segment {k} ({})", locate(&file.file.path, o)),
        None => format!("segment {k}"),
    };
    let hole = |k: usize| match file.domain.hole_origins.get(k) {
        Some(o) => format!("hole {k} ({})", locate(&file.file.path, o)),
        None => format!("hole {k}"),
    };
    // A point of the set back to its first input index, for its line.
    let point = |v: u32| match set.index_map.iter().position(|&k| k == v) {
        Some(input) => file.file.locate(input),
        None => format!("{path}: point {v}"),
    };
    CliError::input(match e {
        DomainError::SegmentsCross { first, second, .. } => format!(
            "{path}: {} crosses {} at a point interior to both; crossing segments are refused \
             (no point is added to the input): split them at a common vertex in the input",
            segment(*first),
            segment(*second)
        ),
        DomainError::DegenerateSegment { segment: k, .. } => {
            format!("{path}: {} joins a point to itself (or to a duplicate of it)", segment(*k))
        }
        DomainError::SegmentVertexOutOfRange { segment: k, .. } => format!("{path}: {}: {e}", segment(*k)),
        DomainError::SegmentNotInserted { segment: k, .. } => format!("{path}: {} could not be inserted", segment(*k)),
        DomainError::HoleOnSegment { hole: k, a, b, .. } => format!(
            "{path}: {} lies on the segment between {} and {}: a hole point must lie inside the region it removes",
            hole(*k),
            point(*a),
            point(*b)
        ),
        DomainError::HoleOnVertex { hole: k, vertex, .. } => format!(
            "{path}: {} lies on the point of {}: a hole point must lie inside the region it removes",
            hole(*k),
            point(*vertex)
        ),
        DomainError::PointOutsideDomain { point: v, .. } => {
            format!("{}: this point lies outside the domain (outside its boundary or in a hole)", point(*v))
        }
        DomainError::CoordinateRange { point: v } => {
            format!("{}: coordinate too small or too large for the constrained triangulation", point(*v))
        }
        DomainError::HoleNotFinite { hole: k } => format!("{path}: {} is not finite", hole(*k)),
        DomainError::Empty | DomainError::Internal(_) => format!("{path}: {e}"),
    })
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
        PointSetError::HeightNotFinite { index, .. } => format!("{}: height is not finite", file.locate(index)),
        PointSetError::HeightCount { found, points } => {
            format!("{path}: {found} heights for {points} points")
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
/// The heights of an `x y z` file come with the points.
///
/// Segments and holes (a `.poly`, GeoJSON polygons or lines) are refused:
/// the commands that call this triangulate the convex hull of the points
/// (`trivolve optimize` reads a domain with [`read_run_input`]).
pub fn read_point_set(path: &Path, strict: bool, quiet: bool) -> Result<PointSet, CliError> {
    let read = read_domain(path)?;
    if !read.domain.is_plain() {
        return Err(CliError::input(format!(
            "{}: the input has segments or holes (a domain), which this command does not take: \
             `trivolve optimize` optimizes a domain, `trivolve triangulate` \
             gives its constrained Delaunay triangulation",
            path.display()
        )));
    }
    Ok(read_run_input_from(read, strict, quiet)?.points)
}

/// What `trivolve optimize` triangulates: the points (with the heights of
/// an `x y z` file) and, when the file has segments or holes, the domain's
/// constrained Delaunay triangulation, the region every member covers.
pub struct RunInput {
    pub points: PointSet,
    pub domain: Option<Triangulation>,
    /// The domain's segments (over `points`), holes and fill: what `submit` sends.
    pub domain_spec: Option<DomainSpec>,
}

impl RunInput {
    /// What a checkpoint of the run is made from (its hash covers the domain).
    pub fn checkpoint_input(&self) -> crate::checkpoint::Input<'_> {
        crate::checkpoint::Input {
            points: &self.points,
            domain: self.domain.as_ref().and_then(Triangulation::domain).map(|d| &**d),
        }
    }

    /// The region the run's members triangulate.
    pub fn region(&self) -> trivolve_evolve::Region<'_> {
        match &self.domain {
            Some(cdt) => trivolve_evolve::Region::Domain(cdt),
            None => trivolve_evolve::Region::Hull(&self.points),
        }
    }
}

/// Reads a point file that may describe a domain (see [`read_domain`]);
/// duplicates as [`read_point_set`] says.
pub fn read_run_input(path: &Path, strict: bool, quiet: bool) -> Result<RunInput, CliError> {
    read_run_input_from(read_domain(path)?, strict, quiet)
}

fn read_run_input_from(read: DomainFile, strict: bool, quiet: bool) -> Result<RunInput, CliError> {
    let policy = if strict { DuplicatePolicy::Refuse } else { DuplicatePolicy::Merge };
    // With the heights of an `x y z` file: terrain criteria are measured on them.
    let set = domain_point_set(&read, policy)?;
    if !quiet {
        for warning in duplicate_warnings(&read.file, &set.duplicates, DUPLICATES_NAMED) {
            eprintln!("{warning}");
        }
    }
    let (domain, domain_spec) = if read.domain.is_plain() {
        (None, None)
    } else {
        (Some(triangulate_domain(&read, &set)?), Some(read.domain.spec(&set.index_map)))
    };
    Ok(RunInput { points: set.points, domain, domain_spec })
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
            // Triangle writes the segments and holes of a domain's mesh to
            // the .poly beside the .ele.
            let poly_path = path.with_extension("poly");
            let (segments, holes) = if poly_path.exists() {
                let poly = formats::read_poly_for_node(
                    &read_text_file(&poly_path)?,
                    node.first_index,
                    node.points.points.len(),
                )
                .map_err(|e| parse_error(&poly_path, &e))?;
                (poly.segments, poly.holes)
            } else {
                (Vec::new(), Vec::new())
            };
            return Ok(MeshData {
                points: node.points.points,
                triangles,
                heights: node.points.heights,
                segments,
                holes,
                ..Default::default()
            });
        }
    };
    read.map_err(|e| parse_error(path, &e))
}

/// The check points of `--check-points FILE` (`x y z` per line), kept with
/// the file for messages.
#[derive(Debug)]
pub struct CheckPointFile(PointFile);

/// Reads `--check-points FILE`: `x y z` lines (comments, blank lines and a
/// header as in a point file); a line without its height is refused.
pub fn read_check_points(path: &Path) -> Result<CheckPointFile, CliError> {
    let text = read_text_file(path)?;
    let parsed = formats::read_check_points(&text).map_err(|e| parse_error(path, &e))?;
    Ok(CheckPointFile(PointFile { path: path.to_path_buf(), parsed }))
}

impl CheckPointFile {
    /// `tri` (a triangulation of the region the objective will see) with
    /// these check points on its points; a check point outside that region
    /// is refused, naming its line.
    pub fn attach(&self, tri: Triangulation, region: &str) -> Result<Triangulation, CliError> {
        let file = &self.0;
        let z = file.parsed.heights.as_deref().unwrap_or_default();
        let samples: Vec<_> = file.parsed.points.iter().copied().zip(z.iter().copied()).collect();
        let tri =
            tri.with_check_points(&samples).map_err(|e| CliError::input(format!("{}: {e}", file.path.display())))?;
        if let Some(i) = tri.first_check_point_outside() {
            let i = i as usize;
            let p = samples[i].0;
            return Err(CliError::input(format!(
                "{}: check point ({}, {}) lies outside {region}: the interpolation error is measured inside it only",
                file.locate(i),
                p.x,
                p.y
            )));
        }
        Ok(tri)
    }
}

impl RunInput {
    /// The run's points (and the domain's triangulation) with the check
    /// points of `file`, each of which must lie in the region.
    pub fn with_check_points(self, file: &CheckPointFile) -> Result<RunInput, CliError> {
        let domain_spec = self.domain_spec;
        let (domain, region) = match self.domain {
            Some(cdt) => (Some(file.attach(cdt, "the domain (its boundary and holes)")?), None),
            None => (None, Some(file.attach(trivolve_geom::delaunay(&self.points), "the convex hull of the points")?)),
        };
        let points = domain.as_ref().or(region.as_ref()).map(|t| t.points().clone()).unwrap_or(self.points);
        Ok(RunInput { points, domain, domain_spec })
    }
}
