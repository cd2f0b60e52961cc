//! Low-level reader for OpenFOAM files: the `FoamFile` header (format,
//! class, `arch` label/scalar sizes), ASCII and binary lists, gzip.
//!
//! Binary lists are `N (` + N raw little-endian items + `)`; ASCII lists are
//! `N ( item item ... )` or the compact `N{value}`. Every error names the
//! file, the line and what was expected vs found.
//!
//! Nothing read is trusted: a count is checked against the bytes that are
//! left (and, for the compact form, against the length the caller expects)
//! before anything is allocated, every number must be finite, and `arch` is
//! parsed and honoured (label and scalar of 32 or 64 bits, little-endian).

use std::io::Read;
use std::path::{Path, PathBuf};

use super::error::FoamError;

/// Upper bound on the values of one list (2^31 doubles = 16 GiB): anything
/// larger is a corrupt count, not a mesh.
pub const MAX_LIST_VALUES: usize = 1 << 31;

/// Largest decompressed size of a `.gz` file (a gzip bomb is refused, not
/// inflated): 4 GiB is an ASCII vector field of ~90 M cells.
pub const MAX_GZIP_BYTES: u64 = 4 << 30;

/// ASCII lists of at least this many items are parsed on all threads.
pub const PAR_MIN_ITEMS: usize = 1 << 16;

/// Items a compact `N{v}` list may expand to when the caller knows no bound
/// (only the fuzz targets and tests: every reader passes one).
pub const MAX_COMPACT_ITEMS: usize = 1 << 20;

/// What length the caller expects of a list; a compact `N{v}` list is only
/// expanded within it, an explicit list is also bounded by its bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Len {
    /// No expectation (bounded by the bytes, compact lists by [`MAX_COMPACT_ITEMS`]).
    Any,
    /// Exactly `n` items, `what` saying why (e.g. "one per cell").
    Exactly(usize, &'static str),
    /// At most `n` items, `what` saying why.
    AtMost(usize, &'static str),
}

impl Len {
    fn check(self, n: usize) -> Result<(), String> {
        match self {
            Len::Exactly(m, what) if n != m => Err(format!("{m} items ({what})")),
            Len::AtMost(m, what) if n > m => Err(format!("at most {m} items ({what})")),
            _ => Ok(()),
        }
    }

    fn compact_cap(self) -> usize {
        match self {
            Len::Any => MAX_COMPACT_ITEMS,
            Len::Exactly(m, _) | Len::AtMost(m, _) => m,
        }
    }
}

/// Files at least this large are mapped rather than read: reading copies the
/// page cache into fresh memory (one page fault per 4 KiB), which cost as much
/// as converting a binary list (issue 15); mapping shares the cached pages.
pub const MAP_MIN_BYTES: u64 = 1 << 20;

/// A file's bytes: owned (small files, inflated gzip, in-memory input) or a
/// read-only mapping of a large file.
pub enum Bytes {
    Owned(Vec<u8>),
    Mapped(memmap2::Mmap),
}

impl std::ops::Deref for Bytes {
    type Target = [u8];
    fn deref(&self) -> &[u8] {
        match self {
            Bytes::Owned(v) => v,
            Bytes::Mapped(m) => m,
        }
    }
}

/// A file's bytes plus what its header says about them.
pub struct FoamFile {
    pub path: PathBuf,
    pub bytes: Bytes,
    pub binary: bool,
    pub class: String,
    /// The header's `note` (polyMesh files carry `nPoints:.. nCells:..` there).
    pub note: String,
    /// The header's `arch` as written (without quotes), empty when absent.
    pub arch: String,
    pub label_bytes: usize,
    pub scalar_bytes: usize,
    /// Offset just past the header.
    pub body: usize,
}

/// An empty vector with room for `n` items whose memory the kernel may back
/// with transparent huge pages: filling a fresh 24 MB buffer page by page
/// cost more than parsing it (one fault per 4 KiB); with 2 MiB pages far fewer.
pub fn big_vec<T>(n: usize) -> Vec<T> {
    let v: Vec<T> = Vec::with_capacity(n);
    let bytes = n.saturating_mul(std::mem::size_of::<T>());
    const HUGE: usize = 2 << 20;
    if bytes >= 2 * HUGE {
        let p = v.as_ptr() as usize;
        let start = (p + HUGE - 1) & !(HUGE - 1);
        let end = (p + bytes) & !(HUGE - 1);
        if end > start {
            // SAFETY: advice only, on whole pages inside this vector's own
            // allocation; it changes no contents and no mapping.
            unsafe {
                libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
            }
        }
    }
    v
}

/// A whole file: mapped when it is a regular file of at least
/// [`MAP_MIN_BYTES`], otherwise read into a [`big_vec`].
fn read_file(path: &Path) -> std::io::Result<Bytes> {
    let mut f = std::fs::File::open(path)?;
    let meta = f.metadata()?;
    if meta.is_file() && meta.len() >= MAP_MIN_BYTES {
        // SAFETY: the mapping is read-only and private to this FoamFile. The
        // readers read finished cases (a solver's written time directories);
        // a file truncated by another process while mapped would fault
        // (SIGBUS), which is the one risk a read() copy does not have.
        // `populate` maps the cached pages up front (one call, not one fault
        // per 64 KiB).
        let m = unsafe { memmap2::MmapOptions::new().populate().map(&f)? };
        return Ok(Bytes::Mapped(m));
    }
    let mut v = big_vec(meta.len() as usize + 1);
    f.read_to_end(&mut v)?;
    Ok(Bytes::Owned(v))
}

/// Resolves `path` or `path.gz`.
pub fn existing(path: &Path) -> Option<PathBuf> {
    if path.is_file() {
        return Some(path.to_path_buf());
    }
    let gz = PathBuf::from(format!("{}.gz", path.display()));
    gz.is_file().then_some(gz)
}

/// Inflates gzip `raw` (read from `path`), refusing more than `cap` bytes.
///
/// # Errors
/// [`FoamError::Io`] on corrupt data; [`FoamError::Parse`] past the cap.
pub fn gunzip_capped(path: &Path, raw: &[u8], cap: u64) -> Result<Vec<u8>, FoamError> {
    let mut out = Vec::with_capacity((raw.len().saturating_mul(4)).min(cap as usize));
    flate2::read::MultiGzDecoder::new(raw)
        .take(cap.saturating_add(1))
        .read_to_end(&mut out)
        .map_err(FoamError::io(path))?;
    if out.len() as u64 > cap {
        return Err(FoamError::Parse {
            path: path.to_path_buf(),
            line: 1,
            expected: format!("gzip data that inflates to at most {cap} bytes"),
            found: format!("more than {cap} bytes from {} compressed", raw.len()),
        });
    }
    Ok(out)
}

impl FoamFile {
    /// Reads `path` (or `path.gz`, inflated up to [`MAX_GZIP_BYTES`]) and parses its header.
    ///
    /// # Errors
    /// [`FoamError::Io`] when missing; [`FoamError::Parse`] on a bad header.
    pub fn open(path: &Path) -> Result<FoamFile, FoamError> {
        Self::open_capped(path, MAX_GZIP_BYTES)
    }

    /// [`FoamFile::open`] with an explicit cap on the inflated size of gzip files.
    ///
    /// # Errors
    /// As [`FoamFile::open`], plus a parse error past the cap.
    pub fn open_capped(path: &Path, gzip_cap: u64) -> Result<FoamFile, FoamError> {
        let real = existing(path).ok_or_else(|| FoamError::Io {
            path: path.to_path_buf(),
            cause: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file (nor .gz)"),
        })?;
        let raw = read_file(&real).map_err(FoamError::io(&real))?;
        let bytes = if raw.starts_with(&[0x1f, 0x8b]) {
            Bytes::Owned(gunzip_capped(&real, &raw, gzip_cap)?)
        } else {
            raw
        };
        FoamFile::parse_header(real, bytes)
    }

    /// A file from bytes in memory (tests, fuzzing, inflated data).
    ///
    /// # Errors
    /// [`FoamError::Parse`] on a bad header.
    pub fn from_bytes(path: PathBuf, bytes: Vec<u8>) -> Result<FoamFile, FoamError> {
        FoamFile::parse_header(path, Bytes::Owned(bytes))
    }

    fn parse_header(path: PathBuf, bytes: Bytes) -> Result<FoamFile, FoamError> {
        let mut f = FoamFile {
            path,
            bytes,
            binary: false,
            class: String::new(),
            note: String::new(),
            arch: String::new(),
            label_bytes: 4,
            scalar_bytes: 8,
            body: 0,
        };
        let mut c = Cursor { f: &f, pos: 0 };
        let w = c.word()?;
        if w != "FoamFile" {
            return Err(c.err("the `FoamFile` header", &w));
        }
        c.expect(b'{')?;
        let mut format = (String::new(), 0);
        let mut arch = (String::new(), 0);
        let mut class = String::new();
        let mut note = String::new();
        loop {
            c.skip_ws();
            if c.peek() == Some(b'}') {
                c.pos += 1;
                break;
            }
            let key_pos = c.pos;
            let key = c.word()?;
            let val = c.until_semicolon()?;
            match key.as_str() {
                "format" => format = (val, key_pos),
                "class" => class = val,
                "arch" => arch = (unquote(&val).to_string(), key_pos),
                "note" => note = unquote(&val).to_string(),
                _ => {}
            }
        }
        let body = c.pos;
        f.binary = match format.0.as_str() {
            "binary" => true,
            "ascii" => false,
            other => {
                return Err(FoamError::Parse {
                    path: f.path.clone(),
                    line: f.line_of(format.1),
                    expected: "format ascii or binary".into(),
                    found: if other.is_empty() { "no `format` entry".into() } else { format!("`{other}`") },
                });
            }
        };
        let (label_bytes, scalar_bytes) = parse_arch(&arch.0).map_err(|expected| FoamError::Parse {
            path: f.path.clone(),
            line: f.line_of(arch.1),
            expected,
            found: format!("arch \"{}\"", arch.0),
        })?;
        f.body = body;
        f.class = class;
        f.note = note;
        f.arch = arch.0;
        f.label_bytes = label_bytes;
        f.scalar_bytes = scalar_bytes;
        Ok(f)
    }

    /// 1-based line of byte offset `pos`.
    pub fn line_of(&self, pos: usize) -> usize {
        1 + self.bytes[..pos.min(self.bytes.len())].iter().filter(|&&b| b == b'\n').count()
    }

    pub fn cursor(&self) -> Cursor<'_> {
        Cursor { f: self, pos: self.body }
    }

    /// A cursor placed just after the first top-level occurrence of `keyword`.
    pub fn after_keyword(&self, keyword: &str) -> Result<Cursor<'_>, FoamError> {
        let mut c = self.cursor();
        loop {
            c.skip_ws();
            if c.pos >= self.bytes.len() {
                return Err(c.err(&format!("keyword `{keyword}`"), "end of file"));
            }
            let w = c.word()?;
            if w == keyword {
                return Ok(c);
            }
            // Skip this entry: up to `;` at depth 0 or a balanced `{}` block.
            c.skip_entry()?;
        }
    }

    /// A `key:value` number of the header's `note`, e.g. `nCells` of an owner file.
    pub fn note_count(&self, key: &str) -> Option<usize> {
        self.note.split_whitespace().find_map(|kv| kv.strip_prefix(key)?.strip_prefix(':')?.parse().ok())
    }

    fn arch_text(&self) -> String {
        if self.arch.is_empty() {
            "no arch: label=32, scalar=64".into()
        } else {
            format!("arch \"{}\"", self.arch)
        }
    }
}

