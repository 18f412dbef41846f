//! Kernel throughput on the chosen adapter vs the CPU reference, same process,
//! same shapes. Every shape comes from a config: the shipped
//! `weights/default/config.json` (with its weights), or the file named by
//! `BENCH_CONFIG` (the shipped weights when a `model.safetensors` next to it
//! matches, else random weights of that config's shapes; `BENCH_CONFIG=paper` or
//! `=small` picks [`Config::paper`] / [`Config::small`] when no such file exists).
//!
//! The local-encoder shapes use a batch of crops: the engine's crop chunk on
//! this adapter ([`pipeline::crop_chunk`]), capped at [`CROP_CAP`] so that a
//! CPU adapter finishes in reasonable time (`BENCH_CROPS` overrides the batch).
//!
//! `cargo bench --bench kernels` prints a markdown table: per kernel, the FLOP or
//! byte count of one call (from the kernel's [`Kernel::work`]), GPU
//! time and rate, CPU-reference time and rate, and the GPU/CPU ratio, plus a
//! 512³ matmul through the `linear` kernel as the adapter's practical GEMM
//! ceiling and the global / local encoders end to end (work counted by the
//! counting backend, i.e. the same contracts). GPU times: `reps` calls recorded
//! in one stream, then submitted and waited for; the clock brackets the
//! record-submit-and-wait. `BENCH_REPS` (default 10) sets `reps`; the CPU
//! reference runs `reps / 3` times (at least once), each after one warm-up call.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use partialbigrasp::backend::CountBackend;
use partialbigrasp::bufs;
use partialbigrasp::gpu::{GpuContext, GpuTensor, Stream};
use partialbigrasp::kernels::scatter_max::ScatterMax;
use partialbigrasp::kernels::scatter_mean::ScatterMean;
use partialbigrasp::kernels::*;
use partialbigrasp::model::rng::SplitMix64;
use partialbigrasp::model::weights::random_weights;
use partialbigrasp::model::{Backend, Config, CpuBackend, Family, GpuBackend, Net, Weights};
use partialbigrasp::pipeline;

/// Most crops in the local-encoder batch unless `BENCH_CROPS` says otherwise:
/// the engine's chunk can be thousands of crops, too slow for a CPU adapter.
const CROP_CAP: usize = 256;

/// Which rate a row reports.
#[derive(Clone, Copy)]
enum Bound {
    /// GFLOP/s from `Work::flops`.
    Flops,
    /// GB/s from `Work::bytes`.
    Bytes,
}

struct Row {
    name: String,
    shape: String,
    work: f64,
    flops: bool,
    gpu_s: f64,
    cpu_s: f64,
}

impl Row {
    fn new(name: impl Into<String>, shape: impl Into<String>, w: Work, bound: Bound, gpu_s: f64, cpu_s: f64) -> Self {
        let (work, flops) = match bound {
            Bound::Flops => (w.flops, true),
            Bound::Bytes => (w.bytes, false),
        };
        Self { name: name.into(), shape: shape.into(), work, flops, gpu_s, cpu_s }
    }
}

/// One encoder family's point-set shape: `batch` clouds of `n` points, planes `res`².
struct Fam {
    tag: String,
    batch: usize,
    n: usize,
    res: usize,
}

impl Fam {
    fn points(&self) -> usize {
        self.batch * self.n
    }
    /// Images through the U-Net (three planes per cloud).
    fn imgs(&self) -> usize {
        3 * self.batch
    }
}

/// Everything the benchmarks share.
struct Bench {
    ctx: Arc<GpuContext>,
    cfg: Config,
    w: Weights,
    /// GPU calls per timing.
    reps: usize,
    /// Crops in the local-encoder batch.
    crops: usize,
    /// Gripper query points per crop (local decoder).
    nq: usize,
    global: Fam,
    local: Fam,
}

impl Bench {
    fn up(&self, v: &[f32]) -> GpuTensor {
        self.ctx.upload_f32(v).unwrap()
    }
    fn z(&self, n: usize) -> GpuTensor {
        self.ctx.zeros(n).unwrap()
    }
    fn cpu_reps(&self) -> usize {
        (self.reps / 3).max(1)
    }
    /// Seconds per call of `f` recorded `reps` times on one stream (after a warm-up call).
    fn time_gpu(&self, reps: usize, f: &dyn Fn(&GpuBackend)) -> f64 {
        let s = GpuBackend::new(&self.ctx);
        f(&s); // warm-up (pipeline creation)
        s.flush();
        self.ctx.sync();
        let t = Instant::now();
        for _ in 0..reps {
            f(&s);
        }
        s.flush();
        self.ctx.sync();
        t.elapsed().as_secs_f64() / reps as f64
    }
}

