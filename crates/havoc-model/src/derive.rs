//! Derivation of the linear equations of motion.
//!
//! Coordinates are the DOFs q followed by the input motion x0 (index n). Each
//! point's position is expanded to second order in them from the exact planar
//! kinematics: a body point moves as r = r_c + R(θ0 + θ) p, so its Jacobian
//! column for θ is R'(θ0) p and its second derivative is −R(θ0) p. The
//! matrices are the Hessians of the energies at the posture:
//!
//! - kinetic: ½ m |ṙ_c|² + ½ I θ̇² gives M;
//! - an element whose stretch is s = d·(r_b − r_a) (d fixed at the posture;
//!   its ends coincide and it is unstressed there) stores ½ k s² and
//!   dissipates ½ c ṡ², giving k g gᵀ and c g gᵀ with g = ∇s;
//! - a dead load F at a point has potential −F·r, whose Hessian −F·∇²r is the
//!   geometric stiffness: for a body point it adds F·(R(θ0) p) on θ–θ.
//!
//! Splitting the (n+1)-square matrices gives M, C, K and the base coupling
//! kb = −K[q, x0], cb = −C[q, x0] in M q'' + C q' + K q = kb x0 + cb x0', and the input's
//! own kbb = K[x0, x0], cbb = C[x0, x0], mbb = M[x0, x0] (the masses it carries): the force it
//! exerts is kbb x0 + cbb x0' + mbb x0'' − kbᵀq − cbᵀq'.

use std::ops::{Add, Mul, Neg, Sub};

use crate::expr::{Expr, Func};
use crate::model::{
    Along, Axis, Coupling, Direction, DofKind, Element, ForceItem, Measured, Model, Motion, Point,
    Term,
};
use crate::sparse::SymSparse;

/// The derived equations, symbolic in the model's parameters.
#[derive(Clone, Debug)]
pub struct Equations {
    /// DOF names, in order.
    pub dofs: Vec<String>,
    /// The parameter names the expressions refer to (by index).
    pub params: Vec<String>,
    /// Mass matrix (n × n, symmetric; its structural nonzeros).
    pub m: SymSparse<Expr>,
    /// Damping matrix.
    pub c: SymSparse<Expr>,
    /// Stiffness matrix (with the preload's geometric stiffness).
    pub k: SymSparse<Expr>,
    /// Stiffness coupling of each DOF to the input motion.
    pub kb: Vec<Expr>,
    /// Damping coupling of each DOF to the input motion.
    pub cb: Vec<Expr>,
    /// The input's own stiffness (for the driving-point force).
    pub kbb: Expr,
    /// The input's own damping.
    pub cbb: Expr,
    /// The input's own mass: the masses it carries (`mass NAME = VALUE on INPUT;`).
    pub mbb: Expr,
    /// The outputs: name and what they are over. Each is the sum of its terms
    /// ([`Equations::output_terms`]).
    pub outputs: Vec<OutputForm>,
    /// The outputs' terms, by output and within one by order.
    pub output_terms: Vec<OutputTerm>,
    /// For a force input, the motion of the point it acts on along it, over the DOFs (the
    /// driving point's motion per unit force); `None` for a prescribed motion.
    pub drive_point: Option<Vec<Expr>>,
    /// The input's force as a balance of momentum, nothing cancelling at low frequency
    /// (see [`ForceRow`]).
    pub force: ForceRow,
    /// Which DOFs have no mass (junction nodes).
    pub massless: Vec<bool>,
}

/// A declared output: its name and the order of the input's motion it is over.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputForm {
    /// Its name.
    pub name: String,
    /// 0: over the input's displacement (or a force input's force), 1 its velocity, 2 its
    /// acceleration.
    pub over: u8,
}

/// One term of an output: the `order`-th time derivative of row·q + offset·x0, per unit input
/// (x0 the input's motion; for a force input, offset is 0 and q is per unit force). In the
/// frequency domain the term is (iω)^(order − over) (row·q + offset), `over` its output's.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputTerm {
    /// The output it belongs to.
    pub output: usize,
    /// The time derivative's order: 0 for a displacement or a spring's force, 1 for a
    /// velocity or a damper's force, 2 for an acceleration or an inertia.
    pub order: u8,
    /// Coefficients over the DOFs.
    pub row: Vec<Expr>,
    /// The input's own coefficient.
    pub offset: Expr,
}

/// The output terms' outputs, orders and powers of iω ([`Evaluated::term_output`] and its
/// neighbours), which do not depend on the parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct TermShape {
    /// Each term's output.
    pub output: Vec<usize>,
    /// Each term's time-derivative order.
    pub order: Vec<u8>,
    /// Each term's power of iω.
    pub power: Vec<i8>,
}

