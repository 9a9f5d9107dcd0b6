//! The objective grammar: what parses, what it means, what is refused and how
//! the refusal reads.

use trivolve_criteria::{
    Axis, Cmp, Combine, Criterion, EdgeWeight, Normalize, Objective, ParseErrorKind, Region, Term,
};
use trivolve_geom::Point;

fn parse(s: &str) -> Objective {
    Objective::parse(s).unwrap_or_else(|e| panic!("{s}: {e}"))
}

fn err(s: &str) -> trivolve_criteria::ParseError {
    Objective::parse(s).expect_err(s)
}

#[test]
fn every_figure_of_section_5_parses_and_prints_back() {
    let figures = [
        ("7", "mw"),
        ("8", "mamia"),
        ("9", "maxweight"),
        ("10", "mamis"),
        ("11", "mimas"),
        ("12", "msr"),
        ("13", "0.6*mw + 0.4*mamis"),
        ("14", "0.5*mw + 0.5*msr"),
        ("15", "0.33*maxweight + 0.33*maxmaxanglesum + 0.33*minminanglesum"),
        ("16", "0.33*mw + 0.33*mimas + 0.33*mamis"),
        ("17", "mw*mimas*mamis"),
        ("18", "mw"),
        ("19", "mw[dir=30..50:0.1]"),
        ("20", "mw{x>=0} + maxweight{x<0}"),
        ("25", "0.25*mw + 0.25*mimas + 0.25*mamis + 0.25*msr"),
    ];
    for (fig, text) in figures {
        let o = parse(text);
        assert_eq!(o.to_string(), text, "Fig. {fig}");
        assert_eq!(parse(&o.to_string()), o, "Fig. {fig}");
    }
}

#[test]
fn weighted_sum_means_what_it_says() {
    let o = parse("0.6*mw + 0.4*mamis");
    assert_eq!(o.combine(), Combine::Sum);
    assert_eq!(o.terms(), &[Term::new(Criterion::Mw).with_weight(0.6), Term::new(Criterion::Mamis).with_weight(0.4)]);
    assert_eq!(o.normalize(), Normalize::None);
}

#[test]
fn product_has_unit_weights() {
    let o = parse("mw*mimas*mamis");
    assert_eq!(o.combine(), Combine::Product);
    assert!(o.terms().iter().all(|t| t.weight == 1.0));
    assert_eq!(
        o.terms().iter().map(|t| t.criterion).collect::<Vec<_>>(),
        [Criterion::Mw, Criterion::Mimas, Criterion::Mamis]
    );
}

#[test]
fn direction_weights_and_regions_parse_into_their_structures() {
    let o = parse("mw[dir=30..50:0.1]");
    assert_eq!(o.terms()[0].edge_weights, [EdgeWeight { from_deg: 30.0, to_deg: 50.0, factor: 0.1 }]);
    let o = parse("mw{x>=0} + maxweight{x<0}");
    assert_eq!(o.terms()[0].region, [Region::HalfPlane { axis: Axis::X, op: Cmp::Ge, value: 0.0 }]);
    assert_eq!(o.terms()[1].region, [Region::HalfPlane { axis: Axis::X, op: Cmp::Lt, value: 0.0 }]);
    let o = parse("  2 * mine [ dir = 0 .. 10 : 3 , dir=170..180:3 ] { y >= -1.5 & box(-1, -2, 3e2, 4) & poly((0,0),(1,0),(0.5,1)) } ; normalize = reference");
    let t = &o.terms()[0];
    assert_eq!(t.weight, 2.0);
    assert_eq!(t.edge_weights.len(), 2);
    assert_eq!(
        t.region,
        [
            Region::HalfPlane { axis: Axis::Y, op: Cmp::Ge, value: -1.5 },
            Region::Box { x_min: -1.0, y_min: -2.0, x_max: 300.0, y_max: 4.0 },
            Region::Polygon { vertices: vec![Point::new(0.0, 0.0), Point::new(1.0, 0.0), Point::new(0.5, 1.0)] },
        ]
    );
    assert_eq!(o.normalize(), Normalize::Reference);
    assert_eq!(
        o.to_string(),
        "2*mine[dir=0..10:3, dir=170..180:3]{y>=-1.5 & box(-1,-2,300,4) & poly((0,0),(1,0),(0.5,1))}; normalize=reference"
    );
    assert_eq!(parse(&o.to_string()), o);
    // The region may come before the edge weights.
    assert_eq!(parse("mw{x<0}[dir=1..2:3]"), parse("mw[dir=1..2:3]{x<0}"));
}

