//! The integration tests of `avc-ident`, one module per subject, in one test binary.

mod gaps;
mod import_roundtrip;
mod lti_reference;
mod mutations;
mod properties;
mod subspace_errors;
mod subspace_reference;
mod uff_files;
mod welch_scipy;
