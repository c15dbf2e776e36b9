//! Any text as a recordings CSV (`--data-csv`): the loader may reject it with
//! a located error, never panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use skid::data::recordings::parse_csv;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = parse_csv(text, "fuzz.csv");
    }
});
