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

/// Scalar kind of a `Params` member, flattened over vectors and arrays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScalarKind {
    /// `u32`
    U32,
    /// `i32`
    I32,
    /// `f32`
    F32,
}

/// A Rust type that can mirror a WGSL uniform member: its scalar kind and how
/// many scalars it holds (`[u32; 3]` is `(U32, 3)`, like `array<u32, 3>` or `vec3<u32>`).
pub trait Mirror {
    /// Scalar kind.
    const KIND: ScalarKind;
    /// Scalars.
    const COUNT: u32;
}
impl Mirror for u32 {
    const KIND: ScalarKind = ScalarKind::U32;
    const COUNT: u32 = 1;
}
impl Mirror for i32 {
    const KIND: ScalarKind = ScalarKind::I32;
    const COUNT: u32 = 1;
}
impl Mirror for f32 {
    const KIND: ScalarKind = ScalarKind::F32;
    const COUNT: u32 = 1;
}
impl<E: Mirror, const N: usize> Mirror for [E; N] {
    const KIND: ScalarKind = E::KIND;
    const COUNT: u32 = E::COUNT * N as u32;
}

/// One WGSL `Params` member and the Rust field (or array element) that mirrors
/// it, as the registry line lists it; `tests/engine/shaders.rs` checks every
/// one against naga's layout of the shader.
#[derive(Debug, Clone, Copy)]
pub struct ParamsMember {
    /// The WGSL member's name.
    pub wgsl: &'static str,
    /// The Rust field (`_p[1]` for an array element).
    pub rust: &'static str,
    /// Byte offset in the Rust struct.
    pub offset: usize,
    /// Bytes.
    pub size: usize,
    /// Scalar kind.
    pub kind: ScalarKind,
    /// Scalars.
    pub count: u32,
}

/// Kind, scalar count and size of the Rust member a (never called) accessor names.
pub(super) fn shape<T, F: Mirror>(_field: impl Fn(&T) -> &F) -> (ScalarKind, u32, usize) {
    (F::KIND, F::COUNT, std::mem::size_of::<F>())
}

/// The Rust side of one member: `name` (same name both sides), `wgsl = rust`
/// (padding renamed) or `wgsl = rust[i]` (element `i` of a Rust array).
macro_rules! member {
    ($T:ty, $w:ident) => {{
        let (kind, count, size) = $crate::kernels::registry::shape(|p: &$T| &p.$w);
        $crate::kernels::ParamsMember {
            wgsl: stringify!($w),
            rust: stringify!($w),
            offset: std::mem::offset_of!($T, $w),
            size,
            kind,
            count,
        }
    }};
    ($T:ty, $w:ident, $r:ident) => {{
        let (kind, count, size) = $crate::kernels::registry::shape(|p: &$T| &p.$r);
        $crate::kernels::ParamsMember {
            wgsl: stringify!($w),
            rust: stringify!($r),
            offset: std::mem::offset_of!($T, $r),
            size,
            kind,
            count,
        }
    }};
    ($T:ty, $w:ident, $r:ident [$i:literal]) => {{
        let (kind, count, size) = $crate::kernels::registry::shape(|p: &$T| &p.$r[$i]);
        $crate::kernels::ParamsMember {
            wgsl: stringify!($w),
            rust: concat!(stringify!($r), "[", stringify!($i), "]"),
            offset: std::mem::offset_of!($T, $r) + $i * size,
            size,
            kind,
            count,
        }
    }};
}

macro_rules! registry {
    ($($v:ident => $stem:ident, [$($common:ident),*], [$($entry:literal),+], $kernel:ty;
        { $( $w:ident $( = $r:ident $( [$i:literal] )? )? ),* $(,)? };)+) => {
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

            /// The members of the WGSL `Params`, in order, each with the Rust
            /// field of the kernel's params that mirrors it (from its registry line).
            pub fn params_members(self) -> Vec<$crate::kernels::ParamsMember> {
                match self {
                    $(Shader::$v => {
                        type P = <$kernel as $crate::kernels::Kernel>::Params;
                        vec![$( member!(P, $w $( , $r $( [$i] )? )? ) ),*]
                    })+
                }
            }

            /// Size and type name of the kernel's Rust params.
            pub fn params_type(self) -> (usize, &'static str) {
                match self {
                    $(Shader::$v => {
                        type P = <$kernel as $crate::kernels::Kernel>::Params;
                        (std::mem::size_of::<P>(), std::any::type_name::<P>())
                    })+
                }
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
