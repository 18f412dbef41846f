//! Parameter-holding layers in PyTorch layouts (SPEC §3): Linear `[out, in]`,
//! Conv2d `[out, in, k, k]`, ConvTranspose2d `[in, out, 2, 2]`, VN layers.
//! Each layer is built from named host tensors so the weights file maps 1:1.

use std::collections::BTreeMap;

use burn::module::{Module, Param};
use burn::tensor::module::conv_transpose2d;
use burn::tensor::ops::ConvTransposeOptions;
use burn::tensor::{Device, Tensor, TensorData};
use partialbigrasp::model::weights::HostTensor;

/// Named host tensors: the source and sink of every layer's parameters.
pub type Named = BTreeMap<String, HostTensor>;

fn take<const D: usize>(w: &Named, name: &str, dev: &Device) -> Param<Tensor<D>> {
    let t = w.get(name).unwrap_or_else(|| panic!("missing tensor {name}"));
    assert_eq!(t.shape.len(), D, "tensor {name}: rank {} expected {D}", t.shape.len());
    Param::from_data(TensorData::new(t.data.clone(), t.shape.clone()), dev)
}

/// Reads a parameter back to the host under `name`.
pub fn put<const D: usize>(out: &mut Named, name: &str, p: &Param<Tensor<D>>) {
    let v = p.val();
    let shape = v.dims().to_vec();
    let data = v.into_data().convert::<f32>().try_to_vec::<f32>().expect("f32 tensor");
    out.insert(name.to_string(), HostTensor { shape, data });
}

/// `y = x Wᵀ + b`, weight `[out, in]`.
#[derive(Module, Debug)]
pub struct Linear {
    /// `[out, in]`.
    pub weight: Param<Tensor<2>>,
    /// `[out]`.
    pub bias: Param<Tensor<1>>,
}

impl Linear {
    /// From `{p}.weight`, `{p}.bias`.
    pub fn load(w: &Named, p: &str, dev: &Device) -> Self {
        Self { weight: take(w, &format!("{p}.weight"), dev), bias: take(w, &format!("{p}.bias"), dev) }
    }
    /// Writes `{p}.weight`, `{p}.bias`.
    pub fn save(&self, out: &mut Named, p: &str) {
        put(out, &format!("{p}.weight"), &self.weight);
        put(out, &format!("{p}.bias"), &self.bias);
    }
    /// `x [n, in] → [n, out]`.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        x.matmul(self.weight.val().transpose()) + self.bias.val().unsqueeze::<2>()
    }
}

/// Linear → ReLU → Linear → ReLU → Linear (names `.0`, `.1`, `.2`).
#[derive(Module, Debug)]
pub struct Mlp3 {
    /// First layer.
    pub l0: Linear,
    /// Second layer.
    pub l1: Linear,
    /// Output layer.
    pub l2: Linear,
}

impl Mlp3 {
    /// From `{p}.0`, `{p}.1`, `{p}.2`.
    pub fn load(w: &Named, p: &str, dev: &Device) -> Self {
        Self {
            l0: Linear::load(w, &format!("{p}.0"), dev),
            l1: Linear::load(w, &format!("{p}.1"), dev),
            l2: Linear::load(w, &format!("{p}.2"), dev),
        }
    }
    /// Writes the three layers.
    pub fn save(&self, out: &mut Named, p: &str) {
        self.l0.save(out, &format!("{p}.0"));
        self.l1.save(out, &format!("{p}.1"));
        self.l2.save(out, &format!("{p}.2"));
    }
    /// Forward.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let x = burn::tensor::activation::relu(self.l0.forward(x));
        let x = burn::tensor::activation::relu(self.l1.forward(x));
        self.l2.forward(x)
    }
}

/// Conv2d, stride 1, `pad` zero padding, weight `[out, in, k, k]`.
#[derive(Module, Debug)]
pub struct Conv {
    /// `[out, in, k, k]`.
    pub weight: Param<Tensor<4>>,
    /// `[out]`.
    pub bias: Param<Tensor<1>>,
    /// Padding (1 for 3×3, 0 for 1×1).
    #[module(skip)]
    pub pad: usize,
}

impl Conv {
    /// From `{p}.weight`, `{p}.bias`.
    pub fn load(w: &Named, p: &str, pad: usize, dev: &Device) -> Self {
        Self { weight: take(w, &format!("{p}.weight"), dev), bias: take(w, &format!("{p}.bias"), dev), pad }
    }
    /// Writes the tensors.
    pub fn save(&self, out: &mut Named, p: &str) {
        put(out, &format!("{p}.weight"), &self.weight);
        put(out, &format!("{p}.bias"), &self.bias);
    }
    /// `x [n, in, h, w] → [n, out, h, w]`.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        crate::fastconv::conv2d_s1(x, self.weight.val(), self.bias.val(), self.pad)
    }
}

