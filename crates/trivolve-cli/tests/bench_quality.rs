//! `trivolve bench quality --quick`: the scoreboard's tables, checked for
//! what cannot depend on timing (rows, signs of gaps, exact references).

use std::process::Command;

/// The rows of the Markdown table under the heading that starts with `heading`.
fn table(md: &str, heading: &str) -> Vec<Vec<String>> {
    let start = md.find(&format!("## {heading}")).unwrap_or_else(|| panic!("no section '{heading}' in:\n{md}"));
    let section = &md[start..];
    let section = &section[..section[3..].find("\n## ").map_or(section.len(), |i| i + 3)];
    section
        .lines()
        .filter(|l| l.starts_with('|'))
        .skip(2) // header and alignment
        .map(|l| l.trim_matches('|').split('|').map(|c| c.trim().to_string()).collect())
        .collect()
}

/// "mean / worst" as two numbers.
fn gap_cell(cell: &str) -> (f64, f64) {
    let (mean, worst) = cell.split_once(" / ").unwrap_or_else(|| panic!("not a gap cell: '{cell}'"));
    (mean.parse().unwrap(), worst.parse().unwrap())
}

/// "hits/runs" as two numbers.
fn hits_cell(cell: &str) -> (usize, usize) {
    let (hits, runs) = cell.split_once('/').unwrap_or_else(|| panic!("not a hits cell: '{cell}'"));
    (hits.parse().unwrap(), runs.parse().unwrap())
}

fn assert_gap_not_negative(cell: &str) {
    let (mean, worst) = gap_cell(cell);
    assert!(mean >= 0.0 && worst >= mean, "gap cell '{cell}'");
}

#[test]
fn quick_scoreboard_has_every_row_and_no_gap_below_an_exact_optimum() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sub").join("quality.md");
    let run = Command::new(env!("CARGO_BIN_EXE_trivolve"))
        .args(["bench", "quality", "--quick", "-o", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let stdout = String::from_utf8(run.stdout).unwrap();
    let written = std::fs::read_to_string(&out).unwrap();
    assert_eq!(written, stdout, "-o writes the tables printed on stdout");
    let distributions = ["uniform", "gaussian", "circle", "grid", "clusters"];

    // | N | points | distribution | B | MWT certified | MWT s | greedy | Delaunay | paper | hits | gens | s | default | hits | gens | s |
    let mw = table(&written, "`mw`");
    assert_eq!(mw.len(), distributions.len());
    for (row, d) in mw.iter().zip(distributions) {
        assert_eq!(row.len(), 16, "{row:?}");
        assert_eq!((row[0].as_str(), row[2].as_str()), ("20", d));
        for c in [6, 7, 8, 12] {
            assert_gap_not_negative(&row[c]);
        }
        let (_, sets) = hits_cell(&row[4]);
        assert_eq!(sets, 1);
        // The defaults keep a Delaunay-seeded elite: never worse than Delaunay.
        assert!(gap_cell(&row[12]).1 <= gap_cell(&row[7]).1 + 1e-9, "{row:?}");
    }

    // | N | points | distribution | B | greedy | Delaunay | paper | hits | gens | s | default | hits | gens | s |
    let mamia = table(&written, "`mamia`");
    assert_eq!(mamia.len(), distributions.len());
    for (row, d) in mamia.iter().zip(distributions) {
        assert_eq!(row.len(), 14, "{row:?}");
        assert_eq!(row[2], d);
        for c in [4, 5, 6, 10] {
            assert_gap_not_negative(&row[c]);
        }
        assert_eq!(row[5], "0.000 / 0.000", "Delaunay is the mamia optimum: {row:?}");
        assert_eq!(row[10], "0.000 / 0.000", "the defaults start from Delaunay: {row:?}");
        assert_eq!(hits_cell(&row[11]), (1, 1));
    }

    // | N | criterion | paper | hits | gens | s | default | hits | gens | s |
    let small = table(&written, "N <= 12");
    assert_eq!(small.len(), 16, "one row per criterion");
    for row in &small {
        assert_eq!(row.len(), 10, "{row:?}");
        assert_gap_not_negative(&row[2]);
        assert_gap_not_negative(&row[6]);
    }
    assert!(small.iter().any(|r| r[1] == "mw") && small.iter().any(|r| r[1] == "mamia"));

    let summary = table(&written, "Summary");
    assert_eq!(summary.len(), 6);
}

#[test]
fn an_unwritable_output_is_refused_before_the_work() {
    let dir = tempfile::tempdir().unwrap();
    // A directory cannot be opened as a file.
    let taken = dir.path().join("taken.md");
    std::fs::create_dir(&taken).unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_trivolve"))
        .args(["bench", "quality", "--quick", "-o", taken.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("cannot write"), "{stderr}");
    assert!(run.stdout.is_empty(), "no table when the output is refused");
}