/// (iω)^power for a power in −2..=2: the factor a term of an output takes.
pub fn jw_power(omega: f64, power: i8) -> havoc_core::Complex64 {
    use havoc_core::Complex64 as C;
    match power {
        0 => C::new(1.0, 0.0),
        1 => C::new(0.0, omega),
        2 => C::new(-omega * omega, 0.0),
        -1 => C::new(0.0, -1.0 / omega),
        -2 => C::new(-1.0 / (omega * omega), 0.0),
        p => C::new(0.0, omega).powi(p as i32),
    }
}

/// The force the input exerts, per unit input motion, as
/// F = Σⱼ (k_j + iω c_j − ω² m_j) yⱼ over y = (q, x0 = 1): entries of (K, C, M)·R over the
/// extended coordinates, R the rigid translation of everything (the input included) along
/// the input's axis. Since the equations of motion are Z y = (0, …, 0, F), Rᵀ Z y = F: the
/// input's force is the inertia of what moves along its axis plus the forces the elements
/// to the ground carry. The elements between moving points store nothing under R, so their
/// terms are exact zeros: for a model free along the input, F = −ω² Σ m r·x, with no
/// difference of large terms as in kbb − kbᵀx at low frequency (an apparent mass of exactly 0
/// instead of the body's mass at 1e-8 Hz).
#[derive(Clone, Debug)]
pub struct ForceRow {
    /// Stiffness terms (n + 1: the DOFs, then the input).
    pub k: Vec<Expr>,
    /// Damping terms.
    pub c: Vec<Expr>,
    /// Inertia terms.
    pub m: Vec<Expr>,
}

impl ForceRow {
    /// The same force written the plain way, F = (kbb − ω² mbb + iω cbb) − Σ (kb + iω cb)ⱼ xⱼ:
    /// terms only for the DOFs the input couples to, so cheaper than the balance of momentum
    /// where many masses move along the input; it cancels at low frequency by the ratio of
    /// the input's own stiffness to the static stiffness F(0), which is bounded only for a
    /// model the ground holds.
    pub fn plain(eqs: &Equations) -> ForceRow {
        let n = eqs.n();
        let row = |coupling: &[Expr], own: &Expr| -> Vec<Expr> {
            coupling
                .iter()
                .map(|e| Expr::neg(e.clone()))
                .chain([own.clone()])
                .collect()
        };
        ForceRow {
            k: row(&eqs.kb, &eqs.kbb),
            c: row(&eqs.cb, &eqs.cbb),
            m: vec![Expr::ZERO; n]
                .into_iter()
                .chain([eqs.mbb.clone()])
                .collect(),
        }
    }

    /// The row generated solvers use: the balance of momentum for a model free along the
    /// input (the plain form's error grows without bound as ω → 0 there), the plain form for
    /// a model the ground holds (its error stays within ε·|kbb|/|F(0)|, and it has fewer
    /// terms: 582 against 612 flops per point on hand8_isolator_dva).
    pub fn for_codegen(eqs: &Equations) -> ForceRow {
        if eqs.force.is_free() {
            eqs.force.clone()
        } else {
            ForceRow::plain(eqs)
        }
    }

    /// Whether nothing holds the model along the input's axis but the input (no element to
    /// the ground takes force along it): then F = −ω²(…) and F/(−ω²), the apparent mass,
    /// has a limit at 0 Hz.
    pub fn is_free(&self) -> bool {
        self.k.iter().chain(&self.c).all(Expr::is_zero)
    }
}

impl Equations {
    /// The equations with parameter `from` tied to `to`: every use of `from` reads `to`,
    /// so that derivatives with respect to `to` include `from`'s share.
    pub fn with_param_as(&self, from: usize, to: usize) -> Equations {
        let one = |e: &Expr| e.with_param_as(from, to);
        let matrix = |m: &SymSparse<Expr>| m.map(one);
        Equations {
            dofs: self.dofs.clone(),
            params: self.params.clone(),
            m: matrix(&self.m),
            c: matrix(&self.c),
            k: matrix(&self.k),
            kb: self.kb.iter().map(one).collect(),
            cb: self.cb.iter().map(one).collect(),
            kbb: one(&self.kbb),
            cbb: one(&self.cbb),
            mbb: one(&self.mbb),
            outputs: self.outputs.clone(),
            output_terms: self
                .output_terms
                .iter()
                .map(|t| OutputTerm {
                    row: t.row.iter().map(one).collect(),
                    offset: one(&t.offset),
                    ..t.clone()
                })
                .collect(),
            drive_point: self
                .drive_point
                .as_ref()
                .map(|row| row.iter().map(one).collect()),
            force: ForceRow {
                k: self.force.k.iter().map(one).collect(),
                c: self.force.c.iter().map(one).collect(),
                m: self.force.m.iter().map(one).collect(),
            },
            massless: self.massless.clone(),
        }
    }
}

