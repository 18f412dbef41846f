//! A picture of the cloud with the grasp pairs drawn as grippers, coloured by
//! pair score (red = low, green = high), seen from above and to the side of the
//! object (azimuth 35°, elevation 35°), framed to fit the cloud.
use std::path::Path;

use glam::Vec3;
use image::{Rgb, RgbImage};

use super::output::{gripper_boxes, score_colour};
use super::IoError;
use crate::geometry::gripper::GripperConfig;
use crate::pipeline::GraspResult;

const EDGES: [[usize; 2]; 12] = [[0, 1], [2, 3], [4, 5], [6, 7], [0, 2], [1, 3], [4, 6], [5, 7], [0, 4], [1, 5], [2, 6], [3, 7]];

fn line(img: &mut RgbImage, zbuf: &mut [f32], a: (f32, f32, f32), b: (f32, f32, f32), c: [u8; 3]) {
    let (w, h) = (img.width() as i32, img.height() as i32);
    let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as i32).clamp(1, 4000);
    for k in 0..=n {
        let t = k as f32 / n as f32;
        let (x, y, z) = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t, a.2 + (b.2 - a.2) * t);
        for (dx, dy) in [(0, 0), (1, 0), (0, 1)] {
            let (px, py) = (x as i32 + dx, y as i32 + dy);
            if px >= 0 && py >= 0 && px < w && py < h {
                let i = (py * w + px) as usize;
                if z <= zbuf[i] + 0.02 {
                    zbuf[i] = zbuf[i].min(z);
                    img.put_pixel(px as u32, py as u32, Rgb(c));
                }
            }
        }
    }
}

/// Render `cloud` and the pairs of `r` to a PNG of `width × height` pixels.
pub fn render_png(
    path: &Path,
    cloud: &[[f32; 3]],
    r: &GraspResult,
    gripper: &GripperConfig,
    width: u32,
    height: u32,
) -> Result<(), IoError> {
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for p in cloud {
        lo = lo.min(Vec3::from(*p));
        hi = hi.max(Vec3::from(*p));
    }
    let centre = 0.5 * (lo + hi);
    let radius = (0.5 * (hi - lo).length()).max(0.05) + gripper.depth;
    let (az, el) = (35f32.to_radians(), 35f32.to_radians());
    let dir = Vec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
    let fov = 40f32.to_radians();
    let eye = centre + dir * (radius / (0.5 * fov).tan());
    let view = glam::camera::rh::view::look_at_mat4(eye, centre, Vec3::Z);
    let f = 0.5 * height as f32 / (0.5 * fov).tan();
    let project = |p: Vec3| -> Option<(f32, f32, f32)> {
        let q = view.transform_point3(p);
        (q.z < -1e-3).then(|| (0.5 * width as f32 + f * q.x / -q.z, 0.5 * height as f32 - f * q.y / -q.z, -q.z))
    };
    let mut img = RgbImage::from_pixel(width, height, Rgb([250, 250, 250]));
    let mut zbuf = vec![f32::MAX; (width * height) as usize];
    let (zlo, zhi) = (lo.z, hi.z.max(lo.z + 1e-3));
    for p in cloud {
        if let Some((x, y, z)) = project(Vec3::from(*p)) {
            let shade = 60 + (120.0 * (p[2] - zlo) / (zhi - zlo)) as u8;
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let (px, py) = (x as i32 + dx, y as i32 + dy);
                if px >= 0 && py >= 0 && (px as u32) < width && (py as u32) < height {
                    let i = (py as u32 * width + px as u32) as usize;
                    if z < zbuf[i] {
                        zbuf[i] = z;
                        img.put_pixel(px as u32, py as u32, Rgb([shade, shade, shade + 20]));
                    }
                }
            }
        }
    }
    // worst pairs first so the best are drawn on top
    let mut pairs: Vec<_> = r.pairs.iter().collect();
    pairs.sort_by(|a, b| a.score.total_cmp(&b.score));
    for pair in pairs {
        let col = score_colour(pair.score);
        for g in [&pair.a, &pair.b] {
            for corners in gripper_boxes(gripper, g) {
                for e in EDGES {
                    if let (Some(a), Some(b)) = (project(corners[e[0]]), project(corners[e[1]])) {
                        line(&mut img, &mut zbuf, a, b, col);
                    }
                }
            }
        }
    }
    img.save(path).map_err(|e| IoError::format(path, format!("cannot write the PNG: {e}")))
}
