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
use super::shape::{DropperState, ElementState, Irregularity, Shape, StitchState, SupportReaction, TcudInfo};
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
    #[error("shape-finding cannot start: the first iterate (wires straight between the held heights) has a cable element of zero or negative unstrained length, or one whose forces cannot be evaluated")]
    BadFirstIterate,
    #[error("shape-finding stopped at iteration {iteration}: the Jacobian is singular (largest force residual {residual_n:.3e} N); a wire or dropper carries no stiffness")]
    SingularJacobian { iteration: usize, residual_n: f64 },
    #[error("shape-finding stopped at iteration {iteration}: no step along the Newton direction reduces the residual (largest force residual {residual_n:.3e} N)")]
    LineSearch { iteration: usize, residual_n: f64 },
}

/// Cable kinds: contact wire, messenger, stitch wire.
const CW: usize = 0;
const MW: usize = 1;
const ST: usize = 2;

/// A node of a wire at a station, with its unknown and its equations.
struct Node {
    station: usize,
    /// Column of its height, if free.
    z: Option<usize>,
    /// Rows of its horizontal and vertical force balance, if any.
    fx: Option<usize>,
    fz: Option<usize>,
}

/// A cable element between two nodes at consecutive stations.
struct Element {
    wire: usize,
    i: usize,
    j: usize,
    /// Column of its unstrained length.
    l0: usize,
    /// Row of the condition "tension at node i equals the wire's design tension", for the first element of
    /// each wire.
    tension: Option<usize>,
}

/// A dropper between a contact-wire node and the node it hangs from (messenger or stitch wire).
struct Link {
    bottom: usize,
    top: usize,
    l0: usize,
}

/// The system's nodes, elements and droppers, numbered station by station so that the Jacobian is banded.
struct Numbering {
    nodes: Vec<Node>,
    elements: Vec<Element>,
    links: Vec<Link>,
    /// Node of the contact wire and of the messenger at each station.
    cw: Vec<usize>,
    mw: Vec<usize>,
    /// Per stitch wire, its nodes from its first to its last station (the ends are messenger nodes).
    stitch_nodes: Vec<Vec<usize>>,
    /// Per wire kind, its elements in order along the line (stitch elements of all stitches together).
    wire_elements: [Vec<usize>; 3],
    n: usize,
}

impl Numbering {
    fn new(layout: &Layout) -> Self {
        let k_max = layout.stations();
        let (mut cols, mut rows) = (0usize, 0usize);
        let next = |c: &mut usize| {
            *c += 1;
            *c - 1
        };
        let mut nodes: Vec<Node> = Vec::new();
        let mut elements: Vec<Element> = Vec::new();
        let mut links = Vec::new();
        let (mut cw, mut mw) = (vec![0; k_max], vec![0; k_max]);
        let mut stitch_nodes: Vec<Vec<usize>> = layout.stitches.iter().map(|_| Vec::new()).collect();
        let mut wire_elements: [Vec<usize>; 3] = Default::default();
        // Elements are created when their right node exists; their unknown is numbered at their left station.
        let mut pending: Vec<(usize, usize, usize, Option<usize>)> = Vec::new();
        for k in 0..k_max {
            let kind = layout.kind[k];
            let anchor = matches!(kind, StationKind::Anchor { .. });
            let support = matches!(kind, StationKind::Support { .. });
            let node = |nodes: &mut Vec<Node>, free: bool, fz: bool, cols: &mut usize, rows: &mut usize| {
                let z = free.then(|| next(cols));
                let fx = (!anchor).then(|| next(rows));
                let fz = (!anchor && fz).then(|| next(rows));
                nodes.push(Node { station: k, z, fx, fz });
                nodes.len() - 1
            };
            cw[k] = node(&mut nodes, matches!(kind, StationKind::Plain), !support, &mut cols, &mut rows);
            mw[k] = node(&mut nodes, !anchor && !support, !support, &mut cols, &mut rows);
            for (s, site) in layout.stitches.iter().enumerate() {
                if k == site.first || k == site.last {
                    stitch_nodes[s].push(mw[k]);
                } else if site.first < k && k < site.last {
                    let id = node(&mut nodes, true, true, &mut cols, &mut rows);
                    stitch_nodes[s].push(id);
                }
            }
            // Close the elements that end here.
            for (wire, i, l0, tension) in pending.drain(..) {
                let j = match wire {
                    CW => cw[k],
                    MW => mw[k],
                    _ => *stitch_nodes
                        [layout.stitches.iter().position(|st| st.first < k && k <= st.last).expect("open stitch")]
                    .last()
                    .expect("node"),
                };
                wire_elements[wire].push(elements.len());
                elements.push(Element { wire, i, j, l0, tension });
            }
            if k + 1 < k_max {
                let first = k == 0;
                for (wire, i) in [(CW, cw[k]), (MW, mw[k])] {
                    let l0 = next(&mut cols);
                    let tension = first.then(|| next(&mut rows));
                    pending.push((wire, i, l0, tension));
                }
                for (s, site) in layout.stitches.iter().enumerate() {
                    if site.first <= k && k < site.last {
                        let l0 = next(&mut cols);
                        let tension = (k == site.first).then(|| next(&mut rows));
                        pending.push((ST, *stitch_nodes[s].last().expect("node"), l0, tension));
                    }
                }
            }
            if let StationKind::Dropper { dropper: _ } = kind {
                let top = match layout.stitch_over(k) {
                    Some(s) => *stitch_nodes[s].last().expect("stitch node at this station"),
                    None => mw[k],
                };
                links.push(Link { bottom: cw[k], top, l0: next(&mut cols) });
            }
        }
        assert_eq!(cols, rows, "TCUD numbering must give a square system");
        Numbering { nodes, elements, links, cw, mw, stitch_nodes, wire_elements, n: cols }
    }
}

