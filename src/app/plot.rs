//! Canvas plots drawn with plotters-canvas.

use plotters::prelude::*;
use plotters_canvas::CanvasBackend;
use web_sys::HtmlCanvasElement;

use crate::io::{ChannelRole, Record};
use crate::signal::clean::Cleaned;
use crate::signal::fit::BandFit;
use crate::signal::powerlaw::PowerLawPsd;
use crate::signal::psd::Spectrum;
use crate::view_state::plot_data::min_max_decimate;
use crate::view_state::psd_fit::Spectra;

pub use crate::campaign::figures::PlotError;

pub(super) type Root = DrawingArea<CanvasBackend, plotters::coord::Shift>;
pub(super) type MmChart<'a> = ChartContext<
    'a,
    CanvasBackend,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The canvas as a white drawing area, its drawing buffer first matched to the width it is laid out at.
pub(super) fn blank(canvas: &HtmlCanvasElement) -> Result<Root, PlotError> {
    fit_to_layout(canvas);
    let root = CanvasBackend::with_canvas_object(canvas.clone()).ok_or(PlotError::NoContext)?.into_drawing_area();
    root.fill(&WHITE)?;
    Ok(root)
}

/// Sizes the drawing buffer to the canvas's laid-out width (CSS pixels, so text keeps its size), and its height
/// to the designed height (the `height` attribute it was made with), grown with the width beyond 1.25 times the
/// designed width, up to 1.5 times: plots are sharp and fill the column on a large screen, and keep their
/// designed height at 1280 px. A hidden canvas is left alone.
fn fit_to_layout(canvas: &HtmlCanvasElement) {
    let width = canvas.client_width();
    if width <= 0 {
        return;
    }
    let designed = |name: &str, now: u32| -> u32 {
        match canvas.get_attribute(name).and_then(|v| v.parse().ok()) {
            Some(v) => v,
            None => {
                let _ = canvas.set_attribute(name, &now.to_string());
                now
            }
        }
    };
    let (w0, h0) = (designed("data-design-width", canvas.width()), designed("data-design-height", canvas.height()));
    let width = width as u32;
    let height = (h0 as f64 * (width as f64 / (1.25 * w0.max(1) as f64)).clamp(1.0, 1.5)).round() as u32;
    if canvas.width() != width || canvas.height() != height {
        canvas.set_width(width);
        canvas.set_height(height);
    }
}

/// A chart of CWI (mm) against chainage (m) over `x_range`, with the series `y` (m, uniform from `x0` every
/// `dx`) drawn as its min and max per pixel column, the y range fitted to it with `pad` of its span either side.
fn chainage_chart<'a>(
    root: &'a Root,
    labels: (&str, &str),
    x_range: (f64, f64),
    series: (f64, f64, &[f64]),
    pad: f64,
) -> Result<MmChart<'a>, PlotError> {
    chainage_chart_including(root, labels, x_range, series, pad, (f64::INFINITY, f64::NEG_INFINITY))
}

/// [`chainage_chart`] whose y range also takes in `include` (m), for what an overlay will draw.
fn chainage_chart_including<'a>(
    root: &'a Root,
    (caption, x_desc): (&str, &str),
    x_range: (f64, f64),
    (x0, dx, y): (f64, f64, &[f64]),
    pad: f64,
    include: (f64, f64),
) -> Result<MmChart<'a>, PlotError> {
    let columns = root.dim_in_pixel().0.max(100) as usize;
    let points = min_max_decimate(x0, dx, y, columns);
    let (lo, hi) = points.iter().fold(include, |(a, b), p| (a.min(p.1), b.max(p.2)));
    chainage_chart_over(root, (caption, x_desc), x_range, &points, pad, (lo, hi))
}

