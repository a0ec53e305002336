//! The Residual view's plots: the residual along the record (declared design and corrected model, with the
//! effects and what stays unexplained marked), the dropper points' heights folded by their place in the span,
//! and the spectrum's error against the band fit with its lines.

use plotters::prelude::*;
use web_sys::HtmlCanvasElement;

use super::plot::{blank, window_indices, LinearAxis, PlotError, Root};
use crate::diagnose::report::{Report, ResidualTrace};
use crate::diagnose::spectrum::SpectrumLevel;
use crate::signal::powerlaw::{PowerLawBand, PowerLawPsd};
use crate::view_state::plot_data::min_max_decimate;
use plotters_canvas::CanvasBackend;

const GREY: RGBColor = RGBColor(150, 150, 150);
const ORANGE: RGBColor = RGBColor(230, 120, 20);

/// A chart builder with the view's margins (room on the right for the last tick label), label areas and
/// `caption`.
fn framed<'a, 'b>(root: &'a Root, caption: &'b str) -> ChartBuilder<'a, 'b, CanvasBackend> {
    let mut builder = ChartBuilder::on(root);
    builder
        .margin(12)
        .margin_right(28)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .caption(caption, ("sans-serif", 16));
    builder
}

/// The stretches a list of locations marks, m: a point as `width` either side of it, pairs as stretches.
fn stretches(locations: &[f64], width: f64) -> Vec<(f64, f64)> {
    match locations {
        [] => Vec::new(),
        [x] => vec![(x - width, x + width)],
        many => many.chunks(2).map(|c| (c[0], *c.last().expect("a chunk is not empty"))).collect(),
    }
}

/// Min and max per pixel column as paths, broken where a column holds no sample (the overlaps' holes).
fn runs(points: &[(f64, f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    points
        .split(|p| !(p.1.is_finite() && p.2.is_finite()))
        .filter(|r| !r.is_empty())
        .map(|r| r.iter().flat_map(|&(x, lo, hi)| [(x, lo * 1e3), (x, hi * 1e3)]).collect())
        .collect()
}

/// The residual (mm) along the record over `window` (m; `None`: all): the declared design's (grey) and the
/// corrected model's (blue), min and max per pixel column; the effects claimed shaded orange, what stays
/// unexplained shaded red, the supports as ticks at the top.
pub fn draw_residual(
    canvas: &HtmlCanvasElement,
    trace: &ResidualTrace,
    report: &Report,
    window: Option<(f64, f64)>,
) -> Result<LinearAxis, PlotError> {
    let root = blank(canvas)?;
    let n = trace.after_m.len().min(trace.before_m.len());
    let extent = (trace.x0_m, trace.x0_m + (n.max(2) - 1) as f64 * trace.dx_m);
    let (from, to) = window.unwrap_or(extent);
    let (i0, i1) = window_indices(trace.x0_m, trace.dx_m, n, window);
    let columns = root.dim_in_pixel().0.max(100) as usize;
    let x_start = trace.x0_m + i0 as f64 * trace.dx_m;
    let before = min_max_decimate(x_start, trace.dx_m, &trace.before_m[i0..=i1], columns);
    let after = min_max_decimate(x_start, trace.dx_m, &trace.after_m[i0..=i1], columns);
    let (lo, hi) = before
        .iter()
        .chain(&after)
        .filter(|p| p.1.is_finite() && p.2.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.2)));
    let (lo, hi) = if lo <= hi { (lo * 1e3, hi * 1e3) } else { (-1.0, 1.0) };
    let pad = ((hi - lo) * 0.08).max(0.05);
    let (y0, y1) = (lo - pad, hi + pad);
    let mut chart = framed(&root, "Residual along the record: declared design (grey), corrected model (blue); effects (orange), unexplained (red)")
        .build_cartesian_2d(from..to, y0..y1)?;
    chart.configure_mesh().x_desc("chainage (m)").y_desc("residual (mm)").label_style(("sans-serif", 13)).draw()?;
    let shade = |(a, b): (f64, f64), colour: RGBColor| {
        (b >= from && a <= to).then(|| Rectangle::new([(a.max(from), y0), (b.min(to), y1)], colour.mix(0.18).filled()))
    };
    let width = (2.0 * trace.dx_m).max(0.004 * (to - from));
    for f in &report.effects {
        chart.draw_series(stretches(&f.locations_m, width).into_iter().filter_map(|s| shade(s, ORANGE)))?;
    }
    for u in &report.unexplained {
        chart.draw_series(stretches(&u.locations_m, width).into_iter().filter_map(|s| shade(s, RED)))?;
    }
    for r in runs(&before) {
        chart.draw_series(LineSeries::new(r, GREY.stroke_width(1)))?;
    }
    for r in runs(&after) {
        chart.draw_series(LineSeries::new(r, BLUE.stroke_width(1)))?;
    }
    let tick = 0.06 * (y1 - y0);
    let supports = trace.supports_m.iter().filter(|&&x| x >= from && x <= to);
    chart.draw_series(
        supports.map(|&x| PathElement::new(vec![(x, y1), (x, y1 - tick)], BLACK.mix(0.5).stroke_width(2))),
    )?;
    let axis = LinearAxis::of(&chart, (from, to), extent);
    root.present()?;
    Ok(axis)
}

