//! Snapshots of a walkthrough: the state a resumed run needs to continue
//! exactly as the uninterrupted run would have, in a versioned, checksummed
//! file written atomically.
//!
//! The file (all integers little-endian):
//!
//! | bytes | field |
//! |---|---|
//! | 8 | magic `EYESNAP` and 0x1a |
//! | 4 | format version ([`VERSION`]) |
//! | 8 | payload length, bytes (at most [`MAX_PAYLOAD`]) |
//! | 8 | compressed length, bytes |
//! | 8 | FNV-1a 64 of the compressed bytes |
//! | … | the payload, zlib-compressed (fdeflate) |
//!
//! The payload is a sequence of fields written by [`Enc`] and read back in
//! the same order by [`Dec`]: 64-bit words, floats as their bits (a float
//! comes back with the same bits, NaN included), byte strings with their
//! length. What it holds is decided by the caller: the world's part is
//! [`super::Walkthrough::save_state`]; `eyelight run` adds its plan and its
//! output accumulators.
//!
//! Reading refuses, with one line naming the file, a file that is not a
//! snapshot, of another version, truncated, damaged (checksum), or whose
//! fields do not parse; a length is checked against the bytes that remain
//! before anything is allocated for it.

use std::path::Path;

use anyhow::{bail, Context, Result};

use super::digest::Fnv1a64;

/// The first 8 bytes of every snapshot.
pub const MAGIC: [u8; 8] = *b"EYESNAP\x1a";
/// The format version this build writes and reads. Bump it whenever the
/// payload's fields change (a snapshot of another version is refused).
pub const VERSION: u32 = 2;
/// The largest payload a snapshot may hold, bytes (1 GiB).
pub const MAX_PAYLOAD: u64 = 1 << 30;
const HEADER: usize = 8 + 4 + 8 + 8 + 8;

/// Writes the fields of a payload.
#[derive(Debug, Default)]
pub struct Enc(pub Vec<u8>);

impl Enc {
    pub fn u8(&mut self, v: u8) -> &mut Enc {
        self.0.push(v);
        self
    }
    pub fn u64(&mut self, v: u64) -> &mut Enc {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    pub fn f32(&mut self, v: f32) -> &mut Enc {
        self.u64(v.to_bits() as u64)
    }
    pub fn f64(&mut self, v: f64) -> &mut Enc {
        self.u64(v.to_bits())
    }
    pub fn f32s(&mut self, vs: &[f32]) -> &mut Enc {
        for &v in vs {
            self.f32(v);
        }
        self
    }
    pub fn opt_f32(&mut self, v: Option<f32>) -> &mut Enc {
        match v {
            Some(v) => self.u8(1).f32(v),
            None => self.u8(0),
        }
    }
    /// A byte string: its length, then its bytes.
    pub fn bytes(&mut self, b: &[u8]) -> &mut Enc {
        self.u64(b.len() as u64);
        self.0.extend_from_slice(b);
        self
    }
    pub fn str(&mut self, s: &str) -> &mut Enc {
        self.bytes(s.as_bytes())
    }
}

/// Reads the fields of a payload back; every error says which field.
#[derive(Debug)]
pub struct Dec<'a> {
    rest: &'a [u8],
}

impl<'a> Dec<'a> {
    pub fn new(payload: &'a [u8]) -> Dec<'a> {
        Dec { rest: payload }
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8]> {
        if n > self.rest.len() {
            bail!("its {what} needs {n} bytes, {} are left", self.rest.len());
        }
        let (a, b) = self.rest.split_at(n);
        self.rest = b;
        Ok(a)
    }

    pub fn u8(&mut self, what: &str) -> Result<u8> {
        Ok(self.take(1, what)?[0])
    }
    pub fn u64(&mut self, what: &str) -> Result<u64> {
        let b = self.take(8, what)?;
        Ok(u64::from_le_bytes(b.try_into().expect("8 bytes")))
    }
    pub fn f32(&mut self, what: &str) -> Result<f32> {
        let w = self.u64(what)?;
        u32::try_from(w)
            .map(f32::from_bits)
            .map_err(|_| anyhow::anyhow!("its {what} is not a 32-bit float"))
    }
    pub fn f64(&mut self, what: &str) -> Result<f64> {
        Ok(f64::from_bits(self.u64(what)?))
    }
    pub fn f32s<const N: usize>(&mut self, what: &str) -> Result<[f32; N]> {
        let mut out = [0f32; N];
        for v in &mut out {
            *v = self.f32(what)?;
        }
        Ok(out)
    }
    pub fn opt_f32(&mut self, what: &str) -> Result<Option<f32>> {
        match self.u8(what)? {
            0 => Ok(None),
            1 => Ok(Some(self.f32(what)?)),
            t => bail!("its {what} has presence tag {t}"),
        }
    }
    pub fn bool(&mut self, what: &str) -> Result<bool> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            t => bail!("its {what} is {t}, not a flag"),
        }
    }
    /// A count of items of at least `min_item` bytes each, checked against
    /// the bytes left (so a damaged count allocates nothing).
    pub fn count(&mut self, min_item: usize, what: &str) -> Result<usize> {
        let n = self.u64(what)?;
        if n.saturating_mul(min_item.max(1) as u64) > self.rest.len() as u64 {
            bail!(
                "its {what} says {n} items, more than the {} bytes left hold",
                self.rest.len()
            );
        }
        Ok(n as usize)
    }
    pub fn bytes(&mut self, what: &str) -> Result<&'a [u8]> {
        let n = self.count(1, what)?;
        self.take(n, what)
    }
    pub fn str(&mut self, what: &str) -> Result<&'a str> {
        std::str::from_utf8(self.bytes(what)?)
            .map_err(|_| anyhow::anyhow!("its {what} is not UTF-8"))
    }
    /// The bytes not yet read.
    pub fn rest_len(&self) -> usize {
        self.rest.len()
    }
    /// Every byte was read.
    pub fn finish(&self) -> Result<()> {
        if !self.rest.is_empty() {
            bail!("{} bytes follow its last field", self.rest.len());
        }
        Ok(())
    }
}

