//! Channel names from the labels of imported files (UFF DOF names, MAT signal names): valid
//! workbench names (letters, digits, `_`, `-`), repeats made unique.

/// A valid channel name from a file's label: `+` dropped, blanks and other characters outside
/// letters, digits, `_` and `-` replaced by `_` (`Mic 01` -> `Mic_01`, `1+Z` -> `1Z`); `ch` if
/// nothing is left.
pub fn channel_name(raw: &str) -> String {
    let s: String = raw
        .trim()
        .chars()
        .filter(|&c| c != '+')
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() {
        "ch".into()
    } else {
        s
    }
}

/// The names with repeats made unique by `_2`, `_3`, ... suffixes.
pub fn unique_names(names: Vec<String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::with_capacity(names.len());
    for n in names {
        let mut candidate = n.clone();
        let mut k = 2;
        while out.contains(&candidate) {
            candidate = format!("{n}_{k}");
            k += 1;
        }
        out.push(candidate);
    }
    out
}
