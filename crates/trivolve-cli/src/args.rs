//! Flags several commands share, and the one rule for each: the objective
//! with its normalization (`optimize`, `submit`, `eval`, `baseline`) and the
//! fill of a mesh picture (`--color-by` of `render` and `optimize`).

use trivolve_criteria::measure;
#[cfg(test)]
use trivolve_criteria::{Normalize, Objective};
use trivolve_geom::svg::SvgOptions;
use trivolve_geom::{Point, Triangulation, NONE};

/// `--normalize` and the objective with its normalization: the one rule
/// lives beside the run options (`trivolve-run`).
pub use trivolve_run::{objective, NormalizeArg};

/// Examples of `--objective`, each with what it means; `optimize --help`
/// and README show them, and a test parses every one.
pub const OBJECTIVE_EXAMPLES: [(&str, &str); 10] = [
    ("mw", "minimum weight (the paper's Fig. 7)"),
    ("0.6*mw + 0.4*mamis", "a weighted sum (Fig. 13)"),
    ("0.33*mw + 0.33*mimas + 0.33*mamis", "the paper's benchmark objective (Fig. 16, the default)"),
    ("mw*mimas*mamis", "a product: mw * mimas / mamis (Fig. 17)"),
    ("0.5*mw + 0.5*msr; normalize=reference", "each term divided by its Delaunay value"),
    ("mw[dir=30..50:0.1]", "edges at 30-50 degrees to +x weigh 0.1 times their length (Fig. 19)"),
    ("mw{x>=0} + maxweight{x<0}", "right half min weight, left half max weight (Fig. 20)"),
    ("mw{x>=0 & y<0.5} + mamis", "min weight where x >= 0 and y < 0.5, max-min angle sum everywhere"),
    ("mw + 2*mamia{box(0,0,0.5,0.5)}", "min weight, with the smallest angle inside a box maximized (weight 2)"),
    ("msr{poly((0,0),(1,0),(0,1))}", "circumradii of the triangles whose centroid is inside a polygon"),
];

/// The objective grammar, its rules and [`OBJECTIVE_EXAMPLES`], for `--help`.
pub fn objective_help() -> String {
    let mut s = String::from(
        "Objectives (--objective EXPR; the cost is minimized):\n\
         \x20 A sum 'w1*c1 + w2*c2 + ...' adds w*value for a criterion to minimize and\n\
         \x20 subtracts it for one to maximize; weights are >= 0 (there is no '-') and need\n\
         \x20 not sum to 1. A product 'c1*c2*...' takes no weights: it is the product of the\n\
         \x20 min-criteria divided by the product of the max-criteria (the paper's eval_2).\n\
         \n\
         \x20 objective := (sum | product) [';' 'normalize=' ('none' | 'reference')]\n\
         \x20 sum       := [weight '*'] term { '+' [weight '*'] term }\n\
         \x20 product   := term '*' term { '*' term }\n\
         \x20 term      := code ['[' dir {',' dir} ']'] ['{' region {'&' region} '}']\n\
         \x20 dir       := 'dir=' a '..' b ':' factor\n\
         \x20 region    := ('x' | 'y') ('<' | '<=' | '>' | '>=') number\n\
         \x20            | 'box(' x0 ',' y0 ',' x1 ',' y1 ')'\n\
         \x20            | 'poly(' '(' x ',' y ')' {',' '(' x ',' y ')'} ')'\n\
         \x20 An edge whose direction (degrees in [0, 180) from +x) lies in [a, b] has its\n\
         \x20 weight s_i multiplied by factor. A term with regions counts only the edges\n\
         \x20 (by midpoint) or triangles (by centroid) inside every region ('&': all).\n\
         \x20 ';normalize=reference' divides each criterion by its value on the Delaunay\n\
         \x20 triangulation of the same points; --normalize, when given, overrides it.\n\
         \n",
    );
    s.push_str(&format!(
        "  Criterion codes: {} ('trivolve eval MESH' lists their names and directions).\n\nExamples:\n",
        trivolve_criteria::valid_criteria()
    ));
    let width = OBJECTIVE_EXAMPLES.iter().map(|(e, _)| e.len()).max().unwrap_or(0) + 2;
    for (example, meaning) in OBJECTIVE_EXAMPLES {
        s.push_str(&format!("  --objective {:<width$} {meaning}\n", format!("\"{example}\"")));
    }
    s
}

