//! Material libraries (`mtllib`): read beside the OBJ, checked where tobj would panic, and the `usemtl` names no
//! library defines.

use std::collections::hash_map::Entry;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use super::scan::{Event, Scan};
use super::text::{decode, parse_number};
use super::warnings::Warnings;

/// Reads every material library the file names, keyed by the name tobj will ask for. A library that cannot be
/// read or parsed becomes an error result (tobj then loads the file without its materials) and a warning.
pub(super) fn load_libraries(
    scan: &Scan,
    directory: &Path,
    obj_path: &Path,
    warnings: &mut Warnings,
) -> HashMap<PathBuf, tobj::MTLLoadResult> {
    let mut libraries = HashMap::new();
    for event in &scan.events {
        let Event::Library(names, line) = event else {
            continue;
        };
        for name in names {
            if let Entry::Vacant(slot) = libraries.entry(PathBuf::from(name)) {
                slot.insert(load_library(&directory.join(name), obj_path, *line as usize, warnings));
            }
        }
    }
    libraries
}

pub(super) fn load_library(
    path: &Path,
    obj_path: &Path,
    obj_line: usize,
    warnings: &mut Warnings,
) -> tobj::MTLLoadResult {
    let bytes = match crate::fsio::read_bytes(path, crate::fsio::FileKind::Mtl) {
        Ok(bytes) => bytes,
        Err(e) => {
            let message =
                format!("cannot read material library {}: {}; its materials get no colour", path.display(), e.reason());
            warnings.push(obj_path, obj_line, message);
            return Err(tobj::LoadError::OpenFileFailed);
        }
    };
    let text = decode(bytes, path, warnings);
    for (number, line) in text.lines().enumerate() {
        let words: Vec<&str> = line.split_whitespace().collect();
        let Some(&key) = words.first() else { continue };
        if !matches!(key, "Ka" | "Kd" | "Ks" | "Ke") {
            continue;
        }
        // tobj panics on a colour with fewer than three values, so that never reaches it.
        if words.len() < 4 {
            let message = format!("{key} needs 3 values; the library is ignored");
            warnings.push(path, number + 1, message);
            return Err(tobj::LoadError::MaterialParseError);
        }
        let values = words[1..4].iter().map(|w| parse_number(w));
        if key == "Kd" && values.clone().all(|v| v.is_some()) && !values.flatten().all(f32::is_finite) {
            warnings.push(path, number + 1, "Kd is not finite; the material gets no colour".to_owned());
        }
    }
    tobj::load_mtl_buf(&mut text.as_bytes()).inspect_err(|e| {
        // tobj's MTL errors depend on one line alone, so the first line that fails by itself is the culprit.
        let line = text.lines().position(|l| tobj::load_mtl_buf(&mut l.as_bytes()).is_err()).map_or(0, |i| i + 1);
        let message = format!("cannot parse the material library ({e}); its materials get no colour");
        warnings.push(path, line, message);
    })
}

/// Warns once per `usemtl` name that no loaded library defines.
pub(super) fn warn_unknown_materials(
    scan: &Scan,
    libraries: &HashMap<PathBuf, tobj::MTLLoadResult>,
    path: &Path,
    warnings: &mut Warnings,
) {
    let known: HashSet<&str> =
        libraries.values().flatten().flat_map(|(_, names)| names.keys().map(String::as_str)).collect();
    let mut warned = HashSet::new();
    for event in &scan.events {
        if let Event::UseMaterial(name, line) = event
            && !known.contains(name.as_str())
            && warned.insert(name.as_str())
        {
            let message = format!("material '{name}' is not defined by any loaded material library; no colour");
            warnings.push(path, *line as usize, message);
        }
    }
}
