//! Point-cloud readers: PLY (ascii, binary little/big endian; float or double
//! x, y, z), NPY (`<f4` / `<f8`, shape `[N, 3]`, C or Fortran order), PCD
//! (PCL / Open3D: ascii and binary; `binary_compressed` is refused with what
//! to do) and XYZ text (whitespace- or comma-separated, first three columns,
//! `#` comments). [`check_units`] refuses clouds whose size says centimetres or
//! millimetres.
use std::path::Path;

use super::IoError;

/// The cloud formats [`read_cloud`] reads, by extension.
pub const CLOUD_EXTENSIONS: &str = ".ply, .npy, .pcd, or x y z text as .xyz / .txt / .csv / .pts";

/// Read a cloud, choosing the format by extension ([`CLOUD_EXTENSIONS`]); any
/// other extension is an error that lists them, before the file is read.
pub fn read_cloud(path: &Path) -> Result<Vec<[f32; 3]>, IoError> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let parse: fn(&[u8]) -> Result<Vec<[f32; 3]>, String> = match ext.as_str() {
        "ply" => parse_ply,
        "npy" => parse_npy,
        "pcd" => parse_pcd,
        "xyz" | "txt" | "csv" | "pts" => parse_xyz,
        e => {
            let what = if e.is_empty() { "no extension".to_string() } else { format!("extension '.{e}'") };
            return Err(IoError::format(path, format!("{what}: not a cloud format this reads; use {CLOUD_EXTENSIONS}")));
        }
    };
    let bytes = std::fs::read(path).map_err(|e| IoError::file(path, e))?;
    parse(&bytes).map_err(|r| IoError::format(path, r))
}

/// The largest side (m) of a metre-scale scene's bounding box this accepts;
/// the engine's scene cube is 1.6 m.
pub const MAX_SCENE_SIDE_M: f32 = 10.0;

/// Refuses a cloud whose bounding box is larger than [`MAX_SCENE_SIDE_M`] on a
/// side, naming the units its size suggests and how to rescale or skip the
/// check. The engine works in metres (SPEC §1) and a large object is 0.3–2 m
/// across, so a side up to 300 reads as centimetres (≤ 3 m) and a larger one as
/// millimetres.
pub fn check_units(pts: &[[f32; 3]]) -> Result<(), String> {
    check_units_with(pts, |f| format!("rescale it with --scale {f}, or pass --units-check off"))
}

/// [`check_units`] with the caller's way to rescale or skip the check
/// (`how(factor)`, e.g. the Python package's `points * 0.01` / `units_check=False`).
pub fn check_units_with(pts: &[[f32; 3]], how: impl Fn(&str) -> String) -> Result<(), String> {
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for p in pts.iter().filter(|p| p.iter().all(|c| c.is_finite())) {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let side = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f32, f32::max);
    if !(side > MAX_SCENE_SIDE_M) {
        return Ok(());
    }
    let (units, scale) = if side <= 300.0 { ("centimetres", "0.01") } else { ("millimetres", "0.001") };
    Err(format!(
        "the cloud is {side:.1} units across, more than the {MAX_SCENE_SIDE_M} m a scene can be: it looks like {units}, and the engine \
         works in metres; {} if the scene really is that large",
        how(scale)
    ))
}

/// Parse XYZ text.
pub fn parse_xyz(bytes: &[u8]) -> Result<Vec<[f32; 3]>, String> {
    let text = std::str::from_utf8(bytes).map_err(|_| "not UTF-8 text (expected x y z per line, or use .ply / .npy)".to_string())?;
    let mut out = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') || line.starts_with("//") {
            continue;
        }
        let vals: Vec<&str> = line.split(|c: char| c.is_whitespace() || c == ',').filter(|s| !s.is_empty()).collect();
        if vals.len() < 3 {
            return Err(format!("line {}: expected at least 3 numbers, got '{line}'", ln + 1));
        }
        let mut p = [0f32; 3];
        for a in 0..3 {
            p[a] = vals[a].parse().map_err(|_| format!("line {}: '{}' is not a number", ln + 1, vals[a]))?;
        }
        out.push(p);
    }
    Ok(out)
}

