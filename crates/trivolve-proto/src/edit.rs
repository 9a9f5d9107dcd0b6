//! Lists of meshes with edits (`Mesh.edit`, protocol version 4): each mesh of
//! a list either whole or as runs of an earlier mesh of the list plus new
//! triangles.
//!
//! Why: the members of one island descend from each other. A mutated member
//! is a copy with a few triangles rewritten in place; a partition crossover
//! child is one parent's kept triangles in that parent's order followed by the
//! other's; a window move splices a few new triangles into a copy. So most of
//! a member's triangle array is a few long runs of another member's, and a
//! checkpoint's population, an epoch's elites and the island's best, or the
//! immigrants of one island, cost a fraction of their whole size. An edit
//! reproduces the triangle array exactly (order and rotation), so a member
//! that crossed the network continues exactly as it would have locally.
//!
//! Members are not similar to their neighbours in the list (a population is
//! ordered by cost, and lineages interleave), so the encoder scores every
//! earlier mesh of the list by how many of a sample of the mesh's triangles
//! it holds, and how many of those continue a run; it encodes the mesh
//! against the two best-scored, and keeps whichever of the two edits and the
//! whole mesh is smallest. So an edit never costs more than the whole mesh.
//! It is deterministic: the same list gives the same bytes.
//!
//! The decoder checks everything: the base is an earlier mesh of the list,
//! every run lies inside it, the segments end where a segment ends, and the
//! runs copy at most the base's length in all, so a list decodes to at most
//! twice the size its message could hold without edits. Whether the
//! triangles make a triangulation is checked afterwards, as for whole meshes.

use prost::Message;

use crate::{v1, FieldError};

/// The positions of a mesh's triangles, found by the triangle's first vertex
/// (about two triangles per vertex): no hashing, O(N) to build.
struct Lookup<'a> {
    tris: &'a [[u32; 3]],
    /// `first[v]..first[v + 1]` indexes `slots` for the triangles starting at `v`.
    first: Vec<u32>,
    slots: Vec<u32>,
}

impl<'a> Lookup<'a> {
    fn new(tris: &'a [[u32; 3]]) -> Self {
        let n = tris.iter().map(|t| t[0] as usize + 1).max().unwrap_or(0);
        let mut first = vec![0u32; n + 1];
        for t in tris {
            first[t[0] as usize + 1] += 1;
        }
        for v in 0..n {
            first[v + 1] += first[v];
        }
        let mut fill = first.clone();
        let mut slots = vec![0u32; tris.len()];
        for (p, t) in tris.iter().enumerate() {
            let at = &mut fill[t[0] as usize];
            slots[*at as usize] = p as u32;
            *at += 1;
        }
        Lookup { tris, first, slots }
    }

    /// The position of `t` (the same rotation) in the mesh.
    fn find(&self, t: &[u32; 3]) -> Option<usize> {
        let v = t[0] as usize;
        if v + 1 >= self.first.len() {
            return None;
        }
        let range = self.first[v] as usize..self.first[v + 1] as usize;
        self.slots[range].iter().map(|&p| p as usize).find(|&p| self.tris[p] == *t)
    }
}

fn zigzag(v: i64) -> u64 {
    ((v << 1) ^ (v >> 63)) as u64
}

fn unzigzag(v: u64) -> i64 {
    ((v >> 1) as i64) ^ -((v & 1) as i64)
}

/// The segments of `mesh` as an edit of `base`: greedy longest runs, in
/// mesh order, with the triangles no run covers as new triangles. Each base
/// triangle is copied at most once (a valid mesh never repeats a triangle,
/// and the decoder refuses runs longer than the base in all).
fn segments(base: &Lookup, mesh: &[[u32; 3]]) -> Vec<u32> {
    let mut used = vec![false; base.tris.len()];
    let mut out = Vec::new();
    let (mut i, mut new_from, mut prev_end) = (0usize, 0usize, 0i64);
    let emit = |out: &mut Vec<u32>, new: &[[u32; 3]], start: usize, len: usize, prev_end: &mut i64| {
        out.push(new.len() as u32);
        out.extend(new.iter().flatten());
        // Runs start within the base, whose length fits a u32 (it is a
        // message's triangle count): the zigzag of a difference of two such
        // positions fits too.
        out.push(zigzag(start as i64 - *prev_end) as u32);
        out.push(len as u32);
        *prev_end = (start + len) as i64;
    };
    while i < mesh.len() {
        match base.find(&mesh[i]).filter(|&p| !used[p]) {
            Some(p) => {
                let len = mesh[i..]
                    .iter()
                    .zip(&base.tris[p..])
                    .zip(&used[p..])
                    .take_while(|((a, b), &u)| a == b && !u)
                    .count();
                used[p..p + len].iter_mut().for_each(|u| *u = true);
                emit(&mut out, &mesh[new_from..i], p, len, &mut prev_end);
                i += len;
                new_from = i;
            }
            None => i += 1,
        }
    }
    if new_from < mesh.len() {
        let start = prev_end as usize;
        emit(&mut out, &mesh[new_from..], start, 0, &mut prev_end);
    }
    out
}

