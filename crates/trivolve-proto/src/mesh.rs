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

pub use crate::edit::MeshForm;
use crate::edit::{MeshListDecoder, MeshListEncoder};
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
    v1::Mesh { triangles: tris.iter().flatten().copied().collect(), edit: None }
}

/// The triangles of a mesh that stands alone (a request's, a result's, a
/// stored one), unvalidated; errors name `triangles`, or `edit`, which only a
/// list of the coordinator–worker protocol may use ([`crate::edit`]).
pub fn triangles_from_proto(m: &v1::Mesh) -> Result<Vec<[u32; 3]>, FieldError> {
    if m.edit.is_some() {
        return Err(FieldError::new("edit", "only a mesh inside a list of the coordinator-worker protocol is an edit"));
    }
    whole_triangles(m)
}

/// The triangles of a mesh given whole.
pub(crate) fn whole_triangles(m: &v1::Mesh) -> Result<Vec<[u32; 3]>, FieldError> {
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
    triangulation_of(region.into(), triangles_from_proto(m)?)
}

/// `tris` rebuilt and validated as a triangulation of `region`; errors name `triangles`.
fn triangulation_of(region: Region, tris: Vec<[u32; 3]>) -> Result<Triangulation, FieldError> {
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

/// A list's meshes in `form`.
pub fn meshes_to_proto<'a>(meshes: impl IntoIterator<Item = &'a [[u32; 3]]>, form: MeshForm) -> Vec<v1::Mesh> {
    let mut list = MeshListEncoder::new(form);
    meshes.into_iter().map(|t| list.push(t)).collect()
}

/// A list's meshes, whole or edits, unvalidated; errors name `field[k]...`.
pub fn meshes_from_proto(field: &str, meshes: &[v1::Mesh]) -> Result<Vec<Vec<[u32; 3]>>, FieldError> {
    let mut list = MeshListDecoder::new();
    for (k, m) in meshes.iter().enumerate() {
        list.push(m).map_err(|e| e.under(&format!("{field}[{k}]")))?;
    }
    Ok(list.into_meshes())
}

/// A member's triangles and cost, as a list of members carries them.
pub type RawMember = (Vec<[u32; 3]>, f64);

/// A list of members in `form`, and `extra` (an island's best beside its
/// elites or its population) encoded against the list.
pub fn members_to_proto<'a>(
    members: impl IntoIterator<Item = (&'a [[u32; 3]], f64)>,
    extra: Option<(&[[u32; 3]], f64)>,
    form: MeshForm,
) -> (Vec<v1::Member>, Option<v1::Member>) {
    let mut list = MeshListEncoder::new(form);
    let members = members.into_iter().map(|(t, cost)| v1::Member { mesh: Some(list.push(t)), cost }).collect();
    let extra = extra.map(|(t, cost)| v1::Member { mesh: Some(list.encode(t)), cost });
    (members, extra)
}

/// [`members_to_proto`] back, unvalidated: errors name `field[k].mesh...`,
/// and `extra_field.mesh...` for the extra member.
pub fn raw_members_from_proto(
    field: &str,
    members: &[v1::Member],
    extra: Option<(&str, &v1::Member)>,
) -> Result<(Vec<RawMember>, Option<RawMember>), FieldError> {
    fn mesh(m: &v1::Member) -> Result<&v1::Mesh, FieldError> {
        m.mesh.as_ref().ok_or_else(|| FieldError::new("mesh", "required"))
    }
    let mut list = MeshListDecoder::new();
    let mut costs = Vec::with_capacity(members.len());
    for (k, m) in members.iter().enumerate() {
        let at = |e: FieldError| e.under(&format!("{field}[{k}]"));
        list.push(mesh(m).map_err(at)?).map_err(|e| at(e.under("mesh")))?;
        costs.push(m.cost);
    }
    let extra = extra
        .map(|(name, m)| {
            let tris = list.decode(mesh(m).map_err(|e| e.under(name))?).map_err(|e| e.under("mesh").under(name))?;
            Ok::<_, FieldError>((tris, m.cost))
        })
        .transpose()?;
    Ok((list.into_meshes().into_iter().zip(costs).collect(), extra))
}

