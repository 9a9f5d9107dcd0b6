//! Jonathan Shewchuk's Triangle formats: `.node` (points) and `.ele`
//! (triangles).
//!
//! `.node`: a header `<#vertices> <dimension = 2> <#attributes> <#boundary
//! markers, 0 or 1>`, then one line per vertex `<index> <x> <y> [attributes...]
//! [marker]`. `.ele`: a header `<#triangles> <nodes per triangle, 3 or 6>
//! <#attributes>`, then `<index> <a> <b> <c> [more nodes] [attributes...]`.
//! Indices start at 0 or 1 (the first vertex decides) and the `.ele` uses the
//! `.node`'s numbering. `#` starts a comment. We write 0-based files.

use std::fmt::Write;

use super::lines::{significant_lines, Line};
use super::mesh_json::push_f64;
use super::{MeshData, Origin, ParseError, ParsedPoints, Reason};
use crate::Triangulation;

/// The points of a `.node` file, and the number of its first vertex (0 or 1),
/// which the matching `.ele` file's vertex numbers are relative to.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NodeFile {
    /// The vertices with their lines and heights.
    pub points: ParsedPoints,
    /// The number of the first vertex (0 or 1) as the file writes it.
    pub first_index: u64,
}

/// Reads a `.node` file. Attributes and boundary markers are checked to be
/// numbers; the first attribute, if any, is kept as the vertex's height
/// (`points.heights`), the rest are dropped.
///
/// ```
/// use trivolve_geom::formats::read_node;
/// let node = read_node("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n").unwrap();
/// assert_eq!(node.first_index, 1);
/// assert_eq!(node.points.points.len(), 3);
/// ```
pub fn read_node(text: &str) -> Result<NodeFile, ParseError> {
    let mut lines = significant_lines(text);
    let header =
        lines.next().ok_or_else(|| ParseError::whole(Reason::Invalid("empty .node file (no header)".into())))?;
    let vh = vertex_header(&header)?;
    let mut node = NodeFile::default();
    for line in lines {
        if node.points.points.len() as u64 == vh.count {
            return Err(line.error(Reason::Invalid(format!("more vertices than the header's {}", vh.count))));
        }
        vertex_line(&line, &vh, &mut node)?;
    }
    vertex_count_check(&header, &vh, &node, ".node header")?;
    Ok(node)
}

/// A vertex section's header: `<#vertices> [dimension = 2] [#attributes] [#markers]`.
struct VertexHeader {
    count: u64,
    attributes: u64,
    markers: u64,
}

fn vertex_header(header: &Line<'_>) -> Result<VertexHeader, ParseError> {
    let fields = header.tokens();
    if fields.len() > 4 {
        return Err(header.error(Reason::ValueCount {
            expected: "a header of at most 4 numbers (#vertices dimension #attributes #markers)".into(),
            found: fields.len(),
        }));
    }
    // Triangle lets trailing header fields default to 2, 0 and 0.
    let count = header.unsigned(fields[0], "the number of vertices")?;
    let dimension = fields.get(1).map_or(Ok(2), |t| header.unsigned(t, "the dimension (2)"))?;
    if dimension != 2 {
        return Err(header.error_at(fields[1], Reason::Invalid(format!("dimension must be 2, found {dimension}"))));
    }
    let attributes = fields.get(2).map_or(Ok(0), |t| header.unsigned(t, "the number of attributes"))?;
    let markers = fields.get(3).map_or(Ok(0), |t| header.unsigned(t, "the number of boundary markers (0 or 1)"))?;
    if markers > 1 {
        return Err(header.error_at(
            fields[3],
            Reason::Invalid(format!("the number of boundary markers must be 0 or 1, found {markers}")),
        ));
    }
    Ok(VertexHeader { count, attributes, markers })
}

