//! `avc-ident`: from measurements to models.
//!
//! - [`lti`]: the [`lti::StateSpace`] model, poles and modes, frequency response;
//! - [`discretize`]: ZOH (Van Loan) and Tustin discretisation, the matrix exponential;
//! - [`modal`]: real modal (block-diagonal) form after Gawronski;
//! - [`model_io`]: the model JSON file format of ARCHITECTURE.md;
//! - [`fsio`]: atomic output files;
//! - [`uff`]: Universal File Format dataset 58 (ASCII and binary 58b), read and write;
//! - [`mat`]: MATLAB MAT v5 reader (numeric, char, struct and cell arrays).

pub mod discretize;
pub mod freqresp;
pub mod fsio;
pub mod linalg;
pub mod lti;
pub mod mat;
pub mod modal;
pub mod model_io;
pub mod uff;
