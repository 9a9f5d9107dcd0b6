//! `trivolve bench quality --quick`: the scoreboard's tables and curves,
//! checked for what cannot depend on timing (rows, signs of gaps, exact
//! references, methods that start from Delaunay never worse than it).

use std::process::Command;

mod common;

/// The rows of the Markdown table under the heading that starts with `heading`.
fn table(md: &str, heading: &str) -> Vec<Vec<String>> {
    let start = md.find(&format!("## {heading}")).unwrap_or_else(|| panic!("no section '{heading}' in:\n{md}"));
    let section = &md[start..];
    let section = &section[..section[3..].find("\n## ").map_or(section.len(), |i| i + 3)];
    common::table_rows(section)
}

/// "mean ± sd / worst" as three numbers.
fn gap_cell(cell: &str) -> (f64, f64, f64) {
    let (mean, rest) = cell.split_once(" ± ").unwrap_or_else(|| panic!("not a gap cell: '{cell}'"));
    let (sd, worst) = rest.split_once(" / ").unwrap_or_else(|| panic!("not a gap cell: '{cell}'"));
    (mean.parse().unwrap(), sd.parse().unwrap(), worst.parse().unwrap())
}

/// "hits/runs" as two numbers.
fn hits_cell(cell: &str) -> (usize, usize) {
    let (hits, runs) = cell.split_once('/').unwrap_or_else(|| panic!("not a hits cell: '{cell}'"));
    (hits.parse().unwrap(), runs.parse().unwrap())
}

fn assert_gap_not_negative(cell: &str) {
    let (mean, sd, worst) = gap_cell(cell);
    assert!(mean >= 0.0 && sd >= 0.0 && worst >= mean, "gap cell '{cell}'");
}

/// The gap cells of the methods, after `lead` naming columns:
/// Delaunay, greedy, hill-climb (+ hits, s), anneal (+ hits, s), paper (+ hits, gens, s), default (+ hits, gens, s).
const METHOD_COLUMNS: usize = 16;
const DELAUNAY: usize = 0;
const HILL_CLIMB: usize = 2;
const ANNEAL: usize = 5;
const DEFAULT: usize = 12;
const GAP_COLUMNS: [usize; 6] = [0, 1, 2, 5, 8, 12];
const DEFAULT_HITS: usize = 13;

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

    // | N | points | distribution | B | MWT certified | MWT s | methods...
    let mw = table(&written, "`mw`");
    assert_eq!(mw.len(), distributions.len());
    for (row, d) in mw.iter().zip(distributions) {
        assert_eq!(row.len(), 6 + METHOD_COLUMNS, "{row:?}");
        assert_eq!((row[0].as_str(), row[2].as_str()), ("20", d));
        for c in GAP_COLUMNS {
            assert_gap_not_negative(&row[6 + c]);
        }
        let (_, sets) = hits_cell(&row[4]);
        assert_eq!(sets, 1);
        // Hill-climbing and annealing start from Delaunay and the defaults keep a Delaunay-seeded elite: never worse.
        for c in [HILL_CLIMB, ANNEAL, DEFAULT] {
            assert!(gap_cell(&row[6 + c]).2 <= gap_cell(&row[6 + DELAUNAY]).2 + 1e-9, "{row:?}");
        }
    }

    // | N | points | distribution | B | methods...
    let mamia = table(&written, "`mamia`");
    assert_eq!(mamia.len(), distributions.len());
    for (row, d) in mamia.iter().zip(distributions) {
        assert_eq!(row.len(), 4 + METHOD_COLUMNS, "{row:?}");
        assert_eq!(row[2], d);
        for c in GAP_COLUMNS {
            assert_gap_not_negative(&row[4 + c]);
        }
        assert_eq!(row[4 + DELAUNAY], "0.000 ± 0.000 / 0.000", "Delaunay is the mamia optimum: {row:?}");
        assert_eq!(row[4 + ANNEAL], "0.000 ± 0.000 / 0.000", "anneal starts from Delaunay: {row:?}");
        assert_eq!(row[4 + HILL_CLIMB], "0.000 ± 0.000 / 0.000", "hill-climb starts from Delaunay: {row:?}");
        assert_eq!(row[4 + DEFAULT], "0.000 ± 0.000 / 0.000", "the defaults start from Delaunay: {row:?}");
        assert_eq!(hits_cell(&row[4 + DEFAULT_HITS]), (1, 1));
    }

    // The extreme criteria: gaps to their exact polynomial algorithms, which
    // certify every set (columns 4 and 5: sets certified and time).
    for criterion in ["mimaa", "maxe", "minheight"] {
        let rows = table(&written, &format!("`{criterion}`"));
        assert_eq!(rows.len(), distributions.len(), "{criterion}");
        for row in &rows {
            assert_eq!(row.len(), 6 + METHOD_COLUMNS, "{row:?}");
            assert_eq!(row[4], "1/1", "{criterion}: the exact algorithm certifies: {row:?}");
            for c in GAP_COLUMNS {
                assert_gap_not_negative(&row[6 + c]);
            }
            for c in [HILL_CLIMB, ANNEAL, DEFAULT] {
                assert!(gap_cell(&row[6 + c]).2 <= gap_cell(&row[6 + DELAUNAY]).2 + 1e-9, "{row:?}");
            }
        }
    }

    // The figures: gaps to the integer program's certified optimum where a
    // build with the feature `exact` has one (columns 4 and 5: sets certified
    // and time, "-" without the feature), else to the best of all methods, so
    // some method is 0 on every such row.
    for fig in ["13", "14", "16", "25"] {
        let rows = table(&written, &format!("Figure {fig} "));
        assert_eq!(rows.len(), distributions.len(), "figure {fig}");
        for row in &rows {
            assert_eq!(row.len(), 6 + METHOD_COLUMNS, "{row:?}");
            let certified = row[4] != "-" && !row[4].starts_with("0/");
            assert_eq!(row[4] == "-", !cfg!(feature = "exact"), "{row:?}");
            for c in GAP_COLUMNS {
                assert_gap_not_negative(&row[6 + c]);
            }
            if !certified {
                assert!(GAP_COLUMNS.iter().any(|&c| gap_cell(&row[6 + c]).2 == 0.0), "figure {fig}: {row:?}");
            }
            for c in [HILL_CLIMB, ANNEAL] {
                assert!(gap_cell(&row[6 + c]).2 <= gap_cell(&row[6 + DELAUNAY]).2 + 1e-9, "{row:?}");
            }
        }
    }

    // | N | objective | methods...
    let small = table(&written, "N <= 12");
    assert_eq!(small.len(), 16 + 4, "one row per criterion and figure objective");
    for row in &small {
        assert_eq!(row.len(), 2 + METHOD_COLUMNS, "{row:?}");
        for c in GAP_COLUMNS {
            assert_gap_not_negative(&row[2 + c]);
        }
    }
    for objective in ["mw", "mamia", "0.6*mw + 0.4*mamis", "0.33*mw + 0.33*mimas + 0.33*mamis"] {
        assert!(small.iter().any(|r| r[1] == format!("`{objective}`")), "{objective}");
    }

    let summary = table(&written, "Summary");
    assert_eq!(summary.len(), 10);
    assert!(written.contains("](quality-curves.svg)"));
    let svg = std::fs::read_to_string(dir.path().join("sub").join("quality-curves.svg")).unwrap();
    assert!(svg.starts_with("<svg") && !svg.contains("NaN"));
    for title in
        ["mw (to the exact MWT)", "mimaa (to its exact algorithm)", "figure 16 (to the best of all)", "N &lt;= 12"]
    {
        assert!(svg.contains(title), "{title}");
    }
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

