//! A PNG plot of a stage's loss CSV: one curve per loss column (raw values
//! faint, an exponential moving average bold), log-scale y, grid lines at
//! every power of ten (darker at 1). Colours in column order: blue, orange,
//! green, red, purple (the CSV header names the columns).

use std::path::Path;

use anyhow::{Context, Result};
use image::{Rgb, RgbImage};

const COLOURS: [[u8; 3]; 5] = [[31, 119, 180], [255, 127, 14], [44, 160, 44], [214, 39, 40], [148, 103, 189]];

fn line(img: &mut RgbImage, (x0, y0): (f32, f32), (x1, y1): (f32, f32), c: [u8; 3], alpha: f32) {
    let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).max(1);
    for i in 0..=n {
        let t = i as f32 / n as f32;
        let (x, y) = (x0 + t * (x1 - x0), y0 + t * (y1 - y0));
        if x >= 0.0 && y >= 0.0 && (x as u32) < img.width() && (y as u32) < img.height() {
            let p = img.get_pixel_mut(x as u32, y as u32);
            for k in 0..3 {
                p.0[k] = (p.0[k] as f32 * (1.0 - alpha) + c[k] as f32 * alpha) as u8;
            }
        }
    }
}

/// Plots every loss column of `csv` (all but `step`, `seconds`, `acc`) into `png`.
pub fn plot_csv(csv: &Path, png: &Path) -> Result<()> {
    let text = std::fs::read_to_string(csv).with_context(|| format!("reading {}", csv.display()))?;
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let rows: Vec<Vec<f32>> =
        lines.map(|l| l.split(',').map(|x| x.parse().unwrap_or(f32::NAN)).collect()).filter(|r: &Vec<f32>| r.len() == head.len()).collect();
    let cols: Vec<usize> = (1..head.len()).filter(|&i| !matches!(head[i], "seconds" | "acc")).collect();
    let (w, h) = (900u32, 450u32);
    let mut img = RgbImage::from_pixel(w, h, Rgb([255, 255, 255]));
    if rows.len() < 2 {
        img.save(png)?;
        return Ok(());
    }
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for r in &rows {
        for &c in &cols {
            if r[c] > 0.0 && r[c].is_finite() {
                lo = lo.min(r[c]);
                hi = hi.max(r[c]);
            }
        }
    }
    let (llo, lhi) = (lo.max(1e-6).log10().floor(), hi.max(1e-6).log10().ceil().max(lo.max(1e-6).log10().floor() + 1.0));
    let (mx, my) = (40.0f32, 20.0f32);
    let xs = |i: usize| mx + (w as f32 - 2.0 * mx) * i as f32 / (rows.len() - 1) as f32;
    let ys = |v: f32| my + (h as f32 - 2.0 * my) * (lhi - v.max(1e-6).log10()) / (lhi - llo);
    let mut d = llo;
    while d <= lhi {
        let y = ys(10f32.powf(d));
        line(&mut img, (mx, y), (w as f32 - mx, y), [0, 0, 0], if d == 0.0 { 0.5 } else { 0.15 });
        d += 1.0;
    }
    line(&mut img, (mx, my), (mx, h as f32 - my), [0, 0, 0], 0.8);
    for (k, &c) in cols.iter().enumerate() {
        let col = COLOURS[k % COLOURS.len()];
        let mut ema = rows[0][c];
        let mut prev_raw = (xs(0), ys(rows[0][c]));
        let mut prev = prev_raw;
        for (i, r) in rows.iter().enumerate().skip(1) {
            if !r[c].is_finite() {
                continue;
            }
            ema = 0.95 * ema + 0.05 * r[c];
            let raw = (xs(i), ys(r[c]));
            line(&mut img, prev_raw, raw, col, 0.12);
            let p = (xs(i), ys(ema));
            line(&mut img, prev, p, col, 1.0);
            prev_raw = raw;
            prev = p;
        }
    }
    img.save(png).with_context(|| format!("writing {}", png.display()))
}
