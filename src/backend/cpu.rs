//! The CPU reference path: every kernel runs its CPU twin on host vectors.
use super::{Backend, Bufs};
use crate::error::{Error, Result};
use crate::kernels::Kernel;

/// The CPU reference path.
#[derive(Default, Clone, Copy, Debug)]
pub struct CpuBackend;

/// CPU tensor: a host vector behind a `RefCell` so in-place kernels can share the trait.
pub type CpuTensor = std::cell::RefCell<Vec<f32>>;

impl Backend for CpuBackend {
    type T = CpuTensor;

    fn name(&self) -> String {
        "CPU reference (plain Rust)".into()
    }
    fn upload(&self, data: &[f32]) -> Result<CpuTensor> {
        Ok(CpuTensor::new(data.to_vec()))
    }
    fn read(&self, t: &CpuTensor) -> Result<Vec<f32>> {
        Ok(t.borrow().clone())
    }
    fn alloc(&self, n: usize) -> Result<CpuTensor> {
        Ok(CpuTensor::new(vec![0.0; n]))
    }
    fn run<K: Kernel>(&self, k: &K, bufs: Bufs<'_, CpuTensor>) -> Result<()> {
        bufs.checked::<K>()?;
        let twice = |name: &str| Error::Binding(format!("{}: buffer '{name}' is written and also bound elsewhere", K::SHADER.stem()));
        let read = bufs.read.iter().map(|(n, t)| t.try_borrow().map_err(|_| twice(n))).collect::<Result<Vec<_>>>()?;
        let mut write = bufs.write.iter().map(|(n, t)| t.try_borrow_mut().map_err(|_| twice(n))).collect::<Result<Vec<_>>>()?;
        let r: Vec<&[f32]> = read.iter().map(|v| v.as_slice()).collect();
        let mut w: Vec<&mut [f32]> = write.iter_mut().map(|v| v.as_mut_slice()).collect();
        k.twin(&r, &mut w);
        Ok(())
    }
}