fn time_cpu(reps: usize, f: &mut dyn FnMut()) -> f64 {
    f();
    let t = Instant::now();
    for _ in 0..reps {
        f();
    }
    t.elapsed().as_secs_f64() / reps as f64
}

fn rv(rng: &mut SplitMix64, n: usize) -> Vec<f32> {
    (0..n).map(|_| rng.next_f32() * 2.0 - 1.0).collect()
}

/// Normalized points in [-0.5, 0.5)³.
fn pts(rng: &mut SplitMix64, n: usize) -> Vec<f32> {
    (0..n * 3).map(|_| rng.next_f32() - 0.5).collect()
}

fn env_usize(name: &str) -> Option<usize> {
    let v = std::env::var(name).ok()?;
    match v.trim().parse::<usize>() {
        Ok(n) if n > 0 => Some(n),
        _ => {
            eprintln!("{name}='{v}' is not a positive integer");
            std::process::exit(2);
        }
    }
}

/// The config and weights: `BENCH_CONFIG` when set, else the shipped model.
fn load_model() -> (Config, Weights, String) {
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("weights/default");
    let Ok(spec) = std::env::var("BENCH_CONFIG") else {
        let (cfg, w) = pipeline::load_dir(&shipped).unwrap_or_else(|e| {
            eprintln!("cannot load {}: {e}", shipped.display());
            std::process::exit(1);
        });
        return (cfg, w, format!("{} (shipped weights)", shipped.join("config.json").display()));
    };
    let path = PathBuf::from(&spec);
    let cfg = if path.is_file() {
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
            eprintln!("BENCH_CONFIG: cannot read {}: {e}", path.display());
            std::process::exit(1);
        });
        serde_json::from_str::<Config>(&text).unwrap_or_else(|e| {
            eprintln!("BENCH_CONFIG: {}: {e}", path.display());
            std::process::exit(1);
        })
    } else if let Some(c) = Config::named(&spec) {
        c
    } else {
        eprintln!("BENCH_CONFIG='{spec}': no such file (or use 'small' / 'sharp' / 'paper')");
        std::process::exit(1);
    };
    if let Err(e) = cfg.validate() {
        eprintln!("BENCH_CONFIG: {e}");
        std::process::exit(1);
    }
    let beside = path.parent().map(|d| d.join("model.safetensors"));
    match beside.as_deref().filter(|p| path.is_file() && p.is_file()).map(|p| (p, Weights::load(&cfg, p))) {
        Some((p, Ok(w))) => (cfg, w, format!("{spec} ({})", p.display())),
        _ => {
            let w = random_weights(&cfg, 3);
            (cfg, w, format!("{spec} (random weights)"))
        }
    }
}

fn setup() -> Bench {
    let ctx = match GpuContext::from_env() {
        Ok(c) => Arc::new(c),
        Err(e) => {
            eprintln!("no adapter: {e}; the kernel benchmark needs one (lavapipe counts)");
            std::process::exit(1);
        }
    };
    let (cfg, w, source) = load_model();
    let reps = env_usize("BENCH_REPS").unwrap_or(10);
    let nq = (w.get("gripper.outer_points").data.len() + w.get("gripper.inner_points").data.len()) / 3;
    let max_len = ctx.limits.max_storage_buffer_binding_size as usize / 4;
    let chunk = pipeline::crop_chunk(&cfg, &w, nq, max_len).unwrap();
    let crops = env_usize("BENCH_CROPS").unwrap_or(chunk.min(CROP_CAP));
    println!("adapter: {}", ctx.describe());
    println!("config: {source}, name '{}'", cfg.name);
    let n = &cfg.net;
    println!(
        "shapes: {} global points, planes {}², local planes {}², {} points per crop, {} gripper queries; \
         vn_hidden {}, c_dim {}, U-Net depth {} × {} filters, decoder {} × {}",
        cfg.inference.n_points,
        cfg.plane_res,
        cfg.local.plane_res,
        cfg.local.n_local,
        nq,
        n.vn_hidden,
        n.c_dim(),
        n.unet_depth,
        n.unet_filters,
        n.dec_blocks,
        n.dec_hidden
    );
    println!("crop batch: engine chunk {chunk} crops on this adapter (max tensor {max_len} floats); benched {crops}");
    println!("reps: GPU {reps}, CPU {}", (reps / 3).max(1));
    let global = Fam { tag: "global".into(), batch: 1, n: cfg.inference.n_points, res: cfg.plane_res };
    let local = Fam { tag: format!("local ×{crops}"), batch: crops, n: cfg.local.n_local, res: cfg.local.plane_res };
    Bench { ctx, cfg, w, reps, crops, nq, global, local }
}

