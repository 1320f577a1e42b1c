//! The OpenUSD text reader, behind a valid header, half the time inside a
//! `Points` prim.
#![no_main]

use aerate::io::Format;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&mode, body)) = data.split_first() else {
        return;
    };
    let mut input = b"#usda 1.0\n".to_vec();
    if mode & 1 == 1 {
        input.extend_from_slice(b"def Points \"water\"\n{\n    point3f[] points = ");
    }
    input.extend_from_slice(body);
    aerate_fuzz::parse_and_reencode(Format::Usda, &input);
});
