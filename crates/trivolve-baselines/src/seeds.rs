//! Seeded initial members: the triangulations a run may start from besides
//! its random ones (`--initial delaunay,greedy,mwt`).
//!
//! The optimizer (`trivolve-evolve`) knows nothing of baselines; the run
//! layer (the CLI, the cluster) builds the members here and hands them to
//! the islands. Each member is a function of the points alone, so every
//! process that builds them gets the same bytes: the exact MWT joins only
//! when it certifies within [`MwtOptions::default`]'s work bounds, which are
//! counts (regions, points, vertices), never a clock.

use std::fmt;

use trivolve_criteria::{Criterion, Objective};
use trivolve_geom::{delaunay, PointSet, Triangulation};

use crate::{greedy_until, mwt_until, BaselineError, MwtOptions};

/// A kind of seeded member, as `--initial` names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Seed {
    /// The Delaunay triangulation (built by each island itself, from
    /// `EvolveSpec::seed_delaunay`).
    Delaunay,
    /// The greedy triangulation ([`crate::greedy`]).
    Greedy,
    /// The exact minimum weight triangulation, when certified.
    Mwt,
}

impl Seed {
    /// Every kind, in the order of the default list.
    pub const ALL: [Seed; 3] = [Seed::Delaunay, Seed::Greedy, Seed::Mwt];

    /// The name `--initial` uses.
    pub fn name(self) -> &'static str {
        match self {
            Seed::Delaunay => "delaunay",
            Seed::Greedy => "greedy",
            Seed::Mwt => "mwt",
        }
    }

    /// Whether this member makes sense for `objective`: the MWT only when
    /// the objective weights `mw`.
    pub fn applies(self, objective: &Objective) -> bool {
        self != Seed::Mwt || weights_mw(objective)
    }
}

impl fmt::Display for Seed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Whether some term of `objective` is the weight `mw` with a nonzero weight.
fn weights_mw(objective: &Objective) -> bool {
    objective.terms().iter().any(|t| t.criterion == Criterion::Mw && t.weight != 0.0)
}

/// Why a list of seeded members is refused: one line each (the CLI puts
/// `--initial: ` before it, the wire a field path such as `initial[1]: `).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SeedListError {
    /// A name that is not a member kind.
    #[error("unknown member '{0}' (expected none or a comma-separated list of delaunay, greedy, mwt)")]
    Unknown(String),
    /// The same kind twice (the wire refuses it; text drops repeats).
    #[error("{seed} is listed twice")]
    Duplicate {
        /// Its second place in the list.
        index: usize,
        /// The kind.
        seed: Seed,
    },
    /// `mwt` for an objective that does not weight `mw`.
    #[error("mwt needs an objective that weights mw, and '{objective}' does not")]
    MwtWithoutMw {
        /// Its place in the list.
        index: usize,
        /// The objective, as text.
        objective: String,
    },
}

impl SeedListError {
    /// The place in the list the error is about (none for a text that is
    /// not a list).
    pub fn index(&self) -> Option<usize> {
        match self {
            SeedListError::Unknown(_) => None,
            SeedListError::Duplicate { index, .. } | SeedListError::MwtWithoutMw { index, .. } => Some(*index),
        }
    }
}

/// The seeded members of a run, in the order they take (members 0, 1, ...),
/// without repeats.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SeedList(Vec<Seed>);

impl SeedList {
    /// No seeded member (`--initial none`, and `--preset paper`).
    pub fn none() -> SeedList {
        SeedList(Vec::new())
    }

    /// Delaunay alone.
    pub fn delaunay() -> SeedList {
        SeedList(vec![Seed::Delaunay])
    }

    /// Every member that applies to `objective`.
    pub fn all_for(objective: &Objective) -> SeedList {
        SeedList(Seed::ALL.into_iter().filter(|s| s.applies(objective)).collect())
    }

    /// The list `seeds`, in its order, checked against `objective`: no kind
    /// twice, `mwt` only for an objective that weights `mw`. The one rule of
    /// every list, whether it comes from `--initial` or from a job spec.
    pub fn new(seeds: Vec<Seed>, objective: &Objective) -> Result<SeedList, SeedListError> {
        for (index, &seed) in seeds.iter().enumerate() {
            if seeds[..index].contains(&seed) {
                return Err(SeedListError::Duplicate { index, seed });
            }
            if !seed.applies(objective) {
                return Err(SeedListError::MwtWithoutMw { index, objective: objective.to_string() });
            }
        }
        Ok(SeedList(seeds))
    }