/// One vertex line `<index> <x> <y> [attributes...] [marker]`; the first
/// attribute, if any, is the vertex's height.
fn vertex_line(line: &Line<'_>, vh: &VertexHeader, node: &mut NodeFile) -> Result<(), ParseError> {
    let (attributes, markers) = (vh.attributes, vh.markers);
    let per_line = 3 + attributes + markers;
    let fields = line.tokens();
    if fields.len() as u64 != per_line {
        return Err(line.error(Reason::ValueCount {
            expected: format!("{per_line} values (index x y, {attributes} attributes, {markers} markers)"),
            found: fields.len(),
        }));
    }
    let index = line.unsigned(fields[0], "a vertex number")?;
    if node.points.points.is_empty() {
        if index > 1 {
            return Err(line.error_at(
                fields[0],
                Reason::Invalid(format!("the first vertex must be numbered 0 or 1, found {index}")),
            ));
        }
        node.first_index = index;
    }
    let expected = node.first_index + node.points.points.len() as u64;
    if index != expected {
        return Err(line.error_at(fields[0], Reason::Invalid(format!("vertex number {index}, expected {expected}"))));
    }
    let x = line.coordinate(fields[1])?;
    let y = line.coordinate(fields[2])?;
    for extra in &fields[3..] {
        line.coordinate(extra)?;
    }
    if attributes > 0 {
        let z = line.coordinate(fields[3])?;
        node.points.heights.get_or_insert_with(Vec::new).push(z);
    }
    node.points.points.push(crate::Point::new(x, y));
    node.points.origins.push(Origin::line(line.number));
    Ok(())
}

fn vertex_count_check(
    header: &Line<'_>,
    vh: &VertexHeader,
    node: &NodeFile,
    what: &'static str,
) -> Result<(), ParseError> {
    if (node.points.points.len() as u64) < vh.count {
        return Err(header.error(Reason::CountMismatch {
            header: what,
            declared: vh.count as usize,
            found: node.points.points.len(),
            items: "vertices",
        }));
    }
    Ok(())
}

/// A planar straight-line graph from Triangle's `.poly`: the vertices (with
/// heights from their first attribute), the segments (0-based, as pairs of
/// vertex indices) and the hole points, each with its line.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PolyFile {
    /// The vertices with their lines and heights (from their first attribute).
    pub points: ParsedPoints,
    /// The number of the first vertex (0 or 1) in the file.
    pub first_index: u64,
    /// The segments, as 0-based pairs of vertex indices.
    pub segments: Vec<[u32; 2]>,
    /// Where each segment came from, one per segment.
    pub segment_origins: Vec<Origin>,
    /// The hole points.
    pub holes: Vec<crate::Point>,
    /// Where each hole point came from, one per hole.
    pub hole_origins: Vec<Origin>,
}

/// Reads a `.poly` file: a vertex section as in `.node` (its count must not
/// be 0: vertices in a separate `.node` are not read), then
/// `<#segments> <#markers>` and `<index> <a> <b> [marker]` lines, then
/// `<#holes>` and `<index> <x> <y>` lines, then optionally `<#regions>`:
/// regional attributes and area constraints are refused (there is no region
/// attribute in a trivolve mesh, and area constraints need Steiner points).
///
/// ```
/// use trivolve_geom::formats::read_poly;
/// let poly = read_poly("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n3 0\n1 1 2\n2 2 3\n3 3 1\n0\n").unwrap();
/// assert_eq!(poly.segments, vec![[0, 1], [1, 2], [2, 0]]);
/// ```
pub fn read_poly(text: &str) -> Result<PolyFile, ParseError> {
    read_poly_impl(text, None)
}

/// Reads the `.poly` that goes with a `.node` (Triangle's output for a
/// domain): when it lists no vertices of its own, its segments use the
/// `.node`'s numbering (`first_index`, `points` vertices) and the returned
/// points are empty.
pub fn read_poly_for_node(text: &str, first_index: u64, points: usize) -> Result<PolyFile, ParseError> {
    read_poly_impl(text, Some((first_index, points)))
}

