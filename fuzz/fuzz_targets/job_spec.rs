#![no_main]
//! Fuzz target: see `trivolve_fuzz::job_spec`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| trivolve_fuzz::job_spec(data));
