#![no_main]
//! Fuzz target: see `trivolve_fuzz::points_text`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| trivolve_fuzz::points_text(data));