fn unquote(s: &str) -> &str {
    s.strip_prefix('"').and_then(|s| s.strip_suffix('"')).unwrap_or(s)
}

/// `LSB;label=32;scalar=64` → (label bytes, scalar bytes); absent = OpenFOAM's default (4, 8).
fn parse_arch(arch: &str) -> Result<(usize, usize), String> {
    let (mut label, mut scalar) = (4, 8);
    for part in arch.split(';').map(str::trim).filter(|p| !p.is_empty()) {
        match part.split_once('=') {
            None if part == "LSB" => {}
            None if part == "MSB" => return Err("little-endian (LSB) binary data".into()),
            Some(("label", v)) => {
                label = match v {
                    "32" => 4,
                    "64" => 8,
                    _ => return Err(format!("label=32 or label=64, not `label={v}`")),
                }
            }
            Some(("scalar", v)) => {
                scalar = match v {
                    "32" => 4,
                    "64" => 8,
                    _ => {
                        return Err(format!(
                            "scalar=32 or scalar=64 (no extended precision), not `scalar={v}`"
                        ))
                    }
                }
            }
            _ => return Err(format!("arch parts LSB, label=N and scalar=N, not `{part}`")),
        }
    }
    Ok((label, scalar))
}

/// A position in a [`FoamFile`].
pub struct Cursor<'a> {
    pub f: &'a FoamFile,
    pub pos: usize,
}

fn snippet(bytes: &[u8], pos: usize) -> String {
    let end = (pos + 24).min(bytes.len());
    let s: String =
        String::from_utf8_lossy(&bytes[pos.min(end)..end]).chars().take_while(|c| *c != '\n').collect();
    if s.is_empty() {
        "end of file".into()
    } else {
        format!("`{s}`")
    }
}

/// A parse error inside a list, told which item of `n` it was in (item `i`).
fn at_item(i: usize, n: usize) -> impl FnOnce(FoamError) -> FoamError {
    move |e| match e {
        FoamError::Parse { path, line, expected, found } => {
            FoamError::Parse { path, line, expected: format!("{expected} (item {i} of {n})"), found }
        }
        e => e,
    }
}

