//! The line's layout as the record shows it: the span, the droppers' pattern in a span, and where every
//! support and dropper is, found in the record and not taken from the design.
//!
//! Every held point makes a kink (see [`super::kinks`]); the kink profile is noisy sample by sample (a
//! dropper's kink is about the profile's noise at 1 mm sensor noise), but its pattern repeats every span, so
//! the layout is read off what repeats:
//! 1. the profile's autocorrelation peaks at the dropper interval (4-15 m) and at the span (35-90 m); a smooth
//!    oscillation of the measuring platform barely enters a kink profile, so it cannot pull these off;
//! 2. folded at the span, block by block (the blocks aligned to one another, as real spans drift), the profile
//!    shows one peak per held point of a span: the pattern;
//! 3. the support among them: from a support-mark column when the record has one, else the peak between the two
//!    gaps that differ from the dropper interval (the first and last dropper stand closer to, or further from,
//!    their supports than to each other); ambiguous when all gaps are equal, and said so;
//! 4. the supports one by one, by a Viterbi search over each support's place: the profile summed over the
//!    pattern scaled to each span, against a prior on the span length;
//! 5. every point's place refined to the sample, then between samples, by the piecewise-string fit (`super::line`).

use serde::{Deserialize, Serialize};

use super::kinks::{profile, KinkFilter};
use super::line::{fit_hats, fit_heights, sag_at_samples, Trace};
use super::noise::noise_level;
use super::DiagnoseError;

/// Knobs of the layout search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct LayoutSettings {
    /// Half width of the kink filter, m (with the wire's curvature known: under the shortest gap between held
    /// points, about 4 m).
    pub kink_half_width_m: f64,
    /// Where a dropper interval and a span may lie, m.
    pub interval_range_m: (f64, f64),
    pub span_range_m: (f64, f64),
    /// Spans folded together in one block.
    pub block_spans: usize,
    /// The least median over the pattern's places of the mean kink over its standard error for a layout to
    /// stand (synthetic lines: 11-72 at 1-2 mm noise; white noise and a smooth wave: 1.0-2.1).
    pub min_held_significance: f64,
    /// How far a support may stand from where the span before it puts it, m, and the prior's standard
    /// deviation of a span about the record's span.
    pub support_search_m: f64,
    pub span_sigma_m: f64,
}

impl Default for LayoutSettings {
    fn default() -> Self {
        LayoutSettings {
            kink_half_width_m: 3.2,
            interval_range_m: (4.0, 15.0),
            span_range_m: (35.0, 90.0),
            block_spans: 8,
            min_held_significance: 6.0,
            support_search_m: 2.0,
            span_sigma_m: 0.6,
        }
    }
}

/// The least cost of an odd span in the support search (log-likelihood; 50 is a span 6 m off the pattern's
/// at the prior's 0.6 m).
const ODD_SPAN_LEAST_COST: f64 = 50.0;
/// How much better a block must match the sum at another shift than near the last for the phase to jump.
const REPHASE_LEAST_RATIO: f64 = 1.15;
/// The support search's first grid, m (the kink profile's peaks are a few metres wide).
const COARSE_SUPPORT_STEP_M: f64 = 0.5;
/// How far from the pattern's span a span must be to be odd, m.
const ODD_SPAN_LEAST_OFF_M: f64 = 3.0;
/// How long an odd span may be, as a share of the pattern's span.
const ODD_SPAN_RANGE: (f64, f64) = (0.4, 1.6);
/// Two held points closer than this share one kink unless the weaker holds the wire firmly, m.
const CROWDED_M: f64 = 2.5;
/// The closest two held points may stand, m.
const CLOSEST_POINTS_M: f64 = 1.5;
/// What a point pressing the wire down counts for against one pulling it up (see [`hold_strength`]).
const PRESSING_WEIGHT: f64 = 0.375;
/// Rounds of refinement of a point added to the pattern and the knots beside it, at most.
const ADDITION_ROUNDS: usize = 4;
/// The least skewness of the curvature-known profile's fold for its best period to be a candidate span.
const LEAST_HELD_SKEWNESS: f64 = 0.15;
/// Spans of the pattern there must be between two odd spans for either to stand alone.
const ODD_SPAN_LEAST_BETWEEN: usize = 3;
/// The most the gaps of a span's droppers between its first and last may spread, and its first and last
/// gaps differ, for a point to be told the support by their evenness, m (the pattern's places are known to
/// about a decimetre), and the least they spread at every other point.
const EVEN_SPREAD_M: f64 = 0.25;
const UNEVEN_SPREAD_M: f64 = 0.4;

/// What a held point is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind", content = "index")]
pub enum PointKind {
    /// A registration point (steady arm at a support).
    Support,
    /// Dropper `index` (from 0) of its span.
    Dropper(usize),
}

/// One point of the layout.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LayoutPoint {
    pub x_m: f64,
    pub kind: PointKind,
    /// The span it belongs to (a support begins its span), from 0 along the record.
    pub span: usize,
    /// Position in the span, 0 at its first support, 1 at the next.
    pub in_span: f64,
}

/// How the supports were told from the droppers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SupportEvidence {
    /// The record's support-mark column.
    Marks,
    /// The gaps next to the support differ from the dropper interval (by over 12 %, or by less but with the
    /// droppers between the first and the last evenly spaced only when read from it).
    Pattern,
    /// Every gap is alike: the support could be any of the pattern's points (the strongest kink was taken).
    Ambiguous,
}

/// The layout found in a record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LineLayout {
    /// The record's span (the mean of the spans found), m.
    pub span_m: f64,
    /// The most common gap between neighbouring droppers, m.
    pub dropper_interval_m: f64,
    pub droppers_per_span: usize,
    /// Dropper places from the span's first support, in a span of `span_m`, m.
    pub pattern_m: Vec<f64>,
    pub supports_m: Vec<f64>,
    /// Every support and dropper within the record, in order.
    pub points: Vec<LayoutPoint>,
    pub support_evidence: SupportEvidence,
    /// Spans that stand alone at another length than the pattern's (a structure, an overlap laid out apart),
    /// from support to support, m: their droppers are not placed and their insides are left out of the fits.
    #[serde(default)]
    pub odd_spans_m: Vec<(f64, f64)>,
}

/// `p` at chainage offset `u` m from the first sample, linearly interpolated; 0 outside or where invalid.
fn at(p: &[f64], valid: &[bool], dx: f64, u: f64) -> f64 {
    let f = u / dx;
    if f < 0.0 {
        return 0.0;
    }
    let i = f.floor() as usize;
    if i + 1 >= p.len() || !valid[i] || !valid[i + 1] {
        return 0.0;
    }
    let t = f - i as f64;
    p[i] * (1.0 - t) + p[i + 1] * t
}

