//! Summary (placeholder).
