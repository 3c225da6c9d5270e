//! Tests for the mesh module. Tests of the shared test models read them from `$PIPEWRIGHT_MODELS` and are ignored
//! unless asked for (`cargo test -- --include-ignored`, as CI runs), so they never pass without their data;
//! temporary OBJ files go to the system temp directory and are removed again.

use std::path::{Path, PathBuf};

use glam::Vec3;

use super::*;

fn models_dir() -> PathBuf {
    std::env::var_os("PIPEWRIGHT_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| panic!("PIPEWRIGHT_MODELS must point at the shared models folder (../shared/models)"))
}

fn model(name: &str) -> PathBuf {
    let path = models_dir().join(name);
    assert!(path.is_file(), "test model {} is missing (set PIPEWRIGHT_MODELS)", path.display());
    path
}

fn load(name: &str, options: ObjOptions) -> LoadedObj {
    let path = model(name);
    load_obj(&path, &options).unwrap_or_else(|e| panic!("{e}"))
}

/// An OBJ file in the temp directory, removed on drop.
struct TempObj(PathBuf);

impl TempObj {
    fn new(name: &str, text: &str) -> Self {
        let path = std::env::temp_dir().join(format!("pipewright-mesh-{}-{name}.obj", std::process::id()));
        std::fs::write(&path, text).expect("temp dir is writable");
        Self(path)
    }
}

impl Drop for TempObj {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

fn v3(p: [f32; 3]) -> Vec3 {
    Vec3::from_array(p)
}

fn triangles(mesh: &MeshData) -> impl Iterator<Item = [usize; 3]> + '_ {
    mesh.indices.chunks_exact(3).map(|t| [t[0] as usize, t[1] as usize, t[2] as usize])
}

fn geometric_normal(mesh: &MeshData, [a, b, c]: [usize; 3]) -> Vec3 {
    let p = |i: usize| v3(mesh.positions[i]);
    (p(b) - p(a)).cross(p(c) - p(a))
}

fn signed_volume(mesh: &MeshData) -> f64 {
    triangles(mesh)
        .map(|[a, b, c]| {
            let p = |i: usize| v3(mesh.positions[i]).as_dvec3();
            p(a).dot(p(b).cross(p(c))) / 6.0
        })
        .sum()
}

fn area(mesh: &MeshData) -> f32 {
    triangles(mesh).map(|t| geometric_normal(mesh, t).length() * 0.5).sum()
}

/// The invariants every built or loaded mesh must keep, plus winding that agrees with the normals.
fn check_mesh(mesh: &MeshData, closed: bool) {
    mesh.validate().unwrap_or_else(|e| panic!("{e}"));
    assert!(!mesh.indices.is_empty(), "{} has no triangles", mesh.name);
    assert_eq!(mesh.normals.len(), mesh.positions.len(), "{}", mesh.name);
    for n in &mesh.normals {
        assert!((v3(*n).length() - 1.0).abs() < 1e-4, "{}: normal {n:?} not unit", mesh.name);
    }
    for t in triangles(mesh) {
        let g = geometric_normal(mesh, t);
        assert!(g.length() > 0.0, "{}: zero-area triangle {t:?}", mesh.name);
        for &i in &t {
            let dot = g.normalize().dot(v3(mesh.normals[i]));
            assert!(dot > 0.0, "{}: triangle {t:?} winds against normal {i} (dot {dot})", mesh.name);
        }
    }
    if closed {
        assert!(signed_volume(mesh) > 0.0, "{}: signed volume {} not positive", mesh.name, signed_volume(mesh));
    }
}

// ---------------------------------------------------------------------------------------------------------------
// Procedural meshes

#[test]
fn procedural_meshes_wind_outwards_with_unit_normals() {
    let closed = [
        cuboid([1.0, 2.0, 3.0]).unwrap(),
        sphere(0.5, 48, 24).unwrap(),
        sphere(2.0, 3, 2).unwrap(),
        torus(0.6, 0.2, 48, 24).unwrap(),
        torus(1.0, 0.9, 3, 3).unwrap(),
        stairs(4, [1.0, 1.0, 1.0]).unwrap(),
        stairs(1, [2.0, 0.5, 3.0]).unwrap(),
    ];
    for mesh in &closed {
        check_mesh(mesh, true);
        assert_eq!(mesh.uvs.as_ref().map(Vec::len), Some(mesh.positions.len()), "{}", mesh.name);
    }
    for mesh in [plane([10.0, 4.0], 1).unwrap(), plane([1.0, 1.0], 7).unwrap(), concave_corner(1.0).unwrap()] {
        check_mesh(&mesh, false);
    }
}

#[test]
fn closed_procedural_volumes_match_their_shapes() {
    let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol * b.abs();
    assert!(close(signed_volume(&cuboid([1.0, 2.0, 3.0]).unwrap()), 6.0, 1e-5));
    // A UV sphere is inscribed, so slightly smaller than 4/3 pi r^3.
    let sphere_volume = signed_volume(&sphere(1.0, 96, 48).unwrap());
    assert!(close(sphere_volume, 4.0 / 3.0 * std::f64::consts::PI, 5e-3), "{sphere_volume}");
    let torus_volume = signed_volume(&torus(0.6, 0.2, 96, 48).unwrap());
    let exact = 2.0 * std::f64::consts::PI.powi(2) * 0.6 * 0.2f64.powi(2);
    assert!(close(torus_volume, exact, 5e-3), "{torus_volume} vs {exact}");
    // n steps of height h/n and depth d/n: w * d * h * (n + 1) / (2n).
    let stairs_volume = signed_volume(&stairs(4, [1.0, 2.0, 3.0]).unwrap());
    assert!(close(stairs_volume, 1.0 * 2.0 * 3.0 * 5.0 / 8.0, 1e-5), "{stairs_volume}");
}

#[test]
fn sphere_normals_are_positions_over_radius() {
    let radius = 2.5;
    let mesh = sphere(radius, 32, 16).unwrap();
    for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
        assert!((v3(*p) / radius - v3(*n)).length() < 1e-5, "{p:?} {n:?}");
    }
    assert_eq!(mesh.positions.len(), 2 * 32 + 15 * 33);
}

