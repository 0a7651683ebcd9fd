//! The errors of the algorithms and of the batch calls. (A model's own errors are
//! [`ModelError`](crate::ModelError), beside the model.)
use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;

/// A dynamics failure: a singular joint-space inertia, or (contact algorithms) a singular
/// contact set or a motion the contacts cannot explain.
#[derive(Clone, Debug, PartialEq)]
pub enum DynamicsError {
    /// The articulated inertia seen by this joint is zero (e.g. a chain with no mass beyond it),
    /// so its acceleration is undetermined.
    SingularInertia {
        /// The joint's name.
        joint: String,
    },
    /// `J H⁻¹ Jᵀ` of a contact set is singular: the rows of `contact` depend on those of the
    /// contacts before it (e.g. two 6D contacts on one body) or it cannot move (a contact on
    /// the fixed root).
    SingularContacts {
        /// The names of every contact of the set, in order.
        contacts: Vec<String>,
        /// The first contact whose rows are dependent.
        contact: String,
    },
    /// Contact inverse dynamics: the motion violates a contact's constraint
    /// (`|J q̈ + γ − a*|` above the set's tolerance).
    InconsistentMotion {
        /// The contact.
        contact: String,
        /// The largest component of `J q̈ + γ − a*` (m/s² or rad/s²).
        residual: f64,
        /// The tolerance it exceeds.
        tolerance: f64,
    },
    /// Contact inverse dynamics on a floating base: no contact forces give the base the wrench
    /// the motion needs (least-squares residual, N or N·m).
    UnbalancedBase {
        /// The largest component of the base wrench left over.
        residual: f64,
    },
    /// Impulse dynamics: a restitution coefficient outside [0, 1].
    InvalidRestitution {
        /// The value given.
        value: f64,
    },
}

impl fmt::Display for DynamicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DynamicsError::SingularInertia { joint } => write!(
                f,
                "joint \"{joint}\": singular joint-space inertia (no mass or inertia moves with this joint)"
            ),
            DynamicsError::SingularContacts { contacts, contact } => write!(
                f,
                "contact \"{contact}\": singular contact set [{}] (its constraints repeat those of \
                 the contacts before it, or nothing can move it); remove it or set a damping",
                contacts
                    .iter()
                    .map(|c| alloc::format!("\"{c}\""))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            DynamicsError::InconsistentMotion {
                contact,
                residual,
                tolerance,
            } => write!(
                f,
                "contact \"{contact}\": the motion violates the contact (residual acceleration \
                 {residual:e} > tolerance {tolerance:e})"
            ),
            DynamicsError::UnbalancedBase { residual } => write!(
                f,
                "the contacts cannot give the floating base the wrench this motion needs \
                 (residual {residual:e})"
            ),
            DynamicsError::InvalidRestitution { value } => write!(
                f,
                "restitution must be in [0, 1], got {value}"
            ),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for DynamicsError {}

/// A failure of one sample in a batch ([`crate::batch`]).
#[cfg(feature = "std")]
#[derive(Clone, Debug, PartialEq)]
pub struct BatchError {
    /// Index of the first failing sample.
    pub sample: usize,
    /// The algorithm's error.
    pub error: DynamicsError,
}

#[cfg(feature = "std")]
impl fmt::Display for BatchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "sample {}: {}", self.sample, self.error)
    }
}

#[cfg(feature = "std")]
impl std::error::Error for BatchError {}