/// Every `--objective "..."` in `text` (help text, README), for the test that
/// they all parse.
#[cfg(test)]
pub fn objective_examples_in(text: &str) -> Vec<&str> {
    text.split("--objective \"").skip(1).filter_map(|rest| rest.split_once('"').map(|(e, _)| e)).collect()
}

/// `--color-by`: what fills the triangles of a mesh picture.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum ColorBy {
    /// Triangle area.
    Area,
    /// Smallest interior angle, in degrees.
    MinAngle,
    /// Mean height of the three corners (terrains: points with z).
    Height,
    /// Slope of the triangle's plane against the horizontal, in degrees
    /// (terrains: points with z).
    Slope,
    /// The largest angle between the triangle's normal and a neighbour's
    /// across an inner edge, in degrees: where the surface bends (the terms
    /// of the criteria abn and maxabn; terrains: points with z).
    Abn,
    /// No fill.
    #[default]
    None,
}

/// A picture's fill: one value per triangle (in `t.triangles()` order) and
/// what they are; empty for [`ColorBy::None`].
#[derive(Clone, Debug, Default)]
pub struct Fill {
    values: Option<(Vec<f64>, &'static str)>,
}

impl ColorBy {
    pub fn fill(self, t: &Triangulation) -> Fill {
        Fill {
            values: match self {
                ColorBy::Area => Some((per_triangle(t, area), "area")),
                ColorBy::MinAngle => Some((per_triangle(t, min_angle_degrees), "min angle (degrees)")),
                // Without heights there is nothing to show: no fill (the
                // commands that offer these refuse such a mesh first).
                ColorBy::Height => t.points().heights().map(|z| (per_triangle_z(t, z, mean_height), "height")),
                ColorBy::Slope => {
                    t.points().heights().map(|z| (per_triangle_z(t, z, slope_degrees), "slope (degrees)"))
                }
                ColorBy::Abn => t.points().heights().map(|z| (largest_normal_angles(t, z), "largest abn (degrees)")),
                ColorBy::None => None,
            },
        }
    }
}

impl ColorBy {
    /// Whether this measure reads the points' heights.
    pub fn needs_heights(self) -> bool {
        matches!(self, ColorBy::Height | ColorBy::Slope | ColorBy::Abn)
    }
}

impl Fill {
    /// `base` with this fill and its legend.
    pub fn apply<'a>(&'a self, base: SvgOptions<'a>) -> SvgOptions<'a> {
        match &self.values {
            Some((values, label)) => {
                SvgOptions { fill: Some(values.as_slice()), fill_label: Some(label.to_string()), ..base }
            }
            None => base,
        }
    }
}

fn per_triangle(t: &Triangulation, measure: fn([Point; 3]) -> f64) -> Vec<f64> {
    let ps = t.points();
    t.triangles().iter().map(|&[a, b, c]| measure([ps.point(a), ps.point(b), ps.point(c)])).collect()
}

fn per_triangle_z(t: &Triangulation, z: &[f64], measure: fn([[f64; 3]; 3]) -> f64) -> Vec<f64> {
    let ps = t.points();
    let corner = |v: u32| {
        let p = ps.point(v);
        [p.x, p.y, z[v as usize]]
    };
    t.triangles().iter().map(|&[a, b, c]| measure([corner(a), corner(b), corner(c)])).collect()
}

/// Per triangle, the largest angle between its normal and the normal of a
/// neighbour across an inner edge (0 for a triangle without neighbours),
/// by the criteria's own measure (`abn`'s term).
fn largest_normal_angles(t: &Triangulation, z: &[f64]) -> Vec<f64> {
    let ps = t.points();
    let normal = |&[a, b, c]: &[u32; 3]| {
        measure::surface_normal(&[ps.point(a), ps.point(b), ps.point(c)], [z[a as usize], z[b as usize], z[c as usize]])
    };
    let normals: Vec<[f64; 3]> = t.triangles().iter().map(normal).collect();
    t.adjacency()
        .iter()
        .zip(&normals)
        .map(|(adj, &n)| {
            adj.iter()
                .filter(|&&u| u != NONE)
                .map(|&u| measure::normal_angle_deg(n, normals[u as usize]))
                .fold(0.0, f64::max)
        })
        .collect()
}

fn mean_height(corners: [[f64; 3]; 3]) -> f64 {
    (corners[0][2] + corners[1][2] + corners[2][2]) / 3.0
}

/// The angle between the triangle's plane and the horizontal: of its normal
/// `(b - a) x (c - a)` against the vertical axis.
fn slope_degrees([a, b, c]: [[f64; 3]; 3]) -> f64 {
    let (u, v) = ([b[0] - a[0], b[1] - a[1], b[2] - a[2]], [c[0] - a[0], c[1] - a[1], c[2] - a[2]]);
    let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    n[0].hypot(n[1]).atan2(n[2].abs()).to_degrees()
}

fn area([a, b, c]: [Point; 3]) -> f64 {
    0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)).abs()
}

