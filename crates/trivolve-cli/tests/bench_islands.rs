//! `trivolve bench islands`: a coordinator and its workers as child
//! processes on 127.0.0.1, the same job on 1 and 2 workers and locally,
//! checked for what cannot depend on timing (a row per run, the cluster's
//! result byte-identical to the local one, job epochs and traffic counted).

use std::process::Command;

mod common;

fn trivolve(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_trivolve")).args(args).output().unwrap()
}

#[test]
fn islands_bench_has_the_local_run_and_a_row_per_worker_count() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("islands.md");
    let run = trivolve(&["bench", "islands", "--quick", "--islands", "3", "-o", out.to_str().unwrap()]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let written = std::fs::read_to_string(&out).unwrap();
    assert_eq!(written, String::from_utf8(run.stdout).unwrap(), "-o writes the table printed on stdout");
    let rows = common::table_rows(&written);
    assert_eq!(rows.len(), 3, "{written}");
    assert_eq!(rows[0][0], "local, 1 thread");
    assert_eq!(rows[0][2], "1.00", "the local run is its own reference: {written}");
    for (row, name) in rows[1..].iter().zip(["1 worker(s)", "2 worker(s)"]) {
        assert_eq!(row.len(), 10, "{row:?}");
        assert_eq!(row[0], name);
        let number = |k: usize| -> f64 { row[k].parse().unwrap_or_else(|_| panic!("column {k}: {row:?}")) };
        assert!(number(5) >= 1.0, "job epochs: {row:?}");
        // Received bytes include the checkpoints; the total is sent + received.
        assert!(number(8) <= number(7), "{row:?}");
        assert!(number(9) > 0.0 && (number(9) - number(6) - number(7)).abs() <= 1.0, "{row:?}");
    }
    assert!(written.contains("byte-identical"), "{written}");
}

#[test]
fn islands_bench_refuses_zero_workers_and_too_few_points() {
    let run = trivolve(&["bench", "islands", "--workers", "1,0"]);
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("every count must be at least 1"));
    let run = trivolve(&["bench", "islands", "-n", "2"]);
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("2 points cannot be triangulated"));
}
