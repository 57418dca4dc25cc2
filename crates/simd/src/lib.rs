//! Lanes of `f64` for the vector kernels of the solvers, and the choice of instruction
//! set at run time.
//!
//! [`F64x`] is a plain array with element-wise operations: inside [`dispatch`] the
//! compiler turns them into the widest vector instructions the processor running the
//! program has (AVX-512, AVX2 + FMA, or the SSE2 every x86-64 has), chosen once at run
//! time, so one binary runs on any x86-64 at the speed of a native build. Every
//! operation is an IEEE operation with one rounding (`+ - * /`, `sqrt`, the fused
//! [`F64x::mul_add`]), or an exact one (compare, select, min, max, abs), so a kernel gives
//! the same bits on every instruction set and in every lane.

mod dispatch;
mod lanes;
pub mod math;

pub use dispatch::{dispatch, force_baseline_on_this_thread, kernels};
pub use lanes::{F64x, F64x4, F64x8, Mask, from_fn};
