//! Fuzz target `scenario`: see `modlearn_cli::fuzz::scenario` for what it checks.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| modlearn_cli::fuzz::scenario(data));
