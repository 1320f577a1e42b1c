//! gzip (RFC 1952) through one inflater kept from one frame to the next:
//! the members' headers and trailers are read here, their deflate data by
//! a raw-deflate `flate2::Decompress` that is reset (not made anew) for each
//! member, so a reader of a sequence does not allocate the inflater's
//! window and tables every frame (`flate2::read::MultiGzDecoder` did, some
//! 70 kB a frame). What it accepts and refuses is what `MultiGzDecoder`
//! accepts and refuses: members one after another, header flags and their
//! fields, the header's CRC when flagged, each member's CRC-32 and length.

use flate2::{Crc, Decompress, FlushDecompress, Status};

use super::ParseError;

const FHCRC: u8 = 1 << 1;
const FEXTRA: u8 = 1 << 2;
const FNAME: u8 = 1 << 3;
const FCOMMENT: u8 = 1 << 4;
const FRESERVED: u8 = 0xe0;

/// Most bytes inflated in one go past those there are (the output grows
/// by doubling, so its memory follows what the stream holds, not what a
/// caller asks for).
const FIRST_ROOM: usize = 1 << 20;

/// The kept inflater.
#[derive(Debug)]
pub(crate) struct Gunzip {
    inflater: Decompress,
}

impl Default for Gunzip {
    fn default() -> Self {
        Self {
            inflater: Decompress::new(false),
        }
    }
}

/// A gzip stream being inflated (see [`Gunzip::stream`]).
pub(crate) struct Stream<'a> {
    inflater: &'a mut Decompress,
    raw: &'a [u8],
    /// Where the current member's deflate data goes on, or the next
    /// member's header starts.
    pos: usize,
    /// Inside a member (its header read, its trailer not yet).
    in_member: bool,
    /// Past the last member.
    ended: bool,
    crc: Crc,
}

fn damaged(what: &str) -> ParseError {
    ParseError::new(format!("gzip stream is damaged: {what}"))
}

impl Gunzip {
    /// The stream of `raw`, from its first member's header on.
    pub(crate) fn stream<'a>(&'a mut self, raw: &'a [u8]) -> Stream<'a> {
        Stream {
            inflater: &mut self.inflater,
            raw,
            pos: 0,
            in_member: false,
            ended: false,
            crc: Crc::new(),
        }
    }
}

impl<'a> Stream<'a> {
    /// Inflates up to `n` more bytes into `out[*len..]`, and moves `*len`
    /// past them; fewer only when the stream ends. `out` is a byte store
    /// whose length is its high-water mark: it grows (zero-filled) only
    /// past what earlier frames used, and bytes past `*len` mean nothing.
    ///
    /// # Errors
    /// A bad header, damaged deflate data, a checksum or length that does
    /// not match, or a stream cut short.
    pub(crate) fn read(
        &mut self,
        out: &mut Vec<u8>,
        len: &mut usize,
        n: u64,
    ) -> Result<(), ParseError> {
        let target = len.saturating_add(usize::try_from(n).unwrap_or(usize::MAX));
        while *len < target && !self.ended {
            if !self.in_member {
                if self.pos > 0 && self.pos == self.raw.len() {
                    self.ended = true;
                    break;
                }
                self.header()?;
                self.inflater.reset(false);
                self.crc.reset();
                self.in_member = true;
            }
            let room = (target - *len).min(FIRST_ROOM.max(*len));
            if out.len() < *len + room {
                out.resize(*len + room, 0);
            }
            let (in0, out0) = (self.inflater.total_in(), self.inflater.total_out());
            let status = self
                .inflater
                .decompress(
                    &self.raw[self.pos..],
                    &mut out[*len..*len + room],
                    FlushDecompress::None,
                )
                .map_err(|e| damaged(&e.to_string()))?;
            let used = (self.inflater.total_in() - in0) as usize;
            let made = (self.inflater.total_out() - out0) as usize;
            self.crc.update(&out[*len..*len + made]);
            self.pos += used;
            *len += made;
            match status {
                Status::StreamEnd => {
                    self.trailer()?;
                    self.in_member = false;
                }
                Status::Ok | Status::BufError if used == 0 && made == 0 => {
                    return Err(damaged("the file ends inside a member"));
                }
                Status::Ok | Status::BufError => {}
            }
        }
        Ok(())
    }