#[test]
fn procedural_extents_and_counts() {
    let cube = cuboid([2.0, 4.0, 6.0]).unwrap();
    assert_eq!((cube.positions.len(), cube.triangle_count()), (24, 12));
    let max = cube.positions.iter().fold(Vec3::splat(f32::MIN), |m, p| m.max(v3(*p)));
    assert_eq!(max, Vec3::new(1.0, 2.0, 3.0));

    let floor = plane([10.0, 4.0], 3).unwrap();
    assert_eq!((floor.positions.len(), floor.triangle_count()), (16, 18));
    assert!(floor.positions.iter().all(|p| p[1] == 0.0 && p[0].abs() <= 5.0 && p[2].abs() <= 2.0));
    assert!(floor.normals.iter().all(|n| *n == [0.0, 1.0, 0.0]));
    assert!((area(&floor) - 40.0).abs() < 1e-4);

    let steps = stairs(4, [1.0, 2.0, 3.0]).unwrap();
    let (lo, hi) = steps.positions.iter().fold((Vec3::MAX, Vec3::MIN), |(lo, hi), p| (lo.min(v3(*p)), hi.max(v3(*p))));
    assert_eq!((lo, hi), (Vec3::new(-0.5, 0.0, -1.5), Vec3::new(0.5, 2.0, 1.5)));
    // Flat normals: every normal is an axis direction.
    assert!(steps.normals.iter().all(|n| n.iter().filter(|c| c.abs() == 1.0).count() == 1));

    let corner = concave_corner(2.0).unwrap();
    assert_eq!((corner.positions.len(), corner.triangle_count()), (12, 6));
    assert!((area(&corner) - 12.0).abs() < 1e-5);
    let mut facing: Vec<[f32; 3]> = corner.normals.clone();
    facing.dedup();
    assert_eq!(facing, vec![[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
    assert!(corner.positions.iter().all(|p| p.iter().all(|c| (0.0..=2.0).contains(c))));
}

#[test]
fn stairs_are_watertight() {
    // Every edge of a closed, T-junction-free mesh is used exactly twice, once in each direction.
    let mesh = stairs(3, [1.0, 1.0, 1.0]).unwrap();
    let key = |i: usize| mesh.positions[i].map(f32::to_bits);
    let mut edges = std::collections::HashMap::new();
    for t in triangles(&mesh) {
        for k in 0..3 {
            *edges.entry((key(t[k]), key(t[(k + 1) % 3]))).or_insert(0) += 1;
        }
    }
    for (&(a, b), &count) in &edges {
        assert_eq!(count, 1, "edge used {count} times");
        assert_eq!(edges.get(&(b, a)), Some(&1), "edge has no opposite");
    }
}

#[test]
fn procedural_uvs_stay_in_the_unit_square() {
    for mesh in [
        plane([2.0, 2.0], 4).unwrap(),
        cuboid([1.0, 1.0, 1.0]).unwrap(),
        sphere(1.0, 8, 4).unwrap(),
        torus(1.0, 0.25, 8, 6).unwrap(),
        stairs(3, [1.0, 1.0, 1.0]).unwrap(),
        concave_corner(1.0).unwrap(),
    ] {
        let uvs = mesh.uvs.as_ref().unwrap();
        assert!(uvs.iter().flatten().all(|c| (-1e-6..=1.0 + 1e-6).contains(c)), "{}: {uvs:?}", mesh.name);
    }
}

#[test]
fn build_honours_attribute_needs() {
    let shape = ProceduralMesh::Torus { major_radius: 0.6, minor_radius: 0.2, segments: 12, sides: 8 };
    let bare = shape.build(AttributeNeeds::POSITIONS_ONLY).unwrap();
    assert!(bare.normals.is_empty());
    assert_eq!(bare.uvs, None);
    bare.validate().unwrap();
    let full = shape.build(AttributeNeeds::ALL).unwrap();
    assert_eq!(full, torus(0.6, 0.2, 12, 8).unwrap());
    assert_eq!(bare.positions, full.positions);
    assert_eq!(bare.indices, full.indices);
    assert_eq!(full.name, shape.kind());
}

#[test]
fn bad_procedural_parameters_are_rejected() {
    let reason = |result: Result<MeshData, MeshError>| match result {
        Err(MeshError::BadParameter { reason, .. }) => reason,
        other => panic!("expected BadParameter, got {other:?}"),
    };
    assert_eq!(reason(sphere(1.0, 2, 8)), "must be at least 3");
    assert_eq!(reason(sphere(1.0, 8, 1)), "must be at least 2");
    assert_eq!(reason(sphere(f32::NAN, 8, 8)), "must be finite");
    assert_eq!(reason(sphere(f32::INFINITY, 8, 8)), "must be finite");
    assert_eq!(reason(sphere(-1.0, 8, 8)), "must be greater than 0");
    assert_eq!(reason(sphere(1.0, 5000, 5000)), "gives more than 16 million vertices");
    for huge in [sphere(1.0, u32::MAX, u32::MAX), torus(1.0, 0.5, u32::MAX, u32::MAX)] {
        assert_eq!(reason(huge), "gives more than 16 million vertices");
    }
    assert_eq!(reason(plane([0.0, 1.0], 1)), "must be greater than 0");
    assert_eq!(reason(plane([1.0, 1.0], 0)), "must be at least 1");
    assert_eq!(reason(plane([1.0, 1.0], u32::MAX)), "gives more than 16 million vertices");
    assert_eq!(reason(cuboid([1.0, 1e30, 1.0])), "must be at most 1e9");
    assert_eq!(reason(torus(0.5, 0.5, 8, 8)), "must be smaller than major_radius");
    assert_eq!(reason(torus(1.0, 0.5, 8, 2)), "must be at least 3");
    assert_eq!(reason(stairs(0, [1.0; 3])), "must be at least 1");
    assert_eq!(reason(stairs(u32::MAX, [1.0; 3])), "gives more than 16 million vertices");
    assert_eq!(reason(concave_corner(0.0)), "must be greater than 0");
    let message = sphere(1.0, 2, 8).unwrap_err().to_string();
    assert_eq!(message, "bad sphere segments = 2: must be at least 3");
}

#[test]
fn procedural_meshes_read_from_ron() {
    let read = |text: &str| ron::from_str::<ProceduralMesh>(text).unwrap_or_else(|e| panic!("{text}: {e}"));
    assert_eq!(read("Plane(size: (10.0, 10.0))"), ProceduralMesh::Plane { size: [10.0, 10.0], subdivisions: 1 });
    assert_eq!(read("Cuboid(size: (1.0, 1.0, 1.0))"), ProceduralMesh::Cuboid { size: [1.0; 3] });
    assert_eq!(read("Sphere(radius: 0.5)"), ProceduralMesh::Sphere { radius: 0.5, segments: 48, rings: 24 });
    assert_eq!(
        read("Torus(major_radius: 0.6, minor_radius: 0.2)"),
        ProceduralMesh::Torus { major_radius: 0.6, minor_radius: 0.2, segments: 48, sides: 24 }
    );
    assert_eq!(read("Stairs(steps: 4, size: (1.0, 1.0, 1.0))"), ProceduralMesh::Stairs { steps: 4, size: [1.0; 3] });
    assert_eq!(read("ConcaveCorner(size: 1.0)"), ProceduralMesh::ConcaveCorner { size: 1.0 });
    assert_eq!(
        read("Sphere(radius: 1.0, segments: 8)"),
        ProceduralMesh::Sphere { radius: 1.0, segments: 8, rings: 24 }
    );
    assert!(ron::from_str::<ProceduralMesh>("Sphere(radius: 0.5, segmnets: 8)").is_err());
    assert!(ron::from_str::<ProceduralMesh>("Sphere()").is_err());
    // What the RON gives still goes through the same checks.
    assert!(read("Sphere(radius: 0.5, segments: 2)").build(AttributeNeeds::ALL).is_err());
    check_mesh(&read("Stairs(steps: 4, size: (1.0, 1.0, 1.0))").build(AttributeNeeds::ALL).unwrap(), true);
}

// ---------------------------------------------------------------------------------------------------------------
// Normals

fn unit_cube() -> (Vec<[f32; 3]>, Vec<u32>) {
    let positions = (0..8).map(|i| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32]).collect();
    // Two counter-clockwise-from-outside triangles per face; vertex i has x = bit 0, y = bit 1, z = bit 2.
    let quads = [[0, 4, 6, 2], [1, 3, 7, 5], [0, 1, 5, 4], [2, 6, 7, 3], [0, 2, 3, 1], [4, 5, 7, 6]];
    let indices = quads.iter().flat_map(|&[a, b, c, d]| [a, b, c, a, c, d]).collect();
    (positions, indices)
}

#[test]
fn cube_normals_split_at_a_crease_and_smooth_without() {
    let (positions, indices) = unit_cube();
    let (p, n, i, original) = compute_normals(&positions, &indices, Some(30.0));
    let hard = MeshData { name: "hard".into(), positions: p, normals: n, indices: i, ..Default::default() };
    assert_eq!(hard.positions.len(), 24);
    assert_eq!(original.len(), 24);
    check_mesh(&hard, true);
    for t in triangles(&hard) {
        let face = geometric_normal(&hard, t).normalize();
        for &v in &t {
            assert!((v3(hard.normals[v]) - face).length() < 1e-6, "{:?} vs {face}", hard.normals[v]);
            assert_eq!(hard.positions[v], positions[original[v] as usize]);
        }
    }

    let (p, n, i, original) = compute_normals(&positions, &indices, None);
    assert_eq!((p.len(), i, original), (8, indices.clone(), (0..8).collect::<Vec<u32>>()));
    for (p, n) in p.iter().zip(&n) {
        let diagonal = (v3(*p) - Vec3::splat(0.5)).normalize();
        assert!((v3(*n) - diagonal).length() < 1e-6, "{n:?} vs {diagonal}");
    }
    // 180 degrees joins everything that shares an edge: the same 8 smooth vertices.
    assert_eq!(compute_normals(&positions, &indices, Some(180.0)).0.len(), 8);
}

#[test]
fn normals_never_nan() {
    // Two opposite triangles on the same vertices cancel: each vertex takes its first face's normal.
    let positions = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [5.0, 5.0, 5.0]];
    let (_, n, _, _) = compute_normals(&positions, &[0, 1, 2, 0, 2, 1], None);
    assert_eq!(&n[..3], &[[0.0, 0.0, 1.0]; 3]);
    // The unreferenced vertex gets +Y.
    assert_eq!(n[3], [0.0, 1.0, 0.0]);

    // A zero-area triangle adds nothing, and alone it still gives finite unit normals.
    let with_sliver = compute_normals(&positions, &[0, 1, 2, 0, 1, 1], None).1;
    assert_eq!(&with_sliver[..3], &[[0.0, 0.0, 1.0]; 3]);
    let degenerate_only = compute_normals(&positions, &[0, 0, 1, 3, 3, 3], Some(30.0));
    assert!(degenerate_only.1.iter().all(|n| *n == [0.0, 1.0, 0.0]));
    assert_eq!(degenerate_only.0.len(), 4);

    // Out-of-range indices and a partial triangle are dropped, not a panic.
    let (_, _, i, _) = compute_normals(&positions, &[0, 1, 2, 0, 1, 99, 0, 1], Some(10.0));
    assert_eq!(i.len(), 3);
    let nan = vec![[f32::NAN, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    assert!(compute_normals(&nan, &[0, 1, 2], None).1.iter().all(|n| n.iter().all(|c| c.is_finite())));
}

#[test]
fn crease_split_keeps_sliver_with_its_neighbours() {
    // A zero-area sliver between two faces of a hard 90 degree edge must not merge them.
    let positions = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [0.5, 0.0, 0.0]];
    // Floor (+Y) triangle 0-1-2 and wall (+Z) triangle 0-3-1 share edge 0-1; the sliver 0-4-1 lies on it.
    let indices = [0, 1, 2, 1, 0, 3, 0, 4, 1];
    let (p, n, i, _) = compute_normals(&positions, &indices, Some(30.0));
    let mesh = MeshData { name: "edge".into(), positions: p, normals: n, indices: i.clone(), ..Default::default() };
    mesh.validate().unwrap();
    let first = |t: usize| mesh.normals[i[t * 3] as usize];
    assert_eq!(first(0), [0.0, 1.0, 0.0]);
    assert_eq!(first(1), [0.0, 0.0, -1.0]);
}

// ---------------------------------------------------------------------------------------------------------------
// OBJ loading

const NEEDS_ALL: ObjOptions = ObjOptions { needs: AttributeNeeds::ALL, crease_degrees: None };

#[test]
#[ignore = "reads ../shared/models: set PIPEWRIGHT_MODELS and run with --include-ignored"]
fn fandisk_keeps_its_creases() {
    let smooth = load("fandisk.obj", NEEDS_ALL);
    let creased = load("fandisk.obj", ObjOptions { crease_degrees: Some(30.0), ..NEEDS_ALL });
    assert_eq!(creased.meshes.len(), 1);
    let (smooth, creased) = (&smooth.meshes[0], &creased.meshes[0]);
    // Every vertex the faces use, counted from the OBJ text itself (not from the loader's own output).
    assert_eq!(smooth.positions.len(), vertex_usage(&model("fandisk.obj")).1);
    assert!(creased.positions.len() > smooth.positions.len() + 100, "{}", creased.positions.len());
    assert_eq!(creased.triangle_count(), smooth.triangle_count());
    check_mesh(creased, false);
    // Along a crease, a vertex's normal stays close to each face it belongs to.
    let worst = triangles(creased)
        .flat_map(|t| {
            let face = geometric_normal(creased, t).normalize();
            t.map(|v| face.dot(v3(creased.normals[v])))
        })
        .fold(1.0f32, f32::min);
    assert!(worst > 0.5, "a vertex normal is {}° off its face", worst.acos().to_degrees());
}

#[test]
#[ignore = "reads ../shared/models: set PIPEWRIGHT_MODELS and run with --include-ignored"]
fn bunny_loads_with_all_vertices() {
    let started = std::time::Instant::now();
    let loaded = load("stanford-bunny.obj", ObjOptions { crease_degrees: Some(45.0), ..NEEDS_ALL });
    eprintln!("bunny with crease normals: {:?}", started.elapsed());
    assert_eq!(loaded.meshes.len(), 1);
    check_mesh(&loaded.meshes[0], false);
    let positions_only =
        load("stanford-bunny.obj", ObjOptions { needs: AttributeNeeds::POSITIONS_ONLY, crease_degrees: None });
    let mesh = &positions_only.meshes[0];
    // The file has 35947 `v` lines, but 1113 of them are isolated points no face uses; those are not loaded.
    let (defined, used) = vertex_usage(&model("stanford-bunny.obj"));
    assert_eq!((defined, used), (35947, 34834));
    assert_eq!(mesh.positions.len(), used);
    eprintln!("bunny warnings: {:?}", positions_only.warnings);
    assert!(mesh.triangle_count() <= 69451 && mesh.triangle_count() > 69000);
    assert!(mesh.normals.is_empty());
    mesh.validate().unwrap();
    let smooth = load("stanford-bunny.obj", NEEDS_ALL);
    assert_eq!(smooth.meshes[0].positions.len(), used);
    // Smoothed across its few folded scan triangles, a vertex normal may face away from one of them, so only
    // the invariants are checked here.
    smooth.meshes[0].validate().unwrap();
}

/// (vertices the file defines, distinct vertices its faces use), counted independently of the loader.
fn vertex_usage(path: &Path) -> (usize, usize) {
    let text = std::fs::read_to_string(path).unwrap();
    let defined = text.lines().filter(|l| l.starts_with("v ")).count();
    let used: std::collections::HashSet<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix("f "))
        .flat_map(|l| l.split_whitespace().map(|c| c.split('/').next().unwrap_or("")))
        .collect();
    (defined, used.len())
}

#[test]
#[ignore = "reads ../shared/models: set PIPEWRIGHT_MODELS and run with --include-ignored"]
fn other_shared_models_load() {
    for (name, vertices) in [("spot.obj", 2930), ("teapot.obj", 3644), ("suzanne.obj", 507)] {
        let loaded = load(name, NEEDS_ALL);
        assert_eq!(loaded.meshes.len(), 1, "{name}");
        let mesh = &loaded.meshes[0];
        mesh.validate().unwrap();
        assert!(mesh.positions.len() >= vertices, "{name}: {}", mesh.positions.len());
        assert_eq!(mesh.normals.len(), mesh.positions.len());
    }
    // spot has UVs and no normals; suzanne has normals and no UVs.
    assert!(load("spot.obj", NEEDS_ALL).meshes[0].uvs.is_some());
    let suzanne = load("suzanne.obj", NEEDS_ALL);
    assert_eq!(suzanne.meshes[0].uvs, None);
    assert_eq!(suzanne.meshes[0].positions.len(), 507, "file normals are per vertex: no splitting");
}

#[test]
#[ignore = "reads ../shared/models: set PIPEWRIGHT_MODELS and run with --include-ignored"]
fn suzanne_uses_its_file_normals() {
    let path = model("suzanne.obj");
    let text = std::fs::read_to_string(&path).unwrap();
    let first_vn: Vec<f32> = text.lines().find(|l| l.starts_with("vn ")).unwrap()[3..]
        .split_whitespace()
        .map(|w| w.parse().unwrap())
        .collect();
    let loaded = load("suzanne.obj", NEEDS_ALL);
    let mesh = &loaded.meshes[0];
    let expected = Vec3::new(first_vn[0], first_vn[1], first_vn[2]).normalize();
    assert!(mesh.normals.iter().any(|n| (v3(*n) - expected).length() < 1e-5));
    let none =
        load("suzanne.obj", ObjOptions { needs: AttributeNeeds { normals: false, uvs: true }, crease_degrees: None });
    assert!(none.meshes[0].normals.is_empty());
}

#[test]
#[ignore = "reads ../shared/models: set PIPEWRIGHT_MODELS and run with --include-ignored"]
fn cornell_box_objects_materials_and_quads() {
    let loaded = load("cornell_box.obj", ObjOptions { needs: AttributeNeeds::ALL, crease_degrees: Some(30.0) });
    let names: Vec<&str> = loaded.meshes.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(
        names,
        ["floor", "light", "ceiling", "back_wall", "green_wall", "red_wall", "short_block", "tall_block"]
    );
    let by_name = |name: &str| loaded.meshes.iter().find(|m| m.name == name).unwrap();
    assert_eq!(by_name("red_wall").material_color, Some([1.0, 0.0, 0.0]));
    assert_eq!(by_name("green_wall").material_color, Some([0.0, 1.0, 0.0]));
    assert_eq!(by_name("floor").material_color, Some([1.0, 1.0, 1.0]));
    assert_eq!(by_name("light").material_color, Some([1.0, 1.0, 1.0]), "from the second mtllib");
    for mesh in &loaded.meshes {
        check_mesh(mesh, false);
        assert_eq!(mesh.uvs, None, "{}: the file has no texture coordinates", mesh.name);
    }
    // Quads become two triangles each; the light is one 130 x 105 quad facing down.
    let light = by_name("light");
    assert_eq!((light.triangle_count(), light.positions.len()), (2, 4));
    assert!((area(light) - 130.0 * 105.0).abs() < 1e-2);
    assert!(triangles(light).all(|t| geometric_normal(light, t).normalize().dot(Vec3::NEG_Y) > 0.999));
    assert_eq!(by_name("floor").triangle_count(), 6);
    assert_eq!(by_name("short_block").triangle_count(), 10);
    assert_eq!(by_name("tall_block").triangle_count(), 10);
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
}

#[test]
#[ignore = "reads ../shared/models: set PIPEWRIGHT_MODELS and run with --include-ignored"]
fn invalid_index_names_line_and_column() {
    let path = model("invalid_index.obj");
    let error = load_obj(&path, &NEEDS_ALL).unwrap_err();
    let MeshError::Obj { line, column, message, .. } = &error else { panic!("{error:?}") };
    assert_eq!((*line, *column), (12, 7));
    assert_eq!(message, "face index 7 is past the 6 vertices");
    assert_eq!(error.to_string(), format!("{}:12:7: face index 7 is past the 6 vertices", path.display()));
}

#[test]
fn error_and_warning_messages_render() {
    let cases = [
        ("v 0 0 0\nv 1 0 0\nf 1 2 -3\n", "3:7: face index -3 reaches before the first of the 2 vertices"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", "4:7: face index 0 is invalid: OBJ indices start at 1"),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n",
            "5:9: texture coordinate index 2 is past the 1 texture coordinate",
        ),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n", "4:6: normal index 1 is past the 0 normals"),
        ("v 0 0 0\nv 1 zero 0\n", "2:5: cannot read 'zero' as a number"),
        ("v 0 0\n", "1:6: a vertex needs 3 coordinates, found 2"),
        ("v 0 0 0 0\n", "1:9: the vertex weight w is 0"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1/1 2 3\n", "4:3: face vertex '1/1/1/1' has more than 3 parts (v/vt/vn)"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 x 3\n", "4:5: cannot read 'x' as an index"),
        ("v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n", "3:7: face index 3 is past the 2 vertices"),
    ];
    for (i, (text, expected)) in cases.iter().enumerate() {
        let file = TempObj::new(&format!("error-{i}"), text);
        let message = load_obj(&file.0, &NEEDS_ALL).unwrap_err().to_string();
        assert_eq!(message, format!("{}:{expected}", file.0.display()));
    }
    let missing = std::env::temp_dir().join("pipewright-no-such-file.obj");
    let message = load_obj(&missing, &NEEDS_ALL).unwrap_err().to_string();
    assert!(message.starts_with(&format!("{}: ", missing.display())), "{message}");
    let empty = TempObj::new("empty", "# nothing\nv 0 0 0\n");
    assert_eq!(load_obj(&empty.0, &NEEDS_ALL).unwrap_err(), MeshError::Empty { path: empty.0.clone() });
    assert_eq!(
        load_obj(&empty.0, &ObjOptions { crease_degrees: Some(f32::NAN), ..NEEDS_ALL }).unwrap_err().to_string(),
        "bad crease_degrees = NaN: must be between 0 and 180 degrees"
    );
    let warning = MeshWarning { path: "a/b.obj".into(), line: 3, message: "degenerate".into() };
    assert_eq!(warning.to_string(), "a/b.obj:3: degenerate");
}

#[test]
fn non_finite_vertex_names_its_line() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 nan 0\nv 0 1 0\nv 1e39 0 0\nf 1 2 4\nf 1 2 3\n";
    let file = TempObj::new("nan", text);
    let error = load_obj(&file.0, &NEEDS_ALL).unwrap_err();
    assert_eq!(
        error.to_string(),
        format!("{}:3:5: vertex position is not finite; the face on line 7 uses it", file.0.display())
    );
    // An unused non-finite vertex is harmless and never reaches the mesh.
    let unused = TempObj::new("nan-unused", "v 0 0 0\nv 1 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 4\n");
    let loaded = load_obj(&unused.0, &NEEDS_ALL).unwrap();
    loaded.meshes[0].validate().unwrap();
    assert_eq!(loaded.meshes[0].positions.len(), 3);
    // Overflow to infinity counts too, and a tiny w that makes it so is pointed at.
    let overflow = TempObj::new("overflow", "v 0 0 0\nv 1 0 0\nv 1e30 1 0 1e-30\nf 1 2 3\n");
    let error = load_obj(&overflow.0, &NEEDS_ALL).unwrap_err();
    assert!(matches!(error, MeshError::Obj { line: 3, column: 12, .. }), "{error}");
}

