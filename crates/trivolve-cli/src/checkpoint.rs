//! The file `optimize --checkpoint FILE` writes and `optimize --resume FILE`
//! reads: a run at an epoch boundary ([`ArchipelagoCheckpoint`]) with the
//! spec it was made with and a hash of its input (the points, their heights
//! and check points, a domain's segments and holes), so a resumed run can
//! only continue the run it came from.
//!
//! Layout: the 8 bytes `TRVCKPT\n`, the format version (u32, little endian),
//! then the [`Body`] in postcard. A file of another version, or of other
//! points or another spec, is refused with one line naming what differs. It
//! is written to `FILE.tmp` and renamed, so `FILE` is always a whole
//! checkpoint, the old one or the new one.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::Value;
use trivolve_evolve::{ArchipelagoCheckpoint, RunSpec};
use trivolve_geom::{Domain, PointSet};

use crate::CliError;

const MAGIC: &[u8; 8] = b"TRVCKPT\n";
/// Raise when [`Body`] or anything it holds changes shape.
pub const VERSION: u32 = 1;

#[derive(Serialize, Deserialize)]
struct Body {
    /// The run's spec as JSON (its serde form), minus the time limit: a
    /// resumed run gets a time limit of its own.
    spec: String,
    points: u64,
    points_hash: u64,
    state: ArchipelagoCheckpoint,
}

/// What a run triangulates besides the points' coordinates: the checkpoint's
/// hash covers it too.
#[derive(Clone, Copy)]
pub struct Input<'a> {
    /// The points, with their heights and check points.
    pub points: &'a PointSet,
    /// A domain's segments and holes (`None`: the convex hull).
    pub domain: Option<&'a Domain>,
}

/// Tags that open the optional parts of the hash (so that no two inputs
/// feed it the same bytes).
const HEIGHTS: u64 = 0x6865_6967_6874_7300;
const CHECK_POINTS: u64 = 0x6368_6563_6b00_0000;
const DOMAIN: u64 = 0x646f_6d61_696e_0000;

/// FNV-1a over the number of points and their coordinates' bits, then, when
/// present, the heights, the check points (`x`, `y`, `z`) and the domain
/// (segments, holes), each behind a tag: enough to tell another input, and
/// stable across platforms and versions (a plain point set hashes as before
/// the optional parts existed).
fn input_hash(input: Input<'_>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |word: u64| {
        for b in word.to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    let points = input.points;
    eat(points.len() as u64);
    for p in points.points() {
        eat(p.x.to_bits());
        eat(p.y.to_bits());
    }
    if let Some(z) = points.heights() {
        eat(HEIGHTS);
        z.iter().for_each(|z| eat(z.to_bits()));
    }
    if let Some(cp) = points.check_points() {
        eat(CHECK_POINTS);
        eat(cp.len() as u64);
        for i in 0..cp.len() as u32 {
            let p = cp.point(i);
            [p.x, p.y, cp.height(i)].iter().for_each(|v| eat(v.to_bits()));
        }
    }
    if let Some(domain) = input.domain {
        eat(DOMAIN);
        eat(domain.segments().len() as u64);
        domain.segments().iter().flatten().for_each(|&v| eat(u64::from(v)));
        eat(domain.holes().len() as u64);
        domain.holes().iter().for_each(|p| [p.x, p.y].iter().for_each(|v| eat(v.to_bits())));
    }
    h
}

/// The spec as the checkpoint compares it.
fn spec_value(spec: &RunSpec) -> Value {
    let mut spec = spec.clone();
    spec.termination.time_limit = None;
    serde_json::to_value(&spec).unwrap_or(Value::Null)
}

/// Writes `state` atomically to `path`.
pub fn write(path: &Path, spec: &RunSpec, input: Input<'_>, state: &ArchipelagoCheckpoint) -> Result<(), CliError> {
    let body = Body {
        spec: spec_value(spec).to_string(),
        points: input.points.len() as u64,
        points_hash: input_hash(input),
        state: state.clone(),
    };
    let fail = |e: &dyn std::fmt::Display| CliError::input(format!("{}: {e}", path.display()));
    let encoded = postcard::to_stdvec(&body).map_err(|e| fail(&e))?;
    let mut bytes = Vec::with_capacity(12 + encoded.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&VERSION.to_le_bytes());
    bytes.extend_from_slice(&encoded);
    let mut tmp = PathBuf::from(path);
    tmp.as_mut_os_string().push(".tmp");
    std::fs::write(&tmp, &bytes).map_err(|e| fail(&e))?;
    std::fs::rename(&tmp, path).map_err(|e| fail(&e))
}

