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
//! 3. Newmark update of velocity and acceleration.

use super::model::{cw_w, mw_w, CatenaryModel, ContactPoint};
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

/// Steps the coupled system; see the module docs.
pub struct Stepper<'m> {
    model: &'m CatenaryModel,
    nm: Newmark,
    factor: BandLdlt,
    rhs_q: f64,
    beta_over_s: f64,
    u: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    next: Vec<f64>,
    work: Vec<f64>,
    extra: Vec<f64>,
    dropper_columns: Vec<WindowedColumn>,
    slack: Vec<bool>,
    pantograph: Option<PantographPart>,
    constant_force: f64,
    speed: f64,
    x0: f64,
    time: f64,
    scratch: Vec<f64>,
    in_contact: bool,
    /// The last step's contact point, contact force and dropper corrections (dropper, r).
    pub point: ContactPoint,
    pub contact_force: f64,
    pub corrections: Vec<(usize, f64)>,
    /// Largest number of active-set passes a step needed.
    pub max_iterations: usize,
    /// Droppers as two-sided linear springs (never slack): a sensitivity option, not the model.
    pub linear_droppers: bool,
    // Small dense system, reused.
    unknowns: Vec<usize>,
    matrix: Vec<f64>,
    vector: Vec<f64>,
    delta_pred: Vec<f64>,
    /// Each dropper's stiffness with its damper's share in a step, `k s`, N/m; `s = 1 + a1 beta`.
    dropper_stiffness: Vec<f64>,
}

