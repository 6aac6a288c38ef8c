/// A rendered image: linear RGB plus alpha = covered fraction of the pixel,
/// row-major with row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[f32; 4]>,
}
