//! The Maya PDC parser, behind a valid magic.
#![no_main]

use aerate::io::Format;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut input = b"PDC \0\0\0\x01\0\0\0\x01\0\0\0\0\0\0\0\0".to_vec();
    input.extend_from_slice(data);
    aerate_fuzz::parse_and_reencode(Format::Pdc, &input);
});
