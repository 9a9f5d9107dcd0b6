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

/// Fails now, naming the path, when `path` cannot be written later (for
/// commands that work for minutes before they write). Creates missing parent
/// directories and, when `path` does not exist, an empty file; never
/// truncates an existing one.
pub fn check_writable(path: &Path) -> Result<(), CliError> {
    create_parent(path)?;
    std::fs::OpenOptions::new().append(true).create(true).open(path).map(drop).map_err(|e| cannot_write(path, e))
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
            write_file(path, &ele)
        }
        MeshOutput::Svg => write_file(path, &svg::render(t, svg)),
    }
}
