//! The ray-traced references a bench or a tune judges against, traced once per scene and kept: in memory for the
//! run, and on disk (optional) across runs. A reference is keyed by what decides its pixels: the scene's content
//! (its parsed values and the bytes of every mesh file it reads, so an edited comment does not count and an edited
//! OBJ does), the image size, the samples per pixel, the radius, the seed and the primary rays' culling, plus a
//! version of the tracer. A cache file that cannot be read back at that size is traced again and replaced.

use crate::bench::BenchError;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::reference::{AoParams, ReferenceImage};
use crate::scene::Scene;
use crate::spec::{Cull, SceneSource};
use crate::{Error, fsio};

/// Bumped whenever the tracer's output for the same inputs changes, so older cache files are not read.
const TRACER_VERSION: &str = "pipewright-reference-1";

/// What identifies one reference.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct ReferenceKey {
    /// The scene file's stem, for names and messages (`bunny`); two files of one stem stay apart by `content`.
    pub name: String,
    /// The image size.
    pub size: (u32, u32),
    /// The 64-bit FNV-1a hash of everything that decides the pixels (see the module).
    pub content: u64,
}

impl ReferenceKey {
    /// `NAME-WxH`, as the bench names the reference it writes.
    pub fn label(&self) -> String {
        format!("{}-{}x{}", self.name, self.size.0, self.size.1)
    }

    /// The cache file's name: `NAME-WxH-HASH.bin`.
    pub fn file_name(&self) -> String {
        format!("{}-{:016x}.bin", self.label(), self.content)
    }
}

/// Where a reference came from (for messages and tests).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Origin {
    /// Traced in this run.
    Traced,
    /// Read from the disk cache.
    Cached,
    /// Already in memory.
    Memory,
}

/// The references of a run: in memory, and in `dir` when there is one.
#[derive(Debug, Default)]
pub struct References {
    dir: Option<PathBuf>,
    images: HashMap<ReferenceKey, ReferenceImage>,
    /// How many were traced, read from disk, found in memory.
    pub counts: (usize, usize, usize),
}

impl References {
    /// An empty store that caches on disk in `dir` (created when first written) or, for `None`, only in memory.
    pub fn new(dir: Option<PathBuf>) -> Self {
        References { dir, images: HashMap::new(), counts: (0, 0, 0) }
    }

    /// The reference of `key`, if this run has it.
    pub fn get(&self, key: &ReferenceKey) -> Option<&ReferenceImage> {
        self.images.get(key)
    }

    /// The reference of `key`: from memory, else from the disk cache, else `trace()`d (and written to the cache).
    pub fn get_or_trace(
        &mut self,
        key: &ReferenceKey,
        trace: impl FnOnce() -> Result<ReferenceImage, Error>,
    ) -> Result<(&ReferenceImage, Origin), Error> {
        if self.images.contains_key(key) {
            self.counts.2 += 1;
            return Ok((&self.images[key], Origin::Memory));
        }
        let path = self.dir.as_ref().map(|dir| dir.join(key.file_name()));
        let (image, origin) = match path.as_deref().and_then(|p| read_cached(p, key.size)) {
            Some(image) => (image, Origin::Cached),
            None => {
                let image = trace()?;
                if let Some(path) = &path {
                    fsio::write_atomic(path, &image.to_float_buffer().to_bytes())?;
                }
                (image, Origin::Traced)
            }
        };
        match origin {
            Origin::Cached => self.counts.1 += 1,
            _ => self.counts.0 += 1,
        }
        Ok((&*self.images.entry(key.clone()).or_insert(image), origin))
    }
}

/// The cached reference at `path` when it reads back as a reference of `size`; `None` for anything else (missing,
/// truncated, another size), which is then traced again.
fn read_cached(path: &Path, size: (u32, u32)) -> Option<ReferenceImage> {
    let buffer = crate::output::FloatBuffer::load(path).ok()?;
    let image = ReferenceImage::from_float_buffer(&buffer).ok()?;
    ((image.width, image.height) == size).then_some(image)
}

