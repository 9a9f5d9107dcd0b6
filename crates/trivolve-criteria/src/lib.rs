//! `trivolve-criteria`: every triangulation criterion of Kolingerová & Ferko,
//! "Multicriteria-optimized triangulations" (sections 4 and 5, Tables 1–3 and
//! the introduction), edge weights and regions, and the objectives the
//! optimizer minimizes.
//!
//! What goes in is a [`Triangulation`](trivolve_geom::Triangulation); what
//! comes out is numbers: a criterion's value ([`Criterion::evaluate`],
//! [`evaluate_all`]), a term's value ([`Term::evaluate`]), an objective's cost
//! ([`Evaluator::cost`]), and the change of that cost under a flip
//! ([`IncrementalCost::delta_for_flip`]).
//!
//! **Architecture invariant.** This crate does no I/O and knows nothing of
//! files, terminals, tokio or gRPC; it never changes a triangulation except
//! through [`IncrementalCost::flip`]. Geometric *decisions* (region membership)
//! are exact for the computed representative point; *measures* are floats,
//! never NaN or infinite (see [`measure`]).
//!
//! # Modules
//!
//! - [`measure`]: the per-triangle and per-edge floats (lengths, angles in
//!   degrees, circumradius, heights, aspect ratio, eccentricity), one place.
//! - `criterion`: [`Criterion`] and its metadata: code, name, [`Direction`],
//!   [`Unit`], [`Kind`] (the table is on [`Criterion`], terrain criteria included).
//! - `weights`: direction preferences [`EdgeWeight`] and [`Region`]s.
//! - `objective`: [`Objective`] (whose documentation holds the exact cost
//!   contract), [`Term`], [`Combine`], [`Normalize`].
//! - `parse`: the text grammar below and its [`ParseError`]s.
//! - `eval`: [`Evaluator`], the one-pass full evaluation.
//! - `incremental`: [`IncrementalCost`], O(1) / O(log n) cost changes under flips.
//!
//! # Objective expressions
//!
//! ```text
//! objective := ( sum | product ) [ ';' option { ',' option } ]
//! sum       := item { '+' item }              item := [ weight '*' ] term
//! product   := term '*' term { '*' term }     (no weights in a product)
//! term      := code [ '[' dir { ',' dir } ']' ] [ '{' region { '&' region } '}' ]
//! dir       := 'dir' '=' a '..' b ':' factor  (edges whose direction, degrees in
//!                                              [0, 180), lies in [a, b] get s_i *= factor)
//! region    := ('x' | 'y') ('<' | '<=' | '>' | '>=') number
//!            | 'box' '(' x0 ',' y0 ',' x1 ',' y1 ')'          (closed)
//!            | 'poly' '(' '(' x ',' y ')' { ',' '(' x ',' y ')' } ')'   (closed, even-odd)
//! option    := 'normalize' '=' ('none' | 'reference')
//! ```
//!
//! `code` is one of the criterion codes (`mw`, `mine`, `maxe`, `mamia`,
//! `mimaa`, `mamis`, `mimas`, `mamir`, `mimar`, `msr`, `minheight`,
//! `maxaspect`, `maxecc`, `maxweight`, `maxmaxanglesum`, `minminanglesum`),
//! or, for points with heights, a terrain code (`abn`, `maxabn`, `jnd`,
//! `area3d`; see [`Criterion`]).
//! Whitespace is free. A region restricts a term to the edges whose midpoint,
//! or the triangles whose centroid, lies in every listed region. A single
//! criterion (`mw`) is a sum of one term. Weights are `>= 0` (there is no
//! subtraction: a max-criterion already enters a sum with a minus sign) and
//! need not sum to 1 ([`Objective`] says what that changes).
//!
//! # The paper's figures (section 5) as objectives
//!
//! | Fig. | objective | what the paper optimized |
//! |---|---|---|
//! | 7 | `mw` | min weight (20 points) |
//! | 8 | `mamia` | the Delaunay triangulation, i.e. maxmin angle (its global optimum; `trivolve` also computes it directly) |
//! | 9 | `maxweight` | max weight, "as bad as possible" |
//! | 10 | `mamis` | maxmin angle sum |
//! | 11 | `mimas` | minmax angle sum |
//! | 12 | `msr` | min sum of circumradii |
//! | 13 | `0.6*mw + 0.4*mamis` | weighted sum |
//! | 14 | `0.5*mw + 0.5*msr` | weighted sum |
//! | 15 | `0.33*maxweight + 0.33*maxmaxanglesum + 0.33*minminanglesum` | the "unsuitable" criteria |
//! | 16 | `0.33*mw + 0.33*mimas + 0.33*mamis` | weighted sum (also the paper's benchmark objective) |
//! | 17 | `mw*mimas*mamis` | product (eval_2): `mw * mimas / mamis` |
//! | 18 | `mw` | 39 points on a circle and one near the centre |
//! | 19 | `mw[dir=30..50:0.1]` | min weight, edges at 30–50 degrees to +x favoured (`s_i = 0.1`) |
//! | 20 | `mw{x>=0} + maxweight{x<0}` | right half min weight, left half max weight |
//! | 25 | `0.25*mw + 0.25*mimas + 0.25*mamis + 0.25*msr` | weighted sum, uniform random points |
//!
//! The paper calls its section-5 evaluation "maximized" while its Fig. 16
//! combines min-criteria; trivolve's contract is unambiguous: the cost is
//! minimized, and max-criteria enter with a minus sign (sum) or in the
//! denominator (product). Every expression above parses:
//!
//! ```
//! for text in [
//!     "mw", "mamia", "maxweight", "mamis", "mimas", "msr", "0.6*mw + 0.4*mamis", "0.5*mw + 0.5*msr",
//!     "0.33*maxweight + 0.33*maxmaxanglesum + 0.33*minminanglesum", "0.33*mw + 0.33*mimas + 0.33*mamis",
//!     "mw*mimas*mamis", "mw[dir=30..50:0.1]", "mw{x>=0} + maxweight{x<0}",
//!     "0.25*mw + 0.25*mimas + 0.25*mamis + 0.25*msr",
//! ] {
//!     let o = trivolve_criteria::Objective::parse(text).unwrap();
//!     assert_eq!(o.to_string(), text);
//! }
//! ```
//!
//! # Example
//!
//! ```
//! use trivolve_criteria::{evaluate_all, Criterion, Objective};
//! use trivolve_geom::{delaunay, generate, PointSet};
//!
//! let set = PointSet::new(generate::uniform(100, 7)).unwrap().points;
//! let tri = delaunay(&set);
//! let objective = Objective::parse("0.6*mw + 0.4*mamis").unwrap();
//! let eval = objective.normalized_against(&tri);
//! let cost = eval.cost(&tri);
//! let values = evaluate_all(&tri);
//! let mw = values.iter().find(|(c, _)| *c == Criterion::Mw).unwrap().1;
//! let mamis = values.iter().find(|(c, _)| *c == Criterion::Mamis).unwrap().1;
//! assert!((cost - (0.6 * mw - 0.4 * mamis)).abs() < 1e-9 * cost.abs());
//! ```

mod criterion;
mod eval;
mod incremental;
pub mod measure;
mod objective;
mod parse;
mod weights;

pub use criterion::{evaluate_all, valid_criteria, Criterion, Direction, Extreme, Kind, Unit, UnknownCriterion};
pub use eval::Evaluator;
pub use incremental::IncrementalCost;
pub use measure::{TriangleMeasures, MEASURE_CAP};
pub use objective::{Combine, Normalize, Objective, ObjectiveError, ObjectiveSpec, Term};
pub use parse::{ParseError, ParseErrorKind};
pub use weights::{Axis, Cmp, EdgeWeight, Region};
