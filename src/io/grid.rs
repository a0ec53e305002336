//! From rows in file order to samples on a uniform, increasing chainage grid (all in m).

use serde::{Deserialize, Serialize};

use super::chainage::{sections, split_at_gaps, Section, SectionStart};
use super::channels::to_grid;
use super::detect::Detected;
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
    /// Longer than the longest gap read as measured (`max_gap_m`): a dropper point may lie in it, so the
    /// diagnosis leaves it out.
    #[serde(default)]
    pub unmeasured: bool,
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
    /// For a resampled record, the samples' own white noise as a grid sample's (see [`resampled_noise`]), m.
    pub resampled_noise_m: Option<f64>,
    /// The file's sections (one unless its chainage restarts or breaks off) and which one (0-based) is on the grid.
    pub sections: Vec<Section>,
    pub section: usize,
    /// The side channels on the grid (SI units, NaN where missing), in `Detected::channels` order.
    pub channels: Vec<Vec<f64>>,
}

/// Relative step deviation under which the chainage is taken as already uniform (rounding of printed values).
pub(crate) const UNIFORM_TOLERANCE: f64 = 1e-3;
/// Steps over this multiple of the sampling interval are gaps.
const GAP_FACTOR: f64 = 1.5;
/// Fewest samples a record may have.
pub(crate) const MIN_ROWS: usize = 4;

/// Puts the table on a uniform grid; the regular case takes the table's heights over (no copy). A file
/// whose chainage restarts is cut to one section first.
pub(crate) fn to_uniform_grid(
    file: &str,
    table: &mut Table,
    detected: &Detected,
    units: (LengthUnit, LengthUnit),
    settings: &ImportSettings,
) -> Result<Gridded, ImportError> {
    check_settings(file, settings)?;
    let (sections, section) = keep_one_section(file, table, units.0.to_m(), settings)?;
    let mut gridded = match regular(table, units, settings) {
        Some(gridded) => gridded,
        None => general(file, table, units, settings)?,
    };
    let grid = (gridded.x0_m, gridded.dx_m, gridded.z_m.len());
    gridded.channels = detected
        .channels
        .iter()
        .zip(&table.extra)
        .map(|(spec, values)| to_grid(&table.chainage, units.0.to_m(), values, spec.role.is_mark(), grid))
        .collect();
    gridded.sections = sections;
    gridded.section = section;
    Ok(gridded)
}

/// The sections of the table; the table is cut to the chosen one (the longest unless the settings name
/// one). Returns all sections and the chosen one's index.
fn keep_one_section(
    file: &str,
    table: &mut Table,
    to_m: f64,
    settings: &ImportSettings,
) -> Result<(Vec<Section>, usize), ImportError> {
    let (lo, hi) = table.step_range;
    // Only a file whose steps go both ways can restart.
    let restarts = if lo < 0.0 && hi > 0.0 {
        sections(&table.chainage, to_m)
    } else {
        std::iter::once(0..table.chainage.len()).collect()
    };
    // Only a file with a long step or a missing height can break off.
    let longest = settings.max_unmeasured_m.max(settings.max_gap_m) / to_m;
    let may_break = table.missing > 0 || lo.abs().max(hi.abs()) > longest;
    let mut ranges = Vec::new();
    let mut begins = Vec::new();
    for (k, r) in restarts.into_iter().enumerate() {
        let first = if k == 0 { SectionStart::FileStart } else { SectionStart::Restart };
        let parts =
            if may_break { split_at_gaps(&table.chainage, &table.height, r, longest, to_m) } else { vec![(r, None)] };
        for (part, gap) in parts {
            begins.push(gap.map_or(first, |gap_m| SectionStart::AfterGap { gap_m }));
            ranges.push(part);
        }
    }
    let described: Vec<Section> = ranges
        .iter()
        .zip(&begins)
        .map(|(r, &begins)| {
            // Described by its rows with a height (a section may start or end on rows without one).
            let first = r.clone().find(|&i| table.height_at(i).is_some()).unwrap_or(r.start);
            let last = r.clone().rev().find(|&i| table.height_at(i).is_some()).unwrap_or(r.end - 1);
            Section {
                first_line: table.line_at(first),
                last_line: table.line_at(last),
                from_m: table.chainage[first] * to_m,
                to_m: table.chainage[last] * to_m,
                rows: r.len(),
                begins,
            }
        })
        .collect();
    let chosen = match settings.section {
        Some(k) if (1..=ranges.len()).contains(&k) => k - 1,
        Some(k) => {
            return Err(ImportError::BadSetting {
                file: file.to_owned(),
                what: "section".to_owned(),
                value: k.to_string(),
                expected: format!(
                    "a section from 1 to {} (the file's chainage restarts or breaks off {} time(s))",
                    ranges.len(),
                    ranges.len() - 1
                ),
            })
        }
        None => (0..ranges.len()).max_by_key(|&k| (ranges[k].len(), std::cmp::Reverse(k))).unwrap_or(0),
    };
    if ranges.len() > 1 {
        let r = ranges[chosen].clone();
        let cut = |v: &mut Vec<f64>| {
            v.truncate(r.end);
            v.drain(..r.start);
        };
        cut(&mut table.chainage);
        cut(&mut table.height);
        for column in &mut table.extra {
            cut(column);
        }
        table.line.truncate(r.end);
        table.line.drain(..r.start);
        table.missing = table.height.iter().filter(|z| z.is_nan()).count();
        table.step_range = table.chainage.windows(2).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), w| {
            let s = w[1] - w[0];
            (lo.min(s), hi.max(s))
        });
    }
    Ok((described, chosen))
}

