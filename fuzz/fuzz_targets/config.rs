//! Fuzz target `config`: see `modlearn_cli::fuzz::config` for what it checks.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| modlearn_cli::fuzz::config(data));
