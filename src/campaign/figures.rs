//! A campaign's figures, like the paper's Figs. 16-23: per quantity, a boxplot per speed with the ideal catenary
//! marked and the EN 50367 limit beside it, and the kernel densities (PDFs) per speed with the ideal as a
//! vertical line. One drawing code for every plotters backend: the dashboard's canvases, and the CLI's SVG and
//! PNG files (`cwi campaign --out`).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::summary::{CampaignSummary, Quantity};
use crate::dynamics::en50367_target;

/// Why a figure was not drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlotError {
    #[error("the canvas has no 2-D context")]
    NoContext,
    /// What plotters said.
    #[error("drawing: {0}")]
    Drawing(String),
}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for PlotError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        PlotError::Drawing(e.to_string())
    }
}

impl Quantity {
    /// Axis title with its unit.
    pub fn axis_title(self) -> &'static str {
        match self {
            Quantity::Sigma => "std of the contact force, 0-20 Hz (N)",
            Quantity::Fm => "mean contact force Fm (N)",
            Quantity::Fmax => "largest contact force Fmax (N)",
            Quantity::Fmin => "smallest contact force Fmin (N)",
            Quantity::Fsmax => "statistical maximum Fm + 3 sigma (N)",
            Quantity::Fsmin => "statistical minimum Fm - 3 sigma (N)",
            Quantity::Uplift => "largest uplift at the supports (mm)",
            Quantity::LossOfContact => "loss of contact (% of the time)",
        }
    }

    /// The axis title without its unit, for captions.
    pub fn title(self) -> &'static str {
        let t = self.axis_title();
        t.split(" (").next().unwrap_or(t)
    }

    /// Short name for file names and the view's selector.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Sigma => "sigma",
            Quantity::Fm => "fm",
            Quantity::Fmax => "fmax",
            Quantity::Fmin => "fmin",
            Quantity::Fsmax => "fsmax",
            Quantity::Fsmin => "fsmin",
            Quantity::Uplift => "uplift",
            Quantity::LossOfContact => "loss_of_contact",
        }
    }

    /// The EN 50367 limit (AC lines) drawn beside the quantity at a speed, if it has one: sigma at most 0.3 Fm
    /// (of the ideal run), Fmax and Fsmax at most 350 N above 200 km/h, Fsmin above 0, Fm the target of Eq. 13.
    pub fn limit(self, speed_kmh: f64, ideal_mean_n: Option<f64>) -> Option<f64> {
        match self {
            Quantity::Sigma => ideal_mean_n.map(|m| 0.3 * m),
            Quantity::Fmax | Quantity::Fsmax if speed_kmh > 200.0 => Some(350.0),
            Quantity::Fsmin => Some(0.0),
            Quantity::Fm => Some(en50367_target(speed_kmh / 3.6)),
            _ => None,
        }
    }
}

const GREY: RGBColor = RGBColor(120, 120, 120);

/// The range of `values`, padded by a tenth of it (and at least `floor`), or `(0, 1)` with none.
fn padded(values: impl Iterator<Item = f64>, floor: f64) -> (f64, f64) {
    let (lo, hi) =
        values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.1).max(floor);
    (lo - pad, hi + pad)
}