/// The median over the pattern's places (the support and each dropper) of the mean kink there over its
/// standard error: how far the held points stand out of the kink profile's noise.
fn held_significance(layout: &LineLayout, p: &[f64], ok: &[bool], x0: f64, dx: f64, noise: f64) -> f64 {
    let places = layout.droppers_per_span + 1;
    let (mut sum, mut count) = (vec![0.0; places], vec![0usize; places]);
    for q in &layout.points {
        let i = ((q.x_m - x0) / dx).round();
        if i < 0.0 || i as usize >= p.len() || !ok[i as usize] {
            continue;
        }
        let place = match q.kind {
            PointKind::Support => 0,
            PointKind::Dropper(j) => (j + 1).min(places - 1),
        };
        sum[place] += p[i as usize];
        count[place] += 1;
    }
    let mut t: Vec<f64> = sum
        .iter()
        .zip(&count)
        .filter(|(_, &c)| c > 0)
        .map(|(s, &c)| s / c as f64 / (noise / (c as f64).sqrt()))
        .collect();
    if t.is_empty() {
        return 0.0;
    }
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// The profile folded at `span` over samples `range`, in bins of `dx`, as a mean per bin.
fn fold(p: &[f64], valid: &[bool], dx: f64, span: f64, range: std::ops::Range<usize>) -> Vec<f64> {
    let bins = (span / dx).round().max(1.0) as usize;
    let (mut sum, mut count) = (vec![0.0; bins], vec![0usize; bins]);
    for i in range {
        if valid[i] {
            let b = (((i as f64 * dx) % span) / span * bins as f64) as usize % bins;
            sum[b] += p[i];
            count[b] += 1;
        }
    }
    sum.iter().zip(&count).map(|(s, &c)| if c > 0 { s / c as f64 } else { 0.0 }).collect()
}

/// The skewness of the profile folded at `period` block by block over its first `end` samples (the blocks'
/// third moments over their second's, each averaged over the blocks): the wire is held up, so a fold of held
/// points has peaks standing over a flat floor (0.21-0.54 on synthetic lines at 1-2 mm of noise), while a smooth
/// wave's fold is as deep as it is high (within 0.03 of 0).
fn fold_skewness(p: &[f64], valid: &[bool], dx: f64, period: f64, block: usize, end: usize) -> f64 {
    let (mut m2, mut m3, mut bins, mut start) = (0.0, 0.0, 0usize, 0);
    while start + block / 2 < end {
        let stop = (start + block).min(end);
        let f = fold(p, valid, dx, period, start..stop);
        let mean = f.iter().sum::<f64>() / f.len() as f64;
        m2 += f.iter().map(|v| (v - mean).powi(2)).sum::<f64>();
        m3 += f.iter().map(|v| (v - mean).powi(3)).sum::<f64>();
        bins += f.len();
        start = stop;
    }
    let (m2, m3) = (m2 / bins.max(1) as f64, m3 / bins.max(1) as f64);
    if m2 > 0.0 {
        m3 / m2.powf(1.5)
    } else {
        0.0
    }
}

/// Finds the layout of record heights `z` (m, every `dx` from chainage `x0`; `valid` false in overlaps);
/// `marks`: support chainages from the record, if it has them; `sag_per_m`: the declared `w / H`, 1/m, for the
/// refinement by the string fit; `noise_m`: the sensor noise where it is known better than `z`'s own second
/// differences tell (a resampled record's, measured on its samples as read), else `None`.
#[allow(clippy::too_many_arguments)]
pub fn find_layout(
    z: &[f64],
    valid: &[bool],
    x0: f64,
    dx: f64,
    marks: Option<&[f64]>,
    sag_per_m: f64,
    noise_m: Option<f64>,
    settings: &LayoutSettings,
) -> Result<LineLayout, DiagnoseError> {
    let n = z.len();
    let length = (n.saturating_sub(1)) as f64 * dx;
    if length < 2.5 * settings.span_range_m.0 {
        return Err(DiagnoseError::TooShort { length_m: length, needed_m: 2.5 * settings.span_range_m.0 });
    }
    // Two kink profiles, held points positive, each less its mean (a constant weighs alike at every period):
    // one with the curvature free (insensitive to a smooth wave, for the span, where a wave could fold into a
    // multiple of its wavelength), one with the string's curvature known (ten times less noisy, for the
    // pattern, folded at the span where an incommensurate wave averages out).
    let kink_profile = |filter: &KinkFilter, offset: f64| -> (Vec<f64>, Vec<bool>) {
        let prof = profile(z, valid, filter);
        let ok: Vec<bool> = prof.slope_change.iter().map(|v| v.is_finite()).collect();
        let held: Vec<f64> = prof.slope_change.iter().map(|v| if v.is_finite() { offset - v } else { 0.0 }).collect();
        let count = ok.iter().filter(|v| **v).count().max(1) as f64;
        let mean = held.iter().zip(&ok).filter(|(_, v)| **v).map(|(x, _)| x).sum::<f64>() / count;
        (held.iter().zip(&ok).map(|(x, v)| if *v { x - mean } else { 0.0 }).collect(), ok)
    };
    let free = KinkFilter::new(dx, 2.5);
    let (p_free, ok_free) = kink_profile(&free, 0.0);
    let (filter, curvature_offset) = KinkFilter::with_curvature(dx, settings.kink_half_width_m, sag_per_m);
    let (p, ok) = kink_profile(&filter, curvature_offset);

    // The span: the period at which the profile, folded block by block, keeps the most structure (mean
    // square of the folded profile less what noise alone leaves in it). Folding at a divisor of the span
    // smears the pattern; at a multiple it keeps it but with more noise. Noise read low leaves some in every
    // period's score and the pattern stands out less (a record resampled from uneven chainage was refused).
    let sigma = noise_m.or_else(|| noise_level(z, valid)).unwrap_or(1e-3);
    let free_noise = free.slope_noise(sigma).max(1e-9);
    let noise = filter.slope_noise(sigma).max(1e-9);
    let scan_end = n.min((6000.0 / dx) as usize);
    // `known`: the curvature-known profile's structure, else the free one's.
    let structure = |period: f64, known: bool| -> f64 {
        let (p, ok, noise) = if known { (&p, &ok, noise) } else { (&p_free, &ok_free, free_noise) };
        let block = ((settings.block_spans as f64 * period / dx) as usize).max(1);
        let (mut total, mut blocks) = (0.0, 0usize);
        let mut start = 0;
        while start + block / 2 < scan_end {
            let end = (start + block).min(scan_end);
            let f = fold(p, ok, dx, period, start..end);
            let periods = ((end - start) as f64 * dx / period).max(1.0);
            // The fold's variance across the span: a block's mean (a smooth wave, the sag of a long
            // stretch) is alike at every period and carries no pattern.
            let mean = f.iter().sum::<f64>() / f.len() as f64;
            let variance = f.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / f.len() as f64;
            total += variance - noise * noise / periods;
            blocks += 1;
            start = end;
        }
        total / blocks.max(1) as f64
    };
    let step = 0.05;
    let periods: Vec<f64> = (0..)
        .map(|k| settings.span_range_m.0 + k as f64 * step)
        .take_while(|&s| s <= settings.span_range_m.1)
        .collect();
    let scores: Vec<f64> = periods.iter().map(|&s| structure(s, false)).collect();
    let best = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let span = span_of_scan(&periods, &scores)
        .ok_or(DiagnoseError::NoPattern { what: "no span: the record's kinks do not repeat at 35-90 m" })?;
    // The pattern must stand out: its structure well above what noise leaves at other periods.
    let mut sorted = scores.clone();
    sorted.sort_by(f64::total_cmp);
    let typical = sorted[sorted.len() / 2].max(f64::MIN_POSITIVE);
    if best < 3.0 * typical {
        // No one span repeats: the spans may vary from one to the next (a line on curves, near structures),
        // which smears a fold of eight spans at any one period.
        return varying_spans(
            (z, valid, x0, dx, length),
            marks,
            sag_per_m,
            settings,
            (&p, &ok, scan_end),
            (sigma, noise),
        )
        .map(|laid| laid.0)
        .ok_or(DiagnoseError::NoPattern {
            what: "no dropper pattern: the record's kinks do not repeat span after span, neither at one span nor \
                   span by span",
        });
    }
    // Candidate spans: the folds' strongest distinct periods (the span plus or minus a dropper interval folds
    // evenly spaced droppers nearly as well as the span), each laid out in full and judged by the string fit:
    // the one with the least Bayesian information criterion (the sum of squares against the heights it fits).
    // Periods down to 0.6 of the best are weak candidates: laid out roughly (the supports found, nothing
    // refined), and in full only if that beats every strong one laid out roughly. Where the droppers' lattice
    // runs on across the supports (the first dropper 4 m from its support, 8.67 m apart in a 60 m span), every
    // multiple of the interval folds them together, and at 1.5 mm of noise 42.8 m scored best and the true 60 m
    // only 0.67 of it; laying every weak one out in full tripled the diagnosis' time.
    let mut order: Vec<usize> = (1..scores.len().saturating_sub(1))
        .filter(|&i| scores[i] >= scores[i - 1] && scores[i] >= scores[i + 1] && scores[i] >= 0.6 * best)
        .collect();
    order.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]));
    let (mut strong, mut weak): (Vec<f64>, Vec<f64>) = (vec![span], Vec::new());
    for i in order {
        let taken = strong.iter().chain(&weak).all(|&c| (c - periods[i]).abs() > 2.0);
        if !taken {
            continue;
        }
        if scores[i] >= 0.8 * best && strong.len() < 4 {
            strong.push(periods[i]);
        } else if scores[i] < 0.8 * best && weak.len() < 3 {
            weak.push(periods[i]);
        }
    }
    // One more strong candidate: the span as the curvature-known profile scans it. Ten times less noisy, it
    // finds the span where the free profile's scan drowns in noise: at 2 mm of noise sampled every 0.5 m, on
    // 55 m spans whose droppers (5 m from the supports, 9 m apart) stand nearly evenly across the supports,
    // the free scan ranked 55 m under four multiples of the 9.17 m lattice in 6 seeds of 20, or not at
    // all, and the layout laid on a multiple claimed a false tension. It is only a candidate (the string fit
    // judges it with the rest), and only where its fold leans to held points: a smooth wave enters this
    // profile, and folded at a multiple of its wavelength (9 m, 2 mm on 55 m and 48 m spans: 36 m) it won the
    // string fit, whose knots at its crests take some of it up.
    let held_scores: Vec<f64> = periods.iter().map(|&s| structure(s, true)).collect();
    let held_span = span_of_scan(&periods, &held_scores).filter(|&c| {
        let block = ((settings.block_spans as f64 * c / dx) as usize).max(1);
        fold_skewness(&p, &ok, dx, c, block, scan_end) >= LEAST_HELD_SKEWNESS
    });
    if let Some(held_span) = held_span {
        if strong.iter().all(|&c| (c - held_span).abs() > 2.0) {
            strong.push(held_span);
        }
        weak.retain(|&c| (c - held_span).abs() > 2.0);
    }
    let valid_count = valid.iter().filter(|v| **v).count().max(1) as f64;
    let bic = |sse: f64, knots: usize| {
        valid_count * (sse / valid_count).max(f64::MIN_POSITIVE).ln() + knots as f64 * valid_count.ln()
    };
    let lay = |candidate: f64, rough: bool| {
        layout_at(z, valid, x0, dx, marks, sag_per_m, settings, candidate, &p, &ok, (sigma, noise), length, rough)
    };
    let mut laid_out: Vec<(LineLayout, f64, f64)> = Vec::new();
    let mut last_error = None;
    // Keeps the layout; its rough criterion.
    let mut keep = |laid: Result<Laid, DiagnoseError>| -> f64 {
        match laid {
            Ok(Laid { layout: Some(layout), sse, knots, rough_sse, rough_knots }) => {
                let full = bic(sse, knots);
                laid_out.push((layout, full, sse));
                bic(rough_sse, rough_knots)
            }
            Ok(Laid { layout: None, .. }) => f64::INFINITY,
            Err(e) => {
                last_error = Some(e);
                f64::INFINITY
            }
        }
    };
    let strong_rough = strong.iter().map(|&c| keep(lay(c, false))).fold(f64::INFINITY, f64::min);
    for candidate in weak {
        if lay(candidate, true).is_ok_and(|l| bic(l.rough_sse, l.rough_knots) < strong_rough) {
            keep(lay(candidate, false));
        }
    }
    let laid_spans: Vec<f64> = laid_out.iter().map(|l| l.0.span_m).collect();
    // The layout chosen, or the one of a half or a third of its span where that is its pattern repeated: the
    // free profile's scan is noisy at long periods (few spans a block), and on 45 m spans whose first droppers
    // stand 2.5 m from their supports (merging with them at 0.5 m sampling) 45 m kept 0.84 of 90 m's
    // structure, under `span_of_scan`'s nine tenths, behind three other candidates: it was never laid out,
    // and 90 m spans of 15 droppers won. The shorter is laid out only to be tested against the chosen, never
    // to win on the criterion among the others (as a candidate like them, 35 m layouts of 70 m spans changed
    // which layout a record of several layouts was cut to).
    let chosen = best_of(laid_out).map(|(layout, criterion, sse)| {
        let shorter = divisor_of_span(&periods, &scores, layout.span_m, DIVISOR_LEAST_SHARE * best)
            .filter(|d| laid_spans.iter().all(|s| (s - d).abs() > 2.0))
            .and_then(|d| match lay(d, false) {
                Ok(Laid { layout: Some(shorter), sse: shorter_sse, knots, .. }) => {
                    Some((shorter, bic(shorter_sse, knots), shorter_sse))
                }
                _ => None,
            });
        match shorter {
            Some((shorter, shorter_criterion, shorter_sse)) if repeats(&layout, sse, &shorter, shorter_sse) => {
                (shorter, shorter_criterion)
            }
            _ => (layout, criterion),
        }
    });
    // Supports the one-period layout could not tell from its droppers are a guess; where the spans vary from one
    // to the next, the fold at one period smears the gaps that tell them, and the guess was wrong on every such
    // record of `tests/sweep/sweep.py varying` (two of them with false claims on the layout). The record laid
    // out span by span is taken instead where it tells its supports, lays out as much of the record and fits
    // it better by the information criterion.
    let chosen = chosen.map(|(layout, criterion)| {
        if layout.support_evidence != SupportEvidence::Ambiguous {
            return layout;
        }
        let by_span =
            varying_spans((z, valid, x0, dx, length), marks, sag_per_m, settings, (&p, &ok, scan_end), (sigma, noise));
        let odd_length = |l: &LineLayout| l.odd_spans_m.iter().map(|(a, b)| b - a).sum::<f64>();
        match by_span {
            Some((told, sse, knots))
                if odd_length(&told) <= odd_length(&layout) + layout.span_m && bic(sse, knots) < criterion =>
            {
                told
            }
            _ => layout,
        }
    });
    match (chosen, last_error) {
        (Some(layout), _) => {
            // The wire is held where the layout says: at each place of the pattern the kink, averaged over
            // every span, stands well above its noise. A layout laid over noise or a smooth wave (which the
            // string fit can follow with knots anywhere) has kinks of either sign there.
            let t = held_significance(&layout, &p, &ok, x0, dx, noise);
            if t < settings.min_held_significance {
                return Err(DiagnoseError::NoPattern {
                    what: "no dropper pattern: the kinks where the pattern places the droppers do not stand out of the noise",
                });
            }
            Ok(layout)
        }
        (None, Some(e)) => Err(e),
        (None, None) => Err(DiagnoseError::NoPattern { what: "no dropper pattern" }),
    }
}

