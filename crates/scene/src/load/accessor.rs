//! Reads accessors into plain vectors, bounds-checked: any component type
//! (normalized or not, which also covers KHR_mesh_quantization), byte
//! strides, sparse substitution. A range outside its buffer is an error
//! naming the accessor, never a panic.
use std::borrow::Cow;

use gltf::json::Root;
use gltf::json::accessor::{ComponentType, Type};
use gltf::json::validation::Checked;

/// The bytes of every buffer, in file order, cut to `byteLength`.
pub(crate) type Buffers<'a> = [Cow<'a, [u8]>];

fn component_size(c: ComponentType) -> usize {
    match c {
        ComponentType::I8 | ComponentType::U8 => 1,
        ComponentType::I16 | ComponentType::U16 => 2,
        ComponentType::U32 | ComponentType::F32 => 4,
    }
}

fn dimensions(t: Type) -> Option<usize> {
    match t {
        Type::Scalar => Some(1),
        Type::Vec2 => Some(2),
        Type::Vec3 => Some(3),
        Type::Vec4 => Some(4),
        // Matrices carry column padding for small types; nothing we read
        // per vertex is a matrix.
        Type::Mat2 | Type::Mat3 | Type::Mat4 => None,
    }
}

fn usize_of(v: u64, what: &str) -> Result<usize, String> {
    usize::try_from(v).map_err(|_| format!("{what} {v} is too large"))
}

/// The bytes of buffer view `index` and its byte stride.
fn view_bytes<'a>(root: &Root, buffers: &'a Buffers<'_>, index: usize) -> Result<(&'a [u8], Option<usize>), String> {
    let view = root.buffer_views.get(index).ok_or_else(|| format!("bufferView {index} does not exist"))?;
    let b = view.buffer.value();
    let data = buffers.get(b).ok_or_else(|| format!("bufferView {index}: buffer {b} does not exist"))?;
    let start = usize_of(view.byte_offset.map_or(0, |o| o.0), "byteOffset")?;
    let len = usize_of(view.byte_length.0, "byteLength")?;
    let bytes = start.checked_add(len).and_then(|end| data.get(start..end)).ok_or_else(|| {
        format!("bufferView {index} (bytes {start}..+{len}) reaches past the end of buffer {b} ({} bytes)", data.len())
    })?;
    Ok((bytes, view.byte_stride.map(|s| s.0)))
}

/// `count` elements of `elem` bytes, `stride` apart from `offset` in
/// `bytes`, checked to lie inside.
fn elements(
    bytes: &[u8],
    offset: usize,
    stride: usize,
    elem: usize,
    count: usize,
) -> Option<impl Iterator<Item = &[u8]>> {
    if count > 0 {
        let last = stride.checked_mul(count - 1)?.checked_add(offset)?.checked_add(elem)?;
        if last > bytes.len() {
            return None;
        }
    }
    Some((0..count).map(move |i| &bytes[offset + i * stride..offset + i * stride + elem]))
}

/// One component as f32, with glTF's normalization rules.
#[inline]
fn component(b: &[u8], c: ComponentType, normalized: bool) -> f32 {
    match (c, normalized) {
        (ComponentType::F32, _) => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        (ComponentType::U8, false) => b[0] as f32,
        (ComponentType::U8, true) => b[0] as f32 / 255.0,
        (ComponentType::I8, false) => b[0] as i8 as f32,
        (ComponentType::I8, true) => (b[0] as i8 as f32 / 127.0).max(-1.0),
        (ComponentType::U16, false) => u16::from_le_bytes([b[0], b[1]]) as f32,
        (ComponentType::U16, true) => u16::from_le_bytes([b[0], b[1]]) as f32 / 65535.0,
        (ComponentType::I16, false) => i16::from_le_bytes([b[0], b[1]]) as f32,
        (ComponentType::I16, true) => (i16::from_le_bytes([b[0], b[1]]) as f32 / 32767.0).max(-1.0),
        (ComponentType::U32, false) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
        (ComponentType::U32, true) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64 as f32 / u32::MAX as f32,
    }
}

