//! The Voronoi kernels' only `unsafe` code: square roots four at a time.
//!
//! `libm::sqrtf` is one `sqrtss` per call, which the compiler cannot widen, and the square roots
//! of a row were half the time of a field with 256 cells. `sqrtps` computes the same IEEE 754
//! correctly rounded square root per lane, so the bits equal `libm::sqrtf`'s (a test checks).
//! Elsewhere than x86_64 the plain loop runs.
#![allow(unsafe_code)]

/// `v[i] = √v[i]`, bit for bit `libm::sqrtf`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(super) fn sqrt_lanes<const N: usize>(v: &mut [f32; N]) {
    use core::arch::x86_64::{_mm_loadu_ps, _mm_sqrt_ps, _mm_storeu_ps};
    for c in v.chunks_exact_mut(4) {
        // SAFETY: SSE is part of the x86_64 baseline, so the intrinsics exist on every x86_64
        // CPU; `c` is four valid, writable, contiguous floats, and the load and store are
        // unaligned ones.
        unsafe { _mm_storeu_ps(c.as_mut_ptr(), _mm_sqrt_ps(_mm_loadu_ps(c.as_ptr()))) };
    }
    for x in v.chunks_exact_mut(4).into_remainder() {
        *x = libm::sqrtf(*x);
    }
}

/// `v[i] = √v[i]`.
#[cfg(not(target_arch = "x86_64"))]
#[inline(always)]
pub(super) fn sqrt_lanes<const N: usize>(v: &mut [f32; N]) {
    for x in v.iter_mut() {
        *x = libm::sqrtf(*x);
    }
}
