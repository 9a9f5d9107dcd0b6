//! Geometry and island state on the wire: points, meshes, members (a mesh and
//! its cost), checkpoints and per-generation statistics.
//!
//! Points are one packed `repeated double` (x0, y0, x1, y1, ...), meshes one
//! packed `repeated uint32` (three vertex indices per triangle). A mesh from
//! the network is rebuilt with `Triangulation::from_triangles_trusted` (the
//! same triangle array always gives the same structure, so a member that
//! crossed the network continues exactly as it would have locally) and then
//! validated: nothing that arrives is trusted. Costs travel as the sender
//! computed them, bit for bit.
//!
//! Error fields are relative to the message converted (`xy`, `triangles`,
//! `mesh.triangles`, `population[3].mesh.triangles`).

use trivolve_evolve::pareto::{ParetoCheckpoint, ParetoGenerationStats};
use trivolve_evolve::{Checkpoint, GenerationStats, Individual, Region};
use trivolve_geom::{DuplicatePolicy, Point, PointSet, Triangulation};

use crate::{v1, FieldError};

/// Points as x0, y0, x1, y1, ...
pub fn points_to_proto(points: &[Point]) -> v1::Points {
    v1::Points { xy: points.iter().flat_map(|p| [p.x, p.y]).collect() }
}

/// The points of `p`, unvalidated (any count, any values); errors name `xy`.
pub fn points_from_proto(p: &v1::Points) -> Result<Vec<Point>, FieldError> {
    if !p.xy.len().is_multiple_of(2) {
        return Err(FieldError::new(
            "xy",
            format!("holds x, y pairs, so its length must be even, got {} values", p.xy.len()),
        ));
    }
    Ok(p.xy.chunks_exact(2).map(|c| Point::new(c[0], c[1])).collect())
}

/// A validated point set (finite, at least 3 distinct, not all collinear);
/// duplicates merged or refused by `policy`. Errors name `xy`, and the
/// reason names the point (its index in the list as sent).
pub fn point_set_from_proto(p: &v1::Points, policy: DuplicatePolicy) -> Result<PointSet, FieldError> {
    let points = points_from_proto(p)?;
    PointSet::with_policy(points, policy).map(|d| d.points).map_err(|e| FieldError::new("xy", e.to_string()))
}

/// Three indices per triangle.
pub fn triangles_to_proto(tris: &[[u32; 3]]) -> v1::Mesh {
    v1::Mesh { triangles: tris.iter().flatten().copied().collect() }
}

/// The triangles of `m`, unvalidated; errors name `triangles`.
pub fn triangles_from_proto(m: &v1::Mesh) -> Result<Vec<[u32; 3]>, FieldError> {
    if !m.triangles.len().is_multiple_of(3) {
        return Err(FieldError::new(
            "triangles",
            format!("holds three vertex indices per triangle, got {} indices", m.triangles.len()),
        ));
    }
    Ok(m.triangles.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

/// The mesh's triangles as one packed list of vertex indices, three per triangle, in the
/// triangulation's order and rotation (so the receiver rebuilds the same arrays).
pub fn mesh_to_proto(t: &Triangulation) -> v1::Mesh {
    triangles_to_proto(t.triangles())
}

/// Rebuilds and validates a triangulation of `region` (a job's points, or
/// its domain: `Region::member`); errors name `triangles`.
pub fn mesh_from_proto<'a>(region: impl Into<Region<'a>>, m: &v1::Mesh) -> Result<Triangulation, FieldError> {
    let region = region.into();
    let tris = triangles_from_proto(m)?;
    let what = match region {
        Region::Hull(_) => "points",
        Region::Domain(_) => "domain",
    };
    region
        .member(tris)
        .map_err(|e| FieldError::new("triangles", format!("not a triangulation of the job's {what}: {e}")))
}

/// A member as its mesh and its cost (the cost is sent, not recomputed).
pub fn member_to_proto(i: &Individual) -> v1::Member {
    v1::Member { mesh: Some(mesh_to_proto(&i.tri)), cost: i.cost }
}

/// An individual of `region` with the cost as sent; errors name `mesh...`.
pub fn member_from_proto<'a>(region: impl Into<Region<'a>>, m: &v1::Member) -> Result<Individual, FieldError> {
    let mesh = m.mesh.as_ref().ok_or_else(|| FieldError::new("mesh", "required"))?;
    let tri = mesh_from_proto(region, mesh).map_err(|e| e.under("mesh"))?;
    Ok(Individual { tri, cost: m.cost })
}

fn raw_member(tris: &[[u32; 3]], cost: f64) -> v1::Member {
    v1::Member { mesh: Some(triangles_to_proto(tris)), cost }
}

