//! Fuzzes the las reader through `asplat_io::read_bytes` (as `fuzz.las`):
//! any input must give `Ok` or a clean `Err`, never a panic or a hang.
//!
//! A panic on the reader's decoding thread (the `laz` crate's, on corrupt
//! streams) ends that thread only and comes back as the file's error, as
//! it does in the program; the hook lets it unwind there and aborts, as
//! libFuzzer's does, for a panic anywhere else.
#![no_main]
libfuzzer_sys::fuzz_target!(
    init: {
        std::panic::set_hook(Box::new(|_| {
            if std::thread::current().name() != Some(asplat_io::las::DECODE_THREAD) {
                std::process::abort();
            }
        }));
    },
    |data: &[u8]| {
        let _ = asplat_io::read_bytes("fuzz.las", data);
    }
);
