//! The per-tick digests of the world (FNV-1a 64, Fowler, Noll & Vo; offset
//! basis 0xcbf29ce484222325, prime 0x100000001b3), over 64-bit words as
//! little-endian bytes.
//!
//! Both are chains: each tick's digest starts from the previous tick's
//! (0 before tick 0), so the digest of tick `n` covers every tick up to `n`
//! and a state that went wrong once and converged back still shows.
//!
//! Two digests, because one of them must not depend on the renderer:
//! - the **simulation digest** covers the scripted state: the tick, its time
//!   (ns) and step, and for every entity in stable-id order its id and the
//!   `to_bits()` of every float: the camera (position, rotation, vertical
//!   field of view, aspect, near, far), each light (kind and cone angles,
//!   position, direction, colour, intensity, range) and each object pose
//!   (translation, rotation), as `state` describes them (the description the
//!   snapshot saves and restores). It is the same for any renderer, output
//!   setting or thread count.
//! - the **world digest** covers the previous world digest, this tick's
//!   simulation digest and the eye's state (the adaptation model's state
//!   floats and the white balance's fast and slow cone responses and
//!   displayed adapted white), which follows the rendered frames and so
//!   depends on the renderer.
//!
//! Frames themselves (HDR or display) are in neither.

/// An FNV-1a 64 accumulator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fnv1a64(u64);

impl Default for Fnv1a64 {
    fn default() -> Fnv1a64 {
        Fnv1a64(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a64 {
    pub fn bytes(&mut self, bytes: &[u8]) -> &mut Fnv1a64 {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
        self
    }
    pub fn word(&mut self, w: u64) -> &mut Fnv1a64 {
        self.bytes(&w.to_le_bytes())
    }
    pub fn f32(&mut self, v: f32) -> &mut Fnv1a64 {
        self.word(v.to_bits() as u64)
    }
    pub fn f64(&mut self, v: f64) -> &mut Fnv1a64 {
        self.word(v.to_bits())
    }
    pub fn f32s(&mut self, vs: &[f32]) -> &mut Fnv1a64 {
        for &v in vs {
            self.f32(v);
        }
        self
    }
    /// An optional float: a presence word, then its bits.
    pub fn opt_f32(&mut self, v: Option<f32>) -> &mut Fnv1a64 {
        match v {
            Some(v) => self.word(1).f32(v),
            None => self.word(0),
        }
    }
    pub fn finish(&self) -> u64 {
        self.0
    }
}

/// Text hashed as its UTF-8 bytes (`write!` into a digest).
impl std::fmt::Write for Fnv1a64 {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        self.bytes(s.as_bytes());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::Fnv1a64;

    #[test]
    fn matches_published_vectors_and_the_adapt_crate() {
        // Published FNV-1a 64 test vectors (Fowler, Noll & Vo): "" and "a".
        assert_eq!(Fnv1a64::default().finish(), 0xcbf29ce484222325);
        assert_eq!(Fnv1a64::default().bytes(b"a").finish(), 0xaf63dc4c8601ec8c);
        // Words as little-endian bytes, as eyelight-adapt's digest.
        let words = [1u64, 0xdead_beef, u64::MAX];
        let mut f = Fnv1a64::default();
        for w in words {
            f.word(w);
        }
        assert_eq!(f.finish(), eyelight_adapt::fnv1a64(words));
    }
}