/// The least ratio of the best period's structure to the median period's in a scan folded span by span
/// ([`aligned_structure`]): records whose spans vary by up to 3 m either side gave 2.0-2.2, and the alignment
/// lifts every period a little, so the bar is lower than the fixed fold's 3.
const ALIGNED_LEAST_RATIO: f64 = 1.5;

/// Periods of the span-by-span scan, m apart (each period folds the whole scanned stretch).
const ALIGNED_PERIOD_STEP_M: f64 = 0.5;

/// How far each span's fold may move against the span before it, m: the span's own departure from the period
/// scanned (spans drawn up to 3 m either side of their typical length are within 2.5 m of it five times in
/// six; the next span's fold takes up the rest).
const ALIGNED_REACH_M: f64 = 2.5;

/// The structure of `p` (samples `..end`, valid where `ok`) folded at `period` span by span, each span aligned
/// to the sum of those before it within [`ALIGNED_REACH_M`] of where the span before it was: the folded
/// profile's variance less what noise (`noise`, a sample's) leaves in it.
fn aligned_structure(p: &[f64], ok: &[bool], dx: f64, period: f64, end: usize, noise: f64) -> f64 {
    let bins = ((period / dx).round() as usize).max(1);
    let reach = ((ALIGNED_REACH_M / dx).round() as i64).max(1);
    let mut folded = vec![0.0; bins];
    let (mut previous, mut spans) = (0i64, 0usize);
    let mut start = 0;
    while start + bins <= end {
        let f = fold(p, ok, dx, period, start..start + bins);
        let shift = if spans == 0 {
            0
        } else {
            let score = |s: i64| {
                let s = s.rem_euclid(bins as i64) as usize;
                (0..bins).map(|k| folded[k] * f[(k + s) % bins]).sum::<f64>()
            };
            (previous - reach..=previous + reach).max_by(|a, b| score(*a).total_cmp(&score(*b))).unwrap_or(previous)
        };
        let s = shift.rem_euclid(bins as i64) as usize;
        for (k, v) in folded.iter_mut().enumerate() {
            *v += f[(k + s) % bins];
        }
        previous = shift;
        spans += 1;
        start += bins;
    }
    let n = spans.max(1) as f64;
    let mean = folded.iter().sum::<f64>() / (bins as f64 * n);
    folded.iter().map(|v| (v / n - mean).powi(2)).sum::<f64>() / bins as f64 - noise * noise / n
}

/// The layout of a record whose spans vary from one to the next, with its string fit's sum of squares and number of
/// heights, or `None`: the span from a scan folded span by span ([`aligned_structure`], standing
/// [`ALIGNED_LEAST_RATIO`] over the median period), laid out with each span's fold aligned on its own, a support
/// search that lets a span differ from the typical one by 2 m (one standard deviation) and move 3 m against the
/// span before it; kept only where the supports are told from the droppers by the pattern (or marks) and the wire
/// is held at the pattern's places. Where every gap is alike the support could be any point, and on varying spans
/// that guess laid 35-60 m layouts with false tensions (`tests/sweep/sweep.py varying`).
fn varying_spans(
    (z, valid, x0, dx, length): (&[f64], &[bool], f64, f64, f64),
    marks: Option<&[f64]>,
    sag_per_m: f64,
    settings: &LayoutSettings,
    (p, ok, end): (&[f64], &[bool], usize),
    (sigma, noise): (f64, f64),
) -> Option<(LineLayout, f64, usize)> {
    let periods: Vec<f64> = (0..)
        .map(|k| settings.span_range_m.0 + ALIGNED_PERIOD_STEP_M * k as f64)
        .take_while(|&s| s <= settings.span_range_m.1)
        .collect();
    let scores: Vec<f64> = periods.iter().map(|&c| aligned_structure(p, ok, dx, c, end, noise)).collect();
    let best = (0..scores.len()).max_by(|&a, &b| scores[a].total_cmp(&scores[b]))?;
    let mut sorted = scores.clone();
    sorted.sort_by(f64::total_cmp);
    let typical = sorted[sorted.len() / 2].max(f64::MIN_POSITIVE);
    if scores[best] < ALIGNED_LEAST_RATIO * typical {
        return None;
    }
    let loose = LayoutSettings { block_spans: 1, span_sigma_m: 2.0, support_search_m: 3.0, ..*settings };
    let laid =
        layout_at(z, valid, x0, dx, marks, sag_per_m, &loose, periods[best], p, ok, (sigma, noise), length, false);
    let Laid { layout, sse, knots, .. } = laid.ok()?;
    let layout = layout?;
    let told = matches!(layout.support_evidence, SupportEvidence::Pattern | SupportEvidence::Marks);
    (told && held_significance(&layout, p, ok, x0, dx, noise) >= settings.min_held_significance)
        .then_some((layout, sse, knots))
}

/// The span a scan of `scores` over `periods` (evenly spaced) points to: the best period, unless half or a
/// third of it (an exact divisor: the span when the best is a multiple) keeps nine tenths of its structure.
/// Not the shortest of the good ones: with evenly spaced droppers the span plus or minus one dropper interval
/// folds most of them together too.
fn span_of_scan(periods: &[f64], scores: &[f64]) -> Option<f64> {
    let (&first, step) = (periods.first()?, periods.get(1).map_or(1.0, |p| p - periods[0]));
    let best_k = (0..scores.len()).max_by(|&a, &b| scores[a].total_cmp(&scores[b]))?;
    let best = scores[best_k];
    // The grid points within a step either side of `period` (none outside the scan).
    let near = |period: f64| {
        let k = ((period - first) / step).round();
        if k < 0.0 || k as usize >= scores.len() {
            return 0..0;
        }
        let k = k as usize;
        k.saturating_sub(1)..(k + 2).min(scores.len())
    };
    let span = [3.0, 2.0]
        .iter()
        .map(|k| periods[best_k] / k)
        .find(|&p| near(p).any(|j| scores[j] >= 0.9 * best))
        // Refined on the grid near the divisor.
        .map(|p| near(p).max_by(|&a, &b| scores[a].total_cmp(&scores[b])).map_or(p, |j| periods[j]))
        .unwrap_or(periods[best_k]);
    Some(span)
}

/// The least share of the best period's structure at which a half or a third of it is laid out too.
const DIVISOR_LEAST_SHARE: f64 = 0.6;

/// The best period within half a metre of a half or a third of `span` (the half first) that scores at least
/// `least`, if it lies in the scan.
fn divisor_of_span(periods: &[f64], scores: &[f64], span: f64, least: f64) -> Option<f64> {
    [2.0, 3.0].iter().find_map(|k| {
        let target = span / k;
        (0..periods.len())
            .filter(|&i| (periods[i] - target).abs() <= 0.5)
            .max_by(|&a, &b| scores[a].total_cmp(&scores[b]))
            .filter(|&i| scores[i] >= least)
            .map(|i| periods[i])
    })
}

