//! SVG pictures of triangulations and point sets, to look at results.
//!
//! A picture, not data: coordinates are mapped to a pixel frame (y up, as in
//! the plane, so flipped against SVG's y down) and rounded. Stroke widths and
//! point radii follow the typical spacing of the points, so the picture reads
//! at 20 points and at 100,000: beyond [`SvgOptions::max_point_markers`]
//! points are not drawn as markers (the edges show them), all edges are one
//! `<path>`, and filled triangles are grouped into one `<path>` per colour
//! band. Like the rest of the crate, this writes a `String` and does no I/O.

use std::fmt::Write;

use crate::{Point, Triangulation};

/// How to draw. `SvgOptions::default()` draws edges and points, no fill,
/// no title, 1000 pixels along the longer side.
#[derive(Clone, Debug)]
pub struct SvgOptions<'a> {
    /// Text above the picture.
    pub title: Option<String>,
    /// One value per triangle (in triangle order); triangles are filled by a
    /// perceptual colour ramp (viridis) from the smallest to the largest
    /// finite value, with a legend. Non-finite or missing values are grey.
    pub fill: Option<&'a [f64]>,
    /// What the fill values are, for the legend ("area", "min angle (deg)").
    pub fill_label: Option<String>,
    /// Length of the drawing's longer side, in pixels.
    pub size: f64,
    /// Points are drawn as markers up to this many points.
    pub max_point_markers: usize,
}

impl Default for SvgOptions<'_> {
    fn default() -> Self {
        SvgOptions { title: None, fill: None, fill_label: None, size: 1000.0, max_point_markers: 5000 }
    }
}

/// The viridis colour map sampled at ten evenly spaced stops (matplotlib's
/// values); colours in between are interpolated linearly.
const VIRIDIS: [[u8; 3]; 10] = [
    [0x44, 0x01, 0x54],
    [0x48, 0x28, 0x78],
    [0x3e, 0x4a, 0x89],
    [0x31, 0x68, 0x8e],
    [0x26, 0x82, 0x8e],
    [0x1f, 0x9e, 0x89],
    [0x35, 0xb7, 0x79],
    [0x6d, 0xcd, 0x59],
    [0xb4, 0xde, 0x2c],
    [0xfd, 0xe7, 0x25],
];

/// Triangles are filled in this many colour bands (one `<path>` each).
const FILL_BANDS: usize = 64;
const NO_VALUE_COLOUR: &str = "#cccccc";
const EDGE_COLOUR: &str = "#1f1f1f";
const POINT_COLOUR: &str = "#d62728";
const CONSTRAINED_COLOUR: &str = "#08306b";

/// The viridis colour at `t` in [0, 1] (clamped), as `#rrggbb`.
pub fn viridis(t: f64) -> String {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |k: usize| (a[k] as f64 + (b[k] as f64 - a[k] as f64) * f).round() as u8;
    format!("#{:02x}{:02x}{:02x}", mix(0), mix(1), mix(2))
}

/// Renders a triangulation: filled triangles (if asked), edges, the
/// constrained segments of a domain (heavier), points.
///
/// ```
/// use trivolve_geom::{delaunay, generate, svg, PointSet};
/// let t = delaunay(&PointSet::new(generate::uniform(20, 1)).unwrap().points);
/// let picture = svg::render(&t, &svg::SvgOptions::default());
/// assert!(picture.starts_with("<svg"));
/// assert_eq!(picture.matches("<circle").count(), 20);
/// ```
pub fn render(t: &Triangulation, options: &SvgOptions<'_>) -> String {
    let points = t.points().points();
    let frame = Frame::new(points, options);
    let mut out = frame.open(options);
    if let Some(values) = options.fill {
        draw_fill(&mut out, &frame, points, t.triangles(), values);
    }
    let edge_width = frame.edge_width();
    let _ = write!(
        out,
        "<path fill=\"none\" stroke=\"{EDGE_COLOUR}\" stroke-width=\"{}\" stroke-linecap=\"round\"{} d=\"",
        num(edge_width, 3),
        if options.fill.is_some() { " stroke-opacity=\"0.7\"" } else { "" }
    );
    for e in t.edges() {
        let (a, b) = t.edge_vertices(e);
        out.push('M');
        frame.push_xy(&mut out, points[a as usize]);
        out.push('L');
        frame.push_xy(&mut out, points[b as usize]);
    }
    out.push_str("\"/>\n");
    if let Some(domain) = t.domain() {
        // Constrained segments (the domain's boundary, its holes' rings and
        // its breaklines) over the edges, heavier; holes have no triangles,
        // so they stay empty.
        let _ = write!(
            out,
            "<path fill=\"none\" stroke=\"{CONSTRAINED_COLOUR}\" stroke-width=\"{}\" stroke-linecap=\"round\" d=\"",
            num(3.0 * edge_width, 3)
        );
        for &[a, b] in domain.segments() {
            out.push('M');
            frame.push_xy(&mut out, points[a as usize]);
            out.push('L');
            frame.push_xy(&mut out, points[b as usize]);
        }
        out.push_str("\"/>\n");
    }
    draw_points(&mut out, &frame, points, options);
    if let Some(values) = options.fill {
        draw_legend(&mut out, &frame, values, options);
    }
    out.push_str("</svg>\n");
    out
}

