//! TCUD, the target configuration under dead loads (the paper's Eq. 9-12): find the node positions and the
//! unstrained length of every element such that the catenary is in equilibrium under its own weight with
//!
//! - the contact wire at its target height (design height minus pre-sag plus irregularity) at every dropper
//!   and registration point,
//! - no longitudinal motion (every node keeps its design chainage),
//! - the design tension of each wire at its first anchor (Eq. 10).
//!
//! The prescribed coordinates are removed from the unknowns (the paper's partition into `U_U` and `U_S`), which
//! leaves a square system: per station, the free heights and the unstrained lengths of the elements to its right
//! against the force balances of its nodes. Numbered station by station the Jacobian is banded, and Newton's
//! method with a banded LU solves it in a handful of iterations.

use super::cable::{Cable, CableForces};
use super::design::{CatenaryDesign, DesignError, GRAVITY};
use super::layout::{DropperSite, Layout, StationKind};
use super::shape::{DropperState, ElementState, Irregularity, Shape, SupportReaction, TcudInfo};
use super::truss::Truss;
use crate::linalg::BandMatrix;

/// Solver settings (tolerances, not physics).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TcudSettings {
    /// Stop when the largest nodal force residual is below this, N.
    pub tolerance_n: f64,
    pub max_iterations: usize,
}

impl Default for TcudSettings {
    fn default() -> Self {
        TcudSettings { tolerance_n: 1e-7, max_iterations: 40 }
    }
}

/// Why no shape was returned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TcudError {
    #[error(transparent)]
    Design(#[from] DesignError),
    #[error("irregularity: {got} values at the {what}, the layout has {expected}")]
    IrregularityCount { what: &'static str, got: usize, expected: usize },
    #[error("irregularity at the {what} {index} is {value} m, expected a finite height")]
    IrregularityValue { what: &'static str, index: usize, value: f64 },
    #[error(
        "dropper {index} of span {span} (x = {x:.3} m) would have to push with {force:.1} N to hold the contact wire at the requested height: droppers carry tension only"
    )]
    DropperInCompression { span: usize, index: usize, x: f64, force: f64 },
    #[error(
        "dropper {index} of span {span} (x = {x:.3} m) would be {length:.4} m long: the contact wire would reach the messenger"
    )]
    DropperTooShort { span: usize, index: usize, x: f64, length: f64 },
    #[error("shape-finding did not converge: largest force residual {residual_n:.3e} N after {iterations} iterations")]
    NoConvergence { iterations: usize, residual_n: f64 },
}

const CW: usize = 0;
const MW: usize = 1;

/// Which unknown and which equation sits where, station by station.
struct Numbering {
    /// Column of each free height, per wire and station.
    z: [Vec<Option<usize>>; 2],
    /// Column of each element's unstrained length, per wire and element.
    l0: [Vec<usize>; 2],
    /// Column of each dropper's unstrained length.
    dropper: Vec<usize>,
    /// Row of each horizontal and vertical force balance, per wire and station.
    fx: [Vec<Option<usize>>; 2],
    fz: [Vec<Option<usize>>; 2],
    /// Row of each wire's anchor-tension condition.
    tension: [usize; 2],
    n: usize,
}

