//! The BGEO parser, behind a valid preamble so the fuzzer reaches the body.
//! The first byte picks the path: plain; gzip-compressed (a valid stream of
//! the fuzzed file, so the inflating reader and its size caps see real
//! BGEO); a gzip header before raw bytes (damaged streams); or a valid
//! stream cut short.
#![no_main]

use std::io::Write;

use aerate::io::Format;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&mode, body)) = data.split_first() else {
        return;
    };
    let mut file = Vec::with_capacity(body.len() + 16);
    file.extend_from_slice(b"BgeoV\0\0\0\x05");
    file.extend_from_slice(body);
    let gzip = |bytes: &[u8]| {
        let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        e.write_all(bytes).expect("in memory");
        e.finish().expect("in memory")
    };
    let input = match mode % 4 {
        0 => file,
        1 => gzip(&file),
        2 => {
            let mut raw = vec![0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 0xff];
            raw.extend_from_slice(body);
            raw
        }
        _ => {
            let mut stream = gzip(&file);
            let keep = usize::from(body.first().copied().unwrap_or(0)) * stream.len() / 256;
            stream.truncate(keep.max(10));
            stream
        }
    };
    aerate_fuzz::parse_and_reencode(Format::Bgeo { gzip: false }, &input);
});
