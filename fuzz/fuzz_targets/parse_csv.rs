//! The CSV and XYZ parsers (a valid header half the time).
#![no_main]

use aerate::io::Format;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&mode, body)) = data.split_first() else {
        return;
    };
    let mut input = Vec::new();
    if mode & 2 == 2 {
        input.extend_from_slice(if mode & 1 == 1 {
            b"# x y z vx vy vz id\n"
        } else {
            b"x,y,z,vx,vy,vz,id\n"
        });
    }
    input.extend_from_slice(body);
    let format = if mode & 1 == 1 {
        Format::Xyz
    } else {
        Format::Csv
    };
    aerate_fuzz::parse_and_reencode(format, &input);
});
