//! Row products with a small inner and output size (docs/performance.md, change 17).
//!
//! Most products of the training step have M = B·K = 1280 rows and an inner and
//! an output size of 1 to 64 (the output layer's (M, H)·(H, 2), the logits, the
//! decoder's skip products, the input gradients `G Wᵀ` of every layer). For these
//! gemm's packing, dispatch and tiles cost more than the arithmetic: a
//! (1280, 2)·(2, 16) product took 261 k instructions for 41 k multiplications.
//! Here each block of rows keeps its outputs in registers, eight columns per
//! vector, and adds `a[r][i] · b[i][..]` for i = 0, 1, …, k − 1 in that order: no
//! packing of `a`, and `b` (at most 64 × 64) copied once into rows padded to a
//! multiple of 8 columns.
//!
//! That is the order of gemm's own FMA microkernels where k fits one depth block
//! (gemm 0.15.5 takes k ≤ 512 in one), so for k ≠ 2 and at least two rows the
//! kernel gives gemm's bits on a CPU with FMA (test
//! `narrow_products_equal_gemm_to_the_bit` in `fused`). gemm runs k ≤ 2 in
//! `gevv`, with a separate multiply and add: for k = 1 that is the kernel's value
//! too, and k = 2 has its own loop here, [`gevv2`], with gemm's formula. A single
//! row (gemm's `gemv`) stays with gemm.
//!
//! Self-contained (no crate imports), so `examples/narrow_gemm.rs` can include it.

/// Output columns per vector: one AVX register of f32.
const LANES: usize = 8;

/// The widest output the kernel keeps in registers: 8 vectors.
pub const MAX_N: usize = 8 * LANES;

/// Whether [`product`] takes an (m × k)·(k × n) product: outputs of at most
/// [`MAX_N`] columns and an inner size of at most 64.
pub fn takes(k: usize, n: usize) -> bool {
    (1..=MAX_N).contains(&n) && (1..=64).contains(&k)
}

/// `dst = a · b` (or `+=` when `acc`) for an inner size of 2, as gemm 0.15.5's
/// `gevv` forms it, each step rounded (no fused multiply-add): `a₁b₁ + a₀b₀`, and
/// `a₁b₁ + (a₀b₀ + dst)` when accumulating. `a` is row-major m × 2, `b`'s element
/// (i, j) is `b[i·brs + j·bcs]`, dst row-major m × n.
///
/// # Safety
/// `dst` must be valid for m × n writes, and for reads when `acc`.
pub unsafe fn gevv2(
    dst: *mut f32,
    acc: bool,
    a: &[f32],
    b: &[f32],
    (brs, bcs): (usize, usize),
    (m, n): (usize, usize),
) {
    assert!(a.len() >= 2 * m && n >= 1, "gevv2: size of a");
    assert!(b.len() > brs + (n - 1) * bcs, "gevv2: size of b");
    let (b0, b1): (Vec<f32>, Vec<f32>) = (0..n).map(|j| (b[j * bcs], b[brs + j * bcs])).unzip();
    for (r, ar) in a.chunks_exact(2).take(m).enumerate() {
        // SAFETY: row r < m of the caller's m × n dst.
        let d = unsafe { std::slice::from_raw_parts_mut(dst.add(r * n), n) };
        for ((d, &u), &v) in d.iter_mut().zip(&b0).zip(&b1) {
            let first = match acc {
                true => ar[0] * u + *d,
                false => ar[0] * u,
            };
            *d = ar[1] * v + first;
        }
    }
}

/// Whether this CPU runs [`product`] in AVX + FMA (and gemm in its FMA kernels).
pub fn fma_here() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// `dst (m × n, row-major) = a · b`, or `dst += a · b` when `acc` (the sum of
/// products is formed first, then added, as gemm does). `a` is the row-major
/// m × k matrix; `b`'s element (i, j) is `b[i·brs + j·bcs]`. Each output is
/// `Σ_i a[r][i] b[i][j]` summed from zero in the order i = 0, 1, …, each term one
/// fused multiply-add. The value depends neither on the row blocking nor on the
/// CPU: the AVX + FMA build and the baseline one (`f32::mul_add`) agree to the bit.
///
/// # Safety
/// `dst` must be valid for m × n writes, and for reads when `acc`. With `acc`
/// false every element is written and none is read.
pub unsafe fn product(
    dst: *mut f32,
    acc: bool,
    a: &[f32],
    b: &[f32],
    (brs, bcs): (usize, usize),
    (m, k, n): (usize, usize, usize),
) {
    assert!(takes(k, n), "narrow product: shape ({m}, {k}, {n})");
    assert!(a.len() >= m * k, "narrow product: size of a");
    assert!(
        b.len() > (k - 1) * brs + (n - 1) * bcs,
        "narrow product: size of b"
    );
    let args = Args {
        dst,
        acc,
        a,
        b,
        brs,
        bcs,
        m,
        k,
        n,
        ld: n,
    };
    for part in split(args) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: AVX and FMA are present; the caller's guarantee on dst carries over.
            unsafe { avx(part) };
            continue;
        }
        // SAFETY: the caller's guarantee on dst carries over.
        unsafe { dispatch::<false>(part) }
    }
}

