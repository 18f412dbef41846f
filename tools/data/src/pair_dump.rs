//! Labelled candidate pairs, the pair ranker's training data: written by
//! `partialbigrasp-eval ceiling --dump FILE`, read by `partialbigrasp-train
//! ranker`. The record layout lives here only.
//!
//! `FILE` holds [`FLOATS`] little-endian f32 per pair, views one after the
//! other; `FILE.jsonl` holds one [`Header`] line per view, in the same order,
//! naming how many pairs it has and how many floats each takes (dumps made
//! before the cloud counts have [`FLOATS_OLD`]).

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// Floats per pair: pose A (R row-major 9, t 3), pose B (12), widths (2),
/// graspabilities (2), the physics score, FC, FC ∧ collision-free (0/1),
/// candidate indices (2), then the observed points inside grasp A's body and
/// between its fingers, the same for B.
pub const FLOATS: usize = 37;
/// Floats per pair of dumps made before the cloud counts (no cloud counts).
pub const FLOATS_OLD: usize = 33;

/// One grasp of a dumped pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DumpGrasp {
    /// Rotation, row-major (columns: baseline, approach, their cross product).
    pub rot: [[f32; 3]; 3],
    /// Translation (world, m): the palm centre.
    pub t: [f32; 3],
    /// Opening width (m).
    pub width: f32,
    /// Graspability p_g.
    pub graspability: f32,
    /// Index among the view's candidates.
    pub candidate: u32,
    /// Observed points inside the gripper's body and between its fingers
    /// (`cloud_hits`); `None` in dumps made before the counts.
    pub cloud: Option<[u32; 2]>,
}

/// One dumped pair with its labels on the true object.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DumpPair {
    /// First grasp.
    pub a: DumpGrasp,
    /// Second grasp.
    pub b: DumpGrasp,
    /// The physics pair score (the ranker's input).
    pub score: f32,
    /// Force-closed on the true object (DG16M's test).
    pub fc: bool,
    /// Force-closed with neither gripper colliding.
    pub fc_free: bool,
}

/// One view's header line in `FILE.jsonl`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Header {
    /// Object id.
    pub object: String,
    /// Object category.
    pub category: String,
    /// View index.
    pub view: usize,
    /// Pairs of this view in `FILE`.
    pub pairs: usize,
    /// Floats per pair ([`FLOATS`], or [`FLOATS_OLD`] in older dumps).
    #[serde(default = "old_floats")]
    pub floats: usize,
    /// The engine's centre-of-mass estimate (x, y; world), the ranker's input.
    pub com: Option<[f32; 2]>,
    /// Whether that estimate was the fallback.
    #[serde(default)]
    pub com_fallback: Option<bool>,
    /// The object's true centre of mass (world).
    pub true_com: [f32; 3],
}

fn old_floats() -> usize {
    FLOATS_OLD
}

/// One view of a dump: its header and its pairs.
#[derive(Clone, Debug)]
pub struct DumpView {
    /// The header line.
    pub header: Header,
    /// The pairs, in the engine's order.
    pub pairs: Vec<DumpPair>,
}

/// What is wrong with a dump.
#[derive(Debug, thiserror::Error)]
pub enum DumpError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A header line is not a header.
    #[error("{path} line {line}: {msg} (a header line of `partialbigrasp-eval ceiling --dump`)")]
    Header {
        /// The `.jsonl` file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// The parse error.
        msg: String,
    },
    /// Header lines and the float file disagree.
    #[error("{path}: {msg}")]
    Layout {
        /// The dump.
        path: PathBuf,
        /// What disagrees.
        msg: String,
    },
}

/// The header file of the dump `path`: `path` + `.jsonl`.
pub fn header_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".jsonl");
    PathBuf::from(s)
}

