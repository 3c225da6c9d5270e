//! Procedural meshes and vertex normals.

use glam::Vec3;

use super::*;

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
