//! Resolves the `uri` of a buffer or image: base64 `data:` URIs and paths
//! relative to the glTF file (percent-decoded). Other schemes are refused.
use std::path::Path;

/// The bytes a URI names. `base` is the directory of the glTF file.
pub(crate) fn read(uri: &str, base: &Path) -> Result<Vec<u8>, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, payload) = rest.split_once(";base64,").ok_or_else(|| "a data: URI that is not base64".to_owned())?;
        return decode_base64(payload);
    }
    let relative = if let Some(rest) = uri.strip_prefix("file://") {
        rest
    } else if let Some(rest) = uri.strip_prefix("file:") {
        rest
    } else if has_scheme(uri) {
        return Err(format!("unsupported URI scheme in \"{}\"", short(uri)));
    } else {
        uri
    };
    let decoded = percent_decode(relative)?;
    let path = base.join(&decoded);
    std::fs::read(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))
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
    fn schemes_and_escapes() {
        assert!(has_scheme("http://x/y.bin"));
        assert!(!has_scheme("C:/x.bin"));
        assert!(!has_scheme("dir/x.bin"));
        assert_eq!(percent_decode("a%20b.png").unwrap(), "a b.png");
        assert!(percent_decode("a%2").is_err());
        assert!(percent_decode("a%FF").is_err());
    }
}