fn read_poly_impl(text: &str, node_numbering: Option<(u64, usize)>) -> Result<PolyFile, ParseError> {
    let mut lines = significant_lines(text);
    let header =
        lines.next().ok_or_else(|| ParseError::whole(Reason::Invalid("empty .poly file (no header)".into())))?;
    let vh = vertex_header(&header)?;
    if vh.count == 0 && node_numbering.is_none() {
        return Err(header.error(Reason::Invalid(
            "the .poly lists no vertices (Triangle's separate .node is not read): put the vertices in the .poly".into(),
        )));
    }
    let mut node = NodeFile::default();
    let mut last = header;
    while (node.points.points.len() as u64) < vh.count {
        let Some(line) = lines.next() else {
            vertex_count_check(&header, &vh, &node, ".poly header")?;
            break;
        };
        vertex_line(&line, &vh, &mut node)?;
        last = line;
    }
    let (first_index, n) = match node_numbering {
        Some(numbering) if vh.count == 0 => numbering,
        _ => (node.first_index, node.points.points.len()),
    };
    let mut poly = PolyFile { points: node.points, first_index, ..PolyFile::default() };

    let missing = |last: &Line<'_>, what: &str| {
        ParseError::at_line(last.number, Reason::Invalid(format!("the file ends before the {what} header")))
    };
    let seg_header = lines.next().ok_or_else(|| missing(&last, "segment"))?;
    let fields = seg_header.tokens();
    if fields.is_empty() || fields.len() > 2 {
        return Err(seg_header.error(Reason::ValueCount {
            expected: "a segment header of 1 or 2 numbers (#segments #markers)".into(),
            found: fields.len(),
        }));
    }
    let seg_count = seg_header.unsigned(fields[0], "the number of segments")?;
    let seg_markers =
        fields.get(1).map_or(Ok(0), |t| seg_header.unsigned(t, "the number of boundary markers (0 or 1)"))?;
    if seg_markers > 1 {
        return Err(seg_header.error_at(
            fields[1],
            Reason::Invalid(format!("the number of boundary markers must be 0 or 1, found {seg_markers}")),
        ));
    }
    last = seg_header;
    let mut seg_base = poly.first_index;
    for k in 0..seg_count {
        let line = lines.next().ok_or_else(|| {
            seg_header.error(Reason::CountMismatch {
                header: "segment header",
                declared: seg_count as usize,
                found: k as usize,
                items: "segments",
            })
        })?;
        let fields = line.tokens();
        let per_line = 3 + seg_markers as usize;
        if fields.len() != per_line {
            return Err(line.error(Reason::ValueCount {
                expected: format!("{per_line} values (index a b, {seg_markers} markers)"),
                found: fields.len(),
            }));
        }
        let index = line.unsigned(fields[0], "a segment number")?;
        // Numbered consecutively from 0 or 1, like the vertices.
        if k == 0 {
            seg_base = if index <= 1 { index } else { poly.first_index };
        }
        let expected = seg_base + k;
        if index != expected {
            return Err(
                line.error_at(fields[0], Reason::Invalid(format!("segment number {index}, expected {expected}")))
            );
        }
        let a = vertex_of(&line, fields[1], poly.first_index, n, "vertices in the .poly")?;
        let b = vertex_of(&line, fields[2], poly.first_index, n, "vertices in the .poly")?;
        if let Some(m) = fields.get(3) {
            line.coordinate(m)?;
        }
        poly.segments.push([a, b]);
        poly.segment_origins.push(Origin::line(line.number));
        last = line;
    }
    let hole_header = lines.next().ok_or_else(|| missing(&last, "hole"))?;
    let fields = hole_header.tokens();
    if fields.len() != 1 {
        return Err(hole_header
            .error(Reason::ValueCount { expected: "a hole header of 1 number (#holes)".into(), found: fields.len() }));
    }
    let hole_count = hole_header.unsigned(fields[0], "the number of holes")?;
    let mut hole_base = poly.first_index;
    for k in 0..hole_count {
        let line = lines.next().ok_or_else(|| {
            hole_header.error(Reason::CountMismatch {
                header: "hole header",
                declared: hole_count as usize,
                found: k as usize,
                items: "holes",
            })
        })?;
        let fields = line.tokens();
        if fields.len() != 3 {
            return Err(line.error(Reason::ValueCount { expected: "3 values (index x y)".into(), found: fields.len() }));
        }
        let index = line.unsigned(fields[0], "a hole number")?;
        if k == 0 {
            hole_base = if index <= 1 { index } else { poly.first_index };
        }
        let expected = hole_base + k;
        if index != expected {
            return Err(line.error_at(fields[0], Reason::Invalid(format!("hole number {index}, expected {expected}"))));
        }
        let (x, y) = (line.coordinate(fields[1])?, line.coordinate(fields[2])?);
        poly.holes.push(crate::Point::new(x, y));
        poly.hole_origins.push(Origin::line(line.number));
    }
    if let Some(region_header) = lines.next() {
        let fields = region_header.tokens();
        let regions = match fields.as_slice() {
            [one] => region_header.unsigned(one, "the number of regional attributes")?,
            _ => {
                return Err(region_header.error(Reason::ValueCount {
                    expected: "a region header of 1 number (#regional attributes) or the end of the file".into(),
                    found: fields.len(),
                }))
            }
        };
        if regions > 0 {
            return Err(region_header.error(Reason::Invalid(format!(
                "{regions} regional attribute(s) / area constraint(s): not supported (a trivolve mesh has no \
                 region attributes, and area constraints need added points); remove the region section"
            ))));
        }
        if let Some(extra) = lines.next() {
            return Err(extra.error(Reason::Invalid("unexpected line after the region section".into())));
        }
    }
    Ok(poly)
}

