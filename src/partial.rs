//! Partial reference renders: the exact sums of a range of samples of one
//! frame (`eyelight reference … --samples A..B`), written by one process and
//! joined by `eyelight merge` into the frame one run of all samples gives,
//! bit for bit (the sums are integers, [`eyelight_reference::accum`]).
//!
//! The file (little-endian; docs/commands/merge.md):
//!
//! | bytes | what |
//! |---|---|
//! | 8 | magic `EYEPART\0` |
//! | 4 | format version, 1 |
//! | 4 | header length `h`, at most 64 KiB |
//! | `h` | header: UTF-8 lines `key=value` ([`Header`]) |
//! | `w·h·288` | per pixel, row-major: 12 fixed-point sums (total R, G, B, their squares, indirect R, G, B, their squares), each 3 × u64, least significant first, value `n·2⁻⁹⁶` |
//! | 8 | FNV-1a 64 (Fowler, Noll & Vo) of every byte before it |
//!
//! A reader checks the magic, the version and the header's bound, then that
//! the file's length is the one the header's frame size gives, before it
//! allocates the sums; then the digest.

use std::io::Read;
use std::path::Path;

use anyhow::{anyhow, bail, Context};
use eyelight_reference::accum::{LIMBS, PER_PIXEL};
use eyelight_reference::{Accumulation, MAX_PIXELS};

pub const MAGIC: &[u8; 8] = b"EYEPART\0";
pub const VERSION: u32 = 1;
/// The largest header, bytes.
pub const MAX_HEADER: u32 = 64 * 1024;

/// Bytes of one pixel's sums.
const PIXEL_BYTES: u64 = (PER_PIXEL * LIMBS * 8) as u64;

/// FNV-1a 64 over bytes (offset basis 0xcbf29ce484222325, prime
/// 0x100000001b3): the world's digest accumulator.
pub use eyelight_world::digest::Fnv1a64 as Fnv;

/// What a part says of itself. Two parts join when everything but
/// `input`, `first` and `end` is equal.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Header {
    /// The eyelight version that rendered it.
    pub eyelight: String,
    /// The input as given (informative: paths differ between machines).
    pub input: String,
    /// `tick N` or `camera N`.
    pub frame: String,
    pub width: u32,
    pub height: u32,
    pub bounces: String,
    pub emitters: String,
    pub seed: u64,
    pub jitter: bool,
    /// The samples per pixel of the whole render.
    pub spp: u32,
    /// The range of samples this part holds.
    pub first: u32,
    pub end: u32,
    /// FNV-1a 64 of the posed scene, lights and camera
    /// ([`crate::reference::scene_digest`]), hex.
    pub scene: String,
}

impl Header {
    fn text(&self) -> String {
        format!(
            "eyelight={}\ninput={}\nframe={}\nwidth={}\nheight={}\nbounces={}\nemitters={}\nseed={}\njitter={}\nspp={}\nfirst={}\nend={}\nscene={}\n",
            self.eyelight,
            self.input.replace('\n', " "),
            self.frame,
            self.width,
            self.height,
            self.bounces,
            self.emitters,
            self.seed,
            self.jitter,
            self.spp,
            self.first,
            self.end,
            self.scene
        )
    }

    fn parse(text: &str) -> anyhow::Result<Header> {
        let get = |k: &str| -> anyhow::Result<&str> {
            text.lines()
                .find_map(|l| l.strip_prefix(k).and_then(|r| r.strip_prefix('=')))
                .ok_or_else(|| anyhow!("its header has no '{k}'"))
        };
        let num = |k: &str| -> anyhow::Result<u64> {
            get(k)?
                .parse()
                .map_err(|_| anyhow!("its header's '{k}' is not a whole number"))
        };
        let small = |k: &str| -> anyhow::Result<u32> {
            u32::try_from(num(k)?).map_err(|_| anyhow!("its header's '{k}' is too large"))
        };
        Ok(Header {
            eyelight: get("eyelight")?.to_owned(),
            input: get("input")?.to_owned(),
            frame: get("frame")?.to_owned(),
            width: small("width")?,
            height: small("height")?,
            bounces: get("bounces")?.to_owned(),
            emitters: get("emitters")?.to_owned(),
            seed: num("seed")?,
            jitter: get("jitter")? == "true",
            spp: small("spp")?,
            first: small("first")?,
            end: small("end")?,
            scene: get("scene")?.to_owned(),
        })
    }

    /// The first setting in which `self` and `other` differ, as
    /// (name, self's value, other's value).
    pub fn difference(&self, other: &Header) -> Option<(&'static str, String, String)> {
        let fields = |h: &Header| {
            [
                ("eyelight version", h.eyelight.clone()),
                ("scene digest", h.scene.clone()),
                ("frame", h.frame.clone()),
                ("size", format!("{}x{}", h.width, h.height)),
                ("bounces", h.bounces.clone()),
                ("emitters", h.emitters.clone()),
                ("seed", h.seed.to_string()),
                ("jitter", h.jitter.to_string()),
                ("spp", h.spp.to_string()),
            ]
        };
        fields(self)
            .into_iter()
            .zip(fields(other))
            .find(|(a, b)| a.1 != b.1)
            .map(|(a, b)| (a.0, a.1, b.1))
    }
}

