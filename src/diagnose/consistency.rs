//! Where the layout holds. [`super::layout`] reads one span and one dropper pattern off what repeats along the
//! record; a real line changes them (shorter spans on a curve or near a structure, another dropper count with
//! another span), and a layout laid over such a stretch puts held points where the wire hangs free and none
//! where it is held. Fitted on, that stretch reads as effects that are not there (a mass, a tension). So the
//! layout is checked where it claims to hold, span by span, against the kinks the record itself shows:
//! 1. a span *breaks* the layout when the record, less the string through the layout's points, shows a
//!    held-point kink (`Λ`, 0.4 times a dropper's or more) more than a metre from every point the layout places;
//! 2. a stretch where at least three spans break, with at most two holding spans between two breaking ones, has
//!    another layout. A single breaking span is left to the effects (a concentrated mass makes a kink too,
//!    though of the other sign; a bent wire or a pulled dropper can look like one);
//! 3. on the whole record, the layout holds only if in the median span at least [`LEAST_HELD_SHARE`] of its
//!    points carry a share of the wire's weight (in the sense their place of the pattern holds in: a steady arm
//!    set low presses the wire down span after span): a layout with too many points (knots every few metres)
//!    follows any wire without missing a kink, but half its points then hold nothing.

use super::kinks::{profile, KinkFilter};
use super::layout::{LayoutSettings, LineLayout};
use super::line::{fit_hats, fit_heights, sag_at_samples, Trace};

/// In the median span, the least share of the layout's points holding at least half the weight of the wire
/// between their neighbours. Laid-out synthetic lines give 0.88-1.0 (a dropper higher than its neighbours by a
/// few millimetres holds less); a layout of 36 m with 7 droppers laid over spans of 45-63 m gave 0.62.
pub const LEAST_HELD_SHARE: f64 = 0.75;

/// A kink must be this large, as a share of the layout's median dropper kink, to break a span (and five
/// times its noise).
const KINK_SHARE: f64 = 0.4;

/// Spans that break the layout in one stretch before it is called another layout.
const LEAST_BREAKING_SPANS: usize = 3;

/// Holding spans that may lie between two breaking ones of one stretch: spans of 60 m laid out as 50 m ones
/// meet the layout again every 300 m, and the spans about there show no stray kink.
const MOST_HOLDING_BETWEEN: usize = 2;

/// A stretch of the record that does not follow the layout.
#[derive(Debug, Clone, PartialEq)]
pub struct Break {
    /// Chainage of its first and last support, m.
    pub from_m: f64,
    pub to_m: f64,
    /// The held-point kinks there that the layout has no point for, m.
    pub kinks_m: Vec<f64>,
    /// Spans in the stretch, and how many of them break the layout.
    pub spans: usize,
    pub breaking: usize,
}

/// What the check found.
#[derive(Debug, Clone, PartialEq)]
pub enum Holds {
    /// Everywhere; single spans with a stray kink (at these chainages, m) are left to the effects.
    Everywhere { stray_m: Vec<f64> },
    /// Not in these stretches.
    Except(Vec<Break>),
    /// Nowhere: the median span's share of points holding weight, below [`LEAST_HELD_SHARE`].
    Nowhere { held_share: f64 },
}

