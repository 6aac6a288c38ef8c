//! The bytes of every glTF buffer: the GLB `BIN` chunk (borrowed, not
//! copied), `data:` URIs or external `.bin` files.
use gltf::json::Root;
use std::borrow::Cow;

use super::uri;

/// Loads every buffer; each is cut to its `byteLength`, and one shorter
/// than that is an error naming it.
pub(crate) fn load<'a>(root: &Root, bin: Option<&'a [u8]>, files: &uri::Files) -> Result<Vec<Cow<'a, [u8]>>, String> {
    let mut bin = bin;
    let mut out = Vec::with_capacity(root.buffers.len());
    for (i, buffer) in root.buffers.iter().enumerate() {
        let name = match (&buffer.name, &buffer.uri) {
            (Some(n), _) => format!("buffer {i} '{n}'"),
            (None, Some(u)) => format!("buffer {i} ({})", uri::short(u)),
            (None, None) => format!("buffer {i}"),
        };
        let data: Cow<'a, [u8]> = match &buffer.uri {
            Some(u) => Cow::Owned(files.read(u).map_err(|e| format!("{name}: {e}"))?),
            // Only the first buffer without a uri is the GLB's BIN chunk.
            None => Cow::Borrowed(
                bin.take().ok_or_else(|| format!("{name} has no uri and there is no (further) GLB BIN chunk"))?,
            ),
        };
        let want = usize::try_from(buffer.byte_length.0).map_err(|_| format!("{name}: byteLength is too large"))?;
        if data.len() < want {
            return Err(format!("{name} holds {} bytes but its byteLength is {want}", data.len()));
        }
        out.push(match data {
            Cow::Borrowed(b) => Cow::Borrowed(&b[..want]),
            Cow::Owned(mut v) => {
                v.truncate(want);
                Cow::Owned(v)
            }
        });
    }
    Ok(out)
}