fn vertex_of(
    line: &Line<'_>,
    token: &str,
    first_index: u64,
    points: usize,
    items: &'static str,
) -> Result<u32, ParseError> {
    let v = line.unsigned(token, "a vertex number")?;
    match v.checked_sub(first_index) {
        Some(k) if k < points as u64 => Ok(k as u32),
        _ => Err(line.error_at(token, Reason::IndexOutOfRange { index: v.to_string(), count: points, items })),
    }
}

/// Writes a `.poly` (0-based) of points, segments and holes: heights, when
/// given, as the one vertex attribute.
pub fn poly_text(
    points: &[crate::Point],
    heights: Option<&[f64]>,
    segments: &[[u32; 2]],
    holes: &[crate::Point],
) -> String {
    let mut out = String::with_capacity(48 * points.len() + 24 * segments.len() + 64);
    let attrs = usize::from(heights.is_some());
    let _ = writeln!(out, "# {} vertices, 2 dimensions, {attrs} attributes (height), 0 boundary markers", points.len());
    let _ = writeln!(out, "{} 2 {attrs} 0", points.len());
    for (i, p) in points.iter().enumerate() {
        let _ = write!(out, "{i} ");
        push_f64(&mut out, p.x);
        out.push(' ');
        push_f64(&mut out, p.y);
        if let Some(z) = heights.and_then(|h| h.get(i)) {
            out.push(' ');
            push_f64(&mut out, *z);
        }
        out.push('\n');
    }
    let _ = writeln!(out, "# segments\n{} 0", segments.len());
    for (i, [a, b]) in segments.iter().enumerate() {
        let _ = writeln!(out, "{i} {a} {b}");
    }
    let _ = writeln!(out, "# holes\n{}", holes.len());
    for (i, h) in holes.iter().enumerate() {
        let _ = write!(out, "{i} ");
        push_f64(&mut out, h.x);
        out.push(' ');
        push_f64(&mut out, h.y);
        out.push('\n');
    }
    out
}

/// Writes the `.poly` of a triangulation: its points, its constrained
/// segments and its holes (none without a domain).
pub fn write_poly(t: &Triangulation) -> String {
    let (segments, holes) = t.domain().map_or((&[][..], &[][..]), |d| (d.segments(), d.holes()));
    poly_text(t.points().points(), t.points().heights(), segments, holes)
}

/// Writes Triangle's `.edge` (0-based): every edge once, with boundary marker
/// 1 for a constrained segment (or a boundary edge) and 0 otherwise.
pub fn write_edge(t: &Triangulation) -> String {
    let edges = t.edge_list();
    let mut out = String::with_capacity(24 * edges.len() + 64);
    let _ = writeln!(out, "# {} edges, 1 boundary marker (1: constrained or boundary)", edges.len());
    let _ = writeln!(out, "{} 1", edges.len());
    let boundary: std::collections::HashSet<(u32, u32)> = t
        .edges()
        .filter(|e| t.twin(*e).is_none())
        .map(|e| {
            let (a, b) = t.edge_vertices(e);
            (a.min(b), a.max(b))
        })
        .collect();
    for (i, &(a, b)) in edges.iter().enumerate() {
        let constrained = boundary.contains(&(a, b)) || t.domain().is_some_and(|d| d.is_constrained(a, b));
        let _ = writeln!(out, "{i} {a} {b} {}", u8::from(constrained));
    }
    out
}

