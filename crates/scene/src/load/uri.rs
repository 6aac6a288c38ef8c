//! Resolves the `uri` of a buffer or image: base64 `data:` URIs and paths
//! relative to the glTF file (percent-decoded). Other schemes are refused,
//! and so is a file outside the scene's directory tree and the allowed
//! directories ([`Files`]).
use std::path::{Path, PathBuf};

/// Where a scene's external files may come from: its own directory (where
/// relative URIs point) and everything below it, plus the directories the
/// caller allows (`--allow-path`). Paths are compared after resolving `..`
/// and symbolic links, so neither can lead outside.
pub(crate) struct Files<'a> {
    /// The directory of the glTF file.
    pub base: &'a Path,
    pub allowed: &'a [PathBuf],
}

impl Files<'_> {
    /// The bytes a URI names.
    pub(crate) fn read(&self, uri: &str) -> Result<Vec<u8>, String> {
        if let Some(rest) = uri.strip_prefix("data:") {
            let (_, payload) =
                rest.split_once(";base64,").ok_or_else(|| "a data: URI that is not base64".to_owned())?;
            return decode_base64(payload);
        }
        let path = self.resolve(uri)?;
        std::fs::read(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))
    }

    /// The real path of a file URI, checked to lie inside the scene's
    /// directory tree or an allowed directory.
    pub(crate) fn resolve(&self, uri: &str) -> Result<PathBuf, String> {
        self.try_resolve(uri).map_err(|e| match e {
            Refused::Unreadable(m) | Refused::Outside(m) => m,
        })
    }

    /// Whether a file URI leads outside the allowed directories (`Err`,
    /// naming it); a URI that cannot be read at all is not this error.
    pub(crate) fn check_confined(&self, uri: &str) -> Result<(), String> {
        match self.try_resolve(uri) {
            Err(Refused::Outside(m)) => Err(m),
            _ => Ok(()),
        }
    }

    fn try_resolve(&self, uri: &str) -> Result<PathBuf, Refused> {
        let relative = if let Some(rest) = uri.strip_prefix("file://") {
            rest
        } else if let Some(rest) = uri.strip_prefix("file:") {
            rest
        } else if has_scheme(uri) {
            return Err(Refused::Unreadable(format!("unsupported URI scheme in \"{}\"", short(uri))));
        } else {
            uri
        };
        let joined = self.base.join(percent_decode(relative).map_err(Refused::Unreadable)?);
        let real =
            joined.canonicalize().map_err(|e| Refused::Unreadable(format!("cannot read {}: {e}", joined.display())))?;
        let base = self.base.canonicalize().unwrap_or_else(|_| self.base.to_path_buf());
        let inside = |dir: &Path| dir.canonicalize().is_ok_and(|dir| real.starts_with(dir));
        if real.starts_with(&base) || self.allowed.iter().any(|dir| inside(dir)) {
            Ok(real)
        } else {
            Err(Refused::Outside(format!(
                "URI \"{}\" resolves to {}, outside the scene's directory {} (allow a directory with --allow-path DIR)",
                short(uri),
                real.display(),
                base.display()
            )))
        }
    }
}

enum Refused {
    Unreadable(String),
    Outside(String),
}

/// A URI for messages: data URIs are cut to their header.
pub(crate) fn short(uri: &str) -> String {
    if uri.starts_with("data:") {
        let head: String = uri.chars().take_while(|c| *c != ',').take(40).collect();
        format!("{head},…")
    } else if uri.chars().count() > 120 {
        format!("{}…", uri.chars().take(120).collect::<String>())
    } else {
        uri.to_owned()
    }
}

/// `scheme:` as RFC 3986 spells it (letters first, then letters, digits,
/// `+`, `-`, `.`). A one-letter scheme is a Windows drive, not a scheme.
fn has_scheme(uri: &str) -> bool {
    match uri.split_once(':') {
        Some((scheme, _)) => {
            scheme.len() > 1
                && scheme.starts_with(|c: char| c.is_ascii_alphabetic())
                && scheme.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'))
        }
        None => false,
    }
}

