//! The shader registry: every `shaders/<stem>.wgsl`, embedded with `include_str!`,
//! with the `shaders/common/*.wgsl` files it uses, its entry points and the
//! buffers of its bind group (from its [`Kernel`] impl).
//!
//! A kernel's source is its own file preceded by the commons it uses (plain
//! concatenation, no templating), so naga validates exactly what runs. Adding a
//! kernel is one line of the table in [`crate::kernels`]: it declares the
//! kernel's module and registers its shader.


pub(super) const GEMM: &str = include_str!("../../shaders/common/gemm.wgsl");
pub(super) const TRIPLANE: &str = include_str!("../../shaders/common/triplane.wgsl");
pub(super) const RNG: &str = include_str!("../../shaders/common/rng.wgsl");
pub(super) const SE3: &str = include_str!("../../shaders/common/se3.wgsl");
pub(super) const ARGMAX: &str = include_str!("../../shaders/common/argmax.wgsl");
pub(super) const SCAN: &str = include_str!("../../shaders/common/scan.wgsl");
pub(super) const BILINEAR: &str = include_str!("../../shaders/common/bilinear.wgsl");
pub(super) const LAYOUT: &str = include_str!("../../shaders/common/layout.wgsl");

macro_rules! registry {
    ($($v:ident => $stem:ident, [$($common:ident),*], [$($entry:literal),+], $kernel:ty;)+) => {
        $(pub mod $stem;)+

        /// One WGSL shader file.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Shader {
            $(#[doc = concat!("`shaders/", stringify!($stem), ".wgsl`")] $v,)+
        }

        impl Shader {
            /// Every shader.
            pub const ALL: [Shader; [$(stringify!($stem)),+].len()] = [$(Shader::$v),+];

            /// File stem under `shaders/`.
            pub fn stem(self) -> &'static str {
                match self { $(Shader::$v => stringify!($stem),)+ }
            }

            fn own_source(self) -> &'static str {
                match self { $(Shader::$v => include_str!(concat!("../../shaders/", stringify!($stem), ".wgsl")),)+ }
            }

            fn commons(self) -> &'static [&'static str] {
                match self { $(Shader::$v => &[$($crate::kernels::registry::$common),*],)+ }
            }

            /// Entry points of this shader.
            pub fn entries(self) -> &'static [&'static str] {
                match self { $(Shader::$v => &[$($entry),+],)+ }
            }

            /// The storage buffers after the uniform at binding 0 (every entry
            /// point of a shader shares one layout).
            pub fn bindings(self) -> Bindings {
                match self { $(Shader::$v => <$kernel as $crate::kernels::Kernel>::BINDINGS,)+ }
            }
        }
    };
}


use super::Shader;

impl Shader {
    /// The full WGSL source handed to the device (commons first, then the file).
    pub fn source(self) -> String {
        let mut s = String::new();
        for c in self.commons() {
            s.push_str(c);
            s.push('\n');
        }
        s.push_str(self.own_source());
        s
    }

    /// (read-only, read-write) storage buffers after the uniform at binding 0
    /// (the same for every entry point of a shader).
    pub fn layout(self, _entry: &str) -> (u32, u32) {
        self.bindings().counts()
    }
}