/// Parse NPY (version 1–3 headers).
pub fn parse_npy(b: &[u8]) -> Result<Vec<[f32; 3]>, String> {
    if b.len() < 10 || &b[..6] != b"\x93NUMPY" {
        return Err("not an NPY file (bad magic)".into());
    }
    let (hlen, start) = if b[6] == 1 {
        (u16::from_le_bytes([b[8], b[9]]) as usize, 10)
    } else {
        if b.len() < 12 {
            return Err("truncated NPY header".into());
        }
        (u32::from_le_bytes([b[8], b[9], b[10], b[11]]) as usize, 12)
    };
    let header = std::str::from_utf8(b.get(start..start + hlen).ok_or("truncated NPY header")?).map_err(|_| "bad NPY header")?;
    let field = |k: &str| -> Option<String> {
        let i = header.find(&format!("'{k}'"))? + k.len() + 2;
        let rest = header[i..].trim_start_matches([' ', ':']);
        Some(rest.to_string())
    };
    let descr = field("descr").ok_or("NPY header lacks descr")?;
    let dtype = descr.trim_start_matches('\'').split('\'').next().unwrap_or("").to_string();
    let fortran = field("fortran_order").is_some_and(|f| f.starts_with("True"));
    let shape_s = field("shape").ok_or("NPY header lacks shape")?;
    let inner = shape_s.trim_start_matches('(').split(')').next().unwrap_or("");
    let shape: Vec<usize> =
        inner.split(',').map(str::trim).filter(|s| !s.is_empty()).map(|s| s.parse().map_err(|_| "bad shape")).collect::<Result<_, _>>()?;
    // Exactly N × 3: an N × k array with k > 3 (XYZRGB, XYZ + normals, …) is
    // rejected rather than guessed at, so no column is silently dropped.
    if shape.len() != 2 || shape[1] != 3 {
        return Err(format!("NPY shape {shape:?}: expected [N, 3] points (x, y, z); pass cloud[:, :3] for an array with more columns"));
    }
    let (n, k) = (shape[0], shape[1]);
    let data = &b[start + hlen..];
    let (size, f): (usize, fn(&[u8]) -> f32) = match dtype.as_str() {
        "<f4" | "=f4" => (4, |x| f32::from_le_bytes([x[0], x[1], x[2], x[3]])),
        "<f8" | "=f8" => (8, |x| f64::from_le_bytes([x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7]]) as f32),
        ">f4" => (4, |x| f32::from_be_bytes([x[0], x[1], x[2], x[3]])),
        ">f8" => (8, |x| f64::from_be_bytes([x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7]]) as f32),
        d => return Err(format!("NPY dtype '{d}' is not supported; use float32 or float64")),
    };
    // checked: a header may claim any shape; the data must hold it before anything is allocated
    let need = n.checked_mul(k * size).ok_or_else(|| format!("NPY shape [{n}, {k}] is too large"))?;
    if data.len() < need {
        return Err(format!("NPY data truncated: {} bytes for shape [{n}, {k}] of {dtype} ({need} needed)", data.len()));
    }
    // C order: element (i, a) at i·3 + a; Fortran order (column-major): at a·N + i
    let at = |i: usize, a: usize| if fortran { a * n + i } else { i * k + a };
    Ok((0..n).map(|i| std::array::from_fn(|a| f(&data[at(i, a) * size..]))).collect())
}

