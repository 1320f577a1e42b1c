//! The OpenUSD text reader, behind a valid header, half the time inside a
//! `Points` prim; and the time codes of a layer that holds a sequence, each
//! frame read at its own.
#![no_main]

use aerate::io::{Format, usda};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&mode, body)) = data.split_first() else {
        return;
    };
    let mut input = b"#usda 1.0\n".to_vec();
    if mode & 1 == 1 {
        input.extend_from_slice(b"def Points \"water\"\n{\n    point3f[] points");
        input.extend_from_slice(if mode & 2 == 2 {
            b".timeSamples = "
        } else {
            b" = "
        });
    }
    input.extend_from_slice(body);
    aerate_fuzz::parse_and_reencode(Format::Usda, &input);
    if let Ok(codes) = usda::time_codes(&input) {
        for t in codes.into_iter().take(4) {
            let _ = usda::parse_at(&input, None, Some(t));
        }
    }
});