/// The layout with the least Bayesian information criterion of those `laid_out` (each with its criterion and
/// its string fit's sum of squares), unless a layout of a half or a third of its span [`repeats`] it: that
/// one; with its sum of squares. A first dropper 2.5 m from its support at 1.5 mm of noise gains less than the
/// criterion asks of the heights it adds, and 90 m spans in which every other support merged with it won over
/// the 45 m spans with every point; the pattern's cleaning, which judges each point by its holding and by what
/// noise could gain, had kept it.
fn best_of(mut laid_out: Vec<(LineLayout, f64, f64)>) -> Option<(LineLayout, f64, f64)> {
    laid_out.sort_by(|a, b| a.1.total_cmp(&b.1));
    let mut best = 0;
    for (i, (shorter, _, shorter_sse)) in laid_out.iter().enumerate().skip(1) {
        let (longer, _, longer_sse) = &laid_out[best];
        if repeats(longer, *longer_sse, shorter, *shorter_sse) {
            best = i;
        }
    }
    laid_out.into_iter().nth(best)
}

/// Whether `shorter`, of a half or a third of `longer`'s span, is `longer`'s pattern repeated: a point within a
/// metre of nine in ten of `longer`'s points, and a string fit at least as good (each sum of squares given). A
/// shorter layout that fits worse with more points is not the longer one's pattern: 35 m spans of 4 droppers,
/// their points near most of a 70 m span's 8, fitted 2.6 % worse.
fn repeats(longer: &LineLayout, longer_sse: f64, shorter: &LineLayout, shorter_sse: f64) -> bool {
    let divides = [2.0, 3.0].iter().any(|k| (longer.span_m - k * shorter.span_m).abs() < 0.01 * longer.span_m);
    let covered =
        longer.points.iter().filter(|p| shorter.points.iter().any(|q| (q.x_m - p.x_m).abs() <= 1.0)).count() as f64;
    divides && !longer.points.is_empty() && covered >= 0.9 * longer.points.len() as f64 && shorter_sse <= longer_sse
}

/// A layout laid with one span: the layout (none when laid roughly), the string fit's sum of squares and its
/// number of heights, and the same for the supports and pattern as first found, before any refinement.
struct Laid {
    layout: Option<LineLayout>,
    sse: f64,
    knots: usize,
    rough_sse: f64,
    rough_knots: usize,
}

/// The layout with span `span`: the fold's pattern, its support, the supports by Viterbi, all refined by the
/// string fit (`rough`: left there, before any refinement).
#[allow(clippy::too_many_arguments)]
fn layout_at(
    z: &[f64],
    valid: &[bool],
    x0: f64,
    dx: f64,
    marks: Option<&[f64]>,
    sag_per_m: f64,
    settings: &LayoutSettings,
    span: f64,
    p: &[f64],
    ok: &[bool],
    (sigma, noise): (f64, f64),
    length: f64,
    rough: bool,
) -> Result<Laid, DiagnoseError> {
    let n = z.len();
    // Fold block by block, each block aligned to the sum of those before it (real spans drift).
    let block = ((settings.block_spans as f64 * span / dx) as usize).max(1);
    let bins = (span / dx).round() as usize;
    let mut folded = vec![0.0; bins];
    // Each block's shift against the sum before it, unwrapped (bins; a span a little off drifts steadily, a
    // few metres over kilometres), and allowed to move by a metre or two from one block to the next, unless
    // the block matches the sum far better at another shift: the spans' phase jumped (a span of another
    // length, at a structure, between blocks of the pattern).
    let mut shifts: Vec<i64> = Vec::new();
    let spans_per_block = settings.block_spans.max(1) as f64;
    let mut start = 0;
    while start < n {
        let end = (start + block).min(n);
        let f = fold(p, ok, dx, span, start..end);
        let previous = shifts.last().copied().unwrap_or(0);
        let shift = if shifts.is_empty() {
            0
        } else {
            let score = |s: i64| {
                let s = s.rem_euclid(bins as i64) as usize;
                (0..bins).map(|k| folded[k] * f[(k + s) % bins]).sum::<f64>()
            };
            let wrapped = |d: i64| (d + bins as i64 / 2).rem_euclid(bins as i64) - bins as i64 / 2;
            let limit = (settings.support_search_m / dx) as i64;
            let by_score = |a: &i64, b: &i64| score(*a).total_cmp(&score(*b));
            let near = (previous - limit..=previous + limit).max_by(by_score).unwrap_or(previous);
            let any = (0..bins as i64).max_by(by_score).unwrap_or(0);
            // The correlation's noise: the sum's norm times a bin's noise in one block's fold.
            let spread = folded.iter().map(|v| v * v).sum::<f64>().sqrt() * noise / spans_per_block.sqrt();
            let (at_near, at_any) = (score(near), score(any));
            if at_any > REPHASE_LEAST_RATIO * at_near.max(0.0) && at_any - at_near > 6.0 * spread {
                previous + wrapped(any - previous)
            } else {
                near
            }
        };
        let s = shift.rem_euclid(bins as i64) as usize;
        for k in 0..bins {
            folded[k] += f[(k + s) % bins];
        }
        shifts.push(shift);
        start = end;
    }

    // The pattern: the folded profile's peaks that stand 3.5 times over its noise (each bin sums one sample
    // of every span, block by block) and over a tenth of the strongest (a strongly held support must not hide
    // a weakly held first dropper, nor noise make a dropper).
    let top = folded.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let folded_noise = noise * (shifts.len() as f64 / spans_per_block).sqrt();
    let floor = (3.5 * folded_noise).max(0.1 * top);
    let separation = ((0.5 * settings.interval_range_m.0 / dx) as usize).max(1);
    let mut peaks: Vec<usize> = (0..bins)
        .filter(|&k| {
            let v = folded[k];
            v > floor && (1..=separation).all(|d| v >= folded[(k + d) % bins] && v > folded[(k + bins - d) % bins])
        })
        .collect();
    peaks.sort_unstable();
    if peaks.len() < 2 {
        return Err(DiagnoseError::NoPattern { what: "no dropper pattern: fewer than two held points per span" });
    }
    // Each peak's phase between bins, from the parabola through its bin and the two beside it.
    let phase = |k: usize| {
        let (a, b, c) = (folded[(k + bins - 1) % bins], folded[k], folded[(k + 1) % bins]);
        let den = a - 2.0 * b + c;
        let delta = if den.abs() > 0.0 { (0.5 * (a - c) / den).clamp(-0.5, 0.5) } else { 0.0 };
        ((k as f64 + delta) * dx + span) % span
    };

    // Which peak is the support.
    let phases: Vec<f64> = peaks.iter().map(|&k| phase(k)).collect();
    let strengths: Vec<f64> = peaks.iter().map(|&k| folded[k]).collect();
    let mark_phase = marks.filter(|m| !m.is_empty()).map(|m| ((m[0] - x0) % span + span) % span);
    let (support_peak, _) = choose_support(&phases, &strengths, span, mark_phase);
    let m = peaks.len();
    let support_phase = phase(peaks[support_peak]);
    let mut pattern: Vec<f64> =
        (0..m).filter(|&i| i != support_peak).map(|i| (phase(peaks[i]) - support_phase + span) % span).collect();
    pattern.sort_by(f64::total_cmp);
    let u: Vec<f64> = pattern.iter().map(|x| x / span).collect();

    // Supports by Viterbi, in two passes: over every place of the period on a half-metre grid (the pattern's
    // phase may jump anywhere: a span of another length), then to the sample within a couple of metres of that
    // path.
    let first = support_phase - span;
    let count = ((length - first) / span).ceil() as usize + 2;
    let radius = (settings.support_search_m / dx).round() as i64;
    let coarse_step = COARSE_SUPPORT_STEP_M.max(dx);
    let half_period = (0.5 * span / coarse_step).floor() as i64;
    let coarse: Vec<Vec<f64>> = (0..count)
        .map(|k| {
            let nominal = first + k as f64 * span;
            let b = ((nominal.max(0.0) / dx) as usize / block).min(shifts.len().saturating_sub(1));
            // A block whose fold matched the sum shifted by `s` has its supports `s` later.
            let centre = nominal + shifts.get(b).map_or(0.0, |&s| s as f64 * dx);
            (-half_period..=half_period).map(|j| centre + j as f64 * coarse_step).collect()
        })
        .collect();
    // Log-likelihood of a span's points being held (a matched filter: each point's profile times the
    // pattern's typical kink over the profile's noise variance, from the record's noise), plus a Gaussian
    // prior on the span length, capped at the cost of an odd span: twice what a span of the pattern
    // typically scores, so that the path takes one only where the pattern's phase has moved for good (a detour
    // of one support to chase noise costs two odd spans and the two true spans' score).
    let gain = top / (noise * noise);
    let emission = |a: f64, b: f64| -> f64 {
        gain * (at(p, ok, dx, a) + u.iter().map(|&t| at(p, ok, dx, a + t * (b - a))).sum::<f64>())
    };
    let blocks = shifts.len().max(1) as f64;
    let typical = gain * peaks.iter().map(|&k| folded[k]).sum::<f64>() / blocks;
    let odd_cost = (2.0 * typical).max(ODD_SPAN_LEAST_COST);
    let odd_range = (ODD_SPAN_RANGE.0 * span, ODD_SPAN_RANGE.1 * span);
    let gaussian = |a: f64, b: f64| -((b - a - span) / settings.span_sigma_m).powi(2) / 2.0;
    let is_odd = |a: f64, b: f64| (b - a - span).abs() > ODD_SPAN_LEAST_OFF_M;
    let prior = |a: f64, b: f64| {
        if !is_odd(a, b) {
            gaussian(a, b)
        } else if (odd_range.0..=odd_range.1).contains(&(b - a)) {
            gaussian(a, b).max(-odd_cost)
        } else {
            f64::NEG_INFINITY
        }
    };
    // An odd span's droppers are not the pattern's: it scores its support alone.
    let score = |a: f64, b: f64| {
        if is_odd(a, b) {
            gain * at(p, ok, dx, a) + prior(a, b)
        } else {
            emission(a, b) + prior(a, b)
        }
    };
    let path = viterbi(&coarse, score);
    let fine: Vec<Vec<f64>> = path.iter().map(|&c| (-radius..=radius).map(|j| c + j as f64 * dx).collect()).collect();
    let supports_rel = viterbi(&fine, score);
    // The odd spans, if each stands alone among spans of the pattern; a run of them is a stretch of another
    // layout, for the consistency check to find, and is laid out as the path has it. Their insides are left
    // out of every fit that follows: their droppers are not the pattern's.
    // A span is judged odd only where the search saw both its supports, the kink profile there or just to one
    // side of it (an odd span left out by an earlier pass blanks the profile on its inner side): in an overlap,
    // where the profile is blank, the path is the prior's alone.
    let seen = |x: f64| {
        let reach = settings.kink_half_width_m + 1.0;
        [x, x - reach, x + reach].iter().any(|&y| {
            let i = (y / dx).round();
            i >= 0.0 && (i as usize) < ok.len() && ok[i as usize]
        })
    };
    let odd: Vec<usize> = (1..count)
        .filter(|&k| {
            let (a, b) = (supports_rel[k - 1], supports_rel[k]);
            is_odd(a, b) && seen(a) && seen(b)
        })
        .map(|k| k - 1)
        .collect();
    let alone = odd.windows(2).all(|w| w[1] - w[0] > ODD_SPAN_LEAST_BETWEEN);
    let odd = if alone { odd } else { Vec::new() };
    let all_valid = valid;
    let masked = without_odd(all_valid, dx, &supports_rel, &odd);
    let valid = &masked[..];
    let in_fit = |v: &[bool]| v.iter().filter(|v| **v).count().max(1) as f64;

    let pattern = Pattern { span, offsets: pattern };
    let first_knots = held_points(&supports_rel, &pattern, 0, supports_rel.len() - 1);
    let rough_knots = first_knots.len();
    let rough_sse = sse_after_best_line(z, valid, dx, &first_knots, sag_per_m) * in_fit(all_valid) / in_fit(valid);
    if rough {
        return Ok(Laid { layout: None, sse: rough_sse, knots: rough_knots, rough_sse, rough_knots });
    }
    let supports_rel =
        refine_supports(z, valid, dx, &pattern, supports_rel, sag_per_m, settings.support_search_m / 2.0);
    // The pattern checked point by point against the string fit: a point whose removal costs less than the
    // noise would is dropped, a place whose addition gains more is added (a kink filter's peaks miss a weakly
    // held point beside a strongly held one, and can make one of a wave).
    let pattern = clean_pattern(z, valid, dx, pattern, &supports_rel, sag_per_m, sigma);
    // The support among the cleaned points, again; the supports moved if it is another.
    let (supports_rel, pattern, evidence) = {
        let phases: Vec<f64> = std::iter::once(0.0).chain(pattern.offsets.iter().copied()).collect();
        let strengths: Vec<f64> =
            held_shares(z, valid, dx, &supports_rel, &pattern, sag_per_m).iter().map(|s| s.0).collect();
        let mark = mark_phase.map(|m| ((m - support_phase) % span + span) % span);
        let (k, evidence) = choose_support(&phases, &strengths, span, mark);
        if k == 0 {
            (supports_rel, pattern, evidence)
        } else {
            let shift = phases[k];
            let supports: Vec<f64> = supports_rel.iter().map(|s| s + shift).collect();
            let mut offsets: Vec<f64> =
                phases.iter().enumerate().filter(|&(i, _)| i != k).map(|(_, &p)| (p - shift + span) % span).collect();
            offsets.sort_by(f64::total_cmp);
            (supports, Pattern { span, offsets }, evidence)
        }
    };
    let masked = without_odd(all_valid, dx, &supports_rel, &odd);
    let valid = &masked[..];
    let supports_rel =
        refine_supports(z, valid, dx, &pattern, supports_rel, sag_per_m, settings.support_search_m / 2.0);
    let pattern = refine_pattern(z, valid, dx, pattern, &supports_rel, sag_per_m);
    let points = place_points(&supports_rel, &pattern, &odd, x0, length);
    let supports_m: Vec<f64> = supports_rel.iter().filter(|&&x| x >= 0.0 && x <= length).map(|x| x0 + x).collect();
    let spans_found: Vec<f64> =
        supports_rel.windows(2).enumerate().filter(|(s, _)| !odd.contains(s)).map(|(_, w)| w[1] - w[0]).collect();
    let odd_spans_m: Vec<(f64, f64)> = odd
        .iter()
        .map(|&s| (supports_rel[s], supports_rel[s + 1]))
        .filter(|&(a, b)| b > 0.0 && a < length)
        .map(|(a, b)| (x0 + a, x0 + b))
        .collect();
    let mean_span = spans_found.iter().sum::<f64>() / spans_found.len().max(1) as f64;
    let mut dropper_gaps: Vec<f64> = pattern.offsets.windows(2).map(|w| w[1] - w[0]).collect();
    dropper_gaps.sort_by(f64::total_cmp);
    let dropper_interval_m = dropper_gaps.get(dropper_gaps.len() / 2).copied().unwrap_or(span);
    let pattern_struct = pattern.clone();
    let pattern = pattern.offsets;
    let knots = held_points(&supports_rel, &pattern_struct, 0, supports_rel.len() - 1);
    // The sum of squares over the samples left out charged at the mean of the rest: a layout is not
    // better for leaving more out.
    let total = sse_after_best_line(z, valid, dx, &knots, sag_per_m) * in_fit(all_valid) / in_fit(valid);
    Ok(Laid {
        layout: Some(LineLayout {
            span_m: mean_span,
            dropper_interval_m,
            droppers_per_span: pattern.len(),
            pattern_m: pattern,
            supports_m,
            points,
            support_evidence: evidence,
            odd_spans_m,
        }),
        sse: total,
        knots: knots.len(),
        rough_sse,
        rough_knots,
    })
}

