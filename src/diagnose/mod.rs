//! The residual loop (the mission's last part): given a measured record and the line's declared design,
//! predict the record with the model, find the residual at three levels (between the dropper points, at the
//! dropper points, in the spectrum), trace it to physical effects the model lacks, add them, and report the
//! error before and after, naming as unexplained what no effect explains.
//!
//! The stages, one file each: [`prepare`] (despike, overlaps, tension sections, noise), [`layout`] (span,
//! dropper pattern and every point, found in the record), [`consistency`] (where that layout holds: a stretch
//! with another layout is left out, said so, and the rest diagnosed), [`line`] and [`geometry`] (the base model's
//! prediction between the points and the effects' regressors), [`points`] (the dropper-point level),
//! [`spectrum`] (the spectrum level), [`effects`] (the catalogue), [`select`] (what is claimed and why),
//! [`structure`] (what stays unexplained), [`model`] (the corrected model as a file), [`report`].
//! [`synth`] makes the measured records the tests diagnose.

pub mod consistency;
pub mod effects;
pub mod geometry;
pub mod kinks;
pub mod layout;
pub mod line;
pub mod lsq;
pub mod model;
pub mod noise;
pub mod points;
pub mod prepare;
pub mod report;
pub mod select;
pub mod spectrum;
pub mod structure;
pub mod synth;
pub mod wire;

use serde::{Deserialize, Serialize};

use crate::catenary::CatenaryDesign;
use crate::dynamics::{simulate_design, DynamicsSettings, Pantograph, Uplift};
use crate::io::Record;
use crate::limits::{self, Limit, OutOfRange};
use effects::{Found, Kind, Level};
use geometry::Geometry;
use layout::{find_layout, LayoutSettings, LineLayout, PointKind};
use line::{fit_heights, Trace};
use model::{corrected_design, declared_presag_at, CorrectedModel, Deterministic, MeasurementCorrection};
use points::{select_points, PointHeights};
use report::{ForceComparison, ForceFigures, LayoutReport, LevelError, Report, ResidualTrace};
use select::{select_geometry, SelectSettings, Selection, Site};

/// Why a record cannot be diagnosed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DiagnoseError {
    #[error("the record is {length_m:.1} m long; at least {needed_m:.0} m (a few spans) are needed")]
    TooShort { length_m: f64, needed_m: f64 },
    #[error("{what}")]
    NoPattern { what: &'static str },
    #[error("{what}")]
    LayoutVaries { what: String },
    #[error("the design does not fit the record: {what}")]
    Design { what: String },
    #[error("diagnosis settings: {0}")]
    Settings(#[from] OutOfRange),
    #[error("the declared design: {0}")]
    InvalidDesign(#[from] crate::catenary::DesignError),
}

impl DiagnoseSettings {
    /// Every setting against the range it can be used in (a worker gets them as JSON from anywhere).
    pub fn check(&self) -> Result<(), OutOfRange> {
        let within = |quantity: &'static str, unit: &'static str, value: f64, min: f64, max: f64| {
            Limit { quantity, unit, min, max, reason: "the range a diagnosis is made for" }.check(value).map(|_| ())
        };
        let l = &self.layout;
        within("kink filter half width", "m", l.kink_half_width_m, 0.25, 20.0)?;
        within("shortest dropper interval", "m", l.interval_range_m.0, 1.0, 30.0)?;
        within("longest dropper interval", "m", l.interval_range_m.1, l.interval_range_m.0, 30.0)?;
        within("shortest span", "m", l.span_range_m.0, 10.0, 200.0)?;
        within("longest span", "m", l.span_range_m.1, l.span_range_m.0, 200.0)?;
        within("spans per block", "", l.block_spans as f64, 1.0, 100.0)?;
        within("least held significance", "", l.min_held_significance, 0.0, 1e3)?;
        within("support search", "m", l.support_search_m, 0.01, 10.0)?;
        within("span prior deviation", "m", l.span_sigma_m, 1e-3, 10.0)?;
        let t = &self.select;
        for (quantity, value) in [
            ("global t threshold", t.t_global),
            ("local t threshold", t.t_local),
            ("tension margin", t.tension_margin),
            ("least mass", t.mass_min_kg),
            ("least mass score", t.mass_min_score),
            ("least oscillation", t.oscillation_min_m),
            ("least line ratio", t.oscillation_min_ratio),
            ("least pre-sag", t.presag_min_m),
            ("least registration offset", t.registration_min_m),
        ] {
            within(quantity, "", value, 0.0, 1e6)?;
        }
        limits::check_count(
            "speeds",
            self.speeds_kmh.len().max(1) as u64,
            limits::MAX_SPEEDS as u64,
            "contact-force runs",
        )?;
        self.pantograph.validate().map_err(|e| OutOfRange {
            quantity: "pantograph".into(),
            value: e.to_string(),
            range: "a valid pantograph".into(),
            reason: "the contact-force comparison runs it".into(),
        })?;
        Ok(())
    }
}

/// Settings of a diagnosis; `Default` is what `cwi diagnose` does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DiagnoseSettings {
    pub layout: LayoutSettings,
    pub select: SelectSettings,
    /// The pantograph and speeds of the contact-force comparison; none when `contact_force` is false.
    pub pantograph: Pantograph,
    pub speeds_kmh: Vec<f64>,
    pub contact_force: bool,
}

impl Default for DiagnoseSettings {
    fn default() -> Self {
        DiagnoseSettings {
            layout: LayoutSettings::default(),
            select: SelectSettings::default(),
            pantograph: Pantograph::preset("dsa380").expect("a built-in preset parses"),
            speeds_kmh: vec![300.0, 350.0],
            contact_force: true,
        }
    }
}

/// A diagnosis: the report, the corrected model, and the residual along the record.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnosis {
    pub report: Report,
    pub model: CorrectedModel,
    pub trace: ResidualTrace,
}