type Vec2 = [Expr; 2];

/// A point's position to second order: sparse Jacobian columns and the θθ term.
struct PointKin {
    jac: Vec<(usize, Vec2)>,
    /// (θ index, second derivative of the position with respect to θ).
    hess: Option<(usize, Vec2)>,
}

fn cos(e: &Expr) -> Expr {
    Expr::call(Func::Cos, e.clone())
}

fn sin(e: &Expr) -> Expr {
    Expr::call(Func::Sin, e.clone())
}

fn dot(a: &Vec2, b: &Vec2) -> Expr {
    Expr::add(
        Expr::mul(a[0].clone(), b[0].clone()),
        Expr::mul(a[1].clone(), b[1].clone()),
    )
}

fn unit_x() -> Vec2 {
    [Expr::ONE, Expr::ZERO]
}

fn unit_y() -> Vec2 {
    [Expr::ZERO, Expr::ONE]
}

/// A body point's offset from the centre of mass in the world frame at the posture.
fn world_offset(model: &Model, b: usize, p: usize) -> Vec2 {
    let body = &model.bodies[b];
    let (_, along, across) = &body.points[p];
    let (c, s) = (cos(&body.axis), sin(&body.axis));
    [
        Expr::sub(
            Expr::mul(along.clone(), c.clone()),
            Expr::mul(across.clone(), s.clone()),
        ),
        Expr::add(Expr::mul(along.clone(), s), Expr::mul(across.clone(), c)),
    ]
}

fn kinematics(model: &Model, point: Point, n: usize) -> PointKin {
    let axis_vec = |a: Axis| if a == Axis::X { unit_x() } else { unit_y() };
    match point {
        Point::Ground => PointKin {
            jac: vec![],
            hess: None,
        },
        Point::Input => PointKin {
            jac: vec![(n, input_direction(model))],
            hess: None,
        },
        Point::Dof(i) => {
            let a = match model.dofs[i].kind {
                DofKind::Mass(a) | DofKind::Node(a) => a,
                _ => Axis::X,
            };
            PointKin {
                jac: vec![(i, axis_vec(a))],
                hess: None,
            }
        }
        Point::BodyCentre(b) => {
            let d = model.bodies[b].dofs;
            PointKin {
                jac: vec![(d[0], unit_x()), (d[1], unit_y())],
                hess: None,
            }
        }
        Point::BodyPoint(b, p) => {
            let d = model.bodies[b].dofs;
            let w = world_offset(model, b, p);
            PointKin {
                jac: vec![
                    (d[0], unit_x()),
                    (d[1], unit_y()),
                    (d[2], [Expr::neg(w[1].clone()), w[0].clone()]),
                ],
                hess: Some((d[2], [Expr::neg(w[0].clone()), Expr::neg(w[1].clone())])),
            }
        }
    }
}

/// The unit vector the input moves along (x where there is no input).
fn input_direction(model: &Model) -> Vec2 {
    match model.input.as_ref().map(|i| i.along) {
        None | Some(Along::Axis(Axis::X)) => unit_x(),
        Some(Along::Axis(Axis::Y)) => unit_y(),
        Some(Along::Angle(a)) => {
            // A multiple of 90° (−x, −y) exactly: cos(π) is −1 but sin(π) is 1.2e-16.
            let exact = |v: f64| {
                if v.abs() < 1e-15 {
                    0.0
                } else if (v.abs() - 1.0).abs() < 1e-15 {
                    v.signum()
                } else {
                    v
                }
            };
            [Expr::Const(exact(a.cos())), Expr::Const(exact(a.sin()))]
        }
    }
}

fn direction(model: &Model, d: Direction) -> Vec2 {
    match d {
        Direction::X => unit_x(),
        Direction::Y => unit_y(),
        Direction::Along(b) => {
            let a = &model.bodies[b].axis;
            [cos(a), sin(a)]
        }
        Direction::Across(b) => {
            let a = &model.bodies[b].axis;
            [Expr::neg(sin(a)), cos(a)]
        }
    }
}

/// Symmetric accumulator over the extended coordinates: the terms of the upper triangle's
/// structural nonzeros only (a model's entries are few per row).
struct SymMatrix {
    size: usize,
    terms: std::collections::HashMap<(usize, usize), Vec<Expr>>,
}

impl SymMatrix {
    fn new(size: usize) -> SymMatrix {
        SymMatrix {
            size,
            terms: std::collections::HashMap::new(),
        }
    }

    /// Adds w · g gᵀ for a sparse gradient g.
    fn add_outer(&mut self, weight: &Expr, g: &[(usize, Expr)]) {
        for (i, gi) in g {
            for (j, gj) in g {
                if i <= j {
                    self.terms.entry((*i, *j)).or_default().push(Expr::product([
                        weight.clone(),
                        gi.clone(),
                        gj.clone(),
                    ]));
                }
            }
        }
    }