/// The adapter's practical GEMM ceiling: 512 × 512 × 512 through the linear kernel.
fn ceiling(b: &Bench, rng: &mut SplitMix64) -> Vec<Row> {
    let n = 512usize;
    let (x, w, bias) = (rv(rng, n * n), rv(rng, n * n), rv(rng, n));
    let p = linear::LinearParams { rows: n as u32, fin: n as u32, fout: n as u32, flags: 0 };
    let (gx, gw, gb, gy) = (b.up(&x), b.up(&w), b.up(&bias), b.z(p.out_len()));
    let g = b.time_gpu((b.reps / 2).max(1), &|s| s.run(&p, bufs!(x: &gx, w: &gw, b: &gb, addend: &gx => y: &gy)).unwrap());
    let mut y = vec![0.0; p.out_len()];
    let c = time_cpu(1, &mut || linear::forward(&p, &x, &w, &bias, None, &mut y));
    vec![Row::new("matmul ceiling (linear 512³)", "512×512×512", p.work(), Bound::Flops, g, c)]
}

/// VN layers: a block's `fc_0` (2h → h) on the global cloud and the crop batch,
/// and the `act_0` leaky ReLU (2h vector channels) on the crop batch.
fn vn(b: &Bench, rng: &mut SplitMix64) -> Vec<Row> {
    let h = b.cfg.net.vn_hidden;
    let mut rows = Vec::new();
    for fam in [&b.global, &b.local] {
        let (n, cin, cout) = (fam.points(), 2 * h, h);
        let p = vn_linear::VnLinearParams { n: n as u32, cin: cin as u32, cout: cout as u32, add: 0 };
        let (x, w) = (rv(rng, n * cin * 3), rv(rng, cout * cin));
        let (gx, gw, gy) = (b.up(&x), b.up(&w), b.z(p.out_len()));
        let g = b.time_gpu(b.reps, &|s| s.run(&p, bufs!(x: &gx, w: &gw, addend: &gx => y: &gy)).unwrap());
        let mut y = vec![0.0; p.out_len()];
        let c = time_cpu(b.cpu_reps(), &mut || vn_linear::forward(&p, &x, &w, None, &mut y));
        rows.push(Row::new(format!("vn_linear fc_0 ({})", fam.tag), format!("n {n}, {cin}→{cout}"), p.work(), Bound::Flops, g, c));
    }
    let count = b.local.points() * 2 * h;
    let p = vn_leaky_relu::VnLeakyReluParams { count: count as u32, _p: [0; 3] };
    let (x, d) = (rv(rng, count * 3), rv(rng, count * 3));
    let (gx, gd, gy) = (b.up(&x), b.up(&d), b.z(count * 3));
    let g = b.time_gpu(b.reps, &|s| s.run(&p, bufs!(x: &gx, d: &gd => y: &gy)).unwrap());
    let mut y = vec![0.0; count * 3];
    let c = time_cpu(b.cpu_reps(), &mut || vn_leaky_relu::forward(&x, &d, &mut y));
    rows.push(Row::new(format!("vn_leaky_relu act_0 ({})", b.local.tag), format!("{count} vectors"), p.work(), Bound::Bytes, g, c));
    rows
}