/// Writes Triangle's `.neigh` (0-based): for each triangle the neighbours
/// opposite its three corners, `-1` on the boundary.
pub fn write_neigh(t: &Triangulation) -> String {
    let adj = t.adjacency();
    let mut out = String::with_capacity(32 * adj.len() + 64);
    let _ = writeln!(out, "# {} triangles, 3 neighbours each (opposite corners 0, 1, 2; -1: none)", adj.len());
    let _ = writeln!(out, "{} 3", adj.len());
    for (i, a) in adj.iter().enumerate() {
        let _ = write!(out, "{i}");
        for &u in a {
            if u == crate::NONE {
                out.push_str(" -1");
            } else {
                let _ = write!(out, " {u}");
            }
        }
        out.push('\n');
    }
    out
}

/// Reads a `.ele` file whose vertex numbers start at `first_index` (from the
/// `.node`) and must name one of `points` vertices. Returns 0-based triangles,
/// and for every triangle its line. Of second-order (6-node) triangles the
/// three corners are kept.
pub fn read_ele(text: &str, first_index: u64, points: usize) -> Result<(Vec<[u32; 3]>, Vec<usize>), ParseError> {
    let mut lines = significant_lines(text);
    let header =
        lines.next().ok_or_else(|| ParseError::whole(Reason::Invalid("empty .ele file (no header)".into())))?;
    let fields = header.tokens();
    if fields.is_empty() || fields.len() > 3 {
        return Err(header.error(Reason::ValueCount {
            expected: "a header of at most 3 numbers (#triangles nodes-per-triangle #attributes)".into(),
            found: fields.len(),
        }));
    }
    let count = header.unsigned(fields[0], "the number of triangles")?;
    let nodes = fields.get(1).map_or(Ok(3), |t| header.unsigned(t, "the nodes per triangle (3 or 6)"))?;
    if nodes != 3 && nodes != 6 {
        return Err(
            header.error_at(fields[1], Reason::Invalid(format!("nodes per triangle must be 3 or 6, found {nodes}")))
        );
    }
    let attributes = fields.get(2).map_or(Ok(0), |t| header.unsigned(t, "the number of attributes"))?;
    let per_line = 1 + nodes + attributes;

    let mut triangles = Vec::new();
    let mut triangle_lines = Vec::new();
    for line in lines {
        let fields = line.tokens();
        if triangles.len() as u64 == count {
            return Err(line.error(Reason::Invalid(format!("more triangles than the header's {count}"))));
        }
        if fields.len() as u64 != per_line {
            return Err(line.error(Reason::ValueCount {
                expected: format!("{per_line} values (index, {nodes} vertices, {attributes} attributes)"),
                found: fields.len(),
            }));
        }
        let index = line.unsigned(fields[0], "a triangle number")?;
        let expected = first_index + triangles.len() as u64;
        if index != expected {
            return Err(
                line.error_at(fields[0], Reason::Invalid(format!("triangle number {index}, expected {expected}")))
            );
        }
        let mut tri = [0u32; 3];
        for (slot, token) in tri.iter_mut().zip(&fields[1..4]) {
            *slot = vertex(&line, token, first_index, points)?;
        }
        for token in &fields[4..1 + nodes as usize] {
            vertex(&line, token, first_index, points)?;
        }
        for token in &fields[1 + nodes as usize..] {
            line.coordinate(token)?;
        }
        triangles.push(tri);
        triangle_lines.push(line.number);
    }
    if (triangles.len() as u64) < count {
        return Err(header.error(Reason::CountMismatch {
            header: ".ele header",
            declared: count as usize,
            found: triangles.len(),
            items: "triangles",
        }));
    }
    Ok((triangles, triangle_lines))
}

fn vertex(line: &Line<'_>, token: &str, first_index: u64, points: usize) -> Result<u32, ParseError> {
    vertex_of(line, token, first_index, points, "vertices in the .node file")
}

/// Which of the two files a [`read_node_ele`] error is in.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NodeEleError {
    /// The error is in the `.node` file.
    #[error(".node: {0}")]
    Node(ParseError),
    /// The error is in the `.ele` file.
    #[error(".ele: {0}")]
    Ele(ParseError),
}

/// Reads a mesh from a `.node` and its `.ele`, as 0-based [`MeshData`].
pub fn read_node_ele(node: &str, ele: &str) -> Result<MeshData, NodeEleError> {
    let node = read_node(node).map_err(NodeEleError::Node)?;
    let (triangles, _) = read_ele(ele, node.first_index, node.points.points.len()).map_err(NodeEleError::Ele)?;
    Ok(MeshData { points: node.points.points, triangles, heights: node.points.heights, ..MeshData::default() })
}

