//! The figures of one scenario (placeholder).
