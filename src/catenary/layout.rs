//! Where things are along the line: supports, droppers, and the stations at which both wires are meshed.
//! Both wires share the stations, so a dropper joins the contact-wire and messenger nodes of one station.

use super::design::CatenaryDesign;

/// What sits at a station.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StationKind {
    /// First or last support: both wires anchored (fixed).
    Anchor { support: usize },
    /// An intermediate support: the messenger rests on it, the contact wire is registered (steady arm).
    Support { support: usize },
    /// A dropper (index into [`Layout::droppers`]).
    Dropper { dropper: usize },
    /// A mesh node between the above.
    Plain,
}

/// One dropper's place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DropperSite {
    /// Span index, from 0.
    pub span: usize,
    /// Dropper index within its span, from 0.
    pub index: usize,
    /// Station index.
    pub station: usize,
    /// Chainage, m.
    pub x: f64,
}

/// A stitch wire's reach: it hangs from the messenger nodes at stations `first` and `last` around support
/// `support`; the droppers strictly between hang from it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StitchSite {
    pub support: usize,
    pub first: usize,
    pub last: usize,
}

/// Stations (mesh nodes) of both wires, and the supports, droppers and stitch wires among them.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Station chainages from the first support, m, increasing.
    pub x: Vec<f64>,
    pub kind: Vec<StationKind>,
    /// Station index of each support (`spans + 1` of them; the first and last are anchors).
    pub supports: Vec<usize>,
    pub droppers: Vec<DropperSite>,
    /// Stitch wires (none for a simple catenary), in order along the line.
    pub stitches: Vec<StitchSite>,
    /// Masses on the contact wire: station and kg.
    pub point_masses: Vec<(usize, f64)>,
}

impl Layout {
    /// Meshes a (validated) design: every interval between neighbouring supports and droppers is cut into
    /// equal elements no longer than `design.element_length`.
    pub fn new(design: &CatenaryDesign) -> Self {
        let mut keys: Vec<(f64, StationKind)> = Vec::new();
        let mut droppers = Vec::new();
        let mut start = 0.0;
        let spans = design.spans.len();
        for (s, &span) in design.spans.iter().enumerate() {
            let support = if s == 0 { StationKind::Anchor { support: 0 } } else { StationKind::Support { support: s } };
            keys.push((start, support));
            let scale = span / design.dropper_span;
            for (j, &d) in design.droppers.iter().enumerate() {
                if design.missing_droppers.iter().any(|m| m.span == s + 1 && m.dropper == j + 1) {
                    continue;
                }
                droppers.push(DropperSite { span: s, index: j, station: 0, x: start + d * scale });
                keys.push((start + d * scale, StationKind::Dropper { dropper: droppers.len() - 1 }));
            }
            start += span;
        }
        keys.push((start, StationKind::Anchor { support: spans }));
        // Stitch clamps on the messenger: plain stations that the mesh must have.
        let mut clamps = Vec::new();
        if let Some(stitch) = &design.stitch {
            let mut x_support = 0.0;
            for (s, &span) in design.spans.iter().enumerate().take(spans - 1) {
                x_support += span;
                clamps.push((s + 1, x_support - stitch.length / 2.0, x_support + stitch.length / 2.0));
            }
        }
        keys.extend(clamps.iter().flat_map(|&(_, a, b)| [(a, StationKind::Plain), (b, StationKind::Plain)]));
        // A point mass needs a station; one at a dropper or support goes there.
        for m in &design.point_masses {
            if !keys.iter().any(|k| (k.0 - m.x).abs() < 1e-9) {
                keys.push((m.x, StationKind::Plain));
            }
        }
        keys.sort_by(|a, b| a.0.total_cmp(&b.0));

        let mut x = Vec::new();
        let mut kind = Vec::new();
        let mut supports = Vec::new();
        for (i, &(xk, k)) in keys.iter().enumerate() {
            match k {
                StationKind::Anchor { .. } | StationKind::Support { .. } => supports.push(x.len()),
                StationKind::Dropper { dropper } => droppers[dropper].station = x.len(),
                StationKind::Plain => {}
            }
            x.push(xk);
            kind.push(k);
            if let Some(&(next, _)) = keys.get(i + 1) {
                let pieces = ((next - xk) / design.element_length).ceil().max(1.0) as usize;
                for p in 1..pieces {
                    x.push(xk + (next - xk) * p as f64 / pieces as f64);
                    kind.push(StationKind::Plain);
                }
            }
        }
        let station_at = |xs: f64| x.iter().position(|&v| v == xs).expect("clamp stations are keys");
        let stitches = clamps
            .iter()
            .map(|&(support, a, b)| StitchSite { support, first: station_at(a), last: station_at(b) })
            .collect();
        let near = |xs: f64| x.iter().position(|&v| (v - xs).abs() < 1e-9).expect("point masses are keys");
        let point_masses = design.point_masses.iter().map(|m| (near(m.x), m.mass)).collect();
        Layout { x, kind, supports, droppers, stitches, point_masses }
    }

    /// The stitch wire a dropper at `station` hangs from, if any.
    pub fn stitch_over(&self, station: usize) -> Option<usize> {
        self.stitches.iter().position(|s| s.first < station && station < s.last)
    }

    pub fn stations(&self) -> usize {
        self.x.len()
    }

    /// Chainages of the registration points (supports), m.
    pub fn support_points(&self) -> Vec<f64> {
        self.supports.iter().map(|&s| self.x[s]).collect()
    }

    /// Chainages of the droppers, m, in order along the line.
    pub fn dropper_points(&self) -> Vec<f64> {
        self.droppers.iter().map(|d| d.x).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_china_layout_has_its_droppers_at_8_25_m_and_short_elements() {
        let d = CatenaryDesign::preset("china350").unwrap();
        let l = Layout::new(&d);
        assert_eq!(l.supports.len(), d.spans.len() + 1);
        assert_eq!(l.droppers.len(), d.spans.len() * 6);
        assert!((l.droppers[1].x - l.droppers[0].x - 8.25).abs() < 1e-12);
        assert!((l.droppers[6].x - 54.375).abs() < 1e-12);
        assert!(l.x.windows(2).all(|w| w[1] > w[0] && w[1] - w[0] <= 0.25 + 1e-12));
        assert_eq!(*l.x.last().unwrap(), 600.0);
        for site in &l.droppers {
            assert_eq!(l.x[site.station], site.x);
        }
    }
}
