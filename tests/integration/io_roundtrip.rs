//! Every format: write, read back, compare exactly.

use aerate::io::{self, Format, PointCloud, Values, ply::Encoding};
use aerate::water::{ids_of, velocity_of};
use proptest::prelude::*;

pub const ALL_FORMATS: [Format; 11] = [
    Format::Bgeo { gzip: false },
    Format::Bgeo { gzip: true },
    Format::Vtk { binary: true },
    Format::Vtk { binary: false },
    Format::Ply {
        encoding: Encoding::Ascii,
    },
    Format::Ply {
        encoding: Encoding::BinaryLittleEndian,
    },
    Format::Ply {
        encoding: Encoding::BinaryBigEndian,
    },
    Format::Pdc,
    Format::RealFlow,
    Format::Csv,
    Format::Xyz,
];

/// One bubble-like row: position, velocity, radius, age, id.
pub type Row = ([f32; 3], [f32; 3], f32, f32, i32);

/// A cloud with the attributes aerate writes for bubbles.
pub fn cloud(rows: &[Row]) -> PointCloud {
    let mut c = PointCloud {
        positions: rows.iter().map(|r| r.0).collect(),
        attributes: Vec::new(),
    };
    c.push_float("velocity", 3, rows.iter().flat_map(|r| r.1).collect());
    c.push_float("radius", 1, rows.iter().map(|r| r.2).collect());
    c.push_float("age", 1, rows.iter().map(|r| r.3).collect());
    c.push_int("id", 1, rows.iter().map(|r| i64::from(r.4)).collect());
    c
}

fn floats(c: &PointCloud, name: &str) -> Vec<u32> {
    match c.attribute(name).map(|a| &a.values) {
        Some(Values::Float(v)) => v.iter().map(|x| x.to_bits()).collect(),
        other => panic!("no float attribute {name}: {other:?}"),
    }
}

fn radius(c: &PointCloud, f: Format) -> Vec<u32> {
    if f == Format::RealFlow {
        match &c.attribute("uvw").unwrap().values {
            Values::Float(v) => v.chunks_exact(3).map(|x| x[0].to_bits()).collect(),
            Values::Int(_) => panic!("uvw is float"),
        }
    } else {
        floats(c, "radius")
    }
}

pub fn roundtrip(original: &PointCloud, f: Format) -> PointCloud {
    let bytes = io::encode(f, original).unwrap_or_else(|e| panic!("{f:?}: {e}"));
    let (found, back) = io::parse(f, &bytes).unwrap_or_else(|e| panic!("{f:?}: {e}"));
    assert_eq!(found, f, "format detected on reading");
    let bits = |c: &PointCloud| -> Vec<[u32; 3]> {
        c.positions.iter().map(|p| p.map(f32::to_bits)).collect()
    };
    assert_eq!(bits(&back), bits(original), "{f:?}: positions");
    let vel = |c: &PointCloud| -> Vec<[u32; 3]> {
        velocity_of(c)
            .unwrap()
            .iter()
            .map(|p| p.map(f32::to_bits))
            .collect()
    };
    assert_eq!(vel(&back), vel(original), "{f:?}: velocities");
    assert_eq!(ids_of(&back), ids_of(original), "{f:?}: ids");
    assert_eq!(floats(&back, "age"), floats(original, "age"), "{f:?}: ages");
    assert_eq!(radius(&back, f), floats(original, "radius"), "{f:?}: radii");
    back
}

fn finite() -> impl Strategy<Value = f32> {
    prop_oneof![
        prop::num::f32::NORMAL,
        prop::num::f32::SUBNORMAL,
        Just(0.0f32),
        Just(-0.0f32),
        -1e3f32..1e3,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn every_format_round_trips_exactly(
        rows in prop::collection::vec(
            ([finite(), finite(), finite()], [finite(), finite(), finite()], finite(), finite(), 0i32..i32::MAX),
            0..40,
        )
    ) {
        let c = cloud(&rows);
        for f in ALL_FORMATS {
            roundtrip(&c, f);
        }
    }
}

#[test]
fn names_survive_where_the_format_keeps_them() {
    let c = cloud(&[([1.0, 2.0, 3.0], [0.5, -0.5, 0.25], 0.01, 2.0, 7)]);
    for f in [
        Format::Bgeo { gzip: false },
        Format::Vtk { binary: true },
        Format::Pdc,
    ] {
        let back = roundtrip(&c, f);
        assert_eq!(back, c, "{f:?} keeps every attribute and name");
    }
    // Flat formats split vectors into vx vy vz.
    let back = roundtrip(&c, Format::Csv);
    let names: Vec<&str> = back.attributes.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["vx", "vy", "vz", "radius", "age", "id"]);
}

