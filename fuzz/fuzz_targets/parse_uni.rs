//! The Mantaflow `.uni` parser: a header made valid from the first bytes
//! (so the particle bodies are reached), plain or inside a valid gzip
//! stream (the header-bounded inflate), and a velocity channel attached.
#![no_main]

use aerate::io::{Format, uni};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let (head, body) = rest.split_at(rest.len().min(8));
    let byte = |k: usize| head.get(k).copied().unwrap_or(1);
    let res = [byte(0), byte(1), byte(2)].map(|b| i32::from(b) - 8);
    let count = i32::from(byte(3)) | (i32::from(byte(4)) << 8);
    let input = match mode % 4 {
        // Raw bytes as the whole file.
        0 => rest.to_vec(),
        1 => uni::encode_raw(uni::SYSTEM, res, count, 0, 16, body),
        2 => uni::encode_raw(uni::DATA, res, count, 1, 12, body),
        _ => {
            use std::io::Write;
            let raw = uni::encode_raw(uni::SYSTEM, res, count, 0, 16, body);
            let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
            e.write_all(&raw).expect("in memory");
            e.finish().expect("in memory")
        }
    };
    aerate_fuzz::parse_and_reencode(Format::Uni, &input);
    if let Ok((_, mut cloud)) = aerate::io::parse(Format::Uni, &input) {
        // Its velocity channel, from the same bytes: attached or refused.
        if let Ok(v) = uni::parse(&uni::encode_raw(uni::DATA, res, count, 1, 12, body)) {
            let _ = uni::attach_velocity(&mut cloud, v);
        }
        cloud
            .check()
            .expect("a cloud with its velocities is consistent");
        aerate_fuzz::parse_and_reencode(
            Format::Bgeo { gzip: false },
            &aerate::io::encode(Format::Bgeo { gzip: false }, &cloud)
                .expect("any cloud encodes as BGEO"),
        );
    }
});
