//! Benchmarks of the criteria crate, with a reference measured in the same run.
//!
//! - `full/*`: `Evaluator::cost` of the paper's benchmark objective
//!   `0.33*mw + 0.33*mimas + 0.33*mamis` on Delaunay triangulations of
//!   1e3..1e6 uniform points (throughput in triangles).
//! - `reference/*`: the same cost computed the straightforward way (each edge
//!   once through `Triangulation::edges`, `Point::distance`, three libm
//!   `atan2` per triangle) — the ratio against it is printed at the end.
//! - the summary also times the same meshes with their points renumbered
//!   along the Hilbert curve (`trivolve_geom::Renumbering`, what a run of
//!   10,000 points or more works on): the same triangles and the same cost to
//!   the bit, read from memory in the plane's order.
//! - `flip/*`: `IncrementalCost::delta_for_flip` over 4096 flippable edges of a
//!   1e5-point Delaunay triangulation (throughput in flips), for the sum
//!   objective, a sum with an extreme, and a product; and a flip applied and
//!   undone through the state.
//!
//! Run: `cargo bench -p trivolve-criteria -- --quick` (a few minutes). The
//! summary after criterion's report gives ns per triangle / per flip, each the
//! best of 30 short timed repetitions (on a loaded machine the minimum is the
//! closest to the undisturbed figure; criterion's own report shows the spread).

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use trivolve_criteria::{Evaluator, IncrementalCost, Objective};
use trivolve_geom::{delaunay, generate, EdgeRef, PointSet, Renumbering, Triangulation};

const OBJECTIVE: &str = "0.33*mw + 0.33*mimas + 0.33*mamis";
const SIZES: [usize; 4] = [1_000, 10_000, 100_000, 1_000_000];

fn mesh(n: usize) -> Triangulation {
    delaunay(&PointSet::new(generate::uniform(n, n as u64)).unwrap().points)
}

/// The named reference: the obvious implementation.
fn reference_cost(t: &Triangulation) -> f64 {
    let ps = t.points();
    let mw: f64 = t
        .edges()
        .map(|e| {
            let (a, b) = t.edge_vertices(e);
            ps.point(a).distance(ps.point(b))
        })
        .sum();
    let (mut mins, mut maxs) = (0.0, 0.0);
    for &[a, b, c] in t.triangles() {
        let (a, b, c) = (ps.point(a), ps.point(b), ps.point(c));
        let angle = |o: trivolve_geom::Point, p: trivolve_geom::Point, q: trivolve_geom::Point| {
            let (ux, uy, vx, vy) = (p.x - o.x, p.y - o.y, q.x - o.x, q.y - o.y);
            (ux * vy - uy * vx).abs().atan2(ux * vx + uy * vy).to_degrees()
        };
        let (x, y, z) = (angle(a, b, c), angle(b, c, a), angle(c, a, b));
        mins += x.min(y).min(z);
        maxs += x.max(y).max(z);
    }
    0.33 * mw + 0.33 * maxs - 0.33 * mins
}

fn flippable_edges(t: &Triangulation, count: usize, seed: u64) -> Vec<EdgeRef> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let e = EdgeRef::new(rng.random_range(0..t.num_triangles() as u32), rng.random_range(0..3u8));
        if t.is_flippable(e) {
            out.push(e);
        }
    }
    out
}

/// The first `count` flippable inner edges in storage order: how a mutation
/// or local-search sweep visits them (neighbouring slots, warm caches).
fn sweep_edges(t: &Triangulation, count: usize) -> Vec<EdgeRef> {
    t.inner_edges().filter(|&e| t.is_flippable(e)).take(count).collect()
}

/// Best-of-`reps` time of `f`, run `iters` times per repetition, per unit.
fn best_ns(reps: usize, iters: usize, units: usize, mut f: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let start = Instant::now();
        for _ in 0..iters {
            f();
        }
        best = best.min(start.elapsed().as_nanos() as f64 / (iters * units) as f64);
    }
    best
}

fn bench_full(c: &mut Criterion, meshes: &[(usize, Triangulation)]) {
    let objective = Objective::parse(OBJECTIVE).unwrap();
    let mut g = c.benchmark_group("full");
    g.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    for (n, t) in meshes {
        let eval = Evaluator::new(&objective, t.points());
        g.throughput(Throughput::Elements(t.num_triangles() as u64));
        g.bench_with_input(BenchmarkId::new("cost", n), t, |b, t| b.iter(|| eval.cost(black_box(t))));
        g.bench_with_input(BenchmarkId::new("reference", n), t, |b, t| b.iter(|| reference_cost(black_box(t))));
    }
    g.finish();
}

