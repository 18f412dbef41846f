//! A backend that computes nothing and counts: floating-point operations and
//! bytes moved per kernel run, from each kernel's [`Kernel::work`], so the
//! benchmark can state the work of each stage exactly for any config. It also
//! records the largest tensor it was asked for, which sizes the refinement's
//! crop chunks to the adapter's limits.
use std::cell::{Cell, RefCell};

use super::{Backend, Bufs};
use crate::error::Result;
use crate::kernels::{Kernel, Work};

/// The counting backend; tensors are their lengths.
#[derive(Default)]
pub struct CountBackend {
    /// The value every element of a [`Backend::read`] has (the pipeline reads
    /// back only counters, so this sets e.g. the number of refined grasps).
    pub read_value: f32,
    w: RefCell<Work>,
    marks: RefCell<Vec<Work>>,
    largest: Cell<usize>,
}

impl CountBackend {
    /// A counter whose reads return `read_value` in every element.
    pub fn with_reads(read_value: f32) -> Self {
        Self { read_value, ..Default::default() }
    }
    /// Work so far.
    pub fn work(&self) -> Work {
        *self.w.borrow()
    }
    /// The running totals at every [`Backend::sync`] or [`Backend::flush`] (stage boundaries of the pipeline).
    pub fn marks(&self) -> Vec<Work> {
        self.marks.borrow().clone()
    }
    /// The largest tensor (elements) any op produced or was given so far.
    pub fn largest_tensor(&self) -> usize {
        self.largest.get()
    }
    /// Forget the largest tensor so far (e.g. after the weights were uploaded).
    pub fn reset_largest(&self) {
        self.largest.set(0);
    }
    fn out(&self, n: usize) -> Result<usize> {
        self.largest.set(self.largest.get().max(n));
        Ok(n)
    }
}

impl Backend for CountBackend {
    type T = usize;
    fn name(&self) -> String {
        "counter".into()
    }
    fn upload(&self, data: &[f32]) -> Result<usize> {
        self.out(data.len())
    }
    fn read(&self, t: &usize) -> Result<Vec<f32>> {
        Ok(vec![self.read_value; *t])
    }
    fn alloc(&self, n: usize) -> Result<usize> {
        self.out(n)
    }
    fn run<K: Kernel>(&self, k: &K, bufs: Bufs<'_, usize>) -> Result<()> {
        bufs.checked::<K>()?;
        let mut t = self.w.borrow_mut();
        *t = *t + k.work();
        Ok(())
    }
    fn sync(&self) {
        let w = self.work();
        self.marks.borrow_mut().push(w);
    }
    fn flush(&self) {
        self.sync();
    }
}
