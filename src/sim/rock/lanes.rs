//! (a `Kernel`) ⇒ its result, compiled for and run with the widest vector instructions the processor has.
//!
//! The hot loops of the rock (the strength field's normals, smoothing and exponentials;
//! the cut's rows of cells) are written over plain arrays of [`LANES`] numbers, which
//! the compiler turns into the vector instructions of the function they are inlined
//! into: AVX-512 or AVX2 where the processor has them, the baseline SSE2 otherwise.
//! They use IEEE additions, multiplications, divisions, square roots, comparisons and
//! bit operations only (no fused multiply-add, sums kept per lane in a fixed order), so
//! every code path gives the same bits. (`batch_fk` does the same for the kinematics;
//! `wide`'s types are fixed to SSE2 in this build, half as wide as AVX2.)

/// Numbers a hot loop handles at once.
pub(super) const LANES: usize = 8;

/// A block of work that [`vectorised`] compiles three times: for AVX-512, for AVX2 and
/// as baseline code. Its `run` must be `#[inline(always)]`, and so must the hot
/// functions it calls, so that all of it is compiled into each of the three.
pub(super) trait Kernel {
    type Output;
    fn run(self) -> Self::Output;
}

/// Runs `kernel` compiled for the widest vectors the processor has.
#[inline]
pub(super) fn vectorised<K: Kernel>(kernel: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the processor has AVX-512F.
            return unsafe { with_avx512(kernel) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2.
            return unsafe { with_avx2(kernel) };
        }
    }
    kernel.run()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn with_avx512<K: Kernel>(kernel: K) -> K::Output {
    kernel.run()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn with_avx2<K: Kernel>(kernel: K) -> K::Output {
    kernel.run()
}

/// The baseline code only: for tests that hold the vector paths to it.
#[cfg(test)]
pub(super) fn baseline<K: Kernel>(kernel: K) -> K::Output {
    kernel.run()
}