/// The points the record shows the wire held at: every layout point unless its force is far below what its
/// position in the pattern holds elsewhere (under 0.35 of that position's median force and more than five
/// robust deviations below it): a missing dropper's force is about zero; a platform's oscillation spreads
/// every position's forces widely and so keeps them all held until it is taken out.
fn held_points(forces: &[f64], positions: &[usize]) -> Vec<bool> {
    let p = positions.iter().copied().max().map_or(0, |m| m + 1);
    let stats: Vec<(f64, f64)> = (0..p)
        .map(|q| {
            let mut v: Vec<f64> =
                forces.iter().zip(positions).filter(|(f, &pp)| pp == q && f.is_finite()).map(|(f, _)| *f).collect();
            if v.is_empty() {
                return (f64::NAN, f64::NAN);
            }
            v.sort_by(f64::total_cmp);
            let median = v[v.len() / 2];
            let mut dev: Vec<f64> = v.iter().map(|x| (x - median).abs()).collect();
            dev.sort_by(f64::total_cmp);
            (median, 1.4826 * dev[dev.len() / 2])
        })
        .collect();
    forces
        .iter()
        .zip(positions)
        .map(|(&f, &q)| {
            let (median, spread) = stats[q];
            !(f.is_finite() && median.is_finite() && f < 0.35 * median && f < median - 5.0 * spread)
        })
        .collect()
}

/// One pass of the geometry level over `z` (the record, or the record less what the measurement added).
struct Pass {
    layout: LineLayout,
    knots: Vec<f64>,
    kinds: Vec<PointKind>,
    held: Vec<bool>,
}

/// The layout of `z`, its points and which of them hold the wire; an odd span's inside is left out of `p`
/// from here on, as an overlap's is (its droppers are not the pattern's).
fn layout_pass(
    z: &[f64],
    p: &mut prepare::Prepared,
    marks: Option<&[f64]>,
    w: f64,
    tension: f64,
    settings: &DiagnoseSettings,
) -> Result<Pass, DiagnoseError> {
    let layout = find_layout(z, &p.valid, p.x0, p.dx, marks, w / tension, p.resampled_noise_m, &settings.layout)?;
    for &(a, b) in &layout.odd_spans_m {
        layout::leave_out_between(&mut p.valid, p.x0, p.dx, a, b);
    }
    let knots: Vec<f64> = layout.points.iter().map(|q| q.x_m).collect();
    let kinds: Vec<PointKind> = layout.points.iter().map(|q| q.kind).collect();
    let trace = Trace { z, valid: &p.valid, x0: p.x0, dx: p.dx };
    let forces = fit_heights(&trace, &knots, w / tension).with_forces(w, tension).force_n;
    let positions: Vec<usize> = kinds.iter().map(|&k| PointHeights::position_of(k)).collect();
    let mut held = held_points(&forces, &positions);
    // The record's first and last points have no force estimate: held.
    if let Some(h) = held.first_mut() {
        *h = true;
    }
    if let Some(h) = held.last_mut() {
        *h = true;
    }
    Ok(Pass { layout, knots, kinds, held })
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.filter(|x| x.is_finite()).fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    if n > 0 {
        (s / n as f64).sqrt()
    } else {
        f64::NAN
    }
}

/// The sections' claimed tensions, averaged over the record by length, or the declared one.
fn record_tension(sel: &Selection, g: &Geometry) -> f64 {
    let n = g.trace.z.len() as f64;
    let claimed: Vec<(f64, f64)> = sel
        .terms
        .iter()
        .zip(&sel.coefs)
        .filter(|(t, _)| t.kind == Kind::Tension)
        .map(|(t, c)| (t.reach.len() as f64, g.tension / (1.0 + c[0])))
        .collect();
    let covered: f64 = claimed.iter().map(|c| c.0).sum();
    (claimed.iter().map(|(l, t)| l * t).sum::<f64>() + (n - covered).max(0.0) * g.tension) / n.max(1.0)
}

/// The oscillation the measurement added, per sample (zeros if none claimed).
fn oscillation_of(sel: &Selection, g: &Geometry) -> Option<(Vec<f64>, MeasurementCorrection)> {
    sel.terms.iter().zip(&sel.coefs).find(|(t, _)| t.kind == Kind::PlatformOscillation).map(|(t, c)| {
        let Site::Wavelength(w) = t.site else { unreachable!("an oscillation term is at a wavelength") };
        let values: Vec<f64> = (0..g.trace.z.len()).map(|i| c[0] * t.columns[0][i] + c[1] * t.columns[1][i]).collect();
        (
            values,
            MeasurementCorrection::PlatformOscillation {
                wavelength_m: w,
                amplitude_m: c[0].hypot(c[1]),
                phase_rad: libm::atan2(c[1], c[0]),
            },
        )
    })
}

/// Diagnoses `record` against the declared `design`. Where the record's layout changes (see
/// [`consistency`]), the longest stretch that follows one layout is diagnosed and the rest named as left out
/// (an unexplained `layout_change` for each stretch with another layout, `left_out_m` in the report).
pub fn diagnose(
    record: &Record,
    design: &CatenaryDesign,
    settings: &DiagnoseSettings,
) -> Result<Diagnosis, DiagnoseError> {
    settings.check()?;
    design.validate()?;
    // The contact force once, on the stretch chosen.
    let stretch_settings = DiagnoseSettings { contact_force: false, ..settings.clone() };
    let Stretch { diagnosis: mut d, window, notes, .. } =
        diagnose_window(record, 0..record.cwi_m.len(), design, &stretch_settings, 0)?;
    note_left_out(&mut d.report, record, &window, &notes);
    if settings.contact_force {
        d.report.contact_force = contact_force(design, &d.model.design, settings);
    }
    Ok(*d)
}