#[test]
fn tables_and_min_n_select_a_part_of_the_suite() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("part.md");
    let run = Command::new(env!("CARGO_BIN_EXE_trivolve"))
        .args(["bench", "quality", "--quick", "--tables", "mw", "--min-n", "13", "-o", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let md = String::from_utf8(run.stdout).unwrap();
    assert!(md.contains("`trivolve bench quality --quick --min-n 13 --tables mw`"), "the command is named:\n{md}");
    assert_eq!(table(&md, "`mw`").len(), 5, "one row per distribution at N = 20");
    let summary = table(&md, "Summary");
    assert_eq!(summary.len(), 2, "only the mw lines: {summary:?}");
    assert!(summary[0][0].starts_with("`mw`"), "{summary:?}");
    for absent in ["## `mamia`", "## `mimaa`", "## Figure", "## N <= 12"] {
        assert!(!md.contains(absent), "{absent} was not asked for:\n{md}");
    }
    // The curves draw the tables scored, and only those.
    let svg = std::fs::read_to_string(dir.path().join("part-curves.svg")).unwrap();
    assert!(svg.contains("mw (to the exact MWT)"), "{svg}");
    for absent in ["mamia (to Delaunay)", "mimaa (to its exact algorithm)", "figure 13", "N &lt;= 12"] {
        assert!(!svg.contains(absent), "{absent} was not scored");
    }

    let empty = Command::new(env!("CARGO_BIN_EXE_trivolve"))
        .args(["bench", "quality", "--quick", "--min-n", "30", "--max-n", "20"])
        .output()
        .unwrap();
    assert_eq!(empty.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&empty.stderr);
    assert!(stderr.contains("--min-n 30 is above --max-n 20"), "{stderr}");
}
