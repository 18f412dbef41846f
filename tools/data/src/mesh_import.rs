//! Import of real meshes (Wavefront OBJ, binary or ASCII STL) as objects.
//!
//! [`load`] reads the file, merges coincident vertices (STL stores three per
//! facet), drops degenerate triangles, converts to metres (`m`, `cm`, `mm`, or
//! `auto`: longest side > 20 → mm, > 3 → cm, else m), turns a y-up file z-up
//! when asked, and checks the mesh is **watertight**: every edge is shared by
//! exactly two triangles that traverse it in opposite directions (closed,
//! 2-manifold, consistently oriented) and the enclosed volume is non-zero.
//! Inward-facing meshes are flipped. The object is then placed on the floor
//! (`z_min = 0`) centred on the z axis. Every failure is an error saying what
//! is wrong with the file.

use anyhow::{bail, Context, Result};
use glam::{DVec3, Vec3};
use std::collections::HashMap;
use std::path::Path;

/// Parsed triangle soup (file units).
type Soup = (Vec<DVec3>, Vec<[u32; 3]>);

fn parse_obj(text: &str) -> Result<Soup> {
    let (mut v, mut f) = (Vec::new(), Vec::new());
    for (ln, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let xs: Vec<f64> = it
                    .take(3)
                    .map(|s| s.parse::<f64>())
                    .collect::<Result<_, _>>()
                    .with_context(|| format!("line {}: bad vertex", ln + 1))?;
                if xs.len() != 3 {
                    bail!("line {}: a vertex needs 3 coordinates", ln + 1);
                }
                v.push(DVec3::new(xs[0], xs[1], xs[2]));
            }
            Some("f") => {
                let mut idx = Vec::new();
                for tok in it {
                    let s = tok.split('/').next().unwrap_or("");
                    let i: i64 = s.parse().with_context(|| format!("line {}: bad face index {tok:?}", ln + 1))?;
                    let j = if i < 0 { v.len() as i64 + i } else { i - 1 };
                    if j < 0 || j as usize >= v.len() {
                        bail!("line {}: face index {i} out of range ({} vertices so far)", ln + 1, v.len());
                    }
                    idx.push(j as u32);
                }
                if idx.len() < 3 {
                    bail!("line {}: a face needs at least 3 vertices", ln + 1);
                }
                for k in 1..idx.len() - 1 {
                    f.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok((v, f))
}

fn parse_stl(bytes: &[u8]) -> Result<Soup> {
    let (mut v, mut f) = (Vec::new(), Vec::new());
    let binary = bytes.len() >= 84 && {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        bytes.len() == 84 + 50 * n
    };
    if binary {
        let n = (bytes.len() - 84) / 50;
        for t in 0..n {
            let o = 84 + 50 * t + 12;
            let mut tri = [0u32; 3];
            for (k, slot) in tri.iter_mut().enumerate() {
                let p = |c: usize| {
                    let b = o + 12 * k + 4 * c;
                    f32::from_le_bytes([bytes[b], bytes[b + 1], bytes[b + 2], bytes[b + 3]]) as f64
                };
                *slot = v.len() as u32;
                v.push(DVec3::new(p(0), p(1), p(2)));
            }
            f.push(tri);
        }
    } else {
        let text = std::str::from_utf8(bytes).context("neither a binary STL (size mismatch) nor ASCII text")?;
        if !text.trim_start().starts_with("solid") {
            bail!("not an STL file: ASCII STL starts with 'solid' and binary STL size is 84 + 50·n bytes");
        }
        let mut cur = Vec::new();
        for (ln, line) in text.lines().enumerate() {
            let mut it = line.split_whitespace();
            if it.next() == Some("vertex") {
                let xs: Vec<f64> = it
                    .take(3)
                    .map(|s| s.parse::<f64>())
                    .collect::<Result<_, _>>()
                    .with_context(|| format!("line {}: bad vertex", ln + 1))?;
                if xs.len() != 3 {
                    bail!("line {}: a vertex needs 3 coordinates", ln + 1);
                }
                cur.push(v.len() as u32);
                v.push(DVec3::new(xs[0], xs[1], xs[2]));
                if cur.len() == 3 {
                    f.push([cur[0], cur[1], cur[2]]);
                    cur.clear();
                }
            }
        }
    }
    Ok((v, f))
}

/// Merges vertices closer than `tol` and drops degenerate triangles.
fn weld(v: &[DVec3], f: &[[u32; 3]], tol: f64) -> Soup {
    let mut map: HashMap<(i64, i64, i64), u32> = HashMap::new();
    let mut remap = Vec::with_capacity(v.len());
    let mut out_v = Vec::new();
    for p in v {
        let key = ((p.x / tol).round() as i64, (p.y / tol).round() as i64, (p.z / tol).round() as i64);
        let id = *map.entry(key).or_insert_with(|| {
            out_v.push(*p);
            (out_v.len() - 1) as u32
        });
        remap.push(id);
    }
    let mut out_f = Vec::new();
    for t in f {
        let t = [remap[t[0] as usize], remap[t[1] as usize], remap[t[2] as usize]];
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            continue;
        }
        let (a, b, c) = (out_v[t[0] as usize], out_v[t[1] as usize], out_v[t[2] as usize]);
        if (b - a).cross(c - a).length() > 1e-18 {
            out_f.push(t);
        }
    }
    (out_v, out_f)
}

/// Checks closedness and orientation; returns the signed volume.
pub fn check_watertight(v: &[DVec3], f: &[[u32; 3]]) -> Result<f64> {
    if f.len() < 4 {
        bail!("mesh has {} triangles; a closed surface needs at least 4", f.len());
    }
    let mut edges: HashMap<(u32, u32), (u32, i32)> = HashMap::new();
    for t in f {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let e = edges.entry((a.min(b), a.max(b))).or_insert((0, 0));
            e.0 += 1;
            e.1 += if a < b { 1 } else { -1 };
        }
    }
    let boundary = edges.values().filter(|e| e.0 == 1).count();
    let nonmanifold = edges.values().filter(|e| e.0 > 2).count();
    let flipped = edges.values().filter(|e| e.0 == 2 && e.1 != 0).count();
    if boundary + nonmanifold + flipped > 0 {
        bail!(
            "mesh is not watertight: {boundary} boundary edges (holes), {nonmanifold} non-manifold edges, \
             {flipped} edges with inconsistent triangle orientation; repair it (e.g. close holes, \
             make normals consistent) before importing"
        );
    }
    let vol: f64 = f.iter().map(|t| v[t[0] as usize].dot(v[t[1] as usize].cross(v[t[2] as usize])) / 6.0).sum();
    if vol.abs() < 1e-12 {
        bail!("mesh encloses no volume");
    }
    Ok(vol)
}

