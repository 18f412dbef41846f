//! Exact solid geometry of an object: a union of convex primitives (cuboids,
//! cylinders, capsules) or a watertight triangle mesh, with the queries the
//! generator needs, all in the world frame (metres):
//!
//! - [`Solid::contains`]: point containment (union of primitives / mesh pseudo-normals);
//! - [`Solid::first_hit`]: first surface hit of a ray from outside, outward normal;
//! - [`Solid::spans`]: the ray's inside intervals `[t_in, t_out]` through the
//!   union, merged across overlapping primitives, with the outward normals at
//!   both ends (exact: each convex primitive gives one interval);
//! - [`Solid::sample_surface`]: area-weighted samples on the union's outer
//!   surface (per-primitive analytic samples; samples inside another primitive
//!   are rejected, so internal faces never appear);
//! - [`Solid::trimesh`]: triangles for `mesh.obj` — for primitive unions this is
//!   the union of the primitives' meshes (overlapping, not boolean-merged).

pub use crate::primitive::PrimSpec;
use crate::primitive::{prim_area, sample_local, Local, Prim};
use crate::rng::Rng;
use glam::Vec3;
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::Pose;
use parry3d::query::{PointQuery, Ray, RayCast};
use parry3d::shape::{Capsule, Compound, Cuboid, Cylinder, TriMesh, TriMeshFlags};

/// One inside interval of a ray through the solid.
#[derive(Clone, Copy, Debug)]
pub struct Span {
    /// Ray parameter where the ray enters (0 when the origin is inside).
    pub t_in: f32,
    /// Outward normal at the entry.
    pub n_in: Vec3,
    /// Ray parameter where the ray leaves.
    pub t_out: f32,
    /// Outward normal at the exit.
    pub n_out: Vec3,
}

enum Body {
    Prims { prims: Vec<Prim>, compound: Compound, areas: Vec<f32> },
    Mesh { mesh: TriMesh, cdf: Vec<f32> },
}

/// An object's exact geometry (world frame).
pub struct Solid {
    body: Body,
    aabb: Aabb,
    area: f32,
}

/// Merges sorted-by-entry spans that overlap or touch.
fn merge_spans(mut v: Vec<Span>) -> Vec<Span> {
    v.sort_by(|a, b| a.t_in.total_cmp(&b.t_in));
    let mut out: Vec<Span> = Vec::with_capacity(v.len());
    for s in v {
        if let Some(last) = out.last_mut() {
            if s.t_in <= last.t_out + 1e-6 {
                if s.t_out > last.t_out {
                    last.t_out = s.t_out;
                    last.n_out = s.n_out;
                }
                continue;
            }
        }
        out.push(s);
    }
    out
}