/// The droppers' places in a span, as designers set them: the first and the last dropper at fixed distances
/// from their supports, the others evenly between them; `offsets` are the places in a span of `span`.
#[derive(Debug, Clone, PartialEq)]
pub struct Pattern {
    pub span: f64,
    pub offsets: Vec<f64>,
}

impl Pattern {
    /// The droppers' places in the span from `a` to `b` (relative chainage, m).
    pub fn place(&self, a: f64, b: f64) -> Vec<f64> {
        let c = &self.offsets;
        let (Some(&first), Some(&last)) = (c.first(), c.last()) else { return Vec::new() };
        let (start, end) = (a + first, b - (self.span - last));
        c.iter()
            .map(|&cj| if last > first { start + (cj - first) / (last - first) * (end - start) } else { start })
            .collect()
    }
}

/// The best path through `candidates` (one list of places per support) under `score(a, b)` of consecutive
/// places.
fn viterbi(candidates: &[Vec<f64>], score: impl Fn(f64, f64) -> f64) -> Vec<f64> {
    let Some(first) = candidates.first() else { return Vec::new() };
    let mut best = vec![0.0; first.len()];
    let mut back: Vec<Vec<usize>> = Vec::with_capacity(candidates.len());
    for k in 1..candidates.len() {
        let width = candidates[k].len();
        let mut next = vec![f64::NEG_INFINITY; width];
        let mut from = vec![0usize; width];
        for (j, &b) in candidates[k].iter().enumerate() {
            for (i, &a) in candidates[k - 1].iter().enumerate() {
                let s = best[i] + score(a, b);
                if s > next[j] {
                    next[j] = s;
                    from[j] = i;
                }
            }
        }
        back.push(from);
        best = next;
    }
    let mut j = (0..best.len()).max_by(|&a, &b| best[a].total_cmp(&best[b])).unwrap_or(0);
    let mut path = vec![0.0; candidates.len()];
    for k in (0..candidates.len()).rev() {
        path[k] = candidates[k][j];
        if k > 0 {
            j = back[k - 1][j];
        }
    }
    path
}

/// `valid` (relative chainage, every `dx`) with the insides of spans `odd` of `supports` left out.
fn without_odd(valid: &[bool], dx: f64, supports: &[f64], odd: &[usize]) -> Vec<bool> {
    let mut v = valid.to_vec();
    for &s in odd {
        leave_out_between(&mut v, 0.0, dx, supports[s], supports[s + 1]);
    }
    v
}

/// `valid` (samples every `dx` from chainage `x0`) false strictly between chainages `a` and `b`: an odd span's
/// inside, left out of the fits.
pub fn leave_out_between(valid: &mut [bool], x0: f64, dx: f64, a: f64, b: f64) {
    let from = ((a - x0) / dx).floor().max(0.0) as usize;
    let to = (((b - x0) / dx).ceil().max(0.0) as usize).min(valid.len());
    for (i, v) in valid.iter_mut().enumerate().take(to).skip(from) {
        let x = x0 + i as f64 * dx;
        if x > a && x < b {
            *v = false;
        }
    }
}

