//! Fuzzes the e57 reader through `asplat_io::read_bytes` (as `fuzz.e57`):
//! any input must give `Ok` or a clean `Err`, never a panic or a hang.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = asplat_io::read_bytes("fuzz.e57", data);
});