    /// Parses `none` or a comma-separated list of `delaunay`, `greedy`, `mwt`
    /// (repeats dropped, order kept) and checks it as [`SeedList::new`] does.
    pub fn parse(text: &str, objective: &Objective) -> Result<SeedList, SeedListError> {
        let text = text.trim();
        if text == "none" {
            return Ok(SeedList::none());
        }
        let mut seeds = Vec::new();
        for word in text.split(',').map(str::trim) {
            let seed = Seed::ALL
                .into_iter()
                .find(|s| s.name() == word)
                .ok_or_else(|| SeedListError::Unknown(word.to_string()))?;
            if !seeds.contains(&seed) {
                seeds.push(seed);
            }
        }
        SeedList::new(seeds, objective)
    }

    /// The kinds, in order.
    pub fn seeds(&self) -> &[Seed] {
        &self.0
    }

    /// Whether the list has `seed`.
    pub fn contains(&self, seed: Seed) -> bool {
        self.0.contains(&seed)
    }

    /// No seeded member at all.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Whether the run layer has members to build (greedy or the MWT): the
    /// Delaunay member each island builds itself.
    pub fn needs_building(&self) -> bool {
        self.0.iter().any(|&s| s != Seed::Delaunay)
    }
}

impl fmt::Display for SeedList {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return f.write_str("none");
        }
        let names: Vec<&str> = self.0.iter().map(|s| s.name()).collect();
        f.write_str(&names.join(","))
    }
}

/// Builds the members of `list` for `points`, in its order: an MWT that does
/// not certify within the default work bounds is left out (so is nothing
/// else). A function of the points alone.
pub fn seed_members(points: &PointSet, list: &SeedList) -> Result<Vec<(Seed, Triangulation)>, BaselineError> {
    seed_members_until(points, list, &|| false)
}

/// [`seed_members`] that stops building once `cancelled` says so: the
/// members finished before are returned, the one under way and those after
/// it are left out. (A run stopped that early, by its time limit or a
/// signal, is not reproducible anyway; a run that is not stopped gets every
/// member.)
pub fn seed_members_until(
    points: &PointSet,
    list: &SeedList,
    cancelled: &(dyn Fn() -> bool + Sync),
) -> Result<Vec<(Seed, Triangulation)>, BaselineError> {
    let mut members = Vec::new();
    for &seed in list.seeds() {
        if cancelled() {
            break;
        }
        let built = match seed {
            Seed::Delaunay => Ok(Some(delaunay(points))),
            Seed::Greedy => greedy_until(points, cancelled).map(Some),
            Seed::Mwt => {
                mwt_until(points, &MwtOptions::default(), cancelled).map(|r| r.certified.then_some(r.triangulation))
            }
        };
        match built {
            Ok(Some(t)) => members.push((seed, t)),
            Ok(None) => {}
            Err(BaselineError::Cancelled) => break,
            Err(e) => return Err(e),
        }
    }
    Ok(members)
}

/// The members every island of a run with `list` starts with before its
/// own (`Island::seeded_until`): those of [`seed_members`] other than
/// Delaunay, which each island builds itself from `EvolveSpec::seed_delaunay`
/// (so a list without greedy or mwt builds nothing here). `trivolve optimize`
/// and the coordinator both call this, which is why a cluster job starts
/// every island as the local run does.
pub fn island_members(points: &PointSet, list: &SeedList) -> Result<Vec<(Seed, Triangulation)>, BaselineError> {
    island_members_until(points, list, &|| false)
}

/// [`island_members`] that stops building once `cancelled` says so, as
/// [`seed_members_until`] does.
pub fn island_members_until(
    points: &PointSet,
    list: &SeedList,
    cancelled: &(dyn Fn() -> bool + Sync),
) -> Result<Vec<(Seed, Triangulation)>, BaselineError> {
    if !list.needs_building() {
        return Ok(Vec::new());
    }
    let only_built = SeedList(list.0.iter().copied().filter(|&s| s != Seed::Delaunay).collect());
    seed_members_until(points, &only_built, cancelled)
}

#[cfg(test)]
mod tests {
    use super::*;
    use trivolve_geom::generate;

    fn objective(text: &str) -> Objective {
        Objective::parse(text).unwrap()
    }

