//! The upper-body dance: hand-target choreography and arm inverse kinematics.