/// Renders bare points (no triangulation), e.g. an input before triangulating.
/// Every point is a marker, however many there are.
pub fn render_points(points: &[Point], options: &SvgOptions<'_>) -> String {
    let options = SvgOptions { fill: None, max_point_markers: usize::MAX, ..options.clone() };
    let frame = Frame::new(points, &options);
    let mut out = frame.open(&options);
    draw_points(&mut out, &frame, points, &options);
    out.push_str("</svg>\n");
    out
}

/// Where the picture goes: the map from the plane to pixels, and the layout.
struct Frame {
    /// Applied first, exactly (a power of two), so that extents near the
    /// limits of `f64` (1e-310, 1e308) neither underflow nor overflow.
    pre: [f64; 2],
    min: [f64; 2],
    scale: f64,
    /// Pixel offsets of the drawing's bottom-left corner.
    left: f64,
    bottom: f64,
    width: f64,
    height: f64,
    font: f64,
    /// Typical distance between neighbouring points, in pixels.
    spacing: f64,
    decimals: usize,
    points: usize,
}

impl Frame {
    fn new(points: &[Point], options: &SvgOptions<'_>) -> Frame {
        let size = if options.size.is_finite() && options.size >= 50.0 { options.size } else { 1000.0 };
        let finite = points.iter().filter(|p| p.x.is_finite() && p.y.is_finite());
        let max_abs = finite.clone().map(|p| p.x.abs().max(p.y.abs())).fold(0.0f64, f64::max);
        let pre = power_of_two_scale(max_abs);
        let mut min = [f64::INFINITY; 2];
        let mut max = [f64::NEG_INFINITY; 2];
        for p in finite {
            for (k, v) in [p.x, p.y].into_iter().enumerate() {
                let v = scaled(v, pre);
                min[k] = min[k].min(v);
                max[k] = max[k].max(v);
            }
        }
        if min[0] > max[0] {
            min = [0.0; 2];
            max = [1.0; 2];
        }
        let span = [max[0] - min[0], max[1] - min[1]];
        let longer = span[0].max(span[1]);
        let scale = if longer > 0.0 { size / longer } else { 1.0 };
        let (dw, dh) = (span[0] * scale, span[1] * scale);
        let spacing = ((dw.max(size * 0.05) * dh.max(size * 0.05)) / points.len().max(1) as f64).sqrt();
        let font = size / 50.0;
        let margin = size * 0.03 + font;
        let title_h = if options.title.is_some() { 2.0 * font } else { 0.0 };
        let legend_h = if options.fill.is_some() { 4.0 * font } else { 0.0 };
        // Wide enough for a title and a legend even when the points lie in a thin column.
        let width =
            (dw + 2.0 * margin).max(if options.fill.is_some() || options.title.is_some() { size * 0.6 } else { 0.0 });
        let height = title_h + dh + 2.0 * margin + legend_h;
        let decimals = if spacing >= 20.0 {
            1
        } else if spacing >= 0.5 {
            2
        } else {
            3
        };
        Frame {
            pre,
            min,
            scale,
            left: (width - dw) / 2.0,
            bottom: title_h + margin + dh,
            width,
            height,
            font,
            spacing,
            decimals,
            points: points.len(),
        }
    }

    fn px(&self, p: Point) -> (f64, f64) {
        let x = (scaled(p.x, self.pre) - self.min[0]) * self.scale;
        let y = (scaled(p.y, self.pre) - self.min[1]) * self.scale;
        (self.left + x, self.bottom - y)
    }

