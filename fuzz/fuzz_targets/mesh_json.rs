#![no_main]
//! Fuzz target: see `trivolve_fuzz::mesh_json`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| trivolve_fuzz::mesh_json(data));
