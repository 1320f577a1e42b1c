//! The RealFlow BIN parser, behind a valid magic, name and version.
#![no_main]

use aerate::io::Format;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut input = 0x00FA_BADAi32.to_le_bytes().to_vec();
    input.extend_from_slice(&[0u8; 250]);
    input.extend_from_slice(&11i16.to_le_bytes());
    input.extend_from_slice(data);
    aerate_fuzz::parse_and_reencode(Format::RealFlow, &input);
});
