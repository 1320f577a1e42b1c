//! The PLY parser, behind a valid magic line (and, half the time, a valid
//! vertex header so that the data block is reached).
#![no_main]

use aerate::io::Format;
use aerate::io::ply::Encoding;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&mode, body)) = data.split_first() else {
        return;
    };
    let mut input = b"ply\n".to_vec();
    if mode & 1 == 1 {
        let fmt =
            ["ascii", "binary_little_endian", "binary_big_endian"][usize::from(mode >> 1) % 3];
        let n = usize::from(mode >> 3);
        input.extend_from_slice(
            format!("format {fmt} 1.0\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\nproperty int id\nend_header\n").as_bytes(),
        );
    }
    input.extend_from_slice(body);
    aerate_fuzz::parse_and_reencode(
        Format::Ply {
            encoding: Encoding::Ascii,
        },
        &input,
    );
});
