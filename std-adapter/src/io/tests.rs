use super::gunzip::tests::{data, gzip};
use super::*;

fn hidden_files(dir: &Path) -> usize {
    fs::read_dir(dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with('.')
        })
        .count()
}

#[test]
fn pending_writes_appear_only_when_committed_and_leave_nothing_behind() {
    let dir = std::env::temp_dir().join(format!("aerate-pending-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    let path = dir.join("frame.bin");
    fs::write(&path, b"old").unwrap();
    // Two writes of one destination pending at once do not collide.
    let mut a = write_pending(&path, b"first").unwrap();
    let b = write_pending(&path, b"second").unwrap();
    assert_eq!(
        fs::read(&path).unwrap(),
        b"old",
        "not visible before commit"
    );
    assert_eq!(hidden_files(&dir), 2);
    a.sync().unwrap();
    a.commit().unwrap();
    assert_eq!(fs::read(&path).unwrap(), b"first");
    drop(b);
    assert_eq!(fs::read(&path).unwrap(), b"first", "dropped uncommitted");
    assert_eq!(hidden_files(&dir), 0, "no temporary file is left");
    write_atomic(&path, b"third").unwrap();
    assert_eq!(fs::read(&path).unwrap(), b"third");
    // A destination in a missing directory is an error naming it.
    let e = write_pending(&dir.join("missing/frame.bin"), b"x").unwrap_err();
    assert!(e.to_string().contains("missing"), "{e}");
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn only_the_targets_own_stale_temporaries_are_removed() {
    let dir = std::env::temp_dir().join(format!("aerate-stale-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    let names = [
        ".b_0001.bgeo.tmp-12-0",     // ours: removed
        ".b_0002.bgeo.tmp-12-7",     // ours: removed
        "..b_aerate-resume.tmp-9-3", // our checkpoint's: removed
        ".b_big_0001.bgeo.tmp-12-0", // another run's (nested prefix): kept
        ".notes.tmp-1-1",            // unrelated: kept
        ".b_0001.bgeo.tmp-backup",   // not a temporary's name: kept
        "b_0001.bgeo",               // a finished frame: kept
    ];
    for n in names {
        fs::write(dir.join(n), b"x").unwrap();
    }
    let targets = ["b_0001.bgeo", "b_0002.bgeo", ".b_aerate-resume"].map(|t| dir.join(t));
    remove_stale_temporaries(&dir, targets);
    let mut left: Vec<String> = fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(
        left,
        [
            ".b_0001.bgeo.tmp-backup",
            ".b_big_0001.bgeo.tmp-12-0",
            ".notes.tmp-1-1",
            "b_0001.bgeo"
        ]
    );
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn the_extension_list_names_every_extension() {
    let mut listed: Vec<&str> = EXTENSION_LIST
        .split([',', ' '])
        .filter(|w| w.starts_with('.'))
        .collect();
    let mut table: Vec<&str> = EXTENSIONS.iter().map(|e| e.0).collect();
    listed.sort_unstable();
    table.sort_unstable();
    assert_eq!(listed, table);
    for (ext, f) in EXTENSIONS {
        let name = format!("a/frame_0001{}", ext.to_ascii_uppercase());
        assert_eq!(Format::from_path(Path::new(&name)), Some(*f), "{name}");
    }
}

#[test]
fn the_content_hash_sees_every_bit_and_the_length() {
    let data: Vec<u8> = (0..1000u32).map(|i| (i * 7 + i / 13) as u8).collect();
    let h = content_hash(&data);
    assert_eq!(h, content_hash(&data.clone()));
    for at in [0, 1, 31, 32, 33, 500, 991, 999] {
        for bit in 0..8 {
            let mut d = data.clone();
            d[at] ^= 1 << bit;
            assert_ne!(content_hash(&d), h, "byte {at} bit {bit}");
        }
    }
    for len in [0, 1, 7, 8, 31, 32, 33, 999] {
        assert_ne!(content_hash(&data[..len]), h, "cut at {len}");
    }
    let mut zeros = vec![0u8; 64];
    let z = content_hash(&zeros);
    zeros.push(0);
    assert_ne!(content_hash(&zeros), z, "trailing zeros count");
}

#[test]
fn the_kept_deflate_state_writes_what_flate2s_gzip_writer_writes() {
    // One encoder for every size in turn (its state reset between), the
    // sizes around the writer's 32 KiB buffer and a BGEO-like mix.
    let mut deflate = None;
    let mut out = Vec::new();
    for len in [0usize, 1, 100, 32 * 1024 - 1, 32 * 1024 + 1, 300_000, 5] {
        let data = data(len, len as u64);
        encode::gzip_into(&data, &mut out, &mut deflate).unwrap();
        assert_eq!(out, gzip(&data), "{len} bytes");
    }
}

#[test]
fn a_gzip_bgeo_inflates_no_further_than_its_header_needs() {
    // 256 MiB of zeros, a megabyte or so compressed: not BGEO, and
    // only the first 16 MiB are inflated before that is clear.
    let bomb = gzip(&vec![0u8; 256 << 20]);
    assert!(bomb.len() < 4 << 20, "{}", bomb.len());
    let mut inflated = Vec::new();
    let n = gunzip_bgeo_into(&bomb, &mut gunzip::Gunzip::default(), &mut inflated).unwrap();
    assert!(n <= BGEO_TABLE_MAX, "{n}");
    assert!(inflated.len() <= BGEO_TABLE_MAX, "{}", inflated.len());
    let e = parse(Format::Bgeo { gzip: true }, &bomb).unwrap_err();
    assert!(e.to_string().contains("not a BGEO file"), "{e}");
    // A real frame followed by 64 MiB of zeros: the points are read, the
    // zeros are never inflated.
    let mut c = PointCloud {
        positions: vec![[1.0, 2.0, 3.0]; 10],
        attributes: Vec::new(),
    };
    c.push_float("v", 3, vec![0.5; 30]);
    let mut plain = bgeo::encode(&c).unwrap();
    let whole = plain.len();
    plain.extend(std::iter::repeat_n(0u8, 64 << 20));
    let z = gzip(&plain);
    let mut inflated = Vec::new();
    let n = gunzip_bgeo_into(&z, &mut gunzip::Gunzip::default(), &mut inflated).unwrap();
    // (The first 64 KiB are inflated at once, to read the header.)
    assert!(n <= whole.max(1 << 16), "{n} of {whole}");
    assert!(
        inflated.len() <= whole.max(1 << 16),
        "{} of {whole}",
        inflated.len()
    );
    let (_, back) = parse(Format::Bgeo { gzip: true }, &z).unwrap();
    assert_eq!(back.positions, c.positions);
}

#[test]
fn a_small_gzip_file_claiming_two_billion_particles_is_refused_before_inflating() {
    let mut c = PointCloud {
        positions: vec![[1.0, 2.0, 3.0]; 4],
        attributes: Vec::new(),
    };
    c.push_float("v", 3, vec![0.5; 12]);
    let mut plain = bgeo::encode(&c).unwrap();
    // The point count, big-endian after "Bgeo", 'V' and the version.
    plain[9..13].copy_from_slice(&2_000_000_000i32.to_be_bytes());
    let z = gzip(&plain);
    assert!(z.len() < 1024, "{}", z.len());
    let mut inflated = Vec::new();
    let e = gunzip_bgeo_into(&z, &mut gunzip::Gunzip::default(), &mut inflated).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("2000000000 particles") && text.contains("can hold"),
        "{text}"
    );
    // Nothing past the header's first read was inflated.
    assert!(inflated.len() <= 1 << 16, "{}", inflated.len());
    // A real count of the same file passes the bound.
    let real = gzip(&bgeo::encode(&c).unwrap());
    assert!(gunzip_bgeo_into(&real, &mut gunzip::Gunzip::default(), &mut Vec::new()).is_ok());
    // A Mantaflow file likewise: a count of 2e9 in a tiny stream.
    let mut uni = vec![0u8; uni::HEADER];
    uni[..4].copy_from_slice(b"PB02");
    uni[4..8].copy_from_slice(&2_000_000_000i32.to_le_bytes());
    uni[24..28].copy_from_slice(&16i32.to_le_bytes());
    let z = gzip(&uni);
    let e = uni_bytes(&z, &mut gunzip::Gunzip::default(), &mut Vec::new()).unwrap_err();
    assert!(e.to_string().contains("can hold"), "{e}");
}
