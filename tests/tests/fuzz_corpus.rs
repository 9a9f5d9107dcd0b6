//! Replays every committed fuzz corpus file (`fuzz/corpus/<target>/`)
//! through the fuzz targets' own entry functions, so `cargo test` re-checks
//! the corpus on stable without libFuzzer: a crash the fuzzer once found and
//! that was fixed stays fixed. The entry functions are compiled from
//! `fuzz/src/lib.rs` itself, not copied.

#[path = "../../fuzz/src/lib.rs"]
#[allow(dead_code)]
mod entry;

use std::path::Path;

fn replay(target: &str, run: fn(&[u8])) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus").join(target);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "{}: an empty corpus", dir.display());
    for f in &files {
        let data = std::fs::read(f).unwrap();
        if let Err(panic) = std::panic::catch_unwind(|| run(&data)) {
            std::panic::resume_unwind(Box::new(format!("{}: {:?}", f.display(), panic.downcast_ref::<String>())));
        }
    }
}

#[test]
fn point_text_corpus_replays() {
    replay("points_text", entry::points_text);
}

#[test]
fn point_node_corpus_replays() {
    replay("points_node", entry::points_node);
}

#[test]
fn point_geojson_corpus_replays() {
    replay("points_geojson", entry::points_geojson);
}

#[test]
fn mesh_json_corpus_replays() {
    replay("mesh_json", entry::mesh_json);
}

#[test]
fn objective_corpus_replays() {
    replay("objective", entry::objective);
}

#[test]
fn job_spec_corpus_replays() {
    replay("job_spec", entry::job_spec);
}
