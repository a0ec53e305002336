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
use super::line::{fit_heights, Trace};
use super::noise::noise_level;
use super::DiagnoseError;

/// Knobs of the layout search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct LayoutSettings {
    /// Half width of the kink filter, m.
    pub kink_half_width_m: f64,
    /// Where a dropper interval and a span may lie, m.
    pub interval_range_m: (f64, f64),
    pub span_range_m: (f64, f64),
    /// Spans folded together in one block.
    pub block_spans: usize,
    /// How far a support may stand from where the span before it puts it, m, and the prior's standard
    /// deviation of a span about the record's span.
    pub support_search_m: f64,
    pub span_sigma_m: f64,
}

impl Default for LayoutSettings {
    fn default() -> Self {
        LayoutSettings {
            kink_half_width_m: 2.5,
            interval_range_m: (4.0, 15.0),
            span_range_m: (35.0, 90.0),
            block_spans: 8,
            support_search_m: 2.0,
            span_sigma_m: 0.6,
        }
    }
}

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
    /// The gaps next to the support differ from the dropper interval.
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

/// Finds the layout of record heights `z` (m, every `dx` from chainage `x0`; `valid` false in overlaps);
/// `marks`: support chainages from the record, if it has them; `sag_per_m`: the declared `w / H`, 1/m, for the
/// refinement by the string fit.
pub fn find_layout(
    z: &[f64],
    valid: &[bool],
    x0: f64,
    dx: f64,
    marks: Option<&[f64]>,
    sag_per_m: f64,
    settings: &LayoutSettings,
) -> Result<LineLayout, DiagnoseError> {
    let n = z.len();
    let length = (n.saturating_sub(1)) as f64 * dx;
    if length < 2.5 * settings.span_range_m.0 {
        return Err(DiagnoseError::TooShort { length_m: length, needed_m: 2.5 * settings.span_range_m.0 });
    }
    let filter = KinkFilter::new(dx, settings.kink_half_width_m);
    let prof = profile(z, valid, &filter);
    let ok: Vec<bool> = prof.slope_change.iter().map(|v| v.is_finite()).collect();
    let p: Vec<f64> = prof.slope_change.iter().map(|v| if v.is_finite() { -v } else { 0.0 }).collect();

    // The span: the period at which the profile, folded block by block, keeps the most structure (mean
    // square of the folded profile less what noise alone leaves in it). Folding at a divisor of the span
    // smears the pattern; at a multiple it keeps it but with more noise: the shortest period within 5 % of
    // the best is taken.
    let noise = filter.slope_noise(noise_level(z, valid).unwrap_or(1e-3)).max(1e-9);
    let scan_end = n.min((6000.0 / dx) as usize);
    let structure = |period: f64| -> f64 {
        let block = ((settings.block_spans as f64 * period / dx) as usize).max(1);
        let (mut total, mut blocks) = (0.0, 0usize);
        let mut start = 0;
        while start + block / 2 < scan_end {
            let end = (start + block).min(scan_end);
            let f = fold(&p, &ok, dx, period, start..end);
            let periods = ((end - start) as f64 * dx / period).max(1.0);
            let mean_square = f.iter().map(|v| v * v).sum::<f64>() / f.len() as f64;
            total += mean_square - noise * noise / periods;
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
    let scores: Vec<f64> = periods.iter().map(|&s| structure(s)).collect();
    let best = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let span = periods
        .iter()
        .zip(&scores)
        .enumerate()
        .find(|&(i, (_, &v))| {
            let local = (i == 0 || v >= scores[i - 1]) && (i + 1 == scores.len() || v >= scores[i + 1]);
            local && v >= 0.95 * best
        })
        .map(|(_, (&s, _))| s)
        .ok_or(DiagnoseError::NoPattern { what: "no span: the record's kinks do not repeat at 35-90 m" })?;
    if std::env::var("CWI_DEBUG_LAYOUT").is_ok() {
        for (s, v) in periods.iter().zip(&scores).step_by(4) {
            eprintln!("fold {s:.2} {:.3e}", v / (noise * noise));
        }
    }
    // The pattern must stand out: its structure well above what noise leaves at other periods.
    let mut sorted = scores.clone();
    sorted.sort_by(f64::total_cmp);
    let typical = sorted[sorted.len() / 2].max(f64::MIN_POSITIVE);
    if best < 3.0 * typical {
        return Err(DiagnoseError::NoPattern {
            what: "no dropper pattern: the record's kinks do not repeat span after span",
        });
    }
    // Fold block by block, each block aligned to the sum of those before it (real spans drift).
    let block = ((settings.block_spans as f64 * span / dx) as usize).max(1);
    let bins = (span / dx).round() as usize;
    let mut folded = vec![0.0; bins];
    let mut shifts = Vec::new();
    let mut start = 0;
    while start < n {
        let end = (start + block).min(n);
        let f = fold(&p, &ok, dx, span, start..end);
        let shift = if shifts.is_empty() {
            0
        } else {
            (0..bins)
                .max_by(|&a, &b| {
                    let score = |s: usize| (0..bins).map(|k| folded[k] * f[(k + s) % bins]).sum::<f64>();
                    score(a).total_cmp(&score(b))
                })
                .unwrap_or(0)
        };
        // A block can drift by a metre or two only.
        let limit = (settings.support_search_m / dx) as usize;
        let shift = if shift.min(bins - shift) <= limit { shift } else { 0 };
        for k in 0..bins {
            folded[k] += f[(k + shift) % bins];
        }
        shifts.push(shift);
        start = end;
    }

    // The pattern: the folded profile's peaks.
    let top = folded.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let separation = ((0.5 * settings.interval_range_m.0 / dx) as usize).max(1);
    let mut peaks: Vec<usize> = (0..bins)
        .filter(|&k| {
            let v = folded[k];
            v > 0.3 * top && (1..=separation).all(|d| v >= folded[(k + d) % bins] && v > folded[(k + bins - d) % bins])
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
    if std::env::var("CWI_DEBUG_LAYOUT").is_ok() {
        eprintln!("peaks {:?}", peaks.iter().map(|&k| (phase(k), folded[k] / top)).collect::<Vec<_>>());
    }

    // Which peak is the support.
    let m = peaks.len();
    let gap = |i: usize| (phase(peaks[(i + 1) % m]) - phase(peaks[i]) + span) % span;
    let mut gaps: Vec<f64> = (0..m).map(gap).collect();
    gaps.sort_by(f64::total_cmp);
    let typical = gaps[m / 2];
    let (support_peak, evidence) = match marks.filter(|m| !m.is_empty()) {
        Some(marks) => {
            let folded_mark = |x: f64| ((x - x0) % span + span) % span;
            let target = folded_mark(marks[0]);
            let k = (0..m)
                .min_by(|&a, &b| {
                    let d = |i: usize| {
                        let d = (phase(peaks[i]) - target).abs();
                        d.min(span - d)
                    };
                    d(a).total_cmp(&d(b))
                })
                .unwrap_or(0);
            (k, SupportEvidence::Marks)
        }
        None => {
            // The support's two neighbouring gaps are both unlike the interval (and alike, the layout being
            // symmetric): of the peaks whose gaps both differ from the interval by over 12 %, the one whose
            // gaps differ least from each other.
            let odd = |g: f64| (g - typical).abs() > 0.12 * typical;
            let mut candidates: Vec<(usize, f64)> = (0..m)
                .filter_map(|i| {
                    let (before, after) = (gap((i + m - 1) % m), gap(i));
                    let alike = (before - after).abs();
                    (odd(before) && odd(after) && alike < 0.3 * typical).then_some((i, alike))
                })
                .collect();
            candidates.sort_by(|a, b| a.1.total_cmp(&b.1));
            match candidates.as_slice() {
                [(one, _)] => (*one, SupportEvidence::Pattern),
                [(one, a), (_, b), ..] if b - a > 0.1 * typical => (*one, SupportEvidence::Pattern),
                _ => {
                    let k = (0..m).max_by(|&a, &b| folded[peaks[a]].total_cmp(&folded[peaks[b]])).unwrap_or(0);
                    (k, SupportEvidence::Ambiguous)
                }
            }
        }
    };
    let support_phase = phase(peaks[support_peak]);
    let mut pattern: Vec<f64> =
        (0..m).filter(|&i| i != support_peak).map(|i| (phase(peaks[i]) - support_phase + span) % span).collect();
    pattern.sort_by(f64::total_cmp);
    let u: Vec<f64> = pattern.iter().map(|x| x / span).collect();

    // Supports by Viterbi: candidate places around where the block's phase puts each support.
    let first = support_phase - span;
    let count = ((length - first) / span).ceil() as usize + 2;
    let radius = (settings.support_search_m / dx).round() as i64;
    let candidates: Vec<Vec<f64>> = (0..count)
        .map(|k| {
            let nominal = first + k as f64 * span;
            let b = ((nominal.max(0.0) / dx) as usize / block).min(shifts.len().saturating_sub(1));
            let drift = shifts.get(b).map_or(0.0, |&s| {
                let s = s as f64 * dx;
                if s > span / 2.0 {
                    s - span
                } else {
                    s
                }
            });
            // A block whose fold matched the sum shifted by `s` has its supports `s` later.
            let centre = nominal + drift;
            (-radius..=radius).map(|j| centre + j as f64 * dx).collect()
        })
        .collect();
    // Log-likelihood of a span's points being held (a matched filter: each point's profile times the
    // pattern's typical kink over the profile's noise variance, from the record's noise), plus a Gaussian
    // prior on the span length.
    let gain = top / (noise * noise);
    let emission = |a: f64, b: f64| -> f64 {
        gain * (at(&p, &ok, dx, a) + u.iter().map(|&t| at(&p, &ok, dx, a + t * (b - a))).sum::<f64>())
    };
    let prior = |a: f64, b: f64| -((b - a - span) / settings.span_sigma_m).powi(2) / 2.0;
    let score = |a: f64, b: f64| emission(a, b) + prior(a, b);
    let width = candidates[0].len();
    let mut best = vec![0.0; width];
    let mut back: Vec<Vec<usize>> = Vec::with_capacity(count);
    for k in 1..count {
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
    let mut j = (0..width).max_by(|&a, &b| best[a].total_cmp(&best[b])).unwrap_or(0);
    let mut supports_rel = vec![0.0; count];
    for k in (0..count).rev() {
        supports_rel[k] = candidates[k][j];
        if k > 0 {
            j = back[k - 1][j];
        }
    }

    let pattern = Pattern { span, offsets: pattern };
    let supports_rel =
        refine_supports(z, valid, dx, &pattern, supports_rel, sag_per_m, settings.support_search_m / 2.0);
    let pattern = refine_pattern(z, valid, dx, pattern, &supports_rel, sag_per_m);
    let points = place_points(&supports_rel, &pattern, x0, length);
    let supports_m: Vec<f64> = supports_rel.iter().filter(|&&x| x >= 0.0 && x <= length).map(|x| x0 + x).collect();
    let spans_found: Vec<f64> = supports_rel.windows(2).map(|w| w[1] - w[0]).collect();
    let mean_span = spans_found.iter().sum::<f64>() / spans_found.len().max(1) as f64;
    let mut dropper_gaps: Vec<f64> = pattern.offsets.windows(2).map(|w| w[1] - w[0]).collect();
    dropper_gaps.sort_by(f64::total_cmp);
    let dropper_interval_m = dropper_gaps.get(dropper_gaps.len() / 2).copied().unwrap_or(span);
    let pattern = pattern.offsets;
    Ok(LineLayout {
        span_m: mean_span,
        dropper_interval_m,
        droppers_per_span: pattern.len(),
        pattern_m: pattern,
        supports_m,
        points,
        support_evidence: evidence,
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

/// Supports and droppers within `0..=length` (relative chainage), as layout points at `x0 + x`.
fn place_points(supports: &[f64], pattern: &Pattern, x0: f64, length: f64) -> Vec<LayoutPoint> {
    let inside = |x: f64| x >= 0.0 && x <= length;
    let mut points = Vec::new();
    for (s, w) in supports.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        if inside(a) {
            points.push(LayoutPoint { x_m: x0 + a, kind: PointKind::Support, span: s, in_span: 0.0 });
        }
        for (j, x) in pattern.place(a, b).into_iter().enumerate() {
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

/// Golden-section minimum of `f` on `[a, b]`.
fn golden(mut a: f64, mut b: f64, iterations: usize, f: impl Fn(f64) -> f64) -> f64 {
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
            let lo = if j == 0 { 0.5 } else { pattern.offsets[j - 1] + 0.5 };
            let hi = pattern.offsets.get(j + 1).map_or(pattern.span - 0.5, |&c| c - 0.5);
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
