//! The chainage interval a long-record plot shows: zoomed about the point under the mouse, panned by a drag,
//! always inside the data's extent and never narrower than a few samples.

/// What a plot shows of data covering `extent` (m): `shown` (m), with `min_width` (m) the narrowest view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viewport {
    pub extent: (f64, f64),
    pub shown: (f64, f64),
    pub min_width: f64,
}

impl Viewport {
    /// All of `extent`; views narrower than `min_width` (m) are widened to it.
    pub fn whole(extent: (f64, f64), min_width: f64) -> Self {
        let min_width = min_width.min(extent.1 - extent.0).max(0.0);
        Viewport { extent, shown: extent, min_width }
    }

    /// `[from, to]` m, clipped to the extent and widened about its centre to at least `min_width`.
    pub fn showing(self, from: f64, to: f64) -> Self {
        let (lo, hi) = if from <= to { (from, to) } else { (to, from) };
        let (lo, hi) = (lo.max(self.extent.0), hi.min(self.extent.1));
        let full = self.extent.1 - self.extent.0;
        let width = (hi - lo).clamp(self.min_width, full);
        let centre = 0.5 * (lo + hi);
        self.placed(centre - 0.5 * width, width)
    }

    /// Zoomed by `factor` (below 1 zooms in) about chainage `at`, which stays where it is on the screen.
    pub fn zoomed(self, at: f64, factor: f64) -> Self {
        let (a, b) = self.shown;
        let full = self.extent.1 - self.extent.0;
        let width = ((b - a) * factor).clamp(self.min_width, full);
        let u = if b > a { ((at - a) / (b - a)).clamp(0.0, 1.0) } else { 0.5 };
        self.placed(at - u * width, width)
    }

    /// Moved by `by` m (positive: towards larger chainage), stopping at the extent's ends.
    pub fn panned(self, by: f64) -> Self {
        let (a, b) = self.shown;
        self.placed(a + by, b - a)
    }

    pub fn is_whole(&self) -> bool {
        self.shown == self.extent
    }

    /// `width` m starting at `start`, shifted back inside the extent.
    fn placed(self, start: f64, width: f64) -> Self {
        let start = start.clamp(self.extent.0, (self.extent.1 - width).max(self.extent.0));
        let end = if start + width >= self.extent.1 { self.extent.1 } else { start + width };
        Viewport { shown: (start, end), ..self }
    }
}

#[cfg(test)]
mod tests {
    use super::Viewport;

    fn close(a: (f64, f64), b: (f64, f64)) -> bool {
        (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9
    }

    #[test]
    fn zooming_keeps_the_point_under_the_mouse_in_place() {
        let v = Viewport::whole((0.0, 1000.0), 5.0).zoomed(250.0, 0.5);
        assert!(close(v.shown, (125.0, 625.0)), "{:?}", v.shown);
        // 250 m stays a quarter of the way across.
        let u = (250.0 - v.shown.0) / (v.shown.1 - v.shown.0);
        assert!((u - 0.25).abs() < 1e-12);
        // Zooming out again by the inverse factor comes back to the whole extent.
        assert!(v.zoomed(250.0, 2.0).is_whole());
    }

    #[test]
    fn the_view_stays_inside_the_extent_and_no_narrower_than_its_minimum() {
        let v = Viewport::whole((100.0, 1100.0), 5.0);
        assert!(close(v.zoomed(100.0, 1e-6).shown, (100.0, 105.0)));
        assert!(v.zoomed(600.0, 50.0).is_whole());
        let local = v.showing(500.0, 570.0);
        assert!(close(local.panned(1e6).shown, (1030.0, 1100.0)));
        assert!(close(local.panned(-1e6).shown, (100.0, 170.0)));
        assert!(close(local.panned(10.0).shown, (510.0, 580.0)));
        // Typed limits in either order, clipped; a too-narrow interval widens about its centre.
        assert!(close(v.showing(900.0, 50.0).shown, (100.0, 900.0)));
        assert!(close(v.showing(400.0, 401.0).shown, (398.0, 403.0)));
        // A record shorter than the minimum width shows whole.
        assert!(Viewport::whole((0.0, 2.0), 5.0).zoomed(1.0, 0.1).is_whole());
    }
}