/// Levels of stretches diagnosed before the diagnosis gives up: the record, the two sides of its largest
/// layout change, and theirs.
const MAX_LAYOUT_DEPTH: usize = 3;

/// Why a stretch of the record was left out on the way to the one diagnosed.
enum LayoutNote {
    /// A break found, with the layout it broke and the stretch that layout was laid over, m.
    Broke(consistency::Break, LineLayout, (f64, f64)),
    /// No one layout held over `laid_m` (the best found, `layout`, had only `held_share` of its points in the
    /// median span holding); `from_m`-`to_m` lies beyond the stretch diagnosed, with `own` the layout found on
    /// the other half where one was (its stretch from and to, m; span, m; droppers a span).
    Split { from_m: f64, to_m: f64, layout: LineLayout, held_share: f64, laid_m: (f64, f64), own: Option<OwnLayout> },
}

/// The layout found on a stretch that was not kept: where (m) and what (span m, droppers a span).
type OwnLayout = ((f64, f64), f64, usize);

/// A stretch of the record diagnosed on one layout.
struct Stretch {
    diagnosis: Box<Diagnosis>,
    /// Its samples in the whole record.
    window: std::ops::Range<usize>,
    /// The layout changes cut at on the way to it, outermost first.
    notes: Vec<LayoutNote>,
}

/// The diagnosis of samples `window` of `record`, or of the longest stretch in it that one layout holds on:
/// cut at the break with the most breaking spans, the stretches either side (a span short of it: a span beside
/// a breaking one may be partly of the other layout while showing no stray kink) are each diagnosed anew with a
/// layout of their own, grown back toward the break while that layout still holds, and the longer is kept.
/// Smaller breaks are not cut at directly: a layout laid over two layouts is pulled off for several spans near
/// the change, and the stretch's own layout may hold there.
fn diagnose_window(
    record: &Record,
    window: std::ops::Range<usize>,
    design: &CatenaryDesign,
    settings: &DiagnoseSettings,
    depth: usize,
) -> Result<Stretch, DiagnoseError> {
    let part = record.window(window.clone());
    let (layout, breaks) = match diagnose_part(&part, design, settings)? {
        Part::Done(diagnosis, _) => return Ok(Stretch { diagnosis, window, notes: Vec::new() }),
        Part::Nowhere { layout, held_share } => {
            let nowhere = DiagnoseError::LayoutVaries {
                what: format!(
                    "no one layout holds on {:.0}-{:.0} m: the best found ({:.2} m spans, {} droppers a span) leaves the \
                     median span with only {:.0} % of its points holding the wire's weight (a line's droppers hold it \
                     at nearly all), and neither half of it holds one layout for {MIN_LAYOUT_SPANS} spans; the spans or \
                     the dropper pattern vary along the record",
                    part.x0_m,
                    part.x0_m + part.length_m(),
                    layout.span_m,
                    layout.droppers_per_span,
                    100.0 * held_share
                ),
            };
            return split_in_halves(record, window, design, settings, depth, layout, held_share).ok_or(nowhere);
        }
        Part::Breaks { layout, breaks } => (layout, breaks),
    };
    let refused = || {
        DiagnoseError::LayoutVaries {
        what: format!(
            "on {:.0}-{:.0} m the layout found ({:.2} m spans, {} droppers a span) does not hold where the record shows \
             held points it has none for ({}), and no stretch of {MIN_LAYOUT_SPANS} spans or more beside them holds one \
             layout; the spans or the dropper pattern vary along the record",
            part.x0_m,
            part.x0_m + part.length_m(),
            layout.span_m,
            layout.droppers_per_span,
            breaks.iter().map(|b| format!("{:.0}-{:.0} m", b.from_m, b.to_m)).collect::<Vec<_>>().join(", ")
        ),
    }
    };
    let Some(worst) = breaks.iter().max_by_key(|b| b.breaking) else { return Err(refused()) };
    if depth + 1 >= MAX_LAYOUT_DEPTH {
        return Err(refused());
    }
    let x_of = |x: f64| (((x - record.x0_m) / record.dx_m).round().max(0.0) as usize).min(record.cwi_m.len());
    let span = ((layout.span_m / record.dx_m).round() as usize).max(1);
    let least = MIN_LAYOUT_SPANS * span;
    let (cut_from, cut_to) =
        (x_of(worst.from_m).clamp(window.start, window.end), (x_of(worst.to_m) + 1).clamp(window.start, window.end));
    let before = window.start..cut_from.saturating_sub(span).max(window.start);
    let after = (cut_to + span).min(window.end)..window.end;
    let mut best: Option<Stretch> = None;
    // Where each side's own layout was found to hold, grown: the break lies between.
    let mut named = worst.clone();
    for (side, toward_end) in [(before, true), (after, false)] {
        if side.len() < least {
            continue;
        }
        // A side that cannot be diagnosed (too short, no pattern, no one layout) is simply not the one kept.
        let Ok(found) = diagnose_window(record, side, design, settings, depth + 1) else { continue };
        let limit = if toward_end { cut_to } else { cut_from };
        let found = grow(record, design, settings, found, toward_end, limit, span);
        if toward_end {
            named.from_m = named.from_m.max(record.x_m(found.window.end.saturating_sub(1)));
        } else {
            named.to_m = named.to_m.min(record.x_m(found.window.start));
        }
        if best.as_ref().is_none_or(|b| found.window.len() > b.window.len()) {
            best = Some(found);
        }
    }
    let mut kept = best.ok_or_else(refused)?;
    // Both sides grown over it: what the first layout broke on holds one layout after all.
    if named.from_m < named.to_m {
        kept.notes.insert(0, LayoutNote::Broke(named, layout, (part.x0_m, part.x0_m + part.length_m())));
    }
    Ok(kept)
}