/// Triangles of a mesh sampled to score a base (evenly spaced).
const SAMPLES: usize = 64;

/// Bases a mesh is fully encoded against (the best-scored).
const TRIED: usize = 2;

/// How well `base` suits `mesh`: per sampled triangle, 2 when the base holds
/// it followed by the mesh's next triangle (a run), 1 when it holds it alone.
fn score(base: &Lookup, mesh: &[[u32; 3]]) -> usize {
    let step = mesh.len().div_ceil(SAMPLES).max(1);
    (0..mesh.len())
        .step_by(step)
        .map(|i| match base.find(&mesh[i]) {
            Some(p) if i + 1 < mesh.len() && base.tris.get(p + 1) == Some(&mesh[i + 1]) => 2,
            Some(_) => 1,
            None => 0,
        })
        .sum()
}

/// How the meshes of a list travel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshForm {
    /// Every mesh whole: the job store's blobs (their format stays readable
    /// by every coordinator of schema version 5).
    Whole,
    /// Each mesh whole or as an edit of an earlier one of its list, whichever
    /// is smaller: the coordinator–worker stream (protocol version 4).
    Edits,
}

/// Encodes the meshes of one list in a [`MeshForm`]: push them in list order.
pub struct MeshListEncoder<'a> {
    form: MeshForm,
    /// Every mesh pushed so far, indexed for edits (empty for `Whole`).
    bases: Vec<Lookup<'a>>,
}

impl<'a> MeshListEncoder<'a> {
    /// An empty list whose meshes travel in `form`.
    pub fn new(form: MeshForm) -> Self {
        MeshListEncoder { form, bases: Vec::new() }
    }

    /// The next mesh of the list: whole, or (in `Edits`) an edit of an
    /// earlier one, whichever is smallest.
    pub fn push(&mut self, tris: &'a [[u32; 3]]) -> v1::Mesh {
        let mesh = self.encode(tris);
        if self.form == MeshForm::Edits {
            self.bases.push(Lookup::new(tris));
        }
        mesh
    }

    /// A mesh outside the list (an island's best beside its elites), encoded
    /// against the list's meshes as [`MeshListEncoder::push`] would, without
    /// becoming part of the list.
    pub fn encode(&self, tris: &[[u32; 3]]) -> v1::Mesh {
        let whole = crate::mesh::triangles_to_proto(tris);
        if self.form == MeshForm::Whole {
            return whole;
        }
        let mut best = (whole.encoded_len(), whole);
        let mut scored: Vec<(usize, usize)> =
            self.bases.iter().enumerate().map(|(k, b)| (score(b, tris), k)).filter(|&(s, _)| s > 0).collect();
        // The highest scores first, the earlier base among equals.
        scored.sort_by_key(|&(s, k)| (std::cmp::Reverse(s), k));
        for &(_, index) in scored.iter().take(TRIED) {
            let edit = v1::Mesh {
                triangles: Vec::new(),
                edit: Some(v1::MeshEdit { base: index as u32, segments: segments(&self.bases[index], tris) }),
            };
            let len = edit.encoded_len();
            if len < best.0 {
                best = (len, edit);
            }
        }
        best.1
    }
}

/// Decodes the meshes of one list: push them in list order.
#[derive(Default)]
pub struct MeshListDecoder {
    meshes: Vec<Vec<[u32; 3]>>,
}

impl MeshListDecoder {
    /// An empty list.
    pub fn new() -> Self {
        Self::default()
    }

    /// The next mesh of the list; errors name the mesh's fields
    /// (`triangles`, `edit.base`, `edit.segments`).
    pub fn push(&mut self, m: &v1::Mesh) -> Result<&[[u32; 3]], FieldError> {
        let tris = self.decode(m)?;
        self.meshes.push(tris);
        Ok(self.meshes.last().map_or(&[], |t| t.as_slice()))
    }

