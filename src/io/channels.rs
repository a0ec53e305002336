//! Side channels: the columns beside chainage and height that later stages use (the second wire's height,
//! stagger, wear, the car's speed, support marks), carried on the record's grid in SI units.

use serde::{Deserialize, Serialize};

use super::names::{NamedUnit, Role};
use super::settings::LengthUnit;

/// What a side channel holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChannelRole {
    /// The second contact wire's height where it is in reach (at overlaps): as CWI, m (height minus the
    /// record's nominal height), NaN where the file has none.
    SecondWire,
    /// Lateral position of the wire, m.
    Stagger,
    /// Wear or residual thickness, m.
    Wear,
    /// The measuring car's speed, m/s.
    Speed,
    /// 1 at a support (pole, mast) mark, NaN elsewhere.
    Support,
}

impl ChannelRole {
    pub fn from_role(role: Role) -> Option<ChannelRole> {
        match role {
            Role::Stagger => Some(ChannelRole::Stagger),
            Role::Wear => Some(ChannelRole::Wear),
            Role::Speed => Some(ChannelRole::Speed),
            Role::Support => Some(ChannelRole::Support),
            _ => None,
        }
    }

    pub fn describe(self) -> &'static str {
        match self {
            ChannelRole::SecondWire => "second wire (overlaps)",
            ChannelRole::Stagger => "stagger",
            ChannelRole::Wear => "wear / residual thickness",
            ChannelRole::Speed => "car speed",
            ChannelRole::Support => "support marks",
        }
    }

    /// Unit of the channel's values.
    pub fn si_unit(self) -> &'static str {
        match self {
            ChannelRole::Speed => "m/s",
            ChannelRole::Support => "",
            _ => "m",
        }
    }

    /// Whether only a value's presence counts (a pole number, a mast name).
    pub fn is_mark(self) -> bool {
        self == ChannelRole::Support
    }
}

/// A column to read as a side channel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChannelSpec {
    /// 0-based column.
    pub column: usize,
    pub name: String,
    pub role: ChannelRole,
    pub wire: Option<u8>,
    /// SI units per file unit (m per mm, m/s per km/h, ...); 1 for marks.
    pub scale: f64,
}

/// The file unit of a channel (from its header, else guessed from the role) as SI units per file unit.
pub(crate) fn channel_scale(role: ChannelRole, unit: Option<NamedUnit>, height_unit: Option<LengthUnit>) -> f64 {
    match (role, unit) {
        (ChannelRole::Support, _) => 1.0,
        (ChannelRole::Speed, Some(NamedUnit::MetresPerSecond)) => 1.0,
        (ChannelRole::Speed, _) => 1.0 / 3.6,
        (_, Some(u)) if u.metres().is_some() => u.metres().unwrap_or(1.0),
        (ChannelRole::SecondWire, _) => height_unit.map_or(1e-3, LengthUnit::to_m),
        // Stagger, wear and thickness are written in mm by every system seen.
        _ => 1e-3,
    }
}

/// A side channel on the record's grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Channel {
    /// The header name as written.
    pub name: String,
    /// 1-based column in the file.
    pub column: usize,
    pub role: ChannelRole,
    /// Wire 1 or 2, when the name says.
    pub wire: Option<u8>,
    /// Unit of `values` (see [`ChannelRole`]).
    pub unit: String,
    /// One value per record sample; NaN where the file has none (`null` in JSON).
    #[serde(with = "super::missing::values")]
    pub values: Vec<f64>,
}

impl Channel {
    /// Samples that hold a value.
    pub fn present(&self) -> usize {
        self.values.iter().filter(|v| !v.is_nan()).count()
    }

    /// Least and greatest value, `None` when there is none.
    pub fn range(&self) -> Option<(f64, f64)> {
        let (lo, hi) = self
            .values
            .iter()
            .filter(|v| !v.is_nan())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        (lo <= hi).then_some((lo, hi))
    }
}

/// A channel read in file order (file chainage `x`, `to_m` metres per chainage unit; values already in SI
/// units, NaN where missing) put on the grid `x0 + k dx`, k < count. Values are interpolated linearly
/// between neighbours that both hold one, taken from the nearest row within half a step otherwise, NaN
/// beyond; marks go to their nearest grid sample.
pub(crate) fn to_grid(x: &[f64], to_m: f64, values: &[f64], mark: bool, grid: (f64, f64, usize)) -> Vec<f64> {
    let (x0, dx, count) = grid;
    let mut out = vec![f64::NAN; count];
    if x.is_empty() || count == 0 {
        return out;
    }
    if mark {
        for (&xi, &v) in x.iter().zip(values) {
            let k = ((xi * to_m - x0) / dx).round();
            if !v.is_nan() && k >= 0.0 && (k as usize) < count {
                out[k as usize] = 1.0;
            }
        }
        return out;
    }
    // Increasing order: the file may run against the chainage.
    let reversed = x.len() > 1 && x[x.len() - 1] < x[0];
    let at = |i: usize| if reversed { x.len() - 1 - i } else { i };
    let (xs, vs) = (|i: usize| x[at(i)] * to_m, |i: usize| values[at(i)]);
    let n = x.len();
    let mut j = 0;
    for (k, slot) in out.iter_mut().enumerate() {
        let xk = x0 + k as f64 * dx;
        while j + 1 < n && xs(j + 1) <= xk {
            j += 1;
        }
        let (a, b) = (j, (j + 1).min(n - 1));
        let (xa, xb) = (xs(a), xs(b));
        let nearest = if (xk - xa).abs() <= (xb - xk).abs() { a } else { b };
        *slot = if b > a && !vs(a).is_nan() && !vs(b).is_nan() && xb > xa && xk >= xa {
            let t = ((xk - xa) / (xb - xa)).clamp(0.0, 1.0);
            vs(a) + t * (vs(b) - vs(a))
        } else if (xs(nearest) - xk).abs() < 0.5 * dx {
            vs(nearest)
        } else {
            f64::NAN
        };
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn channels_follow_the_grid_either_way_and_keep_their_holes() {
        let x = [0.0, 0.25, 0.5, 0.75, 1.0];
        let v = [1.0, 2.0, f64::NAN, 4.0, 5.0];
        let g = to_grid(&x, 1.0, &v, false, (0.0, 0.25, 5));
        assert_eq!(&g[..2], &[1.0, 2.0]);
        assert!(g[2].is_nan());
        assert_eq!(&g[3..], &[4.0, 5.0]);
        let xr: Vec<f64> = x.iter().rev().copied().collect();
        let vr: Vec<f64> = v.iter().rev().copied().collect();
        let gr = to_grid(&xr, 1.0, &vr, false, (0.0, 0.25, 5));
        assert_eq!(format!("{g:?}"), format!("{gr:?}"));
        let half = to_grid(&x, 1.0, &v, false, (0.125, 0.25, 4));
        assert_eq!(half[0], 1.5);
        assert!(half[1].is_nan() && half[2].is_nan(), "{half:?}");
        let marks = to_grid(&[0.0, 0.0003, 0.0006], 1000.0, &[f64::NAN, 1.0, f64::NAN], true, (0.0, 0.25, 3));
        assert!(marks[0].is_nan() && marks[1] == 1.0 && marks[2].is_nan(), "{marks:?}");
    }
}
