//! Reading and writing images by path: format detection, the working-space
//! conversion of Radiance files, and atomic writes.

use std::fs;
use std::io::{BufReader, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use eyelight_color::Primaries;

use crate::error::{check_budget, HdrError, Problem};
use crate::exr_io::{self, ExrPrecision};
use crate::image::{Calibration, HdrImage, SourceInfo};
use crate::ldr::{self, PngDepth};
use crate::radiance;
use crate::{ReadOptions, WhiteHandling};

/// The formats read here, told apart by their first bytes (never by the
/// file name).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    OpenExr,
    Radiance,
    Png,
    Jpeg,
}

/// The format of a file from its magic bytes.
pub fn sniff(bytes: &[u8]) -> Option<Format> {
    match bytes {
        [0x76, 0x2f, 0x31, 0x01, ..] => Some(Format::OpenExr),
        [b'#', b'?', ..] => Some(Format::Radiance),
        [0x89, b'P', b'N', b'G', ..] => Some(Format::Png),
        [0xff, 0xd8, 0xff, ..] => Some(Format::Jpeg),
        _ => None,
    }
}

/// How much of a file is read to find its format and header (Radiance
/// headers and JPEG frame headers must lie within it; OpenEXR headers are
/// read from the file as far as they go).
pub const HEAD_BYTES: u64 = 1 << 20;

/// Read an image file (OpenEXR, Radiance, PNG, JPEG) into the working space.
///
/// The header is read and checked first — the pixel budget, and the file's
/// size against what the header can need — and only then the file: a
/// damaged header or a huge file is refused before its bytes are loaded.
/// PNG is decoded from the file as it is read; the other formats are read
/// whole, then decoded. Peak memory per pixel of each reader is stated in
/// README's "Reliability" section (measured by `cargo run --release -p eyelight-fuzz -- --memory`).
pub fn read_image(path: &Path, opts: &ReadOptions) -> Result<HdrImage, HdrError> {
    let io = |e| HdrError::io(path, e);
    let dec = |p| HdrError::decode(path, p);
    let mut file = fs::File::open(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    let mut head = Vec::new();
    (&mut file)
        .take(HEAD_BYTES)
        .read_to_end(&mut head)
        .map_err(io)?;
    let format = sniff(&head);
    let most = match format {
        Some(Format::OpenExr) => {
            file.seek(SeekFrom::Start(0)).map_err(io)?;
            crate::exr_guard::check_file_header(&mut file, len, opts).map_err(dec)?;
            len
        }
        Some(Format::Radiance) => {
            let h = radiance::parse_head(&head, opts.max_pixels).map_err(dec)?;
            radiance::max_file_bytes(&h)
        }
        Some(Format::Png) => {
            let (w, h) = ldr::png_size(&head).map_err(dec)?;
            check_budget(w, h, opts.max_pixels).map_err(dec)?;
            ldr::check_expansion(image::ImageFormat::Png, w, h, len).map_err(dec)?;
            file.seek(SeekFrom::Start(0)).map_err(io)?;
            let input = BufReader::new(file.take(len));
            let fmt = image::ImageFormat::Png;
            return ldr::decode_from(input, fmt, opts.max_pixels, len).map_err(dec);
        }
        Some(Format::Jpeg) => {
            let (w, h) = ldr::jpeg_size(&head).map_err(dec)?;
            check_budget(w, h, opts.max_pixels).map_err(dec)?;
            ldr::check_expansion(image::ImageFormat::Jpeg, w, h, len).map_err(dec)?;
            // A JPEG's entropy-coded data stays under 16 bytes per pixel
            // (64 coefficients of at most 32 bits per 8×8 block and
            // component at 4:4:4 is 12), plus up to 16 MiB of metadata.
            (16u64 << 20).saturating_add(w * h * 16)
        }
        None => return decode_image(&head, opts).map_err(dec),
    };
    if len > most {
        return Err(dec(Problem::Malformed(format!(
            "file of {len} bytes is larger than its header can need ({most} bytes)"
        ))));
    }
    let bytes = if len <= head.len() as u64 {
        head
    } else {
        let mut bytes = Vec::with_capacity(len as usize);
        file.seek(SeekFrom::Start(0)).map_err(io)?;
        file.take(len).read_to_end(&mut bytes).map_err(io)?;
        bytes
    };
    decode_image(&bytes, opts).map_err(dec)
}

/// Decode an image held in memory (see [`read_image`]).
pub fn decode_image(bytes: &[u8], opts: &ReadOptions) -> Result<HdrImage, Problem> {
    match sniff(bytes) {
        Some(Format::OpenExr) => exr_io::decode(bytes, opts),
        Some(Format::Radiance) => decode_radiance(bytes, opts),
        Some(Format::Png) => ldr::decode(bytes, image::ImageFormat::Png, opts.max_pixels),
        Some(Format::Jpeg) => ldr::decode(bytes, image::ImageFormat::Jpeg, opts.max_pixels),
        None if bytes.is_empty() => Err(Problem::Malformed("empty file".into())),
        None => Err(Problem::UnknownFormat),
    }
}

fn decode_radiance(bytes: &[u8], opts: &ReadOptions) -> Result<HdrImage, Problem> {
    let r = radiance::decode(bytes, opts.max_pixels)?;
    let mut pixels = r.pixels;
    let (src, what) = match (r.xyze, r.primaries) {
        (true, _) => (Some(Primaries::XYZ), "CIE XYZ (xyze)"),
        (false, Some(p)) => (Some(p), "header PRIMARIES"),
        (false, None) => (None, "Rec.709 D65 (no PRIMARIES)"),
    };
    let mut color_space = what.to_string();
    if let Some(p) = src {
        let cat = match opts.white {
            WhiteHandling::Colorimetric => None,
            WhiteHandling::Adapt(c) => Some(c),
        };
        let m = p
            .conversion_to(&Primaries::REC709, cat)
            .map_err(|e| Problem::Malformed(format!("PRIMARIES: {e}")))?
            .to_f32();
        if !m.is_identity() {
            pixels.iter_mut().for_each(|px| *px = m.apply(*px));
            color_space.push_str(" → Rec.709 D65");
        }
    }
    Ok(HdrImage {
        width: r.width,
        height: r.height,
        pixels,
        alpha: None,
        calibration: Calibration::Relative,
        source: SourceInfo {
            format: "Radiance HDR".into(),
            channels: "R,G,B".into(),
            sample_type: "rgbe".into(),
            compression: if r.rle { "rle" } else { "none" }.into(),
            layout: "scanlines".into(),
            color_space,
            file_bytes: bytes.len() as u64,
        },
    })
}

/// How to write an image; the format follows the file extension.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WriteOptions {
    /// EXR sample type (default f32).
    pub exr: ExrPrecision,
    /// PNG bit depth (default 8).
    pub png: PngDepth,
}