/// Parse PCD (PCL's format, also Open3D's): `DATA ascii` or `binary`
/// (little-endian, interleaved), fields `x y z` of `TYPE F` (4 or 8 bytes) or
/// integers, any other fields skipped. Points whose x, y and z are all NaN
/// (PCL's "no return" in organised clouds) are dropped; `binary_compressed`
/// is refused with the conversion to use.
pub fn parse_pcd(b: &[u8]) -> Result<Vec<[f32; 3]>, String> {
    let mut fields: Vec<String> = Vec::new();
    let (mut sizes, mut types, mut counts): (Vec<usize>, Vec<char>, Vec<usize>) = (Vec::new(), Vec::new(), Vec::new());
    let (mut points, mut width, mut height): (Option<usize>, Option<usize>, usize) = (None, None, 1);
    let mut pos = 0;
    let data = loop {
        let nl = b[pos..].iter().position(|&c| c == b'\n').map(|i| pos + i + 1).ok_or("not a PCD file (no DATA line)")?;
        let line = std::str::from_utf8(&b[pos..nl]).map_err(|_| "PCD header is not text")?.trim();
        pos = nl;
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let t: Vec<&str> = line.split_whitespace().collect();
        let nums = |what: &str| -> Result<Vec<usize>, String> {
            t[1..].iter().map(|x| x.parse::<usize>().map_err(|_| format!("PCD {what}: '{x}' is not a count"))).collect()
        };
        match t[0] {
            "VERSION" | "VIEWPOINT" => {}
            "FIELDS" => fields = t[1..].iter().map(|s| s.to_string()).collect(),
            "SIZE" => sizes = nums("SIZE")?,
            "TYPE" => types = t[1..].iter().map(|s| s.chars().next().unwrap_or('?')).collect(),
            "COUNT" => counts = nums("COUNT")?,
            "WIDTH" => width = nums("WIDTH")?.first().copied(),
            "HEIGHT" => height = nums("HEIGHT")?.first().copied().unwrap_or(1),
            "POINTS" => points = nums("POINTS")?.first().copied(),
            "DATA" => break t.get(1).copied().unwrap_or("").to_string(),
            _ => return Err(format!("not a PCD header line: '{line}'")),
        }
    };
    if counts.is_empty() {
        counts = vec![1; fields.len()];
    }
    if fields.is_empty() || sizes.len() != fields.len() || types.len() != fields.len() || counts.len() != fields.len() {
        return Err(format!(
            "PCD header: FIELDS ({}), SIZE ({}), TYPE ({}) and COUNT ({}) must list the same number of fields",
            fields.len(),
            sizes.len(),
            types.len(),
            counts.len()
        ));
    }
    let n = match (points, width) {
        (Some(p), _) => p,
        (None, Some(w)) => w.checked_mul(height).ok_or("PCD WIDTH × HEIGHT is too large")?,
        _ => return Err("PCD header has neither POINTS nor WIDTH".into()),
    };
    let ty = |i: usize| -> Result<Ty, String> {
        Ok(match (types[i], sizes[i]) {
            ('F', 4) => Ty::F32,
            ('F', 8) => Ty::F64,
            ('I', 1) => Ty::I8,
            ('U', 1) => Ty::U8,
            ('I', 2) => Ty::I16,
            ('U', 2) => Ty::U16,
            ('I', 4) => Ty::I32,
            ('U', 4) => Ty::U32,
            (t, s) => return Err(format!("PCD field '{}': TYPE {t} SIZE {s} is not supported", fields[i])),
        })
    };
    let col = |k: &str| fields.iter().position(|f| f == k).ok_or(format!("PCD has no field '{k}' (FIELDS {})", fields.join(" ")));
    let (ix, iy, iz) = (col("x")?, col("y")?, col("z")?);
    if [ix, iy, iz].iter().any(|&k| counts[k] == 0) {
        return Err("PCD header: x, y and z need COUNT ≥ 1".into());
    }
    let body = &b[pos..];
    let keep = |p: [f32; 3]| !p.iter().all(|c| c.is_nan());
    // a header may claim any counts: every sum and product checked
    let checked_starts = |w: &[usize]| -> Result<(Vec<usize>, usize), String> {
        let mut starts = Vec::with_capacity(w.len());
        let mut o = 0usize;
        for &x in w {
            starts.push(o);
            o = o.checked_add(x).ok_or("PCD header: field sizes too large")?;
        }
        Ok((starts, o))
    };
    match data.as_str() {
        "ascii" => {
            // the value index of each field's first element in a line
            let (starts, width) = checked_starts(&counts)?;
            let text = std::str::from_utf8(body).map_err(|_| "PCD ascii body is not text")?;
            let mut out = Vec::with_capacity(n.min(text.len() / 6 + 1));
            let mut seen = 0;
            for (i, l) in text.lines().filter(|l| !l.trim().is_empty()).take(n).enumerate() {
                let v: Vec<&str> = l.split_whitespace().collect();
                if v.len() < width {
                    return Err(format!("point {i}: {} values for {width} in the header", v.len()));
                }
                let g = |k: usize| v[starts[k]].parse::<f32>().map_err(|_| format!("point {i}: '{}' is not a number", v[starts[k]]));
                // (starts[k] < width ≤ v.len(): the COUNTs before field k are part of width)
                let p = [g(ix)?, g(iy)?, g(iz)?];
                seen += 1;
                if keep(p) {
                    out.push(p);
                }
            }
            if seen < n {
                return Err(format!("PCD declares {n} points but has {seen}"));
            }
            Ok(out)
        }
        "binary" => {
            let tys: Vec<Ty> = (0..fields.len()).map(ty).collect::<Result<_, _>>()?;
            let bytes: Vec<usize> = (0..fields.len())
                .map(|i| sizes[i].checked_mul(counts[i]))
                .collect::<Option<_>>()
                .ok_or("PCD header: SIZE × COUNT too large")?;
            let (offs, stride) = checked_starts(&bytes)?;
            let need = n.checked_mul(stride).ok_or_else(|| format!("PCD declares {n} points of {stride} bytes: too large"))?;
            if body.len() < need {
                return Err(format!("PCD binary body truncated: {} bytes for {n} points of {stride}", body.len()));
            }
            Ok((0..n)
                .map(|i| {
                    let r = &body[i * stride..];
                    [ix, iy, iz].map(|k| tys[k].read(&r[offs[k]..], true) as f32)
                })
                .filter(|p| keep(*p))
                .collect())
        }
        "binary_compressed" => Err("binary_compressed PCD is not supported: save it as binary or ascii (Open3D: \
                                    write_point_cloud(..., compressed=False); PCL: pcl_convert_pcd_ascii_binary in.pcd out.pcd 1)"
            .into()),
        d => Err(format!("unknown PCD DATA '{d}' (ascii, binary)")),
    }
}