/// A chart of CWI (mm) over `x_range` and `y` (m, padded by `pad` of its span either side) with `points` (min
/// and max per pixel column, m) drawn; what lies outside `y` is clipped at the plot's edge.
fn chainage_chart_over<'a>(
    root: &'a Root,
    (caption, x_desc): (&str, &str),
    x_range: (f64, f64),
    points: &[(f64, f64, f64)],
    pad: f64,
    (lo, hi): (f64, f64),
) -> Result<MmChart<'a>, PlotError> {
    let pad = ((hi - lo) * pad).max(1e-5);
    let mut chart = ChartBuilder::on(root)
        .margin(12)
        .margin_right(28)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .caption(caption, ("sans-serif", 16))
        .build_cartesian_2d(x_range.0..x_range.1, (lo - pad) * 1e3..(hi + pad) * 1e3)?;
    chart.configure_mesh().x_desc(x_desc).y_desc("CWI (mm)").label_style(("sans-serif", 13)).draw()?;
    // Plotters does not clip: a value past the range would be drawn over the labels.
    let (y0, y1) = ((lo - pad) * 1e3, (hi + pad) * 1e3);
    let path = points.iter().flat_map(|&(x, lo, hi)| [(x, (lo * 1e3).clamp(y0, y1)), (x, (hi * 1e3).clamp(y0, y1))]);
    chart.draw_series(LineSeries::new(path, BLUE.stroke_width(1)))?;
    Ok(chart)
}

/// Where a plot's linear x axis sits on its canvas, to read a mouse position back as a chainage, and what
/// the plotted data covers (for zooming and panning).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearAxis {
    /// Canvas pixels of the plotting area's left and right edges.
    pub px: (i32, i32),
    /// Chainage at those edges, m.
    pub x: (f64, f64),
    /// Chainage of the data's first and last samples, m.
    pub extent: (f64, f64),
}

/// Sample indices `[i0, i1]` of a uniform series (`n` samples from `x0` every `dx`) covering `window` (m;
/// `None`: all), at least two samples when there are.
pub(super) fn window_indices(x0: f64, dx: f64, n: usize, window: Option<(f64, f64)>) -> (usize, usize) {
    let last = n.saturating_sub(1);
    let index = |x: f64| (((x - x0) / dx).round().max(0.0) as usize).min(last);
    window.map_or((0, last), |(a, b)| {
        let i0 = index(a).min(last.saturating_sub(1));
        (i0, index(b).max(i0 + 1).min(last))
    })
}

impl LinearAxis {
    pub(super) fn of(chart: &MmChart, x: (f64, f64), extent: (f64, f64)) -> Self {
        let px = chart.plotting_area().get_pixel_range().0;
        LinearAxis { px: (px.start, px.end), x, extent }
    }

    pub fn chainage(&self, x_px: f64) -> Option<f64> {
        let u = (x_px - self.px.0 as f64) / (self.px.1 - self.px.0).max(1) as f64;
        (0.0..=1.0).contains(&u).then_some(self.x.0 + u * (self.x.1 - self.x.0))
    }
}

