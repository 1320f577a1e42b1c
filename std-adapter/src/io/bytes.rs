//! A bounds-checked cursor over bytes: every read names its offset on failure.

use super::ParseError;

/// Reads numbers and strings from a byte slice, tracking the offset.
#[derive(Clone, Debug)]
pub struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// A reader at the start of `data`.
    #[must_use]
    pub fn new(data: &'a [u8]) -> Self {
        Self { data, pos: 0 }
    }

    /// Current offset.
    #[must_use]
    pub fn pos(&self) -> usize {
        self.pos
    }

    /// Bytes left.
    #[must_use]
    pub fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }

    /// The next `n` bytes.
    ///
    /// # Errors
    /// When fewer than `n` bytes are left (`what` names the field).
    pub fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], ParseError> {
        if n > self.remaining() {
            return Err(ParseError::at_byte(
                self.pos,
                format!(
                    "file ends in {what}: {n} bytes needed, {} left",
                    self.remaining()
                ),
            ));
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], ParseError> {
        let s = self.take(N, what)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }

    /// A byte.
    ///
    /// # Errors
    /// At the end of the data.
    pub fn u8(&mut self, what: &str) -> Result<u8, ParseError> {
        Ok(self.array::<1>(what)?[0])
    }

    /// Big-endian u16.
    ///
    /// # Errors
    /// At the end of the data.
    pub fn u16_be(&mut self, what: &str) -> Result<u16, ParseError> {
        Ok(u16::from_be_bytes(self.array(what)?))
    }

    /// Big-endian i32.
    ///
    /// # Errors
    /// At the end of the data.
    pub fn i32_be(&mut self, what: &str) -> Result<i32, ParseError> {
        Ok(i32::from_be_bytes(self.array(what)?))
    }

    /// Little-endian i32.
    ///
    /// # Errors
    /// At the end of the data.
    pub fn i32_le(&mut self, what: &str) -> Result<i32, ParseError> {
        Ok(i32::from_le_bytes(self.array(what)?))
    }

    /// Little-endian i16.
    ///
    /// # Errors
    /// At the end of the data.
    pub fn i16_le(&mut self, what: &str) -> Result<i16, ParseError> {
        Ok(i16::from_le_bytes(self.array(what)?))
    }

    /// Little-endian f32.
    ///
    /// # Errors
    /// At the end of the data.
    pub fn f32_le(&mut self, what: &str) -> Result<f32, ParseError> {
        Ok(f32::from_le_bytes(self.array(what)?))
    }

    /// A count read as big-endian i32 that must be non-negative and leave
    /// room for `count * bytes_each` more bytes: checked before anything is
    /// allocated from it.
    ///
    /// # Errors
    /// When negative or larger than the data can hold.
    pub fn count_be(&mut self, what: &str, bytes_each: usize) -> Result<usize, ParseError> {
        let at = self.pos;
        let n = self.i32_be(what)?;
        self.check_count(at, what, i64::from(n), bytes_each)
    }

    /// Checks a count read at `at` against the bytes left.
    ///
    /// # Errors
    /// When negative or larger than the data can hold.
    pub fn check_count(
        &self,
        at: usize,
        what: &str,
        n: i64,
        bytes_each: usize,
    ) -> Result<usize, ParseError> {
        if n < 0 {
            return Err(ParseError::at_byte(at, format!("negative {what}: {n}")));
        }
        let need = (n as u128) * (bytes_each as u128);
        if need > self.remaining() as u128 {
            return Err(ParseError::at_byte(
                at,
                format!(
                    "{what} {n} needs {need} bytes but only {} are left",
                    self.remaining()
                ),
            ));
        }
        Ok(n as usize)
    }
}

/// Big-endian f32 from 4 bytes.
#[inline]
#[must_use]
pub fn f32_be(b: &[u8]) -> f32 {
    f32::from_be_bytes([b[0], b[1], b[2], b[3]])
}

/// Big-endian i32 from 4 bytes.
#[inline]
#[must_use]
pub fn i32_be(b: &[u8]) -> i32 {
    i32::from_be_bytes([b[0], b[1], b[2], b[3]])
}
