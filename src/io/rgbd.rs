//! RGB-D input: a 16-bit depth PNG, a mask PNG (non-zero = object) and a camera
//! JSON with intrinsics, depth scale and the camera-to-world extrinsics, back-
//! projected to a world-frame cloud (the pipeline needs +z up).
//!
//! Camera JSON, any of these forms (the dataset generator writes the first):
//! - `fx`, `fy`, `cx`, `cy` (or RealSense's `ppx`, `ppy`), `width`, `height`;
//! - Open3D `PinholeCameraIntrinsic`: `width`, `height`, `intrinsic_matrix`
//!   (9 numbers, column-major as Open3D writes it);
//! - `K`: 3×3 row-major.
//! plus `depth_unit_m` or `depth_scale` (metres per depth unit, default 0.001)
//! and `cam_to_world` / `camera_to_world` (4×4 row-major, nested or flat), or
//! `world_to_cam` (inverted). Camera axes are OpenCV's (x right, y down, z forward).
use std::path::Path;

use glam::{Mat4, Vec3, Vec4};
use serde_json::Value;

use super::IoError;

/// Intrinsics, depth scale and extrinsics from a camera JSON.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Image width (if the JSON gives it).
    pub width: Option<u32>,
    /// Image height (if the JSON gives it).
    pub height: Option<u32>,
    /// Focal lengths and principal point (pixels).
    pub fx: f32,
    /// Focal length y.
    pub fy: f32,
    /// Principal point x.
    pub cx: f32,
    /// Principal point y.
    pub cy: f32,
    /// Metres per depth unit.
    pub depth_scale: f32,
    /// Camera-to-world transform.
    pub cam_to_world: Mat4,
}

fn num(v: &Value) -> Option<f32> {
    v.as_f64().map(|x| x as f32)
}

fn flat(v: &Value) -> Option<Vec<f32>> {
    let a = v.as_array()?;
    let mut out = Vec::new();
    for e in a {
        match e {
            Value::Array(_) => out.extend(flat(e)?),
            _ => out.push(num(e)?),
        }
    }
    Some(out)
}

/// Parse a camera JSON (see the module docs for the accepted forms).
pub fn parse_camera(text: &str) -> Result<Camera, String> {
    let v: Value = serde_json::from_str(text).map_err(|e| format!("not valid JSON: {e}"))?;
    let g = |k: &str| v.get(k).and_then(num);
    let dims = |k: &str| v.get(k).and_then(|x| x.as_u64()).map(|x| x as u32);
    let (fx, fy, cx, cy) = if let (Some(fx), Some(fy)) = (g("fx"), g("fy")) {
        let cx = g("cx").or(g("ppx")).ok_or("camera JSON has fx, fy but no cx/ppx")?;
        let cy = g("cy").or(g("ppy")).ok_or("camera JSON has fx, fy but no cy/ppy")?;
        (fx, fy, cx, cy)
    } else if let Some(m) = v.get("intrinsic_matrix").and_then(flat) {
        if m.len() != 9 {
            return Err(format!("intrinsic_matrix has {} numbers, expected 9", m.len()));
        }
        (m[0], m[4], m[6], m[7])
    } else if let Some(k) = v.get("K").and_then(flat) {
        if k.len() != 9 {
            return Err(format!("K has {} numbers, expected 9", k.len()));
        }
        (k[0], k[4], k[2], k[5])
    } else {
        return Err("camera JSON has no intrinsics (fx/fy/cx/cy, intrinsic_matrix or K)".into());
    };
    let depth_scale = g("depth_unit_m").or(g("depth_scale")).unwrap_or(0.001);
    let m4 = |k: &str| -> Option<Result<Mat4, String>> {
        let m = flat(v.get(k)?)?;
        Some(if m.len() == 16 {
            Ok(Mat4::from_cols_slice(&m).transpose())
        } else {
            Err(format!("{k} has {} numbers, expected 16", m.len()))
        })
    };
    let cam_to_world = if let Some(m) = m4("cam_to_world").or_else(|| m4("camera_to_world")) {
        m?
    } else if let Some(m) = m4("world_to_cam") {
        m?.inverse()
    } else {
        return Err(
            "camera JSON needs cam_to_world (4×4 row-major): the pipeline needs points in a gravity-aligned (+z up) world frame".into()
        );
    };
    Camera::new(fx, fy, cx, cy, depth_scale, cam_to_world, dims("width"), dims("height"))
}