/// Draws the record's CWI (mm) against chainage (m) over `window` (m; `None`: all of it): min and max per pixel
/// column, so every spike shows.
pub fn draw_record(
    canvas: &HtmlCanvasElement,
    record: &Record,
    window: Option<(f64, f64)>,
) -> Result<LinearAxis, PlotError> {
    let second = record.channel(ChannelRole::SecondWire);
    let supports = record.support_marks_m().unwrap_or_default();
    let (x0, dx, y) = (record.x0_m, record.dx_m, record.cwi_m.as_slice());
    let extent = (x0, x0 + (y.len().max(2) - 1) as f64 * dx);
    let range = window.unwrap_or(extent);
    // The gaps the import filled, in view: read as measured (amber) or not measured (grey).
    let gaps: Vec<_> = record.report.gaps.iter().filter(|g| g.to_m >= range.0 && g.from_m <= range.1).collect();
    let mut caption = match (second.is_some(), supports.is_empty()) {
        (false, true) => format!("{} — CWI (nominal height removed)", record.report.file),
        (true, true) => format!("{} — CWI (blue), second wire at overlaps (orange)", record.report.file),
        (false, false) => format!("{} — CWI (blue), supports (grey)", record.report.file),
        (true, false) => format!("{} — CWI (blue), second wire (orange), supports (grey)", record.report.file),
    };
    match (gaps.iter().any(|g| !g.unmeasured), gaps.iter().any(|g| g.unmeasured)) {
        (true, true) => caption.push_str(", gaps filled (amber) and not measured (grey)"),
        (true, false) => caption.push_str(", gaps filled (amber)"),
        (false, true) => caption.push_str(", gaps not measured (grey)"),
        (false, false) => {}
    }
    let root = blank(canvas)?;
    let (i0, i1) = window_indices(x0, dx, y.len(), window);
    let second_in_window: Vec<(f64, f64)> = second
        .map(|c| (i0..=i1.min(c.values.len().saturating_sub(1))).map(|i| (record.x_m(i), c.values[i])).collect())
        .unwrap_or_default();
    let include = second_in_window
        .iter()
        .filter(|p| !p.1.is_nan())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let labels = (caption.as_str(), "chainage (m)");
    let mut chart =
        chainage_chart_including(&root, labels, range, (x0 + i0 as f64 * dx, dx, &y[i0..=i1]), 0.05, include)?;
    // The second wire where it is in reach, one line per stretch (it is absent between overlaps).
    let orange = RGBColor(230, 120, 20);
    for run in second_in_window.split(|p| p.1.is_nan()).filter(|r| !r.is_empty()) {
        let points = run.iter().map(|&(x, v)| (x, v * 1e3));
        chart.draw_series(LineSeries::new(points, orange.stroke_width(1)))?;
    }
    let (y_lo, y_hi) = (chart.y_range().start, chart.y_range().end);
    let grey = RGBColor(120, 120, 120);
    // A gap is drawn three pixels wide at least: a 2 m gap in a record of kilometres is narrower than one.
    let least = 3.0 * (range.1 - range.0) / root.dim_in_pixel().0.max(1) as f64;
    chart.draw_series(gaps.iter().map(|g| {
        let middle = 0.5 * (g.from_m + g.to_m);
        let half = 0.5 * (g.to_m - g.from_m).max(least);
        let colour = if g.unmeasured { grey.mix(0.35) } else { RGBColor(235, 165, 30).mix(0.45) };
        // Plotters does not clip: a gap at the window's edge is cut to it, not drawn over the axis labels.
        let (a, b) = ((middle - half).max(range.0), (middle + half).min(range.1));
        Rectangle::new([(a, y_lo), (b, y_hi)], colour.filled())
    }))?;
    let marks = supports.iter().filter(|&&x| x >= range.0 && x <= range.1);
    chart.draw_series(
        marks.map(|&x| PathElement::new(vec![(x, y_hi), (x, y_hi - 0.08 * (y_hi - y_lo))], grey.stroke_width(2))),
    )?;
    let axis = LinearAxis::of(&chart, range, extent);
    root.present()?;
    Ok(axis)
}

/// A long series in m on a uniform grid (`x0`, `dx` in m), drawn in mm over `window` (m; `None`: all) with min
/// and max per pixel column.
fn draw_series(
    canvas: &HtmlCanvasElement,
    series: (f64, f64, &[f64]),
    window: Option<(f64, f64)>,
    labels: (&str, &str),
) -> Result<LinearAxis, PlotError> {
    draw_series_under(canvas, series, window, labels, |_, _| Ok(()))
}

/// [`draw_series`] with `overlay` drawn over the series (it gets the chart and the chainage range shown).
fn draw_series_under(
    canvas: &HtmlCanvasElement,
    (x0, dx, y): (f64, f64, &[f64]),
    window: Option<(f64, f64)>,
    labels: (&str, &str),
    overlay: impl FnOnce(&mut MmChart, (f64, f64)) -> Result<(), PlotError>,
) -> Result<LinearAxis, PlotError> {
    let root = blank(canvas)?;
    let extent = (x0, x0 + (y.len().max(2) - 1) as f64 * dx);
    let (i0, i1) = window_indices(x0, dx, y.len(), window);
    let range = window.unwrap_or(extent);
    let mut chart = chainage_chart(&root, labels, range, (x0 + i0 as f64 * dx, dx, &y[i0..=i1]), 0.05)?;
    overlay(&mut chart, range)?;
    let axis = LinearAxis::of(&chart, range, extent);
    root.present()?;
    Ok(axis)
}