#[test]
fn written_bgeo_reads_back_with_an_independent_parser() {
    let c = cloud(&[
        ([1.0, 2.0, 3.0], [0.5, -0.5, 0.25], 0.01, 2.0, 7),
        ([-1.5, 1e-3, 3e5], [0.0, 9.0, -1.0], 0.02, 0.0, 8),
    ]);
    let bytes = io::encode(Format::Bgeo { gzip: false }, &c).unwrap();
    let r = aerate_tests::bgeo_reference::read(&bytes).expect("reference reader accepts it");
    assert_eq!(
        r.positions,
        vec![[1.0, 2.0, 3.0, 1.0], [-1.5, 1e-3, 3e5, 1.0]]
    );
    let (ty, size, words) = &r.attributes["velocity"];
    assert_eq!((*ty, *size), (5, 3), "velocity is a Houdini vector");
    assert_eq!(
        words.iter().map(|w| f32::from_bits(*w)).collect::<Vec<_>>(),
        vec![0.5, -0.5, 0.25, 0.0, 9.0, -1.0]
    );
    let (ty, size, words) = &r.attributes["id"];
    assert_eq!((*ty, *size, words.clone()), (1, 1, vec![7, 8]));
    assert_eq!(r.attributes["radius"].0, 0, "a scalar float");
    // And the file ends with partio's 00 ff.
    assert_eq!(&bytes[bytes.len() - 2..], &[0x00, 0xff]);
}

/// The BGEO reader decodes an attribute a column at a time, with a loop of
/// its own for 1 to 4 words a point and a general one beyond: every width,
/// of floats and of integers, reads back word for word.
#[test]
fn bgeo_attributes_of_every_width_read_back_exactly() {
    let n = 9;
    let mut c = PointCloud {
        positions: (0..n)
            .map(|i| [i as f32, -0.5 * i as f32, 1e3 + i as f32])
            .collect(),
        attributes: Vec::new(),
    };
    for k in 1..=6usize {
        let floats = (0..n * k).map(|j| (j as f32 - 7.0) * 0.37).collect();
        c.push_float(&format!("f{k}"), k, floats);
        let ints = (0..n * k).map(|j| (j as i64 - 20) * 104_729).collect();
        c.push_int(&format!("i{k}"), k, ints);
    }
    for f in [Format::Bgeo { gzip: false }, Format::Bgeo { gzip: true }] {
        let (_, back) = io::parse(f, &io::encode(f, &c).unwrap()).unwrap();
        assert_eq!(back, c, "{f:?}");
    }
}

#[test]
fn nan_values_pass_through_binary_formats() {
    let c = cloud(&[(
        [f32::NAN, 1.0, f32::INFINITY],
        [0.0, f32::NAN, 0.0],
        0.1,
        0.0,
        1,
    )]);
    for f in [
        Format::Bgeo { gzip: true },
        Format::Ply {
            encoding: Encoding::BinaryLittleEndian,
        },
        Format::Vtk { binary: false },
        Format::Csv,
    ] {
        let (_, back) = io::parse(f, &io::encode(f, &c).unwrap()).unwrap();
        assert!(
            back.positions[0][0].is_nan() && back.positions[0][2] == f32::INFINITY,
            "{f:?}"
        );
    }
}

#[test]
fn writes_are_atomic_and_leave_no_temporary_files() {
    let dir = std::env::temp_dir().join(format!("aerate-atomic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("b.bgeo.gz");
    let c = cloud(&[([1.0, 2.0, 3.0], [0.0; 3], 0.1, 0.0, 1)]);
    io::write(&path, Format::Bgeo { gzip: true }, &c).unwrap();
    io::write(&path, Format::Bgeo { gzip: true }, &c).unwrap();
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("b.bgeo.gz")]);
    // An unwritable target: the error names the file, nothing is left behind.
    let bad = dir.join("missing-dir").join("x.ply");
    let e = io::write(
        &bad,
        Format::Ply {
            encoding: Encoding::Ascii,
        },
        &c,
    )
    .unwrap_err();
    assert!(e.to_string().contains("missing-dir"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn ids_beyond_32_bits_are_refused_not_wrapped() {
    let mut c = cloud(&[([1.0, 2.0, 3.0], [0.0; 3], 0.1, 0.0, 1)]);
    if let Values::Int(v) = &mut c.attributes[3].values {
        v[0] = 1 << 40;
    }
    for f in [
        Format::Bgeo { gzip: false },
        Format::Vtk { binary: true },
        Format::Ply {
            encoding: Encoding::Ascii,
        },
        Format::Pdc,
        Format::RealFlow,
    ] {
        let e = io::encode(f, &c).unwrap_err();
        assert!(
            matches!(&e, io::EncodeError::IntTooWide { value, .. } if *value == 1 << 40),
            "{f:?}: {e}"
        );
        assert!(e.to_string().contains("32 bits"), "{f:?}: {e}");
    }
    // Text formats hold them.
    roundtrip(&c, Format::Csv);
}

#[test]
fn vtk_9_files_with_cells_are_read() {
    // VTK 9 (and meshio) write format 5.1, whose CELLS line counts offsets.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/vtk9");
    for f in ["vtk9_ug.vtk", "vtk9_ug_bin.vtk", "vtk9_pd.vtk"] {
        let (_, c) = io::read(&dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert_eq!(c.len(), 5, "{f}");
        assert_eq!(c.positions[4], [0.4, 0.2, 0.3], "{f}");
        let v = aerate::water::velocity_of(&c).expect("v");
        assert_eq!(v[3], [3.0, -3.0, 0.5], "{f}");
    }
}