/// Largest image side accepted (pixels) when the camera JSON gives the size.
pub const MAX_SIDE: u32 = 16_384;
/// Largest image side accepted when the camera JSON does not give the size.
pub const MAX_SIDE_UNKNOWN: u32 = 4096;

/// Decode an image whose size the camera says (or at most
/// [`MAX_SIDE_UNKNOWN`]²): the decoder refuses larger headers before it
/// allocates, and allocates at most 8 bytes a pixel (16-bit RGBA).
fn open_image(path: &Path, size: (Option<u32>, Option<u32>), what: &str) -> Result<image::DynamicImage, IoError> {
    let (w, h) = (size.0.unwrap_or(MAX_SIDE_UNKNOWN), size.1.unwrap_or(MAX_SIDE_UNKNOWN));
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(w);
    limits.max_image_height = Some(h);
    limits.max_alloc = Some(8 * w as u64 * h as u64 + (1 << 20));
    let mut r = image::ImageReader::open(path).map_err(|e| IoError::file(path, e))?;
    r.limits(limits);
    let r = r.with_guessed_format().map_err(|e| IoError::file(path, e))?;
    r.decode().map_err(|e| match e {
        image::ImageError::Limits(_) if size.0.is_some() => {
            IoError::format(path, format!("the {what} is larger than {w}×{h}, the size it must have: intrinsics do not match"))
        }
        image::ImageError::Limits(_) => IoError::format(
            path,
            format!("the {what} is larger than {w}×{h}: give width/height in the camera JSON to read larger images (up to {MAX_SIDE})"),
        ),
        e => IoError::format(path, format!("cannot read the {what}: {e}")),
    })
}

/// A colour type in words a user knows ("an 8-bit grayscale image").
pub fn describe_color(c: image::ColorType) -> String {
    use image::ColorType as C;
    let (bits, kind) = match c {
        C::L8 => ("8-bit", "grayscale"),
        C::La8 => ("8-bit", "grayscale + alpha"),
        C::Rgb8 => ("8-bit", "RGB colour"),
        C::Rgba8 => ("8-bit", "RGBA colour"),
        C::L16 => ("16-bit", "grayscale"),
        C::La16 => ("16-bit", "grayscale + alpha"),
        C::Rgb16 => ("16-bit", "RGB colour"),
        C::Rgba16 => ("16-bit", "RGBA colour"),
        C::Rgb32F => ("32-bit float", "RGB"),
        C::Rgba32F => ("32-bit float", "RGBA"),
        _ => return "an image of an unusual pixel type".into(),
    };
    let article = if bits.starts_with('8') { "an" } else { "a" };
    format!("{article} {bits} {kind} image")
}

fn read_gray16(path: &Path, size: (Option<u32>, Option<u32>)) -> Result<(u32, u32, Vec<u16>), IoError> {
    let img = open_image(path, size, "mask")?;
    Ok((img.width(), img.height(), img.into_luma16().into_raw()))
}

/// World-frame cloud of the masked pixels with a valid depth.
pub fn cloud_from_rgbd(depth: &Path, mask: Option<&Path>, camera: &Path) -> Result<Vec<[f32; 3]>, IoError> {
    let text = std::fs::read_to_string(camera).map_err(|e| IoError::file(camera, e))?;
    let cam = parse_camera(&text).map_err(|r| IoError::format(camera, r))?;
    let dimg = open_image(depth, (cam.width, cam.height), "depth image")?;
    if !matches!(dimg, image::DynamicImage::ImageLuma16(_)) {
        return Err(IoError::format(
            depth,
            format!(
                "depth must be a 16-bit grayscale PNG (depth units per pixel, scaled by the camera's depth_scale); this is {}. \
                 An 8-bit depth image has lost its range: save the sensor's 16-bit depth",
                describe_color(dimg.color())
            ),
        ));
    }
    let (w, h) = (dimg.width(), dimg.height());
    let d = dimg.into_luma16().into_raw();
    if let (Some(cw), Some(ch)) = (cam.width, cam.height) {
        if (cw, ch) != (w, h) {
            return Err(IoError::format(camera, format!("camera is {cw}×{ch} but the depth image is {w}×{h}: intrinsics do not match")));
        }
    }
    let m = match mask {
        Some(mp) => {
            let (mw, mh, mv) = read_gray16(mp, (Some(w), Some(h)))?;
            if (mw, mh) != (w, h) {
                return Err(IoError::format(mp, format!("mask is {mw}×{mh} but the depth image is {w}×{h}")));
            }
            Some(mv)
        }
        None => None,
    };
    let depth_units: Vec<f32> = d.iter().map(|&x| x as f32).collect();
    let mask: Option<Vec<bool>> = m.map(|m| m.iter().map(|&x| x != 0).collect());
    cloud_from_depth(&depth_units, mask.as_deref(), w as usize, h as usize, &cam).map_err(|r| IoError::format(depth, r))
}

