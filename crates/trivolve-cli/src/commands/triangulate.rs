//! `trivolve triangulate`: a point file in, a mesh out (Delaunay, or the
//! paper's random-order insertion). A domain (a `.poly` with segments and
//! holes, GeoJSON polygons with holes and line breaklines) gets its
//! constrained Delaunay triangulation; heights (`x y z`, `.node` attributes,
//! GeoJSON altitudes) are carried to the mesh.

use std::path::PathBuf;
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use trivolve_geom::formats;
use trivolve_geom::svg::SvgOptions;
use trivolve_geom::{delaunay, random_insertion, DuplicatePolicy, FlipPolicy};

use crate::{input, output, CliError};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Point file: text ("x y" or "x y z" per line), Triangle .node or .poly
    /// (segments, holes), or GeoJSON (points, polygons with holes, lines).
    #[arg(value_name = "POINTS")]
    points: PathBuf,
    /// Triangulation method.
    #[arg(long, value_enum, default_value_t = Method::Delaunay)]
    method: Method,
    /// Seed of random insertion (the same seed gives the same mesh).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Local flips after each insertion (random insertion only; default none).
    #[arg(long, value_enum)]
    flips: Option<Flips>,
    /// Refuse duplicate points (exit 2) instead of merging them.
    #[arg(long)]
    strict: bool,
    /// Output file; the extension picks the format: .json, .off, .ele (and the
    /// .node beside it), .geojson, or .svg (a picture). Default: JSON mesh on stdout.
    #[arg(short = 'o', long, value_name = "MESH")]
    output: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Method {
    /// The Delaunay triangulation (exact in-circle tests).
    Delaunay,
    /// Random-order incremental insertion into a random hull triangulation.
    RandomInsertion,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Flips {
    None,
    Delaunay,
}

impl From<Flips> for FlipPolicy {
    fn from(f: Flips) -> Self {
        match f {
            Flips::None => FlipPolicy::None,
            Flips::Delaunay => FlipPolicy::Delaunay,
        }
    }
}

pub fn run(args: Args) -> Result<(), CliError> {
    // The outputs first, then the flags, then the input: a typo costs nothing.
    output::OutputPlan::new().file("-o", args.output.as_deref(), output::FileKind::Mesh).check()?;
    if args.method == Method::Delaunay && args.flips.is_some() {
        return Err(CliError::input("--flips applies to --method random-insertion only"));
    }
    let read = input::read_domain(&args.points)?;
    let policy = if args.strict { DuplicatePolicy::Refuse } else { DuplicatePolicy::Merge };
    let set = input::domain_point_set(&read, policy)?;
    for warning in input::duplicate_warnings(&read.file, &set.duplicates, input::DUPLICATES_NAMED) {
        eprintln!("{warning}");
    }
    let constrained = !read.domain.is_plain();
    if constrained && args.method == Method::RandomInsertion {
        return Err(CliError::input(format!(
            "{}: the input has segments or holes; --method random-insertion does not respect them yet \
             (use the default, the constrained Delaunay triangulation)",
            args.points.display()
        )));
    }

    let started = Instant::now();
    let mut extra = serde_json::Map::new();
    let t = match args.method {
        Method::Delaunay if constrained => {
            extra.insert("method".into(), "constrained-delaunay".into());
            input::triangulate_domain(&read, &set)?
        }
        Method::Delaunay => {
            extra.insert("method".into(), "delaunay".into());
            delaunay(&set.points)
        }
        Method::RandomInsertion => {
            let flips = args.flips.unwrap_or(Flips::None);
            extra.insert("method".into(), "random-insertion".into());
            extra.insert("seed".into(), args.seed.into());
            extra.insert("flips".into(), if flips == Flips::Delaunay { "delaunay" } else { "none" }.into());
            let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
            random_insertion(&set.points, &mut rng, flips.into())
        }
    };
    let elapsed = started.elapsed();

    match &args.output {
        Some(path) => output::write_mesh(path, &t, extra, &SvgOptions::default())?,
        None => output::write_or_stdout(None, &formats::mesh_json(&t, extra))?,
    }
    let merged = match set.duplicates.len() {
        0 => String::new(),
        k => format!(" ({} merged)", output::count(k as u64, "duplicate")),
    };
    let edges = match t.domain() {
        Some(d) => format!(
            "{}, {}, {}",
            output::count(t.hull_edge_count() as u64, "boundary edge"),
            output::count(d.segments().len() as u64, "constrained segment"),
            output::count(d.holes().len() as u64, "hole")
        ),
        None => output::count(t.hull_edge_count() as u64, "hull edge"),
    };
    eprintln!(
        "{}: {}{merged}, {}, {edges}, {} in {:.1} ms",
        args.points.display(),
        output::count(t.points().len() as u64, "point"),
        output::count(t.num_triangles() as u64, "triangle"),
        match args.method {
            Method::Delaunay if constrained => "constrained delaunay",
            Method::Delaunay => "delaunay",
            Method::RandomInsertion => "random insertion",
        },
        elapsed.as_secs_f64() * 1e3
    );
    Ok(())
}