#[inline]
fn index_component(b: &[u8], c: ComponentType) -> u32 {
    match c {
        ComponentType::U8 | ComponentType::I8 => b[0] as u32,
        ComponentType::U16 | ComponentType::I16 => u16::from_le_bytes([b[0], b[1]]) as u32,
        ComponentType::U32 | ComponentType::F32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    }
}

/// What an accessor holds, checked.
struct Layout {
    component: ComponentType,
    dims: usize,
    normalized: bool,
    count: usize,
}

fn layout(root: &Root, index: usize, what: &str) -> Result<Layout, String> {
    let a = root.accessors.get(index).ok_or_else(|| format!("{what}: accessor {index} does not exist"))?;
    let Checked::Valid(gltf::json::accessor::GenericComponentType(component)) = a.component_type else {
        return Err(format!("{what}: accessor {index} has an invalid componentType"));
    };
    let dims = match a.type_ {
        Checked::Valid(t) => {
            dimensions(t).ok_or_else(|| format!("{what}: accessor {index} is a matrix, expected a scalar or vector"))?
        }
        Checked::Invalid => return Err(format!("{what}: accessor {index} has an invalid type")),
    };
    Ok(Layout { component, dims, normalized: a.normalized, count: usize_of(a.count.0, "count")? })
}

/// Reads every element of accessor `index` as `dims` floats each (flat),
/// returning the floats and `dims`. `allowed` lists the element widths the
/// caller accepts (e.g. `[3, 4]` for COLOR_0); `what` names the use in
/// messages ("mesh 'Cube' primitive 0 NORMAL").
pub(crate) fn read_floats(
    root: &Root,
    buffers: &Buffers<'_>,
    index: usize,
    allowed: &[usize],
    what: &str,
) -> Result<(Vec<f32>, usize), String> {
    let l = layout(root, index, what)?;
    if !allowed.contains(&l.dims) {
        return Err(format!("{what}: accessor {index} has {} components per element, expected {allowed:?}", l.dims));
    }
    let csize = component_size(l.component);
    let elem = csize * l.dims;
    let mut out = Vec::new();
    let accessor = &root.accessors[index];
    match accessor.buffer_view {
        Some(view) => {
            let (bytes, stride) =
                view_bytes(root, buffers, view.value()).map_err(|e| format!("{what}: accessor {index}: {e}"))?;
            let stride = stride.unwrap_or(elem);
            if stride < elem {
                return Err(format!(
                    "{what}: accessor {index}: byteStride {stride} is smaller than its elements ({elem} bytes)"
                ));
            }
            let offset = usize_of(accessor.byte_offset.map_or(0, |o| o.0), "byteOffset")?;
            let items = elements(bytes, offset, stride, elem, l.count).ok_or_else(|| {
                format!(
                    "{what}: accessor {index} ({} elements) reaches past the end of bufferView {}",
                    l.count,
                    view.value()
                )
            })?;
            // Only now is the count backed by bytes: reserve for it.
            out.reserve_exact(l.count * l.dims);
            if l.component == ComponentType::F32 {
                // The common case, kept branch-free per component.
                for e in items {
                    out.extend(e.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])));
                }
            } else {
                for e in items {
                    out.extend(e.chunks_exact(csize).map(|c| component(c, l.component, l.normalized)));
                }
            }
        }
        // Sparse without a bufferView: the base values are zeros.
        None => {
            check_zero_base(l.count, index, what)?;
            out.resize(l.count * l.dims, 0.0);
        }
    }
    if let Some(sparse) = &accessor.sparse {
        for (i, v) in sparse_substitutions(root, buffers, sparse, l.count, elem, index, what)? {
            for (slot, c) in out[i * l.dims..(i + 1) * l.dims].iter_mut().zip(v.chunks_exact(csize)) {
                *slot = component(c, l.component, l.normalized);
            }
        }
    }
    Ok((out, l.dims))
}