impl Numbering {
    fn new(layout: &Layout) -> Self {
        let k_max = layout.stations();
        let none = || vec![None; k_max];
        let (mut z, mut fx, mut fz) = ([none(), none()], [none(), none()], [none(), none()]);
        let mut l0 = [vec![0; k_max - 1], vec![0; k_max - 1]];
        let mut dropper = vec![0; layout.droppers.len()];
        let mut tension = [0; 2];
        let (mut cols, mut rows) = (0usize, 0usize);
        let next = |c: &mut usize| {
            *c += 1;
            *c - 1
        };
        for k in 0..k_max {
            let kind = layout.kind[k];
            let cw_free = matches!(kind, StationKind::Plain);
            let mw_free = matches!(kind, StationKind::Plain | StationKind::Dropper { .. });
            if cw_free {
                z[CW][k] = Some(next(&mut cols));
            }
            if mw_free {
                z[MW][k] = Some(next(&mut cols));
            }
            if k + 1 < k_max {
                l0[CW][k] = next(&mut cols);
                l0[MW][k] = next(&mut cols);
            }
            if let StationKind::Dropper { dropper: d } = kind {
                dropper[d] = next(&mut cols);
            }
            match kind {
                StationKind::Anchor { support: 0 } => {
                    tension[CW] = next(&mut rows);
                    tension[MW] = next(&mut rows);
                }
                StationKind::Anchor { .. } => {}
                _ => {
                    for w in [CW, MW] {
                        fx[w][k] = Some(next(&mut rows));
                        if !matches!(kind, StationKind::Support { .. }) {
                            fz[w][k] = Some(next(&mut rows));
                        }
                    }
                }
            }
        }
        assert_eq!(cols, rows, "TCUD numbering must give a square system");
        Numbering { z, l0, dropper, fx, fz, tension, n: cols }
    }
}

/// The current iterate: heights of both wires at every station and every unstrained length.
#[derive(Clone)]
struct State {
    z: [Vec<f64>; 2],
    l0: [Vec<f64>; 2],
    dropper_l0: Vec<f64>,
    /// Last end forces of every element, to start its inner iteration from.
    forces: [Vec<(f64, f64)>; 2],
}

/// Everything evaluated at one iterate.
struct Evaluation {
    residual: Vec<f64>,
    largest_force_n: f64,
    elements: [Vec<CableForces>; 2],
    /// Net force on each node (wire, station): at a fixed coordinate, minus the reaction.
    gx: [Vec<f64>; 2],
    gz: [Vec<f64>; 2],
}

struct Problem<'a> {
    design: &'a CatenaryDesign,
    layout: &'a Layout,
    numbering: Numbering,
    cables: [Cable; 2],
    truss: Truss,
    tension: [f64; 2],
}