/// A list of members of `region`, rebuilt and validated, with their costs as
/// sent; errors name `field[k].mesh...`.
pub fn members_from_proto<'a>(
    region: impl Into<Region<'a>>,
    field: &str,
    members: &[v1::Member],
) -> Result<Vec<Individual>, FieldError> {
    let region = region.into();
    let (raw, _) = raw_members_from_proto(field, members, None)?;
    raw.into_iter()
        .enumerate()
        .map(|(k, (tris, cost))| {
            let tri = triangulation_of(region, tris).map_err(|e| e.under(&format!("{field}[{k}].mesh")))?;
            Ok(Individual { tri, cost })
        })
        .collect()
}

/// A list of meshes of `region`, rebuilt and validated; errors name `field[k]...`.
pub fn triangulations_from_proto<'a>(
    region: impl Into<Region<'a>>,
    field: &str,
    meshes: &[v1::Mesh],
) -> Result<Vec<Triangulation>, FieldError> {
    let region = region.into();
    meshes_from_proto(field, meshes)?
        .into_iter()
        .enumerate()
        .map(|(k, tris)| triangulation_of(region, tris).map_err(|e| e.under(&format!("{field}[{k}]"))))
        .collect()
}

/// An island checkpoint as sent, its population and best in `form`; the
/// 128-bit generator position travels as two 64-bit halves.
pub fn checkpoint_to_proto(c: &Checkpoint, form: MeshForm) -> v1::IslandCheckpoint {
    let members = c.population.iter().map(|(t, cost)| (t.as_slice(), *cost));
    let (population, best) = members_to_proto(members, Some((&c.best.0, c.best.1)), form);
    v1::IslandCheckpoint {
        island: c.index,
        generation: c.generation,
        rng_seed: c.rng_seed.to_vec(),
        rng_stream: c.rng_stream,
        rng_word_pos_low: c.rng_word_pos as u64,
        rng_word_pos_high: (c.rng_word_pos >> 64) as u64,
        population,
        best,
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
    let best = c.best.as_ref().ok_or_else(|| FieldError::new("best", "required"))?;
    let (population, best) = raw_members_from_proto("population", &c.population, Some(("best", best)))?;
    let best = best.ok_or_else(|| FieldError::new("best", "required"))?;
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
/// [`checkpoint_to_proto`], its members as meshes in `form`).
pub fn pareto_checkpoint_to_proto(c: &ParetoCheckpoint, form: MeshForm) -> v1::ParetoCheckpoint {
    v1::ParetoCheckpoint {
        island: c.index,
        generation: c.generation,
        rng_seed: c.rng_seed.to_vec(),
        rng_stream: c.rng_stream,
        rng_word_pos_low: c.rng_word_pos as u64,
        rng_word_pos_high: (c.rng_word_pos >> 64) as u64,
        population: meshes_to_proto(c.population.iter().map(Vec::as_slice), form),
    }
}

/// The Pareto checkpoint as sent; its meshes are checked against the points
/// when it is restored (`ParetoIsland::restore` validates every member).
pub fn pareto_checkpoint_from_proto(c: &v1::ParetoCheckpoint) -> Result<ParetoCheckpoint, FieldError> {
    let rng_seed = rng_seed_from_proto(&c.rng_seed)?;
    let population = meshes_from_proto("population", &c.population)?;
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
        for form in [MeshForm::Whole, MeshForm::Edits] {
            let wire = v1::ParetoCheckpoint::decode(&*pareto_checkpoint_to_proto(&cp, form).encode_to_vec()).unwrap();
            assert_eq!(pareto_checkpoint_from_proto(&wire).unwrap(), cp, "{form:?}");
        }
        let wire = pareto_checkpoint_to_proto(&cp, MeshForm::Whole);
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
        for form in [MeshForm::Whole, MeshForm::Edits] {
            let wire = checkpoint_to_proto(&cp, form);
            let decoded = v1::IslandCheckpoint::decode(wire.encode_to_vec().as_slice()).unwrap();
            assert_eq!(checkpoint_from_proto(&decoded).unwrap(), cp, "{form:?}");
        }
        let wire = checkpoint_to_proto(&cp, MeshForm::Whole);
        let back = checkpoint_from_proto(&wire).unwrap();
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

    /// What protocol version 4 is for: an island of the defaults on the
    /// paper's objective, after 30 generations, sends its checkpoint in a
    /// third of the bytes or less, and its elites with its best in two
    /// thirds, every member decoded to the same triangle array.
    #[test]
    fn an_islands_lists_as_edits_are_a_fraction_of_their_whole_size() {
        let pts = set(400, 2);
        let reference = delaunay(&pts);
        let objective = trivolve_criteria::Objective::parse("0.33*mw + 0.33*mimas + 0.33*mamis").unwrap();
        let problem = Arc::new(trivolve_criteria::Evaluator::with_reference(&objective, &reference));
        let spec = EvolveSpec { population: 20, ..EvolveSpec::default() };
        let mut island = Island::new(&pts, problem, spec, 5, 0);
        let epoch = island.evolve(30, &[], 2);
        let cp = island.checkpoint();
        let (whole, edits) = (checkpoint_to_proto(&cp, MeshForm::Whole), checkpoint_to_proto(&cp, MeshForm::Edits));
        assert_eq!(checkpoint_from_proto(&edits).unwrap(), cp);
        let (w, e) = (whole.encoded_len(), edits.encoded_len());
        assert!(3 * e <= w, "checkpoint: {e} bytes as edits, {w} whole");

        let best = island.best();
        let elites = || epoch.elites.iter().map(|m| (m.tri.triangles(), m.cost));
        let sent = |form| members_to_proto(elites(), Some((best.tri.triangles(), best.cost)), form);
        let ((we, wb), (ee, eb)) = (sent(MeshForm::Whole), sent(MeshForm::Edits));
        let len = |l: &[v1::Member], b: &Option<v1::Member>| {
            l.iter().map(Message::encoded_len).sum::<usize>() + b.as_ref().map_or(0, Message::encoded_len)
        };
        let (w, e) = (len(&we, &wb), len(&ee, &eb));
        // The best is the first elite; the second elite is of another lineage.
        assert!(3 * e <= 2 * w, "elites and best: {e} bytes as edits, {w} whole");
        let (raw, raw_best) = raw_members_from_proto("elites", &ee, eb.as_ref().map(|b| ("best", b))).unwrap();
        assert_eq!(raw_best.unwrap().0, best.tri.triangles());
        let back = members_from_proto(&pts, "elites", &ee).unwrap();
        for ((m, r), b) in epoch.elites.iter().zip(&raw).zip(&back) {
            assert_eq!(r.0, m.tri.triangles());
            assert_eq!(b.tri.triangles(), m.tri.triangles());
            assert_eq!(b.tri.adjacency(), m.tri.adjacency());
            assert_eq!(b.cost.to_bits(), m.cost.to_bits());
        }
        let meshes = meshes_to_proto(epoch.elites.iter().map(|m| m.tri.triangles()), MeshForm::Edits);
        let back = triangulations_from_proto(&pts, "pareto_immigrants", &meshes).unwrap();
        assert!(back.iter().zip(&epoch.elites).all(|(b, m)| b.triangles() == m.tri.triangles()));
    }

    #[test]
    fn a_bad_edit_in_a_list_names_the_member_and_a_lone_mesh_refuses_edits() {
        let pts = set(50, 3);
        let t = delaunay(&pts);
        let list = [(t.triangles(), 1.0), (t.triangles(), 2.0)];
        let (mut members, _) = members_to_proto(list, None, MeshForm::Edits);
        let edit = members[1].mesh.as_mut().and_then(|m| m.edit.as_mut()).expect("the copy is an edit");
        edit.base = 1;
        let e = raw_members_from_proto("immigrants", &members, None).unwrap_err();
        assert_eq!(e.field, "immigrants[1].mesh.edit.base");
        let e = member_from_proto(&pts, &members[1]).unwrap_err();
        assert_eq!(e.field, "mesh.edit");
        let e = members_from_proto(&pts, "elites", &[v1::Member { mesh: None, cost: 0.0 }]).unwrap_err();
        assert_eq!(e.field, "elites[0].mesh");
        // Decoded, but not a triangulation of the points: validated as whole meshes are.
        let mut flipped = t.triangles().to_vec();
        flipped[0].swap(0, 1);
        let (members, _) = members_to_proto([(t.triangles(), 1.0), (flipped.as_slice(), 2.0)], None, MeshForm::Edits);
        assert!(members[1].mesh.as_ref().is_some_and(|m| m.edit.is_some()));
        let e = members_from_proto(&pts, "elites", &members).unwrap_err();
        assert_eq!(e.field, "elites[1].mesh.triangles");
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
