//! The entry functions of the fuzz targets: each takes arbitrary bytes, feeds
//! them to one reader of hostile input, and panics only when a property the
//! reader promises is broken (a panic inside the reader is a finding too).
//!
//! The same functions replay the committed corpus in the main workspace's
//! `tests/tests/fuzz_corpus.rs` (this file is compiled there by path), so a
//! plain `cargo test` re-checks every corpus file without nightly or libFuzzer.
//!
//! Properties checked beyond "no panic, no hang":
//! - point readers: one origin per point, origins on lines that exist; the
//!   points, once a `PointSet`, triangulate into a valid Delaunay mesh; text
//!   written back reads as the same points;
//! - mesh JSON: a mesh that validates, written and read again, is the same mesh;
//! - objectives: the printed form parses back to the same objective;
//! - job specs: a spec that converts, written canonically and converted
//!   again, is the same spec.

use prost::Message;
use trivolve_geom::formats::{self, Format, ParsedPoints};
use trivolve_geom::{DuplicatePolicy, Point, PointSet};

/// Inputs above this many points are skipped past parsing: the Delaunay
/// check would only make each run slower, not find more.
const MAX_TRIANGULATED: usize = 2_000;

fn text(data: &[u8]) -> Option<&str> {
    std::str::from_utf8(data).ok()
}

fn same_points(a: &[Point], b: &[Point]) -> bool {
    // `==` on f64: -0.0 equals 0.0, as the formats promise.
    a.len() == b.len() && a.iter().zip(b).all(|(p, q)| p.x == q.x && p.y == q.y)
}

/// What every point reader promises, and what the points must survive.
fn check_points(source: &str, parsed: &ParsedPoints) {
    assert_eq!(parsed.points.len(), parsed.origins.len(), "one origin per point");
    let lines = source.lines().count().max(1);
    for o in &parsed.origins {
        assert!(o.line >= 1 && o.line <= lines, "origin line {} of {lines}", o.line);
    }
    if parsed.points.len() > MAX_TRIANGULATED {
        return;
    }
    let written = formats::write_points_text(&parsed.points);
    let again = formats::read_text(&written).expect("written text reads back");
    assert!(same_points(&parsed.points, &again.points), "text round trip");
    let _ = PointSet::with_policy(parsed.points.clone(), DuplicatePolicy::Refuse);
    if let Ok(set) = PointSet::with_policy(parsed.points.clone(), DuplicatePolicy::Merge) {
        let tri = trivolve_geom::delaunay(&set.points);
        tri.validate().expect("the Delaunay triangulation of accepted points is valid");
    }
}

fn points(data: &[u8], format: Format) {
    let Some(source) = text(data) else { return };
    if let Ok(parsed) = formats::read_points(source, format) {
        check_points(source, &parsed);
    }
}

/// Plain text points (`x y` or `x,y` per line).
pub fn points_text(data: &[u8]) {
    points(data, Format::Text)
}

/// Triangle's `.node`.
pub fn points_node(data: &[u8]) {
    points(data, Format::Node)
}

/// GeoJSON points.
pub fn points_geojson(data: &[u8]) {
    points(data, Format::GeoJson)
}

/// The JSON mesh contract.
pub fn mesh_json(data: &[u8]) {
    let Some(source) = text(data) else { return };
    let Ok(mesh) = formats::read_mesh_json(source) else { return };
    let Ok(tri) = mesh.to_triangulation() else { return };
    let written = formats::MeshOut::new(&tri).to_json();
    let again = formats::read_mesh_json(&written).expect("a written mesh reads back");
    let again = again.into_triangulation().expect("a written mesh validates");
    assert!(same_points(tri.points().points(), again.points().points()), "mesh points round trip");
    assert_eq!(tri.triangles(), again.triangles(), "mesh triangles round trip");
}

/// The objective grammar (`0.6*mw + 0.4*mamis; normalize=reference`).
pub fn objective(data: &[u8]) {
    let Some(source) = text(data) else { return };
    let Ok(o) = trivolve_criteria::Objective::parse(source) else { return };
    let printed = o.to_string();
    let again = trivolve_criteria::Objective::parse(&printed)
        .unwrap_or_else(|e| panic!("the printed objective {printed:?} does not parse: {e}"));
    assert_eq!(o, again, "objective round trip through {printed:?}");
}

/// A `SubmitJobRequest` off the wire: its spec, points and geometry, converted
/// as the coordinator converts them.
pub fn job_spec(data: &[u8]) {
    let Ok(req) = trivolve_proto::v1::SubmitJobRequest::decode(data) else { return };
    if let Some(spec) = &req.spec {
        if let Ok(run) = trivolve_proto::run_spec_from_job_spec(spec) {
            let canonical = trivolve_proto::job_spec_from_run_spec(&run);
            let mut again = trivolve_proto::run_spec_from_job_spec(&canonical).expect("the canonical spec converts");
            // A time limit travels as seconds in a double: equal to rounding.
            let (a, b) = (run.termination.time_limit, again.termination.time_limit);
            assert_eq!(a.is_some(), b.is_some(), "time limit round trip");
            if let (Some(a), Some(b)) = (a, b) {
                let (a, b) = (a.as_secs_f64(), b.as_secs_f64());
                assert!((a - b).abs() <= a * 1e-15 + 1e-9, "time limit {a} s came back as {b} s");
            }
            again.termination.time_limit = run.termination.time_limit;
            assert_eq!(run, again, "job spec round trip");
        }
    }
    if let Some(points) = &req.points {
        if points.xy.len() / 2 <= MAX_TRIANGULATED {
            let policy = if req.merge_duplicates { DuplicatePolicy::Merge } else { DuplicatePolicy::Refuse };
            if let Ok(set) = trivolve_proto::point_set_from_proto(points, policy) {
                trivolve_geom::delaunay(&set).validate().expect("accepted points triangulate");
            }
            // A geometry the coordinator accepts is a domain that validates, and goes back to the wire unchanged.
            if let Ok(region) = trivolve_proto::region_from_proto(points, req.geometry.as_ref(), policy) {
                if let Some(cdt) = region.domain() {
                    cdt.validate().expect("an accepted domain triangulates");
                }
                // Stored as the coordinator stores it: over the distinct points.
                let stored = trivolve_proto::geometry_to_proto(&region);
                let distinct = trivolve_proto::points_to_proto(region.points().points());
                let again = trivolve_proto::region_from_proto(&distinct, stored.as_ref(), DuplicatePolicy::Refuse)
                    .expect("a stored geometry is accepted again");
                assert_eq!(trivolve_proto::geometry_to_proto(&again), stored, "geometry round trip");
            }
        }
    }
}