    fn push_xy(&self, out: &mut String, p: Point) {
        let (x, y) = self.px(p);
        out.push_str(&num(x, self.decimals));
        out.push(' ');
        out.push_str(&num(y, self.decimals));
    }

    fn edge_width(&self) -> f64 {
        (self.spacing * 0.04).clamp(0.05, 1.5)
    }

    fn point_radius(&self) -> f64 {
        (self.spacing * 0.1).clamp(0.3, 5.0)
    }

    fn open(&self, options: &SvgOptions<'_>) -> String {
        let mut out = String::with_capacity(64 * self.points + 1024);
        let (w, h) = (num(self.width, 1), num(self.height, 1));
        let _ = writeln!(
            out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {w} {h}\" width=\"{w}\" height=\"{h}\" \
             font-family=\"sans-serif\">"
        );
        if let Some(title) = &options.title {
            let _ = writeln!(out, "<title>{}</title>", escape(title));
        }
        out.push_str("<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n");
        if let Some(title) = &options.title {
            let _ = writeln!(
                out,
                "<text x=\"{}\" y=\"{}\" font-size=\"{}\" text-anchor=\"middle\">{}</text>",
                num(self.width / 2.0, 1),
                num(1.6 * self.font, 1),
                num(self.font, 1),
                escape(title)
            );
        }
        out
    }
}

/// `2^-e` for the binary exponent `e` of `max_abs`, as two factors that are
/// each finite (their product may not be).
fn power_of_two_scale(max_abs: f64) -> [f64; 2] {
    if !(max_abs > 0.0 && max_abs.is_finite()) {
        return [1.0, 1.0];
    }
    let e = max_abs.log2().floor() as i32;
    let half = -e / 2;
    [2f64.powi(half), 2f64.powi(-e - half)]
}

fn scaled(v: f64, pre: [f64; 2]) -> f64 {
    v * pre[0] * pre[1]
}

fn draw_points(out: &mut String, frame: &Frame, points: &[Point], options: &SvgOptions<'_>) {
    if points.len() > options.max_point_markers {
        return;
    }
    let r = num(frame.point_radius(), 3);
    let _ = writeln!(out, "<g fill=\"{POINT_COLOUR}\">");
    for &p in points {
        let (x, y) = frame.px(p);
        let _ =
            writeln!(out, "<circle cx=\"{}\" cy=\"{}\" r=\"{r}\"/>", num(x, frame.decimals), num(y, frame.decimals));
    }
    out.push_str("</g>\n");
}