/// The diagnosis of `window` of `record` where no one layout holds on all of it (`layout`, the best found, had
/// `held_share` of its points holding in the median span): each half diagnosed anew (a half of one layout, or
/// one with a break its own layout finds and cuts at), grown toward the window's other end while its layout
/// holds, and the longer kept; the rest is named as left out, with the other half's own layout where one was
/// found. Two stretches of 50 m and 60 m spans, 1.5 km each (`tests/sweep/line_record.py`), laid out as one
/// gave 59.56 m spans with 11 droppers, only 67 % of them holding, and the record was refused whole. None when
/// neither half holds one.
fn split_in_halves(
    record: &Record,
    window: std::ops::Range<usize>,
    design: &CatenaryDesign,
    settings: &DiagnoseSettings,
    depth: usize,
    layout: LineLayout,
    held_share: f64,
) -> Option<Stretch> {
    if depth + 1 >= MAX_LAYOUT_DEPTH {
        return None;
    }
    let samples = |span_m: f64| ((span_m / record.dx_m).round() as usize).max(1);
    let mid = window.start + window.len() / 2;
    let mut found: Vec<(Stretch, bool)> = Vec::new();
    for (side, toward_end) in [(window.start..mid, true), (mid..window.end, false)] {
        if side.len() < MIN_LAYOUT_SPANS * samples(layout.span_m) {
            continue;
        }
        let Ok(stretch) = diagnose_window(record, side, design, settings, depth + 1) else { continue };
        let span = samples(stretch.diagnosis.report.layout.span_m);
        let limit = if toward_end { window.end } else { window.start };
        found.push((grow(record, design, settings, stretch, toward_end, limit, span), toward_end));
    }
    let longest = (0..found.len()).max_by_key(|&i| found[i].0.window.len())?;
    let (mut kept, toward_end) = found.remove(longest);
    let own = found.first().map(|(s, _)| {
        let layout = &s.diagnosis.report.layout;
        (
            (record.x_m(s.window.start), record.x_m(s.window.end.saturating_sub(1))),
            layout.span_m,
            layout.droppers_per_span,
        )
    });
    let (from_m, to_m) = if toward_end {
        (record.x_m(kept.window.end.saturating_sub(1)), record.x_m(window.end.saturating_sub(1)))
    } else {
        (record.x_m(window.start), record.x_m(kept.window.start))
    };
    if to_m - from_m > 0.5 * record.dx_m {
        let laid_m = (record.x_m(window.start), record.x_m(window.end.saturating_sub(1)));
        kept.notes.insert(0, LayoutNote::Split { from_m, to_m, layout, held_share, laid_m, own });
    }
    Some(kept)
}

/// `stretch` grown a whole span at a time toward `limit` (a sample of the whole record: its end grows when
/// `toward_end`, else its start), as far as a diagnosis of the grown window holds one layout with no stray
/// held-point kink in what it gained (bisection: one diagnosis per halving), less a span, as at the cut: the
/// first droppers of a longer span stand within a metre of a shorter span's, so the span the other layout
/// begins in can hold without a stray kink.
fn grow(
    record: &Record,
    design: &CatenaryDesign,
    settings: &DiagnoseSettings,
    stretch: Stretch,
    toward_end: bool,
    limit: usize,
    span: usize,
) -> Stretch {
    let w = stretch.window.clone();
    let room = if toward_end { limit.saturating_sub(w.end) } else { w.start.saturating_sub(limit) };
    let extended = |k: usize| {
        if toward_end {
            w.start..(w.end + k * span).min(limit)
        } else {
            w.start.saturating_sub(k * span).max(limit)..w.end
        }
    };
    let holds = |k: usize| -> Option<Box<Diagnosis>> {
        let window = extended(k);
        let (from, to) = (record.x_m(window.start), record.x_m(window.end.saturating_sub(1)));
        let gained =
            |x: f64| if toward_end { x > record.x_m(w.end) && x <= to } else { x < record.x_m(w.start) && x >= from };
        match diagnose_part(&record.window(window), design, settings) {
            Ok(Part::Done(diagnosis, stray_m)) if !stray_m.iter().any(|&x| gained(x)) => Some(diagnosis),
            _ => None,
        }
    };
    let (mut lo, mut hi) = (0, room / span);
    let mut at_lo: Option<Box<Diagnosis>> = None;
    while lo < hi {
        let mid = (lo + hi).div_ceil(2);
        match holds(mid) {
            Some(d) => {
                lo = mid;
                at_lo = Some(d);
            }
            None => hi = mid - 1,
        }
    }
    let keep = lo.saturating_sub(1);
    if keep == 0 {
        return stretch;
    }
    // The window a span short of the farthest that held: diagnosed again (it held as part of a longer one).
    match if keep == lo { at_lo } else { holds(keep) } {
        Some(diagnosis) => Stretch { diagnosis, window: extended(keep), notes: stretch.notes },
        None => stretch,
    }
}

/// The fewest spans of one layout a diagnosis is made on.
pub const MIN_LAYOUT_SPANS: usize = 8;

/// One stretch's diagnosis, or where its layout does not hold.
enum Part {
    /// The diagnosis, and the chainages of stray held-point kinks in single spans (m).
    Done(Box<Diagnosis>, Vec<f64>),
    Breaks {
        layout: LineLayout,
        breaks: Vec<consistency::Break>,
    },
    Nowhere {
        layout: LineLayout,
        held_share: f64,
    },
}

