//! See `fuzz/harness.rs`: `harness::alpha` is this target's body.
#![no_main]
#[path = "../harness.rs"]
mod harness;

libfuzzer_sys::fuzz_target!(|data: &[u8]| harness::alpha(data));