/// The key of the reference of `source` (built as `scene`) at `size` with `params` and `cull`: reads every mesh file
/// the scene read (their bytes are part of its content).
pub fn key_of(
    source: &SceneSource,
    scene: &Scene,
    name: &str,
    size: (u32, u32),
    params: &AoParams,
    cull: Cull,
) -> Result<ReferenceKey, Error> {
    let mut hash = Fnv::new();
    hash.write(TRACER_VERSION.as_bytes());
    hash.write(format!("{:?}", source.spec).as_bytes());
    for file in &scene.mesh_files {
        // A material library the OBJ names but that is not there: the loader warned and went on without it, so the
        // key records its absence (the key changes when it appears).
        if !file.exists() {
            hash.write(b"absent");
            hash.write(file.to_string_lossy().as_bytes());
            continue;
        }
        let bytes = fsio::read_bytes(file, fsio::FileKind::Obj)
            .map_err(|source| BenchError::Key { file: file.clone(), reason: source.reason().to_string() })?;
        hash.write(&(bytes.len() as u64).to_le_bytes());
        hash.write(&bytes);
    }
    for word in [u64::from(size.0), u64::from(size.1), u64::from(params.samples_per_pixel), params.seed] {
        hash.write(&word.to_le_bytes());
    }
    hash.write(&params.radius.to_bits().to_le_bytes());
    hash.write(&[matches!(cull, Cull::Back) as u8]);
    Ok(ReferenceKey { name: name.to_owned(), size, content: hash.0 })
}