/// The report of a diagnosis made on `window` of `record`: what was left out and why.
fn note_left_out(report: &mut Report, record: &Record, window: &std::ops::Range<usize>, notes: &[LayoutNote]) {
    let (start, end) = (record.x_m(window.start), record.x_m(window.end.saturating_sub(1)));
    let (first, last) = (record.x0_m, record.x_m(record.cwi_m.len().saturating_sub(1)));
    report.left_out_m = [(first, start), (end, last)].into_iter().filter(|(a, b)| b - a > 0.5 * record.dx_m).collect();
    for note in notes {
        let (from_m, to_m, note) = match note {
            LayoutNote::Broke(b, layout, (laid_from, laid_to)) => {
                let inside: Vec<f64> = b.kinks_m.iter().copied().filter(|x| (b.from_m..=b.to_m).contains(x)).collect();
                let shown: Vec<String> = inside.iter().take(8).map(|x| format!("{x:.1}")).collect();
                let note = format!(
                    "the layout found over {laid_from:.0}-{laid_to:.0} m ({:.2} m spans, {} droppers) does not hold here: the \
                     record shows the wire held at {} places where it has no point, at {}{} m; another span or dropper \
                     pattern lies in this stretch (its edges are known to a span or two); left out of the diagnosis",
                    layout.span_m,
                    layout.droppers_per_span,
                    inside.len(),
                    shown.join(", "),
                    if inside.len() > shown.len() { ", ..." } else { "" }
                );
                (b.from_m, b.to_m, note)
            }
            LayoutNote::Split { from_m, to_m, layout, held_share, laid_m: (laid_from, laid_to), own } => {
                let own = match own {
                    Some(((a, b), span, droppers)) => {
                        format!("laid out alone, {a:.0}-{b:.0} m of it has {span:.2} m spans with {droppers} droppers")
                    }
                    None => "laid out alone, no one layout was found on it".to_owned(),
                };
                let note = format!(
                    "no one layout holds over {laid_from:.0}-{laid_to:.0} m (the best found, {:.2} m spans with {} droppers, has \
                     only {:.0} % of its points holding the wire's weight in the median span); the diagnosis is of the \
                     longest stretch one layout holds on, and this one, beyond it, is left out: {own} (its edge is known to a \
                     span or two)",
                    layout.span_m,
                    layout.droppers_per_span,
                    100.0 * held_share
                );
                (*from_m, *to_m, note)
            }
        };
        report.unexplained.push(structure::Unexplained {
            level: Level::Geometry,
            locations_m: vec![from_m, to_m],
            peak_mm: f64::NAN,
            peak_at_m: f64::NAN,
            rms_mm: f64::NAN,
            wavelength_m: None,
            shape: "layout_change".to_owned(),
            note,
        });
    }
}

