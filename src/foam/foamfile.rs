//! Low-level reader for OpenFOAM files: the `FoamFile` header (format,
//! class, `arch` label/scalar sizes), ASCII and binary lists, gzip.
//!
//! Binary lists are `N (` + N raw little-endian items + `)`; ASCII lists are
//! `N ( item item ... )` or the compact `N{value}`. Every error names the
//! file, the line and what was expected vs found.

use std::io::Read;
use std::path::{Path, PathBuf};

use super::error::FoamError;

/// Upper bound on the values of one list (2^31 doubles = 16 GiB): anything
/// larger is a corrupt count, not a mesh.
pub const MAX_LIST_VALUES: usize = 1 << 31;

/// A file's bytes plus what its header says about them.
pub struct FoamFile {
    pub path: PathBuf,
    pub bytes: Vec<u8>,
    pub binary: bool,
    pub class: String,
    pub label_bytes: usize,
    pub scalar_bytes: usize,
    /// Offset just past the header.
    pub body: usize,
}

/// Resolves `path` or `path.gz`.
pub fn existing(path: &Path) -> Option<PathBuf> {
    if path.is_file() {
        return Some(path.to_path_buf());
    }
    let gz = PathBuf::from(format!("{}.gz", path.display()));
    gz.is_file().then_some(gz)
}

impl FoamFile {
    /// Reads `path` (or `path.gz`) and parses its header.
    ///
    /// # Errors
    /// [`FoamError::Io`] when missing; [`FoamError::Parse`] on a bad header.
    pub fn open(path: &Path) -> Result<FoamFile, FoamError> {
        let real = existing(path).ok_or_else(|| FoamError::Io {
            path: path.to_path_buf(),
            cause: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file (nor .gz)"),
        })?;
        let raw = std::fs::read(&real).map_err(FoamError::io(&real))?;
        let bytes = if raw.starts_with(&[0x1f, 0x8b]) {
            let mut out = Vec::with_capacity(raw.len() * 4);
            flate2::read::MultiGzDecoder::new(&raw[..])
                .read_to_end(&mut out)
                .map_err(FoamError::io(&real))?;
            out
        } else {
            raw
        };
        FoamFile::from_bytes(real, bytes)
    }

