//! Import of measurement files: the formats inspection cars and spreadsheets export, and the errors that
//! bad files must give (file, line, column, value, what was expected), never a panic.
#![cfg(not(target_arch = "wasm32"))]

use cwi_lab::io::{
    import_file, import_text, ColumnKind, ColumnRef, Delimiter, ImportError, ImportSettings, LengthUnit, NominalHeight,
};

fn import(text: &str) -> Result<cwi_lab::io::Record, ImportError> {
    import_text("t.csv", text, &ImportSettings::default())
}

/// A small clean record: chainage 0, 0.25, ... m and heights 5300 + i mm.
fn rows(n: usize, fmt: impl Fn(f64, f64) -> String) -> String {
    (0..n).map(|i| fmt(i as f64 * 0.25, 5300.0 + i as f64) + "\n").collect()
}

fn assert_cwi_mm(record: &cwi_lab::io::Record, expected_mm: &[f64]) {
    for (i, (got, want)) in record.cwi_m.iter().zip(expected_mm).enumerate() {
        assert!((got * 1e3 - want).abs() < 1e-9, "sample {i}: {} mm, expected {want} mm", got * 1e3);
    }
}

#[test]
fn the_shared_samples_import_with_their_declared_units() {
    let a = import_file("assets/samples/line_a.csv".as_ref(), &ImportSettings::default()).unwrap();
    assert_eq!((a.report.rows, a.report.samples, a.dx_m), (16000, 16000, 0.25));
    assert_eq!((a.report.chainage_unit, a.report.height_unit), (LengthUnit::M, LengthUnit::Mm));
    assert!((a.length_m() - 3999.75).abs() < 1e-9);
    let b = import_file("assets/samples/line_b.tsv".as_ref(), &ImportSettings::default()).unwrap();
    assert_eq!(b.report.detected.delimiter, Delimiter::Tab);
    assert_eq!((b.report.chainage_unit, b.report.height_unit), (LengthUnit::Km, LengthUnit::M));
    assert_eq!(b.report.samples, 12000);
    assert!((b.dx_m - 0.25).abs() < 1e-9 && !b.report.resampled);
    // Both were made with a 5300 mm nominal height; the median of a record with overlaps sits close to it.
    assert!((a.nominal_height_m - 5.3).abs() < 0.01 && (b.nominal_height_m - 5.3).abs() < 0.01);
}

