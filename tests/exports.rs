//! Real inspection-car exports (issue 15): preamble lines, km+m chainage, dozens of columns named in the local
//! language, two wires, side channels, restarts, and never a silent wrong guess. The files are written by
//! `tests/fixtures/make_exports.py` (which states how each was made); one test per quirk.
#![cfg(not(target_arch = "wasm32"))]

use cwi_lab::io::{
    import_file, import_text, ChannelRole, ColumnKind, ColumnRef, Delimiter, ImportError, ImportSettings, LengthUnit,
    Record,
};
use cwi_lab::signal::overlap::{record_overlaps, OverlapSettings};

fn fixture(name: &str) -> String {
    format!("{}/tests/fixtures/exports/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn import(name: &str) -> Record {
    import_file(fixture(name).as_ref(), &ImportSettings::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn text(name: &str) -> String {
    std::fs::read_to_string(fixture(name)).unwrap()
}

/// The file's rows as (chainage field, height field) of the named columns (1-based), for checks against the
/// record.
fn column(name: &str, skip: usize, delimiter: char, c: usize) -> Vec<String> {
    text(name)
        .lines()
        .skip(skip)
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(delimiter).nth(c - 1).unwrap_or("").trim().trim_matches('"').to_owned())
        .collect()
}

#[test]
fn an_ohl_export_imports_as_it_comes_without_overrides() {
    let r = import("ohl_kvrp.csv");
    let d = &r.report.detected;
    // The preamble line is metadata, not the header; the track comes from its column.
    let date = d.preamble.iter().find(|m| m.kind.as_deref() == Some("run date")).expect("run date");
    assert_eq!((date.key.as_str(), date.value.as_str(), date.line), ("Running Date", "03/10/2022 9:12:10 AM", 1));
    let track = d.preamble.iter().find(|m| m.kind.as_deref() == Some("track")).expect("track");
    assert_eq!(track.value, "006 KVRP 847");
    assert_eq!(d.header.as_ref().map(Vec::len), Some(22));
    assert_eq!(d.first_data_line, 3);
    // Chainage from 'Location [km+m]' (column 3), height from 'Korkeus 1 [mm]' (column 9): never the counter
    // or the car's speed.
    assert_eq!((d.chainage_column + 1, d.height_column + 1), (3, 9));
    assert!(d.chainage_km_plus_m);
    assert_eq!(
        (r.report.chainage_unit, r.report.height_unit, r.report.height_kind),
        (LengthUnit::M, LengthUnit::Mm, ColumnKind::Height)
    );
    // Backwards in 0.25 m steps across a km boundary: reversed, still a regular grid.
    assert!(r.report.reversed && !r.report.resampled);
    assert_eq!((r.report.rows, r.report.samples, r.dx_m), (4001, 4001, 0.25));
    assert_eq!((r.x0_m, r.x_m(4000)), (193_418.0, 194_418.0));
    // The heights are the file's: the first data row (194+0418.00) is the record's last sample.
    let heights = column("ohl_kvrp.csv", 2, ',', 9);
    let first: f64 = heights[0].parse().unwrap();
    assert!((r.cwi_m[4000] + r.nominal_height_m - first * 1e-3).abs() < 1e-12);
    let last: f64 = heights[4000].parse().unwrap();
    assert!((r.cwi_m[0] + r.nominal_height_m - last * 1e-3).abs() < 1e-12);
    assert!((r.nominal_height_m - 6.2).abs() < 0.08, "nominal {}", r.nominal_height_m);
}

#[test]
fn the_same_export_without_its_preamble_takes_the_same_columns() {
    let body: String = text("ohl_kvrp.csv").split_inclusive('\n').skip(1).collect();
    let r = import_text("no-preamble.csv", &body, &ImportSettings::default()).unwrap();
    assert_eq!((r.report.detected.chainage_column + 1, r.report.detected.height_column + 1), (3, 9));
    assert_eq!(r.cwi_m, import("ohl_kvrp.csv").cwi_m);
}

#[test]
fn the_second_wire_marks_the_overlap_for_certain() {
    let r = import("ohl_kvrp.csv");
    let second = r.channel(ChannelRole::SecondWire).expect("Korkeus 2 is the second wire");
    assert_eq!((second.column, second.wire), (10, Some(2)));
    // The generator puts the second wire in reach over 64 m from 610 m into the run, which goes backwards from
    // 194 418 m: chainage 193 744 to 193 808 m.
    assert_eq!(second.present(), 257);
    let (lo, hi) = second.range().unwrap();
    assert!(lo > 0.0 && hi < 0.6, "the second wire's CWI lies above the first: {lo}..{hi}");
    let o = record_overlaps(&r, &r.cwi_m, &OverlapSettings::default());
    assert_eq!(o.len(), 1, "{o:?}");
    assert!(o[0].from_second_wire);
    assert!((o[0].start_m - (193_744.0 - 5.0)).abs() < 0.3 && (o[0].end_m - (193_808.0 + 5.0)).abs() < 0.3, "{o:?}");
}

#[test]
fn side_channels_keep_stagger_wear_speed_and_supports_in_si_units() {
    let r = import("ohl_kvrp.csv");
    let find =
        |column: usize| r.channels.iter().find(|c| c.column == column).unwrap_or_else(|| panic!("column {column}"));
    let stagger = find(7);
    assert_eq!((stagger.role, stagger.wire, stagger.unit.as_str()), (ChannelRole::Stagger, Some(1), "m"));
    let (lo, hi) = stagger.range().unwrap();
    assert!((lo + 0.2).abs() < 1e-3 && (hi - 0.2).abs() < 1e-3, "stagger ±200 mm: {lo} {hi}");
    let wear = find(11);
    assert_eq!(wear.role, ChannelRole::Wear);
    assert!((wear.range().unwrap().1 - 9.84e-3).abs() < 1e-9);
    let speed = find(6);
    assert_eq!((speed.role, speed.unit.as_str()), (ChannelRole::Speed, "m/s"));
    assert!((speed.values[4000] - 32.731 / 3.6).abs() < 1e-9, "the first row's speed, km/h to m/s");
    // Pole numbers stand on the support rows: every mark is at a row whose 'Pylväsnumero' is filled.
    let poles = column("ohl_kvrp.csv", 2, ',', 18);
    let filled: Vec<f64> =
        poles.iter().enumerate().filter(|(_, p)| !p.is_empty()).map(|(i, _)| 194_418.0 - i as f64 * 0.25).collect();
    let mut marks = r.support_marks_m().unwrap();
    marks.reverse();
    assert_eq!(marks, filled);
    assert_eq!(marks.len(), 17, "a pole every 60 m over 1 km");
    // Coordinates, counters, temperatures and flags are listed but not kept.
    let info = &r.report.detected.columns;
    assert_eq!(info.len(), 22);
    for c in [1, 4, 5, 15, 16, 17, 19, 20] {
        assert_eq!(info[c - 1].used_as, "not used", "{:?}", info[c - 1]);
    }
}

#[test]
fn a_german_export_with_semicolons_decimal_commas_and_a_metadata_block() {
    let r = import("db_strecke.csv");
    let d = &r.report.detected;
    assert_eq!((d.delimiter, d.decimal_comma), (Delimiter::Semicolon, true));
    let kinds: Vec<(&str, &str)> =
        d.preamble.iter().filter_map(|m| m.kind.as_deref().map(|k| (k, m.value.as_str()))).collect();
    assert_eq!(kinds, [("line", "4010 Hamburg - Berlin"), ("track", "1"), ("run date", "12.05.2023")]);
    assert_eq!(d.preamble.len(), 5, "every metadata line is kept, named or not");
    assert_eq!((r.report.chainage_unit, r.report.height_unit), (LengthUnit::Km, LengthUnit::M));
    assert_eq!(r.x0_m, 12_345.0);
    assert!((r.dx_m - 0.25).abs() < 1e-9 && r.report.samples == 3201);
    assert!((r.nominal_height_m - 5.3).abs() < 0.06);
    let masts = r.support_marks_m().unwrap();
    // A mast every 65 m (within half a metre) from 12 345 m.
    for (k, m) in masts.iter().enumerate() {
        assert!((m - 12_345.0 - 65.0 * k as f64).abs() < 0.5 * (k as f64 + 1.0), "mast {k} at {m}");
    }
    assert_eq!(r.channel(ChannelRole::Stagger).map(|c| c.column), Some(3));
    assert!((r.channel(ChannelRole::Speed).unwrap().values[0] - 160.0 / 3.6).abs() < 1e-9);
}

#[test]
fn a_fixed_width_export_with_a_units_row() {
    let r = import("sncf_pk.txt");
    let d = &r.report.detected;
    assert_eq!(d.delimiter, Delimiter::Whitespace);
    assert_eq!(d.header.as_deref().unwrap()[..2], ["PK [km]".to_owned(), "Hauteur [mm]".to_owned()]);
    assert_eq!(d.preamble.iter().map(|m| m.key.as_str()).collect::<Vec<_>>(), ["Ligne", "Voie", "Date", "Engin"]);
    assert_eq!((r.report.chainage_unit, r.report.height_unit), (LengthUnit::Km, LengthUnit::Mm));
    assert_eq!((r.x0_m, r.report.samples), (101_200.0, 1801));
    assert!((r.dx_m - 0.5).abs() < 1e-9);
    let roles: Vec<ChannelRole> = r.channels.iter().map(|c| c.role).collect();
    assert_eq!(roles, [ChannelRole::Stagger, ChannelRole::Speed, ChannelRole::Wear]);
}

#[test]
fn two_height_columns_that_nothing_tells_apart_stop_the_import_with_a_question() {
    let e = import_file(fixture("two_heights.csv").as_ref(), &ImportSettings::default()).unwrap_err();
    let ImportError::AmbiguousHeight { candidates, reason, .. } = &e else { panic!("{e}") };
    assert!(reason.contains("several"), "{reason}");
    assert_eq!(
        candidates.iter().map(|c| (c.column, c.name.as_str())).collect::<Vec<_>>(),
        [(2, "height_left_mm"), (3, "height_right_mm")]
    );
    for c in candidates {
        assert!(c.min > 5000.0 && c.max < 5500.0 && c.values == 801, "{c:?}");
        assert!(!c.sparkline.is_empty() && c.sparkline.len() <= cwi_lab::io::SPARKLINE);
    }
    let message = e.to_string();
    assert!(message.contains("--height-column") && message.contains("height_right_mm"), "{message}");
    // Answered by name or by number, it imports.
    for choice in [ColumnRef::Name("height_right_mm".into()), ColumnRef::Index(2)] {
        let settings = ImportSettings { height_column: Some(choice), ..Default::default() };
        let r = import_file(fixture("two_heights.csv").as_ref(), &settings).unwrap();
        assert_eq!(r.report.detected.height_column, 2);
    }
    // A headerless file with two height-like columns asks too.
    let rows: String = (0..40).map(|i| format!("{},{},{}\n", i as f64 * 0.25, 5300 + i % 7, 5310 + i % 5)).collect();
    let e = import_text("bare.csv", &rows, &ImportSettings::default()).unwrap_err();
    assert!(matches!(e, ImportError::AmbiguousHeight { ref candidates, .. } if candidates.len() == 2), "{e}");
}

#[test]
fn a_height_column_that_holds_no_heights_is_refused_not_imported() {
    let e = import_file(fixture("speed_as_height.csv").as_ref(), &ImportSettings::default()).unwrap_err();
    let message = e.to_string();
    assert!(matches!(e, ImportError::Implausible(ref d) if d.column == 2), "{message}");
    for needle in ["column 2 'Height [m]'", "from its name", "32731", "3-8 m above the rail"] {
        assert!(message.contains(needle), "'{message}' should contain '{needle}'");
    }
    // A counter read as an irregularity is refused too.
    let rows: String = (0..40).map(|i| format!("{},{}\n", i as f64 * 0.25, 25_517 + i)).collect();
    let e = import_text("counter.csv", &rows, &ImportSettings::default()).unwrap_err().to_string();
    assert!(e.contains("irregularity") && e.contains("within 1 m"), "{e}");
    // Forced by the user onto the car's speed, the unit refuses it.
    let settings = ImportSettings { height_column: ColumnRef::parse_user("6"), ..Default::default() };
    let e = import_file(fixture("ohl_kvrp.csv").as_ref(), &settings).unwrap_err().to_string();
    assert!(e.contains("column 6 'Ajonopeus [Km/h]'") && e.contains("Km/h is not a length"), "{e}");
    // A stagger forced as the height imports (its values could be a deviation), with a warning that says so.
    let settings = ImportSettings { height_column: Some(ColumnRef::Index(2)), ..Default::default() };
    let r = import_file(fixture("speed_as_height.csv").as_ref(), &settings).unwrap();
    assert!(
        r.report.warnings.iter().any(|w| w.contains("'Stagger [mm]'") && w.contains("named as a stagger")),
        "{:?}",
        r.report.warnings
    );
}

#[test]
fn a_chainage_that_restarts_is_reported_section_by_section_never_merged() {
    let r = import("restart.csv");
    let s = &r.report.sections;
    assert_eq!(s.len(), 2);
    assert_eq!((s[0].first_line, s[0].last_line, s[0].rows), (2, 1202, 1201));
    assert_eq!((s[0].from_m, s[0].to_m), (5200.0, 5500.0));
    assert_eq!((s[1].first_line, s[1].rows, s[1].from_m), (1203, 1600, 0.0));
    assert_eq!((r.report.section, r.x0_m, r.report.samples), (1, 0.0, 1600), "the longest section");
    assert!(
        r.report.warnings.iter().any(|w| w.contains("2 sections") && w.contains("--section")),
        "{:?}",
        r.report.warnings
    );
    let first =
        import_file(fixture("restart.csv").as_ref(), &ImportSettings { section: Some(1), ..Default::default() })
            .unwrap();
    assert_eq!((first.x0_m, first.report.samples), (5200.0, 1201));
    let e = import_file(fixture("restart.csv").as_ref(), &ImportSettings { section: Some(3), ..Default::default() });
    assert!(e.unwrap_err().to_string().contains("a section from 1 to 2"));
}

/// A sensor that loses the wire writes rows without a height; a stretch crossed without measuring leaves
/// none. The import refused the first gap over 2 m; now such gaps are filled and marked unmeasured, and one
/// longer than 200 m splits the file (`make_exports.py` says how the file was made).
#[test]
fn a_sensor_that_loses_the_wire_leaves_unmeasured_gaps_and_a_tunnel_two_sections() {
    let r = import("dropouts.csv");
    let s = &r.report.sections;
    assert_eq!(s.len(), 2, "{s:?}");
    assert_eq!((s[0].from_m, s[0].to_m, s[0].rows), (3000.0, 3999.75, 4000));
    assert_eq!((s[1].first_line, s[1].from_m, s[1].rows), (4002, 4400.0, 2001));
    assert_eq!(s[1].begins, cwi_lab::io::SectionStart::AfterGap { gap_m: 400.25 });
    assert_eq!((r.report.section, r.x0_m, r.report.samples), (0, 3000.0, 4000), "the longer section");
    let gaps: Vec<(f64, f64, bool)> = r.report.gaps.iter().map(|g| (g.from_m, g.to_m, g.unmeasured)).collect();
    assert_eq!(gaps, vec![(3299.75, 3303.5, true), (3619.75, 3655.0, true)]);
    assert_eq!(r.report.missing_values, 14 + 140);
    let warnings = r.report.warnings.join("\n");
    for needle in
        ["gap of 3.750 m from 3299.750 m", "gap of 35.250 m", "not measured", "a gap of 400.2 m without heights"]
    {
        assert!(warnings.contains(needle), "{needle}: {warnings}");
    }
    let tunnel =
        import_file(fixture("dropouts.csv").as_ref(), &ImportSettings { section: Some(2), ..Default::default() })
            .unwrap();
    assert_eq!((tunnel.x0_m, tunnel.report.samples, tunnel.report.gaps.len()), (4400.0, 2001, 0));
}

#[test]
fn columns_are_chosen_by_name_or_number_and_bad_names_are_named() {
    let path = fixture("ohl_kvrp.csv");
    let by = |c: &str| ImportSettings { chainage_column: ColumnRef::parse_user(c), ..Default::default() };
    for name in ["Location [km+m]", "location", "3"] {
        let r = import_file(path.as_ref(), &by(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(r.report.detected.chainage_column, 2, "{name}");
    }
    let h = ImportSettings { height_column: ColumnRef::parse_user("korkeus 1"), ..Default::default() };
    assert_eq!(import_file(path.as_ref(), &h).unwrap().report.detected.height_column, 8);
    let e = import_file(path.as_ref(), &by("Kilometre")).unwrap_err().to_string();
    assert!(e.contains("no column named 'Kilometre'") && e.contains("'SSCount'"), "{e}");
    let e = import_file(path.as_ref(), &by("Siksak")).unwrap_err().to_string();
    assert!(e.contains("matches") && e.contains("Siksak 1") && e.contains("Siksak 2"), "{e}");
    let e = import_text("n.csv", "0,5300\n0.25,5301\n0.5,5302\n0.75,5303\n", &by("chainage")).unwrap_err();
    assert!(e.to_string().contains("no header line"), "{e}");
}

#[test]
fn errors_name_the_true_line_with_crlf_and_blank_lines() {
    let crlf = "\"a\",\"Location [km+m]\",\"Height [mm]\"\r\n1,194+0418.00,5300\r\n2,194+0417.75,5301\r\n\r\n\r\n3,194+041x.50,5302\r\n";
    let e = import_text("c.csv", crlf, &ImportSettings::default()).unwrap_err().to_string();
    assert!(e.contains("line 6, column 2") && e.contains("'194+041x.50'") && e.contains("km+m"), "{e}");
    let lf = crlf.replace("\r\n", "\n");
    assert_eq!(import_text("c.csv", &lf, &ImportSettings::default()).unwrap_err().to_string(), e);
}

mod never_panics {
    use super::*;
    use proptest::prelude::*;

    /// Pieces of real exports: names in several languages, units, km+m and decimal-comma numbers, quotes,
    /// preamble keys, empty fields.
    const PIECES: [&str; 24] = [
        "\"Running Date\"",
        "Korkeus 1 [mm]",
        "Location [km+m]",
        "194+0418.00",
        "193+0999.75",
        "6201.75",
        "",
        "\"\"",
        "Höhe",
        "(mm)",
        "[km]",
        "12,345",
        "5,3012",
        "Mast",
        "M 12-00",
        "-56.26",
        "Siksak 2 [mm]",
        "km",
        "nan",
        "Ligne :",
        "\"a,b\"",
        "1e999",
        "高さ",
        "+",
    ];

    proptest! {
        #![proptest_config(ProptestConfig { cases: 1500, ..ProptestConfig::default() })]

        #[test]
        fn export_like_text(lines in proptest::collection::vec(
            (proptest::collection::vec(0..PIECES.len(), 1..8), 0..4usize), 0..40)) {
            let text: String = lines
                .iter()
                .map(|(pieces, d)| {
                    let d = [",", ";", "\t", "  "][*d];
                    pieces.iter().map(|&p| PIECES[p]).collect::<Vec<_>>().join(d) + "\n"
                })
                .collect();
            let _ = import_text("fuzz.csv", &text, &ImportSettings::default());
            let by_name = ImportSettings { height_column: ColumnRef::parse_user("Korkeus"), section: Some(2), ..Default::default() };
            let _ = import_text("fuzz.csv", &text, &by_name);
        }
    }
}