/// The reconstruction from the kept IMFs over `window` (m), with the overlaps it found shaded (Fig. 6 a).
pub fn draw_reconstruction(
    canvas: &HtmlCanvasElement,
    record: &Record,
    cleaned: &Cleaned,
    window: Option<(f64, f64)>,
) -> Result<LinearAxis, PlotError> {
    let labels = ("Reconstruction from the kept IMFs, with the overlaps (shaded)", "chainage (m)");
    let series = (record.x0_m, record.dx_m, cleaned.cleaned_m.as_slice());
    draw_series_under(canvas, series, window, labels, |chart, (from, to)| {
        let (y_lo, y_hi) = (chart.y_range().start, chart.y_range().end);
        let shade = RGBColor(220, 60, 60).mix(0.15);
        let shown = cleaned.overlaps.iter().filter(|o| o.end_m >= from && o.start_m <= to);
        let boxes =
            shown.map(|o| Rectangle::new([(o.start_m.max(from), y_lo), (o.end_m.min(to), y_hi)], shade.filled()));
        chart.draw_series(boxes)?;
        Ok(())
    })
}

/// The reconstruction with the overlaps cut out and the segments joined (Fig. 6 b), against distance along
/// the joined signal, over `window` (m of that distance).
pub fn draw_without_overlaps(
    canvas: &HtmlCanvasElement,
    record: &Record,
    cleaned: &Cleaned,
    window: Option<(f64, f64)>,
) -> Result<LinearAxis, PlotError> {
    let labels = ("Reconstruction without the overlaps (segments joined)", "distance along the joined record (m)");
    draw_series(canvas, (0.0, record.dx_m, &cleaned.without_overlaps_m), window, labels)
}

/// Draws the cleaned record (blue), its upper envelope (red, on the record's chainage) and the dropper points
/// it found (dots), over the chainage window `[from, to]` m.
pub fn draw_cleaned(
    canvas: &HtmlCanvasElement,
    record: &Record,
    cleaned: &Cleaned,
    window: Option<(f64, f64)>,
) -> Result<LinearAxis, PlotError> {
    let root = blank(canvas)?;
    let n = cleaned.cleaned_m.len();
    let extent = (record.x0_m, record.x_m(n.max(2) - 1));
    let (from, to) = window.unwrap_or(extent);
    let index = |x: f64| (((x - record.x0_m) / record.dx_m).round().max(0.0) as usize).min(n - 1);
    let (i0, i1) = window_indices(record.x0_m, record.dx_m, n, window);
    let slice = &cleaned.cleaned_m[i0..=i1];
    let columns = root.dim_in_pixel().0.max(100) as usize;
    // The CUE segment by segment (the cut-out overlaps stay gaps), reduced to its maxima per pixel column.
    let mut cue_runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut offset = 0;
    for &(a, b) in &cleaned.segments {
        let (start, end) = (a.max(i0), b.min(i1 + 1));
        if let Some(values) =
            (start < end).then(|| cleaned.envelope.cue_m.get(offset + start - a..offset + end - a)).flatten()
        {
            let buckets = (columns as u64 * (end - start) as u64 / slice.len().max(1) as u64) as usize;
            let reduced = min_max_decimate(record.x_m(start), record.dx_m, values, buckets.max(2));
            cue_runs.push(reduced.into_iter().map(|(x, _, top)| (x, top * 1e3)).collect());
        }
        offset += b - a;
    }
    // The scale follows the wire, not the overlaps: their ramps (the second wire rising out of reach, about
    // 500 mm) would flatten the plot, so they are shaded and clipped, and the caption says how far they rise.
    let mut in_overlap = vec![false; slice.len()];
    for o in &cleaned.overlaps {
        for flag in in_overlap.iter_mut().take(o.end.min(i1 + 1).saturating_sub(i0)).skip(o.start.saturating_sub(i0)) {
            *flag = true;
        }
    }
    let (mut lo, mut hi, mut rise) = (f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for (k, &v) in slice.iter().enumerate().filter(|(_, v)| v.is_finite()) {
        if in_overlap[k] {
            rise = rise.max(v);
        } else {
            (lo, hi) = (lo.min(v), hi.max(v));
        }
    }
    if lo > hi {
        (lo, hi) = (rise.min(0.0), rise.max(0.0));
    }
    let clipped = rise > hi + 0.05 * (hi - lo);
    // Dots only where they can be told apart: at most one every three pixel columns.
    let peaks: Vec<f64> = cleaned.peaks_m.iter().copied().filter(|&x| x >= from && x <= to).collect();
    let dots = peaks.len() <= columns / 3;
    let caption = format!(
        "Cleaned CWI (blue), upper envelope CUE (red), {}; overlaps shaded{}",
        if dots {
            "dropper points (dots)".to_owned()
        } else {
            format!("{} dropper points (zoom in for dots)", peaks.len())
        },
        if clipped { format!(", rising to {:.0} mm off the scale", rise * 1e3) } else { String::new() }
    );
    let labels = (caption.as_str(), "chainage (m)");
    let points = min_max_decimate(record.x_m(i0), record.dx_m, slice, columns);
    let mut chart = chainage_chart_over(&root, labels, (from, to), &points, 0.08, (lo, hi))?;
    let (y_lo, y_hi) = (chart.y_range().start, chart.y_range().end);
    let shade = RGBColor(220, 60, 60).mix(0.12);
    let shown = cleaned.overlaps.iter().filter(|o| o.end_m >= from && o.start_m <= to);
    chart.draw_series(
        shown.map(|o| Rectangle::new([(o.start_m.max(from), y_lo), (o.end_m.min(to), y_hi)], shade.filled())),
    )?;
    for r in cue_runs {
        chart.draw_series(LineSeries::new(r, RED.stroke_width(2)))?;
    }
    if dots {
        let peak_height = |x: f64| cleaned.cleaned_m[index(x)] * 1e3;
        chart.draw_series(peaks.iter().map(|&x| Circle::new((x, peak_height(x)), 3, RED.filled())))?;
    }
    let axis = LinearAxis::of(&chart, (from, to), extent);
    root.present()?;
    Ok(axis)
}

/// Where the PSD plot's frequency axis sits on the canvas, to turn a mouse position into a frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogAxis {
    /// Canvas pixels (of the canvas's own width) of the plotting area's left and right edges.
    pub px: (i32, i32),
    /// Frequencies at those edges, 1/m.
    pub f: (f64, f64),
}