/// Little-endian items of `S` bytes converted to f64 into a [`big_vec`], in
/// blocks that are checked finite while in L1 cache (one pass over memory,
/// not a copy plus a scan); `Err((index, value))` names the first
/// non-finite value. Sequential: with the output's page faults as the cost,
/// splitting over threads measured slower on the shared 2-core machine.
fn convert_finite<const S: usize>(
    raw: &[u8],
    total: usize,
    conv: impl Fn([u8; S]) -> f64,
) -> Result<Vec<f64>, (usize, f64)> {
    const BLOCK: usize = 512;
    let mut out = big_vec::<f64>(total);
    for block in raw.chunks(BLOCK * S) {
        let start = out.len();
        out.extend(block.chunks_exact(S).map(|c| {
            let mut a = [0u8; S];
            a.copy_from_slice(c);
            conv(a)
        }));
        // Branch-free test of the block; the position only on failure.
        if !out[start..].iter().fold(true, |ok, v| ok & v.is_finite()) {
            let bad = start + out[start..].iter().position(|v| !v.is_finite()).unwrap_or(0);
            return Err((bad, out[bad]));
        }
    }
    Ok(out)
}

/// 10^0 ..= 10^22: the powers of ten that are exact in f64.
const EXACT_POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18,
    1e19, 1e20, 1e21, 1e22,
];

/// 10^0 ..= 10^19 as integers.
const POW10_U64: [u64; 20] = {
    let mut t = [1u64; 20];
    let mut i = 1;
    while i < 20 {
        t[i] = t[i - 1] * 10;
        i += 1;
    }
    t
};

/// Leading ASCII digits of `b` from `i`: (value, end); eight at a time
/// while there are eight (SWAR: one 64-bit load, test and combine instead of
/// eight dependent multiply-adds). The value wraps past 19 digits (callers
/// refuse that many).
#[inline(always)]
fn digits(b: &[u8], mut i: usize) -> (u64, usize) {
    const LO: u64 = 0x3030_3030_3030_3030;
    const HI: u64 = 0xF0F0_F0F0_F0F0_F0F0;
    let mut v = 0u64;
    while let Some(w) = b.get(i..i + 8) {
        let x = u64::from_le_bytes([w[0], w[1], w[2], w[3], w[4], w[5], w[6], w[7]]);
        // Every byte in b'0'..=b'9': high nibble 3, and +6 does not carry out of it.
        if x & HI != LO || x.wrapping_add(0x0606_0606_0606_0606) & HI != LO {
            break;
        }
        let mut d = x - LO;
        d = d.wrapping_mul(10).wrapping_add(d >> 8);
        d = ((d & 0x0000_00FF_0000_00FF)
            .wrapping_mul(100 + (1_000_000 << 32))
            .wrapping_add(((d >> 16) & 0x0000_00FF_0000_00FF).wrapping_mul(1 + (10_000 << 32))))
            >> 32;
        v = v.wrapping_mul(100_000_000).wrapping_add(d);
        i += 8;
    }
    while let Some(d) = b.get(i).map(|c| c.wrapping_sub(b'0')).filter(|d| *d <= 9) {
        v = v.wrapping_mul(10).wrapping_add(u64::from(d));
        i += 1;
    }
    (v, i)
}

/// The number at the start of `b` when it is plain, `[+-]d+[.d+][(e|E)[+-]d{1,3}]`
/// with at most 19 significant digits, and exactly computable: a mantissa
/// below 2^53 times or over an exact power of ten is one correctly rounded
/// operation (Clinger's fast path), so the value is bit-identical to
/// fast_float's and so is the length read. `None` = not that form; the
/// caller then asks fast_float (which handles, or refuses, everything else).
#[inline(always)]
fn plain_number(b: &[u8]) -> Option<(f64, usize)> {
    let (neg, i) = match b.first() {
        Some(b'-') => (true, 1),
        Some(b'+') => (false, 1),
        _ => (false, 0),
    };
    let (int, j) = digits(b, i);
    if j == i {
        return None;
    }
    let (mut m, mut n_digits, mut exp, mut i) = (int, j - i, 0i32, j);
    if b.get(i) == Some(&b'.') {
        let (frac, j) = digits(b, i + 1);
        if j == i + 1 || n_digits + (j - i - 1) > 19 {
            return None;
        }
        m = m.wrapping_mul(POW10_U64[j - i - 1]).wrapping_add(frac);
        n_digits += j - i - 1;
        exp = -((j - i - 1) as i32);
        i = j;
    }
    if n_digits > 19 {
        return None;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        let (eneg, k) = match b.get(i + 1) {
            Some(b'-') => (true, i + 2),
            Some(b'+') => (false, i + 2),
            _ => (false, i + 1),
        };
        let (e, j) = digits(b, k);
        if j == k || j - k > 3 {
            return None;
        }
        exp += if eneg { -(e as i32) } else { e as i32 };
        i = j;
    }
    if m > 1 << 53 || exp.unsigned_abs() > 22 {
        return None;
    }
    let p = EXACT_POW10[exp.unsigned_abs() as usize];
    let v = if exp >= 0 { m as f64 * p } else { m as f64 / p };
    Some((if neg { -v } else { v }, i))
}

/// One item at `pos` in the common layout (spaces/newlines, plain numbers
/// each ended as [`ends_number`] demands), appended to `out`; the position
/// after it. `None` (nothing appended) for anything else, which the general
/// parser then reads or reports exactly as before.
#[inline(always)]
fn plain_item(b: &[u8], pos: usize, n_comp: usize, out: &mut Vec<f64>) -> Option<usize> {
    match n_comp {
        1 => plain_item_n::<1>(b, pos, out),
        3 => plain_item_n::<3>(b, pos, out),
        _ => None,
    }
}

#[inline(always)]
fn plain_item_n<const N: usize>(b: &[u8], mut pos: usize, out: &mut Vec<f64>) -> Option<usize> {
    #[inline(always)]
    fn ws(b: &[u8], mut pos: usize) -> usize {
        while matches!(b.get(pos), Some(b' ' | b'\n' | b'\t' | b'\r')) {
            pos += 1;
        }
        pos
    }
    let mut vals = [0.0f64; N];
    if N > 1 {
        pos = ws(b, pos);
        if b.get(pos) != Some(&b'(') {
            return None;
        }
        pos += 1;
    }
    for v in &mut vals {
        pos = ws(b, pos);
        let (x, used) = plain_number(b.get(pos..)?)?;
        pos += used;
        if !ends_number(b.get(pos)) {
            return None;
        }
        *v = x;
    }
    if N > 1 {
        pos = ws(b, pos);
        if b.get(pos) != Some(&b')') {
            return None;
        }
        pos += 1;
    }
    // `extend` of an array: a fixed-size store, not a memmove call.
    out.extend(vals);
    Some(pos)
}

