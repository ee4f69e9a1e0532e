//! The channel names of the rig's truth model, shared by the model ([`super::truth`]) and its
//! signal chain ([`super::chain`]).

/// Output channel names of the truth model.
pub const LDV: &str = "ldv";
pub const FORCE: &str = "force";
pub const ACC: &str = "acc";
/// Input channel name of the shaker (the patches are named in the configuration).
pub const SHAKER: &str = "shaker";
