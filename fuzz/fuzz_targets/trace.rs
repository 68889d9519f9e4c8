//! Fuzz target `trace`: see `modlearn_cli::fuzz::trace` for what it checks.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| modlearn_cli::fuzz::trace(data));