/// Plane cells and the scatter kernels of the point encoder, per family: cell
/// lists (GPU: plane_index + CSR build; CPU: plane_index, all its scatters
/// need), scatter-max pooling of the hidden features (3h floats) and the
/// scatter-mean splat of the c_dim features onto the planes.
fn scatter(b: &Bench, rng: &mut SplitMix64) -> Vec<Row> {
    let (h, cd) = (b.cfg.net.vn_hidden, b.cfg.net.c_dim());
    let mut rows = Vec::new();
    for fam in [&b.global, &b.local] {
        let (batch, n, res) = (fam.batch, fam.n, fam.res);
        let pp = plane_index::PlaneIndexParams { n: n as u32, batch: batch as u32, res: res as u32, _pad: 0 };
        let p_host = pts(rng, fam.points());
        let gp = b.up(&p_host);
        let g = b.time_gpu(b.reps, &|s| {
            s.cells(&pp, &gp).unwrap();
        });
        let cb = CpuBackend;
        let cp = cb.upload(&p_host).unwrap();
        let c = time_cpu(b.cpu_reps(), &mut || {
            cb.cells(&pp, &cp).unwrap();
        });
        // the work of what `cells` runs (clear, plane_index, lists), counted as the encoder benches count theirs
        let counter = CountBackend::default();
        counter.cells(&pp, &counter.upload(&p_host).unwrap()).unwrap();
        let cells_work = counter.work();
        rows.push(Row::new(
            format!("plane_index + cell lists ({})", fam.tag),
            format!("{batch}×{n} pts, R {res}"),
            cells_work,
            Bound::Bytes,
            g,
            c,
        ));

        let s0 = GpuBackend::new(&b.ctx);
        let cells = s0.cells(&pp, &gp).unwrap();
        s0.sync();
        let ccells = cb.cells(&pp, &cp).unwrap();

        let f = 3 * h;
        let sp = scatter_max::ScatterParams { n: n as u32, batch: batch as u32, res: res as u32, f: f as u32 };
        let feat = rv(rng, batch * n * f);
        let (gf, scratch, out) = (b.up(&feat), b.z(sp.planes_len()), b.z(sp.pooled_len()));
        let (i, o, l) = (&cells.idx, &cells.offsets, &cells.list);
        let g = b.time_gpu(b.reps, &|s| {
            s.run(&ScatterMax(sp), bufs!(feat: &gf, idx: i, offsets: o, list: l => scratch: &scratch, pooled: &out)).unwrap()
        });
        let cf = cb.upload(&feat).unwrap();
        let c = time_cpu(b.cpu_reps(), &mut || {
            cb.scatter_max(&ccells, f, &cf).unwrap();
        });
        rows.push(Row::new(
            format!("scatter_max pool + gather ({})", fam.tag),
            format!("{batch}×{n}×{f}, R {res}"),
            sp.max_work(),
            Bound::Bytes,
            g,
            c,
        ));

        let spm = scatter_max::ScatterParams { f: cd as u32, ..sp };
        let featm = rv(rng, batch * n * cd);
        let (gfm, outp) = (b.up(&featm), b.z(spm.planes_len()));
        let g = b.time_gpu(b.reps, &|s| s.run(&ScatterMean(spm), bufs!(feat: &gfm, offsets: o, list: l => planes: &outp)).unwrap());
        let cfm = cb.upload(&featm).unwrap();
        let c = time_cpu(b.cpu_reps(), &mut || {
            cb.scatter_mean(&ccells, cd, &cfm).unwrap();
        });
        rows.push(Row::new(
            format!("scatter_mean splat ({})", fam.tag),
            format!("{batch}×{n}×{cd} → R {res}"),
            spm.mean_work(),
            Bound::Bytes,
            g,
            c,
        ));
    }
    rows
}

fn conv2d_row(b: &Bench, rng: &mut SplitMix64, name: String, p: conv2d::Conv2dParams) -> Row {
    let k = p.ksize as usize;
    let x = rv(rng, (p.batch * p.cin * p.h * p.w) as usize);
    let (w, bias) = (rv(rng, p.cout as usize * p.cin as usize * k * k), rv(rng, p.cout as usize));
    let (gx, gw, gb, gy) = (b.up(&x), b.up(&w), b.up(&bias), b.z(p.out_len()));
    let g = b.time_gpu(b.reps, &|s| s.run(&p, bufs!(x: &gx, w: &gw, b: &gb => y: &gy)).unwrap());
    let mut y = vec![0.0; p.out_len()];
    let c = time_cpu(b.cpu_reps(), &mut || conv2d::forward(&p, &x, &w, &bias, &mut y));
    let shape = format!("{}×{}→{} @{}²", p.batch, p.cin, p.cout, p.h);
    Row::new(name, shape, p.work(), Bound::Flops, g, c)
}