/// Scale factor to metres for `unit` given the longest side in file units.
fn unit_scale(unit: &str, extent: f64) -> Result<f64> {
    Ok(match unit {
        "m" => 1.0,
        "cm" => 0.01,
        "mm" => 0.001,
        "auto" if extent > 20.0 => 0.001,
        "auto" if extent > 3.0 => 0.01,
        "auto" => 1.0,
        // scale models (e.g. FurnitureBench's furniture): the largest extent becomes this many metres
        other if other.starts_with("size=") => match other[5..].parse::<f64>() {
            Ok(m) if m > 0.0 && extent > 0.0 => m / extent,
            _ => bail!("mesh unit {other:?}: size= needs a positive number of metres"),
        },
        other => bail!("unknown mesh unit {other:?}; use m, cm, mm, auto or size=<metres>"),
    })
}

/// Loads an OBJ or STL file as a watertight, z-up, metre-scaled mesh resting on `z = 0`.
/// `unit` as in the module docs; append `:yup` (e.g. `auto:yup`) for y-up files.
pub fn load(path: &Path, unit: &str) -> Result<(Vec<Vec3>, Vec<[u32; 3]>)> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let (v, f) = match ext.as_str() {
        "obj" => parse_obj(std::str::from_utf8(&bytes).context("OBJ file is not UTF-8 text")?)?,
        "stl" => parse_stl(&bytes)?,
        other => bail!("unsupported mesh format {other:?}: use .obj or .stl"),
    };
    let (unit, yup) = match unit.strip_suffix(":yup") {
        Some(u) => (u, true),
        None => (unit, false),
    };
    from_soup(v, f, unit, yup)
}

