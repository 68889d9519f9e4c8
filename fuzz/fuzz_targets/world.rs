//! Fuzz target `world`: see `modlearn_cli::fuzz::world` for what it checks.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| modlearn_cli::fuzz::world(data));