/// ConvTranspose2d k = 2, stride 2, weight `[in, out, 2, 2]`.
#[derive(Module, Debug)]
pub struct UpConv {
    /// `[in, out, 2, 2]`.
    pub weight: Param<Tensor<4>>,
    /// `[out]`.
    pub bias: Param<Tensor<1>>,
}

impl UpConv {
    /// From `{p}.weight`, `{p}.bias`.
    pub fn load(w: &Named, p: &str, dev: &Device) -> Self {
        Self { weight: take(w, &format!("{p}.weight"), dev), bias: take(w, &format!("{p}.bias"), dev) }
    }
    /// Writes the tensors.
    pub fn save(&self, out: &mut Named, p: &str) {
        put(out, &format!("{p}.weight"), &self.weight);
        put(out, &format!("{p}.bias"), &self.bias);
    }
    /// `x [n, in, h, w] → [n, out, 2h, 2w]`.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        conv_transpose2d(x, self.weight.val(), Some(self.bias.val()), ConvTransposeOptions::new([2, 2], [0, 0], [0, 0], [1, 1], 1))
    }
}

/// VNLinear: `y[c] = Σ_k W[c,k] x[k]` per axis. Features are held as
/// `[P, 3, C]` (axis-major) inside the trainer.
#[derive(Module, Debug)]
pub struct VnLinear {
    /// `[out, in]`.
    pub weight: Param<Tensor<2>>,
}

impl VnLinear {
    /// From `{p}.weight`.
    pub fn load(w: &Named, p: &str, dev: &Device) -> Self {
        Self { weight: take(w, &format!("{p}.weight"), dev) }
    }
    /// Writes `{p}.weight`.
    pub fn save(&self, out: &mut Named, p: &str) {
        put(out, &format!("{p}.weight"), &self.weight);
    }
    /// `[P, 3, in] → [P, 3, out]`.
    pub fn forward(&self, x: Tensor<3>) -> Tensor<3> {
        let [p, a, c] = x.dims();
        let out = self.weight.dims()[0];
        x.reshape([p * a, c]).matmul(self.weight.val().transpose()).reshape([p, a, out])
    }
}

/// VNLeakyReLU with slope 0.2: `d = W_d x`; `q = x` where `<x,d> ≥ 0`, else
/// `x − <x,d>/(|d|²+1e-6)·d`; out `0.2x + 0.8q`.
#[derive(Module, Debug)]
pub struct VnLeaky {
    /// The direction map `W_d`.
    pub dir: VnLinear,
}

impl VnLeaky {
    /// Forward on `[P, 3, C]`.
    pub fn forward(&self, x: Tensor<3>) -> Tensor<3> {
        let d = self.dir.forward(x.clone());
        let dot = (x.clone() * d.clone()).sum_dim(1);
        let dn = (d.clone() * d.clone()).sum_dim(1);
        let pos = dot.clone().greater_equal_elem(0.0);
        let coef = (dot / (dn + 1e-6)).mask_fill(pos, 0.0);
        let q = x.clone() - d * coef;
        x * 0.2 + q * 0.8
    }
}

/// VNResnetBlock(2h → h): `net = fc_0(act_0(x)); dx = fc_1(act_1(net)); shortcut(x) + dx`.
#[derive(Module, Debug)]
pub struct VnBlock {
    /// `act_0`.
    pub act_0: VnLeaky,
    /// `fc_0`.
    pub fc_0: VnLinear,
    /// `act_1`.
    pub act_1: VnLeaky,
    /// `fc_1`.
    pub fc_1: VnLinear,
    /// `shortcut`.
    pub shortcut: VnLinear,
}

impl VnBlock {
    /// From `{p}.{act_0,fc_0,act_1,fc_1,shortcut}.weight`.
    pub fn load(w: &Named, p: &str, dev: &Device) -> Self {
        Self {
            act_0: VnLeaky { dir: VnLinear::load(w, &format!("{p}.act_0"), dev) },
            fc_0: VnLinear::load(w, &format!("{p}.fc_0"), dev),
            act_1: VnLeaky { dir: VnLinear::load(w, &format!("{p}.act_1"), dev) },
            fc_1: VnLinear::load(w, &format!("{p}.fc_1"), dev),
            shortcut: VnLinear::load(w, &format!("{p}.shortcut"), dev),
        }
    }
    /// Writes the five weights.
    pub fn save(&self, out: &mut Named, p: &str) {
        self.act_0.dir.save(out, &format!("{p}.act_0"));
        self.fc_0.save(out, &format!("{p}.fc_0"));
        self.act_1.dir.save(out, &format!("{p}.act_1"));
        self.fc_1.save(out, &format!("{p}.fc_1"));
        self.shortcut.save(out, &format!("{p}.shortcut"));
    }
    /// Forward on `[P, 3, 2h]` → `[P, 3, h]`.
    pub fn forward(&self, x: Tensor<3>) -> Tensor<3> {
        let net = self.fc_0.forward(self.act_0.forward(x.clone()));
        let dx = self.fc_1.forward(self.act_1.forward(net));
        self.shortcut.forward(x) + dx
    }
}
