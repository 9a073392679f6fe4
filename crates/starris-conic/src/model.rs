//! The modelling API: variables as handles, affine expressions, constraints and the objective.

use std::ops::{Add, Mul, Neg, Sub};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::ConicError;

/// Identities of models, so that a handle used with another model is refused. (The counter is
/// the crate's only shared state; it carries no data between models.)
static NEXT_MODEL: AtomicU64 = AtomicU64::new(1);

/// A scalar variable of one model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Var {
    pub(crate) model: u64,
    pub(crate) index: usize,
}

/// The domain of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Domain {
    /// Any real number.
    Free,
    /// x ≥ 0.
    NonNegative,
}

/// An affine expression Σ a_j x_j + c in the variables of one model.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Affine {
    /// The model of the variables (None for a constant).
    pub(crate) model: Option<u64>,
    /// Set when variables of two models were combined.
    pub(crate) mixed: bool,
    pub(crate) terms: Vec<(usize, f64)>,
    pub(crate) constant: f64,
}

impl Affine {
    /// The constant `value`.
    pub fn constant(value: f64) -> Affine {
        Affine { constant: value, ..Affine::default() }
    }

    /// Σ coefficient · variable + constant.
    pub fn linear(terms: &[(f64, Var)], constant: f64) -> Affine {
        terms.iter().fold(Affine::constant(constant), |sum, &(a, v)| sum + Affine::from(v) * a)
    }

    fn merge_model(a: (Option<u64>, bool), b: (Option<u64>, bool)) -> (Option<u64>, bool) {
        match (a.0, b.0) {
            (Some(x), Some(y)) if x != y => (Some(x), true),
            (x, y) => (x.or(y), a.1 || b.1),
        }
    }

    /// The constraint `self = other`.
    pub fn equals(self, other: impl Into<Affine>) -> Constraint {
        Constraint::Zero(vec![self - other.into()])
    }

    /// The constraint `self ≤ other`.
    pub fn at_most(self, other: impl Into<Affine>) -> Constraint {
        Constraint::NonNegative(vec![other.into() - self])
    }

    /// The constraint `self ≥ other`.
    pub fn at_least(self, other: impl Into<Affine>) -> Constraint {
        Constraint::NonNegative(vec![self - other.into()])
    }
}

impl From<Var> for Affine {
    fn from(v: Var) -> Affine {
        Affine { model: Some(v.model), mixed: false, terms: vec![(v.index, 1.0)], constant: 0.0 }
    }
}

impl From<f64> for Affine {
    fn from(c: f64) -> Affine {
        Affine::constant(c)
    }
}

impl<T: Into<Affine>> Add<T> for Affine {
    type Output = Affine;
    fn add(mut self, other: T) -> Affine {
        let other = other.into();
        (self.model, self.mixed) =
            Affine::merge_model((self.model, self.mixed), (other.model, other.mixed));
        self.terms.extend(other.terms);
        self.constant += other.constant;
        self
    }
}

impl<T: Into<Affine>> Sub<T> for Affine {
    type Output = Affine;
    fn sub(self, other: T) -> Affine {
        self + (-other.into())
    }
}

impl Neg for Affine {
    type Output = Affine;
    fn neg(self) -> Affine {
        self * -1.0
    }
}

impl Mul<f64> for Affine {
    type Output = Affine;
    fn mul(mut self, c: f64) -> Affine {
        self.terms.iter_mut().for_each(|t| t.1 *= c);
        self.constant *= c;
        self
    }
}

impl<T: Into<Affine>> Add<T> for Var {
    type Output = Affine;
    fn add(self, other: T) -> Affine {
        Affine::from(self) + other
    }
}

impl<T: Into<Affine>> Sub<T> for Var {
    type Output = Affine;
    fn sub(self, other: T) -> Affine {
        Affine::from(self) - other
    }
}

impl Mul<f64> for Var {
    type Output = Affine;
    fn mul(self, c: f64) -> Affine {
        Affine::from(self) * c
    }
}

impl Mul<Var> for f64 {
    type Output = Affine;
    fn mul(self, v: Var) -> Affine {
        Affine::from(v) * self
    }
}

impl Var {
    /// The constraint `self = other`.
    pub fn equals(self, other: impl Into<Affine>) -> Constraint {
        Affine::from(self).equals(other)
    }
    /// The constraint `self ≤ other`.
    pub fn at_most(self, other: impl Into<Affine>) -> Constraint {
        Affine::from(self).at_most(other)
    }
    /// The constraint `self ≥ other`.
    pub fn at_least(self, other: impl Into<Affine>) -> Constraint {
        Affine::from(self).at_least(other)
    }
}

/// A constraint, in the cone form the backends take.
#[derive(Debug, Clone, PartialEq)]
pub enum Constraint {
    /// Every expression is 0.
    Zero(Vec<Affine>),
    /// Every expression is ≥ 0.
    NonNegative(Vec<Affine>),
    /// ‖(x_1, …, x_k)‖₂ ≤ t, given as [t, x_1, …, x_k].
    SecondOrder(Vec<Affine>),
    /// x · y ≥ ‖z‖², x ≥ 0, y ≥ 0, given as (x, y, z).
    Hyperbolic(Affine, Affine, Vec<Affine>),
    /// t ≤ ln(u) (so u > 0), through the exponential cone (t, 1, u).
    BelowLog(Affine, Affine),
}