#[test]
fn odd_but_valid_numbers_round_trip() {
    for text in ["1e-7*mw", "1e300*mw + 0*mamis", "0.1*mw{x<-0.000001}", "mw{x<1.7976931348623157e308}"] {
        let o = parse(text);
        assert_eq!(parse(&o.to_string()), o, "{text} -> {o}");
    }
}

#[test]
fn weights_need_not_sum_to_one() {
    let o = parse("3*mw + 2*mamis");
    assert_eq!(o.terms()[0].weight + o.terms()[1].weight, 5.0);
}

#[test]
fn unknown_criterion_names_position_token_and_every_valid_name() {
    let e = err("0.6*mw + 0.4*mamiss");
    assert_eq!(e.position, 13);
    assert_eq!(e.token, "mamiss");
    assert_eq!(e.kind, ParseErrorKind::UnknownCriterion { suggestion: Some(Criterion::Mamis) });
    let msg = e.to_string();
    assert!(
        msg.starts_with("unknown criterion 'mamiss' at byte 13 (did you mean 'mamis'? valid criteria: mw, mine, maxe,"),
        "{msg}"
    );
    for c in Criterion::ALL {
        assert!(msg.contains(c.code()), "{msg} lacks {c}");
    }
}

#[test]
fn a_misspelt_criterion_suggests_the_nearest_code_and_an_unrelated_word_none() {
    let e = err("mw{x>=0} + maxweigth{x<0}");
    assert_eq!((e.position, e.token.as_str()), (11, "maxweigth"));
    assert_eq!(e.kind, ParseErrorKind::UnknownCriterion { suggestion: Some(Criterion::MaxWeight) });
    assert!(e.to_string().contains("did you mean 'maxweight'?"), "{e}");
    let e = err("0.5*mw + 0.5*smoothness");
    assert_eq!(e.kind, ParseErrorKind::UnknownCriterion { suggestion: None });
    assert!(!e.to_string().contains("did you mean"), "{e}");
}

#[test]
fn negative_weights_and_subtraction_are_refused() {
    let e = err("-0.5*mw");
    assert_eq!((e.position, e.kind.clone()), (0, ParseErrorKind::NegativeWeight));
    assert!(e.to_string().starts_with("negative weight at byte 0 ('-'): weights must be >= 0"), "{e}");
    let e = err("0.6*mw - 0.4*mamis");
    assert_eq!((e.position, e.token.as_str(), e.kind.clone()), (7, "-", ParseErrorKind::Subtraction));
    assert!(e.to_string().starts_with("subtraction '-' at byte 7: terms are only added"), "{e}");
    let e = err("0.6*-mw");
    assert_eq!((e.position, e.kind), (4, ParseErrorKind::NegativeWeight));
}

#[test]
fn mixing_sum_and_product_is_refused() {
    let e = err("mw*mimas + mamis");
    assert_eq!((e.position, e.token.as_str()), (9, "+"));
    assert_eq!(e.kind, ParseErrorKind::MixedSumAndProduct);
    assert!(e.to_string().contains("'+' at byte 9 mixes '+' and '*'"), "{e}");
    let e = err("mw + mimas*mamis");
    assert_eq!((e.position, e.kind), (10, ParseErrorKind::MixedSumAndProduct));
}

#[test]
fn weights_in_a_product_are_refused() {
    let e = err("0.5*mw*mimas");
    assert_eq!((e.position, e.token.as_str(), e.kind.clone()), (0, "0.5", ParseErrorKind::WeightInProduct));
    assert_eq!(e.to_string(), "weight '0.5' at byte 0 in a product: a product takes no weights (the paper's eval_2)");
    let e = err("mw*2*mimas");
    assert_eq!((e.position, e.kind), (3, ParseErrorKind::WeightInProduct));
}

