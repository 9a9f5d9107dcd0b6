//! The convergence plot: best-ever and mean cost per generation, per island,
//! with the Delaunay and best-initial costs as reference lines, as SVG.
//! `trivolve optimize --plot` and `trivolve result --plot` draw it.
//!
//! Layout: the data area on the left; the reference lines' labels in a
//! margin on its right, the legend in rows under the axis, so neither covers
//! a curve. Axis ticks are round numbers (steps of 1, 2 or 5 times a power of ten).

use std::fmt::Write;

use trivolve_evolve::GenerationStats;
use trivolve_geom::svg::escape;

const W: f64 = 900.0;
const LEFT: f64 = 90.0;
/// Room for the reference lines' labels.
const RIGHT: f64 = 150.0;
const TOP: f64 = 40.0;
/// The data area's height.
const PLOT_H: f64 = 400.0;
/// Tick labels and the axis title under the data area, before the legend.
const AXIS_BELOW: f64 = 50.0;
const LEGEND_ROW: f64 = 18.0;
/// Legend entries per row.
const LEGEND_COLUMNS: usize = 5;
/// Islands named in the legend; the rest are counted.
const LEGEND_ISLANDS: usize = 15;

/// A categorical palette, one colour per island (cycled beyond ten).
const COLOURS: [&str; 10] =
    ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"];

const DELAUNAY_STYLE: (&str, &str) = ("#000", "8 4");
const INITIAL_STYLE: (&str, &str) = ("#888", "2 3");

/// What the plot shows.
#[derive(Clone, Copy, Debug)]
pub struct PlotInput<'a> {
    /// Per island, per generation.
    pub stats: &'a [Vec<GenerationStats>],
    pub title: &'a str,
    /// The cost of the Delaunay triangulation of the points.
    pub delaunay: Option<f64>,
    /// The best cost of the initial populations.
    pub initial: Option<f64>,
}

