//! The views' form inputs, kept for the page's life (leaving a view or clicking its tab again keeps what was
//! typed) and across reloads, in local storage beside the project. Each field is the text as typed; it is
//! parsed when a run starts ([`crate::forms`]), so a value that does not parse is kept as typed and refused
//! with its error then.

use leptos::prelude::*;
use serde::{Deserialize, Serialize};

use super::irregularity::Source;

const KEY: &str = "cwi-lab-forms";

/// The inputs of the Samples, Catenary, Dynamics and Campaign views. An irregularity of `None` is the default:
/// the PSD view's fit once there is one, else the view's own.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FormValues {
    pub samples_source: Option<Source>,
    pub samples_count: String,
    pub samples_length: String,
    pub samples_seed: String,
    pub catenary_preset: String,
    pub catenary_source: Option<Source>,
    pub catenary_seed: String,
    pub dynamics_catenary: String,
    pub dynamics_pantograph: String,
    pub dynamics_speed: String,
    pub dynamics_source: Option<Source>,
    pub dynamics_seed: String,
    pub dynamics_uplift: String,
    pub campaign_catenary: String,
    pub campaign_pantograph: String,
    pub campaign_speeds: String,
    pub campaign_samples: String,
    pub campaign_seed: String,
    pub campaign_source: Option<Source>,
}

impl Default for FormValues {
    /// The EN 50318 reference case in Samples, Catenary and Dynamics; the Campaign view opens on the paper's
    /// study (the fitted china350-song2020 with DSA380 at 300, 330, 350 and 370 km/h), with 20 samples a speed
    /// rather than the paper's 500 so that a first click answers within a minute or two.
    fn default() -> Self {
        let text = |s: &str| s.to_owned();
        FormValues {
            samples_source: None,
            samples_count: text("20"),
            samples_length: text("2000"),
            samples_seed: text("0"),
            catenary_preset: text("en50318"),
            catenary_source: None,
            catenary_seed: text("0"),
            dynamics_catenary: text("en50318"),
            dynamics_pantograph: text("en50318"),
            dynamics_speed: text("300"),
            dynamics_source: None,
            dynamics_seed: text("0"),
            dynamics_uplift: text("preset"),
            campaign_catenary: text("china350-song2020"),
            campaign_pantograph: text("dsa380"),
            campaign_speeds: text("300, 330, 350, 370"),
            campaign_samples: text("20"),
            campaign_seed: text("0"),
            campaign_source: None,
        }
    }
}

/// [`FormValues`] as one signal a field, shared by every view (`Shared::forms`).
#[derive(Clone, Copy)]
pub struct Forms {
    pub samples_source: RwSignal<Option<Source>>,
    pub samples_count: RwSignal<String>,
    pub samples_length: RwSignal<String>,
    pub samples_seed: RwSignal<String>,
    pub catenary_preset: RwSignal<String>,
    pub catenary_source: RwSignal<Option<Source>>,
    pub catenary_seed: RwSignal<String>,
    pub dynamics_catenary: RwSignal<String>,
    pub dynamics_pantograph: RwSignal<String>,
    pub dynamics_speed: RwSignal<String>,
    pub dynamics_source: RwSignal<Option<Source>>,
    pub dynamics_seed: RwSignal<String>,
    pub dynamics_uplift: RwSignal<String>,
    pub campaign_catenary: RwSignal<String>,
    pub campaign_pantograph: RwSignal<String>,
    pub campaign_speeds: RwSignal<String>,
    pub campaign_samples: RwSignal<String>,
    pub campaign_seed: RwSignal<String>,
    pub campaign_source: RwSignal<Option<Source>>,
}

impl Forms {
    pub fn new(v: FormValues) -> Self {
        Forms {
            samples_source: RwSignal::new(v.samples_source),
            samples_count: RwSignal::new(v.samples_count),
            samples_length: RwSignal::new(v.samples_length),
            samples_seed: RwSignal::new(v.samples_seed),
            catenary_preset: RwSignal::new(v.catenary_preset),
            catenary_source: RwSignal::new(v.catenary_source),
            catenary_seed: RwSignal::new(v.catenary_seed),
            dynamics_catenary: RwSignal::new(v.dynamics_catenary),
            dynamics_pantograph: RwSignal::new(v.dynamics_pantograph),
            dynamics_speed: RwSignal::new(v.dynamics_speed),
            dynamics_source: RwSignal::new(v.dynamics_source),
            dynamics_seed: RwSignal::new(v.dynamics_seed),
            dynamics_uplift: RwSignal::new(v.dynamics_uplift),
            campaign_catenary: RwSignal::new(v.campaign_catenary),
            campaign_pantograph: RwSignal::new(v.campaign_pantograph),
            campaign_speeds: RwSignal::new(v.campaign_speeds),
            campaign_samples: RwSignal::new(v.campaign_samples),
            campaign_seed: RwSignal::new(v.campaign_seed),
            campaign_source: RwSignal::new(v.campaign_source),
        }
    }

    /// Every field's value (tracked: an effect reading this runs again when any field changes).
    pub fn values(&self) -> FormValues {
        FormValues {
            samples_source: self.samples_source.get(),
            samples_count: self.samples_count.get(),
            samples_length: self.samples_length.get(),
            samples_seed: self.samples_seed.get(),
            catenary_preset: self.catenary_preset.get(),
            catenary_source: self.catenary_source.get(),
            catenary_seed: self.catenary_seed.get(),
            dynamics_catenary: self.dynamics_catenary.get(),
            dynamics_pantograph: self.dynamics_pantograph.get(),
            dynamics_speed: self.dynamics_speed.get(),
            dynamics_source: self.dynamics_source.get(),
            dynamics_seed: self.dynamics_seed.get(),
            dynamics_uplift: self.dynamics_uplift.get(),
            campaign_catenary: self.campaign_catenary.get(),
            campaign_pantograph: self.campaign_pantograph.get(),
            campaign_speeds: self.campaign_speeds.get(),
            campaign_samples: self.campaign_samples.get(),
            campaign_seed: self.campaign_seed.get(),
            campaign_source: self.campaign_source.get(),
        }
    }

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