#[test]
fn degenerate_triangle_is_dropped_with_a_warning() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\no sheet\nf 1 2 3\n# collinear\nf 1 2 4\nf 1 1 3\n";
    let file = TempObj::new("degenerate", text);
    let loaded = load_obj(&file.0, &NEEDS_ALL).unwrap();
    assert_eq!(loaded.meshes.len(), 1);
    let mesh = &loaded.meshes[0];
    assert_eq!((mesh.name.as_str(), mesh.triangle_count(), mesh.positions.len()), ("sheet", 1, 3));
    check_mesh(mesh, false);
    let lines: Vec<usize> = loaded.warnings.iter().map(|w| w.line).collect();
    assert_eq!(lines, [8, 9]);
    assert_eq!(
        loaded.warnings[0].to_string(),
        format!("{}:8: degenerate triangle (zero area or a repeated vertex) dropped", file.0.display())
    );
    // Only degenerate triangles: nothing drawable.
    let flat = TempObj::new("degenerate-only", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
    assert!(matches!(load_obj(&flat.0, &NEEDS_ALL), Err(MeshError::Empty { .. })));
}

#[test]
#[ignore = "reads ../shared/models: set PIPEWRIGHT_MODELS and run with --include-ignored"]
fn attribute_needs_limit_what_is_loaded() {
    let spot =
        load("spot.obj", ObjOptions { needs: AttributeNeeds { normals: true, uvs: false }, crease_degrees: None });
    assert_eq!(spot.meshes[0].uvs, None);
    // Without UVs, vertices are not split along texture seams.
    assert_eq!(spot.meshes[0].positions.len(), 2930);
    let with_uvs = load("spot.obj", NEEDS_ALL);
    assert!(with_uvs.meshes[0].positions.len() > 2930);
    let bare = load("spot.obj", ObjOptions { needs: AttributeNeeds::POSITIONS_ONLY, crease_degrees: Some(30.0) });
    assert!(bare.meshes[0].normals.is_empty());
    assert_eq!(bare.meshes[0].uvs, None);
}

