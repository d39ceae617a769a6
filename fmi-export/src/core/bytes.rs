//! A small, versioned, pointer-free byte format for serialized FMU state.
//! Little-endian fixed-width fields; every read is bounds-checked.

/// Why a serialized state was rejected.
#[derive(Debug, Clone, PartialEq)]
pub struct DecodeError(pub String);

impl std::fmt::Display for DecodeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Builds a serialized state: each call appends one little-endian field.
/// A model's [`FmuModel::save_state`](crate::FmuModel::save_state) writes its
/// internal state with it; [`StateReader`] must read the same fields in the
/// same order.
#[derive(Default)]
pub struct StateWriter {
    /// The bytes written so far.
    pub bytes: Vec<u8>,
}

impl StateWriter {
    /// Appends one byte.
    pub fn u8(&mut self, v: u8) {
        self.bytes.push(v);
    }
    /// Appends a `u32` (4 bytes).
    pub fn u32(&mut self, v: u32) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    /// Appends a `u64` (8 bytes).
    pub fn u64(&mut self, v: u64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    /// Appends an `i32` (4 bytes).
    pub fn i32(&mut self, v: i32) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    /// Appends an `f64` by its bit pattern (8 bytes), so NaN payloads and
    /// signed zeros come back identical.
    pub fn f64(&mut self, v: f64) {
        self.bytes.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    /// Appends a boolean as one byte, 0 or 1.
    pub fn bool(&mut self, v: bool) {
        self.u8(v as u8);
    }
    /// Appends a slice of `f64` prefixed with its length (`u64`); read it back
    /// with [`StateReader::f64s_exact`].
    pub fn f64s(&mut self, values: &[f64]) {
        self.u64(values.len() as u64);
        for &v in values {
            self.f64(v);
        }
    }
    /// Appends a byte string prefixed with its length (`u64`); read it back with
    /// [`StateReader::raw`].
    pub fn raw(&mut self, bytes: &[u8]) {
        self.u64(bytes.len() as u64);
        self.bytes.extend_from_slice(bytes);
    }
}

/// Reads a state written by [`StateWriter`], field by field: every read is
/// bounds-checked and fails with a [`DecodeError`] on truncated input instead
/// of panicking (a state comes from the master and may be corrupt).
pub struct StateReader<'a> {
    rest: &'a [u8],
}

impl<'a> StateReader<'a> {
    /// A reader over `bytes`, starting at the first byte.
    pub fn new(bytes: &'a [u8]) -> Self {
        StateReader { rest: bytes }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], DecodeError> {
        if self.rest.len() < n {
            return Err(DecodeError(format!("truncated: wanted {n} more bytes, {} left", self.rest.len())));
        }
        let (head, tail) = self.rest.split_at(n);
        self.rest = tail;
        Ok(head)
    }

    /// Reads one byte.
    pub fn u8(&mut self) -> Result<u8, DecodeError> {
        Ok(self.take(1)?[0])
    }
    /// Reads a `u32`.
    pub fn u32(&mut self) -> Result<u32, DecodeError> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    /// Reads a `u64`.
    pub fn u64(&mut self) -> Result<u64, DecodeError> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    /// Reads an `i32`.
    pub fn i32(&mut self) -> Result<i32, DecodeError> {
        Ok(i32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    /// Reads an `f64` from its bit pattern (any value, NaN and infinities
    /// included: the caller checks the range).
    pub fn f64(&mut self) -> Result<f64, DecodeError> {
        Ok(f64::from_bits(self.u64()?))
    }
    /// Reads a boolean; a byte other than 0 or 1 is an error.
    pub fn bool(&mut self) -> Result<bool, DecodeError> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(DecodeError(format!("invalid boolean byte {b}"))),
        }
    }
    /// A length-prefixed f64 array whose length must be `expected`.
    pub fn f64s_exact(&mut self, expected: usize) -> Result<Vec<f64>, DecodeError> {
        let n = self.u64()?;
        if n != expected as u64 {
            return Err(DecodeError(format!("array of {n} values where {expected} expected")));
        }
        (0..expected).map(|_| self.f64()).collect()
    }
    /// Reads a length-prefixed byte string, borrowed from the input.
    pub fn raw(&mut self) -> Result<&'a [u8], DecodeError> {
        let n = self.u64()?;
        let n = usize::try_from(n).map_err(|_| DecodeError("length overflow".into()))?;
        self.take(n)
    }
    /// The number of bytes not read yet.
    pub fn remaining(&self) -> usize {
        self.rest.len()
    }
    /// Succeeds only if every byte has been read: trailing bytes mean the state
    /// was written by another model or version.
    pub fn finish(&self) -> Result<(), DecodeError> {
        if self.rest.is_empty() {
            Ok(())
        } else {
            Err(DecodeError(format!("{} unexpected trailing bytes", self.rest.len())))
        }
    }
}

/// FNV-1a, 64 bit: a checksum against corruption (not a security measure).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_every_field_kind() {
        let mut w = StateWriter::default();
        w.u8(7);
        w.u32(0xdead_beef);
        w.u64(u64::MAX);
        w.i32(-5);
        w.f64(-0.0);
        w.f64(f64::NAN);
        w.bool(true);
        w.f64s(&[1.5, 2.5]);
        w.raw(b"abc");
        let mut r = StateReader::new(&w.bytes);
        assert_eq!(r.u8().unwrap(), 7);
        assert_eq!(r.u32().unwrap(), 0xdead_beef);
        assert_eq!(r.u64().unwrap(), u64::MAX);
        assert_eq!(r.i32().unwrap(), -5);
        assert_eq!(r.f64().unwrap().to_bits(), (-0.0f64).to_bits());
        assert!(r.f64().unwrap().is_nan());
        assert!(r.bool().unwrap());
        assert_eq!(r.f64s_exact(2).unwrap(), vec![1.5, 2.5]);
        assert_eq!(r.raw().unwrap(), b"abc");
        r.finish().unwrap();
    }

    #[test]
    fn truncation_and_bad_lengths_are_errors() {
        let mut w = StateWriter::default();
        w.f64s(&[1.0, 2.0, 3.0]);
        assert!(StateReader::new(&w.bytes[..10]).f64s_exact(3).is_err());
        assert!(StateReader::new(&w.bytes).f64s_exact(2).is_err());
        let mut huge = StateWriter::default();
        huge.u64(u64::MAX);
        assert!(StateReader::new(&huge.bytes).raw().is_err());
        assert!(StateReader::new(&[2u8]).bool().is_err());
    }

    #[test]
    fn checksum_sees_a_flipped_bit() {
        assert_ne!(fnv1a64(b"state"), fnv1a64(b"statf"));
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
    }
}
