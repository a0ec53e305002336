//! Zoom, pan and hover for a plot against chainage: the wheel zooms about the point under the mouse, a drag
//! pans, a double click shows everything, and typed limits set the window. The plot's view draws from
//! `window` and reports where it put its axis in `axis`; the chainage under the mouse is in `hover`.

use leptos::prelude::*;
use web_sys::{HtmlCanvasElement, MouseEvent, WheelEvent};

use super::plot::LinearAxis;
use crate::view_state::viewport::Viewport;

/// Narrowest window, m: about a dropper interval.
const MIN_WIDTH_M: f64 = 5.0;

#[derive(Clone, Copy)]
pub struct ChainageZoom {
    /// Chainage shown, m (`None`: all of it).
    pub window: RwSignal<Option<(f64, f64)>>,
    /// Where the last drawing put its x axis.
    pub axis: RwSignal<Option<LinearAxis>>,
    /// Chainage under the mouse, m.
    pub hover: RwSignal<Option<f64>>,
    /// Mouse x (canvas pixels) and view when a drag began.
    drag: StoredValue<Option<(f64, Viewport)>>,
}

impl ChainageZoom {
    pub fn new() -> Self {
        ChainageZoom {
            window: RwSignal::new(None),
            axis: RwSignal::new(None),
            hover: RwSignal::new(None),
            drag: StoredValue::new(None),
        }
    }

    fn viewport(&self) -> Option<Viewport> {
        self.axis.get_untracked().map(|a| Viewport { shown: a.x, ..Viewport::whole(a.extent, MIN_WIDTH_M) })
    }

    fn show(&self, v: Viewport) {
        self.window.set((!v.is_whole()).then_some(v.shown));
    }

    /// Shows `[from, to]` m (clipped to the data), or everything.
    pub fn set(&self, range: Option<(f64, f64)>) {
        match (range, self.viewport()) {
            (Some((a, b)), Some(v)) => self.show(v.showing(a, b)),
            (Some(r), None) => self.window.set(Some(r)),
            (None, _) => self.window.set(None),
        }
    }

    pub fn on_wheel(&self, ev: WheelEvent, canvas: &HtmlCanvasElement) {
        let (Some(v), Some(a)) = (self.viewport(), self.axis.get_untracked()) else { return };
        ev.prevent_default();
        let Some(at) = a.chainage(canvas_x(&ev, canvas)) else { return };
        // One wheel notch (100 px of scroll) zooms by about 1.16.
        let step = match ev.delta_mode() {
            WheelEvent::DOM_DELTA_LINE => ev.delta_y() * 33.0,
            WheelEvent::DOM_DELTA_PAGE => ev.delta_y() * 800.0,
            _ => ev.delta_y(),
        };
        self.show(v.zoomed(at, (step * 0.0015).exp()));
    }

    pub fn on_mousedown(&self, ev: &MouseEvent, canvas: &HtmlCanvasElement) {
        if ev.button() == 0 {
            self.drag.set_value(self.viewport().map(|v| (canvas_x(ev, canvas), v)));
        }
    }

    pub fn on_mousemove(&self, ev: &MouseEvent, canvas: &HtmlCanvasElement) {
        let Some(a) = self.axis.get_untracked() else { return };
        let x = canvas_x(ev, canvas);
        if let Some((x0, v)) = self.drag.get_value() {
            if ev.buttons() & 1 == 0 {
                self.drag.set_value(None);
            } else {
                let metres_per_px = (a.x.1 - a.x.0) / (a.px.1 - a.px.0).max(1) as f64;
                self.show(v.panned(-(x - x0) * metres_per_px));
            }
        }
        self.hover.set(a.chainage(x));
    }

    pub fn on_mouseup(&self) {
        self.drag.set_value(None);
    }

    pub fn on_mouseleave(&self) {
        self.drag.set_value(None);
        self.hover.set(None);
    }
}

impl ChainageZoom {
    /// Draws on `canvas` now and whenever the window, the page layout or whatever `draw` reads changes;
    /// `draw` gets the window and returns `None` when there is nothing to draw.
    pub fn draw_with(
        &self,
        layout: RwSignal<u32>,
        canvas: NodeRef<leptos::html::Canvas>,
        draw: impl Fn(&HtmlCanvasElement, Option<(f64, f64)>) -> Option<Result<LinearAxis, super::plot::PlotError>>
            + 'static,
    ) {
        let zoom = *self;
        Effect::new(move |_| {
            layout.track();
            let w = zoom.window.get();
            let Some(c) = canvas.get() else { return };
            zoom.drawn(draw(&c, w));
        });
    }

