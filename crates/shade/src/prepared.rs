//! A scene made ready to render: the scene, its acceleration structure and
//! the row renderer that serves it, decided once. Callers render a
//! [`Prepared`] scene and never see the BVH.
use strahl_accel::{Placement, SceneBvh};
use strahl_scene::Scene;

/// How a row is traced. All three give the same bits where they serve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RowPath {
    /// The row renderer (`row.rs`): chunks of camera rays traced as
    /// bundles (coherent packets of 16 rays with AVX-512, else 8, on
    /// single-level geometry; one ray at a time through both levels where
    /// there are instances), their hits shaded in columns, each light's
    /// shadow rays traced as bundles too. Any scene without MASK or BLEND materials.
    Bundles,
    /// The row renderer with every query one ray at a time: for tests and
    /// benchmarks that compare the bundle walks with the single-ray ones.
    SingleRays,
    /// Sample by sample through the alpha layers, shaded hit by hit
    /// (`layers.rs`): scenes with MASK or BLEND materials, which need the
    /// filtered (any-hit) queries.
    Layers,
}

impl RowPath {
    /// `Layers` for scenes with MASK or BLEND materials, else `Bundles`.
    #[must_use]
    pub fn choose(scene: &Scene) -> RowPath {
        if scene.has_non_opaque() { RowPath::Layers } else { RowPath::Bundles }
    }

    /// `path` where it serves `scene`, else the one [`RowPath::choose`]
    /// gives (`Layers` serves every scene).
    fn allowed(path: RowPath, scene: &Scene) -> RowPath {
        match path {
            RowPath::Layers => RowPath::Layers,
            _ if scene.has_non_opaque() => RowPath::Layers,
            path => path,
        }
    }
}

/// What [`Prepared::next_frame`] had to redo for the new scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reuse {
    /// Nothing: the geometry and the instances did not move.
    Kept,
    /// Only the top level: instances moved, their meshes did not.
    TopLevel,
    /// The whole BVH: triangles moved.
    Rebuilt,
}

/// A scene with its BVH (MASK/BLEND triangles flagged for the any-hit
/// queries, one bottom level per instanced mesh) and its row renderer.
pub struct Prepared {
    scene: Scene,
    bvh: SceneBvh,
    path: RowPath,
}

impl Prepared {
    /// Builds the BVH (in parallel) and picks the row renderer.
    #[must_use]
    pub fn new(scene: Scene) -> Prepared {
        let path = RowPath::choose(&scene);
        Prepared { bvh: build_accel(&scene), scene, path }
    }

    /// [`Prepared::new`] with the row path given, where it serves the
    /// scene (see [`RowPath`]): for tests and benchmarks that compare them.
    #[must_use]
    pub fn with_row_path(scene: Scene, path: RowPath) -> Prepared {
        let mut prepared = Prepared::new(scene);
        prepared.path = RowPath::allowed(path, &prepared.scene);
        prepared
    }

    /// The next frame's scene (the same file at another time): the BVH is
    /// kept where no triangle moved, its top level rebuilt where only
    /// instances moved, else built anew. Compares the geometry in place;
    /// nothing is copied.
    pub fn next_frame(&mut self, scene: Scene) -> Reuse {
        let (old, new) = (&self.scene, &scene);
        let same_triangles = old.positions() == new.positions()
            && old.triangles().material_ids == new.triangles().material_ids
            && old.meshes().len() == new.meshes().len()
            && old.meshes().iter().zip(new.meshes()).all(|(a, b)| a.positions == b.positions);
        let reuse = if !same_triangles || old.instances().len() != new.instances().len() {
            self.bvh = build_accel(new);
            Reuse::Rebuilt
        } else if placements(old) == placements(new) {
            Reuse::Kept
        } else {
            self.bvh.place_instances(&placements(new));
            Reuse::TopLevel
        };
        // A path forced by `with_row_path` stays where the new scene allows it.
        let forced = self.path != RowPath::choose(old);
        self.path = if forced { RowPath::allowed(self.path, new) } else { RowPath::choose(new) };
        self.scene = scene;
        reuse
    }

    #[must_use]
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    #[must_use]
    pub fn row_path(&self) -> RowPath {
        self.path
    }

    pub(crate) fn bvh(&self) -> &SceneBvh {
        &self.bvh
    }

    /// Gives the scene back (the BVH is dropped).
    #[must_use]
    pub fn into_scene(self) -> Scene {
        self.scene
    }
}

/// The acceleration structure for `scene`: its world-space triangles
/// (those of MASK and BLEND materials flagged, so that the filtered queries
/// ask about their α), one bottom-level BVH per instanced mesh, its
/// instances. Parallel.
fn build_accel(scene: &Scene) -> SceneBvh {
    let meshes: Vec<&[[glam::Vec3; 3]]> = scene.meshes().iter().map(|m| m.positions.as_slice()).collect();
    SceneBvh::build_flagged(scene.positions(), &scene.non_opaque_triangles(), &meshes, &placements(scene))
}

/// The scene's instances as the BVH takes them.
fn placements(scene: &Scene) -> Vec<Placement> {
    scene.instances().iter().map(|i| Placement { mesh: i.mesh(), object_to_world: *i.object_to_world() }).collect()
}
