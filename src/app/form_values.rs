//! The views' form inputs, kept for the page's life (leaving a view or clicking its tab again keeps what was
//! typed) and across reloads, in local storage beside the project. Each field is the text as typed; it is
//! parsed when a run starts ([`crate::view_state::fields`]), so a value that does not parse is kept as typed and refused
//! with its error then.

use leptos::prelude::*;
use serde::{Deserialize, Serialize};

use super::irregularity::Source;
use crate::view_state::import_overrides::ImportOverrides;

const KEY: &str = "cwi-lab-forms";

/// Declares the saved struct [`FormValues`] (with its defaults) and [`Forms`] (one signal a field) from one
/// list, so that a field is named once.
macro_rules! form_fields {
    ($($(#[$doc:meta])* $name:ident: $ty:ty = $default:expr,)*) => {
        /// The inputs of the Data view's overrides and of the EEMD, Samples, Catenary, Dynamics, Campaign and
        /// Residual views. An irregularity of `None` is the default: the corrected model's PSD once one is
        /// taken, else the PSD view's fit once there is one, else the view's own.
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        #[serde(default)]
        pub struct FormValues {
            $($(#[$doc])* pub $name: $ty,)*
        }

        impl Default for FormValues {
            fn default() -> Self {
                FormValues { $($name: $default.into(),)* }
            }
        }

        /// [`FormValues`] as one signal a field, shared by every view (`Shared::forms`).
        #[derive(Clone, Copy)]
        pub struct Forms {
            $(pub $name: RwSignal<$ty>,)*
        }

        impl Forms {
            pub fn new(v: FormValues) -> Self {
                Forms { $($name: RwSignal::new(v.$name),)* }
            }

            /// Every field's value (tracked: an effect reading this runs again when any field changes).
            pub fn values(&self) -> FormValues {
                FormValues { $($name: self.$name.get(),)* }
            }
        }
    };
}

// The EN 50318 reference case in Samples, Catenary and Dynamics; the Campaign view opens on the paper's study
// (the fitted china350-song2020 with DSA380 at 300, 330, 350 and 370 km/h), with 20 samples a speed rather than
// the paper's 500 so that a first click answers within a minute or two; the Residual view on china350 (the
// paper's line) compared at 300 and 350 km/h with DSA380, as `cwi diagnose` does.
form_fields! {
    eemd_trials: String = "100",
    eemd_noise: String = "0.2",
    eemd_seed: String = "0",
    /// "fixed" (10 siftings) or "snumber" (S-number 4, at most 50).
    eemd_stop: String = "fixed",
    samples_source: Option<Source> = None,
    samples_count: String = "20",
    samples_length: String = "2000",
    samples_seed: String = "0",
    catenary_preset: String = "en50318",
    catenary_source: Option<Source> = None,
    catenary_seed: String = "0",
    dynamics_catenary: String = "en50318",
    dynamics_pantograph: String = "en50318",
    dynamics_speed: String = "300",
    dynamics_source: Option<Source> = None,
    dynamics_seed: String = "0",
    dynamics_uplift: String = "preset",
    campaign_catenary: String = "china350-song2020",
    campaign_pantograph: String = "dsa380",
    campaign_speeds: String = "300, 330, 350, 370",
    campaign_samples: String = "20",
    campaign_seed: String = "0",
    campaign_source: Option<Source> = None,
    /// How the samples' static state is found: an [`crate::dynamics::IrregularityMode`]'s name.
    campaign_mode: String = "tcud",
    /// The trailing pantograph's distance behind the leading one, m, and its preset (or "as leading").
    trailing_spacing: String = "200",
    trailing_pantograph: String = "as leading",
    /// The declared design: a preset's name, or [`super::presets::DESIGN_FILE`] for the design file read.
    residual_catenary: String = "china350",
    residual_pantograph: String = "dsa380",
    residual_speeds: String = "300, 350",
    /// Whether the contact force is compared (the slowest part: two runs a speed).
    residual_force: bool = true,
    /// The Data view's "Override what was detected" (back to "auto" when another file is read: it is read
    /// with the defaults).
    import_overrides: ImportOverrides = ImportOverrides::default(),
}

impl Forms {
    /// The last visit's inputs, or the defaults (a copy that does not parse is dropped with a console note).
    pub fn load() -> Self {
        let saved = storage().and_then(|s| s.get_item(KEY).ok().flatten());
        let values = match saved.map(|text| serde_json::from_str::<FormValues>(&text)) {
            Some(Ok(v)) => v,
            Some(Err(e)) => {
                web_sys::console::warn_1(&format!("the saved form inputs: {e}; the defaults instead").into());
                FormValues::default()
            }
            None => FormValues::default(),
        };
        Forms::new(values)
    }

    /// Keeps every field for the next visit whenever one changes (a few hundred bytes: always fits).
    pub fn keep(self) {
        Effect::new(move |_| {
            let values = self.values();
            if let (Some(s), Ok(text)) = (storage(), serde_json::to_string(&values)) {
                if s.set_item(KEY, &text).is_err() {
                    web_sys::console::warn_1(&"the form inputs could not be kept in local storage".into());
                }
            }
        });
    }
}

fn storage() -> Option<web_sys::Storage> {
    web_sys::window().and_then(|w| w.local_storage().ok().flatten())
}