    fn add(&mut self, i: usize, j: usize, e: Expr) {
        let (i, j) = if i <= j { (i, j) } else { (j, i) };
        self.terms.entry((i, j)).or_default().push(e);
    }

    /// Sums the terms of each position, keeping those that are not exactly zero, and splits
    /// the extended matrix at the input's coordinate (the last): the DOFs' block, the
    /// column coupling them to the input, and the input's own entry.
    fn finish(self) -> (SymSparse<Expr>, Vec<Expr>, Expr) {
        let n = self.size - 1;
        let mut column = vec![Expr::ZERO; n];
        let mut own = Expr::ZERO;
        let mut block = Vec::with_capacity(self.terms.len());
        for ((i, j), terms) in self.terms {
            let e = Expr::sum(terms);
            if e.is_zero() {
                continue;
            }
            match (i == n, j == n) {
                (true, true) => own = e,
                (false, true) => column[i] = e,
                (true, false) => column[j] = e,
                (false, false) => block.push((i, j, e)),
            }
        }
        (SymSparse::from_entries(n, block), column, own)
    }
}

/// The sparse gradient of d·(r_b − r_a).
fn stretch_gradient(a: &PointKin, b: &PointKin, d: &Vec2) -> Vec<(usize, Expr)> {
    let mut g: Vec<(usize, Expr)> = Vec::new();
    let mut push = |idx: usize, e: Expr| {
        if let Some(slot) = g.iter_mut().find(|(i, _)| *i == idx) {
            slot.1 = Expr::add(slot.1.clone(), e);
        } else {
            g.push((idx, e));
        }
    };
    for (idx, col) in &b.jac {
        push(*idx, dot(d, col));
    }
    for (idx, col) in &a.jac {
        push(*idx, Expr::neg(dot(d, col)));
    }
    g.retain(|(_, e)| !e.is_zero());
    g
}

/// The sparse gradient of an element's stretch (or twist) over the extended coordinates.
fn element_gradient(model: &Model, e: &Element, n: usize) -> Vec<(usize, Expr)> {
    match e.coupling {
        Coupling::Linear(a, b, d) => {
            let ka = kinematics(model, a, n);
            let kb = kinematics(model, b, n);
            stretch_gradient(&ka, &kb, &direction(model, d))
        }
        Coupling::Torsion(a, b) => {
            let mut g = Vec::new();
            if let Some(b) = b {
                g.push((model.bodies[b].dofs[2], Expr::ONE));
            }
            if let Some(a) = a {
                g.push((model.bodies[a].dofs[2], Expr::Const(-1.0)));
            }
            g
        }
    }
}