/// The current iterate: every node's height and every unstrained length.
#[derive(Clone)]
struct State {
    z: Vec<f64>,
    l0: Vec<f64>,
    dropper_l0: Vec<f64>,
    /// Last end forces of every element, to start its inner iteration from.
    forces: Vec<(f64, f64)>,
}

/// Everything evaluated at one iterate.
struct Evaluation {
    residual: Vec<f64>,
    largest_force_n: f64,
    elements: Vec<CableForces>,
    /// Net force on each node: at a fixed coordinate, minus the reaction.
    gx: Vec<f64>,
    gz: Vec<f64>,
}

struct Problem<'a> {
    design: &'a CatenaryDesign,
    layout: &'a Layout,
    numbering: Numbering,
    /// Per wire kind: the cable and its design tension.
    cables: [Cable; 3],
    tension: [f64; 3],
    truss: Truss,
}

impl<'a> Problem<'a> {
    fn new(design: &'a CatenaryDesign, layout: &'a Layout) -> Self {
        let stitch = design.stitch.map(|s| s.wire).unwrap_or(design.messenger);
        let cable = |w: &super::design::Wire| Cable { w: w.weight_per_length(), ea: w.ea };
        Problem {
            design,
            layout,
            numbering: Numbering::new(layout),
            cables: [cable(&design.contact_wire), cable(&design.messenger), cable(&stitch)],
            tension: [design.contact_wire.tension, design.messenger.tension, stitch.tension],
            truss: Truss { axial: design.dropper.axial },
        }
    }