fn raw_member_from_proto(m: &v1::Member) -> Result<(Vec<[u32; 3]>, f64), FieldError> {
    let mesh = m.mesh.as_ref().ok_or_else(|| FieldError::new("mesh", "required"))?;
    Ok((triangles_from_proto(mesh).map_err(|e| e.under("mesh"))?, m.cost))
}

/// An island checkpoint as sent; the 128-bit generator position travels as two 64-bit halves.
pub fn checkpoint_to_proto(c: &Checkpoint) -> v1::IslandCheckpoint {
    v1::IslandCheckpoint {
        island: c.index,
        generation: c.generation,
        rng_seed: c.rng_seed.to_vec(),
        rng_stream: c.rng_stream,
        rng_word_pos_low: c.rng_word_pos as u64,
        rng_word_pos_high: (c.rng_word_pos >> 64) as u64,
        population: c.population.iter().map(|(t, cost)| raw_member(t, *cost)).collect(),
        best: Some(raw_member(&c.best.0, c.best.1)),
    }
}

/// A checkpoint's generator seed: exactly 32 bytes.
fn rng_seed_from_proto(bytes: &[u8]) -> Result<[u8; 32], FieldError> {
    bytes.try_into().map_err(|_| FieldError::new("rng_seed", format!("must be 32 bytes, got {}", bytes.len())))
}

/// The checkpoint as sent. Its meshes are checked against the points only
/// when it is restored (`Island::restore` validates every member).
pub fn checkpoint_from_proto(c: &v1::IslandCheckpoint) -> Result<Checkpoint, FieldError> {
    let rng_seed = rng_seed_from_proto(&c.rng_seed)?;
    let population = c
        .population
        .iter()
        .enumerate()
        .map(|(k, m)| raw_member_from_proto(m).map_err(|e| e.under(&format!("population[{k}]"))))
        .collect::<Result<Vec<_>, _>>()?;
    let best = c.best.as_ref().ok_or_else(|| FieldError::new("best", "required"))?;
    let best = raw_member_from_proto(best).map_err(|e| e.under("best"))?;
    Ok(Checkpoint {
        index: c.island,
        generation: c.generation,
        rng_seed,
        rng_stream: c.rng_stream,
        rng_word_pos: u128::from(c.rng_word_pos_low) | (u128::from(c.rng_word_pos_high) << 64),
        population,
        best,
    })
}

/// A Pareto island's checkpoint as sent (its generator as in
/// [`checkpoint_to_proto`], its members as meshes).
pub fn pareto_checkpoint_to_proto(c: &ParetoCheckpoint) -> v1::ParetoCheckpoint {
    v1::ParetoCheckpoint {
        island: c.index,
        generation: c.generation,
        rng_seed: c.rng_seed.to_vec(),
        rng_stream: c.rng_stream,
        rng_word_pos_low: c.rng_word_pos as u64,
        rng_word_pos_high: (c.rng_word_pos >> 64) as u64,
        population: c.population.iter().map(|t| triangles_to_proto(t)).collect(),
    }
}

/// The Pareto checkpoint as sent; its meshes are checked against the points
/// when it is restored (`ParetoIsland::restore` validates every member).
pub fn pareto_checkpoint_from_proto(c: &v1::ParetoCheckpoint) -> Result<ParetoCheckpoint, FieldError> {
    let rng_seed = rng_seed_from_proto(&c.rng_seed)?;
    let population = c
        .population
        .iter()
        .enumerate()
        .map(|(k, m)| triangles_from_proto(m).map_err(|e| e.under(&format!("population[{k}]"))))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(ParetoCheckpoint {
        index: c.island,
        generation: c.generation,
        rng_seed,
        rng_stream: c.rng_stream,
        rng_word_pos: u128::from(c.rng_word_pos_low) | (u128::from(c.rng_word_pos_high) << 64),
        population,
    })
}

/// One generation of a Pareto island and its front's oriented values.
pub fn pareto_generation_to_proto(s: &ParetoGenerationStats, front: &[Vec<f64>]) -> v1::ParetoGeneration {
    v1::ParetoGeneration {
        generation: s.generation,
        front_size: s.front_size as u32,
        crossovers: s.crossovers,
        crossovers_incomplete: s.crossovers_incomplete,
        flips: s.flips,
        front: front.iter().map(|v| v1::FrontValues { values: v.clone() }).collect(),
    }
}