/// Bytes that may follow a number: anything else glued to it (`1.5.5`,
/// `2x`) makes the token malformed rather than two numbers.
#[inline(always)]
fn ends_number(b: Option<&u8>) -> bool {
    // A table: this test follows every number of an ASCII list.
    const ENDS: [bool; 256] = {
        let mut t = [false; 256];
        let mut c = 0;
        while c < 256 {
            let b = c as u8;
            t[c] = b.is_ascii_whitespace() || matches!(b, b')' | b'(' | b';' | b'}' | b'{' | b'/' | b']');
            c += 1;
        }
        t
    };
    b.is_none_or(|&c| ENDS[c as usize])
}

impl<'a> Cursor<'a> {
    pub fn err(&self, expected: &str, found: &str) -> FoamError {
        FoamError::Parse {
            path: self.f.path.clone(),
            line: self.f.line_of(self.pos),
            expected: expected.to_string(),
            found: found.to_string(),
        }
    }

    fn err_here(&self, expected: &str) -> FoamError {
        self.err(expected, &snippet(&self.f.bytes, self.pos))
    }

    pub fn peek(&self) -> Option<u8> {
        self.f.bytes.get(self.pos).copied()
    }

    fn remaining(&self) -> usize {
        self.f.bytes.len().saturating_sub(self.pos)
    }

    /// Skips whitespace and `//`, `/* */` comments.
    pub fn skip_ws(&mut self) {
        let b = &self.f.bytes;
        loop {
            while self.pos < b.len() && b[self.pos].is_ascii_whitespace() {
                self.pos += 1;
            }
            if b.get(self.pos) == Some(&b'/') && b.get(self.pos + 1) == Some(&b'/') {
                while self.pos < b.len() && b[self.pos] != b'\n' {
                    self.pos += 1;
                }
            } else if b.get(self.pos) == Some(&b'/') && b.get(self.pos + 1) == Some(&b'*') {
                self.pos += 2;
                while self.pos + 1 < b.len() && !(b[self.pos] == b'*' && b[self.pos + 1] == b'/') {
                    self.pos += 1;
                }
                self.pos = (self.pos + 2).min(b.len());
            } else {
                return;
            }
        }
    }

    /// Whitespace between list items: the common case inline, comments via [`Cursor::skip_ws`].
    #[inline(always)]
    fn ws(&mut self) {
        let b = &self.f.bytes;
        while let Some(c) = b.get(self.pos) {
            match c {
                b' ' | b'\n' | b'\t' | b'\r' => self.pos += 1,
                b'/' => return self.skip_ws(),
                _ => return,
            }
        }
    }

    pub fn expect(&mut self, ch: u8) -> Result<(), FoamError> {
        self.skip_ws();
        if self.peek() == Some(ch) {
            self.pos += 1;
            Ok(())
        } else {
            Err(self.err_here(&format!("`{}`", ch as char)))
        }
    }

    #[inline(always)]
    fn expect_fast(&mut self, ch: u8) -> Result<(), FoamError> {
        self.ws();
        if self.peek() == Some(ch) {
            self.pos += 1;
            Ok(())
        } else {
            Err(self.err_here(&format!("`{}`", ch as char)))
        }
    }

    /// A word: identifier, keyword or quoted string (quotes kept).
    pub fn word(&mut self) -> Result<String, FoamError> {
        self.skip_ws();
        let b = &self.f.bytes;
        let start = self.pos;
        if b.get(self.pos) == Some(&b'"') {
            self.pos += 1;
            while self.pos < b.len() && b[self.pos] != b'"' {
                self.pos += 1;
            }
            self.pos = (self.pos + 1).min(b.len());
        } else {
            while self.pos < b.len() {
                let c = b[self.pos];
                if c.is_ascii_whitespace() || matches!(c, b';' | b'{' | b'}' | b'(' | b')' | b'[' | b']') {
                    break;
                }
                // `List<scalar>` keeps its angle brackets.
                self.pos += 1;
            }
        }
        if self.pos == start {
            return Err(self.err_here("a word"));
        }
        Ok(String::from_utf8_lossy(&b[start..self.pos]).into_owned())
    }

    /// The rest of an entry up to `;`; a `;` inside quotes (`arch
    /// "LSB;label=32;scalar=64"`) belongs to the value.
    fn until_semicolon(&mut self) -> Result<String, FoamError> {
        self.skip_ws();
        let b = &self.f.bytes;
        let start = self.pos;
        let mut quoted = false;
        while self.pos < b.len() && (quoted || b[self.pos] != b';') {
            match (b[self.pos], quoted) {
                (b'"', _) => quoted = !quoted,
                (b'\n', true) => return Err(self.err("a closing `\"` on the same line", "end of line")),
                (b'}', false) => return Err(self.err_here("`;`")),
                _ => {}
            }
            self.pos += 1;
        }
        if self.pos >= b.len() {
            return Err(self.err("`;`", "end of file"));
        }
        let s = String::from_utf8_lossy(&b[start..self.pos]).trim().to_string();
        self.pos += 1;
        Ok(s)
    }

    /// Skips the rest of a dictionary entry (`... ;` or `{ ... }`).
    fn skip_entry(&mut self) -> Result<(), FoamError> {
        let b = &self.f.bytes;
        let mut depth = 0i32;
        while self.pos < b.len() {
            match b[self.pos] {
                b'{' | b'(' | b'[' => depth += 1,
                b'}' | b')' | b']' => {
                    depth -= 1;
                    if depth == 0 && b[self.pos] == b'}' {
                        self.pos += 1;
                        return Ok(());
                    }
                }
                b';' if depth == 0 => {
                    self.pos += 1;
                    return Ok(());
                }
                _ => {}
            }
            self.pos += 1;
        }
        Err(self.err("the end of an entry (`;` or `}`)", "end of file"))
    }

    /// An integer count or label (digits only, no allocation).
    #[inline]
    pub fn label(&mut self) -> Result<i64, FoamError> {
        self.ws();
        let b = &self.f.bytes;
        let start = self.pos;
        let neg = match b.get(self.pos) {
            Some(b'-') => {
                self.pos += 1;
                true
            }
            Some(b'+') => {
                self.pos += 1;
                false
            }
            _ => false,
        };
        let digits = self.pos;
        let mut v: i64 = 0;
        while let Some(d) = b.get(self.pos).filter(|c| c.is_ascii_digit()) {
            match v.checked_mul(10).and_then(|v| v.checked_add(i64::from(d - b'0'))) {
                Some(n) => v = n,
                None => {
                    self.pos = start;
                    return Err(self.err_here("an integer that fits 64 bits"));
                }
            }
            self.pos += 1;
        }
        if self.pos == digits || !ends_number(b.get(self.pos)) {
            self.pos = start;
            return Err(self.err_here("an integer"));
        }
        Ok(if neg { -v } else { v })
    }

    /// A finite floating-point number.
    #[inline]
    pub fn scalar(&mut self) -> Result<f64, FoamError> {
        self.ws();
        let b = &self.f.bytes;
        let start = self.pos;
        match fast_float2::parse_partial::<f64, _>(&b[start..]) {
            Ok((v, used)) if ends_number(b.get(start + used)) => {
                if !v.is_finite() {
                    return Err(self.err("a finite number", &snippet(b, start)));
                }
                self.pos = start + used;
                Ok(v)
            }
            _ => Err(self.err_here("a number")),
        }
    }

