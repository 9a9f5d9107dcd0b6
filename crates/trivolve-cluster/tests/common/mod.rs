//! What the cluster's test files share: the committed examples
//! (`examples/domain`, `examples/terrain`) read as `trivolve optimize` reads
//! them.

#![allow(dead_code)] // each test file uses its own subset

use std::path::Path;

use trivolve_geom::formats::Format;
use trivolve_geom::{constrained_delaunay, DomainSpec, PointSet, Triangulation};

/// A file of the repository's `examples/`.
pub fn example(path: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(path)).unwrap()
}

/// `examples/domain/square-two-holes.poly` (a square with two holes and a
/// breakline) as `trivolve optimize` reads it, with heights
/// z = sin(0.7 x) + 0.3 y, and its constrained Delaunay triangulation.
pub fn example_domain() -> (PointSet, DomainSpec, Triangulation) {
    let parsed = trivolve_geom::formats::read_domain(&example("domain/square-two-holes.poly"), Format::Poly).unwrap();
    let set = PointSet::new(parsed.points.points.clone()).unwrap();
    let spec = parsed.spec(&set.index_map);
    let z = set.points.points().iter().map(|p| (0.7 * p.x).sin() + 0.3 * p.y).collect();
    let points = set.points.with_heights(z).unwrap();
    let cdt = constrained_delaunay(&points, &spec).unwrap();
    (points, spec, cdt)
}

/// `examples/terrain/ridge.xyz`: its points with their heights.
pub fn ridge() -> PointSet {
    let parsed = trivolve_geom::formats::read_points(&example("terrain/ridge.xyz"), Format::Text).unwrap();
    let set = PointSet::new(parsed.points).unwrap();
    set.with_input_heights(parsed.heights.as_deref().unwrap()).unwrap()
}

/// [`ridge`] with the check points of `examples/terrain/ridge-check.xyz`.
pub fn example_terrain() -> PointSet {
    let check = trivolve_geom::formats::read_check_points(&example("terrain/ridge-check.xyz")).unwrap();
    let z = check.heights.unwrap();
    let samples: Vec<_> = check.points.into_iter().zip(z).collect();
    ridge().with_check_points(&samples).unwrap()
}