/// Outputs wider than 4 vectors as two products, the first 32 columns and the
/// rest: two rows of 4 vectors share each load of `b`'s row, where one row of
/// 5 to 8 vectors needs a load per multiply-add. Each output keeps its sum
/// (same terms, same order), so the split changes no bit.
fn split(args: Args) -> impl Iterator<Item = Args> {
    const FIRST: usize = 4 * LANES;
    let (first, rest) = match args.n > FIRST {
        true => (
            Args { n: FIRST, ..args },
            Some(Args {
                // SAFETY (of the offset): column FIRST < n of every dst row.
                dst: unsafe { args.dst.add(FIRST) },
                b: &args.b[FIRST * args.bcs..],
                n: args.n - FIRST,
                ..args
            }),
        ),
        false => (args, None),
    };
    std::iter::once(first).chain(rest)
}

/// The operands of one product.
#[derive(Clone, Copy)]
struct Args<'a> {
    dst: *mut f32,
    acc: bool,
    a: &'a [f32],
    b: &'a [f32],
    brs: usize,
    bcs: usize,
    m: usize,
    k: usize,
    /// Columns of this product (of a chunk, see [`split`]).
    n: usize,
    /// Row stride of dst (the whole product's width).
    ld: usize,
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,fma")]
unsafe fn avx(args: Args) {
    // SAFETY: `dispatch` has the contract of `product`; AVX and FMA are present.
    unsafe { dispatch::<true>(args) }
}

/// Rows per block, so that a block keeps 5 to 9 vectors of sums (independent
/// chains of multiply-adds) in registers; AVX: in intrinsics (inlined into
/// [`avx`], which enables them).
#[inline(always)]
unsafe fn dispatch<const AVX: bool>(args: Args) {
    // SAFETY: `rows` has the contract of `product` (and AVX is present when AVX).
    unsafe {
        match args.n.div_ceil(LANES) {
            1 => rows::<8, 1, AVX>(args),
            2 => rows::<4, 2, AVX>(args),
            3 => rows::<3, 3, AVX>(args),
            4 => rows::<2, 4, AVX>(args),
            5 => rows::<1, 5, AVX>(args),
            6 => rows::<1, 6, AVX>(args),
            7 => rows::<1, 7, AVX>(args),
            8 => rows::<1, 8, AVX>(args),
            _ => unreachable!("narrow product: at most {MAX_N} columns"),
        }
    }
}

/// All rows: `b` copied into rows of NC vectors (zero-padded), then blocks of R
/// rows, then the rest one by one.
#[inline(always)]
unsafe fn rows<const R: usize, const NC: usize, const AVX: bool>(args: Args) {
    let Args {
        b, brs, bcs, k, n, ..
    } = args;
    let mut w = vec![[[0f32; LANES]; NC]; k];
    for (i, row) in w.iter_mut().enumerate() {
        row.as_flattened_mut()[..n]
            .iter_mut()
            .enumerate()
            .for_each(|(j, d)| *d = b[i * brs + j * bcs]);
    }
    let mut r = 0;
    while r + R <= args.m {
        // SAFETY: rows r..r + R < m (and AVX is present when AVX).
        unsafe { block_in::<R, NC, AVX>(args, &w, r) };
        r += R;
    }
    while r < args.m {
        // SAFETY: row r < m.
        unsafe { block_in::<1, NC, AVX>(args, &w, r) };
        r += 1;
    }
}

/// [`block_avx`] when AVX, else [`block`].
///
/// # Safety
/// Rows r..r + R < m; AVX present when AVX.
#[inline(always)]
unsafe fn block_in<const R: usize, const NC: usize, const AVX: bool>(
    args: Args,
    w: &[[[f32; LANES]; NC]],
    r: usize,
) {
    #[cfg(target_arch = "x86_64")]
    if AVX {
        // SAFETY: the caller's guarantees.
        return unsafe { block_avx::<R, NC>(args, w, r) };
    }
    // SAFETY: the caller's guarantees.
    unsafe { block::<R, NC>(args, w, r) }
}

