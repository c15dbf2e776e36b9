//! Any bytes as an experiment spec: parsing and planning may reject them with
//! an error, never panic, hang or run out of memory.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use skid::harness::{Plan, PlanOptions, Spec};

fuzz_target!(|data: &[u8]| {
    if let Ok(spec) = Spec::parse(Path::new("fuzz.yaml"), data) {
        let _ = Plan::new(&spec, &PlanOptions::default());
    }
});
