//! `trivolve bench scale`: one row per size, each measured in a child
//! process, checked for what cannot depend on timing (sizes, the members the
//! defaults choose, generations, a peak memory that is there and positive).

use std::process::Command;

mod common;

fn trivolve(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_trivolve")).args(args).output().unwrap()
}

#[test]
fn scale_bench_has_a_row_per_size_with_the_defaults_population() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("scale.md");
    let run = trivolve(&["bench", "scale", "--sizes", "60,120", "--generations", "2", "-o", out.to_str().unwrap()]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let written = std::fs::read_to_string(&out).unwrap();
    assert_eq!(written, String::from_utf8(run.stdout).unwrap(), "-o writes the table printed on stdout");
    let rows = common::table_rows(&written);
    assert_eq!(rows.len(), 2, "{written}");
    for (row, n) in rows.iter().zip(["60", "120"]) {
        assert_eq!(row.len(), 10, "{row:?}");
        assert_eq!(row[0], n);
        // `optimize`'s rule: the input's numbering below 10,000 points.
        assert_eq!(row[1], "input", "{row:?}");
        // The default preset's population (no scaling at these sizes), 2 generations.
        assert_eq!(row[2], "50", "{row:?}");
        assert_eq!(row[5], "2", "{row:?}");
        if cfg!(target_os = "linux") {
            let per: f64 = row[9].parse().unwrap_or_else(|_| panic!("bytes per point per member: {row:?}"));
            assert!(per > 0.0, "{row:?}");
        }
    }
    assert!(written.contains("grows as N^"), "{written}");
    // Forced, the numbering is the one asked for.
    let run = trivolve(&["bench", "scale", "--sizes", "60", "--generations", "1", "--vertex-order", "hilbert"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let rows = common::table_rows(&String::from_utf8(run.stdout).unwrap());
    assert_eq!(rows[0][1], "hilbert", "{rows:?}");
}

#[test]
fn scale_bench_refuses_bad_sizes_and_generations() {
    let run = trivolve(&["bench", "scale", "--sizes", "2"]);
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("2 points cannot be triangulated"));
    let run = trivolve(&["bench", "scale", "--generations", "0"]);
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("--generations must be at least 1"));
}
