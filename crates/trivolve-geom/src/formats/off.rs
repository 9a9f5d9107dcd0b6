//! Object File Format (OFF), as read by Geomview, MeshLab and CGAL: a line
//! `OFF`, a line `<#vertices> <#faces> <#edges>`, vertices `x y z` and faces
//! `3 a b c` (0-based). z is the point's height: 0 for a planar mesh, the
//! terrain's heights when the points have them. Reading, the mesh is the
//! triangulation of the (x, y) projection and a nonzero z anywhere makes the
//! z column the heights; a face that is not a triangle is refused rather
//! than split.

use std::fmt::Write;

use super::lines::significant_lines;
use super::mesh_json::push_f64;
use super::{MeshData, ParseError, Reason};
use crate::{Point, Triangulation};

/// Writes `t` as OFF (z = its heights, or 0).
pub fn write_off(t: &Triangulation) -> String {
    off_text_z(t.points().points(), t.points().heights(), t.triangles())
}

#[cfg(test)]
pub(crate) fn off_text(points: &[Point], tris: &[[u32; 3]]) -> String {
    off_text_z(points, None, tris)
}

pub(crate) fn off_text_z(points: &[Point], heights: Option<&[f64]>, tris: &[[u32; 3]]) -> String {
    let mut out = String::with_capacity(48 * points.len() + 24 * tris.len() + 32);
    let _ = writeln!(out, "OFF\n{} {} 0", points.len(), tris.len());
    for (i, p) in points.iter().enumerate() {
        push_f64(&mut out, p.x);
        out.push(' ');
        push_f64(&mut out, p.y);
        match heights.and_then(|h| h.get(i)) {
            Some(&z) => {
                out.push(' ');
                push_f64(&mut out, z);
                out.push('\n');
            }
            None => out.push_str(" 0\n"),
        }
    }
    for [a, b, c] in tris {
        let _ = writeln!(out, "3 {a} {b} {c}");
    }
    out
}

