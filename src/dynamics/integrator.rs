//! The time stepper: average-acceleration Newmark on the linear catenary with one factorisation of the
//! effective matrix, and the nonlinearities (slack droppers, penalty contact with loss of contact) as a few
//! corrective forces found each step from precomputed influence columns.
//!
//! Per step:
//! 1. Predictor: `u* = K_eff^-1 M (p + (alpha - beta c_M / s) q) + (beta / s) q` with `p = a0 u + a2 v + a3 a`,
//!    `q = a1 u + a4 v + a5 a`, `s = 1 + a1 beta`, `c_M = a0 + a1 alpha`. This is the Newmark right-hand side
//!    `M p + C q` with `C = alpha M + beta K` rewritten through `K = (K_eff - c_M M) / s`, so that a step costs
//!    one banded forward/back substitution, one banded `M` product (none for a lumped mass) and O(n) vector
//!    work: no `K` product.
//! 2. Corrections: the end-of-step displacement is `u* + f_c h - sum_d r_d g_d`, with `h = K_eff^-1 N^T` (contact
//!    force `f_c` through the Hermite shape functions `N` at the pantograph's position; computed by a local solve,
//!    as `K_eff^-1` decays geometrically away from the load: about 55 of 641 stations are kept at 1 ms and 1 m elements) and `g_d = K_eff^-1 b_d` (`b_d`: +1 on the dropper's messenger, -1 on
//!    its contact-wire deflection; precomputed). `r_d >= 0` is the force that cancels a slack dropper's
//!    compression in the linear model: its spring and its share of the `beta K` damper (true force
//!    `max(0, preload + k delta + beta k delta')`: a slack dropper neither pulls nor damps), `f_c = k_c max(0, gap)`. The
//!    few unknowns are solved exactly by an active-set iteration on a small dense system.
//! 3. Newmark update of velocity and acceleration, with the predictor's `(beta / s) q` added here rather than in
//!    step 1 (the corrections read it where they need it): one pass over the state, the same coefficients for
//!    every row and lane ([`StateUpdate`]), so it runs as one flat vector loop.
//!
//! On x86-64 with AVX2 the step is compiled a second time for 256-bit vectors and chosen at run time: the same
//! operations in the same order (no fused multiply-add), so the same results to the bit as the portable build.
//!
//! Two savings on top, neither of which changes what a run computes beyond rounding:
//! - **The wave front.** Ahead of the waves the pantograph has sent out the line is at rest. Each lane keeps the
//!   unknown from which its state is zero, and every pass stops there: the forward substitution ends at the
//!   first five rows past it that are all below `1e-17` of the right-hand side's largest entry
//!   ([`BandLdlt::solve_lanes_truncated`]), so the front keeps the tension waves' pace, not the implicit
//!   scheme's infinite one, about 60-90 m ahead of them (the start's impulse sends bending precursors shorter
//!   than an element ahead, at a rounding-level amplitude). On china350-song2020 at 300 km/h the front reaches
//!   the far anchor after about 8.5 s of the run's 12.6 s.
//! - **Lanes.** [`Lanes`] steps `L` catenaries with the same linear model (the ideal one and its irregular
//!   samples, [`CatenaryModel::with_dynamics_of`]) at one speed together: one factorisation, one contact column
//!   and one set of dropper columns serve them all, and the substitutions run the lanes' independent chains side
//!   by side where one run waits on its newest unknown. Each lane does exactly the arithmetic of a run of its
//!   own, its front included, so its results are the same to the bit whatever the other lanes hold
//!   (`run_stats_together` is tested against single runs).

use super::model::{cw_w, mw_w, CatenaryModel, ContactPoint, DOFS_PER_STATION};
use super::newmark::{DenseNewmark, Newmark};
use super::pantograph::Pantograph;
use super::DynamicsError;
use crate::catenary::Rayleigh;
use crate::linalg::{BandLdlt, WindowedColumn};

