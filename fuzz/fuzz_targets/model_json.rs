#![no_main]
//! Model JSON reader: any bytes give a model or an error, never a panic.
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = avc_ident::model_io::parse_model(text, Path::new("fuzz.json"));
    }
});