/// Boxplots of `quantity` per speed (Tukey, blue), the ideal catenary's value (red triangle) and the EN 50367
/// limit (dashed grey).
pub fn draw_boxplots<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    summary: &CampaignSummary,
    quantity: Quantity,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let speeds = &summary.speeds;
    let values = speeds.iter().flat_map(|s| {
        let q = s.quantity(quantity);
        let b = q.boxplot.iter().flat_map(|b| b.outliers.iter().copied().chain([b.whisker_lo, b.whisker_hi]));
        let limit = quantity.limit(s.speed_kmh, s.ideal.map(|i| i.mean_n));
        b.chain(q.ideal).chain(limit).collect::<Vec<_>>()
    });
    let (lo, hi) = padded(values, 0.5);
    let n = speeds.len().max(1) as f64;
    let caption = format!("{}: samples (boxes), ideal catenary (red), EN 50367 limit (dashed)", quantity.title());
    let mut chart = ChartBuilder::on(root)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .caption(caption, ("sans-serif", 16))
        .build_cartesian_2d(-0.5..n - 0.5, lo..hi)?;
    let label = |x: &f64| {
        let k = x.round();
        if (x - k).abs() < 1e-6 && k >= 0.0 {
            speeds.get(k as usize).map_or(String::new(), |s| format!("{} km/h", s.speed_kmh))
        } else {
            String::new()
        }
    };
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(speeds.len().max(1) * 2 + 1)
        .x_label_formatter(&label)
        .y_desc(quantity.axis_title())
        .label_style(("sans-serif", 13))
        .draw()?;
    for (k, s) in speeds.iter().enumerate() {
        let x = k as f64;
        let q = s.quantity(quantity);
        if let Some(b) = &q.boxplot {
            let w = 0.18;
            chart.draw_series([Rectangle::new([(x - w, b.q1), (x + w, b.q3)], BLUE.mix(0.15).filled())])?;
            chart.draw_series([Rectangle::new([(x - w, b.q1), (x + w, b.q3)], BLUE.stroke_width(2))])?;
            let lines = [
                [(x - w, b.median), (x + w, b.median)],
                [(x, b.q3), (x, b.whisker_hi)],
                [(x, b.q1), (x, b.whisker_lo)],
                [(x - w / 2.0, b.whisker_hi), (x + w / 2.0, b.whisker_hi)],
                [(x - w / 2.0, b.whisker_lo), (x + w / 2.0, b.whisker_lo)],
            ];
            for l in lines {
                chart.draw_series(LineSeries::new(l, BLUE.stroke_width(2)))?;
            }
            chart.draw_series(b.outliers.iter().map(|&o| Circle::new((x, o), 3, BLUE.stroke_width(1))))?;
        }
        if let Some(limit) = quantity.limit(s.speed_kmh, s.ideal.map(|i| i.mean_n)) {
            for d in 0..6 {
                let a = x - 0.4 + d as f64 * 0.14;
                chart.draw_series(LineSeries::new([(a, limit), (a + 0.08, limit)], GREY.stroke_width(2)))?;
            }
        }
        if let Some(i) = q.ideal {
            chart.draw_series([TriangleMarker::new((x, i), 7, RED.filled())])?;
        }
    }
    Ok(root.present()?)
}

/// The kernel density (Silverman's bandwidth: `campaign::summary::density`) of `quantity` per speed, one
/// colour a speed, with the ideal catenary's value as a vertical line of the same colour.
pub fn draw_densities<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    summary: &CampaignSummary,
    quantity: Quantity,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let speeds = &summary.speeds;
    let densities: Vec<_> = speeds.iter().map(|s| s.quantity(quantity).density.as_ref()).collect();
    let xs = densities.iter().flatten().flat_map(|d| d.x.iter().copied()).chain(speeds.iter().flat_map(|s| {
        let q = s.quantity(quantity);
        [q.ideal, q.min, q.max].into_iter().flatten()
    }));
    let (x0, x1) = padded(xs, 0.5);
    let peak = densities.iter().flatten().flat_map(|d| d.density.iter().copied()).fold(0.0f64, f64::max);
    // With no density at all (no spread at any speed), a unit axis for the bars below.
    let y1 = if peak > 0.0 { peak * 1.15 } else { 1.0 };
    let caption = format!("PDF of the {}, one colour a speed (ideal catenary: vertical line)", quantity.title());
    let unit = quantity.axis_title().rsplit('(').next().unwrap_or(")").trim_end_matches(')');
    let mut chart = ChartBuilder::on(root)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .caption(caption, ("sans-serif", 16))
        .build_cartesian_2d(x0..x1, 0.0..y1)?;
    chart
        .configure_mesh()
        .x_desc(quantity.axis_title())
        .y_desc(format!("probability density (1/{unit})"))
        .label_style(("sans-serif", 13))
        .draw()?;
    for (k, (s, d)) in speeds.iter().zip(&densities).enumerate() {
        let colour = Palette99::pick(k).to_rgba();
        let q = s.quantity(quantity);
        if let Some(d) = d {
            let line = chart.draw_series(LineSeries::new(
                d.x.iter().copied().zip(d.density.iter().copied()),
                colour.stroke_width(2),
            ))?;
            line.label(format!("{} km/h", s.speed_kmh))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2)));
        } else if let (Some(lo), Some(hi)) = (q.min, q.max) {
            // No spread to estimate a density from (every sample alike, or one sample): the values as a bar.
            let bar = if hi > lo { [(lo, y1 * 0.9), (hi, y1 * 0.9)] } else { [(lo, 0.0), (lo, y1 * 0.9)] };
            let line = chart.draw_series(LineSeries::new(bar, colour.stroke_width(6)))?;
            let values =
                if hi > lo { format!("samples {lo:.3} to {hi:.3}") } else { format!("every sample at {lo:.3}") };
            line.label(format!("{} km/h: {values}", s.speed_kmh))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(6)));
        }
        if let Some(i) = s.quantity(quantity).ideal {
            chart.draw_series(LineSeries::new([(i, 0.0), (i, y1)], colour.stroke_width(1)))?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.mix(0.3))
        .label_font(("sans-serif", 13))
        .draw()?;
    Ok(root.present()?)
}