/// Any table that [`regular`] does not take: reversed, folded, gapped or uneven chainage.
fn general(
    file: &str,
    table: &mut Table,
    units: (LengthUnit, LengthUnit),
    settings: &ImportSettings,
) -> Result<Gridded, ImportError> {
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
    let typical_step = median(&steps);
    let dx = settings.dx_m.unwrap_or_else(|| snap(typical_step));
    // Gaps between consecutive valid samples: missing heights, or chainage jumps.
    let mut gaps = Vec::new();
    for w in valid.windows(2) {
        let (a, b) = (w[0], w[1]);
        let span = xs[b] - xs[a];
        if b > a + 1 || span > GAP_FACTOR * dx {
            // Longer gaps were split off as sections of their own.
            let unmeasured = span > settings.max_gap_m.max(GAP_FACTOR * dx);
            gaps.push(Gap { from_m: xs[a], to_m: xs[b], line: lines[b], unmeasured });
        }
    }

    // Over the steps that are not gaps (those are reported as gaps).
    let step_spread = steps.iter().filter(|&&s| s <= GAP_FACTOR * dx).fold(0.0_f64, |m, s| m.max((s - dx).abs() / dx));
    let on_grid =
        settings.dx_m.is_none() && gaps.is_empty() && step_spread <= UNIFORM_TOLERANCE && valid.len() == xs.len();
    let mut resampled_noise_m = None;
    let z_m = if on_grid {
        zs.iter().map(|z| z.expect("all valid")).collect()
    } else {
        let count = ((last - first) / dx + 1e-9).floor() + 1.0;
        let max = crate::limits::max_record_samples();
        if count.is_nan() || count > max as f64 {
            return Err(ImportError::TooLarge { file: file.to_owned(), samples: count as usize, max });
        }
        let count = count as usize;
        let vx: Vec<f64> = valid.iter().map(|&i| xs[i]).collect();
        let vz: Vec<f64> = valid.iter().map(|&i| zs[i].expect("valid")).collect();
        resampled_noise_m = resampled_noise(&vx, &vz, typical_step, dx);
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
        resampled_noise_m,
        sections: Vec::new(),
        section: 0,
        channels: Vec::new(),
    })
}

fn check_settings(file: &str, settings: &ImportSettings) -> Result<(), ImportError> {
    if let Some(dx) = settings.dx_m {
        if let Err(e) = crate::limits::SAMPLING_M.check(dx) {
            return Err(ImportError::BadSetting {
                file: file.to_owned(),
                what: "sampling interval".to_owned(),
                value: e.value,
                expected: format!("{} ({})", e.range, e.reason),
            });
        }
    }
    for (what, value) in [
        ("longest gap to interpolate", settings.max_gap_m),
        ("longest unmeasured gap to fill", settings.max_unmeasured_m),
    ] {
        if !value.is_finite() || value < 0.0 {
            return Err(ImportError::BadSetting {
                file: file.to_owned(),
                what: what.to_owned(),
                value: value.to_string(),
                expected: "zero or a positive number of metres".to_owned(),
            });
        }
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
    let dx = snap((x_last - x_first) * xu / (n - 1) as f64);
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
        resampled_noise_m: None,
        sections: Vec::new(),
        section: 0,
        channels: Vec::new(),
    })
}

/// A step as printed (0.25 m from km chainage written to 5 decimals gives 0.24999999999999967): the nearest
/// micrometre when it is that within a billionth.
fn snap(dx: f64) -> f64 {
    let micrometres = (dx * 1e6).round() / 1e6;
    if (micrometres - dx).abs() <= 1e-9 * dx {
        micrometres
    } else {
        dx
    }
}