/// Diagnoses one stretch of a record, unless its layout does not hold on all of it.
fn diagnose_part(record: &Record, design: &CatenaryDesign, settings: &DiagnoseSettings) -> Result<Part, DiagnoseError> {
    let mut p = prepare::prepare(record);
    let w = design.contact_wire.weight_per_length();
    let declared_tension = design.contact_wire.tension;
    let marks = record.support_marks_m();
    let marks = marks.as_deref().filter(|m| m.len() >= 2);

    // The geometry level in passes: each pass lays the record out again with what the last one found (the
    // tension for the sag, the platform's oscillation taken out), until the claims stop changing.
    let mut z_for_layout = p.z.clone();
    let mut layout_tension = declared_tension;
    let mut first_base: Option<(Vec<f64>, Pass)> = None;
    let mut last: Option<(Pass, Selection, Vec<f64>, f64)> = None;
    let mut last_amplitude: Option<f64> = None;
    for _ in 0..3 {
        let pass = layout_pass(&z_for_layout, &mut p, marks, w, layout_tension, settings)?;
        let trace = Trace { z: &p.z, valid: &p.valid, x0: p.x0, dx: p.dx };
        let g =
            Geometry::new(trace, pass.knots.clone(), pass.held.clone(), w, declared_tension, &pass.layout.supports_m);
        let systematic = structure::Systematic::new(p.z.len(), p.dx, p.noise_m, |noise| g.project(noise));
        let sel =
            select_geometry(&g, &pass.kinds, &p.sections, p.noise_m, pass.layout.span_m, &systematic, &settings.select);
        if first_base.is_none() {
            let base = g.predict(&[], &[]).residual;
            first_base = Some((
                base,
                Pass {
                    layout: pass.layout.clone(),
                    knots: pass.knots.clone(),
                    kinds: pass.kinds.clone(),
                    held: pass.held.clone(),
                },
            ));
        }
        let tension_now = record_tension(&sel, &g);
        let oscillation = oscillation_of(&sel, &g);
        let next_z = match &oscillation {
            Some((o, _)) => p.z.iter().zip(o).map(|(z, o)| z - o).collect(),
            None => p.z.clone(),
        };
        // The oscillation's amplitude, when one is claimed: a layout laid over it takes part of it into the
        // held points' places, so the next pass (laid out with it taken out) sees more of it.
        let amplitude = oscillation
            .as_ref()
            .map(|(_, MeasurementCorrection::PlatformOscillation { amplitude_m, .. })| *amplitude_m);
        let changed = (tension_now - layout_tension).abs() > 0.005 * declared_tension
            || match (amplitude, last_amplitude) {
                (Some(a), Some(b)) => (a - b).abs() > 0.05 * b,
                (a, b) => a.is_some() != b.is_some(),
            };
        last_amplitude = amplitude;
        last = Some((pass, sel, std::mem::take(&mut z_for_layout), layout_tension));
        // The next pass would lay the record out from the same tension and record: the same pass again.
        if !changed {
            break;
        }
        layout_tension = tension_now;
        z_for_layout = next_z;
    }
    let (pass, sel, laid_on, laid_at) = last.expect("at least one pass");
    let stray = match consistency::layout_holds(
        &laid_on,
        &p.valid,
        p.x0,
        p.dx,
        &pass.layout,
        w,
        laid_at,
        p.noise_m,
        &settings.layout,
    ) {
        consistency::Holds::Everywhere { stray_m } => stray_m,
        consistency::Holds::Except(breaks) => return Ok(Part::Breaks { layout: pass.layout, breaks }),
        consistency::Holds::Nowhere { held_share } => return Ok(Part::Nowhere { layout: pass.layout, held_share }),
    };
    let (base_residual, base_pass) = first_base.expect("at least one pass");
    let trace = Trace { z: &p.z, valid: &p.valid, x0: p.x0, dx: p.dx };
    let g = Geometry::new(trace, pass.knots.clone(), pass.held.clone(), w, declared_tension, &pass.layout.supports_m);
    let systematic = structure::Systematic::new(p.z.len(), p.dx, p.noise_m, |noise| g.project(noise));
    // The last pass's claims over the record, judged by the misfit they leave.
    let sel = select::judge_misfit(&g, sel, p.noise_m, &systematic, &settings.select);
    let columns: Vec<Vec<f64>> = sel.terms.iter().flat_map(|t| t.columns.clone()).collect();
    let coefs: Vec<f64> = sel.coefs.iter().flatten().copied().collect();
    let final_prediction = g.predict(&columns, &coefs);
    let oscillation = oscillation_of(&sel, &g);

    // The dropper-point level, on the final heights at the held points (less the measurement's oscillation).
    let held_idx: Vec<usize> = (0..pass.knots.len()).filter(|&k| pass.held[k]).collect();
    let osc_at = |x: f64| -> f64 {
        oscillation.as_ref().map_or(0.0, |(o, _)| {
            let i = (((x - p.x0) / p.dx).round().max(0.0) as usize).min(o.len().saturating_sub(1));
            o[i]
        })
    };
    let heights: Vec<f64> =
        final_prediction.heights.iter().zip(&held_idx).map(|(h, &k)| h - osc_at(pass.knots[k])).collect();
    let points = PointHeights {
        x: held_idx.iter().map(|&k| pass.knots[k]).collect(),
        h: heights.clone(),
        position: held_idx.iter().map(|&k| PointHeights::position_of(pass.kinds[k])).collect(),
        in_span: held_idx.iter().map(|&k| pass.layout.points[k].in_span).collect(),
        span: held_idx.iter().map(|&k| pass.layout.points[k].span).collect(),
        positions: pass.layout.droppers_per_span + 1,
        span_m: pass.layout.span_m,
    };
    let declared_heights: Vec<f64> = points
        .in_span
        .iter()
        .zip(&points.position)
        .map(|(&u, &q)| if q == 0 { 0.0 } else { -declared_presag_at(design, u) })
        .collect();
    let point_sel = select_points(&points, &declared_heights, &settings.select);

    // The spectrum level: the CUE from the base model's heights, and from the final heights less the
    // deterministic profile.
    let base_heights: Vec<(f64, f64)> = {
        let g0 = Geometry::new(
            trace,
            base_pass.knots.clone(),
            base_pass.held.clone(),
            w,
            declared_tension,
            &base_pass.layout.supports_m,
        );
        let h = g0.predict(&[], &[]).heights;
        base_pass.knots.iter().zip(&base_pass.held).filter(|(_, h)| **h).map(|(x, _)| *x).zip(h).collect()
    };
    let profile = |u: f64, q: usize| -> f64 {
        let presag = -point_sel.presag_m * 4.0 * u * (1.0 - u);
        let registration = if q == 0 { point_sel.registration_m } else { 0.0 };
        presag + registration
    };
    let final_heights: Vec<(f64, f64)> = (0..points.x.len())
        .map(|k| (points.x[k], points.h[k] - profile(points.in_span[k], points.position[k]) - declared_heights[k]))
        .collect();
    // Across an unmeasured gap the CUE would join held points nothing measured: it runs stretch by stretch.
    let stretches = p.measured_stretches();
    let spectrum_before = spectrum::spectrum_level(
        &spectrum::cue(p.x0, p.dx, &base_heights, &stretches),
        p.dx,
        pass.layout.span_m,
        pass.layout.dropper_interval_m,
    );
    let spectrum_after = spectrum::spectrum_level(
        &spectrum::cue(p.x0, p.dx, &final_heights, &stretches),
        p.dx,
        pass.layout.span_m,
        pass.layout.dropper_interval_m,
    );

    // What stays unexplained.
    let inflation = select::inflation(&final_prediction.residual);
    let mut unexplained = structure::standing_out(&final_prediction.residual, p.x0, p.dx, p.noise_m, inflation);
    // A line left in the geometry residual, named and not claimed: the catalogue's oscillation is steady, so
    // one whose amplitude or wavelength drifts along the record leaves its sidebands, and a periodic profile
    // of the wire no entry carries leaves its line.
    if let Some(u) = residual_line(&final_prediction.residual, p.x0, p.dx, settings.select.oscillation_min_ratio) {
        unexplained.push(u);
    }
    // A claimed tension that differs between its section's halves: the claim is their mean.
    unexplained.extend(sel.varying.iter().cloned());
    if point_sel.after.p_value < 1e-4 && point_sel.after.excess_rms_m > 1e-3 {
        unexplained.push(structure::Unexplained {
            level: Level::DropperPoints,
            locations_m: Vec::new(),
            peak_mm: 1e3 * point_sel.after.mean_m.iter().copied().filter(|v| v.is_finite()).fold(0.0, |m: f64, v| if v.abs() > m.abs() { v } else { m }),
            peak_at_m: f64::NAN,
            rms_mm: 1e3 * point_sel.after.excess_rms_m,
            wavelength_m: Some(pass.layout.span_m),
            shape: "span_periodic_profile".to_owned(),
            note: format!(
                "the dropper points' heights by position in the span (support first) stay {:?} mm, chi-square p = {:.1e}",
                point_sel.after.mean_m.iter().map(|v| (v * 1e4).round() / 10.0).collect::<Vec<_>>(),
                point_sel.after.p_value
            ),
        });
    }
    if let Some(after) = &spectrum_after {
        for line in after.lines.iter().filter(|l| l.tied_to == "none").take(3) {
            unexplained.push(structure::Unexplained {
                level: Level::Spectrum,
                locations_m: Vec::new(),
                peak_mm: f64::NAN,
                peak_at_m: f64::NAN,
                rms_mm: f64::NAN,
                wavelength_m: Some(line.wavelength_m),
                shape: "spectral_line".to_owned(),
                note: format!(
                    "a line at {:.2} m standing {:.0} times over the band fit, tied to no span or dropper interval",
                    line.wavelength_m, line.ratio
                ),
            });
        }
    }

    // Errors at the three levels. Geometry: the residual's systematic RMS (its running mean over two metres,
    // less the noise's share).
    let (raw_before, raw_after) = (rms(base_residual.iter().copied()), rms(final_prediction.residual.iter().copied()));
    let whole = 0..p.z.len();
    let geometry_error = LevelError {
        measure: "systematic RMS of the residual (2 m mean, noise out)".to_owned(),
        before: 1e3 * systematic.rms(&base_residual, whole.clone()),
        after: 1e3 * systematic.rms(&final_prediction.residual, whole),
        unit: "mm".to_owned(),
    };
    let points_error = LevelError {
        measure: "RMS of the folded point heights over their noise".to_owned(),
        before: point_sel.before.excess_rms_m * 1e3,
        after: point_sel.after.excess_rms_m * 1e3,
        unit: "mm".to_owned(),
    };
    let spectrum_error = LevelError {
        measure: "mean over the bands of RMS log10(Welch / fit)".to_owned(),
        before: spectrum_before.as_ref().map_or(f64::NAN, |s| s.log10_rms),
        after: spectrum_after.as_ref().map_or(f64::NAN, |s| s.log10_rms),
        unit: "decades".to_owned(),
    };
    let mut effects: Vec<Found> = sel.found.clone();
    effects.extend(point_sel.found.iter().cloned());
    let primary_level = effects
        .iter()
        .max_by(|a, b| {
            (a.local_error_before_mm - a.local_error_after_mm)
                .total_cmp(&(b.local_error_before_mm - b.local_error_after_mm))
        })
        .map_or(Level::Geometry, |f| f.level);
    let (rms_before_mm, rms_after_mm) = match primary_level {
        Level::DropperPoints => (points_error.before, points_error.after),
        _ => (geometry_error.before, geometry_error.after),
    };

    // A design whose contact wire the record cannot hang from: the sag asks for a tension far from the
    // declared one (a wire of another mass per length, a tension in kN given as N).
    for f in effects.iter().filter(|f| f.kind == Kind::Tension) {
        for p in f.params.iter().filter(|p| p.name.ends_with("ratio_to_declared")) {
            if !(0.5..=2.0).contains(&p.value) {
                return Err(DiagnoseError::Design {
                    what: format!(
                        "the record's sag from {:.0} m to {:.0} m asks for {:.2} times the declared contact-wire tension of {:.0} N \
                         (0.5 to 2 is a correction; beyond, check the design's contact wire: its mass per length and tension)",
                        f.locations_m.first().copied().unwrap_or(0.0),
                        f.locations_m.last().copied().unwrap_or(0.0),
                        p.value,
                        declared_tension
                    ),
                });
            }
        }
    }

    // The corrected model.
    let tension_n = record_tension(&sel, &g);
    let deterministic =
        Deterministic { presag_mid_span_m: point_sel.presag_m, registration_offset_m: point_sel.registration_m };
    let layout = &pass.layout;
    let dropper_of = |x: f64| -> Option<usize> {
        layout.points.iter().find(|q| (q.x_m - x).abs() < 1e-6).and_then(|q| match q.kind {
            PointKind::Dropper(j) => Some(j),
            PointKind::Support => None,
        })
    };
    let in_span_of = |x: f64| -> f64 {
        let s = layout.supports_m.iter().rposition(|&s| s <= x);
        match s {
            Some(k) if k + 1 < layout.supports_m.len() => {
                (x - layout.supports_m[k]) / (layout.supports_m[k + 1] - layout.supports_m[k])
            }
            _ => ((x - layout.supports_m.first().copied().unwrap_or(0.0)) / layout.span_m).rem_euclid(1.0),
        }
    };
    let corrected = corrected_design(design, layout, &effects, tension_n, &deterministic, dropper_of, in_span_of);
    corrected.validate().map_err(|e| DiagnoseError::Design { what: e.to_string() })?;
    let psd = spectrum_after.as_ref().map(|s| crate::signal::powerlaw::PowerLawPsd {
        bands: s
            .fits
            .iter()
            .map(|b| crate::signal::powerlaw::PowerLawBand { f_lo: b.f_lo, f_hi: b.f_hi, a: b.a, b: b.b })
            .collect(),
    });
    let model = CorrectedModel {
        cwi_lab_model: CorrectedModel::VERSION,
        record: record.report.file.clone(),
        declared: design.name.clone(),
        design: corrected,
        psd,
        deterministic,
        measurement: oscillation.map(|o| o.1).into_iter().collect(),
        effects: effects.clone(),
    };

    let contact_force =
        if settings.contact_force { contact_force(design, &model.design, settings) } else { Vec::new() };
    let trace = ResidualTrace {
        x0_m: p.x0,
        dx_m: p.dx,
        measured_m: p.z.clone(),
        before_m: base_residual,
        after_m: final_prediction.residual.clone(),
        supports_m: layout.supports_m.clone(),
        held_m: pass.knots.iter().zip(&pass.held).filter(|(_, h)| **h).map(|(x, _)| *x).collect(),
    };
    let mut considered = sel.considered.clone();
    considered.extend(point_sel.considered.iter().cloned());
    let report = Report {
        file: record.report.file.clone(),
        catenary: design.name.clone(),
        length_m: record.length_m(),
        noise_mm: p.noise_m * 1e3,
        spikes: p.spikes.len(),
        overlaps_m: p.overlaps.iter().map(|o| (o.start_m, o.end_m)).collect(),
        unmeasured_m: p.unmeasured_m.clone(),
        layout: LayoutReport {
            span_m: layout.span_m,
            dropper_interval_m: layout.dropper_interval_m,
            droppers_per_span: layout.droppers_per_span,
            pattern_m: layout.pattern_m.clone(),
            supports: layout.supports_m.len(),
            supports_m: layout.supports_m.clone(),
            support_evidence: layout.support_evidence,
            points_not_held_m: pass.knots.iter().zip(&pass.held).filter(|(_, h)| !**h).map(|(x, _)| *x).collect(),
            odd_spans_m: layout.odd_spans_m.clone(),
        },
        primary_level,
        rms_before_mm,
        rms_after_mm,
        geometry: geometry_error,
        dropper_points: points_error,
        spectrum: spectrum_error,
        geometry_raw_rms_mm: (raw_before * 1e3, raw_after * 1e3),
        residual_per_span: structure::rms_per_span(&final_prediction.residual, p.x0, p.dx, &layout.supports_m),
        folded_before: point_sel.before.clone(),
        folded_after: point_sel.after.clone(),
        spectrum_before,
        spectrum_after,
        effects,
        unexplained,
        considered,
        contact_force,
        left_out_m: Vec::new(),
    };
    Ok(Part::Done(Box::new(Diagnosis { report, model, trace }), stray))
}