/// `%20` → ` `; the result must be UTF-8.
fn percent_decode(s: &str) -> Result<String, String> {
    if !s.contains('%') {
        return Ok(s.to_owned());
    }
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok());
            match hex {
                Some(b) => {
                    out.push(b);
                    i += 3;
                    continue;
                }
                None => return Err(format!("malformed percent-escape in URI \"{}\"", short(s))),
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8(out).map_err(|_| format!("URI \"{}\" does not decode to UTF-8", short(s)))
}

/// Standard base64 (RFC 4648), padding optional, whitespace ignored.
pub(crate) fn decode_base64(s: &str) -> Result<Vec<u8>, String> {
    fn value(c: u8) -> Option<u32> {
        match c {
            b'A'..=b'Z' => Some((c - b'A') as u32),
            b'a'..=b'z' => Some((c - b'a' + 26) as u32),
            b'0'..=b'9' => Some((c - b'0' + 52) as u32),
            b'+' | b'-' => Some(62),
            b'/' | b'_' => Some(63),
            _ => None,
        }
    }
    let mut out = Vec::with_capacity(s.len() / 4 * 3 + 3);
    let (mut acc, mut bits) = (0u32, 0u32);
    for (pos, &c) in s.as_bytes().iter().enumerate() {
        if c == b'=' {
            if s.as_bytes()[pos..].iter().all(|&c| c == b'=' || c.is_ascii_whitespace()) {
                break;
            }
            return Err(format!("invalid base64: '=' at byte {pos} before the end"));
        }
        if c.is_ascii_whitespace() {
            continue;
        }
        let v = value(c).ok_or_else(|| format!("invalid base64: byte {pos} is {:?}", c as char))?;
        acc = (acc << 6) | v;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_round_trips() {
        assert_eq!(decode_base64("aGVsbG8=").unwrap(), b"hello");
        assert_eq!(decode_base64("aGVsbG8").unwrap(), b"hello");
        assert_eq!(decode_base64("AAEC/w==").unwrap(), [0, 1, 2, 255]);
        assert!(decode_base64("aGV*").is_err());
        assert!(decode_base64("aG=Vs").is_err());
    }

    #[test]
    fn files_outside_the_scene_directory_are_refused() {
        let top = tempfile::tempdir().unwrap();
        let scene_dir = top.path().join("scene");
        let other = top.path().join("other");
        std::fs::create_dir_all(scene_dir.join("tex")).unwrap();
        std::fs::create_dir_all(&other).unwrap();
        std::fs::write(scene_dir.join("tex/a.bin"), b"inside").unwrap();
        std::fs::write(other.join("b.bin"), b"outside").unwrap();
        #[cfg(unix)]
        std::os::unix::fs::symlink(other.join("b.bin"), scene_dir.join("link.bin")).unwrap();
        let files = Files { base: &scene_dir, allowed: &[] };
        assert_eq!(files.read("tex/a.bin").unwrap(), b"inside");
        assert_eq!(files.read("tex/../tex/a.bin").unwrap(), b"inside");
        for uri in ["../other/b.bin", "tex/../../other/b.bin", "file:../other/b.bin", "%2E%2E/other/b.bin"] {
            let e = files.read(uri).unwrap_err();
            assert!(e.contains(&format!("\"{uri}\"")) && e.contains("outside the scene's directory"), "{e}");
        }
        let absolute = other.join("b.bin").display().to_string();
        assert!(files.read(&absolute).unwrap_err().contains("outside"));
        #[cfg(unix)]
        assert!(files.read("link.bin").unwrap_err().contains("outside"), "a symlink is resolved before the check");
        let allowed = [other.clone()];
        let files = Files { base: &scene_dir, allowed: &allowed };
        assert_eq!(files.read("../other/b.bin").unwrap(), b"outside");
        #[cfg(unix)]
        assert_eq!(files.read("link.bin").unwrap(), b"outside");
    }

    #[test]
    fn schemes_and_escapes() {
        assert!(has_scheme("http://x/y.bin"));
        assert!(!has_scheme("C:/x.bin"));
        assert!(!has_scheme("dir/x.bin"));
        assert_eq!(percent_decode("a%20b.png").unwrap(), "a b.png");
        assert!(percent_decode("a%2").is_err());
        assert!(percent_decode("a%FF").is_err());
    }
}