    /// The count before a list, checked non-negative and against `len`.
    fn count(&mut self, n_comp: usize, len: Len) -> Result<(usize, usize), FoamError> {
        let start = self.pos;
        let n = self.label()?;
        if n < 0 {
            return Err(self.err("a non-negative list length", &n.to_string()));
        }
        let n = usize::try_from(n).unwrap_or(usize::MAX);
        if let Err(expected) = len.check(n) {
            self.pos = start;
            return Err(self.err(&format!("a list of {expected}"), &format!("length {n}")));
        }
        let total = n.checked_mul(n_comp).filter(|t| *t <= MAX_LIST_VALUES).ok_or_else(|| {
            self.err(&format!("a list of at most {MAX_LIST_VALUES} values"), &format!("length {n}"))
        })?;
        Ok((n, total))
    }

    /// Whether a compact uniform list `N{value}` follows the count `n`: if
    /// so its length is bounded by what the caller expects (`len`) and the
    /// cursor is moved past `{`. The one rule of number and label lists.
    fn compact_open(&mut self, n: usize, len: Len) -> Result<bool, FoamError> {
        self.skip_ws();
        if self.peek() != Some(b'{') {
            return Ok(false);
        }
        let cap = len.compact_cap();
        if n > cap {
            return Err(
                self.err(&format!("a uniform list `N{{..}}` of at most {cap} items"), &format!("length {n}"))
            );
        }
        self.pos += 1;
        Ok(true)
    }

    /// Refuses `n` ASCII `what` (items, labels) that need at least
    /// `min_bytes` when fewer bytes are left: the list's length is bounded
    /// by its bytes before anything is allocated for it.
    fn ascii_room(&self, n: usize, what: &str, min_bytes: usize) -> Result<(), FoamError> {
        if min_bytes > self.remaining() + 1 {
            return Err(self.err(
                &format!("{n} ASCII {what} (at least {min_bytes} bytes)"),
                &format!("only {} bytes before end of file", self.remaining()),
            ));
        }
        Ok(())
    }

    /// A list of `n_comp`-component values (`n_comp` = 1 for scalars, 3 for
    /// vectors), ASCII or binary, as f64, of any length (see [`Cursor::number_list_len`]).
    pub fn number_list(&mut self, n_comp: usize, label: bool) -> Result<Vec<f64>, FoamError> {
        self.number_list_len(n_comp, label, Len::Any)
    }

    /// A list of `n_comp`-component values whose length must satisfy `len`.
    /// `label` selects the label byte size for binary items instead of the
    /// scalar size. Every value must be finite.
    pub fn number_list_len(&mut self, n_comp: usize, label: bool, len: Len) -> Result<Vec<f64>, FoamError> {
        let (n, total) = self.count(n_comp, len)?;
        if self.compact_open(n, len)? {
            let mut v = Vec::with_capacity(n_comp);
            self.item_into(n_comp, &mut v)?;
            self.expect(b'}')?;
            let mut out = Vec::with_capacity(total);
            for _ in 0..n {
                out.extend_from_slice(&v);
            }
            return Ok(out);
        }
        self.expect(b'(')?;
        if self.f.binary {
            let size = if label { self.f.label_bytes } else { self.f.scalar_bytes };
            let raw = self.binary_items(n, n_comp, size)?;
            let out = match (size, label) {
                (8, false) => convert_finite(raw, total, f64::from_le_bytes),
                (4, false) => convert_finite(raw, total, |c| f64::from(f32::from_le_bytes(c))),
                // Labels as f64 are always finite.
                (8, true) => convert_finite(raw, total, |c| i64::from_le_bytes(c) as f64),
                _ => convert_finite(raw, total, |c| f64::from(i32::from_le_bytes(c))),
            };
            let out = out.map_err(|(bad, v)| {
                self.err("finite binary values", &format!("{v} at item {} of {n}", bad / n_comp))
            })?;
            self.expect(b')')?;
            return Ok(out);
        }
        // Every ASCII item takes at least 2 bytes (`1 `), a vector 2·n + 1 (`(1 2 3)`).
        let min_bytes = if n_comp == 1 { 2 * n } else { (2 * n_comp + 1) * n };
        self.ascii_room(n, "items", min_bytes)?;
        if n >= PAR_MIN_ITEMS && rayon::current_num_threads() > 1 {
            if let Some(out) = self.par_ascii(n, n_comp) {
                self.expect(b')')?;
                return Ok(out);
            }
        }
        let mut out = big_vec(total);
        for i in 0..n {
            self.item_into(n_comp, &mut out).map_err(at_item(i, n))?;
        }
        self.expect(b')')?;
        Ok(out)
    }

    /// An ASCII list body parsed by all threads: the bytes after `(` are cut
    /// at line starts that begin an item, each piece parsed on its own until
    /// its end or the list's `)`, the pieces joined in order. `None` whenever
    /// that is not exactly the `n` items the sequential parse would give (a
    /// piece that fails, a wrong count): the caller then parses sequentially,
    /// which also yields the precise error.
    fn par_ascii(&mut self, n: usize, n_comp: usize) -> Option<Vec<f64>> {
        use rayon::prelude::*;
        let b = &self.f.bytes;
        let (start, end) = (self.pos, b.len());
        let threads = rayon::current_num_threads().min(16);
        let starts_item = |c: u8| {
            if n_comp == 1 {
                c.is_ascii_digit() || matches!(c, b'-' | b'+' | b'.')
            } else {
                c == b'('
            }
        };
        let mut cuts = vec![start];
        for t in 1..threads {
            let mut p = (start + (end - start) / threads * t).max(*cuts.last()?);
            loop {
                p += b[p..].iter().position(|&c| c == b'\n')? + 1;
                if b.get(p).is_some_and(|&c| starts_item(c)) {
                    break;
                }
            }
            cuts.push(p);
        }
        cuts.push(end);
        let want = n * n_comp;
        let f = self.f;
        let parts: Vec<Option<(Vec<f64>, Option<usize>)>> = (0..cuts.len() - 1)
            .into_par_iter()
            .map(|i| {
                let mut c = Cursor { f, pos: cuts[i] };
                // The first piece has room for the whole list: it becomes the
                // result, so only the later pieces are copied.
                let cap = if i == 0 { want } else { want.min((cuts[i + 1] - cuts[i]) / 2 + 1) };
                let mut vals = big_vec(cap);
                loop {
                    c.ws();
                    if c.pos >= cuts[i + 1] {
                        return Some((vals, None));
                    }
                    if c.peek() == Some(b')') {
                        return Some((vals, Some(c.pos)));
                    }
                    if vals.len() >= want {
                        return None;
                    }
                    c.item_into(n_comp, &mut vals).ok()?;
                }
            })
            .collect();
        let mut out: Vec<f64> = Vec::new();
        for part in parts {
            let (vals, closed) = part?;
            if out.is_empty() {
                out = vals;
            } else {
                out.extend_from_slice(&vals);
            }
            if let Some(p) = closed {
                if out.len() != want {
                    return None;
                }
                self.pos = p;
                return Some(out);
            }
        }
        None
    }