    /// `k` more bytes of the raw stream.
    fn take(&mut self, k: usize) -> Result<&'a [u8], ParseError> {
        let raw: &'a [u8] = self.raw;
        let bytes = raw
            .get(self.pos..self.pos.saturating_add(k))
            .ok_or_else(|| damaged("the file ends inside a member's header or trailer"))?;
        self.pos += k;
        Ok(bytes)
    }

    /// A member's header (RFC 1952, 2.3.1), its CRC checked when flagged.
    fn header(&mut self) -> Result<(), ParseError> {
        let start = self.pos;
        let fixed = self.take(10)?;
        if fixed[..3] != [0x1f, 0x8b, 8] || fixed[3] & FRESERVED != 0 {
            return Err(damaged("invalid gzip header"));
        }
        let flags = fixed[3];
        if flags & FEXTRA != 0 {
            let x = self.take(2)?;
            let xlen = usize::from(u16::from_le_bytes([x[0], x[1]]));
            self.take(xlen)?;
        }
        for flag in [FNAME, FCOMMENT] {
            if flags & flag != 0 {
                let rest = &self.raw[self.pos..];
                let nul = rest
                    .iter()
                    .position(|&b| b == 0)
                    .ok_or_else(|| damaged("the file ends inside a member's header or trailer"))?;
                self.pos += nul + 1;
            }
        }
        if flags & FHCRC != 0 {
            let mut crc = Crc::new();
            crc.update(&self.raw[start..self.pos]);
            let stored = self.take(2)?;
            if u16::from_le_bytes([stored[0], stored[1]]) != crc.sum() as u16 {
                return Err(damaged(
                    "corrupt gzip stream does not have a matching checksum",
                ));
            }
        }
        Ok(())
    }

    /// A member's trailer: the CRC-32 and the length (mod 2^32) of what it
    /// inflated.
    fn trailer(&mut self) -> Result<(), ParseError> {
        let (sum, amount) = (self.crc.sum(), self.crc.amount());
        let t = self.take(8)?;
        let crc = u32::from_le_bytes([t[0], t[1], t[2], t[3]]);
        let size = u32::from_le_bytes([t[4], t[5], t[6], t[7]]);
        if crc != sum || size != amount {
            return Err(damaged(
                "corrupt gzip stream does not have a matching checksum",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use std::io::{Read as _, Write as _};

    /// `bytes` through flate2's gzip writer.
    pub(in crate::io) fn gzip(bytes: &[u8]) -> Vec<u8> {
        let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        e.write_all(bytes).unwrap();
        e.finish().unwrap()
    }

    fn flate2s(raw: &[u8]) -> Result<Vec<u8>, String> {
        let mut out = Vec::new();
        flate2::read::MultiGzDecoder::new(raw)
            .read_to_end(&mut out)
            .map(|_| out)
            .map_err(|e| e.to_string())
    }

    /// Everything, read in steps of `step` bytes through one kept inflater.
    fn ours(g: &mut Gunzip, raw: &[u8], step: u64, out: &mut Vec<u8>) -> Result<Vec<u8>, String> {
        let mut s = g.stream(raw);
        let mut len = 0;
        loop {
            let before = len;
            s.read(out, &mut len, step).map_err(|e| e.to_string())?;
            if len - before < step as usize {
                return Ok(out[..len].to_vec());
            }
        }
    }

    /// `len` bytes, half noise, half runs (both kinds of deflate block).
    pub(in crate::io) fn data(len: usize, seed: u64) -> Vec<u8> {
        let mut x = seed | 1;
        (0..len)
            .map(|i| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                if (i / 4096) % 2 == 0 {
                    x as u8
                } else {
                    (i / 64) as u8
                }
            })
            .collect()
    }

    /// A header with every optional field, its CRC flagged (when `good`,
    /// the right one).
    fn full_header(good: bool) -> Vec<u8> {
        let mut h = vec![
            0x1f,
            0x8b,
            8,
            FHCRC | FEXTRA | FNAME | FCOMMENT,
            1,
            2,
            3,
            4,
            0,
            3,
        ];
        h.extend_from_slice(&[3, 0, b'a', b'b', b'c']);
        h.extend_from_slice(b"frame.bgeo\0a comment\0");
        let mut crc = Crc::new();
        crc.update(&h);
        let sum = crc.sum() as u16 ^ u16::from(!good);
        h.extend_from_slice(&sum.to_le_bytes());
        h
    }

    #[test]
    fn inflates_what_flate2s_multi_member_decoder_inflates_and_refuses_what_it_refuses() {
        let a = data(300_000, 1);
        let b = data(70_000, 2);
        let plain = gzip(&a);
        let mut two = gzip(&a);
        two.extend_from_slice(&gzip(&b));
        // The same deflate data behind a header with every field.
        let mut fields = full_header(true);
        fields.extend_from_slice(&plain[10..]);
        let mut bad_header_crc = full_header(false);
        bad_header_crc.extend_from_slice(&plain[10..]);
        let mut bad_crc = plain.clone();
        let at = bad_crc.len() - 6;
        bad_crc[at] ^= 1;
        let mut reserved = plain.clone();
        reserved[3] |= 0x20;
        let mut garbage_after = plain.clone();
        garbage_after.extend_from_slice(b"not gzip");
        let cases: Vec<(&str, Vec<u8>)> = vec![
            ("one member", plain.clone()),
            ("two members", two),
            ("header fields", fields),
            ("empty data", gzip(&[])),
            ("header crc", bad_header_crc),
            ("trailer crc", bad_crc),
            ("reserved flag", reserved),
            ("cut in the data", plain[..plain.len() / 2].to_vec()),
            ("cut in the trailer", plain[..plain.len() - 3].to_vec()),
            ("cut in the header", plain[..6].to_vec()),
            ("garbage after", garbage_after),
        ];
        let mut g = Gunzip::default();
        let mut out = Vec::new();
        for (name, raw) in &cases {
            let want = flate2s(raw);
            for step in [1 << 40, 65_536, 1000, 1] {
                if step == 1 && raw.len() > 100_000 {
                    continue;
                }
                let got = ours(&mut g, raw, step, &mut out);
                assert_eq!(
                    got.is_ok(),
                    want.is_ok(),
                    "{name}, step {step}: {:?} against {:?}",
                    got.as_ref().map(Vec::len),
                    want.as_ref().map(Vec::len)
                );
                if let (Ok(got), Ok(want)) = (&got, &want) {
                    assert!(got == want, "{name}, step {step}: different bytes");
                }
            }
        }
    }

    #[test]
    fn a_read_stops_where_asked_and_the_store_grows_with_the_data() {
        let a = data(3_000_000, 3);
        let raw = gzip(&a);
        let mut g = Gunzip::default();
        let mut out = Vec::new();
        let mut len = 0;
        let mut s = g.stream(&raw);
        s.read(&mut out, &mut len, 100).unwrap();
        assert_eq!(len, 100);
        assert!(out.len() <= 100, "{}", out.len());
        s.read(&mut out, &mut len, 1 << 40).unwrap();
        assert_eq!(&out[..len], &a[..]);
        // Room grows by doubling from 1 MiB: at most twice what is there.
        assert!(out.len() < 2 * a.len() + (1 << 20), "{}", out.len());
        // The next frame fills the same store.
        let at = out.as_ptr() as usize;
        let mut len = 0;
        g.stream(&raw).read(&mut out, &mut len, 1 << 40).unwrap();
        assert_eq!(&out[..len], &a[..]);
        assert_eq!(out.as_ptr() as usize, at);
    }
}