/// [`pareto_generation_to_proto`] back; every value must be finite and every
/// member have `criteria` values.
pub fn pareto_generation_from_proto(
    g: &v1::ParetoGeneration,
    criteria: usize,
) -> Result<(ParetoGenerationStats, Vec<Vec<f64>>), FieldError> {
    let front = g
        .front
        .iter()
        .enumerate()
        .map(|(k, v)| {
            if v.values.len() != criteria {
                return Err(FieldError::new(
                    format!("front[{k}].values"),
                    format!("{} values, the job has {criteria} criteria", v.values.len()),
                ));
            }
            if let Some(bad) = v.values.iter().find(|x| !x.is_finite()) {
                return Err(FieldError::new(format!("front[{k}].values"), format!("not finite: {bad}")));
            }
            Ok(v.values.clone())
        })
        .collect::<Result<Vec<_>, _>>()?;
    let stats = ParetoGenerationStats {
        generation: g.generation,
        front_size: g.front_size as usize,
        crossovers: g.crossovers,
        crossovers_incomplete: g.crossovers_incomplete,
        flips: g.flips,
    };
    Ok((stats, front))
}

/// One generation's statistics, field for field.
pub fn stats_to_proto(s: &GenerationStats) -> v1::GenerationStats {
    v1::GenerationStats {
        generation: s.generation,
        best_ever: s.best_ever,
        best: s.best,
        mean: s.mean,
        worst: s.worst,
        crossovers: s.crossovers,
        crossovers_incomplete: s.crossovers_incomplete,
        flips: s.flips,
    }
}