/// Reads the checkpoint at `path`, refusing one of another format version,
/// other input (points, heights, check points, domain) or another spec.
pub fn read(path: &Path, spec: &RunSpec, input: Input<'_>) -> Result<ArchipelagoCheckpoint, CliError> {
    let fail = |reason: String| CliError::input(format!("{}: {reason}", path.display()));
    let bytes = std::fs::read(path).map_err(|e| fail(e.to_string()))?;
    if bytes.len() < 12 || &bytes[..8] != MAGIC {
        return Err(fail("not a trivolve checkpoint".into()));
    }
    let version = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
    if version != VERSION {
        return Err(fail(format!("checkpoint format version {version}; this trivolve reads version {VERSION}")));
    }
    let body: Body = postcard::from_bytes(&bytes[12..]).map_err(|e| fail(format!("damaged checkpoint: {e}")))?;
    let (points, hash) = (input.points.len(), input_hash(input));
    if body.points != points as u64 || body.points_hash != hash {
        return Err(fail(format!(
            "made from other points, heights, check points or domain ({} points, hash {:016x}; these are \
             {points} points, hash {hash:016x}): resume with the same point file (its heights, segments and \
             holes) and --check-points",
            body.points, body.points_hash,
        )));
    }
    let theirs: Value = serde_json::from_str(&body.spec).map_err(|e| fail(format!("damaged checkpoint spec: {e}")))?;
    if let Some((field, then, now)) = first_difference("", &theirs, &spec_value(spec)) {
        if field == "vertex_order" {
            // Unset is the input's numbering (a checkpoint of an earlier release has none).
            let name = |v: &str| if v == "null" { "input".to_string() } else { v.trim_matches('"').to_string() };
            let (then, now) = (name(&then), name(&now));
            return Err(fail(format!(
                "made in the {then} vertex order; this run has {now} (--vertex-order {then} resumes it)"
            )));
        }
        return Err(fail(format!("made with {field} = {then}; this run has {now}")));
    }
    Ok(body.state)
}

/// The first path (`evolve.population`) where two JSON values differ, with both values.
fn first_difference(at: &str, a: &Value, b: &Value) -> Option<(String, String, String)> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| {
                let path = if at.is_empty() { k.clone() } else { format!("{at}.{k}") };
                first_difference(&path, x.get(k).unwrap_or(&Value::Null), y.get(k).unwrap_or(&Value::Null))
            })
        }
        _ if a == b => None,
        _ => Some((at.to_string(), a.to_string(), b.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_first_difference_is_named_by_its_path() {
        let a = json!({"evolve": {"population": 50, "p_mutation": 0.001}, "seed": 1});
        let b = json!({"evolve": {"population": 40, "p_mutation": 0.001}, "seed": 1});
        assert_eq!(first_difference("", &a, &b), Some(("evolve.population".into(), "50".into(), "40".into())));
        assert_eq!(first_difference("", &a, &a), None);
    }

    #[test]
    fn a_spec_in_the_inputs_numbering_compares_as_one_written_before_the_field() {
        let mut spec = RunSpec::paper(trivolve_criteria::Objective::parse("mw").unwrap(), 1);
        let before = spec_value(&spec);
        assert!(before.get("vertex_order").is_none(), "{before}");
        let read: RunSpec = serde_json::from_value(before.clone()).unwrap();
        assert_eq!(read, spec);
        spec.vertex_order = trivolve_evolve::VertexOrder::Hilbert;
        let now = spec_value(&spec);
        assert_eq!(
            first_difference("", &before, &now),
            Some(("vertex_order".into(), "null".into(), "\"hilbert\"".into()))
        );
    }
}
