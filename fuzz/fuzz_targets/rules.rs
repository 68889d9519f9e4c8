//! Fuzz target `rules`: see `modlearn_cli::fuzz::rules` for what it checks.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| modlearn_cli::fuzz::rules(data));