/// The residual's strongest line (1.5-150 m) when it stands `min_ratio` times over its neighbourhood, as an
/// unexplained signature with its wavelength and its amplitude there (the least-squares sine on the residual).
fn residual_line(residual: &[f64], x0: f64, dx: f64, min_ratio: f64) -> Option<structure::Unexplained> {
    let (w, ratio) = effects::platform_oscillation::strongest_line(residual, dx)?;
    if ratio < min_ratio {
        return None;
    }
    let [sin, cos] = geometry::sine_cosine(x0, dx, residual.len(), w);
    let (mut a, mut b, mut n) = (0.0, 0.0, 0usize);
    for i in (0..residual.len()).filter(|&i| residual[i].is_finite()) {
        a += residual[i] * sin[i];
        b += residual[i] * cos[i];
        n += 1;
    }
    let amplitude = 2.0 * a.hypot(b) / n.max(1) as f64;
    Some(structure::Unexplained {
        level: Level::Geometry,
        locations_m: Vec::new(),
        peak_mm: 1e3 * amplitude,
        peak_at_m: f64::NAN,
        rms_mm: 1e3 * amplitude / std::f64::consts::SQRT_2,
        wavelength_m: Some(w),
        shape: "spectral_line".to_owned(),
        note: format!(
            "a line at {w:.2} m left in the residual over the record ({:.2} mm as a steady sine), {ratio:.0} times its neighbourhood's power: \
             a periodic motion or profile the catalogue does not carry (an oscillation whose amplitude or wavelength changes along the record, for one)",
            1e3 * amplitude
        ),
    })
}