/// Reads a scalar unsigned-integer accessor (vertex indices).
pub(crate) fn read_indices(root: &Root, buffers: &Buffers<'_>, index: usize, what: &str) -> Result<Vec<u32>, String> {
    let l = layout(root, index, what)?;
    if l.dims != 1 || !matches!(l.component, ComponentType::U8 | ComponentType::U16 | ComponentType::U32) {
        return Err(format!("{what}: index accessor {index} must be a scalar of unsigned bytes, shorts or ints"));
    }
    let elem = component_size(l.component);
    let mut out = Vec::new();
    let accessor = &root.accessors[index];
    match accessor.buffer_view {
        Some(view) => {
            let (bytes, stride) =
                view_bytes(root, buffers, view.value()).map_err(|e| format!("{what}: accessor {index}: {e}"))?;
            let stride = stride.unwrap_or(elem).max(elem);
            let offset = usize_of(accessor.byte_offset.map_or(0, |o| o.0), "byteOffset")?;
            let items = elements(bytes, offset, stride, elem, l.count).ok_or_else(|| {
                format!(
                    "{what}: accessor {index} ({} elements) reaches past the end of bufferView {}",
                    l.count,
                    view.value()
                )
            })?;
            out.extend(items.map(|e| index_component(e, l.component)));
        }
        None => {
            check_zero_base(l.count, index, what)?;
            out.resize(l.count, 0);
        }
    }
    if let Some(sparse) = &accessor.sparse {
        for (i, v) in sparse_substitutions(root, buffers, sparse, l.count, elem, index, what)? {
            out[i] = index_component(v, l.component);
        }
    }
    Ok(out)
}

/// A sparse accessor's substitutions: (element index, the new element's
/// `elem` bytes), every index and value bounds-checked.
fn sparse_substitutions<'a>(
    root: &Root,
    buffers: &'a Buffers<'_>,
    sparse: &gltf::json::accessor::sparse::Sparse,
    count: usize,
    elem: usize,
    index: usize,
    what: &str,
) -> Result<Vec<(usize, &'a [u8])>, String> {
    let indices = sparse_indices(root, buffers, sparse, count, index, what)?;
    let (bytes, _) = view_bytes(root, buffers, sparse.values.buffer_view.value())
        .map_err(|e| format!("{what}: accessor {index} sparse values: {e}"))?;
    let offset = usize_of(sparse.values.byte_offset.0, "byteOffset")?;
    let values = elements(bytes, offset, elem, elem, indices.len())
        .ok_or_else(|| format!("{what}: accessor {index}: sparse values reach past the end of their bufferView"))?;
    Ok(indices.into_iter().map(|i| i as usize).zip(values).collect())
}

/// The element indices a sparse accessor substitutes, each checked to be
/// below the accessor's count.
fn sparse_indices(
    root: &Root,
    buffers: &Buffers<'_>,
    sparse: &gltf::json::accessor::sparse::Sparse,
    count: usize,
    index: usize,
    what: &str,
) -> Result<Vec<u32>, String> {
    let n = usize_of(sparse.count.0, "sparse count")?;
    let Checked::Valid(gltf::json::accessor::IndexComponentType(c)) = sparse.indices.component_type else {
        return Err(format!("{what}: accessor {index}: sparse indices have an invalid componentType"));
    };
    if !matches!(c, ComponentType::U8 | ComponentType::U16 | ComponentType::U32) {
        return Err(format!("{what}: accessor {index}: sparse indices must be unsigned integers"));
    }
    let elem = component_size(c);
    let (bytes, _) = view_bytes(root, buffers, sparse.indices.buffer_view.value())
        .map_err(|e| format!("{what}: accessor {index} sparse indices: {e}"))?;
    let offset = usize_of(sparse.indices.byte_offset.0, "byteOffset")?;
    let items = elements(bytes, offset, elem, elem, n)
        .ok_or_else(|| format!("{what}: accessor {index}: sparse indices reach past the end of their bufferView"))?;
    let out: Vec<u32> = items.map(|e| index_component(e, c)).collect();
    if let Some(bad) = out.iter().find(|&&i| i as usize >= count) {
        return Err(format!("{what}: accessor {index}: sparse index {bad} is not below its count {count}"));
    }
    Ok(out)
}

