//! `trivolve bench pareto --quick`: the table of fronts against reference
//! fronts, checked for what cannot depend on timing (rows, columns, which
//! reference each size gets, ratios against a best known front that holds
//! the run's own front, extremes never better than a certified optimum).

use std::process::Command;

mod common;

use common::table_rows as rows;

/// "mean / worst" as two numbers, or None for "-".
fn gap_cell(cell: &str) -> Option<(f64, f64)> {
    if cell == "-" {
        return None;
    }
    let (mean, worst) = cell.split_once(" / ").unwrap_or_else(|| panic!("not a gap cell: '{cell}'"));
    Some((mean.parse().unwrap(), worst.parse().unwrap()))
}

const N: usize = 0;
const DATA_SET: usize = 1;
const CRITERIA: usize = 2;
const SELECTION: usize = 3;
const RUNS: usize = 4;
const HV_MEAN: usize = 8;
const HV_WORST: usize = 9;
const FRONT_SIZE: usize = 10;
const GAP_1: usize = 12;
const GAP_2: usize = 13;
const REFERENCE: usize = 14;
const BEATEN: usize = 15;
const COLUMNS: usize = 16;

#[test]
fn quick_pareto_bench_has_every_row_and_scores_against_the_right_reference() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sub").join("pareto.md");
    let run = Command::new(env!("CARGO_BIN_EXE_trivolve"))
        .args(["bench", "pareto", "--quick", "-o", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let stdout = String::from_utf8(run.stdout).unwrap();
    let written = std::fs::read_to_string(&out).unwrap();
    assert_eq!(written, stdout, "-o writes the table printed on stdout");
    let table = rows(&written);
    // 3 sizes x 3 pairs x 2 selections.
    assert_eq!(table.len(), 18, "{written}");
    let mut seen = Vec::new();
    for row in &table {
        assert_eq!(row.len(), COLUMNS, "{row:?}");
        let n: usize = row[N].parse().unwrap();
        assert!([12, 20, 40].contains(&n), "{row:?}");
        assert_eq!(row[DATA_SET], "uniform");
        assert!(["mw,mamis", "mw,mimas", "mw,msr"].contains(&row[CRITERIA].as_str()), "{row:?}");
        assert!(["crowding", "hypervolume"].contains(&row[SELECTION].as_str()), "{row:?}");
        seen.push((n, row[CRITERIA].clone(), row[SELECTION].clone()));
        assert_eq!(row[RUNS], if n == 40 { "2" } else { "1" }, "{row:?}");
        let (mean, worst): (f64, f64) = (row[HV_MEAN].parse().unwrap(), row[HV_WORST].parse().unwrap());
        assert!(worst > 0.0 && worst <= mean + 1e-12, "{row:?}");
        let exact = cfg!(feature = "exact") && n <= 20;
        let reference = &row[REFERENCE];
        assert_eq!(reference.starts_with("exact supported"), exact, "{row:?}");
        if !exact {
            // The best known front holds the run's own front: never beaten.
            assert_eq!(reference, "best known");
            assert!(mean <= 1.0 + 1e-9, "{row:?}");
        }
        assert!(row[FRONT_SIZE].parse::<f64>().unwrap() >= 1.0, "{row:?}");
        // mw's optimum is certified (the exact MWT) at every size; the
        // other criterion's only by the integer program.
        let (_, gap_mw) = gap_cell(&row[GAP_1]).unwrap_or_else(|| panic!("no mw optimum: {row:?}"));
        assert!(gap_mw >= 0.0, "{row:?}");
        match gap_cell(&row[GAP_2]) {
            Some((_, g)) => assert!(exact && g >= 0.0, "{row:?}"),
            None => assert!(!exact, "{row:?}"),
        }
        let (beaten, members) = row[BEATEN].split_once('/').unwrap();
        assert!(beaten.parse::<usize>().unwrap() <= members.parse::<usize>().unwrap(), "{row:?}");
    }
    seen.sort();
    seen.dedup();
    assert_eq!(seen.len(), 18, "every size, pair and selection once");
}

#[test]
fn an_unwritable_pareto_output_is_refused_before_the_work() {
    let dir = tempfile::tempdir().unwrap();
    let taken = dir.path().join("taken.md");
    std::fs::create_dir(&taken).unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_trivolve"))
        .args(["bench", "pareto", "--quick", "-o", taken.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("cannot write"));
    assert!(run.stdout.is_empty(), "no table when the output is refused");
}
