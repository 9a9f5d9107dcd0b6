//! Writing results to files named by the user, or to stdout, in the format
//! the file's extension names.

use std::io::Write;
use std::path::Path;

use trivolve_geom::formats::{self, MeshFormat};
use trivolve_geom::svg::{self, SvgOptions};
use trivolve_geom::Triangulation;

use crate::CliError;

/// Writes `contents` to `path` (creating missing parent directories, so
/// `-o out/best.json` works in a fresh checkout), naming the path in the error.
pub fn write_file(path: &Path, contents: &str) -> Result<(), CliError> {
    create_parent(path)?;
    std::fs::write(path, contents).map_err(|e| cannot_write(path, e))
}

fn cannot_write(path: &Path, e: std::io::Error) -> CliError {
    CliError::input(format!("{}: cannot write: {e}", path.display()))
}

/// Creates the missing parent directories of `path`.
fn create_parent(path: &Path) -> Result<(), CliError> {
    match path.parent().filter(|p| !p.as_os_str().is_empty() && !p.exists()) {
        Some(parent) => std::fs::create_dir_all(parent).map_err(|e| cannot_write(path, e)),
        None => Ok(()),
    }
}

/// What a file named on the command line will hold; it decides the
/// extensions the name may have.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// A mesh in the format its extension names (see [`MeshOutput`]).
    Mesh,
    /// An SVG picture (`--svg`, `--plot`, `render -o`).
    Svg,
    /// A JSON document (`--report`).
    Json,
    /// Markdown tables (`bench ... -o`).
    Markdown,
    /// A point set as text, one "x y" per line (`generate -o`).
    PointsText,
}

/// Extensions that name a format other than text points: `read_points`
/// would read a `.json`, `.geojson` or `.node` as GeoJSON or Triangle, and
/// the others are meshes or pictures.
const NOT_TEXT_POINTS: [&str; 6] = ["json", "geojson", "node", "off", "ele", "svg"];

impl FileKind {
    /// Why `path` cannot hold this kind of file, if it cannot (`flag` names the option).
    fn refuse_name(self, path: &Path, flag: &str) -> Option<String> {
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
        let has = |wanted: &[&str]| ext.as_deref().is_some_and(|e| wanted.contains(&e));
        match self {
            FileKind::Mesh => MeshOutput::for_path(path)
                .err()
                .map(|_| format!("unknown output format for {flag} (expected .json, .off, .ele, .geojson or .svg)")),
            FileKind::Svg => (!has(&["svg"])).then(|| format!("{flag} writes an SVG picture (expected a .svg name)")),
            FileKind::Json => (!has(&["json"])).then(|| format!("{flag} writes JSON (expected a .json name)")),
            FileKind::Markdown => {
                (!has(&["md", "markdown"])).then(|| format!("{flag} writes Markdown (expected a .md name)"))
            }
            FileKind::PointsText => has(&NOT_TEXT_POINTS).then(|| {
                format!(
                    "{flag} writes text points (\"x y\" lines) and .{} names another format \
                     (expected e.g. .txt; not .json, .geojson, .node, .off, .ele or .svg)",
                    ext.as_deref().unwrap_or_default()
                )
            }),
        }
    }
}

/// Every file a command will write, checked at once before any work starts
/// (before the inputs are even read), so that a typo in a name costs nothing:
/// each name must have an extension its kind accepts, no two outputs may name
/// the same file, and each must be writable. Checking creates nothing:
/// missing parent directories are created only when the file is written.
#[derive(Debug, Default)]
pub struct OutputPlan<'a> {
    files: Vec<(&'static str, &'a Path, FileKind)>,
}

impl<'a> OutputPlan<'a> {
    pub fn new() -> Self {
        OutputPlan::default()
    }

    /// Adds the file `flag` names, if the user gave one.
    pub fn file(mut self, flag: &'static str, path: Option<&'a Path>, kind: FileKind) -> Self {
        if let Some(path) = path {
            self.files.push((flag, path, kind));
        }
        self
    }

    /// The first problem, as "PATH: reason" (exit code 2).
    pub fn check(&self) -> Result<(), CliError> {
        for (i, &(flag, path, kind)) in self.files.iter().enumerate() {
            if let Some(reason) = kind.refuse_name(path, flag) {
                return Err(CliError::input(format!("{}: {reason}", path.display())));
            }
            if let Some(&(other, _, _)) = self.files[..i].iter().find(|(_, p, _)| *p == path) {
                return Err(CliError::input(format!("{}: named by both {other} and {flag}", path.display())));
            }
        }
        for &(_, path, kind) in &self.files {
            check_writable(path)?;
            if kind == FileKind::Mesh && MeshOutput::for_path(path)? == MeshOutput::Data(MeshFormat::NodeEle) {
                // An .ele mesh also writes its .node beside it.
                check_writable(&path.with_extension("node"))?;
            }
        }
        Ok(())
    }
}