/// U-Net kernels: 3×3 conv2d (`conv2`) at the top and the bottom level of both
/// families; on the crop batch the last transposed conv (2F → F, to the full
/// resolution), the top-level max-pool and the top-level skip concat.
fn unet(b: &Bench, rng: &mut SplitMix64) -> Vec<Row> {
    let (d, f) = (b.cfg.net.unet_depth, b.cfg.net.unet_filters);
    let mut rows = Vec::new();
    for fam in [&b.global, &b.local] {
        let mut levels = vec![0];
        if d > 1 {
            levels.push(d - 1);
        }
        for l in levels {
            let (ch, hw) = (f << l, fam.res >> l);
            let p = conv2d::Conv2dParams {
                batch: fam.imgs() as u32,
                cin: ch as u32,
                cout: ch as u32,
                h: hw as u32,
                w: hw as u32,
                ksize: 3,
                relu: 1,
                _pad: 0,
            };
            rows.push(conv2d_row(b, rng, format!("conv2d 3×3 ({} L{l})", fam.tag), p));
        }
    }
    if d < 2 {
        return rows; // no pooling, no up path
    }
    let (imgs, res) = (b.local.imgs(), b.local.res);

    let (hw, cin, cout) = (res / 2, 2 * f, f);
    let p = conv_transpose::ConvTransposeParams {
        batch: imgs as u32,
        cin: cin as u32,
        cout: cout as u32,
        h: hw as u32,
        w: hw as u32,
        _p: [0; 3],
    };
    let (x, w, bias) = (rv(rng, imgs * cin * hw * hw), rv(rng, cin * cout * 4), rv(rng, cout));
    let (gx, gw, gb, gy) = (b.up(&x), b.up(&w), b.up(&bias), b.z(p.out_len()));
    let g = b.time_gpu(b.reps, &|s| s.run(&p, bufs!(x: &gx, w: &gw, b: &gb => y: &gy)).unwrap());
    let mut y = vec![0.0; p.out_len()];
    let c = time_cpu(b.cpu_reps(), &mut || conv_transpose::forward(&p, &x, &w, &bias, &mut y));
    rows.push(Row::new(
        format!("conv_transpose 2×2 s2 ({})", b.local.tag),
        format!("{imgs}×{cin}→{cout} @{hw}²→{res}²"),
        p.work(),
        Bound::Flops,
        g,
        c,
    ));

    let planes = imgs * f;
    let pm = max_pool::MaxPoolParams { planes: planes as u32, h: res as u32, w: res as u32, _pad: 0 };
    let xm = rv(rng, planes * res * res);
    let (gxm, gym) = (b.up(&xm), b.z(pm.out_len()));
    let g = b.time_gpu(b.reps, &|s| s.run(&pm, bufs!(x: &gxm => y: &gym)).unwrap());
    let mut y = vec![0.0; pm.out_len()];
    let c = time_cpu(b.cpu_reps(), &mut || max_pool::forward(&pm, &xm, &mut y));
    rows.push(Row::new(
        format!("max_pool 2×2 ({})", b.local.tag),
        format!("{planes}×{res}² → {}²", res / 2),
        pm.work(),
        Bound::Bytes,
        g,
        c,
    ));

    let na = f * res * res;
    let pc = concat::ConcatParams { outer: imgs as u32, na: na as u32, nb: na as u32, _pad: 0 };
    let (a, bb) = (rv(rng, imgs * na), rv(rng, imgs * na));
    let (ga, gbb, gyc) = (b.up(&a), b.up(&bb), b.z(pc.out_len()));
    let g = b.time_gpu(b.reps, &|s| s.run(&pc, bufs!(a: &ga, b: &gbb => y: &gyc)).unwrap());
    let mut y = vec![0.0; pc.out_len()];
    let c = time_cpu(b.cpu_reps(), &mut || concat::forward(&pc, &a, &bb, &mut y));
    rows.push(Row::new(format!("concat U-Net skip ({})", b.local.tag), format!("{imgs}×({na}+{na})"), pc.work(), Bound::Bytes, g, c));
    rows
}

fn triplane_row(b: &Bench, rng: &mut SplitMix64, name: String, p: triplane_query::TriplaneQueryParams) -> Row {
    let (q, batch, res, c) = (p.q as usize, p.batch as usize, p.res as usize, p.c as usize);
    let planes = rv(rng, batch * 3 * c * res * res);
    let pt = pts(rng, batch * q);
    let (gpl, gpt, gy) = (b.up(&planes), b.up(&pt), b.z(p.out_len()));
    let g = b.time_gpu(b.reps, &|s| s.run(&p, bufs!(planes: &gpl, pts: &gpt => out: &gy)).unwrap());
    let mut y = vec![0.0; p.out_len()];
    let cc = time_cpu(b.cpu_reps(), &mut || triplane_query::forward(&p, &planes, &pt, &mut y));
    Row::new(name, format!("{batch}×{q} pts × {c} ch, R {res}"), p.work(), Bound::Flops, g, cc)
}

fn linear_row(b: &Bench, rng: &mut SplitMix64, name: String, p: linear::LinearParams) -> Row {
    let (r, fin, fout) = (p.rows as usize, p.fin as usize, p.fout as usize);
    let (x, w, bias) = (rv(rng, r * fin), rv(rng, fout * fin), rv(rng, fout));
    let add = if p.flags & linear::ADD != 0 { rv(rng, p.out_len()) } else { Vec::new() };
    let (gx, gw, gb, gy) = (b.up(&x), b.up(&w), b.up(&bias), b.z(p.out_len()));
    let ga = if add.is_empty() { None } else { Some(b.up(&add)) };
    let g = b.time_gpu(b.reps, &|s| s.run(&p, bufs!(x: &gx, w: &gw, b: &gb, addend: ga.as_ref().unwrap_or(&gx) => y: &gy)).unwrap());
    let mut y = vec![0.0; p.out_len()];
    let addend = (!add.is_empty()).then_some(add.as_slice());
    let c = time_cpu(b.cpu_reps(), &mut || linear::forward(&p, &x, &w, &bias, addend, &mut y));
    Row::new(name, format!("{r}×{fin}→{fout}"), p.work(), Bound::Flops, g, c)
}

