//! Seeded, deterministic point-set generators: the distributions of the
//! paper's experiments, the degenerate ones every exact algorithm must survive,
//! and the hard family of the exact-MWT literature (regular polygons with a few
//! points inside, points on concentric regular polygons).

use std::f64::consts::TAU;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::Point;

/// The distributions `trivolve generate --dist` offers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Distribution {
    /// Uniform in the unit square ([`uniform`]).
    Uniform,
    /// Standard normal in both coordinates ([`gaussian`]).
    Gaussian,
    /// Points on the unit circle and one near its centre ([`circle`]; the paper's Fig. 18).
    Circle,
    /// An exact integer grid of at least `n` points, `ceil(sqrt(n))` columns ([`grid`]): collinear
    /// and co-circular everywhere.
    Grid,
    /// Gaussian clusters in the unit square ([`clusters`]).
    Clusters,
    /// A regular polygon with a few points inside ([`polygon_inner`]).
    PolygonInner,
    /// Points on concentric regular polygons ([`concentric`]).
    Concentric,
}

impl Distribution {
    /// The general-purpose distributions: what the suites and the
    /// per-distribution tests iterate over.
    pub const ALL: [Distribution; 5] = [
        Distribution::Uniform,
        Distribution::Gaussian,
        Distribution::Circle,
        Distribution::Grid,
        Distribution::Clusters,
    ];

    /// The hard family of the exact MWT: the LMT-skeleton leaves one large
    /// face with points inside. `--dist` names them; they are not in
    /// [`Distribution::ALL`], so suites over it keep their size.
    pub const HARD_FOR_MWT: [Distribution; 2] = [Distribution::PolygonInner, Distribution::Concentric];

    /// The name `--dist` takes and output files use (kebab-case, as serde spells it).
    pub fn name(self) -> &'static str {
        match self {
            Distribution::Uniform => "uniform",
            Distribution::Gaussian => "gaussian",
            Distribution::Circle => "circle",
            Distribution::Grid => "grid",
            Distribution::Clusters => "clusters",
            Distribution::PolygonInner => "polygon-inner",
            Distribution::Concentric => "concentric",
        }
    }

    /// `n` points of this distribution (for `Grid`, the nearest full grid of
    /// at least `n` points: ceil(sqrt(n)) columns).
    pub fn generate(self, n: usize, seed: u64) -> Vec<Point> {
        match self {
            Distribution::Uniform => uniform(n, seed),
            Distribution::Gaussian => gaussian(n, seed),
            Distribution::Circle => circle(n, seed),
            Distribution::Grid => {
                let cols = (n as f64).sqrt().ceil().max(2.0) as usize;
                let rows = n.div_ceil(cols).max(2);
                grid(cols, rows)
            }
            Distribution::Clusters => clusters(n, seed),
            Distribution::PolygonInner => {
                let inner = polygon_inner_count(n);
                polygon_inner(n - inner, inner, seed)
            }
            Distribution::Concentric => {
                let rings = concentric_rings(n);
                concentric(rings, n, seed)
            }
        }
    }
}

impl std::str::FromStr for Distribution {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Distribution::ALL.into_iter().chain(Distribution::HARD_FOR_MWT).find(|d| d.name() == s).ok_or_else(|| {
            format!(
                "unknown distribution '{s}' (expected uniform, gaussian, circle, grid, clusters, polygon-inner or concentric)"
            )
        })
    }
}

/// Uniform in the unit square [0, 1) x [0, 1).
pub fn uniform(n: usize, seed: u64) -> Vec<Point> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n).map(|_| Point::new(rng.random(), rng.random())).collect()
}

fn standard_normal_pair(rng: &mut ChaCha8Rng) -> (f64, f64) {
    // Box-Muller; 1 - u keeps the logarithm finite.
    let u: f64 = 1.0 - rng.random::<f64>();
    let v: f64 = rng.random();
    let r = (-2.0 * u.ln()).sqrt();
    (r * (TAU * v).cos(), r * (TAU * v).sin())
}

/// Standard normal in both coordinates (mean 0, deviation 1).
pub fn gaussian(n: usize, seed: u64) -> Vec<Point> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let (x, y) = standard_normal_pair(&mut rng);
            Point::new(x, y)
        })
        .collect()
}

/// The paper's Fig. 18: `n - 1` points evenly spaced on the unit circle and
/// one point near its centre (within 0.05, placed by the seed).
pub fn circle(n: usize, seed: u64) -> Vec<Point> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let m = n.saturating_sub(1).max(1);
    let mut pts: Vec<Point> = (0..m)
        .map(|k| {
            let a = TAU * k as f64 / m as f64;
            Point::new(a.cos(), a.sin())
        })
        .collect();
    if n > 1 {
        let r = 0.05 * rng.random::<f64>();
        let a = TAU * rng.random::<f64>();
        pts.push(Point::new(r * a.cos(), r * a.sin()));
    }
    pts
}