/// [`block`] in AVX and FMA intrinsics: the same fused multiply-adds in the same
/// order, one vector of 8 columns per instruction (the compiler did not vectorise
/// a block of rows by itself); the last, partial vector of a row through a mask.
///
/// # Safety
/// Rows r..r + R < m (dst as for [`product`]), AVX and FMA present.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx,fma")]
// q and c index the sums and, as offsets, the raw rows of a and w alike.
#[allow(clippy::needless_range_loop)]
unsafe fn block_avx<const R: usize, const NC: usize>(
    args: Args,
    w: &[[[f32; LANES]; NC]],
    r: usize,
) {
    use std::arch::x86_64::*;
    let Args { a, k, n, .. } = args;
    assert!(w.len() == k && a.len() >= (r + R) * k);
    let mut s = [[_mm256_setzero_ps(); NC]; R];
    // Lanes below n − 8·(NC − 1) of the last vector.
    let tail = n - (NC - 1) * LANES;
    let mask = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    let mask = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_LT_OQ>(
        _mm256_cvtepi32_ps(mask),
        _mm256_set1_ps(tail as f32),
    ));
    // SAFETY: i < k = w.len(), (r + q)·k + i < (r + R)·k ≤ a.len(); rows of dst
    // r + q < m and columns < n (the mask stops the last vector at n), as the
    // caller guarantees.
    unsafe {
        let wp = w.as_ptr() as *const f32;
        let ap = a.as_ptr().add(r * k);
        for i in 0..k {
            let wi = wp.add(i * NC * LANES);
            for q in 0..R {
                let x = _mm256_broadcast_ss(&*ap.add(q * k + i));
                for c in 0..NC {
                    s[q][c] = _mm256_fmadd_ps(x, _mm256_loadu_ps(wi.add(c * LANES)), s[q][c]);
                }
            }
        }
        for (q, sq) in s.iter().enumerate() {
            let d = args.dst.add((r + q) * args.ld);
            for (c, &v) in sq.iter().enumerate() {
                let d = d.add(c * LANES);
                if c + 1 < NC || tail == LANES {
                    let v = match args.acc {
                        true => _mm256_add_ps(_mm256_loadu_ps(d), v),
                        false => v,
                    };
                    _mm256_storeu_ps(d, v);
                } else {
                    let v = match args.acc {
                        true => _mm256_add_ps(_mm256_maskload_ps(d, mask), v),
                        false => v,
                    };
                    _mm256_maskstore_ps(d, mask, v);
                }
            }
        }
    }
}

/// `s += x · w`, one vector, each lane one fused multiply-add (libm's `fmaf`,
/// correctly rounded, where the CPU has no FMA instruction).
#[inline(always)]
fn axpy(s: &mut [f32; LANES], x: f32, w: &[f32; LANES]) {
    for l in 0..LANES {
        s[l] = x.mul_add(w[l], s[l]);
    }
}