/// Decoder-side kernels: triplane queries of the grasp module (every point ×
/// its query ball, global planes) and of the local decoder (gripper queries per
/// crop); the grasp head's first layer, and a local-decoder block's `fc_0`
/// and `fc_c` (with the residual add) over the crop batch's queries.
fn decoder(b: &Bench, rng: &mut SplitMix64) -> Vec<Row> {
    let cfg = &b.cfg;
    let (cd, hd, n) = (cfg.net.c_dim(), cfg.net.dec_hidden, cfg.inference.n_points);
    let g = &cfg.grasp;
    let qrows = b.crops * b.nq;
    vec![
        triplane_row(
            b,
            rng,
            "triplane_query (grasp module)".into(),
            triplane_query::TriplaneQueryParams { q: (n * g.n_queries) as u32, batch: 1, res: cfg.plane_res as u32, c: cd as u32 },
        ),
        triplane_row(
            b,
            rng,
            format!("triplane_query (local decoder, {})", b.local.tag),
            triplane_query::TriplaneQueryParams { q: b.nq as u32, batch: b.crops as u32, res: cfg.local.plane_res as u32, c: cd as u32 },
        ),
        linear_row(
            b,
            rng,
            "linear (grasp head L0)".into(),
            linear::LinearParams {
                rows: n as u32,
                fin: (g.n_queries * g.g_lat) as u32,
                fout: g.head_hidden as u32,
                flags: linear::RELU_OUT,
            },
        ),
        linear_row(
            b,
            rng,
            format!("linear (decoder block fc_0, {})", b.local.tag),
            linear::LinearParams { rows: qrows as u32, fin: hd as u32, fout: hd as u32, flags: linear::RELU_IN },
        ),
        linear_row(
            b,
            rng,
            format!("linear (decoder fc_c + add, {})", b.local.tag),
            linear::LinearParams { rows: qrows as u32, fin: cd as u32, fout: hd as u32, flags: linear::ADD },
        ),
    ]
}

/// `[crops][16]` crop records (identity rotation, centre inside the scene,
/// crop size, scene 0) and the scene record (centre, size).
fn crop_records(b: &Bench, rng: &mut SplitMix64) -> (Vec<f32>, [f32; 4]) {
    let mut rec = Vec::with_capacity(b.crops * 16);
    for _ in 0..b.crops {
        rec.extend([1.0f32, 0., 0., 0., 1., 0., 0., 0., 1.]);
        let s = 0.5 * b.cfg.scene_size;
        rec.extend([(rng.next_f32() - 0.5) * s, (rng.next_f32() - 0.5) * s, (rng.next_f32() - 0.5) * s]);
        rec.extend([b.cfg.local.crop_size, 0.0, 0.0, 0.0]);
    }
    (rec, [0.0, 0.0, 0.0, b.cfg.scene_size])
}

/// The global residual added to the crop batch's local planes.
fn residual(b: &Bench, rng: &mut SplitMix64) -> Vec<Row> {
    let (rl, rg, c) = (b.cfg.local.plane_res, b.cfg.plane_res, b.cfg.net.c_dim());
    let crops = b.crops;
    let global = rv(rng, 3 * c * rg * rg);
    let (rec, sc) = crop_records(b, rng);
    let local = rv(rng, crops * 3 * c * rl * rl);
    let p = local_residual::LocalResidualParams { crops: crops as u32, res_l: rl as u32, c: c as u32, res_g: rg as u32 };
    let (gr, gs, gg, gl) = (b.up(&rec), b.up(&sc), b.up(&global), b.up(&local));
    let g = b.time_gpu(b.reps, &|s| s.run(&p, bufs!(crops: &gr, scenes: &gs, global: &gg => local: &gl)).unwrap());
    let mut y = local.clone();
    let cc = time_cpu(b.cpu_reps(), &mut || local_residual::forward(&p, &rec, &sc, &global, &mut y));
    vec![Row::new("local_residual", format!("{crops} crops, Rl {rl}, Rg {rg}, c {c}"), p.work(), Bound::Flops, g, cc)]
}