impl DumpGrasp {
    fn push(&self, rec: &mut Vec<f32>) {
        for row in &self.rot {
            rec.extend_from_slice(row);
        }
        rec.extend_from_slice(&self.t);
    }
    fn pose(r: &[f32]) -> ([[f32; 3]; 3], [f32; 3]) {
        ([[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]], [r[9], r[10], r[11]])
    }
    /// Baseline (closing axis; rotation column 0).
    pub fn baseline(&self) -> [f32; 3] {
        [self.rot[0][0], self.rot[1][0], self.rot[2][0]]
    }
    /// Approach (rotation column 1).
    pub fn approach(&self) -> [f32; 3] {
        [self.rot[0][1], self.rot[1][1], self.rot[2][1]]
    }
}

impl DumpPair {
    /// The [`FLOATS`] floats of this pair (cloud counts 0 when unknown).
    pub fn to_floats(&self) -> Vec<f32> {
        let mut rec = Vec::with_capacity(FLOATS);
        self.a.push(&mut rec);
        self.b.push(&mut rec);
        rec.extend([self.a.width, self.b.width, self.a.graspability, self.b.graspability, self.score]);
        rec.extend([self.fc as u8 as f32, self.fc_free as u8 as f32, self.a.candidate as f32, self.b.candidate as f32]);
        for g in [&self.a, &self.b] {
            rec.extend(g.cloud.unwrap_or([0, 0]).map(|c| c as f32));
        }
        debug_assert_eq!(rec.len(), FLOATS);
        rec
    }

    /// From one record of [`FLOATS`] or [`FLOATS_OLD`] floats.
    pub fn from_floats(r: &[f32]) -> Self {
        let cloud = |o: usize| (r.len() >= FLOATS).then(|| [r[o] as u32, r[o + 1] as u32]);
        let grasp = |e: usize| {
            let (rot, t) = DumpGrasp::pose(&r[12 * e..12 * e + 12]);
            DumpGrasp { rot, t, width: r[24 + e], graspability: r[26 + e], candidate: r[31 + e] as u32, cloud: cloud(33 + 2 * e) }
        };
        DumpPair { a: grasp(0), b: grasp(1), score: r[28], fc: r[29] > 0.5, fc_free: r[30] > 0.5 }
    }
}

/// Append one view (its header, with `pairs` and `floats` set here) to the dump `path`.
pub fn append(path: &Path, header: &Header, pairs: &[DumpPair]) -> std::io::Result<()> {
    let mut buf: Vec<u8> = Vec::with_capacity(pairs.len() * FLOATS * 4);
    for p in pairs {
        buf.extend(p.to_floats().iter().flat_map(|x| x.to_le_bytes()));
    }
    std::fs::OpenOptions::new().create(true).append(true).open(path)?.write_all(&buf)?;
    let head = Header { pairs: pairs.len(), floats: FLOATS, ..header.clone() };
    let mut f = std::fs::OpenOptions::new().create(true).append(true).open(header_path(path))?;
    writeln!(f, "{}", serde_json::to_string(&head).expect("a header serialises"))
}

