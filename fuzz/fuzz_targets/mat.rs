#![no_main]
//! MAT reader and the record conversion: any bytes give variables or an error, never a panic.
use avc_ident::import::RecordOptions;
use avc_ident::mat;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(f) = mat::parse_mat(data, Path::new("fuzz.mat")) {
        let opts = RecordOptions {
            fs_hz: Some(1000.0),
            ..RecordOptions::default()
        };
        let _ = mat::record_from_mat(&f, &opts);
        let _ = mat::record_from_mat(
            &f,
            &RecordOptions {
                time_column: Some(1),
                ..RecordOptions::default()
            },
        );
    }
});