/// An exact integer grid of `cols` x `rows` points: maximal collinear and
/// co-circular degeneracy.
pub fn grid(cols: usize, rows: usize) -> Vec<Point> {
    let mut pts = Vec::with_capacity(cols * rows);
    for j in 0..rows {
        for i in 0..cols {
            pts.push(Point::new(i as f64, j as f64));
        }
    }
    pts
}

/// Gaussian clusters (deviation 0.03) around about sqrt(n)/2 centres uniform
/// in the unit square.
pub fn clusters(n: usize, seed: u64) -> Vec<Point> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let k = (((n as f64).sqrt() / 2.0).round() as usize).clamp(1, n.max(1));
    let centres: Vec<(f64, f64)> = (0..k).map(|_| (rng.random(), rng.random())).collect();
    (0..n)
        .map(|i| {
            let (cx, cy) = centres[i % k];
            let (dx, dy) = standard_normal_pair(&mut rng);
            Point::new(cx + 0.03 * dx, cy + 0.03 * dy)
        })
        .collect()
}

/// How many of `n` points [`Distribution::PolygonInner`] puts inside the
/// polygon: one in 13, at least 1 (65 points: a 60-gon with 5 inside).
fn polygon_inner_count(n: usize) -> usize {
    (n / 13).max(1).min(n.saturating_sub(3))
}

/// A regular `corners`-gon inscribed in the unit circle and `inner` points
/// uniform in the disc of radius 0.8 around its centre (placed by the seed):
/// the hard family of the exact-MWT literature, where the LMT-skeleton is
/// little more than the hull and leaves one face with all inner points.
pub fn polygon_inner(corners: usize, inner: usize, seed: u64) -> Vec<Point> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut pts = regular_polygon(corners, 1.0, 0.0);
    for _ in 0..inner {
        let r = 0.8 * rng.random::<f64>().sqrt();
        let a = TAU * rng.random::<f64>();
        pts.push(Point::new(r * a.cos(), r * a.sin()));
    }
    pts
}

/// How many rings [`Distribution::Concentric`] spreads `n` points on: about
/// `sqrt(n / 8)`, at least 2 (so 8 * rings^2 points, 8 * rings per ring).
fn concentric_rings(n: usize) -> usize {
    ((n as f64 / 8.0).sqrt().round() as usize).max(2).min(n / 3).max(1)
}

/// `n` points on `rings` concentric regular polygons of radii `1/rings, 2/rings,
/// ..., 1` (the first `n % rings` rings get one point more), each turned by
/// an angle drawn from the seed.
pub fn concentric(rings: usize, n: usize, seed: u64) -> Vec<Point> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let rings = rings.max(1);
    let mut pts = Vec::with_capacity(n);
    for j in 0..rings {
        let count = n / rings + usize::from(j < n % rings);
        let turn = TAU * rng.random::<f64>();
        pts.extend(regular_polygon(count, (j + 1) as f64 / rings as f64, turn));
    }
    pts
}

/// The corners of a regular `k`-gon of radius `r` centred at the origin, the
/// first at angle `turn`.
fn regular_polygon(k: usize, r: f64, turn: f64) -> Vec<Point> {
    (0..k)
        .map(|i| {
            let a = turn + TAU * i as f64 / k as f64;
            Point::new(r * a.cos(), r * a.sin())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generators_are_deterministic_and_sized() {
        for d in Distribution::ALL.into_iter().chain(Distribution::HARD_FOR_MWT) {
            assert_eq!(d.name().parse::<Distribution>(), Ok(d));
            let a = d.generate(100, 3);
            assert_eq!(a, d.generate(100, 3), "{}", d.name());
            assert!(a.len() >= 100, "{}", d.name());
            assert!(a.iter().all(|p| p.x.is_finite() && p.y.is_finite()));
        }
        assert_ne!(uniform(10, 1), uniform(10, 2));
        assert_eq!(grid(3, 2).len(), 6);
        assert_eq!(circle(40, 0).len(), 40);
    }

    #[test]
    fn the_hard_family_is_a_60_gon_with_5_inside_and_rings_of_equal_polygons() {
        let p = Distribution::PolygonInner.generate(65, 1);
        assert_eq!(p.len(), 65);
        let on_circle = p.iter().filter(|q| (q.x.hypot(q.y) - 1.0).abs() < 1e-12).count();
        assert_eq!(on_circle, 60);
        assert!(p[60..].iter().all(|q| q.x.hypot(q.y) <= 0.8));
        assert_ne!(p, Distribution::PolygonInner.generate(65, 2));
        // 72 points: 3 rings of 24, at radii 1/3, 2/3, 1.
        let c = Distribution::Concentric.generate(72, 1);
        assert_eq!(c.len(), 72);
        for (j, ring) in c.chunks(24).enumerate() {
            let r = (j + 1) as f64 / 3.0;
            assert!(ring.iter().all(|q| (q.x.hypot(q.y) - r).abs() < 1e-12), "ring {j}");
        }
        assert_eq!(concentric(2, 7, 0).len(), 7);
        assert!(Distribution::PolygonInner.generate(3, 0).len() == 3);
    }
}