#[derive(Clone, Copy)]
enum Ty {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Ty {
    fn parse(s: &str) -> Option<Ty> {
        Some(match s {
            "char" | "int8" => Ty::I8,
            "uchar" | "uint8" => Ty::U8,
            "short" | "int16" => Ty::I16,
            "ushort" | "uint16" => Ty::U16,
            "int" | "int32" => Ty::I32,
            "uint" | "uint32" => Ty::U32,
            "float" | "float32" => Ty::F32,
            "double" | "float64" => Ty::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Ty::I8 | Ty::U8 => 1,
            Ty::I16 | Ty::U16 => 2,
            Ty::I32 | Ty::U32 | Ty::F32 => 4,
            Ty::F64 => 8,
        }
    }
    fn read(self, b: &[u8], le: bool) -> f64 {
        macro_rules! rd {
            ($t:ty, $n:expr) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&b[..$n]);
                (if le { <$t>::from_le_bytes(a) } else { <$t>::from_be_bytes(a) }) as f64
            }};
        }
        match self {
            Ty::I8 => b[0] as i8 as f64,
            Ty::U8 => b[0] as f64,
            Ty::I16 => rd!(i16, 2),
            Ty::U16 => rd!(u16, 2),
            Ty::I32 => rd!(i32, 4),
            Ty::U32 => rd!(u32, 4),
            Ty::F32 => rd!(f32, 4),
            Ty::F64 => rd!(f64, 8),
        }
    }
}

