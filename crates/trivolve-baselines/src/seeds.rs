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

use crate::{greedy, mwt_with, BaselineError, MwtOptions};

/// A kind of seeded member, as `--initial` names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Seed {
    Delaunay,
    Greedy,
    /// The exact minimum weight triangulation, when certified.
    Mwt,
}

impl Seed {
    pub const ALL: [Seed; 3] = [Seed::Delaunay, Seed::Greedy, Seed::Mwt];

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

    /// Parses `none` or a comma-separated list of `delaunay`, `greedy`, `mwt`
    /// (repeats dropped, order kept) and checks it against `objective`. The
    /// error is one line, for the flag's message.
    pub fn parse(text: &str, objective: &Objective) -> Result<SeedList, String> {
        let text = text.trim();
        if text == "none" {
            return Ok(SeedList::none());
        }
        let mut seeds = Vec::new();
        for word in text.split(',').map(str::trim) {
            let seed = Seed::ALL.into_iter().find(|s| s.name() == word).ok_or_else(|| {
                format!("unknown member '{word}' (expected none or a comma-separated list of delaunay, greedy, mwt)")
            })?;
            if !seed.applies(objective) {
                return Err(format!("mwt needs an objective that weights mw, and '{objective}' does not"));
            }
            if !seeds.contains(&seed) {
                seeds.push(seed);
            }
        }
        Ok(SeedList(seeds))
    }

    pub fn seeds(&self) -> &[Seed] {
        &self.0
    }

    pub fn contains(&self, seed: Seed) -> bool {
        self.0.contains(&seed)
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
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
    let mut members = Vec::new();
    for &seed in list.seeds() {
        match seed {
            Seed::Delaunay => members.push((seed, delaunay(points))),
            Seed::Greedy => members.push((seed, greedy(points)?)),
            Seed::Mwt => {
                let r = mwt_with(points, &MwtOptions::default())?;
                if r.certified {
                    members.push((seed, r.triangulation));
                }
            }
        }
    }
    Ok(members)
}

#[cfg(test)]
mod tests {
    use super::*;
    use trivolve_geom::generate;

    fn objective(text: &str) -> Objective {
        Objective::parse(text).unwrap()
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
        assert!(e.starts_with("mwt needs an objective that weights mw") && !e.contains('\n'), "{e}");
        let e = SeedList::parse("delaunay,best", &objective("mw")).unwrap_err();
        assert!(e.contains("unknown member 'best'") && !e.contains('\n'), "{e}");
        assert!(SeedList::parse("", &objective("mw")).is_err());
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
