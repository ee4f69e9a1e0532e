//! The one-line error message every front end shows (the CLI's `avc: ...` line, the Python
//! package's `avc.AvcError`).

/// The error and its causes on one line, `outer: inner: ...`, without repeating a cause the
/// outer message already contains.
pub fn one_line(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut src = e.source();
    while let Some(c) = src {
        let t = c.to_string();
        if !s.contains(&t) {
            s.push_str(": ");
            s.push_str(&t);
        }
        src = c.source();
    }
    s.replace('\n', " ")
}