/// What loads the catenary.
#[derive(Debug, Clone, Copy)]
pub enum Load<'a> {
    /// A pantograph with a constant uplift (N), in contact through a penalty spring (N/m). The uplift is applied
    /// at the head: for a linear chain a constant force's point of application only sets the frame's static
    /// pre-load, and the motion about the static state (where every run starts) is the same wherever it acts.
    Pantograph { pantograph: &'a Pantograph, uplift: f64, contact_stiffness: f64 },
    /// A constant upward force (N) moving with the speed (closed-form checks).
    ConstantForce(f64),
}

/// Entries below this fraction of a column's peak are dropped from the influence columns: below rounding.
const COLUMN_TOLERANCE: f64 = 1e-17;
const MAX_ACTIVE_SET_ITERATIONS: usize = 50;

struct PantographPart {
    dense: DenseNewmark,
    uplift: f64,
    contact_stiffness: f64,
    /// Head height at rest (pressing with `uplift` on the static wire at the start), m.
    head_z0: f64,
    /// Head displacement per unit contact force within a step, m/N.
    flexibility: f64,
    forces: Vec<f64>,
}

/// One lane's own part: its pantograph, its contact and dropper states, and what its last step found.
struct Lane {
    pantograph: Option<PantographPart>,
    constant_force: f64,
    slack: Vec<bool>,
    in_contact: bool,
    point: ContactPoint,
    contact_force: f64,
    corrections: Vec<(usize, f64)>,
    max_iterations: usize,
    /// Why the lane stopped (its later steps are not computed).
    failed: Option<DynamicsError>,
    // Small dense system, reused.
    unknowns: Vec<usize>,
    matrix: Vec<f64>,
    vector: Vec<f64>,
    delta_pred: Vec<f64>,
}

/// `L` catenaries with the same linear model about their own static states ([`CatenaryModel::same_dynamics`]:
/// the ideal catenary and its irregular samples), each under its own pantograph, at one speed, stepped together:
/// one factorisation, one contact column and one set of dropper columns serve every lane, and the banded
/// substitution runs the lanes' independent chains side by side. Each lane goes through exactly the arithmetic
/// of a run of its own, so its results do not depend on the other lanes to the bit. See the module docs for a
/// step.
pub struct Lanes<'m, const L: usize> {
    /// The shared matrices (lane 0's model).
    model: &'m CatenaryModel,
    /// Each lane's model, for its static state: contact-wire heights, sag and dropper forces.
    statics: [&'m CatenaryModel; L],
    nm: Newmark,
    factor: BandLdlt,
    update: StateUpdate,
    /// The state, two vectors a lane (see [`Lanes::step`]): `next` holds the displacement between steps (and
    /// the predictor within one), `work` the predictor's input `p + (alpha - beta c_M / s) q` and `q` the
    /// velocity-like `a1 u + a4 v + a5 a`; `p = a0 u + a2 v + a3 a` is `work - (alpha - beta c_M / s) q`.
    next: Vec<[f64; L]>,
    work: Vec<[f64; L]>,
    q: Vec<[f64; L]>,
    dropper_columns: Vec<WindowedColumn>,
    /// Each dropper's stiffness with its damper's share in a step, `k s`, N/m; `s = 1 + a1 beta`.
    dropper_stiffness: Vec<f64>,
    lanes: Vec<Lane>,
    /// Per lane, the row from which its state is zero (the line ahead of the waves at rest), never decreasing.
    front: [usize; L],
    speed: f64,
    x0: f64,
    time: f64,
    scratch: Vec<f64>,
    /// Whether the processor has AVX2 ([`Self::step`]).
    #[cfg(target_arch = "x86_64")]
    wide_vectors: bool,
    /// Droppers as two-sided linear springs (never slack): a sensitivity option, not the model.
    pub linear_droppers: bool,
}