/// An accessor without a bufferView is zeros but for its sparse values:
/// no bytes back its count, so the count is capped.
const MAX_ZERO_BASE_COUNT: usize = 1 << 26;

fn check_zero_base(count: usize, index: usize, what: &str) -> Result<(), String> {
    if count > MAX_ZERO_BASE_COUNT {
        return Err(format!(
            "{what}: accessor {index} has no bufferView and a count of {count} (over {MAX_ZERO_BASE_COUNT})"
        ));
    }
    Ok(())
}

/// Reads a float accessor of exactly `N` components per element.
pub(crate) fn read_vecs<const N: usize>(
    root: &Root,
    buffers: &Buffers<'_>,
    index: usize,
    what: &str,
) -> Result<Vec<[f32; N]>, String> {
    let (flat, _) = read_floats(root, buffers, index, &[N], what)?;
    Ok(flat.chunks_exact(N).map(|c| std::array::from_fn(|i| c[i])).collect())
}

/// Reads a float MAT4 accessor (inverseBindMatrices), column-major.
pub(crate) fn read_mat4s(
    root: &Root,
    buffers: &Buffers<'_>,
    index: usize,
    what: &str,
) -> Result<Vec<[f32; 16]>, String> {
    let a = root.accessors.get(index).ok_or_else(|| format!("{what}: accessor {index} does not exist"))?;
    let float =
        matches!(a.component_type, Checked::Valid(gltf::json::accessor::GenericComponentType(ComponentType::F32)));
    if !(float && a.type_ == Checked::Valid(Type::Mat4)) {
        return Err(format!("{what}: accessor {index} must be MAT4 of floats"));
    }
    let count = usize_of(a.count.0, "count")?;
    let elem = 64;
    let mut out: Vec<[f32; 16]> = Vec::new();
    let to_mat = |e: &[u8]| -> [f32; 16] {
        std::array::from_fn(|i| f32::from_le_bytes([e[4 * i], e[4 * i + 1], e[4 * i + 2], e[4 * i + 3]]))
    };
    match a.buffer_view {
        Some(view) => {
            let (bytes, stride) =
                view_bytes(root, buffers, view.value()).map_err(|e| format!("{what}: accessor {index}: {e}"))?;
            let stride = stride.unwrap_or(elem).max(elem);
            let offset = usize_of(a.byte_offset.map_or(0, |o| o.0), "byteOffset")?;
            let items = elements(bytes, offset, stride, elem, count).ok_or_else(|| {
                format!(
                    "{what}: accessor {index} ({count} elements) reaches past the end of bufferView {}",
                    view.value()
                )
            })?;
            out.extend(items.map(to_mat));
        }
        None => {
            check_zero_base(count, index, what)?;
            out.resize(count, [0.0; 16]);
        }
    }
    if let Some(sparse) = &a.sparse {
        for (i, v) in sparse_substitutions(root, buffers, sparse, count, elem, index, what)? {
            out[i] = to_mat(v);
        }
    }
    Ok(out)
}

/// The element count of accessor `index` (0 when it does not exist).
pub(crate) fn count(root: &Root, index: usize) -> usize {
    root.accessors.get(index).and_then(|a| usize::try_from(a.count.0).ok()).unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalization_follows_gltf() {
        assert_eq!(component(&[255], ComponentType::U8, true), 1.0);
        assert_eq!(component(&[128], ComponentType::I8, true), -1.0); // -128 clamps
        assert_eq!(component(&[0xff, 0xff], ComponentType::U16, true), 1.0);
        assert_eq!(component(&[0x01, 0x80], ComponentType::I16, true), -1.0);
        assert_eq!(component(&[7], ComponentType::U8, false), 7.0);
    }

    #[test]
    fn elements_are_bounds_checked() {
        let bytes = [0u8; 16];
        assert!(elements(&bytes, 0, 4, 4, 4).is_some());
        assert!(elements(&bytes, 4, 4, 4, 4).is_none());
        assert!(elements(&bytes, 0, usize::MAX / 2, 4, 4).is_none());
        assert!(elements(&bytes, 100, 4, 4, 0).is_some());
    }
}