/// Supports and droppers within `0..=length` (relative chainage), as layout points at `x0 + x`; spans `odd`
/// get no droppers.
fn place_points(supports: &[f64], pattern: &Pattern, odd: &[usize], x0: f64, length: f64) -> Vec<LayoutPoint> {
    let inside = |x: f64| x >= 0.0 && x <= length;
    let mut points = Vec::new();
    for (s, w) in supports.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        if inside(a) {
            points.push(LayoutPoint { x_m: x0 + a, kind: PointKind::Support, span: s, in_span: 0.0 });
        }
        let droppers = if odd.contains(&s) { Vec::new() } else { pattern.place(a, b) };
        for (j, x) in droppers.into_iter().enumerate() {
            if inside(x) {
                points.push(LayoutPoint {
                    x_m: x0 + x,
                    kind: PointKind::Dropper(j),
                    span: s,
                    in_span: (x - a) / (b - a),
                });
            }
        }
    }
    if let Some(&last) = supports.last() {
        if inside(last) {
            points.push(LayoutPoint {
                x_m: x0 + last,
                kind: PointKind::Support,
                span: supports.len() - 1,
                in_span: 0.0,
            });
        }
    }
    points
}

/// All held points of spans `from..to` (supports and droppers, relative chainage), in order.
fn held_points(supports: &[f64], pattern: &Pattern, from: usize, to: usize) -> Vec<f64> {
    let mut out = Vec::new();
    for s in from..to {
        out.push(supports[s]);
        out.extend(pattern.place(supports[s], supports[s + 1]));
    }
    out.push(supports[to]);
    out
}

/// The string fit's sum of squares over `points` (relative chainage).
fn sse(z: &[f64], valid: &[bool], dx: f64, points: &[f64], sag_per_m: f64) -> f64 {
    fit_heights(&Trace { z, valid, x0: 0.0, dx }, points, sag_per_m).sse
}

/// The string fit's sum of squares over `points` (relative chainage), span by span of `supports`: before the
/// first support, in each span, after the last.
fn sse_by_span(z: &[f64], valid: &[bool], dx: f64, supports: &[f64], points: &[f64], sag_per_m: f64) -> Vec<f64> {
    let trace = Trace { z, valid, x0: 0.0, dx };
    let sag = sag_at_samples(&trace, points);
    let y: Vec<f64> = z.iter().zip(&sag).map(|(z, s)| z + sag_per_m * s).collect();
    let (_, fitted, _) = fit_hats(&trace, points, &y);
    let mut out = vec![0.0; supports.len() + 1];
    let mut span = 0;
    for i in 0..z.len() {
        while span < supports.len() && supports[span] <= i as f64 * dx {
            span += 1;
        }
        if valid[i] && fitted[i].is_finite() && y[i].is_finite() {
            out[span] += (y[i] - fitted[i]) * (y[i] - fitted[i]);
        }
    }
    out
}

/// Golden-section minimum of `f` on `[a, b]`.
pub(crate) fn golden(mut a: f64, mut b: f64, iterations: usize, f: impl Fn(f64) -> f64) -> f64 {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..iterations {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}

/// Each support moved (with its two spans' droppers, which follow the pattern) to where the string fits the
/// two spans best, within `reach` m, in turn, twice over.
fn refine_supports(
    z: &[f64],
    valid: &[bool],
    dx: f64,
    pattern: &Pattern,
    mut supports: Vec<f64>,
    sag_per_m: f64,
    reach: f64,
) -> Vec<f64> {
    for _ in 0..2 {
        for s in 0..supports.len() {
            let (from, to) = (s.saturating_sub(1), (s + 1).min(supports.len() - 1));
            if to <= from {
                continue;
            }
            let trial = |x: f64| {
                let mut t = supports.clone();
                t[s] = x;
                sse(z, valid, dx, &held_points(&t, pattern, from, to), sag_per_m)
            };
            // Coarse steps first (the sum of squares is rough at the scale of a sample), then golden section.
            let step = dx;
            let steps = (reach / step).round() as i64;
            let coarse = (-steps..=steps)
                .map(|k| supports[s] + k as f64 * step)
                .min_by(|&a, &b| trial(a).total_cmp(&trial(b)))
                .unwrap_or(supports[s]);
            supports[s] = golden(coarse - step, coarse + step, 16, trial);
        }
    }
    supports
}

/// Where point `j` of `pattern` may move within `reach` m: no closer than [`CLOSEST_POINTS_M`] to the points
/// beside it, the supports included (empty, `lo >= hi`, where it stands too close already).
fn room(pattern: &Pattern, j: usize, reach: f64) -> (f64, f64) {
    let here = pattern.offsets[j];
    let (before, after) = neighbours(pattern, j);
    ((here - reach).max(before + CLOSEST_POINTS_M), (here + reach).min(after - CLOSEST_POINTS_M))
}

/// The places of the points either side of point `j` of `pattern`, the supports (0 and the span) included.
fn neighbours(pattern: &Pattern, j: usize) -> (f64, f64) {
    let before = if j == 0 { 0.0 } else { pattern.offsets[j - 1] };
    (before, pattern.offsets.get(j + 1).copied().unwrap_or(pattern.span))
}

/// Each dropper's place in the pattern moved (in every span at once) to where the string fits the whole
/// record best, within a metre, in turn, twice over.
fn refine_pattern(
    z: &[f64],
    valid: &[bool],
    dx: f64,
    mut pattern: Pattern,
    supports: &[f64],
    sag_per_m: f64,
) -> Pattern {
    let last = supports.len() - 1;
    for _ in 0..2 {
        for j in 0..pattern.offsets.len() {
            let (lo, hi) = room(&pattern, j, f64::INFINITY);
            if lo >= hi {
                continue;
            }
            let trial = |c: f64| {
                let mut p = pattern.clone();
                p.offsets[j] = c;
                sse(z, valid, dx, &held_points(supports, &p, 0, last), sag_per_m)
            };
            let step = dx;
            let here = pattern.offsets[j];
            let coarse = (-4..=4)
                .map(|k| here + k as f64 * step)
                .filter(|&c| c > lo && c < hi)
                .min_by(|&a, &b| trial(a).total_cmp(&trial(b)))
                .unwrap_or(here);
            pattern.offsets[j] = golden((coarse - step).max(lo), (coarse + step).min(hi), 16, trial);
        }
    }
    pattern
}

/// Which of a span's held points (`phases` in the span, m, with their `strengths`) is the support: the one at
/// the record's support marks when it has them, else the one whose two neighbouring gaps both differ from the
/// typical gap by over 12 % and least from each other (the first and last droppers stand closer to, or further
/// from, their supports than to each other), else (every gap alike) the strongest, said to be ambiguous.
fn choose_support(phases: &[f64], strengths: &[f64], span: f64, mark_phase: Option<f64>) -> (usize, SupportEvidence) {
    let m = phases.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| phases[a].total_cmp(&phases[b]));
    let in_order = gaps_from(phases, &order, span);
    let gap = |i: usize| in_order[i];
    let mut gaps = in_order.clone();
    gaps.sort_by(f64::total_cmp);
    let typical = gaps[m / 2];
    if let Some(target) = mark_phase {
        let d = |i: usize| {
            let d = (phases[i] - target).abs();
            d.min(span - d)
        };
        return ((0..m).min_by(|&a, &b| d(a).total_cmp(&d(b))).unwrap_or(0), SupportEvidence::Marks);
    }
    let odd = |g: f64| (g - typical).abs() > 0.12 * typical;
    let mut candidates: Vec<(usize, f64)> = (0..m)
        .filter_map(|i| {
            let (before, after) = (gap((i + m - 1) % m), gap(i));
            let alike = (before - after).abs();
            (odd(before) && odd(after) && alike < 0.3 * typical).then_some((order[i], alike))
        })
        .collect();
    candidates.sort_by(|a, b| a.1.total_cmp(&b.1));
    match candidates.as_slice() {
        [(one, _)] => (*one, SupportEvidence::Pattern),
        [(one, a), (_, b), ..] if b - a > 0.1 * typical => (*one, SupportEvidence::Pattern),
        _ => match evenly_between(&in_order) {
            Some(i) => (order[i], SupportEvidence::Pattern),
            None => {
                ((0..m).max_by(|&a, &b| strengths[a].total_cmp(&strengths[b])).unwrap_or(0), SupportEvidence::Ambiguous)
            }
        },
    }
}

/// The gaps of a span's held points in order of phase: `gaps[i]` from point `order[i]` to the next, m.
fn gaps_from(phases: &[f64], order: &[usize], span: f64) -> Vec<f64> {
    let m = order.len();
    (0..m).map(|i| (phases[order[(i + 1) % m]] - phases[order[i]] + span) % span).collect()
}

/// Where every gap is within 12 % of the others, the one point (its place in `gaps`' order) that, taken for
/// the support, leaves the droppers between the first and the last evenly spaced, as designers place them, and
/// the first and the last as far from their supports: the spread of the gaps so read is under
/// [`EVEN_SPREAD_M`] there and over [`UNEVEN_SPREAD_M`] at every other point. Taken at a dropper, the support
/// puts the two gaps beside the true support among the even ones: on the Python generator's 45 m spans with the
/// first dropper 6 m out and 5.5 m between droppers (a support gap 9 % longer), the strongest kink was a
/// dropper's and the supports lay 6-17 m off in 4 of its 80 records. None where the support's gaps are the
/// droppers' too (every point then reads alike), or differ from them by less than the places are known to.
fn evenly_between(gaps: &[f64]) -> Option<usize> {
    let m = gaps.len();
    if m < 4 {
        return None;
    }
    // Taken at point i: the gap after it is the first dropper's, the gap before it the last's.
    let spread = |i: usize| {
        let inner: Vec<f64> = (1..m - 1).map(|k| gaps[(i + k) % m]).collect();
        let (lo, hi) = inner.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &g| (lo.min(g), hi.max(g)));
        (hi - lo).max((gaps[i] - gaps[(i + m - 1) % m]).abs())
    };
    let best = (0..m).min_by(|&a, &b| spread(a).total_cmp(&spread(b)))?;
    let even = spread(best) < EVEN_SPREAD_M;
    let others_uneven = (0..m).filter(|&i| i != best).all(|i| spread(i) > UNEVEN_SPREAD_M);
    (even && others_uneven).then_some(best)
}