/// Every view of the dump `path` (`path` and `path.jsonl`), checked: one
/// float count for all views, and exactly the pairs the headers name.
pub fn read(path: &Path) -> Result<Vec<DumpView>, DumpError> {
    let hp = header_path(path);
    let text = std::fs::read_to_string(&hp).map_err(|source| DumpError::Io { path: hp.clone(), source })?;
    let mut heads = Vec::new();
    for (i, l) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let h: Header = serde_json::from_str(l).map_err(|e| DumpError::Header { path: hp.clone(), line: i + 1, msg: e.to_string() })?;
        heads.push(h);
    }
    let layout = |msg: String| DumpError::Layout { path: path.to_path_buf(), msg };
    let mut widths: Vec<usize> = heads.iter().map(|h| h.floats).collect();
    widths.dedup();
    let width = match widths[..] {
        [] => return Err(layout("no header lines: an empty dump".into())),
        [w] if w == FLOATS || w == FLOATS_OLD => w,
        [w] => return Err(layout(format!("the headers name {w} floats per pair; this reader knows {FLOATS} and {FLOATS_OLD}"))),
        _ => return Err(layout(format!("the headers name several float counts per pair ({widths:?}); one dump has one"))),
    };
    let bytes = std::fs::read(path).map_err(|source| DumpError::Io { path: path.to_path_buf(), source })?;
    let n: usize = heads.iter().map(|h| h.pairs).sum();
    if bytes.len() != n * width * 4 {
        return Err(layout(format!(
            "the headers name {n} pairs of {width} floats ({} bytes); the file has {} bytes",
            n * width * 4,
            bytes.len()
        )));
    }
    let floats: Vec<f32> = bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    let mut off = 0;
    Ok(heads
        .into_iter()
        .map(|header| {
            let pairs = (0..header.pairs).map(|k| DumpPair::from_floats(&floats[(off + k) * width..(off + k + 1) * width])).collect();
            off += header.pairs;
            DumpView { header, pairs }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair(k: u32) -> DumpPair {
        let g = |s: f32, c: u32| DumpGrasp {
            rot: [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]],
            t: [s, 2.0 * s, 3.0 * s],
            width: 0.05 + s,
            graspability: 0.7,
            candidate: c,
            cloud: Some([c % 3, c % 2]),
        };
        DumpPair { a: g(0.1 * k as f32, k), b: g(0.2, k + 1), score: 0.25 * k as f32, fc: k % 2 == 0, fc_free: k % 4 == 0 }
    }

    fn header(view: usize) -> Header {
        Header {
            object: format!("obj{view}"),
            category: "box".into(),
            view,
            pairs: 0,
            floats: 0,
            com: Some([0.1, -0.2]),
            com_fallback: Some(false),
            true_com: [0.0, 0.0, 0.3],
        }
    }

    #[test]
    fn a_written_dump_reads_back_view_by_view() {
        let dir = std::env::temp_dir().join(format!("pbg-dump-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("d.bin");
        let _ = std::fs::remove_file(&p);
        let _ = std::fs::remove_file(header_path(&p));
        let (v0, v1): (Vec<DumpPair>, Vec<DumpPair>) = ((0..3).map(pair).collect(), (3..8).map(pair).collect());
        append(&p, &header(0), &v0).unwrap();
        append(&p, &header(1), &v1).unwrap();
        let views = read(&p).unwrap();
        assert_eq!(views.len(), 2);
        assert_eq!((views[0].header.pairs, views[0].header.floats, views[1].header.pairs), (3, FLOATS, 5));
        assert_eq!(views[0].pairs, v0);
        assert_eq!(views[1].pairs, v1);
        assert_eq!(views[1].pairs[0].a.approach(), [0.0, 0.0, 1.0]);
        // a file cut short is an error that names both counts
        let bytes = std::fs::read(&p).unwrap();
        std::fs::write(&p, &bytes[..bytes.len() - 4]).unwrap();
        let e = read(&p).unwrap_err().to_string();
        assert!(e.contains("8 pairs") && e.contains(&format!("{} bytes", bytes.len() - 4)), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn old_dumps_read_without_cloud_counts() {
        let rec = pair(2).to_floats();
        let old = DumpPair::from_floats(&rec[..FLOATS_OLD]);
        assert_eq!(old.a.cloud, None);
        assert_eq!(
            DumpPair { a: DumpGrasp { cloud: Some([2, 0]), ..old.a }, b: DumpGrasp { cloud: Some([0, 1]), ..old.b }, ..old },
            pair(2)
        );
        let h: Header =
            serde_json::from_str(r#"{"object":"o","category":"c","view":0,"pairs":4,"com":[0.0,0.0],"true_com":[0,0,0]}"#).unwrap();
        assert_eq!(h.floats, FLOATS_OLD);
    }
}