/// Writes the points of `t` as a 0-based `.node` file (no markers).
///
/// A terrain's heights are written as the one attribute of each vertex.
pub fn write_node(t: &Triangulation) -> String {
    match t.points().heights() {
        None => node_text(t.points().points()),
        Some(z) => node_text_z(t.points().points(), z),
    }
}

pub(crate) fn node_text(points: &[crate::Point]) -> String {
    let mut out = String::with_capacity(48 * points.len() + 32);
    let _ = writeln!(out, "# {} vertices, 2 dimensions, 0 attributes, 0 boundary markers", points.len());
    let _ = writeln!(out, "{} 2 0 0", points.len());
    for (i, p) in points.iter().enumerate() {
        let _ = write!(out, "{i} ");
        push_f64(&mut out, p.x);
        out.push(' ');
        push_f64(&mut out, p.y);
        out.push('\n');
    }
    out
}

fn node_text_z(points: &[crate::Point], z: &[f64]) -> String {
    let mut out = String::with_capacity(64 * points.len() + 32);
    let _ = writeln!(out, "# {} vertices, 2 dimensions, 1 attribute (height), 0 boundary markers", points.len());
    let _ = writeln!(out, "{} 2 1 0", points.len());
    for (i, (p, h)) in points.iter().zip(z).enumerate() {
        let _ = write!(out, "{i} ");
        push_f64(&mut out, p.x);
        out.push(' ');
        push_f64(&mut out, p.y);
        out.push(' ');
        push_f64(&mut out, *h);
        out.push('\n');
    }
    out
}

/// Writes the triangles of `t` as a 0-based `.ele` file, to go with [`write_node`].
pub fn write_ele(t: &Triangulation) -> String {
    ele_text(t.triangles())
}

pub(crate) fn ele_text(tris: &[[u32; 3]]) -> String {
    let mut out = String::with_capacity(24 * tris.len() + 32);
    let _ = writeln!(out, "# {} triangles, 3 nodes each, 0 attributes; vertices numbered from 0", tris.len());
    let _ = writeln!(out, "{} 3 0", tris.len());
    for (i, [a, b, c]) in tris.iter().enumerate() {
        let _ = writeln!(out, "{i} {a} {b} {c}");
    }
    out
}