/// The ideal catenary's contact force, declared design against corrected, at each speed.
pub fn contact_force(
    base: &CatenaryDesign,
    corrected: &CatenaryDesign,
    settings: &DiagnoseSettings,
) -> Vec<ForceComparison> {
    settings.speeds_kmh.iter().map(|&v| force_comparison(base, corrected, &settings.pantograph, v)).collect()
}

/// The ideal catenary's contact force at `speed_kmh`, declared design against corrected (two runs with the
/// EN 50367 target uplift; the dashboard runs each speed in a worker of its own).
pub fn force_comparison(
    base: &CatenaryDesign,
    corrected: &CatenaryDesign,
    pantograph: &Pantograph,
    speed_kmh: f64,
) -> ForceComparison {
    let dynamics = DynamicsSettings { uplift: Uplift::En50367Target, ..DynamicsSettings::default() };
    let run = |d: &CatenaryDesign, v: f64| -> Result<ForceFigures, String> {
        let c = d.wave_speed();
        if v / 3.6 >= 0.95 * c {
            return Err(format!("{v:.0} km/h is at or above 0.95 of {}'s wave speed ({:.0} km/h)", d.name, c * 3.6));
        }
        let r = simulate_design(d, None, pantograph, v / 3.6, &dynamics).map_err(|e| e.to_string())?;
        Ok(ForceFigures {
            sigma_n: r.stats.std,
            fmax_n: r.stats.max,
            fsmax_n: r.stats.stat_max,
            fsmin_n: r.stats.stat_min,
        })
    };
    let (b, c) = (run(base, speed_kmh), run(corrected, speed_kmh));
    let note = match (&b, &c) {
        (Err(e), _) | (_, Err(e)) => Some(e.clone()),
        _ => None,
    };
    ForceComparison { speed_kmh, base: b.ok(), corrected: c.ok(), note }
}