impl Camera {
    /// A camera from its parts (pixels, metres per depth unit, camera → world,
    /// image size if known), checked: the one place a camera JSON's and an
    /// in-memory camera's values are validated.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        fx: f32,
        fy: f32,
        cx: f32,
        cy: f32,
        depth_scale: f32,
        cam_to_world: Mat4,
        width: Option<u32>,
        height: Option<u32>,
    ) -> Result<Self, String> {
        if !(fx > 0.0 && fy > 0.0 && fx.is_finite() && fy.is_finite()) || !cx.is_finite() || !cy.is_finite() {
            return Err(format!("invalid intrinsics fx {fx}, fy {fy}, cx {cx}, cy {cy}"));
        }
        if !(depth_scale > 0.0 && depth_scale.is_finite()) {
            return Err(format!("depth scale {depth_scale} must be > 0 (metres per depth unit)"));
        }
        if !cam_to_world.is_finite() || (cam_to_world.row(3) - Vec4::W).length() > 1e-5 {
            return Err("cam_to_world is not a rigid transform (last row must be 0 0 0 1)".into());
        }
        for (k, d) in [("width", width), ("height", height)] {
            if d.is_some_and(|d| d == 0 || d > MAX_SIDE) {
                return Err(format!("camera {k} {} must be in 1..={MAX_SIDE} pixels", d.unwrap_or(0)));
            }
        }
        Ok(Self { width, height, fx, fy, cx, cy, depth_scale, cam_to_world })
    }
}

/// World-frame cloud of the masked pixels with a valid depth, from images in
/// memory: `depth` row-major `h × w` in depth units (× `depth_scale` → metres;
/// 0 or not finite = no reading), `mask` `h × w` (false = not the object).
/// Sizes must agree with each other and with the camera's, when it gives one.
pub fn cloud_from_depth(depth: &[f32], mask: Option<&[bool]>, w: usize, h: usize, cam: &Camera) -> Result<Vec<[f32; 3]>, String> {
    if depth.len() != w * h || w == 0 || h == 0 {
        return Err(format!("depth has {} values, not {w}×{h}", depth.len()));
    }
    if let (Some(cw), Some(ch)) = (cam.width, cam.height) {
        if (cw as usize, ch as usize) != (w, h) {
            return Err(format!("camera is {cw}×{ch} but the depth image is {w}×{h}: intrinsics do not match"));
        }
    }
    if let Some(m) = mask {
        if m.len() != w * h {
            return Err(format!("mask has {} values but the depth image is {w}×{h}", m.len()));
        }
    }
    let mut out = Vec::new();
    for v in 0..h {
        for u in 0..w {
            let i = v * w + u;
            if !(depth[i] > 0.0 && depth[i].is_finite()) || mask.is_some_and(|m| !m[i]) {
                continue;
            }
            let z = depth[i] * cam.depth_scale;
            let pc = Vec3::new((u as f32 + 0.5 - cam.cx) / cam.fx * z, (v as f32 + 0.5 - cam.cy) / cam.fy * z, z);
            out.push(cam.cam_to_world.transform_point3(pc).to_array());
        }
    }
    if out.is_empty() {
        return Err("no pixel has both a non-zero depth and a non-zero mask".into());
    }
    Ok(out)
}