/// Write `img` to `path` by its extension: `.exr` (linear, with the working
/// space's chromaticities), `.hdr` (Radiance RGBE, linear), `.png`
/// (sRGB-encoded, values clipped to [0, 1]). The write is atomic: the bytes
/// go to a temporary file in the same directory, which is synced and then
/// renamed over `path`, so a reader never sees a partial file and an
/// interrupted run leaves the previous file intact.
pub fn write_image(path: &Path, img: &HdrImage, opts: WriteOptions) -> Result<(), HdrError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .unwrap_or_default();
    let bytes = match ext.as_str() {
        "exr" => exr_io::encode(img, opts.exr),
        "hdr" | "pic" => Ok(radiance::encode(img.width, img.height, &img.pixels)),
        "png" => ldr::encode_png(img, opts.png),
        _ => Err(format!(
            "unknown output extension '.{ext}' (use .exr, .hdr or .png)"
        )),
    }
    .map_err(|e| HdrError::encode(path, e))?;
    write_atomic(path, &bytes)
}

/// The folder `path` is written in and the temporary file [`write_atomic`]
/// writes first (`.NAME.tmp-PID` beside it).
fn temporary(path: &Path) -> Result<(PathBuf, PathBuf), HdrError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| HdrError::encode(path, "not a file path"))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    let tmp = dir.join(tmp_name);
    Ok((dir, tmp))
}

/// Check, before any work, that [`write_atomic`] can write `path`: its
/// folder exists and takes a new file (the temporary file is created there
/// and removed at once; `path` itself is not touched). A command calls it for
/// each of its outputs before reading its inputs' pixels or opening a device,
/// so that a missing or read-only folder is refused in a moment, not after
/// the work, and no output of several is written when a later one would fail.
/// The error names `path` and the OS's reason, like [`write_atomic`]'s.
pub fn check_output(path: &Path) -> Result<(), HdrError> {
    let (_, tmp) = temporary(path)?;
    fs::File::create(&tmp).map_err(|e| HdrError::io(path, e))?;
    fs::remove_file(&tmp).map_err(|e| HdrError::io(path, e))
}

/// Write `bytes` to `path` atomically: a temporary file in the same folder,
/// fsync, rename over `path`, fsync of the folder (so that the rename itself
/// survives a crash). A reader opening `path` meanwhile sees the previous
/// file or the new one, whole, never a partial one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), HdrError> {
    let (dir, tmp) = temporary(path)?;
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)?;
        fs::File::open(&dir)?.sync_all()
    })();
    result.map_err(|e| {
        let _ = fs::remove_file(&tmp);
        HdrError::io(path, e)
    })
}
