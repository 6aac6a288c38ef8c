use crate::PassImage;

/// A rendered image: linear RGB plus alpha = covered fraction of the pixel,
/// row-major with row 0 at the top; and the passes asked for, one image per
/// layer, in layer order (empty without passes).
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[f32; 4]>,
    pub passes: Vec<PassImage>,
}

impl Film {
    /// The pass layer `name` (`diffuse`, `light0`, …), if rendered.
    #[must_use]
    pub fn pass(&self, name: &str) -> Option<&PassImage> {
        self.passes.iter().find(|p| p.name == name)
    }
}
