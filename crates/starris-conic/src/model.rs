//! The modelling API: variables as handles, affine expressions, constraints and the objective.

use std::ops::{Add, Mul, Neg, Sub};
use std::sync::atomic::{AtomicU64, Ordering};

use starris_sdp::c64;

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

/// The kind of a matrix variable; every matrix variable is positive semidefinite.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MatrixKind {
    /// Complex Hermitian, X ⪰ 0.
    Hermitian,
    /// Real symmetric, X ⪰ 0.
    Symmetric,
}

/// A positive semidefinite matrix variable of one model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct MatVar {
    pub(crate) model: u64,
    pub(crate) index: usize,
    pub(crate) size: usize,
    pub(crate) kind: MatrixKind,
}

/// One term Re Tr(A X) of an expression in a matrix variable X, with A Hermitian.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum MatrixTerm {
    /// A has `value` at (row, col) and its conjugate at (col, row); row ≤ col.
    Entry { matrix: usize, row: usize, col: usize, value: c64 },
    /// A = weight · v vᴴ.
    LowRank { matrix: usize, weight: f64, vector: Vec<c64> },
}

impl MatrixTerm {
    fn scaled(mut self, c: f64) -> MatrixTerm {
        match &mut self {
            MatrixTerm::Entry { value, .. } => *value *= c,
            MatrixTerm::LowRank { weight, .. } => *weight *= c,
        }
        self
    }
}

/// An affine expression Σ a_j x_j + Σ Re Tr(A_k X_k) + c in the variables of one model.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Affine {
    /// The model of the variables (None for a constant).
    pub(crate) model: Option<u64>,
    /// Set when variables of two models were combined.
    pub(crate) mixed: bool,
    pub(crate) terms: Vec<(usize, f64)>,
    pub(crate) matrix_terms: Vec<MatrixTerm>,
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
        Affine { model: Some(v.model), terms: vec![(v.index, 1.0)], ..Affine::default() }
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
        self.matrix_terms.extend(other.matrix_terms);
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
        self.matrix_terms = self.matrix_terms.into_iter().map(|t| t.scaled(c)).collect();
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

impl MatVar {
    fn term(&self, term: MatrixTerm) -> Affine {
        Affine { model: Some(self.model), matrix_terms: vec![term], ..Affine::default() }
    }

    /// The size n of the n × n matrix.
    pub fn size(&self) -> usize {
        self.size
    }

    /// Re X_{row,col} (rows and columns from 0). Out-of-range indices are refused when the
    /// expression is added to the model.
    pub fn re(&self, row: usize, col: usize) -> Affine {
        let (r, c) = (row.min(col), row.max(col));
        let value = if r == c { 1.0 } else { 0.5 };
        self.term(MatrixTerm::Entry {
            matrix: self.index,
            row: r,
            col: c,
            value: c64::new(value, 0.0),
        })
    }

    /// Im X_{row,col} (0 on the diagonal and for real symmetric matrices).
    pub fn im(&self, row: usize, col: usize) -> Affine {
        // Re Tr(A X) with A_{col,row} = −j/2 (and A_{row,col} = j/2) is Im X_{row,col}.
        let (r, c, sign) = if row <= col { (row, col, 1.0) } else { (col, row, -1.0) };
        if r == c || self.kind == MatrixKind::Symmetric {
            return Affine { model: Some(self.model), ..Affine::default() };
        }
        self.term(MatrixTerm::Entry {
            matrix: self.index,
            row: r,
            col: c,
            value: c64::new(0.0, sign * 0.5),
        })
    }

    /// Tr X.
    pub fn trace(&self) -> Affine {
        (0..self.size).fold(Affine { model: Some(self.model), ..Affine::default() }, |sum, i| {
            sum + self.re(i, i)
        })
    }

    /// Re Tr(A X) for Hermitian A given by its upper-triangle entries (row ≤ col, value at
    /// (row, col), the conjugate at (col, row)).
    pub fn inner(&self, entries: &[(usize, usize, c64)]) -> Affine {
        entries.iter().fold(
            Affine { model: Some(self.model), ..Affine::default() },
            |sum, &(row, col, value)| {
                let (r, c, v) =
                    if row <= col { (row, col, value) } else { (col, row, value.conj()) };
                sum + self.term(MatrixTerm::Entry { matrix: self.index, row: r, col: c, value: v })
            },
        )
    }

    /// weight · vᴴ X v = Re Tr(weight · v vᴴ X).
    pub fn quadratic(&self, weight: f64, v: Vec<c64>) -> Affine {
        self.term(MatrixTerm::LowRank { matrix: self.index, weight, vector: v })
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
    /// The real symmetric matrix of expressions, given row by row, is ⪰ 0 (a linear matrix
    /// inequality; it must be square and symmetric).
    Psd(Vec<Vec<Affine>>),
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
            Constraint::Psd(rows) => rows.iter().flatten().collect(),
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
    pub(crate) matrices: Vec<(String, MatrixKind, usize)>,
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
            matrices: Vec::new(),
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

    /// A new n × n positive semidefinite matrix variable (complex Hermitian or real symmetric).
    pub fn matrix(
        &mut self,
        name: &str,
        size: usize,
        kind: MatrixKind,
    ) -> Result<MatVar, ConicError> {
        if size == 0 {
            return Err(ConicError::EmptyMatrix { name: name.to_string() });
        }
        self.matrices.push((name.to_string(), kind, size));
        Ok(MatVar { model: self.id, index: self.matrices.len() - 1, size, kind })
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
        for term in &e.matrix_terms {
            let (matrix, finite) = match term {
                MatrixTerm::Entry { matrix, value, .. } => {
                    (*matrix, value.re.is_finite() && value.im.is_finite())
                }
                MatrixTerm::LowRank { matrix, weight, vector } => (
                    *matrix,
                    weight.is_finite()
                        && vector.iter().all(|v| v.re.is_finite() && v.im.is_finite()),
                ),
            };
            let Some(&(_, kind, size)) = self.matrices.get(matrix) else {
                return Err(ConicError::ForeignHandle { what: "matrix" });
            };
            if !finite {
                return Err(ConicError::NotFinite { at: at.to_string() });
            }
            let fits = match term {
                MatrixTerm::Entry { row, col, value, .. } => {
                    *col < size
                        && *row <= *col
                        && (kind == MatrixKind::Hermitian || value.im == 0.0)
                        && (row != col || value.im == 0.0)
                }
                MatrixTerm::LowRank { vector, .. } => {
                    vector.len() == size
                        && (kind == MatrixKind::Hermitian || vector.iter().all(|v| v.im == 0.0))
                }
            };
            if !fits {
                return Err(ConicError::MatrixShape { at: at.to_string(), size });
            }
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
            Constraint::Psd(rows) => rows.is_empty(),
        };
        if empty {
            return Err(ConicError::EmptyConstraint { name: name.to_string() });
        }
        if let Constraint::Psd(rows) = &constraint {
            let n = rows.len();
            if let Some(row) = rows.iter().find(|r| r.len() != n) {
                return Err(ConicError::NotSquare {
                    name: name.to_string(),
                    rows: n,
                    cols: row.len(),
                });
            }
            for i in 0..n {
                for j in 0..i {
                    if rows[i][j] != rows[j][i] {
                        return Err(ConicError::NotSymmetric {
                            name: name.to_string(),
                            row: i,
                            col: j,
                        });
                    }
                }
            }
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