impl<'m, const L: usize> Lanes<'m, L> {
    /// Every lane at rest in its static state at chainage `x0`, moving at `speed` (m/s), time step `dt` (s).
    /// The lanes' models must share their linear model ([`CatenaryModel::same_dynamics`]).
    pub fn new(
        models: [&'m CatenaryModel; L],
        load: Load,
        speed: f64,
        x0: f64,
        dt: f64,
    ) -> Result<Self, DynamicsError> {
        assert!(L > 0, "at least one lane");
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(crate::limits::TIME_STEP_S.out_of_range(dt).into());
        }
        let model = models[0];
        if let Some(lane) = (1..L).find(|&k| !models[k].same_dynamics(model)) {
            return Err(DynamicsError::LanesDiffer { lane });
        }
        let nm = Newmark::average_acceleration(dt);
        let Rayleigh { alpha, beta } = model.damping;
        let s = 1.0 + nm.a1 * beta;
        let c_m = nm.a0 + nm.a1 * alpha;
        let keff = model.stiffness.scaled_plus_diagonal(s, &vec![0.0; model.unknowns()]).plus_scaled(c_m, &model.mass);
        let factor = keff.factor().map_err(DynamicsError::NotPositiveDefinite)?;
        let mut scratch = Vec::new();
        let dropper_columns = model
            .droppers
            .iter()
            .map(|d| factor.solve_local(cw_w(d.station), &[-1.0, 0.0, 1.0], COLUMN_TOLERANCE, &mut scratch))
            .collect();
        let n = model.unknowns();
        let mut lanes = Vec::with_capacity(L);
        for statics in models {
            let point = statics.contact_point(x0);
            let (pantograph, constant_force) = match load {
                Load::Pantograph { pantograph, uplift, contact_stiffness } => {
                    pantograph.validate().map_err(DynamicsError::Pantograph)?;
                    if contact_stiffness.is_nan() || contact_stiffness <= 0.0 {
                        return Err(crate::limits::CONTACT_STIFFNESS.out_of_range(contact_stiffness).into());
                    }
                    let (m, c, k) = pantograph.matrices();
                    let np = pantograph.stages.len();
                    let dense = DenseNewmark::new(m, c, &k, np, nm).ok_or(DynamicsError::SingularPantograph)?;
                    let flexibility = dense.flexibility(0, 0);
                    let part = PantographPart {
                        dense,
                        uplift,
                        contact_stiffness,
                        head_z0: point.static_z + uplift / contact_stiffness,
                        flexibility,
                        forces: vec![0.0; np],
                    };
                    (Some(part), 0.0)
                }
                Load::ConstantForce(f) => (None, f),
            };
            lanes.push(Lane {
                in_contact: pantograph.is_some(),
                pantograph,
                constant_force,
                slack: vec![false; model.droppers.len()],
                point,
                contact_force: 0.0,
                corrections: Vec::new(),
                max_iterations: 0,
                failed: None,
                unknowns: Vec::new(),
                matrix: Vec::new(),
                vector: Vec::new(),
                delta_pred: vec![0.0; model.droppers.len()],
            });
        }
        Ok(Lanes {
            model,
            statics: models,
            nm,
            factor,
            update: StateUpdate::new(nm, alpha - beta * c_m / s, beta / s),
            next: vec![[0.0; L]; n],
            work: vec![[0.0; L]; n],
            q: vec![[0.0; L]; n],
            dropper_columns,
            dropper_stiffness: model.droppers.iter().map(|d| d.stiffness * s).collect(),
            lanes,
            front: [0; L],
            speed,
            x0,
            time: 0.0,
            scratch,
            #[cfg(target_arch = "x86_64")]
            wide_vectors: std::arch::is_x86_feature_detected!("avx2"),
            linear_droppers: false,
        })
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    /// Pantograph position, m.
    pub fn position(&self) -> f64 {
        self.x0 + self.speed * self.time
    }

    /// Lane `k`'s displacement of unknown `i` from its static state.
    pub fn displacement(&self, k: usize, i: usize) -> f64 {
        self.next[i][k]
    }

    /// Per lane, the unknown from which its state is zero: the line ahead of the waves, at rest to rounding.
    pub fn fronts(&self) -> [usize; L] {
        self.front
    }

    /// Lane `k`'s contact force in the last step, N.
    pub fn contact_force(&self, k: usize) -> f64 {
        self.lanes[k].contact_force
    }

    /// Lane `k`'s pantograph head displacement from its initial state, m (0 without a pantograph).
    pub fn head_displacement(&self, k: usize) -> f64 {
        self.lanes[k].pantograph.as_ref().map_or(0.0, |p| p.dense.y[0])
    }

    /// Lane `k`'s slack droppers after the last step.
    pub fn slack_count(&self, k: usize) -> usize {
        self.lanes[k].slack.iter().filter(|&&s| s).count()
    }

    /// Largest number of active-set passes a step of lane `k` needed.
    pub fn max_iterations(&self, k: usize) -> usize {
        self.lanes[k].max_iterations
    }

    /// Why lane `k` stopped, if it did.
    pub fn failure(&self, k: usize) -> Option<&DynamicsError> {
        self.lanes[k].failed.as_ref()
    }

    /// Advances every lane that has not failed by one time step.
    ///
    /// On a processor with AVX2 the step runs with 256-bit vectors (four lanes an instruction instead of two):
    /// the same operations in the same order, so the same results to the bit, in about a third less time.
    pub fn step(&mut self) {
        #[cfg(target_arch = "x86_64")]
        if self.wide_vectors {
            // SAFETY: `new` found AVX2 on this processor.
            return unsafe { self.step_avx2() };
        }
        self.step_any();
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn step_avx2(&mut self) {
        self.step_any();
    }

    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // One pass over several parallel vectors.
    fn step_any(&mut self) {
        let nm = self.nm;
        self.time += nm.dt;
        // 1. Predictor. `work` holds `p + (alpha - beta c_M / s) q` and `q` gives the extra `(beta / s) q`, both
        //    computed at the end of the previous step (zero at rest). Lane `k` is at rest from row `front[k]`
        //    on (ahead of the waves, to rounding); the product reaches one station further.
        let n = self.next.len();
        let reach = |f: usize| (f + 2 * DOFS_PER_STATION).min(n);
        let rows = reach(self.front.iter().copied().max().unwrap_or(0));
        let scale = if self.model.lumped {
            let mut peak = [0.0f64; L];
            for ((x, w), m) in self.next[..rows].iter_mut().zip(&self.work).zip(self.model.mass.diagonal()) {
                for k in 0..L {
                    x[k] = w[k] * m;
                }
                super::model::accumulate_peak(&mut peak, x);
            }
            peak
        } else {
            self.model.mass_product_lanes_into(&self.work, &mut self.next, rows)
        };
        // Each lane's front stays where the line ahead is at rest to rounding: its check starts a band short.
        let from = self.front.map(|f| f.saturating_sub(crate::dynamics::model::BANDWIDTH));
        let ends = self.factor.solve_lanes_truncated(&mut self.next, rows, from, COLUMN_TOLERANCE, scale);
        for (f, e) in self.front.iter_mut().zip(ends) {
            *f = (*f).max(e);
        }
        // `next` now holds `K_eff^-1 M work`; the predictor's extra `(beta / s) q` is added in the update pass
        // below, after the corrections, which read it where they need it (one pass over the vectors fewer).
        // 2. Corrections, lane by lane, with the contact column every lane shares.
        let x = self.position();
        let (first, run) = self.model.contact_point(x).load_run();
        let h = self.factor.solve_local(first, &run, COLUMN_TOLERANCE, &mut self.scratch);
        for k in 0..L {
            if self.lanes[k].failed.is_some() {
                continue;
            }
            self.lanes[k].point = self.statics[k].contact_point(x);
            self.lanes[k].corrections.clear();
            match self.solve_nonlinear(k, &h) {
                Ok(fc) => {
                    for (i, v) in (h.start..h.end()).zip(&h.values) {
                        self.next[i][k] += fc * v;
                    }
                    let mut front = self.front[k].max(h.end());
                    let lane = &mut self.lanes[k];
                    for &(d, r) in &lane.corrections {
                        let c = &self.dropper_columns[d];
                        for (i, v) in (c.start..c.end()).zip(&c.values) {
                            self.next[i][k] += -r * v;
                        }
                        front = front.max(c.end());
                    }
                    self.front[k] = front;
                    lane.contact_force = fc;
                }
                Err(e) => self.lanes[k].failed = Some(e),
            }
        }
        // 3. Newmark update, and the next step's predictor input ([`StateUpdate`]). The same coefficients serve
        //    every lane, so the pass runs over the lanes' entries as one flat vector, which the compiler
        //    vectorises (row by row it did not).
        let rows = self.front.iter().copied().max().unwrap_or(0);
        let update = self.update;
        let (next, work, q) = (
            self.next[..rows].as_flattened_mut(),
            self.work[..rows].as_flattened_mut(),
            self.q[..rows].as_flattened_mut(),
        );
        for ((u, w), q) in next.iter_mut().zip(work.iter_mut()).zip(q.iter_mut()) {
            (*u, *w, *q) = update.apply(*u, *w, *q);
        }
        for lane in self.lanes.iter_mut().filter(|l| l.failed.is_none()) {
            if let Some(p) = lane.pantograph.as_mut() {
                p.forces[0] = p.uplift - lane.contact_force;
                p.dense.finish(&p.forces);
            }
        }
    }

    /// Lane `k`'s contact force and slack droppers' corrections for this step (active set, exact per set).
    fn solve_nonlinear(&mut self, k: usize, h: &WindowedColumn) -> Result<f64, DynamicsError> {
        let model = self.model;
        let preloads = &self.statics[k].droppers;
        let (next, q, bs) = (&self.next, &self.q, self.update.bs);
        let columns = &self.dropper_columns;
        let time = self.time;
        let linear_droppers = self.linear_droppers;
        let lane = &mut self.lanes[k];
        let shape = lane.point.shape;
        let dofs = lane.point.dofs();
        let at_point = |c: &WindowedColumn| -> f64 { dofs.iter().zip(&shape).map(|(&i, s)| s * c.at(i)).sum() };
        let across = |c: &WindowedColumn, d: usize| -> f64 {
            let s = model.droppers[d].station;
            c.at(mw_w(s)) - c.at(cw_w(s))
        };
        // A dropper's force in the linear model is its spring and its share of the Rayleigh `beta K` damper:
        // `preload + k delta + beta k delta'` with `delta' = a1 delta - q_delta` (Newmark), that is
        // `preload + k s (delta - e_delta)`, `e = (beta / s) q`. A slack dropper carries neither, so
        // the active set works with the effective stiffness `k s` and the extension less `e_delta`: the
        // extension of `next`, which does not hold the predictor's `e` yet (the update pass adds it).
        for (d, link) in model.droppers.iter().enumerate() {
            let (m, c) = (mw_w(link.station), cw_w(link.station));
            lane.delta_pred[d] = next[m][k] - next[c][k];
        }
        // Gap with no contact force and no corrections.
        let (gap_pred, s_contact, kc) = match lane.pantograph.as_mut() {
            Some(p) => {
                let y = p.dense.predict()[0] + p.flexibility * p.uplift;
                let predicted = |i: usize| next[i][k] + bs * q[i][k];
                let wire = lane.point.static_z + dofs.iter().zip(&shape).map(|(&i, s)| s * predicted(i)).sum::<f64>();
                (p.head_z0 + y - wire, p.flexibility + at_point(h), p.contact_stiffness)
            }
            None => (0.0, 0.0, 0.0),
        };
        let with_pantograph = lane.pantograph.is_some();
        let mut contact = with_pantograph && (lane.in_contact || gap_pred > 0.0);
        let fixed_force = if with_pantograph { 0.0 } else { lane.constant_force };
        for (d, link) in preloads.iter().enumerate() {
            let k = self.dropper_stiffness[d];
            if !linear_droppers && link.preload + k * (lane.delta_pred[d] + fixed_force * across(h, d)) < 0.0 {
                lane.slack[d] = true;
            }
        }
        for iteration in 1..=MAX_ACTIVE_SET_ITERATIONS {
            // Unknowns: the contact force (if in contact), then each slack dropper's correction.
            lane.unknowns.clear();
            lane.unknowns.extend((0..lane.slack.len()).filter(|&d| lane.slack[d]));
            let off = usize::from(contact);
            let m = off + lane.unknowns.len();
            lane.matrix.clear();
            lane.matrix.resize(m * m, 0.0);
            lane.vector.clear();
            lane.vector.resize(m, 0.0);
            if contact {
                lane.matrix[0] = 1.0 + kc * s_contact;
                for (j, &d) in lane.unknowns.iter().enumerate() {
                    lane.matrix[off + j] = -kc * at_point(&columns[d]);
                }
                lane.vector[0] = kc * gap_pred;
            }
            for (i, &d) in lane.unknowns.iter().enumerate() {
                let (preload, k) = (preloads[d].preload, self.dropper_stiffness[d]);
                let row = (off + i) * m;
                if contact {
                    lane.matrix[row] = k * across(h, d);
                }
                for (j, &e) in lane.unknowns.iter().enumerate() {
                    lane.matrix[row + off + j] = -k * across(&columns[e], d);
                }
                lane.matrix[row + off + i] += 1.0;
                lane.vector[off + i] = -(preload + k * (lane.delta_pred[d] + fixed_force * across(h, d)));
            }
            solve_dense(&mut lane.matrix, &mut lane.vector, m)
                .ok_or(DynamicsError::ActiveSet { time, iterations: iteration })?;
            let fc = if contact { lane.vector[0] } else { fixed_force };
            let r = |j: usize| lane.vector[off + j];
            // Check the set.
            let mut changed = false;
            if with_pantograph {
                let mut gap = gap_pred - s_contact * fc;
                for (j, &d) in lane.unknowns.iter().enumerate() {
                    gap += r(j) * at_point(&columns[d]);
                }
                let want = if contact { fc > 0.0 } else { gap > 0.0 };
                if want != contact {
                    contact = want;
                    changed = true;
                }
            }
            let mut slack_changes = Vec::new();
            for (d, link) in model.droppers.iter().enumerate().filter(|_| !linear_droppers) {
                // A taut dropper outside every column's window keeps its predicted extension, already checked.
                let cw = cw_w(link.station);
                let inside = |c: &WindowedColumn| cw + 2 >= c.start && cw < c.end();
                if !lane.slack[d] && !inside(h) && !lane.unknowns.iter().any(|&e| inside(&columns[e])) {
                    continue;
                }
                let mut delta = lane.delta_pred[d] + fc * across(h, d);
                let mut own = 0.0;
                for (j, &e) in lane.unknowns.iter().enumerate() {
                    delta -= r(j) * across(&columns[e], d);
                    if e == d {
                        own = r(j);
                    }
                }
                let k = self.dropper_stiffness[d];
                let slack = if lane.slack[d] { own >= 0.0 } else { preloads[d].preload + k * delta < 0.0 };
                if slack != lane.slack[d] {
                    slack_changes.push((d, slack));
                }
            }
            for &(d, slack) in &slack_changes {
                lane.slack[d] = slack;
                changed = true;
            }
            if !changed {
                lane.max_iterations = lane.max_iterations.max(iteration);
                lane.in_contact = contact;
                for (j, &d) in lane.unknowns.iter().enumerate() {
                    lane.corrections.push((d, lane.vector[off + j]));
                }
                return Ok(fc);
            }
        }
        Err(DynamicsError::ActiveSet { time, iterations: MAX_ACTIVE_SET_ITERATIONS })
    }
}

/// Newmark's update of one entry of the state, `(u, work, q)`: the same coefficients for every row and lane.
///
/// With `p = a0 u + a2 v + a3 a` and `q = a1 u + a4 v + a5 a` of the step's start, the update is
/// `a' = a0 u' - p`, `v' = a1 u' - q`, so the next step's `p` and `q` are linear in `u'`, `p` and `q`: the state
/// is `u`, `work = p + rq q` and `q`, three vectors a lane instead of six, and the update a 3 x 3 map applied
/// to `u' = x + bs q` (the solve `x` plus the predictor's extra `(beta / s) q`).
#[derive(Debug, Clone, Copy)]
struct StateUpdate {
    /// `beta / s`: the predictor is the solve plus `bs q`.
    bs: f64,
    /// `q' = q_u u' + q_q q + q_w work` and `work' = w_u u' + w_q q + w_w work`.
    q_u: f64,
    q_q: f64,
    q_w: f64,
    w_u: f64,
    w_q: f64,
    w_w: f64,
}

impl StateUpdate {
    /// `rq = alpha - beta c_M / s` (`work = p + rq q`), `bs = beta / s`.
    fn new(nm: Newmark, rq: f64, bs: f64) -> Self {
        // `p_old = work - rq q`, `a' = a0 u' - p_old`, `v' = a1 u' - q`:
        // `p' = a0 u' + a2 v' + a3 a' = (a0 + a2 a1 + a3 a0) u' - a2 q - a3 p_old`,
        // `q' = a1 u' + a4 v' + a5 a' = (a1 + a4 a1 + a5 a0) u' - a4 q - a5 p_old`.
        let (p_u, p_q, p_p) = (nm.a0 + nm.a2 * nm.a1 + nm.a3 * nm.a0, -nm.a2, -nm.a3);
        let (q_u, q_q, q_p) = (nm.a1 + nm.a4 * nm.a1 + nm.a5 * nm.a0, -nm.a4, -nm.a5);
        // In `work` and `q`: `p_old = work - rq q`.
        let (q_w, q_q) = (q_p, q_q - rq * q_p);
        let (w_u, w_q, w_w) = (p_u + rq * q_u, p_q - rq * p_p + rq * q_q, p_p + rq * q_w);
        StateUpdate { bs, q_u, q_q, q_w, w_u, w_q, w_w }
    }

    /// `(u', work', q')` from the solve `x` (with the corrections) and the step's start `work`, `q`.
    #[inline(always)]
    fn apply(&self, x: f64, work: f64, q: f64) -> (f64, f64, f64) {
        let u = x + self.bs * q;
        (u, self.w_u * u + self.w_q * q + self.w_w * work, self.q_u * u + self.q_q * q + self.q_w * work)
    }
}

/// One catenary stepped on its own: [`Lanes`] of one lane, with its state as slices.
pub struct Stepper<'m> {
    lanes: Lanes<'m, 1>,
    /// Droppers as two-sided linear springs (never slack): a sensitivity option, not the model.
    pub linear_droppers: bool,
}

impl<'m> Stepper<'m> {
    /// At rest in the static state at chainage `x0`, moving at `speed` (m/s), time step `dt` (s).
    pub fn new(model: &'m CatenaryModel, load: Load, speed: f64, x0: f64, dt: f64) -> Result<Self, DynamicsError> {
        Ok(Stepper { lanes: Lanes::new([model], load, speed, x0, dt)?, linear_droppers: false })
    }