impl LogAxis {
    pub fn frequency(&self, x_px: f64) -> f64 {
        let u = (x_px - self.px.0 as f64) / (self.px.1 - self.px.0) as f64;
        (self.f.0.ln() + u * (self.f.1.ln() - self.f.0.ln())).exp()
    }

    pub fn pixel(&self, f: f64) -> f64 {
        let u = (f.ln() - self.f.0.ln()) / (self.f.1.ln() - self.f.0.ln());
        self.px.0 as f64 + u * (self.px.1 - self.px.0) as f64
    }
}

type PsdChart<'a> = ChartContext<
    'a,
    CanvasBackend,
    Cartesian2d<plotters::coord::combinators::LogCoord<f64>, plotters::coord::combinators::LogCoord<f64>>,
>;

/// Log-log axes of PSD (m^2/(1/m)) against spatial frequency (1/m) over `f` and `y`, with their labels: one
/// at every decade of the PSD drawn (plotters labels every other decade past ten unless asked for more).
fn psd_chart<'a>(root: &'a Root, caption: &str, f: (f64, f64), y: (f64, f64)) -> Result<PsdChart<'a>, PlotError> {
    let decades = ((y.1 / y.0).log10().floor().max(1.0) as usize) + 1;
    let mut chart = ChartBuilder::on(root)
        .margin(12)
        .margin_right(28)
        .x_label_area_size(40)
        .y_label_area_size(80)
        .caption(caption, ("sans-serif", 16))
        .build_cartesian_2d((f.0..f.1).log_scale(), (y.0..y.1).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("spatial frequency (1/m)")
        .y_desc("PSD (m^2/(1/m))")
        .y_labels(decades)
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .x_label_formatter(&|v| format!("{v:.3}"))
        .label_style(("sans-serif", 13))
        .draw()?;
    Ok(chart)
}