fn print_profile(title: &str, prof: Vec<(&'static str, usize, f64)>, before: &[(&'static str, usize, f64)]) {
    println!("{title}, per shader (each dispatch submitted and waited alone):");
    for (k, c, s) in prof {
        let (c0, s0) = before.iter().find(|e| e.0 == k).map_or((0, 0.0), |e| (e.1, e.2));
        if c > c0 {
            println!("  {k:>16}: {:4} dispatches, {:9.3} ms", c - c0, (s - s0) * 1e3);
        }
    }
}

fn work_between(a: Work, b: Work) -> Work {
    Work { flops: b.flops - a.flops, bytes: b.bytes - a.bytes }
}

/// Whole encoders on `GpuBackend` vs `CpuBackend`: the global encoder on one
/// scene, the local encoder (with the global residual) over the crop batch, and
/// the local decoder of the crop batch's gripper queries (the MPPI inner loop).
/// GPU times exclude uploads and read-back (the stream is synced); work is the
/// counting backend's sum of the kernels' contracts. Prints per-shader profiles.
fn encoders(b: &Bench, rng: &mut SplitMix64) -> Vec<Row> {
    let (cfg, w, crops, nq) = (&b.cfg, &b.w, b.crops, b.nq);
    let (n, nl) = (cfg.inference.n_points, cfg.local.n_local);
    let gpts: Vec<f32> = (0..n * 3).map(|_| (rng.next_f32() - 0.5) * 0.9).collect();
    let lpts = pts(rng, crops * nl);
    let (rec, sc) = crop_records(b, rng);
    let q = pts(rng, crops * nq);
    let (greps, creps) = ((b.reps / 2).max(1), (b.reps / 5).max(1));

    // Work from the contracts, by the counting backend.
    let count = Net::new(CountBackend::default(), cfg, w).unwrap();
    let cb = &count.backend;
    let (c_pts, c_lpts, c_rec, c_sc, c_q) = (
        cb.alloc(n * 3).unwrap(),
        cb.alloc(lpts.len()).unwrap(),
        cb.alloc(rec.len()).unwrap(),
        cb.alloc(4).unwrap(),
        cb.alloc(q.len()).unwrap(),
    );
    let w0 = cb.work();
    let c_glob = count.global_encode(&c_pts, 1, n).unwrap();
    let w1 = cb.work();
    let c_post = count.local_encode(&c_lpts, crops, &c_rec, &c_sc, &c_glob, None).unwrap();
    let w2 = cb.work();
    count.decode(Family::Local, &c_post, &c_q, crops, nq).unwrap();
    let w3 = cb.work();
    let (gw, lw, dw) = (work_between(w0, w1), work_between(w1, w2), work_between(w2, w3));

    let gnet = Net::new(GpuBackend::new(&b.ctx), cfg, w).unwrap();
    let cnet = Net::new(CpuBackend, cfg, w).unwrap();
    let gb = &gnet.backend;
    let (g_pts, g_lpts, g_rec, g_sc, g_q) =
        (gb.upload(&gpts).unwrap(), gb.upload(&lpts).unwrap(), gb.upload(&rec).unwrap(), gb.upload(&sc).unwrap(), gb.upload(&q).unwrap());
    let cbk = &cnet.backend;
    let (h_pts, h_lpts, h_rec, h_sc, h_q) = (
        cbk.upload(&gpts).unwrap(),
        cbk.upload(&lpts).unwrap(),
        cbk.upload(&rec).unwrap(),
        cbk.upload(&sc).unwrap(),
        cbk.upload(&q).unwrap(),
    );
    let time_net = |f: &dyn Fn()| {
        f(); // warm-up
        let t = Instant::now();
        for _ in 0..greps {
            f();
        }
        t.elapsed().as_secs_f64() / greps as f64
    };
    let mut rows = Vec::new();

    // global encoder
    let g = time_net(&|| {
        let _t = gnet.global_encode(&g_pts, 1, n).unwrap();
        gb.stream.sync();
    });
    let c = time_cpu(creps, &mut || {
        cnet.global_encode(&h_pts, 1, n).unwrap();
    });
    rows.push(Row::new("global encoder end to end", format!("{n} pts, R {}", cfg.plane_res), gw, Bound::Flops, g, c));

    // local encoder over the crop batch, on each backend's own global planes
    let g_glob = gnet.global_encode(&g_pts, 1, n).unwrap();
    gb.stream.sync();
    let h_glob = cnet.global_encode(&h_pts, 1, n).unwrap();
    let g = time_net(&|| {
        let _t = gnet.local_encode(&g_lpts, crops, &g_rec, &g_sc, &g_glob, None).unwrap();
        gb.stream.sync();
    });
    let c = time_cpu(creps, &mut || {
        cnet.local_encode(&h_lpts, crops, &h_rec, &h_sc, &h_glob, None).unwrap();
    });
    rows.push(Row::new(
        format!("local encoder end to end ({})", b.local.tag),
        format!("{crops}×{nl} pts, Rl {}", cfg.local.plane_res),
        lw,
        Bound::Flops,
        g,
        c,
    ));

    // local decoder of the crop batch
    let g_post = gnet.local_encode(&g_lpts, crops, &g_rec, &g_sc, &g_glob, None).unwrap();
    gb.stream.sync();
    let h_post = cnet.local_encode(&h_lpts, crops, &h_rec, &h_sc, &h_glob, None).unwrap();
    let g = time_net(&|| {
        let _t = gnet.decode(Family::Local, &g_post, &g_q, crops, nq).unwrap();
        gb.stream.sync();
    });
    let c = time_cpu(creps, &mut || {
        cnet.decode(Family::Local, &h_post, &h_q, crops, nq).unwrap();
    });
    rows.push(Row::new(
        format!("local decoder end to end ({})", b.local.tag),
        format!("{crops}×{nq} queries, H {}", cfg.net.dec_hidden),
        dw,
        Bound::Flops,
        g,
        c,
    ));

    // per-shader profiles: global encoder; local encoder + decoder
    let pnet = Net::new(GpuBackend { ctx: b.ctx.clone(), stream: Stream::profiling(&b.ctx) }, cfg, w).unwrap();
    let pb = &pnet.backend;
    let p_pts = pb.upload(&gpts).unwrap();
    let p_glob = pnet.global_encode(&p_pts, 1, n).unwrap(); // warm-up: pipelines exist already, buffers pooled
    pb.stream.sync();
    let before = pb.stream.profile();
    let t = Instant::now();
    let p_glob2 = pnet.global_encode(&p_pts, 1, n).unwrap();
    pb.stream.sync();
    print_profile(&format!("global encoder, total {:.1} ms", t.elapsed().as_secs_f64() * 1e3), pb.stream.profile(), &before);
    drop(p_glob2);
    let (p_lpts, p_rec, p_sc, p_q) = (pb.upload(&lpts).unwrap(), pb.upload(&rec).unwrap(), pb.upload(&sc).unwrap(), pb.upload(&q).unwrap());
    let before = pb.stream.profile();
    let t = Instant::now();
    let post = pnet.local_encode(&p_lpts, crops, &p_rec, &p_sc, &p_glob, None).unwrap();
    let logits = pnet.decode(Family::Local, &post, &p_q, crops, nq).unwrap();
    pb.stream.sync();
    let title =
        format!("local encoder + decoder, {crops} crops × {nl} points, {nq} queries each, total {:.1} ms", t.elapsed().as_secs_f64() * 1e3);
    print_profile(&title, pb.stream.profile(), &before);
    drop((post, logits));
    rows
}

