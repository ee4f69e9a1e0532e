//! `avc-ident`: from measurements to models.
//!
//! - [`band`]: the frequency [`band::Band`] every crate takes (validated once, JSON `[lo, hi]`);
//! - [`lti`]: the [`lti::StateSpace`] model, poles and modes, frequency response;
//! - [`connect`]: series and block-diagonal interconnection of models;
//! - [`discretize`]: ZOH (Van Loan) and Tustin discretisation, the matrix exponential;
//! - [`modal`]: real modal (block-diagonal) form after Gawronski;
//! - [`pole_residue`]: fast allocation-free evaluation of a model at many points;
//! - [`model_io`]: the model JSON file format of ARCHITECTURE.md;
//! - [`subspace`]: frequency-domain subspace identification (McKelvey, Akçay & Ljung 1996);
//! - [`refine`]: maximum-likelihood (weighted nonlinear least squares) refinement of a continuous
//!   model on an FRF, with the uncertainty of every mode; [`zeros`]: transmission zeros of a channel;
//! - [`identify`]: its front door (FRF + wanted model -> the algorithm, the model, its fit);
//! - [`record`]: the [`record::TimeRecord`] and its CSV file;
//! - [`frf`]: the [`frf::Frf`] type and the FRF CSV file;
//! - [`spectral`]: Welch cross-spectral matrices, H1/H2, coherence, their standard deviation
//!   ([`window`]: the windows);
//! - [`lpm`]: the Local Polynomial Method, a leakage-free FRF and its noise variance;
//! - [`periodic`]: the FRF of periodic (multisine) excitation, its noise from the period spread;
//! - [`table`]: the numeric CSV layer both files share;
//! - [`uff`]: Universal File Format dataset 58 (ASCII and binary 58b), read and write;
//! - [`mat`]: MATLAB MAT v5 reader and writer (numeric, char, struct and cell arrays);
//! - [`tdms`]: NI LabVIEW TDMS reader (groups, channels, properties, numeric raw data);
//! - [`impact`]: hammer tests: one record per hit, force/exponential windows, overload and
//!   double-hit rejection, H1/H2;
//! - [`import`]: FRFs and time records from CSV, UFF or MAT files, by extension or format;
//! - [`fsio`]: atomic output files; [`message`]: the one-line error message of the front ends.

pub mod band;
pub mod connect;
pub mod discretize;
pub mod freqresp;
pub mod frf;
pub mod fsio;
pub mod identify;
pub mod impact;
pub mod import;
pub mod linalg;
pub mod lpm;
pub mod lti;
pub mod mat;
pub mod message;
pub mod modal;
pub mod model_io;
pub mod names;
pub mod periodic;
pub mod pole_residue;
pub mod record;
pub mod refine;
pub mod spectral;
pub mod subspace;
pub mod table;
pub mod tdms;
#[cfg(test)]
mod test_filters;
pub mod uff;
pub mod units;
pub mod window;
pub mod zeros;