impl Constraint {
    /// ‖x‖₂ ≤ t.
    pub fn norm_at_most(x: Vec<Affine>, t: impl Into<Affine>) -> Constraint {
        let mut rows = vec![t.into()];
        rows.extend(x);
        Constraint::SecondOrder(rows)
    }

    /// x · y ≥ ‖z‖² with x, y ≥ 0 (a rotated second-order cone).
    pub fn hyperbolic(x: impl Into<Affine>, y: impl Into<Affine>, z: Vec<Affine>) -> Constraint {
        Constraint::Hyperbolic(x.into(), y.into(), z)
    }

    /// t ≤ ln(u).
    pub fn below_log(t: impl Into<Affine>, u: impl Into<Affine>) -> Constraint {
        Constraint::BelowLog(t.into(), u.into())
    }

    pub(crate) fn expressions(&self) -> Vec<&Affine> {
        match self {
            Constraint::Zero(v) | Constraint::NonNegative(v) | Constraint::SecondOrder(v) => {
                v.iter().collect()
            }
            Constraint::Hyperbolic(x, y, z) => [x, y].into_iter().chain(z).collect(),
            Constraint::BelowLog(t, u) => vec![t, u],
        }
    }
}

/// Handle of a constraint of a model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ConstraintId {
    pub(crate) model: u64,
    pub(crate) index: usize,
}

/// Minimise or maximise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    /// Minimise the objective.
    Minimise,
    /// Maximise the objective.
    Maximise,
}

/// A convex model: variables, constraints and a linear objective.
#[derive(Debug, Clone)]
pub struct Model {
    pub(crate) id: u64,
    pub(crate) variables: Vec<(String, Domain)>,
    pub(crate) constraints: Vec<(String, Constraint)>,
    pub(crate) objective: (Sense, Affine),
}

impl Default for Model {
    fn default() -> Self {
        Model::new()
    }
}

impl Model {
    /// An empty model (objective 0, minimised).
    pub fn new() -> Model {
        Model {
            id: NEXT_MODEL.fetch_add(1, Ordering::Relaxed),
            variables: Vec::new(),
            constraints: Vec::new(),
            objective: (Sense::Minimise, Affine::constant(0.0)),
        }
    }

    /// A new scalar variable.
    pub fn variable(&mut self, name: &str, domain: Domain) -> Var {
        self.variables.push((name.to_string(), domain));
        Var { model: self.id, index: self.variables.len() - 1 }
    }

    /// `len` new scalar variables named `name[0]`, `name[1]`, ….
    pub fn vector(&mut self, name: &str, len: usize, domain: Domain) -> Vec<Var> {
        (0..len).map(|i| self.variable(&format!("{name}[{i}]"), domain)).collect()
    }

    /// Number of scalar variables.
    pub fn variables(&self) -> usize {
        self.variables.len()
    }

    /// The name of a variable.
    pub fn name_of(&self, v: Var) -> Result<&str, ConicError> {
        self.check_var(v)?;
        Ok(&self.variables[v.index].0)
    }

    fn check_var(&self, v: Var) -> Result<(), ConicError> {
        if v.model != self.id || v.index >= self.variables.len() {
            return Err(ConicError::ForeignHandle { what: "variable" });
        }
        Ok(())
    }

    fn check_affine(&self, e: &Affine, at: &str) -> Result<(), ConicError> {
        if e.mixed || e.model.is_some_and(|m| m != self.id) {
            return Err(ConicError::ForeignHandle { what: "variable" });
        }
        if !e.constant.is_finite() || e.terms.iter().any(|t| !t.1.is_finite()) {
            return Err(ConicError::NotFinite { at: at.to_string() });
        }
        if e.terms.iter().any(|t| t.0 >= self.variables.len()) {
            return Err(ConicError::ForeignHandle { what: "variable" });
        }
        Ok(())
    }

    /// Adds a constraint named `name`; every expression is checked now.
    pub fn add(&mut self, name: &str, constraint: Constraint) -> Result<ConstraintId, ConicError> {
        for e in constraint.expressions() {
            self.check_affine(e, name)?;
        }
        let empty = match &constraint {
            Constraint::Zero(v) | Constraint::NonNegative(v) => v.is_empty(),
            Constraint::SecondOrder(v) => v.is_empty(),
            Constraint::Hyperbolic(..) | Constraint::BelowLog(..) => false,
        };
        if empty {
            return Err(ConicError::EmptyConstraint { name: name.to_string() });
        }
        self.constraints.push((name.to_string(), constraint));
        Ok(ConstraintId { model: self.id, index: self.constraints.len() - 1 })
    }

    /// Sets the objective.
    pub fn set_objective(
        &mut self,
        sense: Sense,
        objective: impl Into<Affine>,
    ) -> Result<(), ConicError> {
        let objective = objective.into();
        self.check_affine(&objective, "objective")?;
        self.objective = (sense, objective);
        Ok(())
    }

    /// Minimises `objective`.
    pub fn minimise(&mut self, objective: impl Into<Affine>) -> Result<(), ConicError> {
        self.set_objective(Sense::Minimise, objective)
    }

    /// Maximises `objective`.
    pub fn maximise(&mut self, objective: impl Into<Affine>) -> Result<(), ConicError> {
        self.set_objective(Sense::Maximise, objective)
    }

    /// The name of a constraint.
    pub fn constraint_name(&self, id: ConstraintId) -> Result<&str, ConicError> {
        if id.model != self.id || id.index >= self.constraints.len() {
            return Err(ConicError::ForeignHandle { what: "constraint" });
        }
        Ok(&self.constraints[id.index].0)
    }
}