/// The CUE's PSD on log-log axes: the AR estimate (blue), Welch (grey), the fitted bands (red), Table 1 for
/// comparison (green), band edges as vertical lines.
pub fn draw_psd(
    canvas: &HtmlCanvasElement,
    spectra: &Spectra,
    fits: &[BandFit],
    edges: &[f64],
    table1: &PowerLawPsd,
) -> Result<LogAxis, PlotError> {
    let root = blank(canvas)?;
    let positive = |s: &Spectrum| -> Vec<(f64, f64)> {
        s.f.iter().zip(&s.psd).filter(|(f, p)| **f > 0.0 && **p > 0.0).map(|(&f, &p)| (f, p)).collect()
    };
    let ar = positive(&spectra.ar);
    let welch = positive(&spectra.welch);
    let (f0, f1) = (ar.first().map_or(1e-3, |p| p.0), ar.last().map_or(2.0, |p| p.0));
    let (lo, hi) =
        ar.iter().chain(&welch).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let (y0, y1) = (lo.max(hi * 1e-16) / 3.0, hi * 3.0);
    let caption = format!(
        "PSD of the CUE: {:?} order {} (blue), Welch (grey), fit (red), Table 1 (green)",
        spectra.ar_settings.method, spectra.ar_settings.order
    );
    let mut chart = psd_chart(&root, &caption, (f0, f1), (y0, y1))?;
    let grey = RGBColor(150, 150, 150);
    chart.draw_series(LineSeries::new(welch, grey.stroke_width(1)))?;
    chart.draw_series(LineSeries::new(ar, BLUE.stroke_width(2)))?;
    let green = RGBColor(0, 140, 60);
    for band in &table1.bands {
        let (a, b) = (band.f_lo.max(f0), band.f_hi.min(f1));
        if a < b {
            let line = (0..=40).map(|i| a * (b / a).powf(i as f64 / 40.0)).map(|f| (f, band.a * f.powf(-band.b)));
            chart.draw_series(LineSeries::new(line, green.stroke_width(1)))?;
        }
    }
    for fit in fits {
        let (a, b) = (fit.f_lo.max(f0), fit.f_hi.min(f1));
        if a < b {
            let line = (0..=40).map(|i| a * (b / a).powf(i as f64 / 40.0)).map(|f| (f, fit.a * f.powf(-fit.b)));
            chart.draw_series(LineSeries::new(line, RED.stroke_width(2)))?;
        }
    }
    for &e in edges {
        chart.draw_series(LineSeries::new([(e, y0), (e, y1)], BLACK.mix(0.6).stroke_width(2)))?;
    }
    let px = chart.plotting_area().get_pixel_range().0;
    root.present()?;
    Ok(LogAxis { px: (px.start, px.end), f: (f0, f1) })
}

/// One history (mm) against chainage over `window` (m; `None`: all of it).
pub fn draw_history(
    canvas: &HtmlCanvasElement,
    history: &[f64],
    dx_m: f64,
    window: Option<(f64, f64)>,
) -> Result<LinearAxis, PlotError> {
    draw_series(canvas, (0.0, dx_m, history), window, ("Sample history 0", "chainage (m)"))
}

/// The samples' mean Welch PSD (blue) against the target (red), log-log.
pub fn draw_sample_psd(
    canvas: &HtmlCanvasElement,
    set: &crate::view_state::samples::SampleSet,
) -> Result<LogAxis, PlotError> {
    let root = blank(canvas)?;
    let both: Vec<(f64, f64, f64)> = set
        .mean_welch
        .f
        .iter()
        .zip(&set.mean_welch.psd)
        .zip(&set.target)
        .filter(|((f, w), t)| **f > 0.0 && **w > 0.0 && **t > 0.0)
        .map(|((&f, &w), &t)| (f, w, t))
        .collect();
    let (f0, f1) = (both.first().map_or(1e-3, |p| p.0), both.last().map_or(2.0, |p| p.0));
    let (lo, hi) =
        both.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1.min(p.2)), b.max(p.1.max(p.2))));
    let caption = format!("Mean Welch PSD of {} samples (blue) and the target (red)", set.rms_m.len());
    let mut chart = psd_chart(&root, &caption, (f0, f1), (lo / 3.0, hi * 3.0))?;
    chart.draw_series(LineSeries::new(both.iter().map(|p| (p.0, p.1)), BLUE.stroke_width(2)))?;
    chart.draw_series(LineSeries::new(both.iter().map(|p| (p.0, p.2)), RED.stroke_width(2)))?;
    let px = chart.plotting_area().get_pixel_range().0;
    root.present()?;
    Ok(LogAxis { px: (px.start, px.end), f: (f0, f1) })
}