#[test]
fn comma_semicolon_tab_and_whitespace_files_read_alike() {
    let expected: Vec<f64> = (0..8).map(|i| i as f64 - 3.5).collect(); // heights minus their median
    let files = [
        rows(8, |x, z| format!("{x},{z}")),
        rows(8, |x, z| format!("{x};{z}")),
        rows(8, |x, z| format!("{x}\t{z}")),
        rows(8, |x, z| format!("  {x}    {z} ")),
        "chainage (m);height (mm)\n".to_owned() + &rows(8, |x, z| format!("{x};{z}").replace('.', ",")),
        "# exported by car 7\n% second comment\nx,z\n".to_owned() + &rows(8, |x, z| format!("{x},{z}")),
    ];
    for text in files {
        let r = import(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(r.report.samples, 8, "{text}");
        assert!((r.dx_m - 0.25).abs() < 1e-12);
        assert_cwi_mm(&r, &expected);
    }
}

#[test]
fn decimal_comma_with_semicolons_is_detected() {
    let r = import("Position [m];Height [mm]\n0,00;5300,5\n0,25;5301,5\n0,50;5302,5\n0,75;5303,5\n").unwrap();
    assert!(r.report.detected.decimal_comma);
    assert_eq!(r.report.detected.delimiter, Delimiter::Semicolon);
    assert_cwi_mm(&r, &[-1.5, -0.5, 0.5, 1.5]);
}

#[test]
fn units_are_guessed_from_magnitudes_without_a_header() {
    // km chainage and m heights.
    let r = import(&rows(6, |x, z| format!("{},{}", x / 1000.0, z / 1000.0))).unwrap();
    assert_eq!((r.report.chainage_unit, r.report.height_unit), (LengthUnit::Km, LengthUnit::M));
    assert!((r.dx_m - 0.25).abs() < 1e-12);
    // A ready irregularity in mm.
    let r = import(&rows(6, |x, z| format!("{x},{}", z - 5300.0))).unwrap();
    assert_eq!((r.report.height_kind, r.report.height_unit), (ColumnKind::Irregularity, LengthUnit::Mm));
    assert_eq!(r.nominal_height_m, 0.0);
    assert_cwi_mm(&r, &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
}

#[test]
fn decreasing_chainage_is_reversed_and_reported() {
    let text: String = (0..6).rev().map(|i| format!("{},{}\n", i as f64 * 0.25, 5300 + i)).collect();
    let r = import(&text).unwrap();
    assert!(r.report.reversed);
    assert_eq!(r.x0_m, 0.0);
    assert_cwi_mm(&r, &[-2.5, -1.5, -0.5, 0.5, 1.5, 2.5]);
}

#[test]
fn missing_values_and_short_gaps_are_interpolated_and_reported() {
    let r = import("x,z\n0,5300\n0.25,\n0.5,5302\n0.75,NaN\n1.0,5304\n1.75,5307\n2.0,5308\n").unwrap();
    assert_eq!(r.report.missing_values, 2);
    assert_eq!(r.report.gaps.len(), 3, "{:?}", r.report.gaps);
    assert!(r.report.resampled);
    assert_eq!(r.report.samples, 9);
    assert_cwi_mm(&r, &[-4.0, -3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0, 4.0]);
}

#[test]
fn a_gap_that_may_hide_a_dropper_point_is_filled_and_marked_unmeasured_and_a_longer_one_splits_the_file() {
    // 27.75 m without samples (a chainage jump), then 5 m of rows without heights (in km and mm).
    let r = import(&(rows(10, |x, z| format!("{x},{z}")) + "30,5300\n30.25,5301\n30.5,5302\n30.75,5303\n")).unwrap();
    assert_eq!(r.report.gaps.len(), 1, "{:?}", r.report.gaps);
    let g = &r.report.gaps[0];
    assert_eq!((g.from_m, g.to_m, g.line, g.unmeasured), (2.25, 30.0, 11, true));
    assert_eq!((r.report.samples, r.report.sections.len()), (124, 1));
    assert!(
        r.report
            .warnings
            .iter()
            .any(|w| w.contains("gap of 27.750 m") && w.contains("not measured") && w.contains("line 11")),
        "{:?}",
        r.report.warnings
    );
    let mut km = String::from("chainage_km,height_mm\n");
    for i in 0..80 {
        let missing = (40..60).contains(&i);
        km +=
            &format!("{},{}\n", f64::from(i) * 0.00025, if missing { String::new() } else { format!("{}", 5300 + i) });
    }
    let r = import(&km).unwrap();
    let g = &r.report.gaps[0];
    assert!((g.to_m - g.from_m - 5.25).abs() < 1e-9 && g.unmeasured && g.line == 62, "{g:?}");
    assert_eq!(r.report.samples, 80);
    // The steps are even: the grid is only there to fill the gap, and the warning says so.
    assert!(
        r.report.warnings.iter().any(|w| w.contains("uniform 0.25 m grid to fill the gaps")),
        "{:?}",
        r.report.warnings
    );
    // A short gap is read as measured.
    let r = import(&(rows(10, |x, z| format!("{x},{z}")) + "3.5,5300\n3.75,5301\n4,5302\n")).unwrap();
    assert!(!r.report.gaps[0].unmeasured, "{:?}", r.report.gaps);
    // Over the longest that is filled (200 m) the car measured nothing: two records, the longer imported.
    let split = rows(10, |x, z| format!("{x},{z}")) + &rows(12, |x, z| format!("{},{z}", x + 500.0));
    let r = import(&split).unwrap();
    let s = &r.report.sections;
    assert_eq!(s.len(), 2);
    assert_eq!((s[0].first_line, s[0].last_line, s[0].from_m, s[0].to_m), (1, 10, 0.0, 2.25));
    assert_eq!(s[1].begins, cwi_lab::io::SectionStart::AfterGap { gap_m: 497.75 });
    assert_eq!((r.report.section, r.x0_m, r.report.samples), (1, 500.0, 12), "the longer section");
    assert!(
        r.report
            .warnings
            .iter()
            .any(|w| w.contains("2 sections") && w.contains("a gap of 497.8 m without heights before line 11")),
        "{:?}",
        r.report.warnings
    );
    let wider = ImportSettings { max_unmeasured_m: 600.0, ..Default::default() };
    let r = import_text("t.csv", &split, &wider).unwrap();
    assert_eq!((r.report.sections.len(), r.report.gaps.len(), r.report.samples), (1, 1, 2012));
    let first = ImportSettings { section: Some(1), ..Default::default() };
    assert_eq!(import_text("t.csv", &split, &first).unwrap().report.samples, 10);
}

#[test]
fn duplicate_chainage_is_averaged_and_uneven_chainage_resampled() {
    let r = import("x,z\n0,5300\n0.25,5301\n0.25,5303\n0.5,5302\n0.75,5303\n1.0,5304\n").unwrap();
    assert_eq!(r.report.duplicates, 1);
    assert_eq!(r.report.samples, 5);
    let r = import("x,z\n0,0\n0.24,0.24\n0.51,0.51\n0.75,0.75\n1.01,1.01\n1.25,1.25\n").unwrap();
    assert!(r.report.resampled && (r.dx_m - 0.25).abs() < 0.011);
    for (i, v) in r.cwi_m.iter().enumerate() {
        assert!((v - r.x_m(i)).abs() < 1e-12, "a straight line stays straight");
    }
}

#[test]
fn overrides_replace_every_guess() {
    let text = "a;b;c\n1;0,0;5300\n2;0,5;5301\n3;1,0;5302\n4;1,5;5303\n";
    let settings = ImportSettings {
        chainage_column: Some(ColumnRef::Index(1)),
        height_column: Some(ColumnRef::Index(2)),
        height_unit: Some(LengthUnit::Mm),
        nominal_height: NominalHeight::Given(5.3),
        ..ImportSettings::default()
    };
    let r = import_text("o.csv", text, &settings).unwrap();
    assert_eq!(r.dx_m, 0.5);
    assert_cwi_mm(&r, &[0.0, 1.0, 2.0, 3.0]);
}

/// Each malformed file, and what its error must name.
fn expect_error(text: &str, needles: &[&str]) -> ImportError {
    let err = import(text).expect_err(text);
    let message = err.to_string();
    assert!(message.starts_with("t.csv"), "names the file: {message}");
    for n in needles {
        assert!(message.contains(n), "'{message}' should contain '{n}'");
    }
    err
}

#[test]
fn malformed_files_name_file_line_column_and_value() {
    expect_error("", &["no data"]);
    expect_error("# only a comment\n\n", &["no data"]);
    expect_error("x,z\n", &["no data"]);
    expect_error("x,z\n0,5300\n0.25,53O1\n0.5,5302\n0.75,5300\n", &["line 3", "column 2", "'53O1'", "a height"]);
    expect_error("x,z\n0,5300\n0.25 m,5301\n0.5,5302\n0.75,5300\n", &["line 3", "column 1", "'0.25 m'"]);
    expect_error("x,z\n0,5300\n,5301\n0.5,5302\n0.75,5300\n", &["line 3", "column 1", "every row needs one"]);
    expect_error("x,z\n0,5300\n0.25,inf\n0.5,5302\n0.75,5300\n", &["line 3", "not finite"]);
    expect_error("x,z\n0,5300\n0.25\n0.5,5302\n0.75,5300\n", &["line 3", "1 column", "at least 2"]);
    expect_error("x,z\n0,5300\n0.25,5301\n", &["2 usable", "at least 4"]);
    expect_error("x,z\n0,5300\n0.5,5301\n0.25,5302\n1,5303\n", &["line 4", "goes back"]);
    expect_error("x,z\n1,5300\n1,5301\n1,5302\n1,5303\n", &["all chainage values are equal"]);
    expect_error("x,z\n0,\n0.25,\n0.5,\n0.75,5300\n", &["1 usable"]);
    expect_error("x,z\n0,5300\n", &["1 usable", "at least 4"]);
    expect_error("x,z\n0,5300\nNaN,5301\n0.5,5302\n0.75,5300\n", &["line 3", "column 1", "every row needs one"]);
    expect_error("x,z\n0,5300\n0.25,-inf\n0.5,5302\n0.75,5300\n", &["line 3", "'-inf'", "not finite"]);
    expect_error("x,z\n0,5300\n0.25,1e999\n0.5,5302\n0.75,5300\n", &["line 3", "'1e999'", "not finite"]);
    expect_error("x\tz\n0\t5300\n0.25\t5301\n0.5\n0.75\t5300\n", &["line 4", "1 column", "delimiter tab"]);
    expect_error("3,5300\n2.75,5301\n2.5,5302\n2.6,5300\n2.25,5300\n", &["line 4", "goes back"]);
    expect_error("x;z\n0,0;5300\n0,25;53,0,1\n0,5;5302\n0,75;5300\n", &["line 3", "'53,0,1'"]);
}

#[test]
fn contradictory_settings_are_refused() {
    let text = "x,z\n0,1\n1,2\n2,3\n3,4\n";
    let same = ImportSettings {
        chainage_column: Some(ColumnRef::Index(1)),
        height_column: Some(ColumnRef::Index(1)),
        ..Default::default()
    };
    let e = import_text("s.csv", text, &same).unwrap_err().to_string();
    assert!(e.contains("chainage and height both column 2"), "{e}");
    let negative_gap = ImportSettings { max_gap_m: -1.0, ..Default::default() };
    let e = import_text("s.csv", text, &negative_gap).unwrap_err().to_string();
    assert!(e.contains("longest gap to interpolate -1"), "{e}");
    let nan_gap = ImportSettings { max_unmeasured_m: f64::NAN, ..Default::default() };
    let e = import_text("s.csv", text, &nan_gap).unwrap_err().to_string();
    assert!(e.contains("longest unmeasured gap to fill NaN"), "{e}");
}

#[test]
fn bad_settings_and_bad_bytes_are_refused_with_reasons() {
    let e = import_text(
        "s.csv",
        "x,z\n0,1\n1,2\n2,3\n3,4\n",
        &ImportSettings { height_column: Some(ColumnRef::Index(5)), ..Default::default() },
    );
    assert!(matches!(e, Err(ImportError::NoSuchColumn { column: 6, available: 2, .. })), "{e:?}");
    let e =
        import_text("s.csv", "x,z\n0,1\n1,2\n2,3\n3,4\n", &ImportSettings { dx_m: Some(-1.0), ..Default::default() });
    assert!(e.unwrap_err().to_string().contains("sampling interval -1"));
    let e = cwi_lab::io::decode_text("b.csv", b"x,z\n0,1\n\xff\xfe,2\n").unwrap_err();
    assert_eq!(e, ImportError::NotText { file: "b.csv".into(), line: 3, byte_offset: 8 });
    assert!(cwi_lab::io::decode_text("bom.csv", b"\xEF\xBB\xBFx,z\n").unwrap().starts_with("x,z"));
}

mod never_panics {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

        #[test]
        fn arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
            if let Ok(text) = cwi_lab::io::decode_text("fuzz", &bytes) {
                let _ = import(&text);
            }
        }

        #[test]
        fn arbitrary_number_like_text(text in "[0-9,;.\\t \\n#%eE+-]{0,300}") {
            let _ = import(&text);
        }

        #[test]
        fn every_clean_record_imports(n in 4usize..200, dx in 0.05f64..2.0, seed in 0u64..1000) {
            let text: String = (0..n)
                .map(|i| format!("{},{}\n", i as f64 * dx, 5300.0 + ((i as u64 * 7919 + seed) % 97) as f64))
                .collect();
            let r = import(&text).unwrap();
            prop_assert_eq!(r.report.samples, n);
        }
    }
}