/// Derives the equations of motion of a checked model.
pub fn derive(model: &Model) -> Equations {
    let n = model.dofs.len();
    let size = n + 1;
    let mut m = SymMatrix::new(size);
    let mut c = SymMatrix::new(size);
    let mut k = SymMatrix::new(size);

    for (i, dof) in model.dofs.iter().enumerate() {
        if let Some(mass) = &dof.mass {
            m.add(i, i, mass.clone());
        }
    }
    // A mass carried by the input moves as x0: its inertia is the input's own (its
    // coordinate is x0 alone, so it couples to no DOF through M).
    for carried in &model.input_masses {
        m.add(n, n, carried.mass.clone());
    }
    for body in &model.bodies {
        let [x, y, r] = body.dofs;
        m.add(x, x, body.mass.clone());
        m.add(y, y, body.mass.clone());
        m.add(r, r, body.inertia.clone());
    }

    // The rigid translation along the input's direction (see `ForceRow`): a coordinate along
    // x moves by the direction's x component, one along y by its y component (exactly 1 or 0
    // for an input along an axis).
    let [ux, uy] = input_direction(model);
    let mut rigid = vec![Expr::ZERO; size];
    rigid[n] = Expr::ONE;
    for (i, dof) in model.dofs.iter().enumerate() {
        rigid[i] = match dof.kind {
            DofKind::Mass(Axis::X) | DofKind::Node(Axis::X) | DofKind::BodyX(_) => ux.clone(),
            DofKind::Mass(Axis::Y) | DofKind::Node(Axis::Y) | DofKind::BodyY(_) => uy.clone(),
            DofKind::BodyRot(_) => Expr::ZERO,
        };
    }
    let mut force_k: Vec<Vec<Expr>> = vec![Vec::new(); size];
    let mut force_c: Vec<Vec<Expr>> = vec![Vec::new(); size];
    let mut force_m: Vec<Vec<Expr>> = vec![Vec::new(); size];
    for (i, dof) in model.dofs.iter().enumerate() {
        if let Some(mass) = &dof.mass {
            force_m[i].push(Expr::mul(mass.clone(), rigid[i].clone()));
        }
    }
    for body in &model.bodies {
        let [x, y, _] = body.dofs;
        force_m[x].push(Expr::mul(body.mass.clone(), rigid[x].clone()));
        force_m[y].push(Expr::mul(body.mass.clone(), rigid[y].clone()));
    }
    for carried in &model.input_masses {
        force_m[n].push(carried.mass.clone());
    }

    for e in &model.elements {
        let g = element_gradient(model, e, n);
        if let Some(kv) = &e.k {
            k.add_outer(kv, &g);
        }
        if let Some(cv) = &e.c {
            c.add_outer(cv, &g);
        }
        // The element's stretch under the rigid translation: zero unless it holds a point
        // to the ground (an exact zero of the simplifier otherwise).
        let stretch = Expr::sum(
            g.iter()
                .map(|(idx, gi)| Expr::mul(gi.clone(), rigid[*idx].clone())),
        );
        if !stretch.is_zero() {
            for (idx, gi) in &g {
                let share = Expr::mul(gi.clone(), stretch.clone());
                if let Some(kv) = &e.k {
                    force_k[*idx].push(Expr::mul(kv.clone(), share.clone()));
                }
                if let Some(cv) = &e.c {
                    force_c[*idx].push(Expr::mul(cv.clone(), share));
                }
            }
        }
    }
    let finish =
        |terms: Vec<Vec<Expr>>| -> Vec<Expr> { terms.into_iter().map(Expr::sum).collect() };
    let force = ForceRow {
        k: finish(force_k),
        c: finish(force_c),
        m: finish(force_m),
    };

    for p in &model.preloads {
        for f in &p.forces {
            let kin = kinematics(model, f.point, n);
            if let Some((theta, h)) = kin.hess {
                let force =
                    direction(model, f.direction).map(|comp| Expr::mul(f.magnitude.clone(), comp));
                // Hessian of −F·r(q): −F·∂²r/∂θ².
                k.add(theta, theta, Expr::neg(dot(&force, &h)));
            }
        }
    }

    let (m, m_input, mbb) = m.finish();
    let (c, c_input, cbb) = c.finish();
    let (k, k_input, kbb) = k.finish();
    // kb = −K[q, x0], cb = −C[q, x0]; no mass couples a DOF to the input (a carried mass
    // moves as x0 alone), so M's column is empty.
    debug_assert!(m_input.iter().all(Expr::is_zero));
    let coupling = |column: Vec<Expr>| -> Vec<Expr> { column.into_iter().map(Expr::neg).collect() };

    // A motion's coefficients over the DOFs, added to `row` with `sign`.
    let add_motion = |row: &mut Vec<Expr>, motion: Motion, sign: f64| match motion {
        Motion::Dof(i) => row[i] = Expr::add(row[i].clone(), Expr::Const(sign)),
        Motion::BodyPoint(b, p, axis) => {
            let kin = kinematics(model, Point::BodyPoint(b, p), n);
            let d = if axis == Axis::X { unit_x() } else { unit_y() };
            for (idx, col) in kin.jac {
                row[idx] = Expr::add(
                    row[idx].clone(),
                    Expr::mul(Expr::Const(sign), dot(&d, &col)),
                );
            }
        }
    };
    let mut output_terms = Vec::new();
    for (o, out) in model.outputs.iter().enumerate() {
        // Terms by order: the DOFs' coefficients and the input's own.
        let mut by_order: [Option<(Vec<Expr>, Expr)>; 3] = [None, None, None];
        let mut add = |order: u8, idx: usize, e: Expr| {
            let (row, offset) =
                by_order[order as usize].get_or_insert_with(|| (vec![Expr::ZERO; n], Expr::ZERO));
            let slot = if idx == n { offset } else { &mut row[idx] };
            *slot = Expr::add(slot.clone(), e);
        };
        match &out.measure {
            Measured::Motion {
                rate,
                motion,
                minus,
            } => {
                let mut row = vec![Expr::ZERO; n];
                // A relative motion A − B: the input's own motion is 1 per unit of itself, an
                // offset of the output rather than a coefficient of a DOF.
                let mut offset = 0.0;
                let terms = std::iter::once((*motion, 1.0)).chain(minus.map(|m| (m, -1.0)));
                for (term, sign) in terms {
                    match term {
                        Term::Motion(motion) => add_motion(&mut row, motion, sign),
                        Term::Input => offset += sign,
                    }
                }
                by_order[*rate as usize] = Some((row, Expr::Const(offset)));
            }
            Measured::Force(items) => {
                for item in items {
                    match *item {
                        ForceItem::Element(e) => {
                            let el = &model.elements[e];
                            // The force on the second end along the element's direction is
                            // −k s − c ṡ for its stretch s = g·y.
                            for (idx, gi) in element_gradient(model, el, n) {
                                if let Some(kv) = &el.k {
                                    add(0, idx, Expr::neg(Expr::mul(kv.clone(), gi.clone())));
                                }
                                if let Some(cv) = &el.c {
                                    add(1, idx, Expr::neg(Expr::mul(cv.clone(), gi)));
                                }
                            }
                        }
                        ForceItem::Mass(d) => {
                            let mass = match model.dofs[d].kind {
                                DofKind::BodyX(b) | DofKind::BodyY(b) => {
                                    model.bodies[b].mass.clone()
                                }
                                DofKind::BodyRot(b) => model.bodies[b].inertia.clone(),
                                _ => model.dofs[d].mass.clone().unwrap_or(Expr::ZERO),
                            };
                            add(2, d, mass);
                        }
                        ForceItem::InputMass(k) => add(2, n, model.input_masses[k].mass.clone()),
                    }
                }
            }
        }
        for (order, term) in by_order.into_iter().enumerate() {
            if let Some((row, offset)) = term {
                output_terms.push(OutputTerm {
                    output: o,
                    order: order as u8,
                    row,
                    offset,
                });
            }
        }
    }
    let outputs = model
        .outputs
        .iter()
        .map(|o| OutputForm {
            name: o.name.clone(),
            over: o.over,
        })
        .collect();

    // A force input: the generalised force of a unit force at its point along its direction
    // is the right-hand side (constant in ω: as kb with cb = 0), and the point's motion along
    // it is the driving point's.
    let (kb, cb, drive_point, force) = match model.input.as_ref().and_then(|i| i.force_at) {
        None => (coupling(k_input), coupling(c_input), None, force),
        Some(point) => {
            let d = input_direction(model);
            let mut row = vec![Expr::ZERO; n];
            for (idx, col) in kinematics(model, point, n).jac {
                if idx < n {
                    row[idx] = Expr::add(row[idx].clone(), dot(&d, &col));
                }
            }
            let none = || vec![Expr::ZERO; size];
            (
                row.clone(),
                vec![Expr::ZERO; n],
                Some(row),
                ForceRow {
                    k: none(),
                    c: none(),
                    m: none(),
                },
            )
        }
    };

    Equations {
        dofs: model.dof_names(),
        params: model.param_names(),
        kb,
        cb,
        kbb,
        cbb,
        mbb,
        m,
        c,
        k,
        outputs,
        output_terms,
        drive_point,
        force,
        massless: (0..n).map(|i| model.is_massless(i)).collect(),
    }
}

