//! The buffers of the frame and contact algorithms (`algorithms::frames`,
//! `algorithms::contact_dynamics`, `impulse_dynamics`, `contact_inverse_dynamics`): one field of
//! `Data` (see the module `workspaces`).
use crate::algebra::Motion;
use crate::model::Model;
use alloc::vec;
use alloc::vec::Vec;

/// Per-body velocities and accelerations of the last `frame_kinematics` (body frames).
#[derive(Clone, Debug)]
pub(crate) struct FrameKinematics {
    pub(crate) v: Vec<Motion>,
    pub(crate) a: Vec<Motion>,
    /// The base's `[ω; v]` and its acceleration (base frame; zero for a fixed base).
    pub(crate) base_v: Motion,
    pub(crate) base_a: Motion,
}

impl FrameKinematics {
    pub(crate) fn new(model: &Model) -> FrameKinematics {
        let n = model.bodies().len();
        FrameKinematics {
            v: vec![Motion::ZERO; n],
            a: vec![Motion::ZERO; n],
            base_v: Motion::ZERO,
            base_a: Motion::ZERO,
        }
    }
}

/// The buffers of the frame and contact algorithms (one field of `Data`). The m-sized ones
/// grow on the first call with a contact set larger than any before (or by
/// `Data::reserve_contacts`); later calls allocate nothing.
#[derive(Clone, Debug)]
pub(crate) struct ContactWorkspace {
    pub(crate) frames: FrameKinematics,
    /// Rows capacity of the m-sized buffers.
    cap: usize,
    /// J, m × nv row-major (contact inverse dynamics).
    pub(crate) jac: Vec<f64>,
    /// The compact contact Jacobian, then `G = L⁻ᵀ Jᵀ`, per contact one row of its 6 or 3
    /// constraint rows per coordinate of its supporting chain (at most m × nv values).
    pub(crate) y: Vec<f64>,
    /// K = J H⁻¹ Jᵀ (m × m, row-major), then its LDLᵀ factors.
    pub(crate) k: Vec<f64>,
    /// Right-hand side, then λ (m).
    pub(crate) lambda: Vec<f64>,
    /// Desired acceleration minus drift per row (m).
    pub(crate) rhs: Vec<f64>,
    /// nv-sized results (q̈, v⁺ or τ) and a scratch vector.
    pub(crate) out: Vec<f64>,
    pub(crate) x: Vec<f64>,
    /// `1 / D_k` of the LᵀDL pivots (nv).
    pub(crate) inv_d: Vec<f64>,
    /// m of the last contact call.
    pub(crate) last_m: usize,
}

impl ContactWorkspace {
    pub(crate) fn new(model: &Model) -> ContactWorkspace {
        let nv = model.nv();
        ContactWorkspace {
            frames: FrameKinematics::new(model),
            cap: 0,
            jac: Vec::new(),
            y: Vec::new(),
            k: Vec::new(),
            lambda: Vec::new(),
            rhs: Vec::new(),
            out: vec![0.0; nv],
            x: vec![0.0; nv],
            inv_d: vec![0.0; nv],
            last_m: 0,
        }
    }

    pub(crate) fn reserve(&mut self, m: usize, nv: usize) {
        if m > self.cap {
            self.cap = m;
            self.jac = vec![0.0; m * nv];
            self.y = vec![0.0; m * nv];
            self.k = vec![0.0; m * m];
            self.lambda = vec![0.0; m];
            self.rhs = vec![0.0; m];
        }
    }
}