/// A compact plot for small multiples: the series in mm against chainage, light axes, no caption.
pub fn draw_small_series(canvas: &HtmlCanvasElement, series: &[f64], dx_m: f64) -> Result<LinearAxis, PlotError> {
    let root = blank(canvas)?;
    let points = min_max_decimate(0.0, dx_m, series, canvas.width().max(100) as usize);
    let (lo, hi) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.2)));
    let pad = ((hi - lo) * 0.05).max(1e-7);
    let x1 = (series.len().max(2) - 1) as f64 * dx_m;
    let mut chart = ChartBuilder::on(&root)
        .margin(4)
        .x_label_area_size(18)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..x1, (lo - pad) * 1e3..(hi + pad) * 1e3)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(8)
        .y_labels(3)
        .y_desc("mm")
        .label_style(("sans-serif", 11))
        .draw()?;
    let path = points.iter().flat_map(|&(x, lo, hi)| [(x, lo * 1e3), (x, hi * 1e3)]);
    chart.draw_series(LineSeries::new(path, BLUE.stroke_width(1)))?;
    let axis = LinearAxis::of(&chart, (0.0, x1), (0.0, x1));
    root.present()?;
    Ok(axis)
}

/// A shape-found catenary over `window` (m; `None`: all of it): the messenger's height (m, upper panel) and the
/// contact wire's height against its nominal height (mm, lower panel), supports as grey lines, droppers as dots.
pub fn draw_profile(
    canvas: &HtmlCanvasElement,
    p: &crate::catenary::ShapeProfile,
    window: Option<(f64, f64)>,
) -> Result<LinearAxis, PlotError> {
    let root = blank(canvas)?;
    let extent = (p.x_m.first().copied().unwrap_or(0.0), p.x_m.last().copied().unwrap_or(1.0));
    let (from, to) = window.unwrap_or(extent);
    let shown = |k: &usize| p.x_m[*k] >= from && p.x_m[*k] <= to;
    let stations: Vec<usize> = (0..p.x_m.len()).filter(shown).collect();
    let fold = |v: &dyn Fn(usize) -> f64| {
        stations.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &k| (a.min(v(k)), b.max(v(k))))
    };
    let contact_mm = |k: usize| (p.contact_z_m[k] - p.contact_wire_height_m) * 1e3;
    let (m_lo, m_hi) = fold(&|k| p.messenger_z_m[k]);
    let (c_lo, c_hi) = fold(&contact_mm);
    let pad = |lo: f64, hi: f64, min: f64| ((hi - lo) * 0.08).max(min);
    let (top, bottom) = root.split_vertically(root.dim_in_pixel().1 * 2 / 5);
    let grey = RGBColor(160, 160, 160);
    let mut upper = ChartBuilder::on(&top)
        .margin(12)
        .margin_right(28)
        .x_label_area_size(10)
        .y_label_area_size(70)
        .caption(
            format!("{}: messenger (upper), contact wire (lower), droppers (dots)", p.catenary),
            ("sans-serif", 16),
        )
        .build_cartesian_2d(from..to, (m_lo - pad(m_lo, m_hi, 1e-3))..(m_hi + pad(m_lo, m_hi, 1e-3)))?;
    upper.configure_mesh().y_desc("messenger (m)").x_labels(0).label_style(("sans-serif", 13)).draw()?;
    upper
        .draw_series(LineSeries::new(stations.iter().map(|&k| (p.x_m[k], p.messenger_z_m[k])), BLUE.stroke_width(1)))?;
    let mut lower = ChartBuilder::on(&bottom)
        .margin(12)
        .margin_right(28)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(from..to, (c_lo - pad(c_lo, c_hi, 1.0))..(c_hi + pad(c_lo, c_hi, 1.0)))?;
    lower
        .configure_mesh()
        .x_desc("chainage from the first support (m)")
        .y_desc("contact wire - nominal (mm)")
        .label_style(("sans-serif", 13))
        .draw()?;
    let (y0, y1) = (lower.y_range().start, lower.y_range().end);
    for &s in p.supports_m.iter().filter(|&&s| s >= from && s <= to) {
        lower.draw_series(LineSeries::new([(s, y0), (s, y1)], grey.stroke_width(1)))?;
    }
    lower.draw_series(LineSeries::new(stations.iter().map(|&k| (p.x_m[k], contact_mm(k))), BLUE.stroke_width(1)))?;
    let at = |x: f64| crate::view_state::plot_data::index_at(&p.x_m, x).map_or(0.0, contact_mm);
    lower.draw_series(
        p.droppers
            .iter()
            .filter(|d| d.x_m >= from && d.x_m <= to)
            .map(|d| Circle::new((d.x_m, at(d.x_m)), 3, RED.filled())),
    )?;
    let axis = LinearAxis::of(&lower, (from, to), extent);
    root.present()?;
    Ok(axis)
}