/// The bytes of a part.
pub fn encode(header: &Header, acc: &Accumulation) -> Vec<u8> {
    let text = header.text();
    let mut out = Vec::with_capacity(
        16 + text.len() + acc.width() as usize * acc.height() as usize * PIXEL_BYTES as usize + 8,
    );
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(text.as_bytes());
    for l in acc.limbs() {
        out.extend_from_slice(&l.to_le_bytes());
    }
    let mut f = Fnv::default();
    f.bytes(&out);
    out.extend_from_slice(&f.finish().to_le_bytes());
    out
}

/// Read the part at `path`: its header and its sums. Every problem is one
/// error naming the file.
pub fn read(path: &Path) -> anyhow::Result<(Header, Accumulation)> {
    read_inner(path, true)
        .and_then(|(h, a)| Ok((h, a.ok_or_else(|| anyhow!("no sums read"))?)))
        .with_context(|| path.display().to_string())
}

/// Read only the header of the part at `path` (and check the file's
/// length against it): what a merge checks before it reads any sums.
pub fn read_header(path: &Path) -> anyhow::Result<Header> {
    read_inner(path, false)
        .map(|(h, _)| h)
        .with_context(|| path.display().to_string())
}

fn read_inner(path: &Path, sums: bool) -> anyhow::Result<(Header, Option<Accumulation>)> {
    let mut file = std::fs::File::open(path)?;
    let len = file.metadata()?.len();
    let mut head = [0u8; 16];
    let mut got = 0;
    while got < head.len() {
        let n = file.read(&mut head[got..])?;
        if n == 0 {
            break;
        }
        got += n;
    }
    if got < 8 || &head[..8] != MAGIC {
        bail!("not an eyelight partial render (it does not start with 'EYEPART')");
    }
    if got < 16 {
        bail!("truncated: {len} bytes, shorter than the fixed header");
    }
    let version = u32::from_le_bytes(head[8..12].try_into()?);
    if version != VERSION {
        bail!("partial-render format version {version}; this eyelight reads version {VERSION}");
    }
    let hlen = u32::from_le_bytes(head[12..16].try_into()?);
    if hlen > MAX_HEADER {
        bail!("damaged: a header of {hlen} bytes (at most {MAX_HEADER})");
    }
    if len < 16 + hlen as u64 + 8 {
        bail!("truncated: {len} bytes, shorter than its header says");
    }
    let mut text = vec![0u8; hlen as usize];
    file.read_exact(&mut text)?;
    let text = String::from_utf8(text).map_err(|_| anyhow!("damaged: its header is not UTF-8"))?;
    let header = Header::parse(&text)?;
    let pixels = header.width as u64 * header.height as u64;
    if header.width == 0 || header.height == 0 || pixels > MAX_PIXELS {
        bail!(
            "damaged: frame size {}x{} (at most {MAX_PIXELS} pixels)",
            header.width,
            header.height
        );
    }
    if header.first >= header.end || header.end > header.spp {
        bail!(
            "damaged: samples {}..{} of {}",
            header.first,
            header.end,
            header.spp
        );
    }
    let want = 16 + hlen as u64 + pixels * PIXEL_BYTES + 8;
    if len != want {
        bail!(
            "truncated or damaged: {len} bytes, {want} expected for a {}x{} frame",
            header.width,
            header.height
        );
    }
    if !sums {
        return Ok((header, None));
    }
    let mut body = vec![0u8; (pixels * PIXEL_BYTES + 8) as usize];
    file.read_exact(&mut body)?;
    let (sums, tail) = body.split_at(body.len() - 8);
    let mut f = Fnv::default();
    f.bytes(&head);
    f.bytes(text.as_bytes());
    f.bytes(sums);
    if f.finish().to_le_bytes() != tail {
        bail!("damaged: its digest does not match its contents");
    }
    let limbs: Vec<u64> = sums
        .chunks_exact(8)
        .map(|c| u64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
        .collect();
    let acc = Accumulation::from_limbs(
        header.width,
        header.height,
        header.first,
        header.end - header.first,
        &limbs,
    )?;
    Ok((header, Some(acc)))
}

/// Parse `A..B` (a range of sample indices, A < B).
pub fn parse_range(s: &str) -> Result<(u32, u32), String> {
    let err = || format!("'{s}' is not a sample range A..B with A < B (e.g. 0..64)");
    let (a, b) = s.split_once("..").ok_or_else(err)?;
    let a: u32 = a.trim().parse().map_err(|_| err())?;
    let b: u32 = b.trim().parse().map_err(|_| err())?;
    if a >= b {
        return Err(err());
    }
    Ok((a, b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_64_matches_the_published_test_vectors() {
        // Fowler, Noll & Vo's reference values: "" and "a" and "foobar".
        for (s, want) in [
            ("", 0xcbf2_9ce4_8422_2325u64),
            ("a", 0xaf63_dc4c_8601_ec8c),
            ("foobar", 0x8594_4171_f739_67e8),
        ] {
            let mut f = Fnv::default();
            f.bytes(s.as_bytes());
            assert_eq!(f.finish(), want, "{s:?}");
        }
    }

    #[test]
    fn ranges_parse_and_bad_ones_are_refused() {
        assert_eq!(parse_range("0..64"), Ok((0, 64)));
        assert_eq!(parse_range("64..4096"), Ok((64, 4096)));
        for bad in ["64..64", "9..3", "0-64", "..8", "a..b"] {
            assert!(parse_range(bad).is_err(), "{bad}");
        }
    }
}
