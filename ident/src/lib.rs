//! `avc-ident`: from measurements to models.
//!
//! - [`lti`]: the [`lti::StateSpace`] model, poles and modes, frequency response;
//! - [`connect`]: series and block-diagonal interconnection of models;
//! - [`discretize`]: ZOH (Van Loan) and Tustin discretisation, the matrix exponential;
//! - [`modal`]: real modal (block-diagonal) form after Gawronski;
//! - [`pole_residue`]: fast allocation-free evaluation of a model at many points;
//! - [`model_io`]: the model JSON file format of ARCHITECTURE.md;
//! - [`subspace`]: frequency-domain subspace identification (McKelvey, Akçay & Ljung 1996);
//! - [`record`]: the [`record::TimeRecord`] and its CSV file;
//! - [`frf`]: the [`frf::Frf`] type and the FRF CSV file;
//! - [`spectral`]: Welch cross-spectral matrices, H1/H2, coherence ([`window`]: the windows);
//! - [`table`]: the numeric CSV layer both files share;
//! - [`uff`]: Universal File Format dataset 58 (ASCII and binary 58b), read and write;
//! - [`mat`]: MATLAB MAT v5 reader (numeric, char, struct and cell arrays);
//! - [`import`]: FRFs and time records from CSV, UFF or MAT files, by extension or format;
//! - [`fsio`]: atomic output files.

pub mod connect;
pub mod discretize;
pub mod freqresp;
pub mod frf;
pub mod fsio;
pub mod import;
pub mod linalg;
pub mod lti;
pub mod mat;
pub mod modal;
pub mod model_io;
pub mod pole_residue;
pub mod record;
pub mod spectral;
pub mod subspace;
pub mod table;
pub mod uff;
pub mod window;
