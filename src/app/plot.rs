//! Canvas plots drawn with plotters-canvas.

use plotters::prelude::*;
use plotters_canvas::CanvasBackend;
use web_sys::HtmlCanvasElement;

use crate::io::Record;
use crate::plotdata::min_max_decimate;

/// Draws the record's CWI (mm) against chainage (m): min and max per pixel column, so every spike shows.
pub fn draw_record(canvas: &HtmlCanvasElement, record: &Record) -> Result<(), String> {
    let backend = CanvasBackend::with_canvas_object(canvas.clone()).ok_or("canvas has no 2-D context")?;
    let root = backend.into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let columns = canvas.width().max(100) as usize;
    let points = min_max_decimate(record.x0_m, record.dx_m, &record.cwi_m, columns);
    let (lo, hi) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.2)));
    let pad = ((hi - lo) * 0.05).max(1e-4);
    let (y0, y1) = ((lo - pad) * 1e3, (hi + pad) * 1e3);
    let x0 = record.x0_m;
    let x1 = record.x_m(record.cwi_m.len().saturating_sub(1)).max(x0 + record.dx_m);
    let mut chart = ChartBuilder::on(&root)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .caption(format!("{} — CWI (nominal height removed)", record.report.file), ("sans-serif", 16))
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("chainage (m)")
        .y_desc("CWI (mm)")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| e.to_string())?;
    let path = points.iter().flat_map(|&(x, lo, hi)| [(x, lo * 1e3), (x, hi * 1e3)]);
    chart.draw_series(LineSeries::new(path, BLUE.stroke_width(1))).map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}