/// Fails now, naming the path, when `path` could not be written later;
/// creates and changes nothing. An existing file must open for writing; a
/// new one needs its nearest existing ancestor to be a writable directory
/// (tried with a probe file, removed at once: permission bits do not tell
/// about read-only file systems or, for root, anything at all).
fn check_writable(path: &Path) -> Result<(), CliError> {
    let fail = |reason: String| CliError::input(format!("{}: cannot write: {reason}", path.display()));
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => return Err(fail("it is a directory".into())),
        Ok(_) => {
            return std::fs::OpenOptions::new().write(true).open(path).map(drop).map_err(|e| fail(e.to_string()));
        }
        Err(e) if !absent(&e) => return Err(fail(e.to_string())),
        Err(_) => {}
    }
    let mut dir = path.parent();
    while let Some(d) = dir {
        let d = if d.as_os_str().is_empty() { Path::new(".") } else { d };
        match std::fs::metadata(d) {
            Ok(m) if m.is_dir() => return probe_directory(d).map_err(|e| fail(format!("{}: {e}", d.display()))),
            Ok(_) => return Err(fail(format!("{} is not a directory", d.display()))),
            Err(e) if !absent(&e) => return Err(fail(format!("{}: {e}", d.display()))),
            Err(_) => dir = d.parent(),
        }
    }
    Ok(())
}

/// The path does not exist (perhaps because an ancestor is a file: the
/// walk up then finds and names that file).
fn absent(e: &std::io::Error) -> bool {
    matches!(e.kind(), std::io::ErrorKind::NotFound | std::io::ErrorKind::NotADirectory)
}

/// Creates and removes a uniquely named file in `dir`.
fn probe_directory(dir: &Path) -> std::io::Result<()> {
    for attempt in 0..100u32 {
        let probe = dir.join(format!(".trivolve-write-check-{}-{attempt}", std::process::id()));
        match std::fs::OpenOptions::new().write(true).create_new(true).open(&probe) {
            Ok(file) => {
                drop(file);
                return std::fs::remove_file(&probe);
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// Writes `contents` to `path` when given, else to stdout.
pub fn write_or_stdout(path: Option<&Path>, contents: &str) -> Result<(), CliError> {
    match path {
        Some(p) => write_file(p, contents),
        None => {
            let mut out = std::io::stdout().lock();
            match out.write_all(contents.as_bytes()).and_then(|()| out.flush()) {
                Ok(()) => Ok(()),
                // A closed pipe (`trivolve generate | head`) is not an error worth a message.
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
                Err(e) => Err(CliError::input(format!("stdout: cannot write: {e}"))),
            }
        }
    }
}

/// "1 triangle", "2 triangles": a count and a regular noun, for messages.
pub fn count(n: impl Into<u64>, noun: &str) -> String {
    match n.into() {
        1 => format!("1 {noun}"),
        n => format!("{n} {noun}s"),
    }
}

/// The mesh outputs `-o` understands, chosen by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshOutput {
    Data(MeshFormat),
    Svg,
}

impl MeshOutput {
    pub fn for_path(path: &Path) -> Result<Self, CliError> {
        let name = path.to_string_lossy();
        if let Some(f) = MeshFormat::from_path_extension(&name) {
            return Ok(MeshOutput::Data(f));
        }
        if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("svg")) {
            return Ok(MeshOutput::Svg);
        }
        Err(CliError::input(format!(
            "{}: unknown output format (expected .json, .off, .ele, .geojson or .svg)",
            path.display()
        )))
    }
}

/// Writes `t` to `path` in the format its extension names; `.ele` also
/// writes the `.node` beside it. `extra` goes into a JSON mesh, `svg` is used
/// for a picture.
pub fn write_mesh(
    path: &Path,
    t: &Triangulation,
    extra: serde_json::Map<String, serde_json::Value>,
    svg: &SvgOptions<'_>,
) -> Result<(), CliError> {
    match MeshOutput::for_path(path)? {
        MeshOutput::Data(MeshFormat::Json) => write_file(path, &formats::mesh_json(t, extra)),
        MeshOutput::Data(MeshFormat::Off) => write_file(path, &formats::write_off(t)),
        MeshOutput::Data(MeshFormat::GeoJson) => write_file(path, &formats::write_geojson_mesh(t)),
        MeshOutput::Data(MeshFormat::NodeEle) => {
            let (node, ele) = formats::write_node_ele(t);
            write_file(&path.with_extension("node"), &node)?;
            if t.domain().is_some() {
                // As Triangle does for a domain: its segments and holes, the
                // edges (marked constrained) and the neighbours.
                write_file(&path.with_extension("poly"), &formats::write_poly(t))?;
                write_file(&path.with_extension("edge"), &formats::write_edge(t))?;
                write_file(&path.with_extension("neigh"), &formats::write_neigh(t))?;
            }
            write_file(path, &ele)
        }
        MeshOutput::Svg => write_file(path, &svg::render(t, svg)),
    }
}
