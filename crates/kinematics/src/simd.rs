//! Runtime choice of the vector width for the batch loops (batch FK, voxel indexing).
//!
//! The workspace is built for baseline x86-64 (SSE2: 2 f64 per instruction). [`widest_fn!`]
//! compiles a loop body again for AVX-512 (8) and AVX2 (4) and picks the widest the CPU has
//! at run time. The bits do not change: only the lanes widen; Rust never reorders or contracts
//! floating-point operations, so enabling a feature set that includes FMA does not fuse a
//! product and a sum. The tests check the wide builds against the baseline one.

/// `widest_fn!(vis fn name / name_baseline(args) { body })` defines `name`, which runs `body`
/// compiled for the widest vector unit of this CPU, and `name_baseline`, the same body for the
/// baseline target (the reference the tests compare against). The body should be
/// `#[inline(always)]` code: a call that is not inlined stays baseline. Exported (hidden) for
/// the other crates' hot loops (`modex-dynamics`' passes), so there is one dispatch to audit.
#[doc(hidden)]
#[macro_export]
macro_rules! widest_fn {
    ($(#[$meta:meta])* $vis:vis fn $name:ident / $baseline:ident ($($arg:ident : $ty:ty),* $(,)?) $(-> $ret:ty)? $body:block) => {
        $(#[$meta])*
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f,avx512dq")]
                fn avx512($($arg: $ty),*) $(-> $ret)? {
                    $baseline($($arg),*)
                }
                #[target_feature(enable = "avx2")]
                fn avx2($($arg: $ty),*) $(-> $ret)? {
                    $baseline($($arg),*)
                }
                if std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512dq")
                {
                    // Runtime-detected target features are the one use of `unsafe` here.
                    #[allow(unsafe_code)]
                    // SAFETY: the CPU supports AVX-512F and AVX-512DQ, checked just above.
                    return unsafe { avx512($($arg),*) };
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    #[allow(unsafe_code)]
                    // SAFETY: the CPU supports AVX2, checked just above.
                    return unsafe { avx2($($arg),*) };
                }
            }
            $baseline($($arg),*)
        }

        /// The baseline-target build of the same body.
        #[inline(always)]
        fn $baseline($($arg: $ty),*) $(-> $ret)? $body
    };
}

pub(crate) use widest_fn;