/// Each pattern point's force (support first) as a share of the force that holds its two half intervals of
/// wire (`w (L1 + L2) / 2`): the median over the spans (about 1 for a held point, about 0 where nothing holds
/// the wire; a median, so that one span's anomaly does not make one) and the fraction of spans where it holds
/// over a tenth (a held point does in all; a knot that only soaks up what a neighbour's misplaced kink leaves,
/// or a wave's passing crest, in some).
fn held_shares(
    z: &[f64],
    valid: &[bool],
    dx: f64,
    supports: &[f64],
    pattern: &Pattern,
    sag_per_m: f64,
) -> Vec<(f64, f64)> {
    let last = supports.len() - 1;
    let points = held_points(supports, pattern, 0, last);
    let fit = fit_heights(&Trace { z, valid, x0: 0.0, dx }, &points, sag_per_m).with_forces(sag_per_m, 1.0);
    let per = pattern.offsets.len() + 1;
    (0..per)
        .map(|q| {
            let mut shares: Vec<f64> = (q..points.len())
                .step_by(per)
                .filter(|&k| k > 0 && k + 1 < points.len() && fit.force_n[k].is_finite())
                .map(|k| fit.force_n[k] / (sag_per_m * (points[k + 1] - points[k - 1]) / 2.0))
                .collect();
            if shares.is_empty() {
                return (f64::NAN, 0.0);
            }
            let mid = shares.len() / 2;
            let median = *shares.select_nth_unstable_by(mid, f64::total_cmp).1;
            // The spans where it holds in the median's sense: over a tenth of its weight as
            // [`hold_strength`] counts it.
            let sense = median.signum();
            let holding = shares.iter().filter(|&&v| v * sense > 0.0 && hold_strength(v) > 0.1).count() as f64
                / shares.len() as f64;
            (median, holding)
        })
        .collect()
}

/// Drops pattern points that hold nothing and adds the places that hold the wire: a point stays if, over the
/// record, it holds at least a tenth of its two half intervals' weight; a place is added if, put into the
/// pattern, it holds at least 0.15 of theirs (a first dropper beside a steady arm set high may hold only a
/// quarter), over a tenth in at least 60 % of the spans (a knot that only soaks up a neighbour's misplaced
/// kink does in a tenth), and lowers the string fit's sum of squares by more than the noise would
/// (`sigma^2 (K + 6 sqrt(2 K))`, `K` the heights it adds, one a span), its neighbours refined with it and
/// without it. Held by forces, not by the sum of squares alone: any knot lowers it a little where the model is
/// not exact. Two points may stand [`CLOSEST_POINTS_M`] apart, and closer than [`CROWDED_M`] only where both
/// hold firmly: a stitched line's first droppers stand 2-3 m from their supports.
fn clean_pattern(
    z: &[f64],
    valid: &[bool],
    dx: f64,
    mut pattern: Pattern,
    supports: &[f64],
    sag_per_m: f64,
    sigma: f64,
) -> Pattern {
    let last = supports.len() - 1;
    let k = last as f64;
    let threshold = sigma * sigma * (k + 6.0 * (2.0 * k).sqrt());
    let total = |p: &Pattern| sse(z, valid, dx, &held_points(supports, p, 0, last), sag_per_m);
    let by_span = |p: &Pattern| sse_by_span(z, valid, dx, supports, &held_points(supports, p, 0, last), sag_per_m);
    for _ in 0..2 * (pattern.offsets.len() + 4) {
        let held = held_shares(z, valid, dx, supports, &pattern, sag_per_m);
        let shares: Vec<f64> = held.iter().map(|s| s.0).collect();
        // Two points within `CROWDED_M` of each other (or of the support) share one kink, unless the weaker
        // holds the wire firmly (a support whose first droppers stand 2.5 m away): the weaker goes; within
        // `CLOSEST_POINTS_M`, always.
        let places: Vec<f64> = std::iter::once(0.0).chain(pattern.offsets.iter().copied()).collect();
        let crowded = (1..places.len()).find_map(|q| {
            let next = places.get(q + 1).copied().unwrap_or(pattern.span);
            let (gap, other) = if places[q] - places[q - 1] <= next - places[q] {
                (places[q] - places[q - 1], q - 1)
            } else {
                (next - places[q], (q + 1) % places.len())
            };
            let weaker = if other != 0 && hold_strength(shares[other]) < hold_strength(shares[q]) { other } else { q };
            (gap < CLOSEST_POINTS_M || (gap < CROWDED_M && !holds_firmly(held[weaker]))).then_some(weaker)
        });
        if let Some(q) = crowded.filter(|&q| q > 0 && pattern.offsets.len() > 1) {
            pattern.offsets.remove(q - 1);
            continue;
        }
        // The weakest point, if it holds nothing.
        let weakest = (1..shares.len())
            .filter(|&q| shares[q].is_finite())
            .min_by(|&a, &b| hold_strength(shares[a]).total_cmp(&hold_strength(shares[b])));
        if let Some(q) = weakest.filter(|&q| hold_strength(shares[q]) < 0.1 && pattern.offsets.len() > 1) {
            pattern.offsets.remove(q - 1);
            continue;
        }
        // The place that gains most, at least `CLOSEST_POINTS_M` from the points there are, if it holds the
        // wire; its gain (ranked, and held to the threshold) is what it gains over the record less the most it
        // gains in one span: a mass clamped in one span gains more there than a weakly held first dropper does
        // over the whole record. (Trying the next places where the best held nothing took a platform
        // oscillation's crests at five to the span for droppers.)
        let now = by_span(&pattern);
        let taken: Vec<f64> =
            std::iter::once(0.0).chain(pattern.offsets.iter().copied()).chain(std::iter::once(pattern.span)).collect();
        let best = (0..)
            .map(|i| CLOSEST_POINTS_M + i as f64 * dx)
            .take_while(|&x| x < pattern.span - CLOSEST_POINTS_M)
            .filter(|&x| taken.iter().all(|&t| (t - x).abs() >= CLOSEST_POINTS_M))
            .map(|x| {
                let gains: Vec<f64> = now.iter().zip(by_span(&with_point(&pattern, x))).map(|(a, b)| a - b).collect();
                (x, gains.iter().sum::<f64>() - gains.iter().copied().fold(0.0, f64::max))
            })
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let Some((x, gain)) = best.filter(|&(_, gain)| gain > threshold) else { break };
        // Beside a point there is, the place may be a kink that point merges with on its other side (the fold
        // put one point between a support and a first dropper 2.5 m away, nearer the dropper, and the best
        // place to add is then beside the dropper, not at the support): both are refined, the better kept.
        let span = pattern.span;
        let nearest = taken.iter().copied().min_by(|a, b| (a - x).abs().total_cmp(&(b - x).abs())).unwrap_or(x);
        let mirror = (2.0 * nearest - x).rem_euclid(span);
        let mirrored = ((nearest - x).abs() < CROWDED_M + 1.0
            && mirror > CLOSEST_POINTS_M
            && mirror < span - CLOSEST_POINTS_M
            && taken.iter().all(|&t| (t - mirror).abs() >= CLOSEST_POINTS_M))
        .then(|| refined_addition(&pattern, mirror, &total));
        let (candidate, j, own_gain) = match (refined_addition(&pattern, x, &total), mirrored) {
            (here, Some(there)) if total(&there.0) < total(&here.0) => there,
            (here, _) => here,
        };
        let shares = held_shares(z, valid, dx, supports, &candidate, sag_per_m);
        let share = shares[j + 1];
        // Held: a share of its weight in most spans; or, where the fit gains five times what noise could (a
        // weakly held point beside a registration point set high holds a tenth of its weight or less), a
        // positive share in nearly half of them (a wave's crest holds with either sign). Within `CROWDED_M`
        // of a point there is, firmly held only; and not pressed against a neighbour (refined to the least
        // distance allowed: that is the neighbour's kink, or a wave's crest beside it).
        let ((before, after), at) = (neighbours(&candidate, j), candidate.offsets[j]);
        let crowded = at - before < CROWDED_M || after - at < CROWDED_M;
        let pressed = (at - before).min(after - at) < CLOSEST_POINTS_M + 0.05;
        let holds = own_gain > threshold
            && !pressed
            && (holds_firmly(share) || (!crowded && gain >= 5.0 * threshold && share.0 >= 0.05 && share.1 >= 0.4));
        if !holds {
            break;
        }
        pattern = candidate;
    }
    pattern
}

/// Whether a point (its median share of its weight, and the share of spans where it holds over a tenth; see
/// [`held_shares`]) holds the wire firmly: over 0.15 of its weight as [`hold_strength`] counts it, and over a
/// tenth in 60 % of the spans.
fn holds_firmly((share, holding): (f64, f64)) -> bool {
    hold_strength(share) >= 0.15 && holding >= 0.6
}

/// How strongly a point holds the wire, from its force as a share of its weight: the share itself where it
/// pulls the wire up, [`PRESSING_WEIGHT`] of it where it presses the wire down. A point that presses down
/// span after span is still held (a steady arm set low; the first dropper beside one set high: the Python
/// generator's sweep makes both, and 8 of its 80 records were laid out one or two droppers short without
/// them), but a knot between droppers presses a little wherever the wire sags more than the declared tension
/// says (a fifth of its weight at 27 kN against 30), so pressing counts for less: firmly held from 0.4 of its
/// weight pressing, against 0.15 pulling.
fn hold_strength(share: f64) -> f64 {
    if share >= 0.0 {
        share
    } else {
        -PRESSING_WEIGHT * share
    }
}

