//! From rows in file order to samples on a uniform, increasing chainage grid (all in m).

use serde::{Deserialize, Serialize};

use super::error::ImportError;
use super::median::median;
use super::settings::{ImportSettings, LengthUnit};
use super::table::Table;
use super::threads::map_in_place;

/// A stretch without valid samples that was filled by linear interpolation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Gap {
    /// Chainage of the last valid sample before the gap, m.
    pub from_m: f64,
    /// Chainage of the first valid sample after it, m.
    pub to_m: f64,
    /// File line of the sample after the gap.
    pub line: usize,
}

#[derive(Debug, Clone)]
pub(crate) struct Gridded {
    pub x0_m: f64,
    pub dx_m: f64,
    /// Heights on the grid, m (still absolute if the column was a height).
    pub z_m: Vec<f64>,
    pub reversed: bool,
    pub duplicates: usize,
    pub missing_values: usize,
    pub gaps: Vec<Gap>,
    /// Largest relative deviation of a chainage step from `dx_m` before resampling.
    pub step_spread: f64,
    pub resampled: bool,
}

/// Relative step deviation under which the chainage is taken as already uniform (rounding of printed values).
const UNIFORM_TOLERANCE: f64 = 1e-3;
/// Steps over this multiple of the sampling interval are gaps.
const GAP_FACTOR: f64 = 1.5;
/// Fewest samples a record may have.
pub(crate) const MIN_ROWS: usize = 4;

/// Puts the table on a uniform grid; the regular case takes the table's heights over (no copy).
pub(crate) fn to_uniform_grid(
    file: &str,
    table: &mut Table,
    units: (LengthUnit, LengthUnit),
    settings: &ImportSettings,
) -> Result<Gridded, ImportError> {
    check_settings(file, settings)?;
    if let Some(gridded) = regular(table, units, settings) {
        return Ok(gridded);
    }
    let (xu, zu) = (units.0.to_m(), units.1.to_m());
    let n = table.chainage.len();
    let reversed = n > 1 && table.chainage[n - 1] < table.chainage[0];
    let order: Box<dyn Iterator<Item = usize>> = if reversed { Box::new((0..n).rev()) } else { Box::new(0..n) };

    // In file order, so the error names the row that turns back.
    let direction = if reversed { -1.0 } else { 1.0 };
    for i in 1..n {
        if (table.chainage[i] - table.chainage[i - 1]) * direction < 0.0 {
            return Err(ImportError::NotMonotonic {
                file: file.to_owned(),
                line: table.line_at(i),
                value: table.chainage[i],
                previous: table.chainage[i - 1],
            });
        }
    }
    // Increasing chainage in m; equal chainages folded into one sample (their mean height).
    let mut xs: Vec<f64> = Vec::with_capacity(n);
    let mut zs: Vec<Option<f64>> = Vec::with_capacity(n);
    let mut lines: Vec<usize> = Vec::with_capacity(n);
    let mut counts: Vec<u32> = Vec::with_capacity(n);
    let mut duplicates = 0;
    let mut missing_values = 0;
    for i in order {
        let x = table.chainage[i] * xu;
        let z = table.height_at(i).map(|z| z * zu);
        missing_values += usize::from(z.is_none());
        if let Some(&last) = xs.last() {
            if x == last {
                duplicates += 1;
                let k = zs.len() - 1;
                if let Some(z) = z {
                    zs[k] = Some(zs[k].map_or(z, |s| s + z));
                    counts[k] += 1;
                }
                continue;
            }
        }
        xs.push(x);
        zs.push(z);
        lines.push(table.line_at(i));
        counts.push(u32::from(z.is_some()));
    }
    for (z, &c) in zs.iter_mut().zip(&counts) {
        if let Some(s) = z {
            *s /= f64::from(c.max(1));
        }
    }

    if xs.len() == 1 && n > 1 {
        return Err(ImportError::ZeroLength { file: file.to_owned(), value: table.chainage[0] });
    }
    let valid: Vec<usize> = (0..xs.len()).filter(|&i| zs[i].is_some()).collect();
    if valid.len() < MIN_ROWS {
        return Err(ImportError::TooFewRows { file: file.to_owned(), rows: valid.len(), min: MIN_ROWS });
    }
    let (first, last) = (xs[valid[0]], xs[*valid.last().unwrap()]);
    if last == first {
        return Err(ImportError::ZeroLength { file: file.to_owned(), value: first });
    }
    let steps: Vec<f64> = xs.windows(2).map(|w| w[1] - w[0]).collect();
    let dx = settings.dx_m.unwrap_or_else(|| median(&steps));
    // Gaps between consecutive valid samples: missing heights, or chainage jumps.
    let mut gaps = Vec::new();
    for w in valid.windows(2) {
        let (a, b) = (w[0], w[1]);
        let span = xs[b] - xs[a];
        if b > a + 1 || span > GAP_FACTOR * dx {
            if span > settings.max_gap_m.max(GAP_FACTOR * dx) {
                return Err(ImportError::GapTooLong {
                    file: file.to_owned(),
                    line: lines[b],
                    from_m: xs[a],
                    to_m: xs[b],
                    gap_m: span,
                    max_m: settings.max_gap_m,
                });
            }
            gaps.push(Gap { from_m: xs[a], to_m: xs[b], line: lines[b] });
        }
    }

    let step_spread = steps.iter().fold(0.0_f64, |m, s| m.max((s - dx).abs() / dx));
    let on_grid =
        settings.dx_m.is_none() && gaps.is_empty() && step_spread <= UNIFORM_TOLERANCE && valid.len() == xs.len();
    let z_m = if on_grid {
        zs.iter().map(|z| z.expect("all valid")).collect()
    } else {
        let count = ((last - first) / dx + 1e-9).floor() as usize + 1;
        let vx: Vec<f64> = valid.iter().map(|&i| xs[i]).collect();
        let vz: Vec<f64> = valid.iter().map(|&i| zs[i].expect("valid")).collect();
        linear_resample(&vx, &vz, first, dx, count)
    };
    Ok(Gridded {
        x0_m: first,
        dx_m: dx,
        z_m,
        reversed,
        duplicates,
        missing_values,
        gaps,
        step_spread,
        resampled: !on_grid,
    })
}