#[test]
fn syntax_errors_say_what_was_expected_where() {
    let cases: [(&str, usize, &str, &str); 12] = [
        ("", 0, "", "expected a criterion name at byte 0, found end of input (valid criteria: mw,"),
        ("0.6 mw", 4, "mw", "expected '*' between a weight and its criterion at byte 4, found 'mw'"),
        ("0.6*", 4, "", "expected a criterion name at byte 4, found end of input"),
        ("mw +", 4, "", "expected a criterion name at byte 4, found end of input"),
        ("mw mamis", 3, "mamis", "expected '+', '*', ';' or the end of the objective at byte 3"),
        ("mw[dir=30..50]", 13, "]", "expected ':' before the direction factor at byte 13, found ']'"),
        ("mw[slope=30..50:0.1]", 3, "slope", "expected 'dir=a..b:f' (a direction preference) at byte 3"),
        ("mw{x<0", 6, "", "expected '&' or '}' in the region at byte 6, found end of input"),
        ("mw{z<0}", 3, "z", "expected a region (x<0, y>=1.5, box(...), poly(...)) at byte 3, found 'z'"),
        ("mw{x=0}", 4, "=", "expected one of <, <=, >, >= at byte 4, found '='"),
        ("mw; normalise=reference", 4, "normalise", "unknown option 'normalise' at byte 4"),
        ("mw; normalize=delaunay", 14, "delaunay", "expected 'none' or 'reference' at byte 14"),
    ];
    for (text, pos, tok, msg) in cases {
        let e = err(text);
        assert_eq!((e.position, e.token.as_str()), (pos, tok), "{text}: {e}");
        assert!(e.to_string().starts_with(msg), "{text}: {e}");
    }
}

#[test]
fn lexical_errors_name_the_offending_text() {
    let e = err("2mw");
    assert_eq!((e.position, e.token.as_str(), e.kind.clone()), (0, "2mw", ParseErrorKind::BadNumber));
    assert_eq!(e.to_string(), "malformed number '2mw' at byte 0");
    let e = err("0.6×mw");
    assert_eq!((e.position, e.token.as_str(), e.kind), (3, "×", ParseErrorKind::BadCharacter));
}

#[test]
fn semantic_errors_point_at_the_offending_part() {
    let e = err("mw + mamis[dir=30..50:0.1]");
    assert_eq!((e.position, e.token.as_str()), (10, "["));
    assert!(
        e.to_string()
            .starts_with("edge weights [dir=...] apply to edge criteria (mw, mine, maxe, maxweight), not to 'mamis'"),
        "{e}"
    );
    let e = err("mw[dir=50..30:0.1]");
    assert_eq!(e.position, 2);
    assert!(e.to_string().contains("0 <= a <= b <= 180"), "{e}");
    let e = err("mw[dir=0..190:0.1]");
    assert!(e.to_string().contains("0 <= a <= b <= 180"), "{e}");
    let e = err("mw[dir=0..10:-1]");
    assert!(e.to_string().contains("factor must be >= 0"), "{e}");
    let e = err("mw{x<0 & poly((0,0),(1,1))}");
    assert_eq!((e.position, e.token.as_str()), (9, "poly"));
    assert!(e.to_string().starts_with("a polygon needs at least 3 vertices (at byte 9, 'poly')"), "{e}");
    let e = err("mw{box(1,0,0,1)}");
    assert!(e.to_string().contains("x0 <= x1"), "{e}");
    let e = err("1e999*mw");
    assert!(e.to_string().starts_with("the weight must be a finite number (at byte 0, '1e999')"), "{e}");
}

#[test]
fn valid_objectives_print_text_that_parses_to_the_same_value() {
    for text in [
        "mw",
        "0.6*mw + 0.4*mamis",
        "mw*mimas*mamis",
        "mamia*mimaa; normalize=reference",
        "maxecc{box(0,0,1,1)} + 2.5*minheight",
        "0.3*mine[dir=0..45:2]{x<=1 & y>0.25}",
        "maxaspect + mimar + msr + mamir + maxe",
    ] {
        let o = parse(text);
        let printed = o.to_string();
        assert_eq!(parse(&printed), o, "{text} -> {printed}");
    }
}