/// Reads a planar triangle mesh from OFF. The counts may follow `OFF` on its
/// own line; colours after a face's indices are ignored.
pub fn read_off(text: &str) -> Result<MeshData, ParseError> {
    let mut lines = significant_lines(text);
    let first = lines.next().ok_or_else(|| ParseError::whole(Reason::Invalid("empty OFF file".into())))?;
    let mut first_tokens = first.tokens();
    if first_tokens[0] != "OFF" {
        return Err(first.error_at(
            first_tokens[0],
            Reason::Expected { expected: "the keyword OFF".into(), found: first_tokens[0].into() },
        ));
    }
    first_tokens.remove(0);
    let (counts_line, counts) = if first_tokens.is_empty() {
        let line = lines
            .next()
            .ok_or_else(|| ParseError::whole(Reason::Invalid("OFF file ends before the line of counts".into())))?;
        (line, line.tokens())
    } else {
        (first, first_tokens)
    };
    if counts.len() != 3 {
        return Err(counts_line
            .error(Reason::ValueCount { expected: "3 counts (#vertices #faces #edges)".into(), found: counts.len() }));
    }
    let vertices = counts_line.unsigned(counts[0], "the number of vertices")? as usize;
    let faces = counts_line.unsigned(counts[1], "the number of faces")? as usize;
    counts_line.unsigned(counts[2], "the number of edges")?;

    let mut mesh = MeshData::default();
    let mut z_column = Vec::new();
    for line in lines {
        let tokens = line.tokens();
        if mesh.points.len() < vertices {
            if tokens.len() != 3 {
                return Err(
                    line.error(Reason::ValueCount { expected: "3 coordinates (x y z)".into(), found: tokens.len() })
                );
            }
            let x = line.coordinate(tokens[0])?;
            let y = line.coordinate(tokens[1])?;
            let z = line.coordinate(tokens[2])?;
            z_column.push(z);
            mesh.points.push(Point::new(x, y));
        } else if mesh.triangles.len() < faces {
            let k = line.unsigned(tokens[0], "the number of face vertices")?;
            if k != 3 {
                return Err(line.error_at(
                    tokens[0],
                    Reason::Invalid(format!("a face of {k} vertices: only triangles can be read")),
                ));
            }
            if tokens.len() < 4 {
                return Err(
                    line.error(Reason::ValueCount { expected: "3 vertex indices".into(), found: tokens.len() - 1 })
                );
            }
            let mut tri = [0u32; 3];
            for (slot, token) in tri.iter_mut().zip(&tokens[1..4]) {
                let v = line.unsigned(token, "a vertex index")?;
                if v >= vertices as u64 {
                    return Err(line.error_at(
                        token,
                        Reason::IndexOutOfRange { index: v.to_string(), count: vertices, items: "vertices" },
                    ));
                }
                *slot = v as u32;
            }
            mesh.triangles.push(tri);
        } else {
            return Err(line.error(Reason::Invalid(format!(
                "more lines than the header's {vertices} vertices and {faces} faces"
            ))));
        }
    }
    if mesh.points.len() < vertices || mesh.triangles.len() < faces {
        let (declared, found, items) = if mesh.points.len() < vertices {
            (vertices, mesh.points.len(), "vertices")
        } else {
            (faces, mesh.triangles.len(), "faces")
        };
        return Err(counts_line.error(Reason::CountMismatch { header: "OFF header", declared, found, items }));
    }
    if z_column.iter().any(|&z| z != 0.0) {
        mesh.heights = Some(z_column);
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        read_off(text).unwrap_err().to_string()
    }

    #[test]
    fn reads_planar_triangle_meshes() {
        let mesh = read_off("OFF\n# comment\n3 1 0\n0 0 0\n1 0 0\n0 1 0.0\n3 0 1 2 255 0 0\n").unwrap();
        assert_eq!(mesh.points, vec![Point::new(0.0, 0.0), Point::new(1.0, 0.0), Point::new(0.0, 1.0)]);
        assert_eq!(mesh.triangles, vec![[0, 1, 2]]);
        assert_eq!(read_off("OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").unwrap().triangles.len(), 1);
    }

    #[test]
    fn z_is_the_height() {
        let mesh = read_off("OFF\n3 1 0\n0 0 1\n1 0 2.5\n0 1 0\n3 0 1 2\n").unwrap();
        assert_eq!(mesh.heights, Some(vec![1.0, 2.5, 0.0]));
        assert_eq!(read_off("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").unwrap().heights, None);
        let pts = [Point::new(0.0, 0.0), Point::new(1.0, 0.0), Point::new(0.0, 1.0)];
        let back = read_off(&off_text_z(&pts, Some(&[0.5, -1e-300, 7.0]), &[[0, 1, 2]])).unwrap();
        assert_eq!(back.heights, Some(vec![0.5, -1e-300, 7.0]));
    }

    #[test]
    fn refuses_what_it_cannot_represent() {
        assert_eq!(err(""), "empty OFF file");
        assert_eq!(err("PLY\n"), "line 1: expected the keyword OFF, found 'PLY'");
        assert_eq!(err("OFF\n"), "OFF file ends before the line of counts");
        assert_eq!(err("OFF\n3 1\n"), "line 2: expected 3 counts (#vertices #faces #edges), found 2 values");
        assert_eq!(err("OFF\n3 1 0\n0 0 0\n1 0 2.5\n"), "line 2: OFF header says 3 vertices but 2 found");
        assert_eq!(err("OFF\n3 1 0\n0 0 0\n1 0\n"), "line 4: expected 3 coordinates (x y z), found 2 values");
        assert_eq!(err("OFF\n3 1 0\n0 0 0\n1 0 0\ninf 1 0\n"), "line 5: coordinate is not finite ('inf')");
        assert_eq!(
            err("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2 0\n"),
            "line 6: a face of 4 vertices: only triangles can be read"
        );
        assert_eq!(err("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"), "line 6: index 3 out of range (3 vertices)");
        assert_eq!(
            err("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n"),
            "line 6: expected 3 vertex indices, found 2 values"
        );
        assert_eq!(err("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), "line 2: OFF header says 2 faces but 1 found");
        assert_eq!(err("OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n"), "line 2: OFF header says 4 vertices but 3 found");
        assert_eq!(
            err("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n"),
            "line 7: more lines than the header's 3 vertices and 1 faces"
        );
    }
}