/// Both files of `t`: `(node, ele)`.
pub fn write_node_ele(t: &Triangulation) -> (String, String) {
    (write_node(t), write_ele(t))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node_err(text: &str) -> ParseError {
        read_node(text).unwrap_err()
    }

    #[test]
    fn reads_node_files_numbered_from_zero_or_one() {
        let text = "# a comment\n4 2 1 1\n1 0.0 0.0 7.5 1\n2 1 0 0.5 1  # east\n\n3 1 1 2 0\n4 0 1 2 1\n";
        let node = read_node(text).unwrap();
        assert_eq!(node.first_index, 1);
        assert_eq!(node.points.points.len(), 4);
        assert_eq!(node.points.origins.iter().map(|o| o.line).collect::<Vec<_>>(), vec![3, 4, 6, 7]);
        let zero = read_node("3 2 0 0\n0 0 0\n1 1 0\n2 0 1\n").unwrap();
        assert_eq!(zero.first_index, 0);
        // Trailing header fields default to 2, 0, 0.
        assert_eq!(read_node("2\n0 0 0\n1 1 1\n").unwrap().points.points.len(), 2);
    }

    #[test]
    fn node_count_mismatches_are_named() {
        let e = node_err("# header next\n10 2 0 0\n0 0 0\n1 1 0\n2 0 1\n3 1 1\n4 2 2\n5 3 3\n6 4 4\n7 5 5\n8 6 6\n");
        assert_eq!(e.to_string(), "line 2: .node header says 10 vertices but 9 found");
        assert_eq!(node_err("1 2 0 0\n0 0 0\n1 1 0\n").to_string(), "line 3: more vertices than the header's 1");
    }

    #[test]
    fn node_header_errors_are_named() {
        assert_eq!(node_err("").to_string(), "empty .node file (no header)");
        assert_eq!(node_err("3 3 0 0\n").to_string(), "line 1: dimension must be 2, found 3");
        assert_eq!(node_err("3 2 0 2\n").to_string(), "line 1: the number of boundary markers must be 0 or 1, found 2");
        assert_eq!(node_err("x 2 0 0\n").to_string(), "line 1: expected the number of vertices, found 'x'");
        assert_eq!(node_err("-3 2 0 0\n").to_string(), "line 1: expected the number of vertices, found '-3'");
        assert!(matches!(node_err("3 2 0 0 0\n").reason, Reason::ValueCount { found: 5, .. }));
    }

    #[test]
    fn node_vertex_errors_are_named() {
        assert_eq!(
            node_err("3 2 0 1\n0 0 0 1\n1 1 0\n").to_string(),
            "line 3: expected 4 values (index x y, 0 attributes, 1 markers), found 3 values"
        );
        assert_eq!(node_err("2 2 0 0\n0 0 0\n2 1 0\n").to_string(), "line 3: vertex number 2, expected 1");
        assert_eq!(
            node_err("2 2 0 0\n5 0 0\n").to_string(),
            "line 2: the first vertex must be numbered 0 or 1, found 5"
        );
        let e = node_err("2 2 0 0\n0 0 0\n1 nan 0\n");
        assert_eq!(e.to_string(), "line 3: coordinate is not finite ('nan')");
        assert_eq!(e.column, Some(3));
        assert_eq!(node_err("2 2 0 0\n0 0 0\n1 1 abc\n").to_string(), "line 3: expected a number, found 'abc'");
        assert_eq!(node_err("1 2 1 0\n0 0 0 zz\n").to_string(), "line 2: expected a number, found 'zz'");
    }

    #[test]
    fn ele_files_are_checked_against_the_node() {
        let (tris, lines) = read_ele("2 3 0\n1 1 2 3\n# c\n2 3 4 1\n", 1, 4).unwrap();
        assert_eq!(tris, vec![[0, 1, 2], [2, 3, 0]]);
        assert_eq!(lines, vec![2, 4]);
        // Second-order triangles keep their corners; attributes are dropped.
        let (tris, _) = read_ele("1 6 1\n0 0 1 2 3 4 5 9.5\n", 0, 6).unwrap();
        assert_eq!(tris, vec![[0, 1, 2]]);
        let e = read_ele("1 3 0\n0 0 1 7\n", 0, 4).unwrap_err();
        assert_eq!(e.to_string(), "line 2: index 7 out of range (4 vertices in the .node file)");
        assert_eq!(e.column, Some(7));
        let e = read_ele("1 3 0\n1 0 1 2\n", 1, 4).unwrap_err();
        assert_eq!(e.to_string(), "line 2: index 0 out of range (4 vertices in the .node file)");
        assert_eq!(
            read_ele("3 3 0\n0 0 1 2\n", 0, 4).unwrap_err().to_string(),
            "line 1: .ele header says 3 triangles but 1 found"
        );
        assert_eq!(
            read_ele("1 4 0\n", 0, 4).unwrap_err().to_string(),
            "line 1: nodes per triangle must be 3 or 6, found 4"
        );
        assert_eq!(
            read_ele("1 3 0\n0 0 1\n", 0, 4).unwrap_err().to_string(),
            "line 2: expected 4 values (index, 3 vertices, 0 attributes), found 3 values"
        );
        assert_eq!(
            read_ele("1 3 0\n1 0 1 2\n", 0, 4).unwrap_err().to_string(),
            "line 2: triangle number 1, expected 0"
        );
        assert_eq!(
            read_ele("1 3 0\n0 0 1 2\n1 0 1 2\n", 0, 4).unwrap_err().to_string(),
            "line 3: more triangles than the header's 1"
        );
    }

    #[test]
    fn node_ele_errors_say_which_file() {
        assert!(matches!(read_node_ele("x", "1 3 0\n0 0 1 2\n"), Err(NodeEleError::Node(_))));
        let e = read_node_ele("3 2 0 0\n0 0 0\n1 1 0\n2 0 1\n", "1 3 0\n0 0 1 3\n").unwrap_err();
        assert_eq!(e.to_string(), ".ele: line 2: index 3 out of range (3 vertices in the .node file)");
    }

    #[test]
    fn one_based_triangle_files_read_as_zero_based_meshes() {
        let mesh = read_node_ele("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n", "1 3 0\n1 1 2 3\n").unwrap();
        assert_eq!(mesh.triangles, vec![[0, 1, 2]]);
        assert_eq!(mesh.to_triangulation().unwrap().num_triangles(), 1);
    }
}