    #[test]
    fn a_cancelled_build_keeps_the_members_finished_before_and_stops_greedy_and_mwt() {
        // Enough points for the greedy to poll more than once.
        let points = PointSet::new(generate::uniform(5_000, 3)).unwrap().points;
        let list = SeedList::parse("delaunay,greedy,mwt", &objective("mw")).unwrap();
        // Cancelled from the start: nothing is built.
        assert!(seed_members_until(&points, &list, &|| true).unwrap().is_empty());
        // Cancelled after a few polls: Delaunay only, the greedy stopped inside.
        let polls = std::sync::atomic::AtomicU32::new(0);
        let after_two = || polls.fetch_add(1, std::sync::atomic::Ordering::Relaxed) >= 2;
        let built = seed_members_until(&points, &list, &after_two).unwrap();
        assert_eq!(built.iter().map(|(s, _)| *s).collect::<Vec<_>>(), vec![Seed::Delaunay]);
        assert_eq!(crate::greedy_until(&points, &|| true).unwrap_err(), BaselineError::Cancelled);
        let e = crate::mwt_until(&points, &MwtOptions::default(), &|| true).unwrap_err();
        assert_eq!(e, BaselineError::Cancelled);
        // Never cancelled: the same members as without a check.
        let all = seed_members_until(&points, &list, &|| false).unwrap();
        let plain = seed_members(&points, &list).unwrap();
        assert_eq!(all.len(), 3);
        for ((s, t), (s2, t2)) in all.iter().zip(&plain) {
            assert_eq!((s, t.canonical_triangles()), (s2, t2.canonical_triangles()));
        }
    }

    #[test]
    fn the_default_is_every_member_that_applies() {
        assert_eq!(SeedList::all_for(&objective("0.6*mw + 0.4*mamis")).to_string(), "delaunay,greedy,mwt");
        assert_eq!(SeedList::all_for(&objective("mamia")).to_string(), "delaunay,greedy");
        assert_eq!(SeedList::all_for(&objective("mw*mimas*mamis")).to_string(), "delaunay,greedy,mwt");
    }

    #[test]
    fn lists_parse_in_order_without_repeats_and_none_is_empty() {
        let mw = objective("mw");
        assert_eq!(SeedList::parse("greedy, delaunay,greedy", &mw).unwrap().to_string(), "greedy,delaunay");
        assert!(SeedList::parse("none", &mw).unwrap().is_empty());
        assert_eq!(SeedList::parse("delaunay", &mw).unwrap().seeds(), &[Seed::Delaunay]);
    }

    #[test]
    fn mwt_without_mw_and_unknown_names_are_refused_in_one_line() {
        let e = SeedList::parse("delaunay,mwt", &objective("0.5*mamis + 0.5*msr")).unwrap_err();
        assert_eq!(e.index(), Some(1));
        let e = e.to_string();
        assert!(e.starts_with("mwt needs an objective that weights mw") && !e.contains('\n'), "{e}");
        let e = SeedList::parse("delaunay,best", &objective("mw")).unwrap_err().to_string();
        assert!(e.contains("unknown member 'best'") && !e.contains('\n'), "{e}");
        assert!(SeedList::parse("", &objective("mw")).is_err());
    }

    #[test]
    fn a_list_given_as_kinds_refuses_repeats_naming_the_second_place() {
        let e = SeedList::new(vec![Seed::Greedy, Seed::Delaunay, Seed::Greedy], &objective("mw")).unwrap_err();
        assert_eq!(e, SeedListError::Duplicate { index: 2, seed: Seed::Greedy });
        assert_eq!(e.to_string(), "greedy is listed twice");
        let e = SeedList::new(vec![Seed::Mwt], &objective("mamis")).unwrap_err();
        assert_eq!(e.index(), Some(0));
        assert_eq!(
            SeedList::new(vec![Seed::Mwt, Seed::Delaunay], &objective("mw")).unwrap().to_string(),
            "mwt,delaunay"
        );
    }

    #[test]
    fn island_members_leave_delaunay_to_the_islands_and_build_nothing_without_greedy_or_mwt() {
        let points = PointSet::new(generate::uniform(40, 3)).unwrap().points;
        let mw = objective("mw");
        assert!(island_members(&points, &SeedList::delaunay()).unwrap().is_empty());
        assert!(island_members(&points, &SeedList::none()).unwrap().is_empty());
        let list = SeedList::parse("mwt,delaunay,greedy", &mw).unwrap();
        let kinds: Vec<Seed> = island_members(&points, &list).unwrap().iter().map(|m| m.0).collect();
        assert_eq!(kinds, [Seed::Mwt, Seed::Greedy]);
    }

    #[test]
    fn members_are_built_in_list_order_and_are_valid() {
        let points = PointSet::new(generate::uniform(60, 2)).unwrap().points;
        let list = SeedList::parse("mwt,delaunay,greedy", &objective("mw")).unwrap();
        let members = seed_members(&points, &list).unwrap();
        let kinds: Vec<Seed> = members.iter().map(|m| m.0).collect();
        assert_eq!(kinds, [Seed::Mwt, Seed::Delaunay, Seed::Greedy], "a 60-point MWT certifies");
        for (_, t) in &members {
            t.validate().unwrap();
        }
        let again = seed_members(&points, &list).unwrap();
        for (a, b) in members.iter().zip(&again) {
            assert_eq!(a.1.triangles(), b.1.triangles(), "a function of the points");
        }
    }
}