/// Numeric equations at one parameter set (SI): the matrices' structural nonzeros, the
/// vectors and output rows dense.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluated {
    /// Number of DOFs.
    pub n: usize,
    /// Mass matrix, on [`Equations::m`]'s pattern.
    pub m: SymSparse<f64>,
    /// Damping matrix.
    pub c: SymSparse<f64>,
    /// Stiffness matrix.
    pub k: SymSparse<f64>,
    /// Stiffness coupling to the input.
    pub kb: Vec<f64>,
    /// Damping coupling to the input.
    pub cb: Vec<f64>,
    /// The input's own stiffness.
    pub kbb: f64,
    /// The input's own damping.
    pub cbb: f64,
    /// The input's own mass (the masses it carries).
    pub mbb: f64,
    /// Number of outputs.
    pub n_outputs: usize,
    /// The output terms' coefficient rows, row-major (terms × n; see [`OutputTerm`]).
    pub term_rows: Vec<f64>,
    /// Each term's input coefficient.
    pub term_offsets: Vec<f64>,
    /// Each term's output.
    pub term_output: Vec<usize>,
    /// Each term's time-derivative order ([`OutputTerm::order`]).
    pub term_order: Vec<u8>,
    /// Each term's power of iω in the frequency domain: its order less its output's `over`.
    pub term_power: Vec<i8>,
    /// [`Equations::drive_point`].
    pub drive_point: Option<Vec<f64>>,
    /// [`ForceRow::k`] (n + 1).
    pub force_k: Vec<f64>,
    /// [`ForceRow::c`].
    pub force_c: Vec<f64>,
    /// [`ForceRow::m`].
    pub force_m: Vec<f64>,
}