/// The white noise of samples `(x, z)` (increasing `x`, m; `typical` their median step) as a sample of their
/// linear interpolation onto a grid every `dx` carries it, m; `None` with fewer than 16 usable triples.
///
/// Interpolation averages neighbouring samples: a grid sample between two of them carries between half and
/// all of their noise variance, and its neighbours share it, so the grid's own second differences read the
/// noise low (0.6 of it where the steps were jittered by 8 %). What the diagnosis weighs is noise over many
/// samples (running means, least-squares fits), and that interpolation keeps: the noise power per metre of
/// the samples, `s^2` times their mean step. A white series on the grid with that power has `s sqrt(step /
/// dx)`. `s` is read off the samples themselves: the second divided difference of three neighbours over the
/// root sum of squares of its weights has standard deviation `s` for white noise, whatever the steps, and a
/// string's curvature (w / H, about 4e-4 1/m) adds a hundredth of a millimetre to it; the median absolute
/// value (robust to the kinks and spikes) over 0.6745 estimates `s`. Triples across a gap (a step over
/// 1.5 times the median step) or a repeated chainage are skipped.
fn resampled_noise(x: &[f64], z: &[f64], typical: f64, dx: f64) -> Option<f64> {
    let usable = |h: f64| h > 1e-6 * typical && h <= GAP_FACTOR * typical;
    let (mut length, mut steps) = (0.0, 0usize);
    for w in x.windows(2) {
        if usable(w[1] - w[0]) {
            length += w[1] - w[0];
            steps += 1;
        }
    }
    let mut scaled: Vec<f64> = (1..x.len().saturating_sub(1))
        .filter_map(|i| {
            let (h0, h1) = (x[i] - x[i - 1], x[i + 1] - x[i]);
            if !(usable(h0) && usable(h1)) {
                return None;
            }
            let (a, b, c) = (1.0 / (h0 * (h0 + h1)), -1.0 / (h0 * h1), 1.0 / (h1 * (h0 + h1)));
            let d = a * z[i - 1] + b * z[i] + c * z[i + 1];
            Some((d / (a * a + b * b + c * c).sqrt()).abs())
        })
        .collect();
    if scaled.len() < 16 || steps == 0 {
        return None;
    }
    let mid = scaled.len() / 2;
    let mad = *scaled.select_nth_unstable_by(mid, f64::total_cmp).1;
    Some(mad / 0.6745 * (length / steps as f64 / dx).sqrt())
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
    use super::{linear_resample, resampled_noise};
    use rand::{Rng, SeedableRng};

    /// Samples of a held wire (a string sagging 4 mm between points 8 m apart, kinked at each, on a long wave)
    /// with white noise of 1 mm, taken every 0.25 m up to `jitter` of that either side of the grid.
    fn wire(jitter: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let x: Vec<f64> = (0..20_000).map(|i| 0.25 * (i as f64 + jitter * rng.random_range(-1.0..1.0))).collect();
        let z = x
            .iter()
            .map(|&x| {
                let t = (x / 8.0).fract();
                let gauss: f64 = (0..12).map(|_| rng.random::<f64>()).sum::<f64>() - 6.0;
                -0.016 * t * (1.0 - t) + 0.01 * (x / 300.0).sin() + 0.001 * gauss
            })
            .collect();
        (x, z)
    }

    #[test]
    fn the_noise_of_uneven_samples_is_read_off_them_not_off_the_grid() {
        for (jitter, seed) in [(0.02, 1), (0.1, 2), (0.4, 3)] {
            let (x, z) = wire(jitter, seed);
            let s = resampled_noise(&x, &z, 0.25, 0.25).unwrap();
            // 20 000 samples: the MAD's standard error is about 1.1 %; 5 % is over four of them.
            assert!((s - 0.001).abs() < 0.05e-3, "jitter {jitter}: {s}");
            // The grid's own second differences read it low: that is why the samples are asked.
            let grid = linear_resample(&x, &z, x[0], 0.25, 19_000);
            let on_grid = crate::diagnose::noise::noise_level(&grid, &vec![true; grid.len()]).unwrap();
            assert!(jitter < 0.1 || on_grid < 0.9 * s, "jitter {jitter}: {on_grid} on the grid against {s}");
        }
        // On a grid twice as fine, each sample carries half the power per metre of a sample as read.
        let (x, z) = wire(0.1, 4);
        let s = resampled_noise(&x, &z, 0.25, 0.125).unwrap();
        assert!((s - 0.001 * 2f64.sqrt()).abs() < 0.07e-3, "{s}");
        assert_eq!(resampled_noise(&x[..10], &z[..10], 0.25, 0.25), None);
    }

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
