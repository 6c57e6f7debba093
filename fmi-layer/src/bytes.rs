//! A small little-endian byte codec for FMU state payloads: what
//! [`crate::Model::save_state`] writes and [`crate::Model::load_state`]
//! reads, in both versions' serialized FMU states.

/// Appends values to a byte buffer, for [`Reader`] to read back in the
/// same order:
///
/// ```
/// use fmi_layer::{Reader, Writer};
///
/// let mut w = Writer::default();
/// w.f64(-0.0);
/// w.bool(true);
/// w.bytes(b"ab");
/// let mut r = Reader::new(&w.buf);
/// assert!(r.f64()?.is_sign_negative());
/// assert!(r.bool()?);
/// assert_eq!(r.bytes()?, b"ab");
/// r.finish()?;
/// # Ok::<(), String>(())
/// ```
#[derive(Default)]
pub struct Writer {
    /// The bytes written so far.
    pub buf: Vec<u8>,
}

impl Writer {
    /// Appends an `f64`, 8 bytes, bit-exact (NaN payloads and -0 survive).
    pub fn f64(&mut self, x: f64) {
        self.buf.extend_from_slice(&x.to_bits().to_le_bytes());
    }
    /// Appends every element of `xs`, without a length (read back with
    /// [`Reader::f64s`], whose length is a constant).
    pub fn f64s(&mut self, xs: &[f64]) {
        xs.iter().for_each(|&x| self.f64(x));
    }
    /// Appends a `u64`, 8 bytes.
    pub fn u64(&mut self, x: u64) {
        self.buf.extend_from_slice(&x.to_le_bytes());
    }
    /// Appends a `u32`, 4 bytes.
    pub fn u32(&mut self, x: u32) {
        self.buf.extend_from_slice(&x.to_le_bytes());
    }
    /// Appends an `i32`, 4 bytes.
    pub fn i32(&mut self, x: i32) {
        self.buf.extend_from_slice(&x.to_le_bytes());
    }
    /// Appends a `bool`, one byte, 0 or 1.
    pub fn bool(&mut self, x: bool) {
        self.buf.push(x as u8);
    }
    /// Appends `b` after its length (a `u64`).
    pub fn bytes(&mut self, b: &[u8]) {
        self.u64(b.len() as u64);
        self.buf.extend_from_slice(b);
    }
}

/// Reads values back, failing with a message instead of panicking.
pub struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// A reader at the start of `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Reader { data, pos: 0 }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.data.len());
        match end {
            Some(end) => {
                let s = &self.data[self.pos..end];
                self.pos = end;
                Ok(s)
            }
            None => Err(format!(
                "truncated: wanted {n} bytes at offset {} of {}",
                self.pos,
                self.data.len()
            )),
        }
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }

    /// Reads what [`Writer::f64`] wrote.
    pub fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(u64::from_le_bytes(self.array()?)))
    }
    /// Reads `N` values that [`Writer::f64s`] wrote.
    pub fn f64s<const N: usize>(&mut self) -> Result<[f64; N], String> {
        let mut out = [0.0; N];
        for x in out.iter_mut() {
            *x = self.f64()?;
        }
        Ok(out)
    }
    /// Reads what [`Writer::u64`] wrote.
    pub fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.array()?))
    }
    /// Reads what [`Writer::u32`] wrote.
    pub fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    /// Reads what [`Writer::i32`] wrote.
    pub fn i32(&mut self) -> Result<i32, String> {
        Ok(i32::from_le_bytes(self.array()?))
    }
    /// Reads what [`Writer::bool`] wrote; a byte other than 0 or 1 is an error.
    pub fn bool(&mut self) -> Result<bool, String> {
        match self.take(1)?[0] {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!(
                "invalid boolean byte {b} at offset {}",
                self.pos - 1
            )),
        }
    }
    /// Reads what [`Writer::bytes`] wrote.
    pub fn bytes(&mut self) -> Result<&'a [u8], String> {
        let n = self.u64()?;
        let n = usize::try_from(n).map_err(|_| format!("length {n} too large"))?;
        self.take(n)
    }
    /// The number of bytes not read yet.
    pub fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }
    /// Fails unless everything was read.
    pub fn finish(&self) -> Result<(), String> {
        match self.remaining() {
            0 => Ok(()),
            n => Err(format!("{n} trailing bytes")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_truncation() {
        let mut w = Writer::default();
        w.f64(-0.5);
        w.u32(7);
        w.bool(true);
        w.bytes(b"abc");
        let mut r = Reader::new(&w.buf);
        assert_eq!(r.f64().unwrap(), -0.5);
        assert_eq!(r.u32().unwrap(), 7);
        assert!(r.bool().unwrap());
        assert_eq!(r.bytes().unwrap(), b"abc");
        assert!(r.finish().is_ok());
        let mut short = Reader::new(&w.buf[..5]);
        assert!(short.f64().unwrap_err().contains("truncated"));
        let mut huge = Reader::new(&[0xff; 8]);
        assert!(huge.bytes().is_err());
    }
}
