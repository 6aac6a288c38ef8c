/// A rendered image: linear RGB plus alpha = covered fraction of the pixel,
/// row-major with row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[f32; 4]>,
}

impl Film {
    /// The pixel in column `i` (from the left) and row `j` (from the top).
    pub fn pixel(&self, i: u32, j: u32) -> [f32; 4] {
        self.pixels[(j * self.width + i) as usize]
    }
}
