//! The legacy VTK parser, behind a valid first line.
#![no_main]

use aerate::io::Format;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&mode, body)) = data.split_first() else {
        return;
    };
    let head: &[u8] = match mode % 3 {
        0 => b"# vtk DataFile Version 3.0\nfuzz\nBINARY\nDATASET POLYDATA\n",
        1 => b"# vtk DataFile Version 5.1\nfuzz\nASCII\nDATASET UNSTRUCTURED_GRID\n",
        _ => b"# vtk DataFile Version 4.2\n",
    };
    let mut input = head.to_vec();
    input.extend_from_slice(body);
    aerate_fuzz::parse_and_reencode(Format::Vtk { binary: true }, &input);
});