    /// Takes a drawing's outcome: its axis, or its error on the console.
    pub fn drawn(&self, outcome: Option<Result<LinearAxis, super::plot::PlotError>>) {
        match outcome {
            Some(Ok(a)) => self.axis.set(Some(a)),
            Some(Err(e)) => web_sys::console::error_1(&format!("plot: {e}").into()),
            None => {}
        }
    }
}

/// The event's x in the canvas's own pixels (it may be drawn scaled).
fn canvas_x(ev: &MouseEvent, canvas: &HtmlCanvasElement) -> f64 {
    ev.offset_x() as f64 * canvas.width() as f64 / canvas.client_width().max(1) as f64
}

/// A canvas that zooms, pans and reports the chainage under the mouse through `zoom`.
#[component]
pub fn ZoomCanvas(
    zoom: ChainageZoom,
    canvas: NodeRef<leptos::html::Canvas>,
    #[prop(into)] testid: String,
    width: u32,
    height: u32,
    #[prop(into)] hidden: Signal<bool>,
) -> impl IntoView {
    let with_canvas = move |f: &dyn Fn(&HtmlCanvasElement)| {
        if let Some(c) = canvas.get_untracked() {
            f(&c);
        }
    };
    view! {
        <canvas
            node_ref=canvas
            width=width
            height=height
            data-testid=testid
            class="zoomable"
            title="wheel: zoom about the mouse; drag: pan; double click: everything"
            class:hidden=move || hidden.get()
            on:wheel=move |ev: WheelEvent| with_canvas(&|c| zoom.on_wheel(ev.clone(), c))
            on:mousedown=move |ev: MouseEvent| with_canvas(&|c| zoom.on_mousedown(&ev, c))
            on:mousemove=move |ev: MouseEvent| with_canvas(&|c| zoom.on_mousemove(&ev, c))
            on:mouseup=move |_| zoom.on_mouseup()
            on:mouseleave=move |_| zoom.on_mouseleave()
            on:dblclick=move |_| zoom.set(None)
        ></canvas>
    }
}

/// "from (m)" and "to (m)" inputs showing and setting the window; empty both for everything.
#[component]
pub fn RangeInputs(zoom: ChainageZoom, #[prop(into)] testid: String) -> impl IntoView {
    let shown = move |end: usize| {
        zoom.window.get().map(|w| format!("{:.1}", if end == 0 { w.0 } else { w.1 })).unwrap_or_default()
    };
    let (error, set_error) = signal(None::<String>);
    let edit = move |end: usize, text: String| {
        let text = text.trim();
        if text.is_empty() {
            set_error.set(None);
            return zoom.set(None);
        }
        let Some(v) = text.parse::<f64>().ok().filter(|v| v.is_finite()) else {
            let which = if end == 0 { "from" } else { "to" };
            return set_error.set(Some(format!("{which}: '{text}' is not a chainage in m; the view is unchanged")));
        };
        set_error.set(None);
        let current = zoom.window.get_untracked().or_else(|| zoom.axis.get_untracked().map(|a| a.extent));
        // A start typed past the end (or an end before the start) moves the window, keeping its width.
        if let Some((a, b)) = current {
            zoom.set(Some(match end {
                0 if v >= b => (v, v + (b - a)),
                0 => (v, b),
                _ if v <= a => (v - (b - a), v),
                _ => (a, v),
            }));
        }
    };
    let (from_id, to_id, error_id) =
        (format!("{testid}-from"), format!("{testid}-to"), format!("{testid}-range-error"));
    view! {
        <label>"from (m) " <input type="text" size="8" data-testid=from_id prop:value=move || shown(0) on:change=move |ev| edit(0, event_target_value(&ev)) /></label>
        <label>"to (m) " <input type="text" size="8" data-testid=to_id prop:value=move || shown(1) on:change=move |ev| edit(1, event_target_value(&ev)) /></label>
        {move || error.get().map(|e| view! { <span class="error" role="alert" data-testid=error_id.clone()>{e}</span> })}
    }
}
