//! The buffers of the derivatives of contact dynamics
//! (`algorithms::contact_dynamics_derivatives`): one field of `Data`.
use crate::algebra::Force;
use crate::model::Model;
use alloc::vec;
use alloc::vec::Vec;
use nalgebra::DMatrix;

/// The results and scratch of `contact_dynamics_derivatives` (one per `Data`). Empty until the
/// first call (or `Data::reserve_contacts`); the m-sized buffers are resized on a call with a
/// contact set of another size than the last; later calls with that size allocate nothing.
#[derive(Clone, Debug)]
pub(crate) struct ContactDerivativeWorkspace {
    /// `∂q̈/∂q`, `∂q̈/∂q̇`, `∂q̈/∂τ` (nv × nv).
    pub(crate) dqdd_dq: DMatrix<f64>,
    pub(crate) dqdd_dqd: DMatrix<f64>,
    pub(crate) dqdd_dtau: DMatrix<f64>,
    /// `∂λ/∂q`, `∂λ/∂q̇`, `∂λ/∂τ` (m × nv).
    pub(crate) dlambda_dq: DMatrix<f64>,
    pub(crate) dlambda_dqd: DMatrix<f64>,
    pub(crate) dlambda_dtau: DMatrix<f64>,
    /// The contact forces as external forces on the bodies (body coordinates; the floating
    /// base first), the RNEA derivatives' `f_ext`.
    pub(crate) f_ext: Vec<Force>,
    /// The constrained acceleration the derivatives are taken at (nv).
    pub(crate) qdd: Vec<f64>,
    /// The LOCAL contact Jacobian J (m × nv, row-major).
    pub(crate) jac: Vec<f64>,
    /// The right-hand sides of the Schur system, then `∂λ/∂(q, q̇, τ)` (m × 3·nv,
    /// row-major: one contiguous 3·nv-row per constraint row).
    pub(crate) rhs: Vec<f64>,
    /// `Y = H⁻¹ Jᵀ` (nv × m, column-major: row r of J gives the contiguous column r).
    pub(crate) y: Vec<f64>,
    /// Rows capacity of `jac`, `rhs`, `y`.
    cap: usize,
}

impl ContactDerivativeWorkspace {
    /// Empty buffers: `Data::new` stays as cheap as before; the first
    /// `contact_dynamics_derivatives` (or `Data::reserve_contacts`) sizes them.
    pub(crate) fn new(model: &Model) -> ContactDerivativeWorkspace {
        let nv = model.nv();
        ContactDerivativeWorkspace {
            dqdd_dq: DMatrix::zeros(0, nv),
            dqdd_dqd: DMatrix::zeros(0, nv),
            dqdd_dtau: DMatrix::zeros(0, nv),
            dlambda_dq: DMatrix::zeros(0, nv),
            dlambda_dqd: DMatrix::zeros(0, nv),
            dlambda_dtau: DMatrix::zeros(0, nv),
            f_ext: Vec::new(),
            qdd: Vec::new(),
            jac: Vec::new(),
            rhs: Vec::new(),
            y: Vec::new(),
            cap: 0,
        }
    }

    /// Sizes the buffers for nv velocity coordinates, `nf` external forces (the moving bodies,
    /// with a floating base its own first) and m constraint rows (allocates only on the first
    /// call and when m changes or grows).
    pub(crate) fn reserve(&mut self, nv: usize, nf: usize, m: usize) {
        if self.dqdd_dq.nrows() != nv {
            self.dqdd_dq = DMatrix::zeros(nv, nv);
            self.dqdd_dqd = DMatrix::zeros(nv, nv);
            self.dqdd_dtau = DMatrix::zeros(nv, nv);
            self.f_ext = vec![Force::ZERO; nf];
            self.qdd = vec![0.0; nv];
        }
        if m > self.cap {
            self.cap = m;
            self.jac = vec![0.0; m * nv];
            self.rhs = vec![0.0; 3 * m * nv];
            self.y = vec![0.0; m * nv];
        }
        if self.dlambda_dq.nrows() != m {
            self.dlambda_dq = DMatrix::zeros(m, nv);
            self.dlambda_dqd = DMatrix::zeros(m, nv);
            self.dlambda_dtau = DMatrix::zeros(m, nv);
        }
    }
}