/// Parse PLY: the `vertex` element's `x`, `y`, `z`; other elements are skipped
/// when they come after the vertices (lists are allowed there).
pub fn parse_ply(b: &[u8]) -> Result<Vec<[f32; 3]>, String> {
    let end = b.windows(10).position(|w| w == b"end_header").ok_or("not a PLY file (no end_header)")?;
    let header = std::str::from_utf8(&b[..end]).map_err(|_| "PLY header is not text")?;
    let mut lines = header.lines();
    if lines.next().map(str::trim) != Some("ply") {
        return Err("not a PLY file (first line is not 'ply')".into());
    }
    let mut format = "";
    let mut n_vert = None;
    let mut props: Vec<(String, Ty)> = Vec::new();
    let mut in_vertex = false;
    let mut before_vertex = false;
    for l in lines {
        let t: Vec<&str> = l.split_whitespace().collect();
        match t.as_slice() {
            ["format", f, ..] => format = f,
            ["element", name, count] => {
                in_vertex = *name == "vertex";
                if in_vertex {
                    n_vert = Some(count.parse::<usize>().map_err(|_| "bad vertex count")?);
                } else if n_vert.is_none() {
                    before_vertex = true;
                }
            }
            ["property", "list", ..] if in_vertex => return Err("list properties on vertices are not supported".into()),
            ["property", ty, name] if in_vertex => props.push((name.to_string(), Ty::parse(ty).ok_or(format!("unknown PLY type '{ty}'"))?)),
            _ => {}
        }
    }
    if before_vertex {
        return Err("PLY elements before 'vertex' are not supported".into());
    }
    let n = n_vert.ok_or("PLY has no vertex element")?;
    let pos = |k: &str| props.iter().position(|(p, _)| p == k).ok_or(format!("PLY vertices lack property '{k}'"));
    let (ix, iy, iz) = (pos("x")?, pos("y")?, pos("z")?);
    let mut body = &b[end + 10..];
    if body.first() == Some(&b'\r') {
        body = &body[1..];
    }
    if body.first() == Some(&b'\n') {
        body = &body[1..];
    }
    match format {
        "ascii" => {
            let text = std::str::from_utf8(body).map_err(|_| "PLY ascii body is not text")?;
            // the header's count is a claim: reserve no more than the text can hold
            // (a vertex line is at least "0 0 0\n")
            let mut out = Vec::with_capacity(n.min(text.len() / 6 + 1));
            for (i, l) in text.lines().filter(|l| !l.trim().is_empty()).take(n).enumerate() {
                let v: Vec<&str> = l.split_whitespace().collect();
                if v.len() < props.len() {
                    return Err(format!("vertex {i}: {} values for {} properties", v.len(), props.len()));
                }
                let g = |k: usize| v[k].parse::<f32>().map_err(|_| format!("vertex {i}: '{}' is not a number", v[k]));
                out.push([g(ix)?, g(iy)?, g(iz)?]);
            }
            if out.len() < n {
                return Err(format!("PLY declares {n} vertices but has {}", out.len()));
            }
            Ok(out)
        }
        "binary_little_endian" | "binary_big_endian" => {
            let le = format == "binary_little_endian";
            let offs: Vec<usize> = props
                .iter()
                .scan(0, |o, (_, t)| {
                    let r = *o;
                    *o += t.size();
                    Some(r)
                })
                .collect();
            let stride: usize = props.iter().map(|(_, t)| t.size()).sum();
            let need = n.checked_mul(stride).ok_or_else(|| format!("PLY declares {n} vertices of {stride} bytes: too large"))?;
            if body.len() < need {
                return Err(format!("PLY binary body truncated: {} bytes for {n} vertices of {stride}", body.len()));
            }
            Ok((0..n)
                .map(|i| {
                    let r = &body[i * stride..];
                    [ix, iy, iz].map(|k| props[k].1.read(&r[offs[k]..], le) as f32)
                })
                .collect())
        }
        f => Err(format!("unknown PLY format '{f}'")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ply_ascii_binary_and_xyz_npy_agree() {
        let pts = [[1.0f32, 2.0, 3.0], [-0.5, 0.25, 4.0]];
        let ascii = b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nend_header\n1 2 3 255\n-0.5 0.25 4 0\n";
        assert_eq!(parse_ply(ascii).unwrap(), pts);
        let mut bin = b"ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty double x\nproperty double y\nproperty double z\nend_header\n".to_vec();
        for p in pts {
            for c in p {
                bin.extend((c as f64).to_le_bytes());
            }
        }
        assert_eq!(parse_ply(&bin).unwrap(), pts);
        assert_eq!(parse_xyz(b"# c\n1 2 3\n-0.5,0.25,4\n").unwrap(), pts);
        let header = "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }";
        let mut npy = b"\x93NUMPY\x01\x00".to_vec();
        let pad = 64 - (10 + header.len() + 1) % 64;
        let h = format!("{header}{}\n", " ".repeat(pad));
        npy.extend((h.len() as u16).to_le_bytes());
        npy.extend(h.as_bytes());
        for p in pts {
            for c in p {
                npy.extend(c.to_le_bytes());
            }
        }
        assert_eq!(parse_npy(&npy).unwrap(), pts);
        // the same points saved column-major (np.asfortranarray), float64
        let header = "{'descr': '<f8', 'fortran_order': True, 'shape': (2, 3), }";
        let mut f = npy_header(header);
        for a in 0..3 {
            for p in pts {
                f.extend((p[a] as f64).to_le_bytes());
            }
        }
        assert_eq!(parse_npy(&f).unwrap(), pts, "Fortran order is read column-major");
    }

    /// A PCD file of `pts` with a 2-element normal field before x (COUNT 2) and an rgb after.
    fn pcd(pts: &[[f32; 3]], data: &str) -> Vec<u8> {
        let mut b = format!(
            "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS n x y z rgb\nSIZE 4 4 4 8 4\nTYPE F F F F U\nCOUNT 2 1 1 1 1\n\
             WIDTH {}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {}\nDATA {data}\n",
            pts.len(),
            pts.len()
        )
        .into_bytes();
        for p in pts {
            if data == "ascii" {
                b.extend(format!("0.5 -0.5 {} {} {} 4278190335\n", p[0], p[1], p[2]).bytes());
            } else {
                b.extend(0.5f32.to_le_bytes());
                b.extend((-0.5f32).to_le_bytes());
                b.extend(p[0].to_le_bytes());
                b.extend(p[1].to_le_bytes());
                b.extend((p[2] as f64).to_le_bytes());
                b.extend(7u32.to_le_bytes());
            }
        }
        b
    }

    #[test]
    fn pcd_ascii_and_binary_read_the_points_and_drop_no_return_rows() {
        let pts = [[1.0f32, 2.0, 3.0], [-0.5, 0.25, 4.0], [f32::NAN, f32::NAN, f32::NAN]];
        for data in ["ascii", "binary"] {
            let got = parse_pcd(&pcd(&pts, data)).unwrap_or_else(|e| panic!("{data}: {e}"));
            assert_eq!(got, pts[..2], "{data}: the all-NaN row (no return) is dropped, the others read exactly");
        }
        let c = String::from_utf8_lossy(&pcd(&pts, "ascii")).replace("DATA ascii", "DATA binary_compressed");
        assert!(parse_pcd(c.as_bytes()).unwrap_err().contains("compressed=False"), "what to do instead");
        let short = String::from_utf8_lossy(&pcd(&pts, "ascii")).replace("POINTS 3", "POINTS 5");
        assert!(parse_pcd(short.as_bytes()).unwrap_err().contains("declares 5"));
        let noz = String::from_utf8_lossy(&pcd(&pts, "ascii")).replace("FIELDS n x y z rgb", "FIELDS n x y w rgb");
        assert!(parse_pcd(noz.as_bytes()).unwrap_err().contains("no field 'z'"));
        assert!(parse_pcd(b"1 2 3\n").unwrap_err().contains("not a PCD header line"));
        let mut cut = pcd(&pts, "binary");
        cut.truncate(cut.len() - 5);
        assert!(parse_pcd(&cut).unwrap_err().contains("truncated"));
    }

    #[test]
    fn units_are_checked_by_the_size_of_the_cloud() {
        let box_of = |side: f32| [[0.0, 0.0, 0.0], [side, 0.3 * side, 0.5 * side], [f32::NAN, 0.0, 0.0]];
        assert!(check_units(&box_of(1.2)).is_ok(), "a 1.2 m object");
        assert!(check_units(&box_of(9.5)).is_ok());
        let cm = check_units(&box_of(41.0)).unwrap_err();
        assert!(cm.contains("centimetres") && cm.contains("--scale 0.01") && cm.contains("--units-check off"), "{cm}");
        let mm = check_units(&box_of(1200.0)).unwrap_err();
        assert!(mm.contains("millimetres") && mm.contains("--scale 0.001"), "{mm}");
        assert!(check_units(&[]).is_ok());
    }

    #[test]
    fn an_unknown_extension_is_refused_with_the_formats() {
        let e = read_cloud(Path::new("/nonexistent/scene.obj")).unwrap_err().to_string();
        assert!(e.contains(".obj") && e.contains(".pcd") && e.contains(".ply"), "{e}");
    }

    fn npy_header(header: &str) -> Vec<u8> {
        let mut npy = b"\x93NUMPY\x01\x00".to_vec();
        let pad = 64 - (10 + header.len() + 1) % 64;
        let h = format!("{header}{}\n", " ".repeat(pad));
        npy.extend((h.len() as u16).to_le_bytes());
        npy.extend(h.as_bytes());
        npy
    }

    #[test]
    fn npy_shapes_that_are_not_n_by_3_or_that_the_data_cannot_hold_are_errors() {
        let mut four = npy_header("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 4), }");
        four.extend([0u8; 32]);
        assert!(parse_npy(&four).unwrap_err().contains("cloud[:, :3]"), "an N × 4 array is rejected, not cut");
        // a header that claims 10¹² points over 36 bytes of data: an error, no allocation
        let mut huge = npy_header("{'descr': '<f4', 'fortran_order': False, 'shape': (1000000000000, 3), }");
        huge.extend([0u8; 36]);
        assert!(parse_npy(&huge).unwrap_err().contains("truncated"));
        // a shape whose byte count overflows usize
        let over = npy_header("{'descr': '<f8', 'fortran_order': False, 'shape': (4611686018427387904, 3), }");
        assert!(parse_npy(&over).unwrap_err().contains("too large"));
    }

    #[test]
    fn malformed_clouds_are_errors_not_panics() {
        assert!(parse_ply(
            b"ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n"
        )
        .unwrap_err()
        .contains("declares 5"));
        assert!(parse_ply(b"hello").is_err());
        assert!(parse_xyz(b"1 2\n").unwrap_err().contains("line 1"));
        assert!(parse_npy(b"\x93NUMPY\x01\x00\x10\x00{'descr': '<i4'").is_err());
        // vertex counts no body can hold: errors, without reserving or indexing past the data
        let ascii = b"ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n";
        assert!(parse_ply(ascii).unwrap_err().contains("declares 1000000000000"));
        let bin = b"ply\nformat binary_little_endian 1.0\nelement vertex 2305843009213693952\nproperty double x\nproperty double y\nproperty double z\nend_header\n\0\0\0\0";
        assert!(parse_ply(bin).unwrap_err().contains("too large"), "a count whose byte size overflows");
    }
}
