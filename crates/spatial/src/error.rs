//! The errors of the algorithms and of the batch calls. (A model's own errors are
//! [`ModelError`](crate::ModelError), beside the model.)
use alloc::string::String;
use core::fmt;

/// A forward-dynamics failure: the joint-space inertia is singular at a joint.
#[derive(Clone, Debug, PartialEq)]
pub enum DynamicsError {
    /// The articulated inertia seen by this joint is zero (e.g. a chain with no mass beyond it),
    /// so its acceleration is undetermined.
    SingularInertia {
        /// The joint's name.
        joint: String,
    },
}

impl fmt::Display for DynamicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DynamicsError::SingularInertia { joint } => write!(
                f,
                "joint \"{joint}\": singular joint-space inertia (no mass or inertia moves with this joint)"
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