/// The smallest angle; each angle from `atan2(|cross|, dot)`, which stays
/// accurate for needle-thin triangles where `acos` would not.
fn min_angle_degrees([a, b, c]: [Point; 3]) -> f64 {
    let angle = |o: Point, p: Point, q: Point| {
        let (ux, uy, vx, vy) = (p.x - o.x, p.y - o.y, q.x - o.x, q.y - o.y);
        (ux * vy - uy * vx).abs().atan2(ux * vx + uy * vy)
    };
    angle(a, b, c).min(angle(b, c, a)).min(angle(c, a, b)).to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measures_of_a_right_isosceles_triangle() {
        let tri = [Point::new(0.0, 0.0), Point::new(2.0, 0.0), Point::new(0.0, 2.0)];
        assert_eq!(area(tri), 2.0);
        assert!((min_angle_degrees(tri) - 45.0).abs() < 1e-12);
        let equilateral = [Point::new(0.0, 0.0), Point::new(1.0, 0.0), Point::new(0.5, 3f64.sqrt() / 2.0)];
        assert!((min_angle_degrees(equilateral) - 60.0).abs() < 1e-9);
    }

    #[test]
    fn height_and_slope_of_a_tilted_triangle() {
        // The plane z = x: slope 45 degrees; mean height (0 + 1 + 0) / 3.
        let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 1.0], [0.0, 1.0, 0.0]];
        assert!((slope_degrees(tri) - 45.0).abs() < 1e-12);
        assert!((mean_height(tri) - 1.0 / 3.0).abs() < 1e-15);
        assert_eq!(slope_degrees([[0.0, 0.0, 2.0], [1.0, 0.0, 2.0], [0.0, 1.0, 2.0]]), 0.0);
    }

    #[test]
    fn every_objective_example_in_the_help_and_the_readme_parses() {
        let help = objective_help();
        let examples = objective_examples_in(&help);
        assert_eq!(examples.len(), OBJECTIVE_EXAMPLES.len(), "{help}");
        let readme = include_str!("../../../README.md");
        let documented = objective_examples_in(readme);
        assert!(documented.len() >= OBJECTIVE_EXAMPLES.len(), "README shows the examples");
        for text in examples.iter().chain(&documented) {
            let parsed = Objective::parse(text).unwrap_or_else(|e| panic!("{text}: {e}"));
            // The example is the canonical spelling, so a reader can copy what the tool prints.
            assert_eq!(parsed.to_string().replace(' ', ""), text.replace(' ', ""), "{text}");
        }
        // The examples show every part of the grammar.
        let all = examples.join("\n");
        for part in [" + ", "*mimas*", "[dir=", "{x>=0}", " & ", "box(", "poly(", "; normalize="] {
            assert!(all.contains(part), "no example shows {part}");
        }
        for example in OBJECTIVE_EXAMPLES.map(|(e, _)| e) {
            assert!(documented.contains(&example), "README lacks {example}");
        }
    }

    #[test]
    fn the_expressions_normalization_holds_unless_the_flag_is_given() {
        let text = "0.5*mw + 0.5*mamis; normalize=reference";
        assert_eq!(objective(text, None).unwrap().normalize(), Normalize::Reference);
        assert_eq!(objective(text, Some(NormalizeArg::None)).unwrap().normalize(), Normalize::None);
        assert_eq!(objective("mw", None).unwrap().normalize(), Normalize::None);
        assert_eq!(objective("mw", Some(NormalizeArg::Reference)).unwrap().normalize(), Normalize::Reference);
        assert!(objective("mw +", None).unwrap_err().to_string().starts_with("--objective: "));
    }
}
