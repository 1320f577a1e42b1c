//! Read and write throughput of every format on a real frame (sph-a frame
//! 40 from the test fixture, 18,432 particles, with a radius added), and
//! gzip BGEO reading next to plain gzip decompression of the same bytes.

use std::hint::black_box;
use std::path::Path;

use aerate::io::{self, Format, ply::Encoding};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

const FORMATS: [(&str, Format); 11] = [
    ("bgeo", Format::Bgeo { gzip: false }),
    ("bgeo.gz", Format::Bgeo { gzip: true }),
    ("vtk-binary", Format::Vtk { binary: true }),
    ("vtk-ascii", Format::Vtk { binary: false }),
    (
        "ply-ascii",
        Format::Ply {
            encoding: Encoding::Ascii,
        },
    ),
    (
        "ply-le",
        Format::Ply {
            encoding: Encoding::BinaryLittleEndian,
        },
    ),
    (
        "ply-be",
        Format::Ply {
            encoding: Encoding::BinaryBigEndian,
        },
    ),
    ("pdc", Format::Pdc),
    ("realflow-bin", Format::RealFlow),
    ("csv", Format::Csv),
    ("xyz", Format::Xyz),
];

/// Formats aerate writes but does not read: in the write groups only.
const WRITE_ONLY: [(&str, Format); 1] = [("usda", Format::Usda)];

fn frame() -> io::PointCloud {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/sph-a/ParticleData_Fluid_40.bgeo");
    let (_, mut cloud) = io::read(&path).expect("fixture frame");
    let radius = (0..cloud.len())
        .map(|i| 0.01 + (i % 7) as f32 * 1e-3)
        .collect();
    cloud.push_float("radius", 1, radius);
    cloud
}

/// The cloud's positions and float attributes as a binary PLY of doubles.
fn ply_doubles(cloud: &io::PointCloud, big: bool) -> Vec<u8> {
    let order = if big { "big" } else { "little" };
    let mut columns: Vec<(String, Vec<f64>)> = ["x", "y", "z"]
        .iter()
        .enumerate()
        .map(|(c, n)| {
            let v = cloud.positions.iter().map(|p| f64::from(p[c])).collect();
            ((*n).to_owned(), v)
        })
        .collect();
    for a in &cloud.attributes {
        if let io::Values::Float(v) = &a.values {
            for c in 0..a.components {
                let col = v.iter().skip(c).step_by(a.components);
                columns.push((
                    format!("{}{c}", a.name),
                    col.map(|&x| f64::from(x)).collect(),
                ));
            }
        }
    }
    let mut out = format!(
        "ply\nformat binary_{order}_endian 1.0\nelement vertex {}\n",
        cloud.len()
    );
    for (n, _) in &columns {
        out.push_str(&format!("property double {n}\n"));
    }
    out.push_str("end_header\n");
    let mut out = out.into_bytes();
    for i in 0..cloud.len() {
        for (_, v) in &columns {
            out.extend_from_slice(&if big {
                v[i].to_be_bytes()
            } else {
                v[i].to_le_bytes()
            });
        }
    }
    out
}

fn formats(c: &mut Criterion) {
    let cloud = frame();
    let mut read = c.benchmark_group("read");
    for (name, f) in FORMATS {
        let bytes = io::encode(f, &cloud).expect("encodes");
        read.throughput(Throughput::Bytes(bytes.len() as u64));
        read.bench_with_input(BenchmarkId::new(name, cloud.len()), &bytes, |b, bytes| {
            b.iter(|| black_box(io::parse(f, bytes).expect("parses")));
        });
    }
    // Binary PLY with double properties (as some exporters write), both
    // byte orders: no writer of ours makes these.
    for big in [false, true] {
        let bytes = ply_doubles(&cloud, big);
        let name = if big { "ply-be-f64" } else { "ply-le-f64" };
        read.throughput(Throughput::Bytes(bytes.len() as u64));
        read.bench_with_input(BenchmarkId::new(name, cloud.len()), &bytes, |b, bytes| {
            b.iter(|| black_box(io::parse(FORMATS[5].1, bytes).expect("parses")));
        });
    }
    // The floor for bgeo.gz: decompression alone, same bytes (throughput in
    // compressed bytes, as for read/bgeo.gz above).
    let gz = io::encode(Format::Bgeo { gzip: true }, &cloud).expect("encodes");
    read.throughput(Throughput::Bytes(gz.len() as u64));
    read.bench_with_input(
        BenchmarkId::new("gunzip-only", cloud.len()),
        &gz,
        |b, gz| {
            b.iter(|| black_box(io::gunzip(gz).expect("gzip")));
        },
    );
    read.finish();

    // Reading as `aerate run` does, frame after frame: into buffers kept
    // from one call to the next, the cloud's vectors given back after.
    let mut kept = c.benchmark_group("read-kept");
    for (name, f) in FORMATS {
        let bytes = io::encode(f, &cloud).expect("encodes");
        let mut buffers = io::ReadBuffers::default();
        kept.throughput(Throughput::Bytes(bytes.len() as u64));
        kept.bench_with_input(BenchmarkId::new(name, cloud.len()), &bytes, |b, bytes| {
            b.iter(|| {
                let (_, c) = io::parse_kept(f, bytes, &mut buffers).expect("parses");
                buffers.spare.give_cloud(black_box(c));
            });
        });
    }
    kept.finish();

    let mut write = c.benchmark_group("write");
    for (name, f) in FORMATS.into_iter().chain(WRITE_ONLY) {
        let size = io::encode(f, &cloud).expect("encodes").len();
        write.throughput(Throughput::Bytes(size as u64));
        write.bench_function(BenchmarkId::new(name, cloud.len()), |b| {
            b.iter(|| black_box(io::encode(f, &cloud).expect("encodes")));
        });
    }
    write.finish();

    // The same, through one `io::Encoder` kept across frames, as `aerate run`
    // writes (its buffers and, for gzip, its deflate state reused).
    let mut kept = c.benchmark_group("write-kept");
    for (name, f) in FORMATS.into_iter().chain(WRITE_ONLY) {
        let size = io::encode(f, &cloud).expect("encodes").len();
        kept.throughput(Throughput::Bytes(size as u64));
        let mut encoder = io::Encoder::default();
        kept.bench_function(BenchmarkId::new(name, cloud.len()), |b| {
            b.iter(|| black_box(encoder.encode(f, &cloud).expect("encodes").len()));
        });
    }
    kept.finish();

    // The hash of each input frame's bytes that `aerate run` keeps for
    // `--resume` (against reading the same bytes, above).
    let mut hash = c.benchmark_group("content-hash");
    let bgeo = io::encode(Format::Bgeo { gzip: false }, &cloud).expect("encodes");
    hash.throughput(Throughput::Bytes(bgeo.len() as u64));
    hash.bench_function(BenchmarkId::new("bgeo", cloud.len()), |b| {
        b.iter(|| black_box(io::content_hash(black_box(&bgeo))));
    });
    hash.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = formats
}
criterion_main!(benches);