#[test]
fn obj_uvs_are_flipped_and_remapped_through_crease_splits() {
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 -1\nv 1 0 -1\n\
                vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.25 0.25\nvt 0.75 0.25\n\
                f 1/1 2/2 3/3 4/4\nf 1/1 5/5 6/6 2/2\n";
    let file = TempObj::new("uvs", text);
    let loaded = load_obj(&file.0, &ObjOptions { needs: AttributeNeeds::ALL, crease_degrees: Some(30.0) }).unwrap();
    let mesh = &loaded.meshes[0];
    check_mesh(mesh, false);
    let uvs = mesh.uvs.as_ref().unwrap();
    for (p, uv) in mesh.positions.iter().zip(uvs) {
        let expected = match p {
            [0.0, 0.0, 0.0] => [0.0, 1.0],
            [1.0, 0.0, 0.0] => [1.0, 1.0],
            [1.0, 1.0, 0.0] => [1.0, 0.0],
            [0.0, 1.0, 0.0] => [0.0, 0.0],
            [0.0, 0.0, -1.0] => [0.25, 0.75],
            [1.0, 0.0, -1.0] => [0.75, 0.75],
            other => panic!("unexpected vertex {other:?}"),
        };
        assert_eq!(*uv, expected, "at {p:?}");
    }
    // The shared edge is a 90 degree crease: its two vertices are split, giving 8.
    assert_eq!(mesh.positions.len(), 8);
}