impl Evaluated {
    /// Becomes a copy of `other`, in the allocations it has (no allocation where both are
    /// of the same equations' layout: a loop over parameter sets).
    pub fn assign_from(&mut self, other: &Evaluated) {
        for (mine, theirs) in [
            (&mut self.m, &other.m),
            (&mut self.c, &other.c),
            (&mut self.k, &other.k),
        ] {
            if mine.shares_pattern(theirs) {
                mine.values_mut().copy_from_slice(theirs.values());
            } else {
                *mine = theirs.clone();
            }
        }
        self.n = other.n;
        self.kb.clone_from(&other.kb);
        self.cb.clone_from(&other.cb);
        (self.kbb, self.cbb, self.mbb) = (other.kbb, other.cbb, other.mbb);
        self.n_outputs = other.n_outputs;
        self.term_rows.clone_from(&other.term_rows);
        self.term_offsets.clone_from(&other.term_offsets);
        self.term_output.clone_from(&other.term_output);
        self.term_order.clone_from(&other.term_order);
        self.term_power.clone_from(&other.term_power);
        self.drive_point.clone_from(&other.drive_point);
        self.force_k.clone_from(&other.force_k);
        self.force_c.clone_from(&other.force_c);
        self.force_m.clone_from(&other.force_m);
    }

    /// Term t's row·x + offset.
    pub fn term_value(&self, t: usize, x: &[havoc_core::Complex64]) -> havoc_core::Complex64 {
        let n = self.n;
        let row = &self.term_rows[t * n..(t + 1) * n];
        let mut v = havoc_core::Complex64::new(0.0, 0.0);
        for (c, xi) in row.iter().zip(x) {
            if *c != 0.0 {
                v += xi * *c;
            }
        }
        // The offset last, as every back end adds it.
        v + self.term_offsets[t]
    }

    /// The outputs at ω from the DOF responses `x` into `out` (one per output).
    pub fn outputs_into(
        &self,
        omega: f64,
        x: &[havoc_core::Complex64],
        out: &mut [havoc_core::Complex64],
    ) {
        out.iter_mut()
            .for_each(|o| *o = havoc_core::Complex64::new(0.0, 0.0));
        for t in 0..self.term_output.len() {
            let v = self.term_value(t, x);
            let p = self.term_power[t];
            out[self.term_output[t]] += if p == 0 { v } else { v * jw_power(omega, p) };
        }
        // Over the input's rate at 0 Hz: no value (NaN, the marker every writer leaves empty),
        // whatever inf or NaN the division gave.
        if omega == 0.0 {
            for (t, &p) in self.term_power.iter().enumerate() {
                if p < 0 {
                    out[self.term_output[t]] = havoc_core::Complex64::new(f64::NAN, f64::NAN);
                }
            }
        }
    }

    /// The input's force per unit input displacement at ω from the DOF responses `x`, by the
    /// balance of momentum ([`ForceRow`]); for a force input, the unit force over the driving
    /// point's motion.
    pub fn input_force(&self, omega: f64, x: &[havoc_core::Complex64]) -> havoc_core::Complex64 {
        let n = self.n;
        if let Some(row) = &self.drive_point {
            let motion: havoc_core::Complex64 = row
                .iter()
                .zip(x)
                .filter(|(c, _)| **c != 0.0)
                .map(|(c, xi)| xi * *c)
                .sum();
            return havoc_core::Complex64::new(1.0, 0.0) / motion;
        }
        let coef = |j: usize| {
            havoc_core::Complex64::new(
                self.force_k[j] - omega * omega * self.force_m[j],
                omega * self.force_c[j],
            )
        };
        let moving: havoc_core::Complex64 = (0..n)
            .filter(|&j| self.force_k[j] != 0.0 || self.force_c[j] != 0.0 || self.force_m[j] != 0.0)
            .map(|j| coef(j) * x[j])
            .sum();
        moving + coef(n)
    }
}

impl Equations {
    /// Number of DOFs.
    pub fn n(&self) -> usize {
        self.dofs.len()
    }

    /// Evaluates every entry at parameter values (SI, in the model's order).
    pub fn evaluate(&self, values: &[f64]) -> Evaluated {
        let numeric = |mat: &SymSparse<Expr>| mat.map(|e| e.eval(values));
        let shape = self.term_shape();
        Evaluated {
            n: self.n(),
            m: numeric(&self.m),
            c: numeric(&self.c),
            k: numeric(&self.k),
            kb: self.kb.iter().map(|e| e.eval(values)).collect(),
            cb: self.cb.iter().map(|e| e.eval(values)).collect(),
            kbb: self.kbb.eval(values),
            cbb: self.cbb.eval(values),
            mbb: self.mbb.eval(values),
            n_outputs: self.outputs.len(),
            term_rows: self
                .output_terms
                .iter()
                .flat_map(|t| t.row.iter().map(|e| e.eval(values)))
                .collect(),
            term_offsets: self
                .output_terms
                .iter()
                .map(|t| t.offset.eval(values))
                .collect(),
            term_output: shape.output,
            term_order: shape.order,
            term_power: shape.power,
            drive_point: self
                .drive_point
                .as_ref()
                .map(|row| row.iter().map(|e| e.eval(values)).collect()),
            force_k: self.force.k.iter().map(|e| e.eval(values)).collect(),
            force_c: self.force.c.iter().map(|e| e.eval(values)).collect(),
            force_m: self.force.m.iter().map(|e| e.eval(values)).collect(),
        }
    }