impl Solid {
    /// The exact geometry of a generated object directory: the primitives of
    /// its `object.json` when it lists them, else its mesh (`mesh.obj`).
    pub fn load_object(dir: &std::path::Path) -> anyhow::Result<Self> {
        use anyhow::Context;
        let path = dir.join("object.json");
        let oj: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?)
                .with_context(|| format!("parsing {}", path.display()))?;
        let prims: Option<Vec<PrimSpec>> = serde_json::from_value(oj["primitives"].clone()).ok().flatten();
        match &prims {
            Some(p) => Self::from_prims(p).map_err(anyhow::Error::msg),
            None => {
                let (v, t) = crate::io::read_obj(&dir.join(oj["mesh"].as_str().unwrap_or("mesh.obj")))?;
                Self::from_mesh(v, t).map_err(anyhow::Error::msg)
            }
        }
    }

    /// Union of primitives. Fails on an empty list or a degenerate primitive.
    pub fn from_prims(specs: &[PrimSpec]) -> Result<Self, String> {
        if specs.is_empty() {
            return Err("an object needs at least one primitive".into());
        }
        for s in specs {
            s.validate()?;
        }
        let prims: Vec<Prim> = specs.iter().map(PrimSpec::build).collect();
        let compound = Compound::new(prims.iter().map(|p| (p.pose, p.shape.clone())).collect());
        let mut aabb = prims[0].aabb;
        for p in &prims[1..] {
            aabb.merge(&p.aabb);
        }
        let areas: Vec<f32> = prims.iter().map(|p| prim_area(p.local)).collect();
        let area = areas.iter().sum();
        Ok(Self { body: Body::Prims { prims, compound, areas }, aabb, area })
    }

    /// Closed, consistently oriented triangle mesh (see `mesh_import` for the checks).
    pub fn from_mesh(vertices: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Result<Self, String> {
        let mesh = TriMesh::with_flags(vertices, triangles, TriMeshFlags::ORIENTED)
            .map_err(|e| format!("cannot build the triangle mesh: {e:?}"))?;
        let mut cdf = Vec::with_capacity(mesh.indices().len());
        let mut acc = 0.0;
        for i in 0..mesh.indices().len() {
            acc += mesh.triangle(i as u32).area();
            cdf.push(acc);
        }
        let aabb = mesh.local_aabb();
        Ok(Self { body: Body::Mesh { mesh, cdf }, aabb, area: acc })
    }

    /// Axis-aligned bounding box (world).
    pub fn aabb(&self) -> Aabb {
        self.aabb
    }

    /// Total surface area of the primitives (overlaps counted) or of the mesh, m².
    pub fn area(&self) -> f32 {
        self.area
    }

    /// Number of primitives (0 for a mesh).
    pub fn num_prims(&self) -> usize {
        match &self.body {
            Body::Prims { prims, .. } => prims.len(),
            Body::Mesh { .. } => 0,
        }
    }

    /// Parry shape of the solid for collision tests (compound or trimesh).
    pub fn shape(&self) -> &dyn parry3d::shape::Shape {
        match &self.body {
            Body::Prims { compound, .. } => compound,
            Body::Mesh { mesh, .. } => mesh,
        }
    }

    /// True when `p` is inside (or on) the solid.
    pub fn contains(&self, p: Vec3) -> bool {
        match &self.body {
            Body::Prims { prims, .. } => prims.iter().any(|q| q.contains(p)),
            Body::Mesh { mesh, .. } => mesh.contains_point(&Pose::IDENTITY, p),
        }
    }

    /// True when `p` is strictly inside a primitive other than `skip`, deeper than `eps`.
    fn inside_other(prims: &[Prim], skip: usize, p: Vec3, eps: f32) -> bool {
        prims.iter().enumerate().any(|(i, q)| {
            i != skip && q.aabb.contains_local_point(p) && {
                let pr = q.shape.project_point(&q.pose, p, false);
                pr.is_inside && (pr.point - p).length() > eps
            }
        })
    }

    /// Unsigned distance from `p` to the solid's outer surface (primitives:
    /// nearest primitive boundary that is not inside another primitive, found by
    /// projection; meshes: distance to the triangles).
    pub fn distance_to_surface(&self, p: Vec3) -> f32 {
        match &self.body {
            Body::Prims { prims, .. } => {
                let mut best = f32::INFINITY;
                for (i, q) in prims.iter().enumerate() {
                    let pr = q.shape.project_point(&q.pose, p, false);
                    let d = (pr.point - p).length();
                    if d < best && !Self::inside_other(prims, i, pr.point, 1e-5) {
                        best = d;
                    }
                }
                best
            }
            Body::Mesh { mesh, .. } => {
                let pr = mesh.project_point(&Pose::IDENTITY, p, false);
                (pr.point - p).length()
            }
        }
    }

    /// First hit of the ray `origin + t·dir` (`dir` unit, origin outside) with
    /// `t ≤ max_t`: `(t, outward unit normal)`.
    pub fn first_hit(&self, origin: Vec3, dir: Vec3, max_t: f32) -> Option<(f32, Vec3)> {
        let ray = Ray::new(origin, dir);
        match &self.body {
            Body::Prims { prims, .. } => {
                let mut best: Option<(f32, Vec3)> = None;
                for p in prims {
                    if p.aabb.cast_local_ray(&ray, max_t, true).is_none() {
                        continue;
                    }
                    if let Some((t0, n0, t1, _)) = p.interval(origin, dir) {
                        if t1 >= 0.0 && t0 <= max_t && best.is_none_or(|b| t0.max(0.0) < b.0) {
                            best = Some((t0.max(0.0), n0));
                        }
                    }
                }
                best
            }
            Body::Mesh { .. } => self.spans(origin, dir, max_t).first().map(|s| (s.t_in, s.n_in)),
        }
    }

    /// The ray's inside intervals, sorted, merged, clipped to `[0, max_t]`.
    pub fn spans(&self, origin: Vec3, dir: Vec3, max_t: f32) -> Vec<Span> {
        match &self.body {
            Body::Prims { prims, .. } => {
                let ray = Ray::new(origin, dir);
                let mut v = Vec::new();
                for p in prims {
                    if p.aabb.cast_local_ray(&ray, max_t, true).is_none() {
                        continue;
                    }
                    let Some((t0, n0, t1, n1)) = p.interval(origin, dir) else {
                        continue;
                    };
                    if t1 < 0.0 || t0 > max_t {
                        continue;
                    }
                    v.push(Span { t_in: t0.max(0.0), n_in: n0, t_out: t1, n_out: n1 });
                }
                merge_spans(v)
            }
            Body::Mesh { mesh, .. } => {
                let mut out = Vec::new();
                let mut t = 0.0f32;
                let mut open: Option<(f32, Vec3)> = if mesh.contains_point(&Pose::IDENTITY, origin) { Some((0.0, -dir)) } else { None };
                let mut guard = 0;
                while t < max_t && guard < 256 {
                    guard += 1;
                    let ray = Ray::new(origin + dir * t, dir);
                    let Some(h) = mesh.cast_ray_and_get_normal(&Pose::IDENTITY, &ray, max_t - t, false) else {
                        break;
                    };
                    let th = t + h.time_of_impact;
                    let p = origin + dir * th;
                    let after = mesh.contains_point(&Pose::IDENTITY, p + dir * 1e-4);
                    let mut n = h.normal.normalize_or_zero();
                    match (open, after) {
                        (None, true) => {
                            if n.dot(dir) > 0.0 {
                                n = -n;
                            }
                            open = Some((th, n));
                        }
                        (Some((t0, n0)), false) => {
                            if n.dot(dir) < 0.0 {
                                n = -n;
                            }
                            out.push(Span { t_in: t0, n_in: n0, t_out: th, n_out: n });
                            open = None;
                        }
                        _ => {}
                    }
                    t = th + 1e-5;
                }
                if let Some((t0, n0)) = open {
                    out.push(Span { t_in: t0, n_in: n0, t_out: max_t, n_out: dir });
                }
                out
            }
        }
    }

    /// Where a ray starting on (or just inside) the surface leaves the solid:
    /// end of the span containing `t ≈ 0`.
    pub fn exit_from(&self, origin: Vec3, dir: Vec3, max_t: f32) -> Option<(f32, Vec3)> {
        self.spans(origin, dir, max_t).into_iter().find(|s| s.t_in <= 1e-4).map(|s| (s.t_out, s.n_out))
    }

    /// About `n` area-weighted samples `(point, outward normal)` on the outer
    /// surface (rejection of points buried in other primitives makes it a bit fewer).
    pub fn sample_surface(&self, rng: &mut Rng, n: usize) -> Vec<(Vec3, Vec3)> {
        let mut out = Vec::with_capacity(n);
        match &self.body {
            Body::Prims { prims, areas, .. } => {
                let total: f32 = areas.iter().sum();
                for _ in 0..n {
                    let mut u = rng.f32() * total;
                    let mut k = prims.len() - 1;
                    for (i, a) in areas.iter().enumerate() {
                        if u < *a {
                            k = i;
                            break;
                        }
                        u -= a;
                    }
                    let (pl, nl) = sample_local(prims[k].local, rng);
                    let p = prims[k].pose.transform_point(pl);
                    let nn = prims[k].pose.rotation * nl;
                    if !Self::inside_other(prims, k, p, 1e-5) {
                        out.push((p, nn));
                    }
                }
            }
            Body::Mesh { mesh, cdf } => {
                let total = *cdf.last().unwrap_or(&0.0);
                for _ in 0..n {
                    let u = rng.f32() * total;
                    let i = cdf.partition_point(|&c| c < u).min(cdf.len() - 1);
                    let tri = mesh.triangle(i as u32);
                    let (mut r1, mut r2) = (rng.f32(), rng.f32());
                    if r1 + r2 > 1.0 {
                        r1 = 1.0 - r1;
                        r2 = 1.0 - r2;
                    }
                    let p = tri.a + (tri.b - tri.a) * r1 + (tri.c - tri.a) * r2;
                    if let Some(nn) = tri.normal() {
                        out.push((p, nn));
                    }
                }
            }
        }
        out
    }

    /// Triangles of the surface (world): primitives' meshes concatenated
    /// (cylinders with 32 sides, capsules 32 × 8), or the imported mesh.
    pub fn trimesh(&self) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        match &self.body {
            Body::Prims { prims, .. } => {
                let (mut vs, mut ts) = (Vec::new(), Vec::new());
                for p in prims {
                    let (v, t) = match p.local {
                        Local::Cuboid(h) => Cuboid::new(h).to_trimesh(),
                        Local::Cylinder(hh, r) => Cylinder::new(hh, r).to_trimesh(32),
                        Local::Capsule(hh, r) => Capsule::new_y(hh, r).to_trimesh(32, 8),
                    };
                    let base = vs.len() as u32;
                    vs.extend(v.into_iter().map(|x| p.pose.transform_point(x)));
                    ts.extend(t.into_iter().map(|[a, b, c]| [a + base, b + base, c + base]));
                }
                (vs, ts)
            }
            Body::Mesh { mesh, .. } => (mesh.vertices().to_vec(), mesh.indices().to_vec()),
        }
    }

    /// Monte-Carlo volume (m³) and centroid with `n` uniform samples in the AABB.
    pub fn volume_and_centroid(&self, rng: &mut Rng, n: usize) -> (f32, Vec3) {
        let (lo, hi) = (self.aabb.mins, self.aabb.maxs);
        let ext = hi - lo;
        let (mut k, mut acc) = (0usize, glam::DVec3::ZERO);
        for _ in 0..n {
            let p = lo + ext * Vec3::new(rng.f32(), rng.f32(), rng.f32());
            if self.contains(p) {
                k += 1;
                acc += p.as_dvec3();
            }
        }
        let vol = ext.x * ext.y * ext.z * k as f32 / n as f32;
        let c = if k > 0 { (acc / k as f64).as_vec3() } else { 0.5 * (lo + hi) };
        (vol, c)
    }
}