impl Problem<'_> {
    fn evaluate(&self, s: &State) -> Option<Evaluation> {
        let k_max = self.layout.stations();
        let x = &self.layout.x;
        let mut gx = [vec![0.0; k_max], vec![0.0; k_max]];
        let mut gz = [vec![0.0; k_max], vec![0.0; k_max]];
        let spec = &self.design.dropper;
        for (k, kind) in self.layout.kind.iter().enumerate() {
            match *kind {
                StationKind::Dropper { dropper } => {
                    let half_weight = 0.5 * spec.mass_per_length * GRAVITY * s.dropper_l0[dropper];
                    let force = self.truss.two_sided(s.z[MW][k] - s.z[CW][k], s.dropper_l0[dropper]).force;
                    gz[CW][k] += force - half_weight - spec.clamp_mass_contact * GRAVITY;
                    gz[MW][k] += -force - half_weight - spec.clamp_mass_messenger * GRAVITY;
                }
                StationKind::Support { .. } | StationKind::Anchor { .. } => {
                    gz[CW][k] -= self.design.steady_arm.mass * GRAVITY;
                }
                StationKind::Plain => {}
            }
        }
        let mut elements: [Vec<CableForces>; 2] = [Vec::with_capacity(k_max - 1), Vec::with_capacity(k_max - 1)];
        for w in [CW, MW] {
            let cable = self.cables[w];
            for e in 0..k_max - 1 {
                let (lx, lz) = (x[e + 1] - x[e], s.z[w][e + 1] - s.z[w][e]);
                let l0 = s.l0[w][e];
                if l0.is_nan() || l0 <= 0.0 {
                    return None;
                }
                let f = cable.forces(lx, lz, l0, s.forces[w][e]).ok()?;
                gx[w][e] -= f.f1;
                gz[w][e] -= f.f3;
                gx[w][e + 1] += f.f1;
                gz[w][e + 1] += f.f3 - cable.w * l0;
                elements[w].push(f);
            }
        }
        let num = &self.numbering;
        let mut residual = vec![0.0; num.n];
        let mut largest: f64 = 0.0;
        for w in [CW, MW] {
            for k in 0..k_max {
                if let Some(r) = num.fx[w][k] {
                    residual[r] = gx[w][k];
                    largest = largest.max(gx[w][k].abs());
                }
                if let Some(r) = num.fz[w][k] {
                    residual[r] = gz[w][k];
                    largest = largest.max(gz[w][k].abs());
                }
            }
            let t = elements[w][0].tension_i() - self.tension[w];
            residual[num.tension[w]] = t;
            largest = largest.max(t.abs());
        }
        Some(Evaluation { residual, largest_force_n: largest, elements, gx, gz })
    }

    #[cfg(test)]
    fn jacobian(&self, s: &State, ev: &Evaluation) -> BandMatrix {
        let mut jac = BandMatrix::zeros(0, 0, 0);
        self.jacobian_into(s, ev, &mut Vec::new(), &mut jac);
        jac
    }

    /// The Jacobian of the residual, assembled into `jac` (reused when its shape fits) through `entries`.
    fn jacobian_into(&self, s: &State, ev: &Evaluation, entries: &mut Vec<(usize, usize, f64)>, jac: &mut BandMatrix) {
        let num = &self.numbering;
        entries.clear();
        let k_max = self.layout.stations();
        let spec = &self.design.dropper;
        for w in [CW, MW] {
            for e in 0..k_max - 1 {
                let f = &ev.elements[w][e];
                let (i, j) = (e, e + 1);
                let (zi, zj, l0) = (num.z[w][i], num.z[w][j], num.l0[w][e]);
                // Forces on node I: -(f1, f3); on node J: (f1, f3 - w l0); d(f1, f3) = k[:, 1] (dzJ - dzI) + k_l dl0.
                for (row, sign, comp) in [
                    (num.fx[w][i], -1.0, 0usize),
                    (num.fz[w][i], -1.0, 1),
                    (num.fx[w][j], 1.0, 0),
                    (num.fz[w][j], 1.0, 1),
                ] {
                    let Some(row) = row else { continue };
                    if let Some(c) = zj {
                        entries.push((row, c, sign * f.k[comp][1]));
                    }
                    if let Some(c) = zi {
                        entries.push((row, c, -sign * f.k[comp][1]));
                    }
                    let own_weight = if sign > 0.0 && comp == 1 { -self.cables[w].w } else { 0.0 };
                    entries.push((row, l0, sign * f.k_l[comp] + own_weight));
                }
                if e == 0 {
                    let t = f.tension_i();
                    let row = num.tension[w];
                    let (a, b) = (f.f1 / t, f.f3 / t);
                    if let Some(c) = zj {
                        entries.push((row, c, a * f.k[0][1] + b * f.k[1][1]));
                    }
                    entries.push((row, l0, a * f.k_l[0] + b * f.k_l[1]));
                }
            }
        }
        for (d, site) in self.layout.droppers.iter().enumerate() {
            let k = site.station;
            let t = self.truss.two_sided(s.z[MW][k] - s.z[CW][k], s.dropper_l0[d]);
            let col = num.dropper[d];
            let half_weight = 0.5 * spec.mass_per_length * GRAVITY;
            if let Some(row) = num.fz[CW][k] {
                entries.push((row, col, t.d_unstrained - half_weight));
                if let Some(c) = num.z[MW][k] {
                    entries.push((row, c, t.d_length));
                }
                if let Some(c) = num.z[CW][k] {
                    entries.push((row, c, -t.d_length));
                }
            }
            if let Some(row) = num.fz[MW][k] {
                entries.push((row, col, -t.d_unstrained - half_weight));
                if let Some(c) = num.z[MW][k] {
                    entries.push((row, c, -t.d_length));
                }
                if let Some(c) = num.z[CW][k] {
                    entries.push((row, c, t.d_length));
                }
            }
        }
        let (kl, ku) = entries
            .iter()
            .fold((0, 0), |(kl, ku), &(r, c, _)| (kl.max(r.saturating_sub(c)), ku.max(c.saturating_sub(r))));
        if jac.n() == num.n && jac.bandwidths() == (kl, ku) {
            jac.clear();
        } else {
            *jac = BandMatrix::zeros(num.n, kl, ku);
        }
        for &(r, c, v) in entries.iter() {
            jac.add(r, c, v);
        }
    }

    fn apply(&self, s: &State, delta: &[f64], step: f64, ev: &Evaluation) -> State {
        let num = &self.numbering;
        let mut t = s.clone();
        for w in [CW, MW] {
            for (k, col) in num.z[w].iter().enumerate() {
                if let Some(c) = col {
                    t.z[w][k] += step * delta[*c];
                }
            }
            for (e, &c) in num.l0[w].iter().enumerate() {
                t.l0[w][e] += step * delta[c];
                t.forces[w][e] = (ev.elements[w][e].f1, ev.elements[w][e].f3);
            }
        }
        for (d, &c) in num.dropper.iter().enumerate() {
            t.dropper_l0[d] += step * delta[c];
        }
        t
    }
}

