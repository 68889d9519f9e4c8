//! Fuzz target `policy`: see `modlearn_cli::fuzz::policy` for what it checks.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| modlearn_cli::fuzz::policy(data));