    fn evaluate(&self, s: &State) -> Option<Evaluation> {
        let num = &self.numbering;
        let x = &self.layout.x;
        let mut gx = vec![0.0; num.nodes.len()];
        let mut gz = vec![0.0; num.nodes.len()];
        let spec = &self.design.dropper;
        for (d, link) in num.links.iter().enumerate() {
            let half_weight = 0.5 * spec.mass_per_length * GRAVITY * s.dropper_l0[d];
            let force = self.truss.two_sided(s.z[link.top] - s.z[link.bottom], s.dropper_l0[d]).force;
            gz[link.bottom] += force - half_weight - spec.clamp_mass_contact * GRAVITY;
            gz[link.top] += -force - half_weight - spec.clamp_mass_messenger * GRAVITY;
        }
        for &k in &self.layout.supports {
            gz[num.cw[k]] -= self.design.steady_arm.mass * GRAVITY;
        }
        for &(k, mass) in &self.layout.point_masses {
            gz[num.cw[k]] -= mass * GRAVITY;
        }
        let mut elements = Vec::with_capacity(num.elements.len());
        for (e, el) in num.elements.iter().enumerate() {
            let cable = self.cables[el.wire];
            let (ni, nj) = (&num.nodes[el.i], &num.nodes[el.j]);
            let (lx, lz) = (x[nj.station] - x[ni.station], s.z[el.j] - s.z[el.i]);
            let l0 = s.l0[e];
            if l0.is_nan() || l0 <= 0.0 {
                return None;
            }
            let f = cable.forces(lx, lz, l0, s.forces[e]).ok()?;
            gx[el.i] -= f.f1;
            gz[el.i] -= f.f3;
            gx[el.j] += f.f1;
            gz[el.j] += f.f3 - cable.w * l0;
            elements.push(f);
        }
        let mut residual = vec![0.0; num.n];
        let mut largest: f64 = 0.0;
        for (id, node) in num.nodes.iter().enumerate() {
            for (row, g) in [(node.fx, gx[id]), (node.fz, gz[id])] {
                if let Some(r) = row {
                    residual[r] = g;
                    largest = largest.max(g.abs());
                }
            }
        }
        for (el, f) in num.elements.iter().zip(&elements) {
            if let Some(r) = el.tension {
                let t = f.tension_i() - self.tension[el.wire];
                residual[r] = t;
                largest = largest.max(t.abs());
            }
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
        let spec = &self.design.dropper;
        for (el, f) in num.elements.iter().zip(&ev.elements) {
            let (ni, nj) = (&num.nodes[el.i], &num.nodes[el.j]);
            // Forces on node I: -(f1, f3); on node J: (f1, f3 - w l0); d(f1, f3) = k[:, 1] (dzJ - dzI) + k_l dl0.
            for (row, sign, comp) in [(ni.fx, -1.0, 0usize), (ni.fz, -1.0, 1), (nj.fx, 1.0, 0), (nj.fz, 1.0, 1)] {
                let Some(row) = row else { continue };
                if let Some(c) = nj.z {
                    entries.push((row, c, sign * f.k[comp][1]));
                }
                if let Some(c) = ni.z {
                    entries.push((row, c, -sign * f.k[comp][1]));
                }
                let own_weight = if sign > 0.0 && comp == 1 { -self.cables[el.wire].w } else { 0.0 };
                entries.push((row, el.l0, sign * f.k_l[comp] + own_weight));
            }
            if let Some(row) = el.tension {
                let t = f.tension_i();
                let (a, b) = (f.f1 / t, f.f3 / t);
                if let Some(c) = nj.z {
                    entries.push((row, c, a * f.k[0][1] + b * f.k[1][1]));
                }
                if let Some(c) = ni.z {
                    entries.push((row, c, -(a * f.k[0][1] + b * f.k[1][1])));
                }
                entries.push((row, el.l0, a * f.k_l[0] + b * f.k_l[1]));
            }
        }
        for (d, link) in num.links.iter().enumerate() {
            let t = self.truss.two_sided(s.z[link.top] - s.z[link.bottom], s.dropper_l0[d]);
            let half_weight = 0.5 * spec.mass_per_length * GRAVITY;
            let (bottom, top) = (&num.nodes[link.bottom], &num.nodes[link.top]);
            // Force on the bottom node +N, on the top node -N; N grows with z_top - z_bottom.
            for (row, sign) in [(bottom.fz, 1.0), (top.fz, -1.0)] {
                let Some(row) = row else { continue };
                entries.push((row, link.l0, sign * t.d_unstrained - half_weight));
                if let Some(c) = top.z {
                    entries.push((row, c, sign * t.d_length));
                }
                if let Some(c) = bottom.z {
                    entries.push((row, c, -sign * t.d_length));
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
        for (id, node) in num.nodes.iter().enumerate() {
            if let Some(c) = node.z {
                t.z[id] += step * delta[c];
            }
        }
        for (e, el) in num.elements.iter().enumerate() {
            t.l0[e] += step * delta[el.l0];
            t.forces[e] = (ev.elements[e].f1, ev.elements[e].f3);
        }
        for (d, link) in num.links.iter().enumerate() {
            t.dropper_l0[d] += step * delta[link.l0];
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
/// under the weight of both wires, stitch wires straight between their clamps, every element at its design
/// tension.
fn initial_state(p: &Problem, targets: &[Option<f64>]) -> State {
    let (layout, design, num) = (p.layout, p.design, &p.numbering);
    let k_max = layout.stations();
    let x = &layout.x;
    let mut z = vec![0.0; num.nodes.len()];
    let fixed: Vec<usize> = (0..k_max).filter(|&k| targets[k].is_some()).collect();
    for pair in fixed.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let (za, zb) = (targets[a].unwrap(), targets[b].unwrap());
        for k in a..=b {
            let u = (x[k] - x[a]) / (x[b] - x[a]);
            let sag = p.cables[CW].w * (x[k] - x[a]) * (x[b] - x[k]) / (2.0 * p.tension[CW]);
            z[num.cw[k]] = za + u * (zb - za) - sag;
        }
    }
    let top = design.contact_wire_height + design.encumbrance;
    let load = p.cables[CW].w + p.cables[MW].w;
    for pair in layout.supports.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        for k in a..=b {
            z[num.mw[k]] = top - load * (x[k] - x[a]) * (x[b] - x[k]) / (2.0 * p.tension[MW]);
        }
    }
    for (site, nodes) in layout.stitches.iter().zip(&num.stitch_nodes) {
        let (za, zb) = (z[num.mw[site.first]], z[num.mw[site.last]]);
        for (offset, &id) in nodes.iter().enumerate().skip(1).take(nodes.len().saturating_sub(2)) {
            let k = site.first + offset;
            let u = (x[k] - x[site.first]) / (x[site.last] - x[site.first]);
            z[id] = za + u * (zb - za);
        }
    }
    let mut l0 = Vec::with_capacity(num.elements.len());
    let mut forces = Vec::with_capacity(num.elements.len());
    for el in &num.elements {
        let cable = p.cables[el.wire];
        let (lx, lz) = (x[num.nodes[el.j].station] - x[num.nodes[el.i].station], z[el.j] - z[el.i]);
        let length = lx.hypot(lz) / (1.0 + p.tension[el.wire] / cable.ea);
        l0.push(length);
        forces.push(cable.straight_guess(lx, lz, length, p.tension[el.wire]));
    }
    let spacing = design.length() / (layout.droppers.len().max(1)) as f64;
    let dropper_l0 = num
        .links
        .iter()
        .map(|link| {
            let l = z[link.top] - z[link.bottom];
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
    let problem = Problem::new(design, &layout);
    let mut state = initial_state(&problem, &targets);
    let not_converged = |iterations, residual_n| TcudError::NoConvergence { iterations, residual_n };
    let mut ev = problem.evaluate(&state).ok_or(TcudError::BadFirstIterate)?;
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
            .map_err(|_| TcudError::SingularJacobian { iteration: iterations, residual_n: ev.largest_force_n })?;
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
                _ if step < 1e-3 => {
                    return Err(TcudError::LineSearch { iteration: iterations, residual_n: ev.largest_force_n })
                }
                _ => step *= 0.5,
            }
        }
    }
    let height_error_m = targets
        .iter()
        .zip(&problem.numbering.cw)
        .filter_map(|(t, &n)| t.map(|t| (t - state.z[n]).abs()))
        .fold(0.0, f64::max);
    let info = TcudInfo { iterations, residual_n: ev.largest_force_n, height_error_m };
    finish(&problem, state, ev, info)
}

fn finish(p: &Problem, s: State, ev: Evaluation, info: TcudInfo) -> Result<Shape, TcudError> {
    let (layout, num) = (p.layout, &p.numbering);
    let mut droppers = Vec::with_capacity(layout.droppers.len());
    for ((d, site), link) in layout.droppers.iter().enumerate().zip(&num.links) {
        let length = s.z[link.top] - s.z[link.bottom];
        let DropperSite { span, index, x, .. } = *site;
        if !(length > 0.0 && s.dropper_l0[d] > 0.0) {
            return Err(TcudError::DropperTooShort { span, index, x, length });
        }
        let force = p.truss.two_sided(length, s.dropper_l0[d]).force;
        if force <= 0.0 {
            return Err(TcudError::DropperInCompression { span, index, x, force });
        }
        let stitch = layout.stitch_over(site.station);
        droppers.push(DropperState {
            site: *site,
            unstrained_length: s.dropper_l0[d],
            loaded_length: length,
            force,
            stitch,
        });
    }
    let elements = |w: usize| -> Vec<ElementState> {
        num.wire_elements[w]
            .iter()
            .map(|&e| ElementState::new(ev.elements[e].f1, ev.elements[e].f3, s.l0[e], p.cables[w].w))
            .collect()
    };
    let reactions = layout
        .supports
        .iter()
        .map(|&k| SupportReaction {
            station: k,
            x: layout.x[k],
            messenger_vertical: -ev.gz[num.mw[k]],
            contact_vertical: -ev.gz[num.cw[k]],
            messenger_horizontal: -ev.gx[num.mw[k]],
            contact_horizontal: -ev.gx[num.cw[k]],
        })
        .collect();
    let stitch_elements = elements(ST);
    let mut offset = 0;
    let stitches = layout
        .stitches
        .iter()
        .zip(&num.stitch_nodes)
        .map(|(site, nodes)| {
            let count = site.last - site.first;
            let state = StitchState {
                support: site.support,
                first_station: site.first,
                z: nodes.iter().map(|&n| s.z[n]).collect(),
                elements: stitch_elements[offset..offset + count].to_vec(),
            };
            offset += count;
            state
        })
        .collect();
    Ok(Shape {
        layout: layout.clone(),
        contact_z: num.cw.iter().map(|&n| s.z[n]).collect(),
        messenger_z: num.mw.iter().map(|&n| s.z[n]).collect(),
        contact: elements(CW),
        messenger: elements(MW),
        droppers,
        stitches,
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
        check_jacobian(small());
        let mut stitched = small();
        stitched.stitch = Some(crate::catenary::Stitch {
            length: 18.0,
            wire: crate::catenary::Wire { mass_per_length: 0.31, ea: 3.9e6, ei: 0.0, tension: 2800.0 },
        });
        check_jacobian(stitched);
    }

    fn check_jacobian(d: CatenaryDesign) {
        let layout = Layout::new(&d);
        let mut irr = Irregularity::none(&layout);
        irr.droppers.iter_mut().enumerate().for_each(|(i, z)| *z = 0.01 * (i as f64 * 0.9).sin());
        let t = targets(&d, &layout, &irr).unwrap();
        let p = Problem::new(&d, &layout);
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