/// The target heights of the contact wire at every station that has one (registration and dropper points).
fn targets(design: &CatenaryDesign, layout: &Layout, irr: &Irregularity) -> Result<Vec<Option<f64>>, TcudError> {
    if irr.supports.len() != layout.supports.len() {
        return Err(TcudError::IrregularityCount {
            what: "supports",
            got: irr.supports.len(),
            expected: layout.supports.len(),
        });
    }
    if irr.droppers.len() != layout.droppers.len() {
        return Err(TcudError::IrregularityCount {
            what: "droppers",
            got: irr.droppers.len(),
            expected: layout.droppers.len(),
        });
    }
    for (what, values) in [("support", &irr.supports), ("dropper", &irr.droppers)] {
        if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(TcudError::IrregularityValue { what, index, value });
        }
    }
    let h = design.contact_wire_height;
    let mut out = vec![None; layout.stations()];
    for (s, &k) in layout.supports.iter().enumerate() {
        out[k] = Some(h + irr.supports[s]);
    }
    for (d, site) in layout.droppers.iter().enumerate() {
        out[site.station] = Some(h - design.presag_at(site.index) + irr.droppers[d]);
    }
    Ok(out)
}

/// A first iterate: contact wire straight between its targets with its own-weight sag, messenger a parabola
/// under the weight of both wires, every element at its design tension.
fn initial_state(p: &Problem, targets: &[Option<f64>]) -> State {
    let (layout, design) = (p.layout, p.design);
    let k_max = layout.stations();
    let x = &layout.x;
    let mut z = [vec![0.0; k_max], vec![0.0; k_max]];
    let fixed: Vec<usize> = (0..k_max).filter(|&k| targets[k].is_some()).collect();
    for pair in fixed.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let (za, zb) = (targets[a].unwrap(), targets[b].unwrap());
        for k in a..=b {
            let u = (x[k] - x[a]) / (x[b] - x[a]);
            let sag = p.cables[CW].w * (x[k] - x[a]) * (x[b] - x[k]) / (2.0 * p.tension[CW]);
            z[CW][k] = za + u * (zb - za) - sag;
        }
    }
    let top = design.contact_wire_height + design.encumbrance;
    let load = p.cables[CW].w + p.cables[MW].w;
    for pair in layout.supports.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        for k in a..=b {
            z[MW][k] = top - load * (x[k] - x[a]) * (x[b] - x[k]) / (2.0 * p.tension[MW]);
        }
    }
    let mut l0 = [vec![0.0; k_max - 1], vec![0.0; k_max - 1]];
    let mut forces = [vec![(0.0, 0.0); k_max - 1], vec![(0.0, 0.0); k_max - 1]];
    for w in [CW, MW] {
        let cable = p.cables[w];
        for e in 0..k_max - 1 {
            let (lx, lz) = (x[e + 1] - x[e], z[w][e + 1] - z[w][e]);
            l0[w][e] = lx.hypot(lz) / (1.0 + p.tension[w] / cable.ea);
            forces[w][e] = cable.straight_guess(lx, lz, l0[w][e], p.tension[w]);
        }
    }
    let spacing = design.length() / (layout.droppers.len().max(1)) as f64;
    let dropper_l0 = layout
        .droppers
        .iter()
        .map(|site| {
            let l = z[MW][site.station] - z[CW][site.station];
            let n = p.cables[CW].w * spacing;
            match design.dropper.axial {
                super::design::DropperAxial::Ea(ea) => l / (1.0 + n / ea),
                super::design::DropperAxial::Stiffness(k) => l - n / k,
            }
        })
        .collect();
    State { z, l0, dropper_l0, forces }
}