/// The file bytes of a snapshot of `payload`.
pub fn encode(payload: &[u8]) -> Vec<u8> {
    let packed = fdeflate::compress_to_vec(payload);
    let mut out = Vec::with_capacity(HEADER + packed.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&(packed.len() as u64).to_le_bytes());
    out.extend_from_slice(&Fnv1a64::default().bytes(&packed).finish().to_le_bytes());
    out.extend_from_slice(&packed);
    out
}

/// The payload of the snapshot file bytes `file`; the error says what is
/// wrong (without the file's name, which [`read`] adds).
pub fn decode(file: &[u8]) -> Result<Vec<u8>> {
    if file.len() < 8 || file[..8] != MAGIC {
        bail!("not an eyelight snapshot (no EYESNAP header)");
    }
    if file.len() < HEADER {
        bail!(
            "truncated: {} bytes, the header alone has {HEADER}",
            file.len()
        );
    }
    let word = |at: usize| u64::from_le_bytes(file[at..at + 8].try_into().expect("8 bytes"));
    let version = u32::from_le_bytes(file[8..12].try_into().expect("4 bytes"));
    if version != VERSION {
        bail!("snapshot format version {version}; this eyelight reads version {VERSION}");
    }
    let (len, packed_len, sum) = (word(12), word(20), word(28));
    if len > MAX_PAYLOAD {
        bail!("its payload of {len} bytes is larger than {MAX_PAYLOAD}");
    }
    let body = &file[HEADER..];
    if (body.len() as u64) < packed_len {
        bail!(
            "truncated: {} of its {} bytes",
            file.len(),
            HEADER as u64 + packed_len
        );
    }
    if body.len() as u64 > packed_len {
        bail!("{} bytes follow its end", body.len() as u64 - packed_len);
    }
    if Fnv1a64::default().bytes(body).finish() != sum {
        bail!("damaged: its checksum does not match its contents");
    }
    let payload = fdeflate::decompress_to_vec_bounded(body, len as usize)
        .map_err(|_| anyhow::anyhow!("damaged: its payload does not decompress"))?;
    if payload.len() as u64 != len {
        bail!(
            "damaged: its payload has {} bytes, its header says {len}",
            payload.len()
        );
    }
    Ok(payload)
}

/// Write a snapshot of `payload` to `path` atomically.
pub fn write(path: &Path, payload: &[u8]) -> Result<()> {
    eyelight_hdr::write_atomic(path, &encode(payload))?;
    Ok(())
}

/// The payload of the snapshot at `path`; every error is one line naming
/// the file.
pub fn read(path: &Path) -> Result<Vec<u8>> {
    let file = std::fs::read(path)
        .with_context(|| format!("{}: cannot read the snapshot", path.display()))?;
    decode(&file).map_err(|e| anyhow::anyhow!("{}: {e:#}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_payload_comes_back_and_damage_is_named() {
        let mut e = Enc::default();
        e.u64(7)
            .f64(f64::NAN)
            .f32(-0.0)
            .str("corridor")
            .opt_f32(None);
        let file = encode(&e.0);
        let back = decode(&file).unwrap();
        let mut d = Dec::new(&back);
        assert_eq!(d.u64("a").unwrap(), 7);
        assert_eq!(d.f64("b").unwrap().to_bits(), f64::NAN.to_bits());
        assert_eq!(d.f32("c").unwrap().to_bits(), (-0.0f32).to_bits());
        assert_eq!(d.str("d").unwrap(), "corridor");
        assert_eq!(d.opt_f32("e").unwrap(), None);
        d.finish().unwrap();
        assert!(d_err(&mut Dec::new(&back[..3])).contains("needs 8 bytes"));

        let msg = |f: &[u8]| format!("{:#}", decode(f).unwrap_err());
        assert!(msg(b"PNG....").contains("not an eyelight snapshot"));
        assert!(msg(&file[..file.len() - 1]).contains("truncated"));
        let mut other = file.clone();
        other[8] = (VERSION + 1) as u8;
        assert!(msg(&other).contains(&format!("version {}", VERSION + 1)));
        let mut flipped = file.clone();
        *flipped.last_mut().unwrap() ^= 1;
        assert!(msg(&flipped).contains("checksum"));
    }

    fn d_err(d: &mut Dec) -> String {
        format!("{:#}", d.u64("tick").unwrap_err())
    }

    #[test]
    fn a_damaged_count_allocates_nothing() {
        let mut e = Enc::default();
        e.u64(u64::MAX);
        let mut d = Dec::new(&e.0);
        assert!(d.bytes("frames").is_err());
    }
}