    pub fn time(&self) -> f64 {
        self.lanes.time()
    }

    /// Pantograph position, m.
    pub fn position(&self) -> f64 {
        self.lanes.position()
    }

    /// Displacements from the static state (unknown order of [`CatenaryModel`]).
    pub fn displacement(&self) -> &[f64] {
        self.lanes.next.as_flattened()
    }

    /// Velocities, m/s and rad/s: `v = q - a1 u` (average acceleration: `a4 = 1`, `a5 = 0`).
    pub fn velocity(&self) -> Vec<f64> {
        let a1 = self.lanes.nm.a1;
        self.lanes.q.iter().zip(&self.lanes.next).map(|(q, u)| q[0] - a1 * u[0]).collect()
    }

    /// Pantograph head displacement from its initial state, m (0 without a pantograph).
    pub fn head_displacement(&self) -> f64 {
        self.lanes.head_displacement(0)
    }

    /// Slack droppers after the last step.
    pub fn slack_count(&self) -> usize {
        self.lanes.slack_count(0)
    }

    /// The last step's contact point, contact force and dropper corrections (dropper, r).
    pub fn point(&self) -> ContactPoint {
        self.lanes.lanes[0].point
    }

    pub fn contact_force(&self) -> f64 {
        self.lanes.contact_force(0)
    }

