//! The dashboard's view state, apart from the engine and from the Leptos components: plain structs with their
//! rules (a failed load keeps the previous record, a superseded job's reply is dropped), built and tested
//! natively. One file a view or concern: [`session`] (what is loaded and every stage's last result),
//! [`psd_fit`] (the PSD & fit view's bands and fits), [`samples`] (the Samples view's summary of a sample set),
//! [`stages`] (the pipeline's stages as the navigation shows them), [`viewport`] (the chainage a plot shows),
//! [`plot_data`] (long series reduced to what a plot draws), [`fields`] (what is typed into a form, parsed),
//! [`kept`] (the views' last results as a project keeps them), [`listing`] (long lists in a sentence),
//! [`import_overrides`] (the Data view's overrides of what the importer detected).

pub mod fields;
pub mod import_overrides;
pub mod kept;
pub mod listing;
pub mod plot_data;
pub mod psd_fit;
pub mod samples;
pub mod session;
pub mod stages;
pub mod viewport;