    /// The `n`·`n_comp` raw items of `size` bytes after `(`, cursor moved past them.
    fn binary_items(&mut self, n: usize, n_comp: usize, size: usize) -> Result<&'a [u8], FoamError> {
        let nbytes = n.saturating_mul(n_comp).saturating_mul(size);
        if nbytes > self.remaining() {
            return Err(self.err(
                &format!("{n} binary items of {n_comp}×{size} bytes ({})", self.f.arch_text()),
                &format!("only {} bytes before end of file", self.remaining()),
            ));
        }
        let raw = &self.f.bytes[self.pos..self.pos + nbytes];
        self.pos += nbytes;
        if self.peek() != Some(b')') {
            return Err(self.err(
                &format!("`)` after {n} binary items of {n_comp}×{size} bytes ({})", self.f.arch_text()),
                &snippet(&self.f.bytes, self.pos),
            ));
        }
        Ok(raw)
    }

    /// One ASCII item appended to `out` (no allocation per item): the
    /// common layout by [`plain_item`], anything else (comments, unusual
    /// numbers, errors) by the general path below.
    #[inline(always)]
    fn item_into(&mut self, n_comp: usize, out: &mut Vec<f64>) -> Result<(), FoamError> {
        if let Some(p) = plain_item(&self.f.bytes, self.pos, n_comp, out) {
            self.pos = p;
            return Ok(());
        }
        if n_comp == 1 {
            out.push(self.scalar()?);
            return Ok(());
        }
        self.expect_fast(b'(')?;
        for _ in 0..n_comp {
            out.push(self.scalar()?);
        }
        self.expect_fast(b')')
    }

    /// Label list (ASCII or binary) as usize values, each below `bound`
    /// (`what` names the bound in errors), length checked against `len`.
    pub fn label_list_len(&mut self, len: Len, bound: usize, what: &str) -> Result<Vec<usize>, FoamError> {
        let (n, _) = self.count(1, len)?;
        let check = |c: &Cursor<'_>, v: i64, i: usize| -> Result<usize, FoamError> {
            match usize::try_from(v) {
                Ok(u) if u < bound => Ok(u),
                _ => {
                    Err(c.err(&format!("labels in 0..{bound} ({what})"), &format!("{v} at item {i} of {n}")))
                }
            }
        };
        if self.compact_open(n, len)? {
            let v = self.label()?;
            let v = check(self, v, 0)?;
            self.expect(b'}')?;
            return Ok(vec![v; n]);
        }
        self.expect(b'(')?;
        if self.f.binary {
            let size = self.f.label_bytes;
            let start = self.pos;
            let raw = self.binary_items(n, 1, size)?;
            let mut out = Vec::with_capacity(n);
            let at = Cursor { f: self.f, pos: start };
            if size == 8 {
                for (i, c) in raw.chunks_exact(8).enumerate() {
                    out.push(check(&at, i64::from_le_bytes(c.try_into().unwrap_or([0; 8])), i)?);
                }
            } else {
                for (i, c) in raw.chunks_exact(4).enumerate() {
                    out.push(check(&at, i64::from(i32::from_le_bytes(c.try_into().unwrap_or([0; 4]))), i)?);
                }
            }
            self.expect(b')')?;
            return Ok(out);
        }
        // Every ASCII label takes at least 2 bytes (`1 `).
        self.ascii_room(n, "labels", 2 * n)?;
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let v = self.label().map_err(at_item(i, n))?;
            out.push(check(self, v, i)?);
        }
        self.expect(b')')?;
        Ok(out)
    }

    /// Label list of any length with non-negative labels.
    pub fn label_list(&mut self) -> Result<Vec<usize>, FoamError> {
        self.label_list_len(Len::Any, usize::MAX, "non-negative")
    }

    /// ASCII `faceList`: `N ( 4(a b c d) 3(a b c) ... )`, flattened to
    /// offsets + labels like `faceCompactList`. Point labels must be below `n_points`.
    pub fn face_list_ascii_bounded(
        &mut self,
        n_points: usize,
    ) -> Result<(Vec<usize>, Vec<usize>), FoamError> {
        let n = self.label()?;
        if n < 0 {
            return Err(self.err("a non-negative face count", &n.to_string()));
        }
        let n = usize::try_from(n).unwrap_or(usize::MAX);
        self.expect(b'(')?;
        // The shortest face is `3(0 1 2)`: 8 bytes.
        if n.saturating_mul(8) > self.remaining() + 1 {
            return Err(self.err(
                &format!("{n} faces (at least {} bytes)", n.saturating_mul(8)),
                &format!("only {} bytes before end of file", self.remaining()),
            ));
        }
        let mut offsets = Vec::with_capacity(n + 1);
        let mut labels = Vec::with_capacity(n * 4);
        offsets.push(0);
        for i in 0..n {
            let k = self.label()?;
            if k < 3 || (k as u64).saturating_mul(2) > self.remaining() as u64 {
                return Err(
                    self.err(&format!("a face with at least 3 points (face {i} of {n})"), &k.to_string())
                );
            }
            self.expect_fast(b'(')?;
            for _ in 0..k {
                let l = self.label()?;
                match usize::try_from(l) {
                    Ok(u) if u < n_points => labels.push(u),
                    _ => {
                        return Err(self.err(
                            &format!("a point label in 0..{n_points} (face {i} of {n})"),
                            &l.to_string(),
                        ))
                    }
                }
            }
            self.expect_fast(b')')?;
            offsets.push(labels.len());
        }
        self.expect(b')')?;
        Ok((offsets, labels))
    }

    /// [`Cursor::face_list_ascii_bounded`] without a point count.
    pub fn face_list_ascii(&mut self) -> Result<(Vec<usize>, Vec<usize>), FoamError> {
        self.face_list_ascii_bounded(usize::MAX)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(text: &[u8]) -> FoamFile {
        FoamFile::from_bytes(PathBuf::from("mem/U"), text.to_vec()).unwrap()
    }

    fn binary(arch: &str, n: usize, payload: &[u8]) -> FoamFile {
        let mut b =
            format!("FoamFile {{ format binary; class labelList; arch \"{arch}\"; }}\n{n}\n(").into_bytes();
        b.extend_from_slice(payload);
        b.extend_from_slice(b")\n");
        file(&b)
    }

    #[test]
    fn ascii_and_binary_lists_parse() {
        let f = file(b"FoamFile { version 2.0; format ascii; class volVectorField; object U; }\n// c\nx 2\n(\n(1 2 3)\n(4 5 6.5e-1)\n)\n;");
        let mut c = f.after_keyword("x").unwrap();
        assert_eq!(c.number_list(3, false).unwrap(), vec![1.0, 2.0, 3.0, 4.0, 5.0, 0.65]);

        let payload: Vec<u8> = [7i32, 8, 9].iter().flat_map(|v| v.to_le_bytes()).collect();
        let f = binary("LSB;label=32;scalar=64", 3, &payload);
        assert_eq!((f.label_bytes, f.scalar_bytes), (4, 8));
        assert_eq!(f.cursor().label_list().unwrap(), vec![7, 8, 9]);
        let f = file(b"FoamFile { format ascii; class labelList; }\n4{2}\n");
        assert_eq!(f.cursor().label_list().unwrap(), vec![2, 2, 2, 2]);
        let f = file(b"FoamFile { format ascii; class scalarField; }\n3 ( 1 /* c */ -2.5e+1\n+3 )");
        assert_eq!(f.cursor().number_list(1, false).unwrap(), vec![1.0, -25.0, 3.0]);
    }

    #[test]
    fn arch_is_parsed_whole_and_honoured() {
        // Regression: the header value was cut at the first `;` inside the quotes,
        // so label=64 / scalar=32 files were read with the default sizes.
        let payload: Vec<u8> = [7i64, 1 << 40].iter().flat_map(|v| v.to_le_bytes()).collect();
        let f = binary("LSB;label=64;scalar=64", 2, &payload);
        assert_eq!(f.label_bytes, 8);
        assert_eq!(f.arch, "LSB;label=64;scalar=64");
        assert_eq!(f.cursor().label_list().unwrap(), vec![7, 1 << 40]);
        let payload: Vec<u8> = [1.5f32, -2.0, 0.25].iter().flat_map(|v| v.to_le_bytes()).collect();
        let f = binary("LSB;label=32;scalar=32", 3, &payload);
        assert_eq!(f.scalar_bytes, 4);
        assert_eq!(f.cursor().number_list(1, false).unwrap(), vec![1.5, -2.0, 0.25]);
        for (arch, says) in [
            ("MSB;label=32;scalar=64", "little-endian"),
            ("LSB;label=16;scalar=64", "label=16"),
            ("LSB;label=32;scalar=128", "scalar=128"),
            ("LSB;label=32;scalar=sixty", "scalar=sixty"),
            ("LSB;bogus", "bogus"),
        ] {
            let b = format!("FoamFile {{ format binary;\n arch \"{arch}\"; }}\n0()");
            let e = FoamFile::from_bytes("m/p".into(), b.into_bytes()).err().unwrap().to_string();
            assert!(e.starts_with("m/p:2:") && e.contains(says) && e.contains(arch), "{e}");
        }
        // A lying header: says 64-bit scalars, holds 32-bit ones.
        let payload: Vec<u8> = [1.0f32, 2.0, 3.0, 4.0].iter().flat_map(|v| v.to_le_bytes()).collect();
        let e = binary("LSB;label=32;scalar=64", 4, &payload).cursor().number_list(1, false).unwrap_err();
        assert!(e.to_string().contains("arch \"LSB;label=32;scalar=64\""), "{e}");
        // And the reverse: says 32, holds 64 → no `)` where the items end.
        let payload: Vec<u8> = [1.0f64, 2.0].iter().flat_map(|v| v.to_le_bytes()).collect();
        let e = binary("LSB;label=32;scalar=32", 2, &payload).cursor().number_list(1, false).unwrap_err();
        assert!(e.to_string().contains("`)` after 2 binary items of 1×4 bytes"), "{e}");
    }

    #[test]
    fn huge_compact_lists_are_refused_before_allocating() {
        // Regression: `N{v}` with a huge N expanded to tens of GB.
        let f = file(b"FoamFile { format ascii; class vectorField; }\n700000000{(1 2 3)}\n");
        let e = f.cursor().number_list(3, false).unwrap_err().to_string();
        assert!(e.contains("uniform list") && e.contains("700000000"), "{e}");
        let e =
            f.cursor().number_list_len(3, false, Len::Exactly(8, "one per cell")).unwrap_err().to_string();
        assert!(e.contains("8 items (one per cell)") && e.contains("length 700000000"), "{e}");
        let f = file(b"FoamFile { format ascii; class vectorField; }\n8{(1 2 3)}\n");
        assert_eq!(f.cursor().number_list_len(3, false, Len::Exactly(8, "cells")).unwrap().len(), 24);
        let f = file(b"FoamFile { format ascii; class labelList; }\n2000000000{0}\n");
        assert!(f.cursor().label_list_len(Len::AtMost(6, "faces"), 10, "cells").is_err());
    }

    #[test]
    fn non_finite_values_are_refused_naming_line() {
        for bad in ["nan", "inf", "-Infinity", "1e999"] {
            let t =
                format!("FoamFile {{ format ascii; class vectorField; }}\n2\n(\n(1 2 3)\n(4 {bad} 6)\n)\n");
            let e = file(t.as_bytes()).cursor().number_list(3, false).unwrap_err().to_string();
            assert!(
                e.starts_with("mem/U:5:") && e.contains("finite") && e.contains("item 1 of 2"),
                "{bad}: {e}"
            );
        }
        let payload: Vec<u8> = [1.0f64, f64::NAN].iter().flat_map(|v| v.to_le_bytes()).collect();
        let e = binary("LSB;label=32;scalar=64", 2, &payload).cursor().number_list(1, false).unwrap_err();
        assert!(
            e.to_string().contains("finite binary values") && e.to_string().contains("item 1 of 2"),
            "{e}"
        );
    }

    #[test]
    fn malformed_numbers_and_labels_are_errors() {
        for bad in ["1.5.5", "2x", "--1", "."] {
            let t = format!("FoamFile {{ format ascii; class scalarField; }}\n2 ( 1 {bad} )");
            assert!(file(t.as_bytes()).cursor().number_list(1, false).is_err(), "{bad}");
        }
        let f = file(b"FoamFile { format ascii; class labelList; }\n2 ( 1 99999999999999999999 )");
        assert!(f.cursor().label_list().unwrap_err().to_string().contains("64 bits"));
        let f = file(b"FoamFile { format ascii; class labelList; }\n3 ( 1 -2 3 )");
        assert!(f.cursor().label_list().unwrap_err().to_string().contains("-2 at item 1"));
        let f = file(b"FoamFile { format ascii; class labelList; }\n3 ( 1 5 3 )");
        let e = f.cursor().label_list_len(Len::Any, 4, "cells").unwrap_err().to_string();
        assert!(e.contains("labels in 0..4 (cells)") && e.contains("5 at item 1 of 3"), "{e}");
    }

    #[test]
    fn parallel_ascii_parse_equals_the_sequential_one_and_falls_back_on_errors() {
        let n = PAR_MIN_ITEMS + 1234;
        let mut t = String::from("FoamFile { format ascii; class vectorField; }\n");
        t += &format!("{n}\n(\n");
        for i in 0..n {
            t += &format!("({} {}.5 -{}e-3)\n", i, i % 7, i % 13);
            if i == 40_000 {
                t += "// a comment line inside the list\n/* and\n(9 9 9)\n a block */\n";
            }
        }
        t += ")\n;\nboundaryField { b { value nonuniform List<vector> 1((1 2 3)); } }\n";
        let f = file(t.as_bytes());
        let mut c = f.cursor();
        let v = c.number_list(3, false).unwrap();
        assert_eq!(v.len(), 3 * n);
        for i in [0, 1, 40_000, 40_001, n - 1] {
            assert_eq!(&v[3 * i..3 * i + 3], &[i as f64, (i % 7) as f64 + 0.5, -((i % 13) as f64) * 1e-3]);
        }
        assert_eq!(c.peek(), Some(b'\n'), "cursor just past the list's `)`");
        // One item short: the count is wrong, reported by the sequential parse.
        let short = t.replacen(&format!("{n}\n("), &format!("{}\n(", n + 1), 1);
        let e = file(short.as_bytes()).cursor().number_list(3, false).err().map(|e| e.to_string());
        assert!(e.as_ref().is_some_and(|e| e.contains(&format!("item {n} of {}", n + 1))), "{e:?}");
        let k = 50_000;
        let bad = t.replacen(&format!("({k} {}.5", k % 7), &format!("({k} nan"), 1);
        let e = file(bad.as_bytes()).cursor().number_list(3, false).err().map(|e| e.to_string());
        assert!(e.as_ref().is_some_and(|e| e.contains("finite") && e.contains("item 50000")), "{e:?}");
    }

    #[test]
    fn plain_numbers_equal_fast_float_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(15);
        let mut texts: Vec<String> =
            ["0", "-0", "+0.0", "1", "-1.5", "1e5", "1E-5", "12345678901234567890", "1.", ".5"]
                .iter()
                .map(|s| s.to_string())
                .collect();
        for _ in 0..20_000 {
            let v: f64 = rng.random_range(-1.0..1.0) * 10f64.powi(rng.random_range(-30..30));
            texts.push(format!("{v:.8e}"));
            texts.push(format!("{v:e}"));
            texts.push(format!("{v}"));
            texts.push(format!("{:.6}", v));
            texts.push(format!("{}", rng.random_range(-1_000_000i64..1_000_000)));
        }
        let mut plain = 0;
        for t in &texts {
            let b = format!("{t} ");
            if let Some((v, used)) = plain_number(b.as_bytes()) {
                plain += 1;
                let (w, n) = fast_float2::parse_partial::<f64, _>(b.as_bytes()).unwrap();
                assert_eq!((v.to_bits(), used), (w.to_bits(), n), "{t}");
            }
        }
        // The common forms take the plain path (otherwise this tests nothing).
        assert!(plain > texts.len() / 2, "{plain} of {}", texts.len());
        for t in ["1.", ".5", "12345678901234567890", "1e", "1e1234", "nan", "inf", "-", "1.5e+"] {
            assert!(plain_number(t.as_bytes()).is_none(), "{t}");
        }
    }

    #[test]
    fn binary_lists_are_checked_finite_in_every_block_and_large_files_are_mapped() {
        let mut vals: Vec<f64> = (0..5000).map(|i| i as f64 * 0.5).collect();
        let payload: Vec<u8> = vals.iter().flat_map(|v| v.to_le_bytes()).collect();
        let f = binary("LSB;label=32;scalar=64", 5000, &payload);
        assert_eq!(f.cursor().number_list(1, false).unwrap(), vals);
        vals[4321] = f64::INFINITY;
        let payload: Vec<u8> = vals.iter().flat_map(|v| v.to_le_bytes()).collect();
        let e = binary("LSB;label=32;scalar=64", 1000, &payload[..]).cursor().number_list(5, false);
        assert!(e.unwrap_err().to_string().contains("inf at item 864 of 1000"));
        // A file past MAP_MIN_BYTES is mapped and reads the same.
        let dir = tempfile::tempdir().unwrap();
        let n = (MAP_MIN_BYTES as usize) / 8 + 10;
        let vals: Vec<f64> = (0..n).map(|i| (i as f64).sqrt()).collect();
        let mut b = format!(
            "FoamFile {{ format binary; class scalarField; arch \"LSB;label=32;scalar=64\"; }}\n{n}\n("
        )
        .into_bytes();
        b.extend(vals.iter().flat_map(|v| v.to_le_bytes()));
        b.extend_from_slice(b")\n");
        std::fs::write(dir.path().join("s"), &b).unwrap();
        let f = FoamFile::open(&dir.path().join("s")).unwrap();
        assert!(matches!(f.bytes, Bytes::Mapped(_)));
        assert_eq!(f.cursor().number_list(1, false).unwrap(), vals);
    }

    #[test]
    fn gzip_is_inflated_under_a_cap() {
        use std::io::Write;
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("U.gz");
        let mut text = b"FoamFile { format ascii; class scalarField; }\n".to_vec();
        text.extend(std::iter::repeat_n(b' ', 100_000));
        text.extend_from_slice(b"1 (5)");
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
        enc.write_all(&text).unwrap();
        std::fs::write(&p, enc.finish().unwrap()).unwrap();
        let ok = FoamFile::open(&dir.path().join("U")).unwrap();
        assert_eq!(ok.cursor().number_list(1, false).unwrap(), vec![5.0]);
        let e = FoamFile::open_capped(&dir.path().join("U"), 50_000).err().unwrap().to_string();
        assert!(e.contains("U.gz") && e.contains("at most 50000 bytes"), "{e}");
    }

    #[test]
    fn errors_name_file_line_and_expectation() {
        let f = file(b"FoamFile { format ascii; class volScalarField; }\nv 3\n(\n1\n2\nbogus\n)\n");
        let e = f.after_keyword("v").unwrap().number_list(1, false).unwrap_err().to_string();
        assert!(
            e.contains("mem/U:6")
                && e.contains("a number")
                && e.contains("bogus")
                && e.contains("item 2 of 3"),
            "{e}"
        );
        let mut b =
            b"FoamFile { format binary; class scalarField; arch \"LSB;label=32;scalar=64\"; }\n4\n(".to_vec();
        b.extend_from_slice(&1.0f64.to_le_bytes());
        let e = file(&b).cursor().number_list(1, false).unwrap_err().to_string();
        assert!(e.contains("4 binary items") && e.contains("only 8 bytes"), "{e}");
        // Regression (fuzz): a huge count must be an error, not an allocation failure.
        let f = file(b"FoamFile { format ascii; class scalarField; }\n99999999999999 (1 2)");
        assert!(f.cursor().number_list(3, false).is_err());
        let f = file(b"FoamFile { format ascii; class scalarField; }\n999999999 (1 2)");
        assert!(f.cursor().number_list(1, false).unwrap_err().to_string().contains("999999999 ASCII items"));
        let e = FoamFile::from_bytes("m".into(), b"Foam { }".to_vec()).err().unwrap().to_string();
        assert!(e.contains("FoamFile"), "{e}");
        let e = FoamFile::from_bytes("m".into(), b"FoamFile { format weird; }".to_vec())
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("ascii or binary") && e.contains("weird"), "{e}");
    }
}
