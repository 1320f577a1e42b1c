//! The BGEO parser, behind a valid preamble so the fuzzer reaches the body;
//! an odd first byte sends the rest through gzip instead.
#![no_main]

use aerate::io::Format;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&mode, body)) = data.split_first() else {
        return;
    };
    let mut input = Vec::with_capacity(body.len() + 16);
    if mode & 1 == 1 {
        input.extend_from_slice(&[0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 0xff]);
    } else {
        input.extend_from_slice(b"BgeoV\0\0\0\x05");
    }
    input.extend_from_slice(body);
    aerate_fuzz::parse_and_reencode(Format::Bgeo { gzip: false }, &input);
});