impl<'m> Stepper<'m> {
    /// At rest in the static state at chainage `x0`, moving at `speed` (m/s), time step `dt` (s).
    pub fn new(model: &'m CatenaryModel, load: Load, speed: f64, x0: f64, dt: f64) -> Result<Self, DynamicsError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(crate::limits::TIME_STEP_S.out_of_range(dt).into());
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
        let point = model.contact_point(x0);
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
        Ok(Stepper {
            model,
            nm,
            factor,
            rhs_q: alpha - beta * c_m / s,
            beta_over_s: beta / s,
            u: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            next: vec![0.0; n],
            work: vec![0.0; n],
            extra: vec![0.0; n],
            dropper_columns,
            slack: vec![false; model.droppers.len()],
            in_contact: pantograph.is_some(),
            pantograph,
            constant_force,
            speed,
            x0,
            time: 0.0,
            scratch,
            point,
            contact_force: 0.0,
            corrections: Vec::new(),
            max_iterations: 0,
            linear_droppers: false,
            unknowns: Vec::new(),
            matrix: Vec::new(),
            vector: Vec::new(),
            delta_pred: vec![0.0; model.droppers.len()],
            dropper_stiffness: model.droppers.iter().map(|d| d.stiffness * s).collect(),
        })
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    /// Pantograph position, m.
    pub fn position(&self) -> f64 {
        self.x0 + self.speed * self.time
    }

    /// Displacements from the static state (unknown order of [`CatenaryModel`]).
    pub fn displacement(&self) -> &[f64] {
        &self.u
    }

    pub fn velocity(&self) -> &[f64] {
        &self.v
    }

    /// Pantograph head displacement from its initial state, m (0 without a pantograph).
    pub fn head_displacement(&self) -> f64 {
        self.pantograph.as_ref().map_or(0.0, |p| p.dense.y[0])
    }

    /// Slack droppers after the last step.
    pub fn slack_count(&self) -> usize {
        self.slack.iter().filter(|&&s| s).count()
    }

    /// Kinetic plus strain energy of the linear catenary, `v' M v / 2 + u' K u / 2`, J (for checks; O(n b)).
    pub fn energy(&self) -> f64 {
        let ku = self.model.stiffness.mul_vec(&self.u);
        let mv = self.model.mass.mul_vec(&self.v);
        let free = |i: &usize| !self.model.fixed[*i];
        0.5 * (0..self.u.len()).filter(free).map(|i| self.v[i] * mv[i] + self.u[i] * ku[i]).sum::<f64>()
    }

    /// Advances one time step.
    #[allow(clippy::needless_range_loop)] // One pass over several parallel vectors.
    pub fn step(&mut self) -> Result<(), DynamicsError> {
        let nm = self.nm;
        self.time += nm.dt;
        // 1. Predictor. `work` holds `p + (alpha - beta c_M / s) q` and `extra` holds `(beta / s) q`, both
        //    computed at the end of the previous step (zero at rest).
        if self.model.lumped {
            for ((x, w), m) in self.next.iter_mut().zip(&self.work).zip(self.model.mass.diagonal()) {
                *x = w * m;
            }
        } else {
            self.model.mass_product_into(&self.work, &mut self.next);
        }
        self.factor.solve_in_place(&mut self.next);
        for (x, e) in self.next.iter_mut().zip(&self.extra) {
            *x += e;
        }
        // 2. Corrections.
        self.point = self.model.contact_point(self.position());
        let (first, run) = self.point.load_run();
        let h = self.factor.solve_local(first, &run, COLUMN_TOLERANCE, &mut self.scratch);
        self.corrections.clear();
        let fc = self.solve_nonlinear(&h)?;
        h.add_to(fc, &mut self.next);
        for &(d, r) in &self.corrections {
            self.dropper_columns[d].add_to(-r, &mut self.next);
        }
        self.contact_force = fc;
        // 3. Newmark update, and the next step's predictor input.
        let (rq, bs) = (self.rhs_q, self.beta_over_s);
        for i in 0..self.u.len() {
            let un = self.next[i];
            let (u, v, a) = (self.u[i], self.v[i], self.a[i]);
            let an = nm.a0 * (un - u) - nm.a2 * v - nm.a3 * a;
            let vn = v + nm.a6 * a + nm.a7 * an;
            self.u[i] = un;
            self.v[i] = vn;
            self.a[i] = an;
            let p = nm.a0 * un + nm.a2 * vn + nm.a3 * an;
            let q = nm.a1 * un + nm.a4 * vn + nm.a5 * an;
            self.work[i] = p + rq * q;
            self.extra[i] = bs * q;
        }
        if let Some(p) = self.pantograph.as_mut() {
            p.forces[0] = p.uplift - fc;
            p.dense.finish(&p.forces);
        }
        Ok(())
    }

    /// The contact force and the slack droppers' corrections for this step (active set, exact per set).
    fn solve_nonlinear(&mut self, h: &WindowedColumn) -> Result<f64, DynamicsError> {
        let model = self.model;
        let shape = self.point.shape;
        let dofs = self.point.dofs();
        let at_point = |c: &WindowedColumn| -> f64 { dofs.iter().zip(&shape).map(|(&i, s)| s * c.at(i)).sum() };
        let across = |c: &WindowedColumn, d: usize| -> f64 {
            let k = model.droppers[d].station;
            c.at(mw_w(k)) - c.at(cw_w(k))
        };
        // A dropper's force in the linear model is its spring and its share of the Rayleigh `beta K` damper:
        // `preload + k delta + beta k delta'` with `delta' = a1 delta - q_delta` (Newmark), that is
        // `preload + k s (delta - e_delta)`, `e = (beta / s) q` (`extra`). A slack dropper carries neither, so
        // the active set works with the effective stiffness `k s` and the extension less `e_delta`.
        for (d, link) in model.droppers.iter().enumerate() {
            let (m, c) = (mw_w(link.station), cw_w(link.station));
            self.delta_pred[d] = self.next[m] - self.next[c] - (self.extra[m] - self.extra[c]);
        }
        // Gap with no contact force and no corrections.
        let (gap_pred, s_contact, kc) = match self.pantograph.as_mut() {
            Some(p) => {
                let y = p.dense.predict()[0] + p.flexibility * p.uplift;
                let wire = self.point.static_z + self.point.deflection(&self.next);
                (p.head_z0 + y - wire, p.flexibility + at_point(h), p.contact_stiffness)
            }
            None => (0.0, 0.0, 0.0),
        };
        let with_pantograph = self.pantograph.is_some();
        let mut contact = with_pantograph && (self.in_contact || gap_pred > 0.0);
        for (d, link) in model.droppers.iter().enumerate() {
            let fc0 = if with_pantograph { 0.0 } else { self.constant_force };
            let k = self.dropper_stiffness[d];
            if !self.linear_droppers && link.preload + k * (self.delta_pred[d] + fc0 * across(h, d)) < 0.0 {
                self.slack[d] = true;
            }
        }
        for iteration in 1..=MAX_ACTIVE_SET_ITERATIONS {
            // Unknowns: the contact force (if in contact), then each slack dropper's correction.
            self.unknowns.clear();
            self.unknowns.extend((0..self.slack.len()).filter(|&d| self.slack[d]));
            let off = usize::from(contact);
            let m = off + self.unknowns.len();
            self.matrix.clear();
            self.matrix.resize(m * m, 0.0);
            self.vector.clear();
            self.vector.resize(m, 0.0);
            if contact {
                self.matrix[0] = 1.0 + kc * s_contact;
                for (j, &d) in self.unknowns.iter().enumerate() {
                    self.matrix[off + j] = -kc * at_point(&self.dropper_columns[d]);
                }
                self.vector[0] = kc * gap_pred;
            }
            let fixed_force = if with_pantograph { 0.0 } else { self.constant_force };
            for (i, &d) in self.unknowns.iter().enumerate() {
                let (preload, k) = (model.droppers[d].preload, self.dropper_stiffness[d]);
                let row = (off + i) * m;
                if contact {
                    self.matrix[row] = k * across(h, d);
                }
                for (j, &e) in self.unknowns.iter().enumerate() {
                    self.matrix[row + off + j] = -k * across(&self.dropper_columns[e], d);
                }
                self.matrix[row + off + i] += 1.0;
                self.vector[off + i] = -(preload + k * (self.delta_pred[d] + fixed_force * across(h, d)));
            }
            solve_dense(&mut self.matrix, &mut self.vector, m)
                .ok_or(DynamicsError::ActiveSet { time: self.time, iterations: iteration })?;
            let fc = if contact { self.vector[0] } else { fixed_force };
            let r = |j: usize| self.vector[off + j];
            // Check the set.
            let mut changed = false;
            if with_pantograph {
                let mut gap = gap_pred - s_contact * fc;
                for (j, &d) in self.unknowns.iter().enumerate() {
                    gap += r(j) * at_point(&self.dropper_columns[d]);
                }
                let want = if contact { fc > 0.0 } else { gap > 0.0 };
                if want != contact {
                    contact = want;
                    changed = true;
                }
            }
            for (d, link) in model.droppers.iter().enumerate().filter(|_| !self.linear_droppers) {
                // A taut dropper outside every column's window keeps its predicted extension, already checked.
                let cw = cw_w(link.station);
                let inside = |c: &WindowedColumn| cw + 2 >= c.start && cw < c.end();
                if !self.slack[d] && !inside(h) && !self.unknowns.iter().any(|&e| inside(&self.dropper_columns[e])) {
                    continue;
                }
                let mut delta = self.delta_pred[d] + fc * across(h, d);
                let mut own = 0.0;
                for (j, &e) in self.unknowns.iter().enumerate() {
                    delta -= r(j) * across(&self.dropper_columns[e], d);
                    if e == d {
                        own = r(j);
                    }
                }
                let k = self.dropper_stiffness[d];
                let slack = if self.slack[d] { own >= 0.0 } else { link.preload + k * delta < 0.0 };
                if slack != self.slack[d] {
                    self.slack[d] = slack;
                    changed = true;
                }
            }
            if !changed {
                self.max_iterations = self.max_iterations.max(iteration);
                self.in_contact = contact;
                for (j, &d) in self.unknowns.iter().enumerate() {
                    self.corrections.push((d, r(j)));
                }
                return Ok(fc);
            }
        }
        Err(DynamicsError::ActiveSet { time: self.time, iterations: MAX_ACTIVE_SET_ITERATIONS })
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