    pub fn from_bytes(path: PathBuf, bytes: Vec<u8>) -> Result<FoamFile, FoamError> {
        let mut f = FoamFile {
            path,
            bytes,
            binary: false,
            class: String::new(),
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
        let mut format = String::new();
        let mut arch = String::new();
        let mut class = String::new();
        loop {
            c.skip_ws();
            if c.peek() == Some(b'}') {
                c.pos += 1;
                break;
            }
            let key = c.word()?;
            let val = c.until_semicolon()?;
            match key.as_str() {
                "format" => format = val,
                "class" => class = val,
                "arch" => arch = val.trim_matches('"').to_string(),
                _ => {}
            }
        }
        let body = c.pos;
        f.body = body;
        f.class = class;
        f.binary = match format.as_str() {
            "binary" => true,
            "ascii" => false,
            other => {
                let line = f.line_of(0);
                return Err(FoamError::Parse {
                    path: f.path.clone(),
                    line,
                    expected: "format ascii or binary".into(),
                    found: other.to_string(),
                });
            }
        };
        for part in arch.split(';') {
            if let Some(v) = part.strip_prefix("label=") {
                f.label_bytes = v.parse::<usize>().unwrap_or(32) / 8;
            } else if let Some(v) = part.strip_prefix("scalar=") {
                f.scalar_bytes = v.parse::<usize>().unwrap_or(64) / 8;
            } else if part.starts_with("MSB") {
                return Err(FoamError::Parse {
                    path: f.path.clone(),
                    line: 1,
                    expected: "little-endian (LSB) binary data".into(),
                    found: format!("arch \"{arch}\""),
                });
            }
        }
        if ![4, 8].contains(&f.label_bytes) || ![4, 8].contains(&f.scalar_bytes) {
            return Err(FoamError::Parse {
                path: f.path.clone(),
                line: 1,
                expected: "label and scalar of 32 or 64 bits".into(),
                found: format!("arch \"{arch}\""),
            });
        }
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

    pub fn expect(&mut self, ch: u8) -> Result<(), FoamError> {
        self.skip_ws();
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

    fn until_semicolon(&mut self) -> Result<String, FoamError> {
        self.skip_ws();
        let b = &self.f.bytes;
        let start = self.pos;
        while self.pos < b.len() && b[self.pos] != b';' {
            if b[self.pos] == b'}' {
                return Err(self.err_here("`;`"));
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

    /// An integer count or label.
    pub fn label(&mut self) -> Result<i64, FoamError> {
        self.skip_ws();
        let b = &self.f.bytes;
        let start = self.pos;
        if matches!(b.get(self.pos), Some(b'-') | Some(b'+')) {
            self.pos += 1;
        }
        while self.pos < b.len() && b[self.pos].is_ascii_digit() {
            self.pos += 1;
        }
        let s = std::str::from_utf8(&b[start..self.pos]).unwrap_or("");
        s.parse::<i64>().map_err(|_| {
            self.pos = start;
            self.err_here("an integer")
        })
    }

    /// A floating-point number.
    #[inline]
    pub fn scalar(&mut self) -> Result<f64, FoamError> {
        self.skip_ws();
        let b = &self.f.bytes;
        let start = self.pos;
        while self.pos < b.len() {
            let c = b[self.pos];
            if c.is_ascii_digit() || matches!(c, b'-' | b'+' | b'.' | b'e' | b'E') || c.is_ascii_alphabetic()
            {
                self.pos += 1;
            } else {
                break;
            }
        }
        let s = std::str::from_utf8(&b[start..self.pos]).unwrap_or("");
        s.parse::<f64>().map_err(|_| {
            self.pos = start;
            self.err_here("a number")
        })
    }

    /// A list of `n_comp`-component values (`n_comp` = 1 for scalars/labels,
    /// 3 for vectors), ASCII or binary, as f64. `label` selects the label
    /// byte size for binary items instead of the scalar size.
    pub fn number_list(&mut self, n_comp: usize, label: bool) -> Result<Vec<f64>, FoamError> {
        let n = self.label()?;
        if n < 0 {
            return Err(self.err("a non-negative list length", &n.to_string()));
        }
        let n = n as usize;
        let total = n.checked_mul(n_comp).filter(|t| *t <= MAX_LIST_VALUES).ok_or_else(|| {
            self.err(&format!("a list of at most {MAX_LIST_VALUES} values"), &format!("length {n}"))
        })?;
        self.skip_ws();
        if self.peek() == Some(b'{') {
            // Compact uniform list `N{value}`.
            self.pos += 1;
            let v = self.item(n_comp)?;
            self.expect(b'}')?;
            let mut out = Vec::with_capacity(total);
            for _ in 0..n {
                out.extend_from_slice(&v);
            }
            return Ok(out);
        }
        self.expect(b'(')?;
        // Never trust a count beyond what the bytes can hold (truncated or hostile input).
        let mut out = Vec::with_capacity(total.min(self.f.bytes.len() - self.pos.min(self.f.bytes.len())));
        if self.f.binary {
            let size = if label { self.f.label_bytes } else { self.f.scalar_bytes };
            let nbytes = total * size;
            let end = self.pos + nbytes;
            if end > self.f.bytes.len() {
                return Err(self.err(
                    &format!("{n} binary items of {n_comp}×{size} bytes"),
                    &format!("only {} bytes before end of file", self.f.bytes.len() - self.pos),
                ));
            }
            let raw = &self.f.bytes[self.pos..end];
            match (size, label) {
                (8, false) => out
                    .extend(raw.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))),
                (4, false) => out.extend(
                    raw.chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap_or([0; 4])) as f64),
                ),
                (8, true) => out.extend(
                    raw.chunks_exact(8).map(|c| i64::from_le_bytes(c.try_into().unwrap_or([0; 8])) as f64),
                ),
                _ => out.extend(
                    raw.chunks_exact(4).map(|c| i32::from_le_bytes(c.try_into().unwrap_or([0; 4])) as f64),
                ),
            }
            self.pos = end;
            self.expect(b')')?;
            return Ok(out);
        }
        for i in 0..n {
            self.item_into(n_comp, &mut out).map_err(|e| match e {
                FoamError::Parse { path, line, expected, found } => {
                    FoamError::Parse { path, line, expected: format!("{expected} (item {i} of {n})"), found }
                }
                e => e,
            })?;
        }
        self.expect(b')')?;
        Ok(out)
    }

    /// One ASCII item appended to `out` (no allocation per item).
    #[inline]
    fn item_into(&mut self, n_comp: usize, out: &mut Vec<f64>) -> Result<(), FoamError> {
        if n_comp == 1 {
            out.push(self.scalar()?);
            return Ok(());
        }
        self.expect(b'(')?;
        for _ in 0..n_comp {
            out.push(self.scalar()?);
        }
        self.expect(b')')
    }

    /// One ASCII item: a number or `(a b c)`.
    fn item(&mut self, n_comp: usize) -> Result<Vec<f64>, FoamError> {
        if n_comp == 1 {
            return Ok(vec![self.scalar()?]);
        }
        self.expect(b'(')?;
        let mut v = Vec::with_capacity(n_comp);
        for _ in 0..n_comp {
            v.push(self.scalar()?);
        }
        self.expect(b')')?;
        Ok(v)
    }

    /// Label list (ASCII or binary) as usize values.
    pub fn label_list(&mut self) -> Result<Vec<usize>, FoamError> {
        let pos = self.pos;
        let v = self.number_list(1, true)?;
        if let Some(bad) = v.iter().find(|x| **x < 0.0) {
            self.pos = pos;
            return Err(self.err("non-negative labels", &bad.to_string()));
        }
        Ok(v.into_iter().map(|x| x as usize).collect())
    }

    /// ASCII `faceList`: `N ( 4(a b c d) 3(a b c) ... )`, flattened to
    /// offsets + labels like `faceCompactList`.
    pub fn face_list_ascii(&mut self) -> Result<(Vec<usize>, Vec<usize>), FoamError> {
        let n = self.label()?;
        if n < 0 {
            return Err(self.err("a non-negative face count", &n.to_string()));
        }
        self.expect(b'(')?;
        let room = self.f.bytes.len().saturating_sub(self.pos);
        let mut offsets = Vec::with_capacity((n as usize).min(room) + 1);
        let mut labels = Vec::with_capacity((n as usize).min(room) * 4);
        offsets.push(0);
        for _ in 0..n {
            let k = self.label()?;
            if k < 3 {
                return Err(self.err("a face with at least 3 points", &k.to_string()));
            }
            self.expect(b'(')?;
            for _ in 0..k {
                let l = self.label()?;
                if l < 0 {
                    return Err(self.err("a point label", &l.to_string()));
                }
                labels.push(l as usize);
            }
            self.expect(b')')?;
            offsets.push(labels.len());
        }
        self.expect(b')')?;
        Ok((offsets, labels))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(text: &[u8]) -> FoamFile {
        FoamFile::from_bytes(PathBuf::from("mem/U"), text.to_vec()).unwrap()
    }

    #[test]
    fn ascii_and_binary_lists_parse() {
        let f = file(b"FoamFile { version 2.0; format ascii; class volVectorField; object U; }\n// c\nx 2\n(\n(1 2 3)\n(4 5 6.5e-1)\n)\n;");
        let mut c = f.after_keyword("x").unwrap();
        assert_eq!(c.number_list(3, false).unwrap(), vec![1.0, 2.0, 3.0, 4.0, 5.0, 0.65]);

        let mut b =
            b"FoamFile { format binary; class labelList; arch \"LSB;label=32;scalar=64\"; }\n3\n(".to_vec();
        for v in [7i32, 8, 9] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.extend_from_slice(b")\n");
        let f = file(&b);
        assert_eq!(f.cursor().label_list().unwrap(), vec![7, 8, 9]);
        let f = file(b"FoamFile { format ascii; class labelList; }\n4{2}\n");
        assert_eq!(f.cursor().label_list().unwrap(), vec![2, 2, 2, 2]);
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
        assert!(f.cursor().number_list(1, false).unwrap_err().to_string().contains("item 2"));
        let e = FoamFile::from_bytes("m".into(), b"Foam { }".to_vec()).err().unwrap().to_string();
        assert!(e.contains("FoamFile"), "{e}");
        let e = FoamFile::from_bytes("m".into(), b"FoamFile { format weird; }".to_vec())
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("ascii or binary") && e.contains("weird"), "{e}");
    }
}