/// Shape-finds a catenary with the given irregularity of the contact wire at its registration and dropper points.
pub fn solve(
    design: &CatenaryDesign,
    irregularity: &Irregularity,
    settings: &TcudSettings,
) -> Result<Shape, TcudError> {
    design.validate()?;
    let layout = Layout::new(design);
    let targets = targets(design, &layout, irregularity)?;
    let problem = Problem {
        design,
        layout: &layout,
        numbering: Numbering::new(&layout),
        cables: [
            Cable { w: design.contact_wire.weight_per_length(), ea: design.contact_wire.ea },
            Cable { w: design.messenger.weight_per_length(), ea: design.messenger.ea },
        ],
        truss: Truss { axial: design.dropper.axial },
        tension: [design.contact_wire.tension, design.messenger.tension],
    };
    let mut state = initial_state(&problem, &targets);
    let not_converged = |iterations, residual_n| TcudError::NoConvergence { iterations, residual_n };
    let mut ev = problem.evaluate(&state).ok_or(not_converged(0, f64::INFINITY))?;
    let mut iterations = 0;
    // Storage reused by every iteration: the band matrix and its factors, and the assembly list.
    let mut jac = BandMatrix::zeros(0, 0, 0);
    let mut entries = Vec::new();
    while ev.largest_force_n > settings.tolerance_n {
        if iterations == settings.max_iterations {
            return Err(not_converged(iterations, ev.largest_force_n));
        }
        iterations += 1;
        problem.jacobian_into(&state, &ev, &mut entries, &mut jac);
        let lu = std::mem::replace(&mut jac, BandMatrix::zeros(0, 0, 0))
            .factor()
            .map_err(|_| not_converged(iterations, ev.largest_force_n))?;
        let mut delta: Vec<f64> = ev.residual.iter().map(|r| -r).collect();
        lu.solve_in_place(&mut delta);
        jac = lu.into_matrix();
        let norm = |e: &Evaluation| e.residual.iter().map(|r| r * r).sum::<f64>();
        let current = norm(&ev);
        let mut step = 1.0;
        loop {
            let trial = problem.apply(&state, &delta, step, &ev);
            match problem.evaluate(&trial) {
                Some(next) if norm(&next) < current || step < 1e-3 => {
                    state = trial;
                    ev = next;
                    break;
                }
                _ if step < 1e-3 => return Err(not_converged(iterations, ev.largest_force_n)),
                _ => step *= 0.5,
            }
        }
    }
    let height_error_m =
        targets.iter().zip(&state.z[CW]).filter_map(|(t, z)| t.map(|t| (t - z).abs())).fold(0.0, f64::max);
    let info = TcudInfo { iterations, residual_n: ev.largest_force_n, height_error_m };
    finish(&problem, state, ev, info)
}

