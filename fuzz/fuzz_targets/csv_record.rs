#![no_main]
//! Time-record CSV reader: any bytes give a record or an error, never a panic.
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = avc_ident::record::parse_record(text, Path::new("fuzz.csv"));
    }
});