/// Solid lines: best-ever cost; dashed: the generation's mean cost; black
/// and grey horizontal lines: the Delaunay and best-initial costs.
pub fn convergence_svg(input: &PlotInput<'_>) -> String {
    let islands = input.stats;
    let references: Vec<(&str, f64, (&str, &str))> =
        [("Delaunay", input.delaunay, DELAUNAY_STYLE), ("best initial", input.initial, INITIAL_STYLE)]
            .into_iter()
            .filter_map(|(name, v, style)| v.filter(|v| v.is_finite()).map(|v| (name, v, style)))
            .collect();
    let values = islands
        .iter()
        .flatten()
        .flat_map(|s| [s.best_ever, s.mean])
        .chain(references.iter().map(|r| r.1))
        .filter(|v| v.is_finite());
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    let y_ticks = ticks(lo, hi, 6);
    let (lo, hi) = (y_ticks.first().map_or(lo, |t| t.value), y_ticks.last().map_or(hi, |t| t.value));
    let gens = islands.iter().flatten().map(|s| s.generation).max().unwrap_or(1).max(1) as f64;
    let x_ticks: Vec<Tick> = ticks(0.0, gens, 8).into_iter().filter(|t| t.value.fract() == 0.0).collect();
    let gens = x_ticks.last().map_or(gens, |t| t.value.max(gens));

    let right = W - RIGHT;
    let bottom = TOP + PLOT_H;
    let x = |g: f64| LEFT + (g / gens) * (right - LEFT);
    let y = |v: f64| if hi > lo { TOP + (hi - v) / (hi - lo) * PLOT_H } else { TOP + PLOT_H / 2.0 };

    let shown_islands = islands.len().min(LEGEND_ISLANDS);
    let legend_entries = shown_islands + usize::from(islands.len() > LEGEND_ISLANDS) + 2 + references.len();
    let legend_rows = legend_entries.div_ceil(LEGEND_COLUMNS);
    let h = bottom + AXIS_BELOW + LEGEND_ROW * legend_rows as f64 + 10.0;

    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {W} {h}" width="{W}" height="{h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="{W}" height="{h}" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="22" text-anchor="middle" font-size="14">{}</text>"#,
        (LEFT + right) / 2.0,
        escape(input.title)
    );
    generation_axes(&mut s, &y_ticks, &x_ticks, &x, &y, (right, bottom), "cost");

    // Reference lines under the curves, labelled in the right margin; a
    // label too close to the one above moves down.
    let mut last_label = f64::NEG_INFINITY;
    let mut sorted = references.clone();
    sorted.sort_by(|a, b| b.1.total_cmp(&a.1));
    for (name, v, (colour, dash)) in sorted {
        let yy = y(v);
        let _ = writeln!(
            s,
            r#"<path d="M{LEFT},{yy:.1}H{right}" stroke="{colour}" stroke-width="1" stroke-dasharray="{dash}"/>"#
        );
        let label_y = (yy + 4.0).max(last_label + 14.0);
        last_label = label_y;
        let _ =
            writeln!(s, r#"<text x="{}" y="{label_y:.1}" fill="{colour}">{name} {}</text>"#, right + 6.0, number(v));
    }

    for (i, stats) in islands.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        for (dash, mean) in [("", false), (r#" stroke-dasharray="4 3""#, true)] {
            let mut d = String::new();
            for st in stats {
                let v = if mean { st.mean } else { st.best_ever };
                if v.is_finite() {
                    let _ =
                        write!(d, "{}{:.1},{:.1}", if d.is_empty() { "M" } else { "L" }, x(st.generation as f64), y(v));
                }
            }
            let _ = writeln!(s, r#"<path d="{d}" fill="none" stroke="{colour}" stroke-width="1.5"{dash}/>"#);
        }
    }

    // The legend, in rows under the axis title.
    let mut entries: Vec<(String, &str, &str)> =
        (0..shown_islands).map(|i| (format!("island {i}"), COLOURS[i % COLOURS.len()], "")).collect();
    if islands.len() > LEGEND_ISLANDS {
        entries.push((format!("{} more islands", islands.len() - LEGEND_ISLANDS), "#333", ""));
    }
    entries.push(("best so far".into(), "#333", ""));
    entries.push(("mean".into(), "#333", "4 3"));
    for (name, _, (colour, dash)) in &references {
        entries.push((name.to_string(), colour, dash));
    }
    let column = (right - LEFT) / LEGEND_COLUMNS as f64;
    for (k, (name, colour, dash)) in entries.iter().enumerate() {
        let ex = LEFT + column * (k % LEGEND_COLUMNS) as f64;
        let ey = bottom + AXIS_BELOW + LEGEND_ROW * (k / LEGEND_COLUMNS) as f64 + 6.0;
        let _ = writeln!(
            s,
            r#"<path d="M{ex:.1},{ey:.1}h24" stroke="{colour}" stroke-width="1.5" stroke-dasharray="{dash}"/>"#
        );
        let _ = writeln!(s, r#"<text x="{:.1}" y="{:.1}">{}</text>"#, ex + 30.0, ey + 4.0, escape(name));
    }
    s.push_str("</svg>\n");
    s
}

/// One panel of [`gap_curves_svg`]: a title and, per method, its points
/// (fraction of the budget, mean gap in percent).
pub struct CurvePanel {
    pub title: String,
    pub curves: Vec<(String, Vec<(f64, f64)>)>,
}

/// The smallest gap drawn (percent): 0 is drawn here, on the log scale.
const GAP_FLOOR: f64 = 1e-3;

/// Mean gap against the fraction of the budget, one panel per table, two
/// panels a row; the gap axis is logarithmic from [`GAP_FLOOR`] up.
pub fn gap_curves_svg(panels: &[CurvePanel]) -> String {
    const PW: f64 = 460.0;
    const PH: f64 = 300.0;
    const COLUMNS: usize = 2;
    let rows = panels.len().div_ceil(COLUMNS).max(1);
    let (w, h) = (PW * COLUMNS as f64, PH * rows as f64);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {w} {h}" width="{w}" height="{h}" font-family="sans-serif" font-size="11">"#
    );
    let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    for (i, panel) in panels.iter().enumerate() {
        let (ox, oy) = (PW * (i % COLUMNS) as f64, PH * (i / COLUMNS) as f64);
        let (left, right, top, bottom) = (ox + 60.0, ox + PW - 110.0, oy + 30.0, oy + PH - 40.0);
        let top_gap = panel.curves.iter().flat_map(|c| c.1.iter().map(|p| p.1)).fold(GAP_FLOOR * 10.0, f64::max);
        let (lo, hi) = (GAP_FLOOR.log10(), top_gap.log10().ceil());
        let x = |f: f64| left + f * (right - left);
        let y = |g: f64| bottom - (g.max(GAP_FLOOR).log10() - lo) / (hi - lo) * (bottom - top);
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="13">{}</text>"#,
            (left + right) / 2.0,
            oy + 18.0,
            escape(&panel.title)
        );
        let _ = writeln!(s, r##"<path d="M{left},{top}V{bottom}H{right}" fill="none" stroke="#333"/>"##);
        for e in (lo as i32)..=(hi as i32) {
            let g = 10f64.powi(e);
            let label = if e == lo as i32 { "0".to_string() } else { tick_label(g, g) };
            let _ =
                writeln!(s, r#"<text x="{:.1}" y="{:.1}" text-anchor="end">{label}</text>"#, left - 4.0, y(g) + 4.0);
        }
        for k in 0..=4 {
            let f = k as f64 / 4.0;
            let _ = writeln!(s, r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{f}</text>"#, x(f), bottom + 14.0);
        }
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">fraction of the budget; gap (%), log</text>"#,
            (left + right) / 2.0,
            bottom + 30.0
        );
        for (m, (name, points)) in panel.curves.iter().enumerate() {
            let colour = COLOURS[m % COLOURS.len()];
            let mut d = String::new();
            for &(f, g) in points {
                if g.is_finite() {
                    let _ = write!(d, "{}{:.1},{:.1}", if d.is_empty() { "M" } else { "L" }, x(f), y(g));
                }
            }
            if !d.is_empty() {
                let _ = writeln!(s, r#"<path d="{d}" fill="none" stroke="{colour}" stroke-width="1.5"/>"#);
            }
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" fill="{colour}">{}</text>"#,
                right + 8.0,
                top + 14.0 * (m as f64 + 1.0),
                escape(name)
            );
        }
    }
    s.push_str("</svg>\n");
    s
}

/// An axis tick: its value and its label.
#[derive(Clone, Debug, PartialEq)]
struct Tick {
    value: f64,
    label: String,
}

/// Round ticks covering `[lo, hi]`: about `target` of them, spaced by 1, 2
/// or 5 times a power of ten, from the last multiple of the step at or below
/// `lo` to the first at or above `hi`. Each value is `k * step` with an
/// integer `k`, so no error accumulates, and its label has just the decimals
/// the step needs.
/// The frame of a plot against generations: the value grid and ticks, the
/// generation ticks, the axes over them, and both axis labels.
fn generation_axes(
    s: &mut String,
    y_ticks: &[Tick],
    x_ticks: &[Tick],
    x: &dyn Fn(f64) -> f64,
    y: &dyn Fn(f64) -> f64,
    (right, bottom): (f64, f64),
    y_label: &str,
) {
    for t in y_ticks {
        let yy = y(t.value);
        let _ = writeln!(s, r##"<path d="M{LEFT},{yy:.1}H{right}" stroke="#e6e6e6"/>"##);
        let _ = writeln!(s, r#"<text x="{}" y="{:.1}" text-anchor="end">{}</text>"#, LEFT - 6.0, yy + 4.0, t.label);
    }
    for t in x_ticks {
        let xx = x(t.value);
        let _ = writeln!(s, r##"<path d="M{xx:.1},{bottom}v5" stroke="#333"/>"##);
        let _ = writeln!(s, r#"<text x="{xx:.1}" y="{}" text-anchor="middle">{}</text>"#, bottom + 18.0, t.label);
    }
    let _ = writeln!(s, r##"<path d="M{LEFT},{TOP}V{bottom}H{right}" fill="none" stroke="#333"/>"##);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">generation</text>"#,
        (LEFT + right) / 2.0,
        bottom + 36.0
    );
    let mid = TOP + PLOT_H / 2.0;
    let _ =
        writeln!(s, r#"<text x="16" y="{mid}" transform="rotate(-90 16 {mid})" text-anchor="middle">{y_label}</text>"#);
}

fn ticks(lo: f64, hi: f64, target: usize) -> Vec<Tick> {
    let (lo, hi) = if hi > lo { (lo, hi) } else { (lo - lo.abs().max(1.0) * 0.05, hi + hi.abs().max(1.0) * 0.05) };
    let step = round_step((hi - lo) / target.max(1) as f64);
    let (first, last) = ((lo / step).floor() as i64, (hi / step).ceil() as i64);
    (first..=last).map(|k| k as f64 * step).map(|value| Tick { value, label: tick_label(value, step) }).collect()
}

/// The smallest 1, 2 or 5 x 10^e at least `raw`.
fn round_step(raw: f64) -> f64 {
    let magnitude = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw * (1.0 - 1e-12))
        .unwrap_or(magnitude * 10.0)
}

/// A tick value with the decimals its step needs; exponent notation for
/// very large or very small magnitudes.
fn tick_label(value: f64, step: f64) -> String {
    if value == 0.0 {
        return "0".into();
    }
    let largest = value.abs().max(step);
    if largest >= 1e6 || step < 1e-4 {
        // Enough significant digits to tell neighbouring ticks apart.
        let digits = (value.abs().log10().floor() - step.log10().floor()).max(0.0) as usize;
        return format!("{value:.digits$e}");
    }
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    format!("{value:.decimals$}")
}

/// A reference cost for its label.
fn number(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e6 || v.abs() < 1e-3) {
        format!("{v:.4e}")
    } else {
        format!("{v:.4}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stats(islands: usize) -> Vec<Vec<GenerationStats>> {
        (0..islands)
            .map(|i| {
                (1..=10)
                    .map(|g| GenerationStats {
                        generation: g,
                        best_ever: 10.0 - g as f64 * 0.1 - i as f64,
                        mean: 12.0,
                        ..Default::default()
                    })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn plot_has_one_line_pair_per_island_labelled_reference_lines_and_no_nan() {
        let stats = stats(3);
        let svg =
            convergence_svg(&PlotInput { stats: &stats, title: "a < b", delaunay: Some(11.0), initial: Some(9.5) });
        assert!(svg.starts_with("<svg"));
        // Two curves per island, and one legend swatch per island, per line style and per reference.
        assert_eq!(svg.matches("stroke-width=\"1.5\"").count(), 6 + 3 + 2 + 2);
        assert!(!svg.contains("NaN"));
        assert!(svg.contains("a &lt; b"));
        assert!(svg.contains(">Delaunay 11.0000<") && svg.contains(">best initial 9.5000<"), "{svg}");
        let without = convergence_svg(&PlotInput { stats: &stats, title: "t", delaunay: None, initial: None });
        assert!(!without.contains("Delaunay"));
    }

    #[test]
    fn ticks_are_round_multiples_of_a_1_2_5_step_covering_the_range() {
        for (lo, hi) in
            [(0.13, 0.87), (-312.7, -298.1), (0.0, 100.0), (1234.5, 1234.9), (3e-6, 7e-6), (2.5e7, 9.1e7), (5.0, 5.0)]
        {
            let t = ticks(lo, hi, 6);
            assert!(t.len() >= 3 && t.len() <= 13, "{lo}..{hi}: {t:?}");
            assert!(t[0].value <= lo && t[t.len() - 1].value >= hi, "{lo}..{hi}: {t:?}");
            // The spacing, up to rounding, is 1, 2 or 5 times a power of ten ...
            let raw = t[1].value - t[0].value;
            let magnitude = 10f64.powf(raw.log10().floor());
            let mantissa = raw / magnitude;
            assert!([1.0, 2.0, 5.0, 10.0].iter().any(|m| (mantissa - m).abs() < 1e-6), "{lo}..{hi}: step {raw}");
            let step = mantissa.round() * magnitude;
            // ... and every tick is a whole multiple of it.
            for tick in &t {
                let k = tick.value / step;
                assert!((k - k.round()).abs() < 1e-6, "{lo}..{hi}: {} is no multiple of {step}", tick.value);
            }
            for w in t.windows(2) {
                assert!(((w[1].value - w[0].value) - step).abs() <= step * 1e-6, "{lo}..{hi}: {t:?}");
            }
            let labels: Vec<&str> = t.iter().map(|t| t.label.as_str()).collect();
            let mut unique = labels.clone();
            unique.dedup();
            assert_eq!(unique.len(), labels.len(), "labels tell ticks apart: {labels:?}");
        }
        let labels: Vec<String> = ticks(0.13, 0.87, 6).into_iter().map(|t| t.label).collect();
        assert_eq!(labels, ["0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
        let labels: Vec<String> = ticks(0.0, 100.0, 8).into_iter().map(|t| t.label).collect();
        assert_eq!(labels, ["0", "20", "40", "60", "80", "100"]);
    }

    #[test]
    fn gap_curves_draw_one_path_per_method_with_points_and_no_nan() {
        let panels = vec![
            CurvePanel {
                title: "mw <test>".into(),
                curves: vec![
                    ("a".into(), vec![(0.5, 0.0), (1.0, 2.5)]),
                    ("b".into(), vec![]),
                    ("c".into(), vec![(1.0, 300.0)]),
                ],
            },
            CurvePanel { title: "empty".into(), curves: vec![] },
            CurvePanel { title: "third".into(), curves: vec![("a".into(), vec![(0.1, 1e-9)])] },
        ];
        let svg = gap_curves_svg(&panels);
        assert_eq!(svg.matches("<path d=\"M").count() - 3, 3, "three axes, three non-empty curves");
        assert!(!svg.contains("NaN") && svg.contains("mw &lt;test&gt;"));
        assert!(svg.contains(r#"height="600""#), "three panels take two rows");
    }
}

/// What `--front-plot` shows: a front's raw criterion values, its knee, and
/// named reference triangulations' values (Delaunay, greedy, single-criterion optima).
pub struct FrontPlot<'a> {
    pub title: &'a str,
    /// Axis names, one per criterion (with the direction, e.g. "mw (min)").
    pub names: &'a [String],
    /// Per member, its raw value of each criterion.
    pub front: &'a [Vec<f64>],
    /// The knee's index in `front`.
    pub knee: Option<usize>,
    /// Named references, each with its raw values.
    pub marks: &'a [(String, Vec<f64>)],
}

/// Shapes of the references, in order (cycled): the front is drawn as blue dots.
const MARK_COLOURS: [&str; 6] = ["#000", "#888", "#2ca02c", "#9467bd", "#8c564b", "#e377c2"];

/// The front as a scatter: one panel for two criteria, a scatter matrix (each
/// pair of criteria, names on the diagonal) for three or four. Members are
/// blue dots, the knee a red ring, each reference a square of its colour,
/// named in the legend.
pub fn front_svg(p: &FrontPlot<'_>) -> String {
    let d = p.names.len();
    let (panel, cells) = if d == 2 { (560.0, 1) } else { (260.0, d) };
    let legend_h = 20.0 * (p.marks.len() + 2) as f64;
    let (w, h) = (panel * cells as f64 + 20.0, panel * cells as f64 + 40.0 + legend_h);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {w} {h}" width="{w}" height="{h}" font-family="sans-serif" font-size="11">"#
    );
    let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="20" text-anchor="middle" font-size="14">{}</text>"#,
        w / 2.0,
        escape(p.title)
    );
    let range = |c: usize| {
        let vals = p.front.iter().map(|v| v[c]).chain(p.marks.iter().map(|m| m.1[c])).filter(|v| v.is_finite());
        let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
        if !lo.is_finite() {
            (0.0, 1.0)
        } else if hi > lo {
            let pad = (hi - lo) * 0.05;
            (lo - pad, hi + pad)
        } else {
            (lo - lo.abs().max(1.0) * 0.05, hi + hi.abs().max(1.0) * 0.05)
        }
    };
    let ranges: Vec<(f64, f64)> = (0..d).map(range).collect();
    for row in 0..cells {
        for col in 0..cells {
            let (ox, oy) = (10.0 + panel * col as f64, 30.0 + panel * row as f64);
            // Two criteria: x the first, y the second; a matrix: x the column's, y the row's.
            let (cx, cy) = if d == 2 { (0, 1) } else { (col, row) };
            if d > 2 && row == col {
                let _ = writeln!(
                    s,
                    r##"<rect x="{ox}" y="{oy}" width="{panel}" height="{panel}" fill="#f4f4f4" stroke="#ccc"/><text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="14">{}</text>"##,
                    ox + panel / 2.0,
                    oy + panel / 2.0,
                    escape(&p.names[row])
                );
                continue;
            }
            scatter_panel(&mut s, p, (ox, oy, panel), (cx, cy), (ranges[cx], ranges[cy]), d == 2);
        }
    }
    // The legend under the panels.
    let ly = 30.0 + panel * cells as f64 + 16.0;
    let _ = writeln!(
        s,
        r##"<circle cx="20" cy="{ly:.1}" r="3" fill="#1f77b4"/><text x="32" y="{:.1}">front ({} members)</text>"##,
        ly + 4.0,
        p.front.len()
    );
    let _ = writeln!(
        s,
        r##"<circle cx="20" cy="{:.1}" r="6" fill="none" stroke="#d62728" stroke-width="2"/><text x="32" y="{:.1}">knee</text>"##,
        ly + 20.0,
        ly + 24.0
    );
    for (k, (name, _)) in p.marks.iter().enumerate() {
        let y = ly + 20.0 * (k + 2) as f64;
        let colour = MARK_COLOURS[k % MARK_COLOURS.len()];
        let _ = writeln!(
            s,
            r#"<rect x="16" y="{:.1}" width="8" height="8" fill="{colour}"/><text x="32" y="{:.1}">{}</text>"#,
            y - 4.0,
            y + 4.0,
            escape(name)
        );
    }
    s.push_str("</svg>\n");
    s
}

/// One scatter panel of [`front_svg`] at (x, y, size), criteria (cx, cy).
fn scatter_panel(
    s: &mut String,
    p: &FrontPlot<'_>,
    (ox, oy, size): (f64, f64, f64),
    (cx, cy): (usize, usize),
    ((x0, x1), (y0, y1)): ((f64, f64), (f64, f64)),
    labelled: bool,
) {
    let (left, right, top, bottom) = (ox + 60.0, ox + size - 10.0, oy + 10.0, oy + size - 45.0);
    let x = |v: f64| left + (v - x0) / (x1 - x0) * (right - left);
    let y = |v: f64| bottom - (v - y0) / (y1 - y0) * (bottom - top);
    let _ = writeln!(s, r##"<path d="M{left},{top}V{bottom}H{right}" fill="none" stroke="#333"/>"##);
    for t in ticks(x0, x1, 4).into_iter().filter(|t| t.value >= x0 && t.value <= x1) {
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
            x(t.value),
            bottom + 14.0,
            t.label
        );
    }
    for t in ticks(y0, y1, 4).into_iter().filter(|t| t.value >= y0 && t.value <= y1) {
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"#,
            left - 4.0,
            y(t.value) + 4.0,
            t.label
        );
    }
    if labelled {
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
            (left + right) / 2.0,
            bottom + 32.0,
            escape(&p.names[cx])
        );
        let mid = (top + bottom) / 2.0;
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{mid:.1}" transform="rotate(-90 {:.1} {mid:.1})" text-anchor="middle">{}</text>"#,
            ox + 14.0,
            ox + 14.0,
            escape(&p.names[cy])
        );
    }
    for v in p.front {
        let _ = writeln!(s, r##"<circle cx="{:.1}" cy="{:.1}" r="3" fill="#1f77b4"/>"##, x(v[cx]), y(v[cy]));
    }
    if let Some(v) = p.knee.and_then(|k| p.front.get(k)) {
        let _ = writeln!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="6" fill="none" stroke="#d62728" stroke-width="2"/>"##,
            x(v[cx]),
            y(v[cy])
        );
    }
    for (k, (_, v)) in p.marks.iter().enumerate() {
        let colour = MARK_COLOURS[k % MARK_COLOURS.len()];
        let _ = writeln!(
            s,
            r#"<rect x="{:.1}" y="{:.1}" width="8" height="8" fill="{colour}" fill-opacity="0.8"/>"#,
            x(v[cx]) - 4.0,
            y(v[cy]) - 4.0
        );
    }
}

/// `--plot` of a front: the hypervolume after each generation (generation 0:
/// the initial populations), one line, with round ticks.
pub fn hypervolume_svg(history: &[f64], title: &str) -> String {
    let (w, h) = (W, TOP + PLOT_H + AXIS_BELOW + 10.0);
    let (right, bottom) = (W - 40.0, TOP + PLOT_H);
    let finite = history.iter().copied().filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
    let y_ticks = ticks(lo, hi, 6);
    let (lo, hi) = (y_ticks.first().map_or(lo, |t| t.value), y_ticks.last().map_or(hi, |t| t.value));
    let gens = (history.len().saturating_sub(1)).max(1) as f64;
    let x_ticks: Vec<Tick> = ticks(0.0, gens, 8).into_iter().filter(|t| t.value.fract() == 0.0).collect();
    let gens = x_ticks.last().map_or(gens, |t| t.value.max(gens));
    let x = |g: f64| LEFT + g / gens * (right - LEFT);
    let y = |v: f64| if hi > lo { TOP + (hi - v) / (hi - lo) * PLOT_H } else { TOP + PLOT_H / 2.0 };
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {w} {h}" width="{w}" height="{h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="22" text-anchor="middle" font-size="14">{}</text>"#,
        (LEFT + right) / 2.0,
        escape(title)
    );
    generation_axes(&mut s, &y_ticks, &x_ticks, &x, &y, (right, bottom), "hypervolume");
    let mut d = String::new();
    for (g, v) in history.iter().enumerate().filter(|(_, v)| v.is_finite()) {
        let _ = write!(d, "{}{:.1},{:.1}", if d.is_empty() { "M" } else { "L" }, x(g as f64), y(*v));
    }
    let _ = writeln!(s, r#"<path d="{d}" fill="none" stroke="{}" stroke-width="1.5"/>"#, COLOURS[0]);
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod front_tests {
    use super::*;

    #[test]
    fn a_two_criteria_front_is_one_panel_with_every_member_the_knee_and_the_marks() {
        let names = vec!["mw (min)".to_string(), "mamis (max)".to_string()];
        let front = vec![vec![1.0, 10.0], vec![2.0, 12.0], vec![3.0, 12.5]];
        let marks = vec![("Delaunay".to_string(), vec![3.5, 12.6]), ("greedy".to_string(), vec![1.1, 9.0])];
        let svg = front_svg(&FrontPlot { title: "t", names: &names, front: &front, knee: Some(1), marks: &marks });
        assert_eq!(svg.matches(r##"r="3" fill="#1f77b4""##).count(), 3 + 1, "members and the legend's dot");
        assert_eq!(svg.matches(r##"stroke="#d62728""##).count(), 2, "the knee and its legend");
        assert!(svg.contains(">Delaunay<") && svg.contains(">greedy<") && !svg.contains("NaN"));
    }

    #[test]
    fn three_criteria_make_a_three_by_three_matrix_and_the_hypervolume_plot_one_line() {
        let names = vec!["a".to_string(), "b".to_string(), "c".to_string()];
        let front = vec![vec![1.0, 2.0, 3.0], vec![2.0, 1.0, 3.0]];
        let svg = front_svg(&FrontPlot { title: "t", names: &names, front: &front, knee: None, marks: &[] });
        assert_eq!(svg.matches(r##"fill="#f4f4f4""##).count(), 3, "a diagonal of names");
        assert_eq!(svg.matches(r##"r="3" fill="#1f77b4""##).count(), 6 * 2 + 1);
        let hv = hypervolume_svg(&[0.1, 0.2, 0.25], "hv");
        assert_eq!(hv.matches(r#"stroke-width="1.5""#).count(), 1);
        assert!(hv.contains("M90.0,") && !hv.contains("NaN"));
    }
}
