//! `avc.AvcError`: the one exception of the package, carrying the CLI's one-line message.

use avc_ident::message::one_line;
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::PyErr;

create_exception!(
    avc,
    AvcError,
    PyException,
    "Bad input or a failed computation: the message `avc` (the CLI) prints for it."
);

/// An `AvcError` with the one-line message of `e` and its causes.
pub fn avc_err(e: &dyn std::error::Error) -> PyErr {
    AvcError::new_err(one_line(e))
}

/// An `AvcError` with `message`.
pub fn avc_msg(message: impl Into<String>) -> PyErr {
    AvcError::new_err(message.into())
}

/// `Result<T, E: Error>` -> `PyResult<T>` with the one-line message, prefixed by `context`
/// (a file name, an argument) when not empty.
pub trait OrAvc<T> {
    fn or_avc(self, context: &str) -> pyo3::PyResult<T>;
}

impl<T, E: std::error::Error> OrAvc<T> for Result<T, E> {
    fn or_avc(self, context: &str) -> pyo3::PyResult<T> {
        self.map_err(|e| {
            if context.is_empty() {
                avc_err(&e)
            } else {
                avc_msg(format!("{context}: {}", one_line(&e)))
            }
        })
    }
}