/// The dropper points' heights folded by their place in the span (mean with two standard errors either
/// side, mm): before (grey) and after (blue) the deterministic profile the model adds.
pub fn draw_folded(canvas: &HtmlCanvasElement, report: &Report) -> Result<(), PlotError> {
    let root = blank(canvas)?;
    let places: Vec<f64> = std::iter::once(0.0).chain(report.layout.pattern_m.iter().copied()).collect();
    let span = report.layout.span_m.max(1.0);
    let folds = [(&report.folded_before, GREY, -0.006 * span), (&report.folded_after, BLUE, 0.006 * span)];
    let bars: Vec<Vec<(f64, f64, f64)>> = folds
        .iter()
        .map(|(f, _, shift)| {
            (0..f.mean_m.len().min(places.len()))
                .filter(|&j| f.mean_m[j].is_finite())
                .map(|j| {
                    let e = if f.se_m[j].is_finite() { 2.0 * f.se_m[j] } else { 0.0 };
                    (places[j] + shift, (f.mean_m[j] - e) * 1e3, (f.mean_m[j] + e) * 1e3)
                })
                .collect()
        })
        .collect();
    let (lo, hi) = bars.iter().flatten().fold((0.0f64, 0.0f64), |(a, b), p| (a.min(p.1), b.max(p.2)));
    let pad = ((hi - lo) * 0.1).max(0.1);
    let mut chart = framed(&root, "Dropper points by place in the span (support at 0): mean and 2 standard errors, before (grey) and after (blue)")
        .build_cartesian_2d(-0.03 * span..span, (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .x_desc("place in the span (m from the support)")
        .y_desc("height over the declared (mm)")
        .label_style(("sans-serif", 13))
        .draw()?;
    chart.draw_series(LineSeries::new([(-0.03 * span, 0.0), (span, 0.0)], BLACK.mix(0.4).stroke_width(1)))?;
    for ((_, colour, _), points) in folds.iter().zip(&bars) {
        chart.draw_series(
            points.iter().map(|&(x, a, b)| PathElement::new(vec![(x, a), (x, b)], colour.stroke_width(2))),
        )?;
        chart.draw_series(points.iter().map(|&(x, a, b)| Circle::new((x, 0.5 * (a + b)), 4, colour.filled())))?;
    }
    root.present()?;
    Ok(())
}

/// `log10(Welch / fit)` of a spectrum level at its Welch bins inside the fitted bands.
fn log_ratio(level: &SpectrumLevel) -> Vec<(f64, f64)> {
    let law = PowerLawPsd {
        bands: level.fits.iter().map(|b| PowerLawBand { f_lo: b.f_lo, f_hi: b.f_hi, a: b.a, b: b.b }).collect(),
    };
    let (f_lo, f_hi) = (level.fits.first().map_or(0.0, |b| b.f_lo), level.fits.last().map_or(0.0, |b| b.f_hi));
    let w = &level.welch;
    (0..w.f.len().min(w.psd.len()))
        .filter(|&k| w.f[k] >= f_lo && w.f[k] <= f_hi && w.psd[k] > 0.0 && law.at(w.f[k]) > 0.0)
        .map(|k| (w.f[k], (w.psd[k] / law.at(w.f[k])).log10()))
        .collect()
}

/// The CUE's spectrum against its band fit: `log10(Welch / fit)` before (grey) and after (blue), the lines
/// found after (red: tied to nothing in the layout; black: to the span or the dropper interval).
pub fn draw_spectrum_error(canvas: &HtmlCanvasElement, report: &Report) -> Result<(), PlotError> {
    let root = blank(canvas)?;
    let before = report.spectrum_before.as_ref().map(log_ratio).unwrap_or_default();
    let after = report.spectrum_after.as_ref().map(log_ratio).unwrap_or_default();
    let all = || before.iter().chain(&after);
    let (f0, f1) = all().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (f0, f1) = if f0 < f1 { (f0, f1) } else { (1e-3, 1.0) };
    let top = all().fold(1.0f64, |m, p| m.max(p.1.abs())).min(4.0);
    let mut chart = framed(&root, "Spectrum of the dropper points' line against its band fit: before (grey), after (blue); lines (red: tied to nothing)")
        .build_cartesian_2d((f0..f1).log_scale(), -top * 1.05..top * 1.05)?;
    chart
        .configure_mesh()
        .x_desc("spatial frequency (1/m)")
        .y_desc("log10(Welch / fit) (decades)")
        .x_label_formatter(&|v| format!("{v:.3}"))
        .label_style(("sans-serif", 13))
        .draw()?;
    chart.draw_series(LineSeries::new([(f0, 0.0), (f1, 0.0)], BLACK.mix(0.4).stroke_width(1)))?;
    chart.draw_series(LineSeries::new(before.iter().copied(), GREY.stroke_width(1)))?;
    chart.draw_series(LineSeries::new(after.iter().copied(), BLUE.stroke_width(1)))?;
    if let Some(level) = &report.spectrum_after {
        for line in &level.lines {
            let f = 1.0 / line.wavelength_m;
            if f >= f0 && f <= f1 {
                let colour = if line.tied_to == "none" { RED } else { BLACK };
                chart.draw_series(LineSeries::new([(f, -top), (f, top)], colour.mix(0.7).stroke_width(1)))?;
            }
        }
    }
    root.present()?;
    Ok(())
}