    /// Which DOFs the input can move: those reached from a DOF with a base
    /// coupling (kb or cb) through structural nonzeros of Z. The others stay
    /// at rest at every frequency, whatever the parameter values.
    pub fn driven(&self) -> Vec<bool> {
        let n = self.n();
        let adjacency = self.adjacency();
        let mut driven: Vec<bool> = (0..n)
            .map(|i| !(self.kb[i].is_zero() && self.cb[i].is_zero()))
            .collect();
        let mut stack: Vec<usize> = (0..n).filter(|&i| driven[i]).collect();
        while let Some(i) = stack.pop() {
            for &j in &adjacency[i] {
                if !driven[j] {
                    driven[j] = true;
                    stack.push(j);
                }
            }
        }
        driven
    }

    /// The outputs that are 0 at every frequency: every DOF they combine is
    /// out of the input's reach (see [`Equations::driven`]).
    pub fn undriven_outputs(&self) -> Vec<usize> {
        let driven = self.driven();
        (0..self.outputs.len())
            .filter(|&o| {
                self.output_terms.iter().filter(|t| t.output == o).all(|t| {
                    t.offset.is_zero() && t.row.iter().zip(&driven).all(|(c, &d)| c.is_zero() || !d)
                })
            })
            .collect()
    }

    /// Whether every output is one term of power 0: a motion over the input's motion (or a
    /// displacement over a force input's force).
    pub fn plain_outputs(&self) -> bool {
        self.output_terms.len() == self.outputs.len()
            && self
                .output_terms
                .iter()
                .enumerate()
                .all(|(t, term)| term.output == t && term.order == self.outputs[t].over)
    }

    /// Each term's power of iω: its order less its output's `over`.
    pub fn term_power(&self, t: usize) -> i8 {
        let term = &self.output_terms[t];
        term.order as i8 - self.outputs[term.output].over as i8
    }

    /// Whether output `o` divides by the input's rate (it is over the input's velocity or
    /// acceleration, past what it measures): it has no value at 0 Hz.
    pub fn output_over_rate(&self, o: usize) -> bool {
        (0..self.output_terms.len())
            .any(|t| self.output_terms[t].output == o && self.term_power(t) < 0)
    }

    /// Every expression of the equations, in one fixed order: M's, C's and K's stored
    /// entries, kb, cb, kbb, cbb, mbb, each output term's row then its offset, the force row's
    /// k, c and m, and the drive point's row if any (the order [`crate::tape::EquationsTape`]
    /// lays its values out in).
    pub fn expressions(&self) -> impl Iterator<Item = &Expr> {
        self.m
            .values()
            .iter()
            .chain(self.c.values())
            .chain(self.k.values())
            .chain(&self.kb)
            .chain(&self.cb)
            .chain([&self.kbb, &self.cbb, &self.mbb])
            .chain(
                self.output_terms
                    .iter()
                    .flat_map(|t| t.row.iter().chain([&t.offset])),
            )
            .chain(
                self.force
                    .k
                    .iter()
                    .chain(&self.force.c)
                    .chain(&self.force.m),
            )
            .chain(self.drive_point.iter().flatten())
    }

    /// What an evaluation carries of the terms beside their values.
    pub fn term_shape(&self) -> TermShape {
        TermShape {
            output: self.output_terms.iter().map(|t| t.output).collect(),
            order: self.output_terms.iter().map(|t| t.order).collect(),
            power: (0..self.output_terms.len())
                .map(|t| self.term_power(t))
                .collect(),
        }
    }

    /// The off-diagonal structural nonzeros of Z(ω) = K − ω²M + iωC: each DOF's
    /// neighbours, ascending.
    pub fn adjacency(&self) -> Vec<Vec<usize>> {
        let mut adjacency = vec![Vec::new(); self.n()];
        for mat in [&self.m, &self.c, &self.k] {
            for (i, j, _) in mat.upper().filter(|(i, j, _)| i != j) {
                adjacency[i].push(j);
                adjacency[j].push(i);
            }
        }
        for nbrs in &mut adjacency {
            nbrs.sort_unstable();
            nbrs.dedup();
        }
        adjacency
    }

    /// Whether Z(ω) has a structural nonzero at (i, j).
    pub fn couples(&self, i: usize, j: usize) -> bool {
        [&self.m, &self.c, &self.k]
            .iter()
            .any(|mat| mat.get(i, j).is_some())
    }
}
