#![no_main]
//! Fuzz target: see `trivolve_fuzz::points_geojson`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| trivolve_fuzz::points_geojson(data));
