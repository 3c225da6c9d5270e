//! OBJ loading: the shared models (ignored unless asked for) and small files written to the temp directory.

use std::path::Path;

use super::*;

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