/// Rows r..r + R: sums in registers, then written (or added) to dst.
#[inline(always)]
unsafe fn block<const R: usize, const NC: usize>(args: Args, w: &[[[f32; LANES]; NC]], r: usize) {
    let Args { a, k, n, .. } = args;
    assert_eq!(w.len(), k);
    let x: [&[f32]; R] = std::array::from_fn(|q| &a[(r + q) * k..][..k]);
    let mut s = [[[0f32; LANES]; NC]; R];
    for (i, wi) in w.iter().enumerate() {
        for q in 0..R {
            // SAFETY: i < w.len() = k = x[q].len(). Unchecked, because a bounds check
            // here kept the sums from staying in registers.
            let xi = unsafe { *x[q].get_unchecked(i) };
            for c in 0..NC {
                axpy(&mut s[q][c], xi, &wi[c]);
            }
        }
    }
    for (q, sq) in s.iter().enumerate() {
        // SAFETY: row r + q < m, columns < n: inside the caller's m × n dst.
        let d = unsafe { args.dst.add((r + q) * args.ld) };
        for (j, &v) in sq.as_flattened()[..n].iter().enumerate() {
            // SAFETY: as above; read only when acc (dst initialised then).
            unsafe {
                if args.acc {
                    *d.add(j) += v;
                } else {
                    d.add(j).write(v);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(len: usize, seed: u32) -> Vec<f32> {
        let mut state = seed.wrapping_mul(2_654_435_761).wrapping_add(1);
        (0..len)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 17;
                state ^= state << 5;
                (state % 2001) as f32 / 1000.0 - 1.0
            })
            .collect()
    }

    /// The product in f64, for the reference.
    fn exact(
        a: &[f32],
        b: &[f32],
        (brs, bcs): (usize, usize),
        (m, k, n): (usize, usize, usize),
    ) -> Vec<f64> {
        let mut out = vec![0f64; m * n];
        for r in 0..m {
            for j in 0..n {
                out[r * n + j] = (0..k)
                    .map(|i| a[r * k + i] as f64 * b[i * brs + j * bcs] as f64)
                    .sum();
            }
        }
        out
    }

    /// Against the f64 product, plain and transposed `b`, with and without
    /// accumulation, for row counts with a tail after the blocks and every vector
    /// count 1..=8 (widths not a multiple of 8 among them).
    #[test]
    fn narrow_product_matches_the_exact_product() {
        for &(m, k, n) in &[
            (1, 1, 1),
            (7, 2, 16),
            (9, 16, 2),
            (13, 15, 6),
            (6, 6, 15),
            (5, 30, 21),
            (11, 50, 30),
            (3, 7, 37),
            (7, 6, 50),
            (5, 64, 64),
            (4, 3, 57),
        ] {
            let a = values(m * k, 1 + m as u32);
            for transposed in [false, true] {
                let (b, strides) = match transposed {
                    false => (values(k * n, 2 + k as u32), (n, 1)),
                    true => (values(n * k, 3 + n as u32), (1, k)),
                };
                let want = exact(&a, &b, strides, (m, k, n));
                let init = values(m * n, 4);
                for acc in [false, true] {
                    let mut dst = if acc {
                        init.clone()
                    } else {
                        vec![f32::NAN; m * n]
                    };
                    // SAFETY: dst holds m × n initialised values.
                    unsafe { product(dst.as_mut_ptr(), acc, &a, &b, strides, (m, k, n)) };
                    for (i, (&got, &w)) in dst.iter().zip(&want).enumerate() {
                        let w = if acc { w + init[i] as f64 } else { w };
                        let bound = 1e-6 * (k as f64 + 1.0) * (1.0 + w.abs());
                        assert!(
                            (got as f64 - w).abs() <= bound,
                            "({m}, {k}, {n}) transposed {transposed} acc {acc} [{i}]: {got} vs {w}"
                        );
                    }
                }
            }
        }
    }

    /// Each output is the sum from zero in the order i = 0, 1, …, of fused
    /// multiply-adds, whatever the row blocking: equal to the bit to a scalar loop,
    /// also in the tail rows, and in the baseline (non-AVX) build of the kernel.
    #[test]
    fn narrow_product_sums_in_index_order_in_every_build() {
        for &(m, k, n) in &[
            (9, 16, 2),
            (5, 15, 6),
            (3, 30, 30),
            (3, 13, 64),
            (7, 20, 50),
        ] {
            let (a, b) = (values(m * k, 5), values(k * n, 6));
            let mut want = vec![0f32; m * n];
            for r in 0..m {
                for j in 0..n {
                    let mut s = 0f32;
                    (0..k).for_each(|i| s = a[r * k + i].mul_add(b[i * n + j], s));
                    want[r * n + j] = s;
                }
            }
            let mut got = vec![0f32; m * n];
            // SAFETY: got holds m × n values.
            unsafe { product(got.as_mut_ptr(), false, &a, &b, (n, 1), (m, k, n)) };
            assert_eq!(got, want, "({m}, {k}, {n})");
            // The baseline build of the same kernel.
            let mut base = vec![0f32; m * n];
            let args = Args {
                dst: base.as_mut_ptr(),
                acc: false,
                a: &a,
                b: &b,
                brs: n,
                bcs: 1,
                m,
                k,
                n,
                ld: n,
            };
            for part in split(args) {
                // SAFETY: base holds m × n values.
                unsafe { dispatch::<false>(part) };
            }
            assert_eq!(base, want, "({m}, {k}, {n}) baseline build");
            // And all vectors of a row in one block (no split): the same bits.
            let mut whole = vec![0f32; m * n];
            // SAFETY: whole holds m × n values.
            unsafe {
                dispatch::<false>(Args {
                    dst: whole.as_mut_ptr(),
                    ..args
                })
            };
            assert_eq!(whole, want, "({m}, {k}, {n}) unsplit");
        }
    }
}
