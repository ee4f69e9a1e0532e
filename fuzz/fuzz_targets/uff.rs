#![no_main]
//! UFF reader and its conversions: any bytes give records or an error, never a panic; records
//! that were read are written and read back.
use avc_ident::uff::{self, Encoding};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let p = Path::new("fuzz.uff");
    if let Ok(f) = uff::parse_uff(data, p) {
        let _ = uff::frf_from_records(&f.records);
        let _ = uff::record_from_records(&f.records);
        for enc in [Encoding::Ascii, Encoding::Binary] {
            if let Ok(bytes) = uff::uff_bytes(&f.records, enc) {
                let back = uff::parse_uff(&bytes, p).expect("written UFF reads back");
                assert_eq!(back.records.len(), f.records.len());
            }
        }
    }
});