/// Checks `layout` against record heights `z` (m, every `dx` from chainage `x0`, `valid` false in overlaps),
/// with the wire's weight `w` (N/m) at tension `tension` (N) and the record's noise `sigma` (m).
#[allow(clippy::too_many_arguments)]
pub fn layout_holds(
    z: &[f64],
    valid: &[bool],
    x0: f64,
    dx: f64,
    layout: &LineLayout,
    w: f64,
    tension: f64,
    sigma: f64,
    settings: &LayoutSettings,
) -> Holds {
    let supports = &layout.supports_m;
    if supports.len() < 2 || layout.points.len() < 3 {
        return Holds::Everywhere { stray_m: Vec::new() };
    }
    // The record's ends before the first support and after the last count with the span beside them (a
    // stretch cut from a longer record starts and ends anywhere in a span).
    let span_of =
        |x: f64| -> Option<usize> { Some(supports.iter().rposition(|&s| s <= x).unwrap_or(0).min(supports.len() - 2)) };
    let spans = supports.len() - 1;

    // 3. The share of each span's points holding weight (the string fit through the layout's points).
    let knots: Vec<f64> = layout.points.iter().map(|q| q.x_m).collect();
    let trace = Trace { z, valid, x0, dx };
    let forces = fit_heights(&trace, &knots, w / tension).with_forces(w, tension).force_n;
    // Each point's force as a share of its weight, and the sense its place of the pattern holds in: down
    // where, in the median span, the place presses the wire down by half its weight or more (a steady arm set
    // low; a first dropper beside one set high), up elsewhere.
    let place = |q: &super::layout::LayoutPoint| match q.kind {
        super::layout::PointKind::Support => 0,
        super::layout::PointKind::Dropper(j) => j + 1,
    };
    let places = layout.droppers_per_span + 1;
    let share_of = |j: usize| {
        let weight = w * (knots[j + 1] - knots[j - 1]) / 2.0;
        (forces[j].is_finite() && weight.is_finite() && weight > 0.0).then(|| forces[j] / weight)
    };
    let mut by_place: Vec<Vec<f64>> = vec![Vec::new(); places];
    for j in 1..knots.len() - 1 {
        if let (Some(share), Some(list)) = (share_of(j), by_place.get_mut(place(&layout.points[j]))) {
            list.push(share);
        }
    }
    let sense: Vec<f64> = by_place
        .iter_mut()
        .map(|list| {
            if list.is_empty() {
                return 1.0;
            }
            let mid = list.len() / 2;
            if *list.select_nth_unstable_by(mid, f64::total_cmp).1 <= -0.5 {
                -1.0
            } else {
                1.0
            }
        })
        .collect();
    let mut held = vec![(0usize, 0usize); spans];
    for (j, &x) in knots.iter().enumerate().take(knots.len() - 1).skip(1) {
        let (Some(s), Some(share)) = (span_of(x), share_of(j)) else { continue };
        held[s].1 += 1;
        if sense.get(place(&layout.points[j])).copied().unwrap_or(1.0) * share >= 0.5 {
            held[s].0 += 1;
        }
    }
    let mut shares: Vec<f64> = held.iter().filter(|h| h.1 > 0).map(|&(a, n)| a as f64 / n as f64).collect();
    if !shares.is_empty() {
        shares.sort_by(f64::total_cmp);
        let median = shares[shares.len() / 2];
        if median < LEAST_HELD_SHARE {
            return Holds::Nowhere { held_share: median };
        }
    }

    // 1. Held-point kinks the layout has no point for.
    let (filter, offset) = KinkFilter::with_curvature(dx, settings.kink_half_width_m, w / tension);
    let prof = profile(z, valid, &filter);
    let held_kink: Vec<f64> = prof.slope_change.iter().map(|v| offset - v).collect();
    let index = |x: f64| -> Option<usize> {
        let i = ((x - x0) / dx).round();
        (i >= 0.0 && (i as usize) < held_kink.len()).then_some(i as usize)
    };
    let mut at_droppers: Vec<f64> = layout
        .points
        .iter()
        .filter(|q| matches!(q.kind, super::layout::PointKind::Dropper(_)))
        .filter_map(|q| index(q.x_m).map(|i| held_kink[i]))
        .filter(|v| v.is_finite())
        .collect();
    if at_droppers.is_empty() {
        return Holds::Everywhere { stray_m: Vec::new() };
    }
    at_droppers.sort_by(f64::total_cmp);
    let typical = at_droppers[at_droppers.len() / 2];
    let threshold = (KINK_SHARE * typical).max(5.0 * filter.slope_noise(sigma));
    // Stray kinks are looked for in the record less the string through the layout's points: their own kinks
    // are gone from it, so a window reaching a neighbouring point no longer pulls a peak a metre or more off
    // (a support and a first dropper 4.5 m apart, both inside one window, did on the record itself).
    let sag = sag_at_samples(&trace, &knots);
    let y: Vec<f64> = z.iter().zip(&sag).map(|(z, s)| z + w / tension * s).collect();
    let (_, fitted, _) = fit_hats(&trace, &knots, &y);
    let left: Vec<f64> = y.iter().zip(&fitted).map(|(y, f)| y - f).collect();
    let left_ok: Vec<bool> = valid.iter().zip(&left).map(|(v, r)| *v && r.is_finite()).collect();
    let left: Vec<f64> = left.iter().map(|r| if r.is_finite() { *r } else { 0.0 }).collect();
    let kink: Vec<f64> = profile(&left, &left_ok, &filter).slope_change.iter().map(|v| -v).collect();
    let separation = ((0.5 * settings.interval_range_m.0 / dx).round() as usize).max(1);
    let tolerance = (2.5 * dx).max(1.0);
    let mut stray: Vec<Vec<f64>> = vec![Vec::new(); spans];
    for i in separation..kink.len().saturating_sub(separation) {
        let v = kink[i];
        if !(v.is_finite() && v > threshold) {
            continue;
        }
        let is_peak = (1..=separation).all(|d| {
            let (a, b) = (kink[i - d], kink[i + d]);
            (!a.is_finite() || v > a) && (!b.is_finite() || v >= b)
        });
        if !is_peak {
            continue;
        }
        let x = x0 + i as f64 * dx;
        let nearest = knots.iter().map(|k| (k - x).abs()).fold(f64::INFINITY, f64::min);
        if nearest > tolerance {
            if let Some(s) = span_of(x) {
                stray[s].push(x);
            }
        }
    }

    // 2. Stretches of breaking spans.
    let breaking: Vec<bool> = stray.iter().map(|s| !s.is_empty()).collect();
    let mut breaks = Vec::new();
    let mut s = 0;
    while s < spans {
        if !breaking[s] {
            s += 1;
            continue;
        }
        let start = s;
        let mut end = s;
        let mut k = s + 1;
        while k < spans && (k..(k + 1 + MOST_HOLDING_BETWEEN).min(spans)).any(|j| breaking[j]) {
            if breaking[k] {
                end = k;
            }
            k += 1;
        }
        let count = (start..=end).filter(|&j| breaking[j]).count();
        if count >= LEAST_BREAKING_SPANS {
            breaks.push(Break {
                from_m: supports[start],
                to_m: supports[end + 1],
                kinks_m: (start..=end).flat_map(|j| stray[j].iter().copied()).collect(),
                spans: end + 1 - start,
                breaking: count,
            });
        }
        s = end + 1;
    }
    if breaks.is_empty() {
        Holds::Everywhere { stray_m: stray.into_iter().flatten().collect() }
    } else {
        Holds::Except(breaks)
    }
}