#[test]
fn bad_file_normals_are_replaced_with_a_warning() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 0\nvn nan 0 1\nf 1//1 2//2 3//3\n";
    let file = TempObj::new("bad-normals", text);
    let loaded = load_obj(&file.0, &NEEDS_ALL).unwrap();
    assert_eq!(loaded.meshes[0].normals, vec![[0.0, 0.0, 1.0]; 3]);
    let lines: Vec<usize> = loaded.warnings.iter().map(|w| w.line).collect();
    assert_eq!(lines, [5, 6]);
}

#[test]
fn mixed_attributes_missing_material_and_odd_statements() {
    // Only some faces have UVs and normals; the MTL does not exist; a polyline, a point, a comment after the
    // numbers, and a usemtl that names nothing known.
    let text = "mtllib missing.mtl\nv 0 0 0 # origin\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvn 0 0 1\n\
                usemtl nowhere\nf 1/1/1 2/1/1 3/1/1\nf 2 4 3\nl 1 2\np 1\nf 1 2\n";
    let file = TempObj::new("mixed", text);
    let loaded = load_obj(&file.0, &NEEDS_ALL).unwrap();
    let mesh = &loaded.meshes[0];
    check_mesh(mesh, false);
    assert_eq!(mesh.uvs, None);
    assert_eq!(mesh.material_color, None);
    let lines: Vec<usize> = loaded.warnings.iter().map(|w| w.line).collect();
    assert_eq!(lines, [13, 10, 10, 1, 8], "{:#?}", loaded.warnings);
    assert!(loaded.warnings[3].message.starts_with("cannot read material library"));
}