    pub fn corrections(&self) -> &[(usize, f64)] {
        &self.lanes.lanes[0].corrections
    }

    /// Largest number of active-set passes a step needed.
    pub fn max_iterations(&self) -> usize {
        self.lanes.max_iterations(0)
    }

    /// Kinetic plus strain energy of the linear catenary, `v' M v / 2 + u' K u / 2`, J (for checks; O(n b)).
    pub fn energy(&self) -> f64 {
        let model = self.lanes.model;
        let (u, v) = (self.displacement(), self.velocity());
        let ku = model.stiffness.mul_vec(u);
        let mv = model.mass.mul_vec(&v);
        let free = |i: &usize| !model.fixed[*i];
        0.5 * (0..u.len()).filter(free).map(|i| v[i] * mv[i] + u[i] * ku[i]).sum::<f64>()
    }

    /// Advances one time step.
    pub fn step(&mut self) -> Result<(), DynamicsError> {
        self.lanes.linear_droppers = self.linear_droppers;
        self.lanes.step();
        match self.lanes.failure(0) {
            Some(e) => Err(e.clone()),
            None => Ok(()),
        }
    }
}

/// Gaussian elimination with partial pivoting on a small dense row-major system; `b` becomes `x`.
fn solve_dense(a: &mut [f64], b: &mut [f64], n: usize) -> Option<()> {
    for col in 0..n {
        let p = (col..n).max_by(|&x, &y| a[x * n + col].abs().total_cmp(&a[y * n + col].abs()))?;
        if a[p * n + col] == 0.0 {
            return None;
        }
        if p != col {
            for j in 0..n {
                a.swap(col * n + j, p * n + j);
            }
            b.swap(col, p);
        }
        for r in col + 1..n {
            let f = a[r * n + col] / a[col * n + col];
            if f != 0.0 {
                for j in col..n {
                    a[r * n + j] -= f * a[col * n + j];
                }
                b[r] -= f * b[col];
            }
        }
    }
    for col in (0..n).rev() {
        let s: f64 = (col + 1..n).map(|j| a[col * n + j] * b[j]).sum();
        b[col] = (b[col] - s) / a[col * n + col];
    }
    Some(())
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::catenary::{self, CatenaryDesign, Irregularity, Layout, TcudSettings};
    use crate::dynamics::MassKind;

    /// The AVX2 build of the step and the portable one give the same state to the bit (on a processor without
    /// AVX2 both are the portable one, and the test checks nothing).
    #[test]
    fn the_avx2_step_gives_the_portable_steps_state_to_the_bit() {
        let mut design = CatenaryDesign::preset("en50318").unwrap();
        design.element_length = 1.0;
        let shape =
            catenary::solve(&design, &Irregularity::none(&Layout::new(&design)), &TcudSettings::default()).unwrap();
        let model = CatenaryModel::new(&design, &shape, MassKind::Consistent).unwrap();
        let pantograph = Pantograph::preset("en50318").unwrap();
        let load = Load::Pantograph { pantograph: &pantograph, uplift: 120.0, contact_stiffness: 50_000.0 };
        let new = || Lanes::new([&model; 8], load, 300.0 / 3.6, model.x[0] + 60.0, 1e-3).unwrap();
        let (mut wide, mut portable) = (new(), new());
        portable.wide_vectors = false;
        for step in 1..=1500 {
            wide.step();
            portable.step();
            assert_eq!(wide.contact_force(3).to_bits(), portable.contact_force(3).to_bits(), "step {step}");
        }
        assert!(wide.contact_force(0) > 50.0, "in contact: {} N", wide.contact_force(0));
        assert_eq!(wide.next, portable.next);
        assert_eq!((wide.work, wide.q), (portable.work, portable.q));
    }
}