fn print_table(rows: &[Row]) {
    println!();
    println!("| kernel | shape | work / call | GPU ms | GPU rate | CPU ref ms | CPU rate | GPU / CPU |");
    println!("|---|---|---|---|---|---|---|---|");
    for r in rows {
        let (unit, scale) = if r.flops { ("GFLOP/s", 1e9) } else { ("GB/s", 1e9) };
        let work = if r.work == 0.0 {
            "—".to_string()
        } else if r.flops {
            format!("{:.1} MFLOP", r.work / 1e6)
        } else {
            format!("{:.1} MB", r.work / 1e6)
        };
        let rate = |s: f64| {
            if r.work == 0.0 {
                "—".to_string()
            } else {
                format!("{:.2} {unit}", r.work / s / scale)
            }
        };
        println!(
            "| {} | {} | {} | {:.3} | {} | {:.3} | {} | {:.2}× |",
            r.name,
            r.shape,
            work,
            r.gpu_s * 1e3,
            rate(r.gpu_s),
            r.cpu_s * 1e3,
            rate(r.cpu_s),
            r.cpu_s / r.gpu_s
        );
    }
}

fn main() {
    let b = setup();
    let mut rng = SplitMix64::new(1);
    let mut rows = Vec::new();
    type BenchFn = fn(&Bench, &mut SplitMix64) -> Vec<Row>;
    let families: [(&str, BenchFn); 7] = [
        ("ceiling", ceiling),
        ("vn", vn),
        ("scatter", scatter),
        ("unet", unet),
        ("decoder", decoder),
        ("residual", residual),
        ("encoders", encoders),
    ];
    for (name, f) in families {
        let t = Instant::now();
        rows.extend(f(&b, &mut rng));
        eprintln!("[{name}: {:.1} s]", t.elapsed().as_secs_f64());
    }
    print_table(&rows);
}