/// `pattern` with a point at `x`.
fn with_point(pattern: &Pattern, x: f64) -> Pattern {
    let mut p = pattern.clone();
    p.offsets.push(x);
    p.offsets.sort_by(f64::total_cmp);
    p
}

/// `pattern` with a point added at `x` and refined to where `total` (the string fit's sum of squares) is
/// least within a metre, then its two neighbours (a kink the pattern lacked pulls the points beside it toward
/// itself: a support whose first droppers stand 2.5 m away kinks the wire little, and the fold placed its
/// neighbours half a metre its way), in turn until nothing moves, [`ADDITION_ROUNDS`] times at most (a
/// neighbour pressed against the new point by the least distance allowed may need to go further); the new
/// point's index among the offsets; and what the new point gains of itself: the sum of squares with its
/// neighbours refined alike but without it, less that with it (a point beside a misplaced one gains by
/// standing in for it).
fn refined_addition(pattern: &Pattern, x: f64, total: &impl Fn(&Pattern) -> f64) -> (Pattern, usize, f64) {
    let mut candidate = with_point(pattern, x);
    let j = candidate.offsets.partition_point(|&c| c < x);
    refine_until_still(&mut candidate, &[Some(j), j.checked_sub(1), Some(j + 1)], total);
    let mut without = pattern.clone();
    refine_until_still(&mut without, &[j.checked_sub(1), Some(j)], total);
    let own_gain = total(&without) - total(&candidate);
    (candidate, j, own_gain)
}

/// [`refine_points`] over and over until no point moves a centimetre, [`ADDITION_ROUNDS`] times at most.
fn refine_until_still(pattern: &mut Pattern, which: &[Option<usize>], total: &impl Fn(&Pattern) -> f64) {
    for _ in 0..ADDITION_ROUNDS {
        let was = pattern.offsets.clone();
        refine_points(pattern, which, total);
        if pattern.offsets.iter().zip(&was).all(|(a, b)| (a - b).abs() < 0.01) {
            break;
        }
    }
}

/// Points `which` of `pattern` in turn (those that exist) moved to where `total` is least within a metre.
fn refine_points(pattern: &mut Pattern, which: &[Option<usize>], total: &impl Fn(&Pattern) -> f64) {
    for &k in which.iter().flatten() {
        if k < pattern.offsets.len() {
            let (lo, hi) = room(pattern, k, 1.0);
            if lo < hi {
                pattern.offsets[k] = golden(lo, hi, 16, |c| {
                    let mut p = pattern.clone();
                    p.offsets[k] = c;
                    total(&p)
                });
            }
        }
    }
}

/// The string fit's sum of squares over `knots`, less what the record's strongest line (a measuring
/// platform's oscillation) takes of its residual: candidate layouts are compared on what they explain of the
/// wire, not on how many knots they can put on a wave's crests.
fn sse_after_best_line(z: &[f64], valid: &[bool], dx: f64, knots: &[f64], sag_per_m: f64) -> f64 {
    let trace = Trace { z, valid, x0: 0.0, dx };
    let sag = super::line::sag_at_samples(&trace, knots);
    let y: Vec<f64> = z.iter().zip(&sag).map(|(z, s)| z + sag_per_m * s).collect();
    let (_, fitted, _) = super::line::fit_hats(&trace, knots, &y);
    // A fit that leaves samples between its points without a height has failed (two points whose only data is
    // one sample between them make the system singular): it fits nothing, and must not read as the empty sum's
    // zero, which won every comparison.
    let (first, last) = (knots.first().copied().unwrap_or(0.0), knots.last().copied().unwrap_or(0.0));
    let inside = |i: usize| (first..=last).contains(&(i as f64 * dx));
    if (0..z.len()).any(|i| valid[i] && inside(i) && !fitted[i].is_finite()) {
        return f64::INFINITY;
    }
    let residual: Vec<f64> =
        (0..z.len()).map(|i| if valid[i] && fitted[i].is_finite() { y[i] - fitted[i] } else { f64::NAN }).collect();
    let plain: f64 = residual.iter().filter(|v| v.is_finite()).map(|v| v * v).sum();
    let lines = super::effects::platform_oscillation::record_lines(z, valid, dx, 30.0, 3);
    let project = |g: Vec<f64>| -> Vec<f64> {
        let (_, f, _) = super::line::fit_hats(&trace, knots, &g);
        g.iter().zip(&f).map(|(a, b)| a - b).collect()
    };
    lines
        .into_iter()
        .filter_map(|w| {
            let k = 2.0 * std::f64::consts::PI / w;
            let s = project((0..z.len()).map(|i| libm::sin(k * i as f64 * dx)).collect());
            let c = project((0..z.len()).map(|i| libm::cos(k * i as f64 * dx)).collect());
            let rows: Vec<usize> =
                (0..z.len()).filter(|&i| residual[i].is_finite() && s[i].is_finite() && c[i].is_finite()).collect();
            let columns = vec![rows.iter().map(|&i| s[i]).collect(), rows.iter().map(|&i| c[i]).collect()];
            let y: Vec<f64> = rows.iter().map(|&i| residual[i]).collect();
            super::lsq::fit(&columns, &y, None).ok().map(|f| f.sse)
        })
        .fold(plain, f64::min)
}

#[cfg(test)]
mod tests {
    use super::{divisor_of_span, evenly_between, sse_after_best_line};

    #[test]
    fn the_divisor_of_a_span_is_its_half_first_then_its_third_where_it_scores() {
        let periods: Vec<f64> = (0..1101).map(|k| 35.0 + 0.05 * k as f64).collect();
        // Structure peaking at 45.05 and 30.0 m (a fold's), nothing elsewhere.
        let peak = |p: f64, at: f64, height: f64| height * (-((p - at) / 0.1).powi(2)).exp();
        let scores: Vec<f64> = periods.iter().map(|&p| peak(p, 45.05, 0.84) + peak(p, 30.0, 0.9)).collect();
        // The half of 90 m, refined to its peak within half a metre.
        assert_eq!(divisor_of_span(&periods, &scores, 90.0, 0.6).map(|p| (p * 100.0).round() / 100.0), Some(45.05));
        // Under the least share, no half; the third of 90 m (30 m) is outside the scan.
        assert_eq!(divisor_of_span(&periods, &scores, 90.0, 0.9), None);
        // Of 120 m, the half (60 m) and the third (40 m) score nothing: none; then the third where it scores.
        assert_eq!(divisor_of_span(&periods, &scores, 120.0, 0.6), None);
        let scores: Vec<f64> = periods.iter().map(|&p| peak(p, 40.0, 0.7)).collect();
        assert_eq!(divisor_of_span(&periods, &scores, 120.0, 0.6).map(|p| (p * 100.0).round() / 100.0), Some(40.0));
    }

    /// A span's gaps from its support: the first dropper `first` m out, `n` droppers evenly to the last.
    fn gaps(span: f64, first: f64, n: usize) -> Vec<f64> {
        let inner = (span - 2.0 * first) / (n - 1) as f64;
        std::iter::once(first).chain(std::iter::repeat_n(inner, n - 1)).chain(std::iter::once(first)).collect()
    }

    #[test]
    fn the_support_is_the_point_with_the_droppers_even_between_the_first_and_the_last() {
        // 45 m, the first dropper 6 m out, 7 droppers 5.5 m apart (the support gap 9 % longer), read from
        // each point in turn: the support found wherever the reading starts, with 0.08 m of error on a gap.
        let g = gaps(45.0, 6.0, 7);
        for start in 0..g.len() {
            let mut read: Vec<f64> = g.iter().cycle().skip(start).take(g.len()).copied().collect();
            read[2] += 0.08;
            let support = (g.len() - start) % g.len();
            assert_eq!(evenly_between(&read), Some(support), "read from point {start}: {read:?}");
        }
    }

    #[test]
    fn no_point_is_the_support_where_every_reading_is_alike_or_none_is_even() {
        // Every gap alike, the support's too (48 m, 6 droppers 48 / 7 m apart and as far from the supports):
        // every point reads alike.
        assert_eq!(evenly_between(&gaps(48.0, 48.0 / 7.0, 6)), None);
        // The support's gaps 0.3 m longer than the droppers' (5.5 against 5.2 m): the other points read
        // nearly as even, within what a pattern's places can be known to.
        assert_eq!(evenly_between(&gaps(42.2, 5.5, 7)), None);
        // Gaps uneven everywhere (a pattern misread): nothing is even between the first and the last.
        assert_eq!(evenly_between(&[6.0, 5.0, 6.5, 5.5, 7.0, 5.0, 6.0]), None);
    }

    #[test]
    fn a_string_fit_that_fails_fits_nothing() {
        // Heights every metre over 100 m and points at 10.5 and 11.5 m with nothing held between 10 and 10.5 m
        // nor between 11.5 and 11.9 m: the only sample the two points share (11 m) cannot fix both, the system
        // is singular and every fitted height is NaN. That once read as a sum of squares of zero, the best fit
        // of all, and a degenerate layout won the information criterion over sound ones.
        let z: Vec<f64> = (0..100).map(|i| 5.3 + 1e-3 * (0.3 * i as f64).sin()).collect();
        let valid = vec![true; z.len()];
        let singular = [0.0, 10.0, 10.5, 11.5, 11.9, 99.0];
        assert_eq!(sse_after_best_line(&z, &valid, 1.0, &singular, 1e-4), f64::INFINITY);
        // Points that each hold samples of their own fit, and leave some of the wave over.
        let sse = sse_after_best_line(&z, &valid, 1.0, &[0.0, 10.0, 30.0, 60.0, 99.0], 1e-4);
        assert!(sse.is_finite() && sse > 0.0, "{sse}");
    }
}
