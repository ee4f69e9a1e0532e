#![no_main]
//! TDMS reader and the record conversion: any bytes give channels or an error, never a panic.
use avc_ident::import::RecordOptions;
use avc_ident::tdms;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(f) = tdms::parse_tdms(data, Path::new("fuzz.tdms")) {
        let _ = tdms::record_from_tdms(&f, &RecordOptions::default());
        let _ = tdms::record_from_tdms(
            &f,
            &RecordOptions {
                fs_hz: Some(1000.0),
                variable: Some("g".into()),
                ..RecordOptions::default()
            },
        );
    }
});