fn finish(p: &Problem, s: State, ev: Evaluation, info: TcudInfo) -> Result<Shape, TcudError> {
    let layout = p.layout;
    let mut droppers = Vec::with_capacity(layout.droppers.len());
    for (d, site) in layout.droppers.iter().enumerate() {
        let k = site.station;
        let length = s.z[MW][k] - s.z[CW][k];
        let DropperSite { span, index, x, .. } = *site;
        if !(length > 0.0 && s.dropper_l0[d] > 0.0) {
            return Err(TcudError::DropperTooShort { span, index, x, length });
        }
        let force = p.truss.two_sided(length, s.dropper_l0[d]).force;
        if force <= 0.0 {
            return Err(TcudError::DropperInCompression { span, index, x, force });
        }
        droppers.push(DropperState { site: *site, unstrained_length: s.dropper_l0[d], loaded_length: length, force });
    }
    let elements = |w: usize| -> Vec<ElementState> {
        ev.elements[w].iter().zip(&s.l0[w]).map(|(f, &l0)| ElementState::new(f.f1, f.f3, l0, p.cables[w].w)).collect()
    };
    let reactions = layout
        .supports
        .iter()
        .map(|&k| SupportReaction {
            station: k,
            x: layout.x[k],
            messenger_vertical: -ev.gz[MW][k],
            contact_vertical: -ev.gz[CW][k],
            messenger_horizontal: -ev.gx[MW][k],
            contact_horizontal: -ev.gx[CW][k],
        })
        .collect();
    let [cw_z, mw_z] = s.z;
    Ok(Shape {
        layout: layout.clone(),
        contact_z: cw_z,
        messenger_z: mw_z,
        contact: elements(CW),
        messenger: elements(MW),
        droppers,
        reactions,
        info,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small catenary with every feature (pre-sag, dropper and clamp masses, EA droppers), coarsely meshed.
    fn small() -> CatenaryDesign {
        let mut d = CatenaryDesign::preset("benchmark2015").unwrap();
        d.spans = vec![55.0, 55.0, 55.0];
        d.element_length = 2.0;
        d
    }

    #[test]
    fn the_jacobian_is_the_derivative_of_the_residual() {
        let d = small();
        let layout = Layout::new(&d);
        let mut irr = Irregularity::none(&layout);
        irr.droppers.iter_mut().enumerate().for_each(|(i, z)| *z = 0.01 * (i as f64 * 0.9).sin());
        let t = targets(&d, &layout, &irr).unwrap();
        let p = Problem {
            design: &d,
            layout: &layout,
            numbering: Numbering::new(&layout),
            cables: [
                Cable { w: d.contact_wire.weight_per_length(), ea: d.contact_wire.ea },
                Cable { w: d.messenger.weight_per_length(), ea: d.messenger.ea },
            ],
            truss: Truss { axial: d.dropper.axial },
            tension: [d.contact_wire.tension, d.messenger.tension],
        };
        // Away from equilibrium (the first iterate), where every term of the tangent matters.
        let s = initial_state(&p, &t);
        let ev = p.evaluate(&s).unwrap();
        let jac = p.jacobian(&s, &ev);
        let n = p.numbering.n;
        for c in 0..n {
            let mut e = vec![0.0; n];
            // 1e-5 m: central differences then err by about (1e-5 / 2 m)^2 relative (curvature) plus rounding of
            // 1e-16 * 2e4 N / 1e-5 m = 2e-7 N/m; so 1e-6 relative with a floor of 1e-3 N/m is sharp.
            e[c] = 1e-5;
            let plus = p.evaluate(&p.apply(&s, &e, 1.0, &ev)).unwrap();
            let minus = p.evaluate(&p.apply(&s, &e, -1.0, &ev)).unwrap();
            for r in 0..n {
                let fd = (plus.residual[r] - minus.residual[r]) / 2e-5;
                let ours = jac.get(r, c);
                assert!(
                    (fd - ours).abs() <= 1e-6 * ours.abs() + 1e-3,
                    "d residual {r} / d unknown {c}: {ours} vs finite difference {fd}"
                );
            }
        }
    }
}