/// 64-bit FNV-1a: stable across builds and platforms (std's `DefaultHasher` is not promised to be), which a file
/// name on disk needs.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }

    fn write(&mut self, bytes: &[u8]) {
        for byte in bytes {
            self.0 ^= u64::from(*byte);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diag::Sources;

    /// A floor and an OBJ triangle, the OBJ written to `dir`.
    fn scene_in(dir: &Path, camera_x: f32, obj: &str) -> (SceneSource, Scene) {
        std::fs::write(dir.join("tri.obj"), obj).expect("write obj");
        let text = format!(
            "(camera: (eye: ({camera_x}, 2.0, 4.0), target: (0.0, 0.0, 0.0), fov_y_degrees: 50.0), \
             objects: [(mesh: Plane(size: (4.0, 4.0))), (mesh: Obj(path: \"tri.obj\"))])"
        );
        // A comment changes the text, not the scene.
        let path = dir.join("s.ron");
        std::fs::write(&path, format!("// {camera_x}\n{text}")).expect("write scene");
        let sources = Sources::new();
        let source = crate::spec::load_scene_file(&sources, &path, None).unwrap_or_else(|e| panic!("{e}"));
        let needs = crate::mesh::AttributeNeeds { normals: false, uvs: false };
        let scene = crate::scene::build_scene(&source, needs, &sources).unwrap_or_else(|e| panic!("{e}"));
        (source, scene)
    }

    const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

    #[test]
    fn the_key_changes_with_everything_that_decides_the_pixels_and_nothing_else() {
        let dir = tempfile::tempdir().expect("temp dir");
        let params = AoParams { samples_per_pixel: 16, radius: 0.5, seed: 0 };
        let key = |camera_x: f32, obj: &str, size, params: &AoParams, cull| {
            let (source, scene) = scene_in(dir.path(), camera_x, obj);
            key_of(&source, &scene, "s", size, params, cull).expect("key").content
        };
        let base = key(3.0, TRIANGLE, (32, 18), &params, Cull::Back);
        assert_eq!(base, key(3.0, TRIANGLE, (32, 18), &params, Cull::Back), "the same inputs, the same key");
        let moved = "v 0 0 0\nv 1 0 0\nv 0 2 0\nf 1 2 3\n";
        let others = [
            ("camera", key(3.5, TRIANGLE, (32, 18), &params, Cull::Back)),
            ("mesh bytes", key(3.0, moved, (32, 18), &params, Cull::Back)),
            ("size", key(3.0, TRIANGLE, (32, 19), &params, Cull::Back)),
            ("spp", key(3.0, TRIANGLE, (32, 18), &AoParams { samples_per_pixel: 17, ..params }, Cull::Back)),
            ("radius", key(3.0, TRIANGLE, (32, 18), &AoParams { radius: 0.25, ..params }, Cull::Back)),
            ("seed", key(3.0, TRIANGLE, (32, 18), &AoParams { seed: 1, ..params }, Cull::Back)),
            ("cull", key(3.0, TRIANGLE, (32, 18), &params, Cull::None)),
        ];
        for (what, other) in others {
            assert_ne!(other, base, "{what} does not change the key");
        }
    }

    #[test]
    fn a_missing_material_library_is_keyed_as_absent_and_its_arrival_changes_the_key() {
        // The loader warns about an `mtllib` that is not there and goes on; keying the reference must too (the
        // Beetle's OBJ names `VWBugMesh002.mtl`, which is not shipped).
        let dir = tempfile::tempdir().expect("temp dir");
        let params = AoParams { samples_per_pixel: 16, radius: 0.5, seed: 0 };
        let obj = format!("mtllib absent.mtl\n{TRIANGLE}");
        let key = || {
            let (source, scene) = scene_in(dir.path(), 3.0, &obj);
            key_of(&source, &scene, "s", (32, 18), &params, Cull::Back).unwrap_or_else(|e| panic!("{e}"))
        };
        let absent = key().content;
        std::fs::write(dir.path().join("absent.mtl"), "newmtl m\nKd 1 0 0\n").expect("write mtl");
        assert_ne!(key().content, absent, "the library's arrival does not change the key");
    }

    #[test]
    fn a_reference_is_traced_once_then_read_from_disk_and_a_bad_file_is_traced_again() {
        let dir = tempfile::tempdir().expect("temp dir");
        let key = ReferenceKey { name: "s".into(), size: (2, 1), content: 7 };
        let image = ReferenceImage {
            width: 2,
            height: 1,
            ao: vec![0.25, 1.0],
            view_depth: vec![3.0, 0.0],
            coverage: vec![true, false],
            std_error: vec![0.01, 0.0],
        };
        let traced = std::cell::Cell::new(0);
        let trace = || {
            traced.set(traced.get() + 1);
            Ok(image.clone())
        };
        let mut first = References::new(Some(dir.path().to_path_buf()));
        assert_eq!(first.get_or_trace(&key, trace).expect("traced").1, Origin::Traced);
        assert_eq!(first.get_or_trace(&key, trace).expect("memory").1, Origin::Memory);
        let mut second = References::new(Some(dir.path().to_path_buf()));
        let (read, origin) = second.get_or_trace(&key, trace).expect("cached");
        assert_eq!((read, origin), (&image, Origin::Cached));
        assert_eq!(traced.get(), 1, "traced once over two runs");
        std::fs::write(dir.path().join(key.file_name()), b"PWF32\0\0\0truncated").expect("corrupt");
        let mut third = References::new(Some(dir.path().to_path_buf()));
        assert_eq!(third.get_or_trace(&key, trace).expect("retraced").1, Origin::Traced);
        assert_eq!(traced.get(), 2);
        let other_size = ReferenceKey { size: (1, 2), ..key.clone() };
        std::fs::copy(dir.path().join(key.file_name()), dir.path().join(other_size.file_name())).expect("copy");
        let mut fourth = References::new(Some(dir.path().to_path_buf()));
        assert_eq!(fourth.get_or_trace(&other_size, trace).expect("retraced").1, Origin::Traced);
    }
}