/// The smallest and largest finite values, if any.
fn finite_range(values: &[f64]) -> Option<(f64, f64)> {
    values.iter().filter(|v| v.is_finite()).fold(None, |acc, &v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

fn draw_fill(out: &mut String, frame: &Frame, points: &[Point], tris: &[[u32; 3]], values: &[f64]) {
    let range = finite_range(values);
    // Band FILL_BANDS holds triangles without a (finite) value.
    let mut bands: Vec<Vec<usize>> = vec![Vec::new(); FILL_BANDS + 1];
    for (t, _) in tris.iter().enumerate() {
        let band = match (values.get(t), range) {
            (Some(&v), Some((lo, hi))) if v.is_finite() => {
                let f = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
                ((f * FILL_BANDS as f64) as usize).min(FILL_BANDS - 1)
            }
            _ => FILL_BANDS,
        };
        bands[band].push(t);
    }
    for (band, members) in bands.iter().enumerate() {
        if members.is_empty() {
            continue;
        }
        let colour = if band == FILL_BANDS {
            NO_VALUE_COLOUR.to_string()
        } else {
            viridis((band as f64 + 0.5) / FILL_BANDS as f64)
        };
        // A thin stroke of the fill colour hides the anti-aliasing seams between neighbours.
        let _ = write!(
            out,
            "<path fill=\"{colour}\" stroke=\"{colour}\" stroke-width=\"{}\" stroke-linejoin=\"round\" d=\"",
            num(frame.edge_width(), 3)
        );
        for &t in members {
            let [a, b, c] = tris[t];
            out.push('M');
            frame.push_xy(out, points[a as usize]);
            out.push('L');
            frame.push_xy(out, points[b as usize]);
            out.push('L');
            frame.push_xy(out, points[c as usize]);
            out.push('Z');
        }
        out.push_str("\"/>\n");
    }
}

fn draw_legend(out: &mut String, frame: &Frame, values: &[f64], options: &SvgOptions<'_>) {
    let font = frame.font;
    let bar_w = (frame.width * 0.5).min(frame.width - 4.0 * font).max(font);
    let x0 = (frame.width - bar_w) / 2.0;
    let y0 = frame.height - 3.2 * font;
    out.push_str("<defs><linearGradient id=\"trivolve-ramp\">");
    for (i, _) in VIRIDIS.iter().enumerate() {
        let t = i as f64 / (VIRIDIS.len() - 1) as f64;
        let _ = write!(out, "<stop offset=\"{}\" stop-color=\"{}\"/>", num(t, 3), viridis(t));
    }
    out.push_str("</linearGradient></defs>\n");
    let _ = writeln!(
        out,
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"url(#trivolve-ramp)\" stroke=\"{EDGE_COLOUR}\" \
         stroke-width=\"0.5\"/>",
        num(x0, 1),
        num(y0, 1),
        num(bar_w, 1),
        num(font * 0.8, 1)
    );
    let (lo, hi) = match finite_range(values) {
        Some((lo, hi)) => (format_value(lo), format_value(hi)),
        None => ("no value".to_string(), "no value".to_string()),
    };
    let label_y = num(y0 + 2.0 * font, 1);
    let fs = num(font * 0.8, 1);
    let _ = writeln!(
        out,
        "<text x=\"{}\" y=\"{label_y}\" font-size=\"{fs}\" text-anchor=\"start\">{lo}</text>",
        num(x0, 1)
    );
    let _ = writeln!(
        out,
        "<text x=\"{}\" y=\"{label_y}\" font-size=\"{fs}\" text-anchor=\"end\">{hi}</text>",
        num(x0 + bar_w, 1)
    );
    if let Some(label) = &options.fill_label {
        let _ = writeln!(
            out,
            "<text x=\"{}\" y=\"{label_y}\" font-size=\"{fs}\" text-anchor=\"middle\">{}</text>",
            num(frame.width / 2.0, 1),
            escape(label)
        );
    }
}

/// A value for the legend: at most four decimals, or four in scientific
/// notation for magnitudes outside [0.001, 100000).
fn format_value(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.3e}")
    } else {
        let s = format!("{v:.4}");
        trim_zeros(&s).to_string()
    }
}