fn bench_flip(c: &mut Criterion, t: &Triangulation, edges: &[EdgeRef]) {
    let mut g = c.benchmark_group("flip");
    g.sample_size(20).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    g.throughput(Throughput::Elements(edges.len() as u64));
    for text in [OBJECTIVE, "0.5*mw + 0.5*mimar", "mw*mimas*mamis"] {
        let eval = Objective::parse(text).unwrap().normalized_against(t);
        let state = IncrementalCost::new(&eval, t);
        g.bench_function(BenchmarkId::new("delta", text), |b| {
            b.iter(|| {
                let mut s = 0.0;
                for &e in edges {
                    s += state.delta_for_flip(t, e).unwrap_or(0.0);
                }
                s
            })
        });
    }
    let eval = Objective::parse(OBJECTIVE).unwrap().normalized_against(t);
    let mut state = IncrementalCost::new(&eval, t);
    let mut tri = t.clone();
    g.bench_function("apply_and_undo", |b| {
        b.iter(|| {
            // Undoing a flip restores the mesh but may rename edges, so a
            // later name can point at a non-convex quad: those are skipped.
            for &e in edges {
                if let Ok(new) = state.flip(&mut tri, e) {
                    let _ = state.flip(&mut tri, new);
                }
            }
        })
    });
    g.finish();
}

fn summary(meshes: &[(usize, Triangulation)]) {
    let objective = Objective::parse(OBJECTIVE).unwrap();
    println!("\nsummary: {OBJECTIVE} (best of 30 repetitions: the least-disturbed run on a shared machine)");
    println!(
        "{:>9} {:>10} {:>12} {:>14} {:>14} {:>8}",
        "points", "triangles", "ns/triangle", "Hilbert ns/tri", "reference ns", "speedup"
    );
    for (n, m) in meshes {
        let eval = Evaluator::new(&objective, m.points());
        let nt = m.num_triangles();
        let iters = (100_000 / nt).max(1);
        let ours = best_ns(30, iters, nt, || {
            black_box(eval.cost(black_box(m)));
        });
        let refr = best_ns(30, iters, nt, || {
            black_box(reference_cost(black_box(m)));
        });
        let renumbering = Renumbering::hilbert(m.points());
        let points = renumbering.points(m.points()).expect("the mesh's own points");
        let moved = renumbering.to_internal(m.clone(), &points).expect("a mesh of those points");
        let eval_moved = Evaluator::new(&objective, &points);
        assert_eq!(eval_moved.cost(&moved).to_bits(), eval.cost(m).to_bits(), "the same cost in both numberings");
        let hilbert = best_ns(30, iters, nt, || {
            black_box(eval_moved.cost(black_box(&moved)));
        });
        println!("{n:>9} {nt:>10} {ours:>12.2} {hilbert:>14.2} {refr:>14.2} {:>7.2}x", refr / ours);
    }
    println!("\nincremental delta_for_flip, ns per flip (4096 edges; full evaluation of the same mesh for scale):");
    println!("{:>9} {:<40} {:>8} {:>8} {:>14}", "points", "objective", "random", "sweep", "full eval ns");
    for (n, t) in meshes.iter().filter(|(n, _)| (10_000..=100_000).contains(n)) {
        let random = flippable_edges(t, 4096, 3);
        let sweep = sweep_edges(t, 4096);
        for text in [OBJECTIVE, "0.5*mw + 0.5*mimar", "mw*mimas*mamis"] {
            let eval = Objective::parse(text).unwrap().normalized_against(t);
            let state = IncrementalCost::new(&eval, t);
            let time = |edges: &[EdgeRef]| {
                best_ns(30, 2, edges.len(), || {
                    for &e in edges {
                        black_box(state.delta_for_flip(t, e).unwrap_or(0.0));
                    }
                })
            };
            let full = best_ns(10, 1, 1, || {
                black_box(eval.cost(t));
            });
            println!("{n:>9} {text:<40} {:>8.1} {:>8.1} {full:>14.0}", time(&random), time(&sweep));
        }
    }
}

fn main() {
    // `cargo test --benches` runs this without `--bench`: check that it works, quickly.
    let benching = std::env::args().any(|a| a == "--bench");
    let sizes: &[usize] = if benching { &SIZES } else { &SIZES[..1] };
    let meshes: Vec<(usize, Triangulation)> = sizes.iter().map(|&n| (n, mesh(n))).collect();
    let flip_mesh = meshes[meshes.len().min(3) - 1].1.clone();
    let edges = flippable_edges(&flip_mesh, 4096, 3);
    let mut c = Criterion::default().configure_from_args();
    bench_full(&mut c, &meshes);
    bench_flip(&mut c, &flip_mesh, &edges);
    c.final_summary();
    if benching {
        summary(&meshes);
    }
}