    /// A mesh outside the list, decoded against the list's meshes (as
    /// [`MeshListEncoder::encode`] made it).
    pub fn decode(&self, m: &v1::Mesh) -> Result<Vec<[u32; 3]>, FieldError> {
        let Some(edit) = &m.edit else {
            return crate::mesh::whole_triangles(m);
        };
        if !m.triangles.is_empty() {
            return Err(FieldError::new("triangles", "must be empty when the mesh is given as an edit"));
        }
        let base = self.meshes.get(edit.base as usize).ok_or_else(|| {
            FieldError::new(
                "edit.base",
                format!(
                    "{} is not an earlier mesh of the list (it has {} before this one)",
                    edit.base,
                    self.meshes.len()
                ),
            )
        })?;
        apply(base, &edit.segments).map_err(|reason| FieldError::new("edit.segments", reason))
    }

    /// The meshes pushed, in order.
    pub fn into_meshes(self) -> Vec<Vec<[u32; 3]>> {
        self.meshes
    }
}

/// `segments` applied to `base`, or why they do not fit it.
fn apply(base: &[[u32; 3]], segments: &[u32]) -> Result<Vec<[u32; 3]>, String> {
    let mut out: Vec<[u32; 3]> = Vec::with_capacity(base.len());
    let (mut at, mut prev_end, mut copied) = (0usize, 0i64, 0usize);
    while at < segments.len() {
        let new = segments[at] as usize;
        let Some(end) = new.checked_mul(3).and_then(|k| k.checked_add(at + 3)).filter(|&e| e <= segments.len()) else {
            return Err(format!("the segment at value {at} announces {new} new triangles, more than the values left"));
        };
        out.extend(segments[at + 1..end - 2].chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
        let start = prev_end + unzigzag(u64::from(segments[end - 2]));
        let len = segments[end - 1] as usize;
        if start < 0 || start as usize + len > base.len() {
            return Err(format!(
                "the segment at value {at} copies triangles {start}..{} of a base of {}",
                start + len as i64,
                base.len()
            ));
        }
        copied += len;
        if copied > base.len() {
            return Err(format!("the runs copy more triangles ({copied}) than the base has ({})", base.len()));
        }
        let start = start as usize;
        out.extend_from_slice(&base[start..start + len]);
        prev_end = (start + len) as i64;
        at = end;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tris(n: u32) -> Vec<[u32; 3]> {
        (0..n).map(|k| [k, k + 1, k + 2]).collect()
    }

    fn roundtrip(list: &[Vec<[u32; 3]>]) -> (Vec<v1::Mesh>, Vec<Vec<[u32; 3]>>) {
        let mut enc = MeshListEncoder::new(MeshForm::Edits);
        let wire: Vec<v1::Mesh> = list.iter().map(|t| enc.push(t)).collect();
        let mut dec = MeshListDecoder::new();
        for m in &wire {
            dec.push(m).expect("decodes");
        }
        (wire, dec.into_meshes())
    }

    #[test]
    fn edits_reproduce_every_mesh_and_are_small_for_related_ones() {
        let a = tris(1000);
        // A copy with two triangles rewritten in place (a flip).
        let mut b = a.clone();
        b[10] = [7, 9, 500];
        b[600] = [9, 7, 501];
        // A crossover-like child: a's triangles without a region, then new ones.
        let mut c: Vec<[u32; 3]> = a.iter().copied().filter(|t| !(300..320).contains(&t[0])).collect();
        c.extend((0..20).map(|k| [2000 + k, 1, 2]));
        // Unrelated.
        let d: Vec<[u32; 3]> = (0..1000).map(|k| [5000 + k, 3, 4]).collect();
        let list = vec![a.clone(), b.clone(), c.clone(), d.clone(), a.clone()];
        let (wire, back) = roundtrip(&list);
        assert_eq!(back, list);
        let whole = v1::Mesh { triangles: a.iter().flatten().copied().collect(), edit: None }.encoded_len();
        assert!(wire[0].edit.is_none());
        for k in [1, 2, 4] {
            assert!(wire[k].edit.is_some(), "mesh {k} is an edit");
            assert!(wire[k].encoded_len() * 5 < whole, "mesh {k}: {} bytes of {whole}", wire[k].encoded_len());
        }
        // An edit of the previous mesh or the first, whichever is smaller.
        assert_eq!(wire[1].edit.as_ref().map(|e| e.base), Some(0));
        assert_eq!(wire[4].edit.as_ref().map(|e| e.base), Some(0));
        // Nothing to share: whole.
        assert!(wire[3].edit.is_none());
    }

    #[test]
    fn a_mesh_outside_the_list_is_encoded_against_it() {
        let a = tris(200);
        let mut b = a.clone();
        b.swap(3, 150);
        let mut enc = MeshListEncoder::new(MeshForm::Edits);
        let wire = [enc.push(&a), enc.push(&b)];
        let best = enc.encode(&a);
        assert!(best.edit.is_some());
        let mut dec = MeshListDecoder::new();
        for m in &wire {
            dec.push(m).expect("decodes");
        }
        assert_eq!(dec.decode(&best).expect("decodes"), a);
        assert_eq!(dec.into_meshes(), vec![a, b]);
    }

    #[test]
    fn the_encoding_is_deterministic() {
        let a = tris(300);
        let mut b = a.clone();
        b.retain(|t| t[0] % 7 != 0);
        let (w1, _) = roundtrip(&[a.clone(), b.clone()]);
        let (w2, _) = roundtrip(&[a, b]);
        assert_eq!(w1, w2);
    }

    #[test]
    fn bad_edits_are_refused_with_the_field_and_the_reason() {
        let mut dec = MeshListDecoder::new();
        let edit =
            |base, segments: Vec<u32>| v1::Mesh { triangles: Vec::new(), edit: Some(v1::MeshEdit { base, segments }) };
        let err = dec.decode(&edit(0, vec![0, 0, 1])).expect_err("no earlier mesh");
        assert_eq!(err.field, "edit.base");
        assert!(err.reason.contains("0 is not an earlier mesh"), "{err}");
        dec.push(&v1::Mesh { triangles: tris(4).into_iter().flatten().collect(), edit: None }).expect("whole");
        let cases: [(Vec<u32>, &str); 5] = [
            (vec![5, 1, 2, 3], "announces 5 new triangles, more than the values left"),
            (vec![0, 0], "announces 0 new triangles"),
            (vec![0, zigzag(-1) as u32, 1], "copies triangles -1..0 of a base of 4"),
            (vec![0, 0, 5], "copies triangles 0..5 of a base of 4"),
            (vec![0, 0, 4, 0, zigzag(-4) as u32, 4], "more triangles (8) than the base has (4)"),
        ];
        for (segments, what) in cases {
            let err = dec.decode(&edit(0, segments.clone())).expect_err("refused");
            assert_eq!(err.field, "edit.segments");
            assert!(err.reason.contains(what), "{segments:?}: {err}");
        }
        let both = v1::Mesh { triangles: vec![0, 1, 2], edit: Some(v1::MeshEdit { base: 0, segments: vec![] }) };
        assert_eq!(dec.decode(&both).expect_err("both").field, "triangles");
    }

    proptest::proptest! {
        /// Lists of meshes made from one another by the kinds of change the
        /// operators make (rewrites in place, removals, insertions, swaps)
        /// decode to the same arrays.
        #[test]
        fn related_lists_round_trip(
            len in 1u32..80,
            changes in proptest::collection::vec((0u8..4, 0usize..100, 0u32..500), 0..40),
        ) {
            let mut list = vec![tris(len)];
            for (kind, at, v) in changes {
                let mut next = list[list.len() - 1 - at % list.len()].clone();
                let k = at % next.len().max(1);
                match kind {
                    0 if !next.is_empty() => next[k] = [v, v + 1, v + 3],
                    1 if !next.is_empty() => { next.remove(k); }
                    2 => next.insert(k.min(next.len()), [v, v + 2, v + 1]),
                    _ if next.len() > 1 => { let j = (k + 1) % next.len(); next.swap(k, j); }
                    _ => {}
                }
                list.push(next);
            }
            let (_, back) = roundtrip(&list);
            proptest::prop_assert_eq!(back, list);
        }

        /// Any segments at all: decoded or refused, never a panic, and never
        /// more than the base's length copied.
        #[test]
        fn arbitrary_segments_never_panic(
            base in 0u32..50,
            segments in proptest::collection::vec(proptest::prop_oneof![0u32..8, proptest::num::u32::ANY], 0..40),
        ) {
            let base = tris(base);
            if let Ok(out) = apply(&base, &segments) {
                proptest::prop_assert!(out.len() <= base.len() + segments.len() / 3);
            }
        }
    }

    #[test]
    fn zigzag_round_trips() {
        for v in [0i64, 1, -1, 2, -2, i64::from(u32::MAX / 2), -i64::from(u32::MAX / 2)] {
            assert_eq!(unzigzag(zigzag(v)), v);
        }
    }
}