#[test]
fn broken_material_library_costs_only_the_colour() {
    let dir = std::env::temp_dir().join(format!("pipewright-mesh-{}-mtl", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let obj = dir.join("box.obj");
    std::fs::write(
        &obj,
        "mtllib short.mtl\nmtllib good.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\no b\nusemtl b\nf 1 2 3\n",
    )
    .unwrap();
    // tobj would panic on a two-value colour; it must become a warning instead.
    std::fs::write(dir.join("short.mtl"), "newmtl a\nKd 1 1\n").unwrap();
    std::fs::write(dir.join("good.mtl"), "newmtl b\nKd 0.5 0.25 1\nNs oops\n").unwrap();
    let loaded = load_obj(&obj, &NEEDS_ALL);
    let _ = std::fs::remove_dir_all(&dir);
    let loaded = loaded.unwrap();
    assert_eq!(loaded.meshes.len(), 2);
    assert!(loaded.meshes.iter().all(|m| m.material_color.is_none()));
    let rendered: Vec<String> = loaded.warnings.iter().map(ToString::to_string).collect();
    assert!(rendered[0].ends_with("short.mtl:2: Kd needs 3 values; the library is ignored"), "{rendered:#?}");
    assert!(
        rendered[1].ends_with(
            "good.mtl:3: cannot parse the material library (material parse error); its materials get no colour"
        ),
        "{rendered:#?}"
    );
}

#[test]
fn many_degenerate_triangles_are_summarised() {
    let mut text = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    for _ in 0..25 {
        text.push_str("f 1 1 2\n");
    }
    let file = TempObj::new("many", &text);
    let loaded = load_obj(&file.0, &NEEDS_ALL).unwrap();
    assert_eq!(loaded.warnings.len(), 21);
    assert_eq!(loaded.warnings[20].message, "5 more degenerate triangle warnings not shown");
}

#[test]
fn triangles_map_to_their_lines_across_objects() {
    // Line 7 is a quad whose second triangle is degenerate; line 10 is in the third object.
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\no a\nf 1 2 3\nf 1 3 2 4\no b\nf 1 2 3\nf 1 2 4\n";
    let file = TempObj::new("lines", text);
    let loaded = load_obj(&file.0, &NEEDS_ALL).unwrap();
    let names: Vec<&str> = loaded.meshes.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["a", "b"]);
    let lines: Vec<usize> = loaded.warnings.iter().map(|w| w.line).collect();
    assert_eq!(lines, [7, 10]);
    assert_eq!(loaded.meshes[0].triangle_count(), 2);
}

#[test]
fn byte_order_mark_crlf_and_bad_utf8_are_tolerated() {
    let mut bytes = "\u{feff}v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\n".as_bytes().to_vec();
    bytes.extend_from_slice(b"# caf\xe9\r\nf 1 2 3\r\n");
    let path = std::env::temp_dir().join(format!("pipewright-mesh-{}-bom.obj", std::process::id()));
    std::fs::write(&path, &bytes).unwrap();
    let loaded = load_obj(&path, &NEEDS_ALL);
    let _ = std::fs::remove_file(&path);
    let loaded = loaded.unwrap();
    assert_eq!(loaded.meshes[0].positions.len(), 3);
    assert_eq!(loaded.meshes[0].name, format!("pipewright-mesh-{}-bom", std::process::id()));
    let lines: Vec<usize> = loaded.warnings.iter().map(|w| w.line).collect();
    assert_eq!(lines, [4]);
}
