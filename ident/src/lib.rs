//! `avc-ident`: from measurements to models.
//!
//! - [`lti`]: the [`lti::StateSpace`] model, poles and modes, frequency response;
//! - [`discretize`]: ZOH (Van Loan) and Tustin discretisation, the matrix exponential;
//! - [`modal`]: real modal (block-diagonal) form after Gawronski;
//! - [`model_io`]: the model JSON file format of ARCHITECTURE.md;
//! - [`record`]: the [`record::TimeRecord`] and its CSV file;
//! - [`frf`]: the [`frf::Frf`] type and the FRF CSV file;
//! - [`spectral`]: Welch cross-spectral matrices, H1/H2, coherence ([`window`]: the windows);
//! - [`table`]: the numeric CSV layer both files share;
//! - [`fsio`]: atomic output files.

pub mod discretize;
pub mod freqresp;
pub mod frf;
pub mod fsio;
pub mod linalg;
pub mod lti;
pub mod modal;
pub mod model_io;
pub mod record;
pub mod spectral;
pub mod table;
pub mod window;
