#![no_main]
//! MAT reader, the record and FRF conversions and the writer: any bytes give variables or an
//! error, never a panic; what is read and written reads back the same.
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
        if let Ok(frf) = mat::frf_from_mat(&f) {
            let back = mat::parse_mat(
                &mat::mat_to_bytes(&mat::frf_to_mat(&frf)).expect("an FRF always writes"),
                Path::new("back.mat"),
            )
            .expect("a written file reads");
            // Debug form: NaN coherence compares equal to itself.
            let again = mat::frf_from_mat(&back).expect("a written FRF reads");
            assert_eq!(format!("{again:?}"), format!("{frf:?}"));
        }
        if let Ok(bytes) = mat::mat_to_bytes(&f) {
            mat::parse_mat(&bytes, Path::new("back.mat")).expect("a written file reads");
        }
    }
});