/// The checks and placement of [`load`] on an in-memory triangle soup.
pub fn from_soup(v: Vec<DVec3>, f: Vec<[u32; 3]>, unit: &str, yup: bool) -> Result<(Vec<Vec3>, Vec<[u32; 3]>)> {
    if v.is_empty() || f.is_empty() {
        bail!("mesh has no triangles");
    }
    if v.iter().any(|p| !p.is_finite()) {
        bail!("mesh has non-finite vertex coordinates");
    }
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in &v {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let extent = (hi - lo).max_element();
    let s = unit_scale(unit, extent)?;
    let size = extent * s;
    if !(0.05..=3.0).contains(&size) {
        bail!("object is {size:.3} m across after scaling to metres ({unit}); pass the right unit (m, cm, mm)");
    }
    let v: Vec<DVec3> = v.iter().map(|p| if yup { DVec3::new(p.x, -p.z, p.y) } else { *p } * s).collect();
    let (v, mut f) = weld(&v, &f, 1e-7 * size.max(1e-3) * 10.0);
    let vol = check_watertight(&v, &f)?;
    if vol < 0.0 {
        for t in f.iter_mut() {
            t.swap(1, 2);
        }
    }
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in &v {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let shift = DVec3::new(-0.5 * (lo.x + hi.x), -0.5 * (lo.y + hi.y), -lo.z);
    Ok((v.iter().map(|p| (*p + shift).as_vec3()).collect(), f))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube_obj(skip_last: bool, flip_one: bool) -> String {
        let mut s = String::new();
        for z in [0, 1] {
            for y in [0, 1] {
                for x in [0, 1] {
                    s += &format!("v {} {} {}\n", x * 400, y * 300, z * 200);
                }
            }
        }
        // outward-facing quads (1-based): -z, +z, -y, +y, -x, +x
        let mut faces = vec!["1 3 4 2", "5 6 8 7", "1 2 6 5", "3 7 8 4", "1 5 7 3", "2 4 8 6"];
        if skip_last {
            faces.pop();
        }
        if flip_one {
            faces[0] = "1 2 4 3";
        }
        for fc in faces {
            s += &format!("f {fc}\n");
        }
        s
    }

    #[test]
    fn watertight_cube_in_mm_imports() {
        let (v, f) = parse_obj(&cube_obj(false, false)).unwrap();
        let (v, f) = from_soup(v, f, "auto", false).unwrap();
        assert_eq!(f.len(), 12);
        let hi = v.iter().fold(Vec3::splat(-1e9), |a, b| a.max(*b));
        let lo = v.iter().fold(Vec3::splat(1e9), |a, b| a.min(*b));
        assert!((hi - lo - Vec3::new(0.4, 0.3, 0.2)).length() < 1e-5);
        assert!(lo.z.abs() < 1e-6 && (lo.x + 0.2).abs() < 1e-6);
    }

    #[test]
    fn open_or_inconsistent_meshes_are_rejected_with_a_reason() {
        let (v, f) = parse_obj(&cube_obj(true, false)).unwrap();
        let e = from_soup(v, f, "mm", false).unwrap_err().to_string();
        assert!(e.contains("not watertight") && e.contains("boundary"), "{e}");
        let (v, f) = parse_obj(&cube_obj(false, true)).unwrap();
        let e = from_soup(v, f, "mm", false).unwrap_err().to_string();
        assert!(e.contains("inconsistent"), "{e}");
        assert!(parse_obj("v 0 0\n").is_err());
        assert!(parse_obj("v 0 0 0\nf 1 2 3\n").is_err());
        let (v, f) = parse_obj(&cube_obj(false, false)).unwrap();
        assert!(from_soup(v, f, "m", false).unwrap_err().to_string().contains("across"));
    }

    #[test]
    fn binary_stl_roundtrip_welds_vertices() {
        let (v, f) = parse_obj(&cube_obj(false, false)).unwrap();
        let mut b = vec![0u8; 80];
        b.extend((f.len() as u32).to_le_bytes());
        for t in &f {
            b.extend([0u8; 12]);
            for &i in t {
                for c in v[i as usize].to_array() {
                    b.extend((c as f32).to_le_bytes());
                }
            }
            b.extend([0u8; 2]);
        }
        let (sv, sf) = parse_stl(&b).unwrap();
        assert_eq!(sv.len(), 36);
        let (wv, wf) = from_soup(sv, sf, "mm", false).unwrap();
        assert_eq!((wv.len(), wf.len()), (8, 12));
    }
}