/// One generation's statistics, field for field (nothing to validate: every value is accepted).
pub fn stats_from_proto(s: &v1::GenerationStats) -> GenerationStats {
    GenerationStats {
        generation: s.generation,
        best_ever: s.best_ever,
        best: s.best,
        mean: s.mean,
        worst: s.worst,
        crossovers: s.crossovers,
        crossovers_incomplete: s.crossovers_incomplete,
        flips: s.flips,
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use prost::Message;
    use trivolve_criteria::{Criterion, Term};
    use trivolve_evolve::{EvolveSpec, Island};
    use trivolve_geom::{delaunay, generate};

    use super::*;

    fn set(n: usize, seed: u64) -> PointSet {
        PointSet::new(generate::uniform(n, seed)).unwrap().points
    }

    #[test]
    fn points_round_trip_bit_for_bit() {
        let pts = vec![Point::new(0.1, -0.0), Point::new(f64::MIN_POSITIVE, 1e300), Point::new(-3.5, 2.0)];
        let back = points_from_proto(&points_to_proto(&pts)).unwrap();
        let bits = |v: &[Point]| v.iter().map(|p| (p.x.to_bits(), p.y.to_bits())).collect::<Vec<_>>();
        assert_eq!(bits(&back), bits(&pts));
    }

    #[test]
    fn points_travel_packed_not_one_message_per_point() {
        let pts = set(1000, 3);
        let encoded = points_to_proto(pts.points()).encode_to_vec();
        // 2000 doubles, one tag and one length prefix.
        assert!(encoded.len() <= 2000 * 8 + 4, "{} bytes", encoded.len());
    }

    #[test]
    fn bad_points_name_the_field_and_the_point() {
        let odd = v1::Points { xy: vec![0.0, 1.0, 2.0] };
        assert_eq!(points_from_proto(&odd).unwrap_err().field, "xy");
        let nan = v1::Points { xy: vec![0.0, 0.0, 1.0, 0.0, f64::NAN, 1.0] };
        let e = point_set_from_proto(&nan, DuplicatePolicy::Refuse).unwrap_err();
        assert_eq!(e.field, "xy");
        assert!(e.reason.contains("point 2"), "{e}");
        let few = v1::Points { xy: vec![0.0, 0.0, 1.0, 0.0] };
        assert!(point_set_from_proto(&few, DuplicatePolicy::Refuse).unwrap_err().reason.contains("at least 3"));
        let line = v1::Points { xy: vec![0.0, 0.0, 1.0, 1.0, 2.0, 2.0, 3.0, 3.0] };
        assert!(point_set_from_proto(&line, DuplicatePolicy::Refuse).unwrap_err().reason.contains("one line"));
        let dup = v1::Points { xy: vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0] };
        assert!(point_set_from_proto(&dup, DuplicatePolicy::Refuse).unwrap_err().reason.contains("duplicates"));
        assert_eq!(point_set_from_proto(&dup, DuplicatePolicy::Merge).unwrap().len(), 3);
    }

    #[test]
    fn meshes_round_trip_to_the_same_arrays() {
        let pts = set(200, 5);
        let t = delaunay(&pts);
        let back = mesh_from_proto(&pts, &mesh_to_proto(&t)).unwrap();
        assert_eq!(back.triangles(), t.triangles());
        assert_eq!(back.adjacency(), t.adjacency());
    }

    #[test]
    fn broken_meshes_are_refused_naming_the_field() {
        let pts = set(50, 5);
        let t = delaunay(&pts);
        let mut m = mesh_to_proto(&t);
        m.triangles.pop();
        assert_eq!(mesh_from_proto(&pts, &m).unwrap_err().field, "triangles");
        let mut m = mesh_to_proto(&t);
        m.triangles[0] = 10_000;
        assert_eq!(mesh_from_proto(&pts, &m).unwrap_err().field, "triangles");
        let mut m = mesh_to_proto(&t);
        m.triangles.swap(0, 1); // clockwise
        assert_eq!(mesh_from_proto(&pts, &m).unwrap_err().field, "triangles");
        let mut m = mesh_to_proto(&t);
        m.triangles.truncate(m.triangles.len() - 3); // the hull is no longer covered
        assert!(mesh_from_proto(&pts, &m).is_err());
        let member = v1::Member { mesh: None, cost: 1.0 };
        assert_eq!(member_from_proto(&pts, &member).unwrap_err().field, "mesh");
    }

    #[test]
    fn pareto_checkpoints_and_generations_round_trip_bit_for_bit() {
        let pts = set(30, 4);
        let reference = delaunay(&pts);
        let terms = vec![Term::new(Criterion::Mw), Term::new(Criterion::Mamis)];
        let criteria = Arc::new(trivolve_evolve::pareto::Criteria::new(terms, &reference).unwrap());
        let spec = EvolveSpec { population: 6, ..EvolveSpec::default() };
        let stop = trivolve_evolve::StopFlag::new();
        let mut island = trivolve_evolve::pareto::ParetoIsland::new(&pts, criteria, spec, 3, 1, vec![], &stop);
        let epoch = island.run_epoch(&[], 2, 1, &stop);
        let cp = island.checkpoint();
        let wire = v1::ParetoCheckpoint::decode(&*pareto_checkpoint_to_proto(&cp).encode_to_vec()).unwrap();
        assert_eq!(pareto_checkpoint_from_proto(&wire).unwrap(), cp);
        let short = v1::ParetoCheckpoint { rng_seed: vec![1; 31], ..wire };
        assert_eq!(pareto_checkpoint_from_proto(&short).unwrap_err().field, "rng_seed");
        let g = pareto_generation_to_proto(&epoch.stats[1], &epoch.fronts[1]);
        assert_eq!(pareto_generation_from_proto(&g, 2).unwrap(), (epoch.stats[1].clone(), epoch.fronts[1].clone()));
        assert_eq!(pareto_generation_from_proto(&g, 3).unwrap_err().field, "front[0].values");
        let mut nan = g.clone();
        nan.front[0].values[1] = f64::NAN;
        assert_eq!(pareto_generation_from_proto(&nan, 2).unwrap_err().field, "front[0].values");
    }

    #[test]
    fn checkpoints_round_trip_and_restore_the_same_island() {
        let pts = set(60, 9);
        let problem = Arc::new(|t: &Triangulation| t.edge_list().len() as f64 + t.triangles()[0][0] as f64);
        let spec = EvolveSpec { population: 8, ..EvolveSpec::default() };
        let mut island = Island::new(&pts, problem.clone(), spec.clone(), 7, 2);
        island.evolve(3, &[], 1);
        let cp = island.checkpoint();
        let wire = checkpoint_to_proto(&cp);
        let decoded = v1::IslandCheckpoint::decode(wire.encode_to_vec().as_slice()).unwrap();
        let back = checkpoint_from_proto(&decoded).unwrap();
        assert_eq!(back, cp);
        let mut restored = Island::restore(&pts, problem, spec, &back).unwrap();
        let (a, b) = (island.evolve(4, &[], 2), restored.evolve(4, &[], 2));
        assert_eq!(a.stats, b.stats);
        assert_eq!(a.elites[0].tri.triangles(), b.elites[0].tri.triangles());
        let mut bad = wire.clone();
        bad.rng_seed.pop();
        assert_eq!(checkpoint_from_proto(&bad).unwrap_err().field, "rng_seed");
        let mut bad = wire;
        bad.population[3].mesh = None;
        assert_eq!(checkpoint_from_proto(&bad).unwrap_err().field, "population[3].mesh");
    }

    #[test]
    fn members_keep_their_cost_bits() {
        let pts = set(40, 1);
        let i = Individual { tri: delaunay(&pts), cost: -0.1234567890123 };
        let back = member_from_proto(&pts, &member_to_proto(&i)).unwrap();
        assert_eq!(back.cost.to_bits(), i.cost.to_bits());
        assert_eq!(back.tri.triangles(), i.tri.triangles());
    }

    #[test]
    fn stats_round_trip() {
        let s = GenerationStats {
            generation: 4,
            best_ever: 1.5,
            best: 1.5,
            mean: 2.25,
            worst: 3.0,
            crossovers: 12,
            crossovers_incomplete: 3,
            flips: 7,
        };
        assert_eq!(stats_from_proto(&stats_to_proto(&s)), s);
    }
}
