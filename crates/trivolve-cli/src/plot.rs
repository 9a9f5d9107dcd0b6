//! The convergence plot: best-ever and mean cost per generation, per island, as SVG.

use std::fmt::Write;

use trivolve_evolve::GenerationStats;

const W: f64 = 800.0;
const H: f64 = 480.0;
const LEFT: f64 = 90.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 50.0;

/// A categorical palette, one colour per island (cycled beyond ten).
const COLOURS: [&str; 10] =
    ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"];

/// Solid lines: best-ever cost; dashed: the generation's mean cost.
pub fn convergence_svg(islands: &[Vec<GenerationStats>], title: &str) -> String {
    let values = islands.iter().flatten().flat_map(|s| [s.best_ever, s.mean]).filter(|v| v.is_finite());
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    if hi <= lo {
        hi = lo + lo.abs().max(1.0) * 1e-6;
    }
    let gens = islands.iter().map(|s| s.len()).max().unwrap_or(1).max(1) as f64;
    let x = |g: f64| LEFT + (g / gens) * (W - LEFT - RIGHT);
    let y = |v: f64| TOP + (hi - v) / (hi - lo) * (H - TOP - BOTTOM);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {W} {H}" width="{W}" height="{H}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="{W}" height="{H}" fill="white"/>"#);
    let _ = writeln!(s, r#"<text x="{}" y="22" text-anchor="middle" font-size="14">{}</text>"#, W / 2.0, escape(title));
    // Axes with five ticks each.
    let _ = writeln!(s, r##"<path d="M{LEFT},{TOP}V{}H{}" fill="none" stroke="#333"/>"##, H - BOTTOM, W - RIGHT);
    for k in 0..=4 {
        let v = lo + (hi - lo) * k as f64 / 4.0;
        let _ = writeln!(s, r#"<text x="{}" y="{:.1}" text-anchor="end">{}</text>"#, LEFT - 6.0, y(v) + 4.0, tick(v));
        let g = gens * k as f64 / 4.0;
        let _ =
            writeln!(s, r#"<text x="{:.1}" y="{}" text-anchor="middle">{}</text>"#, x(g), H - BOTTOM + 18.0, g.round());
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">generation</text>"#,
        (LEFT + W - RIGHT) / 2.0,
        H - 10.0
    );
    let _ = writeln!(
        s,
        r#"<text x="16" y="{}" transform="rotate(-90 16 {})" text-anchor="middle">cost</text>"#,
        H / 2.0,
        H / 2.0
    );
    for (i, stats) in islands.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        for (dash, pick) in [("", 0usize), (r#" stroke-dasharray="4 3""#, 1)] {
            let mut d = String::new();
            for st in stats {
                let v = if pick == 0 { st.best_ever } else { st.mean };
                if v.is_finite() {
                    let _ =
                        write!(d, "{}{:.1},{:.1}", if d.is_empty() { "M" } else { "L" }, x(st.generation as f64), y(v));
                }
            }
            let _ = writeln!(s, r#"<path d="{d}" fill="none" stroke="{colour}" stroke-width="1.5"{dash}/>"#);
        }
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" fill="{colour}">island {i}</text>"#,
            W - RIGHT - 80.0,
            TOP + 14.0 * (i as f64 + 1.0)
        );
    }
    let _ = writeln!(
        s,
        r##"<text x="{}" y="{}" fill="#555">solid: best so far, dashed: mean</text>"##,
        LEFT + 8.0,
        TOP + 14.0
    );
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
            let label = if e == lo as i32 { "0".to_string() } else { tick(g) };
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

fn tick(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-3) {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
}

fn escape(t: &str) -> String {
    t.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plot_has_one_line_pair_per_island_and_no_nan() {
        let stats: Vec<Vec<GenerationStats>> = (0..3)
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
            .collect();
        let svg = convergence_svg(&stats, "a < b");
        assert!(svg.starts_with("<svg"));
        assert_eq!(svg.matches("stroke-width=\"1.5\"").count(), 6);
        assert!(!svg.contains("NaN"));
        assert!(svg.contains("a &lt; b"));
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
