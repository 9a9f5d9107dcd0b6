#![no_main]
//! Fuzz target: see `trivolve_fuzz::objective`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| trivolve_fuzz::objective(data));
