#![no_main]
//! Fuzz target: see `trivolve_fuzz::points_node`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| trivolve_fuzz::points_node(data));
