//! A second, independently written reader of classic BGEO, used only to
//! check what aerate writes. It follows the layout as documented in
//! `shared/data/README.md` (not aerate's parser): magic, 'V', nine
//! big-endian int32 counts, the attribute table, then the points.

use std::collections::BTreeMap;

/// Points read back: positions, and every attribute as raw 32-bit words
/// (floats as bits), by name.
#[derive(Debug, Default)]
pub struct RefPoints {
    /// Homogeneous positions (x, y, z, w).
    pub positions: Vec<[f32; 4]>,
    /// Attribute name to (houdini type, size, words per point in order).
    pub attributes: BTreeMap<String, (i32, usize, Vec<u32>)>,
}

fn be32(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_be_bytes(b.get(at..at + 4)?.try_into().ok()?))
}

fn be16(b: &[u8], at: usize) -> Option<u16> {
    Some(u16::from_be_bytes(b.get(at..at + 2)?.try_into().ok()?))
}

/// Reads an uncompressed classic BGEO; `None` on anything unexpected.
#[must_use]
pub fn read(bytes: &[u8]) -> Option<RefPoints> {
    if bytes.get(0..5)? != b"BgeoV" {
        return None;
    }
    let header: Vec<u32> = (0..9)
        .map(|i| be32(bytes, 5 + 4 * i))
        .collect::<Option<_>>()?;
    let (version, points, prims, n_attrs) =
        (header[0], header[1] as usize, header[2], header[5] as usize);
    if version != 5 || prims != 0 {
        return None;
    }
    let mut at = 5 + 36;
    let mut table = Vec::new();
    for _ in 0..n_attrs {
        let len = be16(bytes, at)? as usize;
        let name = std::str::from_utf8(bytes.get(at + 2..at + 2 + len)?)
            .ok()?
            .to_owned();
        at += 2 + len;
        let size = be16(bytes, at)? as usize;
        let ty = be32(bytes, at + 2)? as i32;
        at += 6 + 4 * size; // type, then one default word per component
        table.push((name, ty, size));
    }
    let stride = 4 + table.iter().map(|t| t.2).sum::<usize>();
    let mut out = RefPoints::default();
    for (name, ty, size) in &table {
        out.attributes
            .insert(name.clone(), (*ty, *size, Vec::new()));
    }
    for p in 0..points {
        let base = at + 4 * stride * p;
        let w = |k: usize| be32(bytes, base + 4 * k);
        out.positions.push([
            f32::from_bits(w(0)?),
            f32::from_bits(w(1)?),
            f32::from_bits(w(2)?),
            f32::from_bits(w(3)?),
        ]);
        let mut k = 4;
        for (name, _, size) in &table {
            let entry = out.attributes.get_mut(name)?;
            for _ in 0..*size {
                entry.2.push(w(k)?);
                k += 1;
            }
        }
    }
    Some(out)
}
