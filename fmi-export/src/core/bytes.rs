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

#[derive(Default)]
pub struct StateWriter {
    pub bytes: Vec<u8>,
}

impl StateWriter {
    pub fn u8(&mut self, v: u8) {
        self.bytes.push(v);
    }
    pub fn u32(&mut self, v: u32) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u64(&mut self, v: u64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn i32(&mut self, v: i32) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64(&mut self, v: f64) {
        self.bytes.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    pub fn bool(&mut self, v: bool) {
        self.u8(v as u8);
    }
    pub fn f64s(&mut self, values: &[f64]) {
        self.u64(values.len() as u64);
        for &v in values {
            self.f64(v);
        }
    }
    pub fn raw(&mut self, bytes: &[u8]) {
        self.u64(bytes.len() as u64);
        self.bytes.extend_from_slice(bytes);
    }
}

pub struct StateReader<'a> {
    rest: &'a [u8],
}

impl<'a> StateReader<'a> {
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

    pub fn u8(&mut self) -> Result<u8, DecodeError> {
        Ok(self.take(1)?[0])
    }
    pub fn u32(&mut self) -> Result<u32, DecodeError> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    pub fn u64(&mut self) -> Result<u64, DecodeError> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    pub fn i32(&mut self) -> Result<i32, DecodeError> {
        Ok(i32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    pub fn f64(&mut self) -> Result<f64, DecodeError> {
        Ok(f64::from_bits(self.u64()?))
    }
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
    pub fn raw(&mut self) -> Result<&'a [u8], DecodeError> {
        let n = self.u64()?;
        let n = usize::try_from(n).map_err(|_| DecodeError("length overflow".into()))?;
        self.take(n)
    }
    pub fn remaining(&self) -> usize {
        self.rest.len()
    }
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