/// Figure files: SVG and PNG of both figures of every quantity, written by `cwi campaign --out` and `cwi merge`.
#[cfg(not(target_arch = "wasm32"))]
pub mod files {
    use super::*;
    use std::path::{Path, PathBuf};
    use std::sync::Once;

    /// Pixel size of every figure.
    pub const SIZE: (u32, u32) = (1100, 480);

    /// Registers the embedded DejaVu Sans as plotters' "sans-serif" (the bitmap backend rasterises text itself,
    /// so the PNGs look the same on every machine; the SVGs name the family and leave the font to the viewer).
    fn fonts() {
        static ONCE: Once = Once::new();
        ONCE.call_once(|| {
            // Registering a font that parses cannot fail but for a bad font file, which the crate ships intact.
            let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
        });
    }

    /// Why the figures were not written.
    #[derive(Debug, thiserror::Error)]
    pub enum FigureError {
        #[error("{path}: {message}")]
        Write { path: PathBuf, message: String },
    }

    fn draw<DB: DrawingBackend>(
        kind: &str,
        root: &DrawingArea<DB, Shift>,
        summary: &CampaignSummary,
        q: Quantity,
    ) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static,
    {
        if kind == "boxplot" {
            draw_boxplots(root, summary, q)
        } else {
            draw_densities(root, summary, q)
        }
    }

    /// Writes `boxplot_Q.svg`, `boxplot_Q.png`, `pdf_Q.svg` and `pdf_Q.png` for every quantity into `dir`;
    /// returns the paths written.
    pub fn write_all(dir: &Path, summary: &CampaignSummary) -> Result<Vec<PathBuf>, FigureError> {
        fonts();
        let mut written = Vec::new();
        for q in Quantity::ALL {
            for kind in ["boxplot", "pdf"] {
                let svg = dir.join(format!("{kind}_{}.svg", q.name()));
                let fail = |path: &Path, message: String| FigureError::Write { path: path.to_owned(), message };
                let mut text = String::new();
                {
                    let root = SVGBackend::with_string(&mut text, SIZE).into_drawing_area();
                    draw(kind, &root, summary, q).map_err(|e| fail(&svg, e.to_string()))?;
                }
                std::fs::write(&svg, text).map_err(|e| fail(&svg, e.to_string()))?;
                let png = dir.join(format!("{kind}_{}.png", q.name()));
                {
                    let root = BitMapBackend::new(&png, SIZE).into_drawing_area();
                    draw(kind, &root, summary, q).map_err(|e| fail(&png, e.to_string()))?;
                }
                written.extend([svg, png]);
            }
        }
        Ok(written)
    }
}