/// `v` with at most `decimals` decimals, trailing zeros dropped, never
/// "NaN" (a non-finite value would be a bug upstream; 0 keeps the SVG valid).
fn num(v: f64, decimals: usize) -> String {
    if !v.is_finite() {
        return "0".to_string();
    }
    let s = format!("{v:.decimals$}");
    let s = trim_zeros(&s);
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

fn trim_zeros(s: &str) -> &str {
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// Text made safe for XML and HTML content and attribute values (the five
/// special characters as entities, control characters as spaces). The one
/// escape of the project: SVG pictures, plots and the dashboard's pages.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // Control characters are not allowed in XML 1.0.
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' && c != '\r' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{delaunay, generate, PointSet};

    fn mesh(points: Vec<Point>) -> Triangulation {
        delaunay(&PointSet::new(points).unwrap().points)
    }

    fn well_formed(svg: &str) {
        assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
        assert!(svg.trim_end().ends_with("</svg>"));
        assert!(!svg.contains("NaN") && !svg.contains("inf"), "non-finite number in the SVG");
        // Every element opened is closed (all ours are self-closing or paired).
        for tag in ["g", "text", "title", "defs", "linearGradient"] {
            assert_eq!(
                svg.matches(&format!("<{tag}>")).count() + svg.matches(&format!("<{tag} ")).count(),
                svg.matches(&format!("</{tag}>")).count(),
                "<{tag}>"
            );
        }
    }

    #[test]
    fn small_meshes_show_every_point_and_one_edge_path() {
        let t = mesh(generate::uniform(20, 4));
        let svg = render(&t, &SvgOptions::default());
        well_formed(&svg);
        assert_eq!(svg.matches("<circle").count(), 20);
        assert_eq!(svg.matches("<path").count(), 1);
        assert_eq!(svg.matches('M').count(), t.num_edges());
    }

    #[test]
    fn large_meshes_draw_no_point_markers_and_stay_compact() {
        let t = mesh(generate::uniform(20_000, 5));
        let svg = render(&t, &SvgOptions::default());
        well_formed(&svg);
        assert_eq!(svg.matches("<circle").count(), 0);
        assert_eq!(svg.matches("<path").count(), 1);
        // Under 40 bytes per edge.
        assert!(svg.len() < 40 * t.num_edges(), "{} bytes for {} edges", svg.len(), t.num_edges());
    }

    #[test]
    fn fill_values_give_colour_bands_and_a_legend() {
        let t = mesh(generate::uniform(200, 6));
        let mut values: Vec<f64> = (0..t.num_triangles()).map(|i| i as f64).collect();
        values[3] = f64::NAN;
        let options = SvgOptions {
            title: Some("a & b".into()),
            fill: Some(&values),
            fill_label: Some("index".into()),
            ..SvgOptions::default()
        };
        let svg = render(&t, &options);
        well_formed(&svg);
        assert!(svg.contains("a &amp; b"));
        assert!(svg.contains(NO_VALUE_COLOUR), "the NaN triangle is grey");
        assert!(svg.contains(">0</text>"), "legend minimum");
        assert!(svg.contains(&format!(">{}</text>", t.num_triangles() - 1)), "legend maximum");
        assert!(
            svg.contains(&viridis(0.5 / FILL_BANDS as f64)) && svg.contains(&viridis(1.0 - 0.5 / FILL_BANDS as f64))
        );
        // Too few values: the rest are grey, nothing panics; equal values are fine too.
        let short = [1.0];
        well_formed(&render(&t, &SvgOptions { fill: Some(&short), ..SvgOptions::default() }));
        let constant = vec![2.0; t.num_triangles()];
        well_formed(&render(&t, &SvgOptions { fill: Some(&constant), ..SvgOptions::default() }));
        let none = vec![f64::NAN; t.num_triangles()];
        well_formed(&render(&t, &SvgOptions { fill: Some(&none), ..SvgOptions::default() }));
    }

    #[test]
    fn y_points_up() {
        let t = mesh(vec![Point::new(0.0, 0.0), Point::new(1.0, 0.0), Point::new(0.0, 1.0)]);
        let svg = render(&t, &SvgOptions::default());
        let cy: Vec<f64> = svg.split("cy=\"").skip(1).map(|s| s.split('"').next().unwrap().parse().unwrap()).collect();
        // Points in order (0,0), (1,0), (0,1): the last is drawn highest (smallest SVG y).
        assert_eq!(cy.len(), 3);
        assert!(cy[2] < cy[0] && cy[0] == cy[1]);
    }

    #[test]
    fn extreme_extents_render_without_non_finite_numbers() {
        let max = f64::MAX;
        for pts in [
            vec![Point::new(0.0, 0.0), Point::new(max, 0.0), Point::new(0.0, max), Point::new(-max, -max)],
            vec![Point::new(1e9, 1e9), Point::new(1e9 + 1e-6, 1e9), Point::new(1e9, 1e9 + 1e-6)],
            vec![Point::new(0.0, 0.0), Point::new(1e6, 0.0), Point::new(5e5, 1e-3)],
        ] {
            let n = pts.len();
            let svg = render(&mesh(pts), &SvgOptions::default());
            well_formed(&svg);
            assert_eq!(svg.matches("<circle").count(), n);
        }
    }

    #[test]
    fn bare_points_render_as_markers() {
        let pts = generate::gaussian(30, 1);
        let svg = render_points(&pts, &SvgOptions { title: Some("input".into()), ..SvgOptions::default() });
        well_formed(&svg);
        assert_eq!(svg.matches("<circle").count(), 30);
        well_formed(&render_points(&[], &SvgOptions::default()));
        // Subnormal extents (no triangulation needed) map to a full-size picture.
        let tiny = [Point::new(0.0, 0.0), Point::new(5e-324, 0.0), Point::new(0.0, 5e-324), Point::new(1e-323, 1e-323)];
        let svg = render_points(&tiny, &SvgOptions::default());
        well_formed(&svg);
        let cx: Vec<f64> = svg.split("cx=\"").skip(1).map(|s| s.split('"').next().unwrap().parse().unwrap()).collect();
        assert!(cx[3] - cx[0] > 900.0, "{cx:?}");
    }

    #[test]
    fn viridis_ends_and_clamps() {
        assert_eq!(viridis(0.0), "#440154");
        assert_eq!(viridis(1.0), "#fde725");
        assert_eq!(viridis(-3.0), "#440154");
        assert_eq!(viridis(f64::NAN), "#440154");
        assert_eq!(viridis(7.0), "#fde725");
    }
}
