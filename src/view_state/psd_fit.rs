//! The PSD view's state as a plain struct: the spectrum of a signal (Yule-Walker with Welch beside it), the
//! band settings the user edits, and the fits they give. A bad edit names the offending value and keeps the
//! previous settings and fits.

use serde::Serialize;

use crate::signal::fit::{fit_bands, BandFit, FitError, FitScale, FitSettings};
use crate::signal::powerlaw::PowerLawPsd;
use crate::signal::psd::{ar_model, welch, ArSettings, FrequencyGrid, PsdError, Spectrum};

/// Spectra of one signal, as `cwi psd` computes them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spectra {
    /// The AR estimate the fit uses (Burg of order 100 by default, as `cwi psd`).
    pub ar: Spectrum,
    pub ar_settings: ArSettings,
    pub welch: Spectrum,
    pub samples: usize,
    pub dx_m: f64,
}

/// Why the PSD view has no spectrum or fit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpectraError {
    #[error("PSD: {0}")]
    Psd(#[from] PsdError),
    #[error("band fit: {0}")]
    Fit(#[from] FitError),
}

/// The AR spectrum on MATLAB's default grid and Welch with 1024-sample segments (or the whole signal).
pub fn spectra(signal: &[f64], dx_m: f64, ar_settings: &ArSettings) -> Result<Spectra, SpectraError> {
    let (model, _) = ar_model(signal, dx_m, ar_settings)?;
    let ar = model.spectrum_on(&FrequencyGrid::default(), signal.len());
    let welch = welch(signal, dx_m, 1024.min(signal.len()))?;
    Ok(Spectra { ar, ar_settings: *ar_settings, welch, samples: signal.len(), dx_m })
}

/// What the user set, and what it gives.
#[derive(Debug, Clone, PartialEq)]
pub struct FitState {
    pub settings: FitSettings,
    pub fits: Vec<BandFit>,
    /// The last edit's error, if it was refused.
    pub error: Option<String>,
}

impl FitState {
    /// The paper's bands on the log-log scale, fitted from the frequency the record holds ten cycles of, with the
    /// bounds `cwi psd` gives by default (the record's information about each band added to the fit's own):
    /// [`FitSettings::for_record`].
    pub fn new(spectra: &Spectra) -> Result<Self, SpectraError> {
        let settings = FitSettings::for_record(spectra.samples, spectra.dx_m);
        let spectrum = &spectra.ar;
        let fits = fit_bands(spectrum, &settings)?;
        Ok(FitState { settings, fits, error: None })
    }

    /// Settings as saved in a project; refused like an edit if they do not fit this spectrum.
    pub fn restore(&mut self, spectrum: &Spectrum, settings: FitSettings) {
        self.apply(spectrum, settings);
    }

    fn apply(&mut self, spectrum: &Spectrum, settings: FitSettings) {
        match fit_bands(spectrum, &settings) {
            Ok(fits) => {
                self.settings = settings;
                self.fits = fits;
                self.error = None;
            }
            Err(e) => self.error = Some(e.to_string()),
        }
    }

    /// Band edges as typed: numbers in 1/m separated by commas or spaces, increasing.
    pub fn set_edges_text(&mut self, spectrum: &Spectrum, text: &str) {
        match parse_edges(text) {
            Ok(edges) => self.set_edges(spectrum, edges),
            Err(e) => self.error = Some(e),
        }
    }

    pub fn set_edges(&mut self, spectrum: &Spectrum, edges: Vec<f64>) {
        let settings = FitSettings { edges, ..self.settings.clone() };
        self.apply(spectrum, settings);
    }

    /// Moves edge `i` to `f` (a drag on the plot), keeping the edges in order.
    pub fn move_edge(&mut self, spectrum: &Spectrum, i: usize, f: f64) {
        let mut edges = self.settings.edges.clone();
        if i >= edges.len() {
            return;
        }
        let lo = if i == 0 { 0.0 } else { edges[i - 1] };
        let hi = edges.get(i + 1).copied().unwrap_or(f64::INFINITY);
        if !(f > lo && f < hi) {
            self.error = Some(format!("band edge {} cannot pass its neighbours ({lo} to {hi} 1/m)", i + 1));
            return;
        }
        edges[i] = f;
        self.set_edges(spectrum, edges);
    }

    pub fn set_scale(&mut self, spectrum: &Spectrum, scale: FitScale) {
        let settings = FitSettings {
            scale,
            continuous: self.settings.continuous && scale == FitScale::LogLog,
            ..self.settings.clone()
        };
        self.apply(spectrum, settings);
    }

    pub fn set_continuous(&mut self, spectrum: &Spectrum, continuous: bool) {
        let settings = FitSettings { continuous, ..self.settings.clone() };
        self.apply(spectrum, settings);
    }

    /// The fitted PSD in the form `cwi generate --psd FILE.json` reads.
    pub fn power_law(&self) -> PowerLawPsd {
        crate::signal::fit_uncertainty::psd_of(&self.fits)
    }

    /// The coefficient table as CSV (MATLAB's names).
    pub fn table_csv(&self) -> String {
        let mut s = String::from("f_lo,f_hi,a,b,a_lower,a_upper,b_lower,b_upper,sse,rsquare,adjrsquare,rmse,dfe\n");
        for b in &self.fits {
            s += &format!(
                "{},{},{:e},{},{:e},{:e},{},{},{:e},{},{},{:e},{}\n",
                b.f_lo,
                b.f_hi,
                b.a,
                b.b,
                b.a_bounds.0,
                b.a_bounds.1,
                b.b_bounds.0,
                b.b_bounds.1,
                b.sse,
                b.rsquare,
                b.adjrsquare,
                b.rmse,
                b.dfe
            );
        }
        s
    }
}

/// Band edges from text, or a message naming the value that is not one.
pub fn parse_edges(text: &str) -> Result<Vec<f64>, String> {
    let mut edges = Vec::new();
    for piece in text.split(|c: char| c == ',' || c.is_whitespace()).filter(|p| !p.is_empty()) {
        let f: f64 = piece
            .parse()
            .map_err(|_| format!("band edges: '{piece}' is not a number (expected frequencies in 1/m)"))?;
        if !(f.is_finite() && f > 0.0) {
            return Err(format!("band edges: {piece} is not a positive frequency (1/m)"));
        }
        if let Some(&last) = edges.last() {
            if f <= last {
                return Err(format!("band edges: {piece} does not follow {last} (edges must increase)"));
            }
        }
        edges.push(f);
    }
    Ok(edges)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::workload::table1_history;

    fn spectrum() -> Spectra {
        spectra(&table1_history(8000).unwrap(), 0.25, &ArSettings::default()).unwrap()
    }

    #[test]
    fn editing_edges_refits_and_a_bad_edit_keeps_the_previous_fit() {
        let s = spectrum();
        let mut state = FitState::new(&s).unwrap();
        assert_eq!(state.fits.len(), 3);
        let before = state.fits.clone();
        state.set_edges_text(&s.ar, "0.05, 0.1");
        assert_eq!(state.settings.edges, vec![0.05, 0.1]);
        assert_ne!(state.fits[0].b, before[0].b);
        assert_eq!(state.fits, fit_bands(&s.ar, &state.settings).unwrap());
        let good = state.clone();
        for bad in ["0.05, abc", "0.1, 0.05", "-1", "0.05 0.05"] {
            state.set_edges_text(&s.ar, bad);
            assert!(state.error.is_some(), "{bad}");
            assert_eq!((&state.settings, &state.fits), (&good.settings, &good.fits), "{bad}");
        }
        assert!(state.error.as_deref().unwrap().contains("0.05"));
        state.move_edge(&s.ar, 0, 0.2);
        assert!(state.error.as_deref().unwrap().contains("neighbours"));
        state.move_edge(&s.ar, 0, 0.045);
        assert_eq!((state.settings.edges.clone(), state.error.clone()), (vec![0.045, 0.1], None));
    }

    #[test]
    fn the_scale_switch_refits_and_the_exports_carry_the_fit() {
        let s = spectrum();
        let mut state = FitState::new(&s).unwrap();
        state.set_scale(&s.ar, FitScale::Linear);
        assert_eq!(state.fits, fit_bands(&s.ar, &state.settings).unwrap());
        let psd: PowerLawPsd = serde_json::from_str(&serde_json::to_string(&state.power_law()).unwrap()).unwrap();
        assert_eq!(psd.bands.len(), 3);
        assert_eq!(psd.bands[1].b, state.fits[1].b);
        let csv = state.table_csv();
        assert_eq!(csv.lines().count(), 4);
        assert!(csv.starts_with("f_lo,f_hi,a,b,"));
    }
}