fn check_settings(file: &str, settings: &ImportSettings) -> Result<(), ImportError> {
    if let Some(dx) = settings.dx_m {
        if !(dx.is_finite() && dx > 0.0) {
            return Err(ImportError::BadSetting {
                file: file.to_owned(),
                what: "sampling interval".to_owned(),
                value: dx.to_string(),
                expected: "a positive number of metres".to_owned(),
            });
        }
    }
    if !settings.max_gap_m.is_finite() || settings.max_gap_m < 0.0 {
        return Err(ImportError::BadSetting {
            file: file.to_owned(),
            what: "longest gap to interpolate".to_owned(),
            value: settings.max_gap_m.to_string(),
            expected: "zero or a positive number of metres".to_owned(),
        });
    }
    Ok(())
}

/// The common case in one pass: every height present, chainage strictly monotonic with equal steps (to
/// printing precision). `None` sends the table down the general path.
fn regular(table: &mut Table, units: (LengthUnit, LengthUnit), settings: &ImportSettings) -> Option<Gridded> {
    let n = table.chainage.len();
    if settings.dx_m.is_some() || n < MIN_ROWS {
        return None;
    }
    let c = &table.chainage;
    let first = c[1] - c[0];
    if first == 0.0 || !first.is_finite() {
        return None;
    }
    // The steps' range was taken while reading; the chainage is finite, so are the steps. Same sign
    // throughout, and no step more than the tolerance from the others.
    let (lo, hi) = table.step_range;
    if lo * hi <= 0.0 || (hi - lo).abs() > UNIFORM_TOLERANCE * first.abs() || table.missing > 0 {
        return None;
    }
    let (xu, zu) = (units.0.to_m(), units.1.to_m());
    let reversed = first < 0.0;
    let mut z_m = std::mem::take(&mut table.height);
    map_in_place(&mut z_m, |z| z * zu);
    if reversed {
        z_m.reverse();
    }
    let (x_first, x_last) = if reversed { (c[n - 1], c[0]) } else { (c[0], c[n - 1]) };
    let dx = (x_last - x_first) * xu / (n - 1) as f64;
    let step_spread = (hi.abs() * xu - dx).abs().max((lo.abs() * xu - dx).abs()) / dx;
    Some(Gridded {
        x0_m: x_first * xu,
        dx_m: dx,
        z_m,
        reversed,
        duplicates: 0,
        missing_values: 0,
        gaps: Vec::new(),
        step_spread,
        resampled: false,
    })
}

/// Linear interpolation of increasing `(x, z)` onto `x0 + k dx`, k < count. O(n + count).
fn linear_resample(x: &[f64], z: &[f64], x0: f64, dx: f64, count: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(count);
    let mut j = 0;
    for k in 0..count {
        let xk = x0 + k as f64 * dx;
        while j + 2 < x.len() && x[j + 1] < xk {
            j += 1;
        }
        let t = ((xk - x[j]) / (x[j + 1] - x[j])).clamp(0.0, 1.0);
        out.push(z[j] + t * (z[j + 1] - z[j]));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::linear_resample;

    #[test]
    fn resampling_reproduces_a_straight_line_exactly() {
        let x = [0.0, 0.3, 0.45, 1.1, 2.0];
        let z: Vec<f64> = x.iter().map(|x| 2.0 * x - 1.0).collect();
        let out = linear_resample(&x, &z, 0.0, 0.25, 9);
        for (k, v) in out.iter().enumerate() {
            assert!((v - (2.0 * 0.25 * k as f64 - 1.0)).abs() < 1e-12, "sample {k}: {v}");
        }
    }
}