/// A pantograph run's contact force against position over `window` (m; `None`: all of it): as computed (grey)
/// and filtered (blue), the EN 50367 target mean (green), the analysis section between black lines.
pub fn draw_force(
    canvas: &HtmlCanvasElement,
    run: &crate::dynamics::run::ForceRun,
    window: Option<(f64, f64)>,
) -> Result<LinearAxis, PlotError> {
    let root = blank(canvas)?;
    let x = &run.position_m;
    let extent = (x.first().copied().unwrap_or(0.0), x.last().copied().unwrap_or(1.0));
    let (from, to) = window.unwrap_or(extent);
    let shown: Vec<usize> = (0..x.len()).filter(|&i| x[i] >= from && x[i] <= to).collect();
    let (lo, hi) = shown.iter().fold((0.0f64, run.target_mean_n), |(a, b), &i| {
        (a.min(run.force_n[i]).min(run.filtered_n[i]), b.max(run.force_n[i]).max(run.filtered_n[i]))
    });
    let pad = (hi - lo) * 0.06 + 1.0;
    let mut chart = ChartBuilder::on(&root)
        .margin(12)
        .margin_right(28)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .caption(
            format!(
                "Contact force at {} km/h: computed (grey), filtered (blue), EN 50367 target mean (green)",
                run.request.speed_kmh
            ),
            ("sans-serif", 16),
        )
        .build_cartesian_2d(from..to, (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .x_desc("pantograph position from the first support (m)")
        .y_desc("contact force (N)")
        .label_style(("sans-serif", 13))
        .draw()?;
    // Min and max per pixel column of the computed force keep every peak on a long run.
    let columns = root.dim_in_pixel().0.max(100) as usize;
    let i0 = shown.first().copied().unwrap_or(0);
    let slice = &run.force_n[i0..i0 + shown.len()];
    let dx = if shown.len() > 1 { (x[i0 + shown.len() - 1] - x[i0]) / (shown.len() - 1) as f64 } else { 1.0 };
    let raw = min_max_decimate(x[i0], dx, slice, columns);
    let grey = RGBColor(170, 170, 170);
    chart.draw_series(LineSeries::new(raw.iter().flat_map(|&(x, a, b)| [(x, a), (x, b)]), grey.stroke_width(1)))?;
    chart.draw_series(LineSeries::new(shown.iter().map(|&i| (x[i], run.filtered_n[i])), BLUE.stroke_width(2)))?;
    let green = RGBColor(0, 140, 60);
    chart.draw_series(LineSeries::new([(from, run.target_mean_n), (to, run.target_mean_n)], green.stroke_width(1)))?;
    let (y0, y1) = (lo - pad, hi + pad);
    for s in [run.section_m.0, run.section_m.1].into_iter().filter(|&s| s >= from && s <= to) {
        chart.draw_series(LineSeries::new([(s, y0), (s, y1)], BLACK.stroke_width(1)))?;
    }
    let axis = LinearAxis::of(&chart, (from, to), extent);
    root.present()?;
    Ok(axis)
}

/// A campaign's boxplots and densities of `quantity` per speed on two canvases, drawn by the same code as the
/// CLI's figure files ([`crate::campaign::figures`]).
pub fn draw_campaign(
    boxes: &HtmlCanvasElement,
    densities: &HtmlCanvasElement,
    summary: &crate::campaign::CampaignSummary,
    quantity: crate::campaign::Quantity,
) -> Result<(), PlotError> {
    crate::campaign::figures::draw_boxplots(&blank(boxes)?, summary, quantity)?;
    crate::campaign::figures::draw_densities(&blank(densities)?, summary, quantity)
}
