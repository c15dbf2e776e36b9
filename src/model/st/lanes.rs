//! The spatial transformers' f32 kernels (insert, its backward, extract), eight
//! steps of a window at a time (AVX2; docs/performance.md, change 18).
//!
//! The scalar kernels of the parent module compute, step by step, the window
//! weight and its derivatives ([`Frame::at`]), the interpolation position
//! ([`lerp_at`]) and the products of the D values, and only then add into the
//! canvas or the gradient. Only that last addition depends on the step
//! before. So these kernels compute everything else for eight steps at once
//! in vector registers, with selects where the scalar code branches, and keep
//! the additions in a short scalar loop in step order. The extract has no
//! such addition: eight samples are computed and stored at once.
//!
//! Every value goes through the same IEEE operations in the same order as in
//! the scalar kernels (a select picks one of the values the branch would
//! have computed; no fused multiply-add), so the results are equal to the
//! bit, on any CPU: where AVX2 is missing, or a window bound is not finite,
//! the scalar kernel runs. The tests hold the two to the bit.

use rand::{Rng, SeedableRng};

use super::{backward_with, extract_forward_d, insert_scaled_d, BackwardArgs, Dims, Edges, Held};

/// `insert_scaled` in f32 for D = 1, 2, 3: `canvas[t, d] += scale * (w(t) * x_hat(u(t)))`.
pub fn insert_scaled<const D: usize>(
    args: (&[f32], f32, f32, Edges, Dims, f32),
    canvas: &mut [f32],
) {
    #[cfg(target_arch = "x86_64")]
    if let Some(win) = avx::usable(args.1, args.2, args.3, args.4) {
        // SAFETY: `usable` checked that the CPU has AVX2.
        return unsafe { avx::insert_scaled::<D>(&win, args, canvas) };
    }
    insert_scaled_d::<f32, D>(args, canvas)
}

/// `insert_backward_scaled` in f32 for D = 1, 2, 3, adding into `g_x_hat` through
/// the scalar kernel's accumulator ([`Held`]), in the same order.
pub fn insert_backward_scaled<const D: usize>(
    args: BackwardArgs<f32>,
    g_x_hat: &mut [f32],
) -> (f32, f32) {
    #[cfg(target_arch = "x86_64")]
    if let Some(win) = avx::usable(args.1, args.2, args.3, args.4) {
        // SAFETY: `usable` checked that the CPU has AVX2.
        return unsafe { avx::insert_backward_scaled::<D>(&win, args, g_x_hat) };
    }
    backward_with(args, Held::<f32, D>::new(g_x_hat))
}

/// `extract_forward` in f32 for D = 1, 2, 3: `out[j, d] = tau(A + j (B − A) / (L − 1))`.
pub fn extract<const D: usize>(tau: &[f32], a: f32, b: f32, dims: Dims, out: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if let Some(window) = avx::extract_usable(a, b, dims.steps) {
        // SAFETY: `extract_usable` checked that the CPU has AVX2.
        return unsafe { avx::extract::<D>(tau, window, dims, out) };
    }
    super::extract_forward_d::<f32, D>(tau, a, b, dims, out)
}

#[cfg(target_arch = "x86_64")]
mod avx {
    use std::arch::x86_64::*;

    use super::super::{span, to_steps, Accumulator, BackwardArgs, Dims, Edges, Frame, Held};

    /// An insert window in step units and its span.
    pub struct Window {
        frame: Frame<f32>,
        t0: usize,
        n: usize,
    }

    /// The insert's window; None where a bound is not finite or the CPU lacks AVX2.
    pub fn usable(a: f32, b: f32, edges: Edges, dims: Dims) -> Option<Window> {
        let (pa, pb) = to_steps(a, b, dims.steps);
        if !(pa.is_finite() && pb.is_finite() && is_x86_feature_detected!("avx2")) {
            return None;
        }
        let range = span(pa, pb, edges, dims.steps);
        Some(Window {
            frame: Frame::new(pa, pb, edges, dims.sub),
            t0: range.start,
            n: range.len(),
        })
    }

    /// Eight steps' window and interpolation, as [`Frame::at`] and [`lerp_at`] give them.
    struct Lanes {
        w: __m256,
        dw_da: __m256,
        dw_db: __m256,
        du_da: __m256,
        du_db: __m256,
        f: __m256,
        /// All ones where the position is inside `[0, L − 1]`.
        inside: __m256,
        j: __m256i,
    }

    /// `if mask { x } else { y }` per lane.
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn pick(mask: __m256, x: __m256, y: __m256) -> __m256 {
        _mm256_blendv_ps(y, x, mask)
    }

    /// [`Frame::at`]'s `ramp`: (value, derivative).
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn ramp(x: __m256) -> (__m256, __m256) {
        let (zero, one) = (_mm256_setzero_ps(), _mm256_set1_ps(1.0));
        let le0 = _mm256_cmp_ps::<_CMP_LE_OQ>(x, zero);
        let ge1 = _mm256_cmp_ps::<_CMP_GE_OQ>(x, one);
        let value = pick(le0, zero, pick(ge1, one, x));
        (value, pick(_mm256_or_ps(le0, ge1), zero, one))
    }

    /// Steps t0 + i, i = 0..8, of the window.
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn lanes(frame: &Frame<f32>, t0: usize, sub: usize) -> Lanes {
        let (zero, one, half) = (
            _mm256_setzero_ps(),
            _mm256_set1_ps(1.0),
            _mm256_set1_ps(0.5),
        );
        let (pa, pb) = (_mm256_set1_ps(frame.pa), _mm256_set1_ps(frame.pb));
        let ti = _mm256_add_epi32(
            _mm256_set1_epi32(t0 as i32),
            _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
        );
        let tf = _mm256_cvtepi32_ps(ti);
        let (lo, dlo) = match frame.edges.open_start {
            true => (one, zero),
            false => ramp(_mm256_add_ps(_mm256_sub_ps(tf, pa), half)),
        };
        let (up, dup) = match frame.edges.open_end {
            true => (one, zero),
            false => ramp(_mm256_add_ps(_mm256_sub_ps(pb, tf), half)),
        };
        let neg_dlo = _mm256_xor_ps(dlo, _mm256_set1_ps(-0.0));
        let u_rate = _mm256_set1_ps(frame.u_rate);
        let u = _mm256_mul_ps(_mm256_sub_ps(tf, pa), u_rate);
        let (du_da, du_db) = match frame.floored {
            true => (_mm256_xor_ps(u_rate, _mm256_set1_ps(-0.0)), zero),
            false => {
                let du_rate = _mm256_set1_ps(frame.du_rate);
                (
                    _mm256_mul_ps(du_rate, _mm256_sub_ps(pb, tf)),
                    _mm256_mul_ps(du_rate, _mm256_sub_ps(tf, pa)),
                )
            }
        };
        let (j, f, inside) = lerp(u, sub);
        Lanes {
            w: _mm256_mul_ps(lo, up),
            dw_da: _mm256_mul_ps(neg_dlo, up),
            dw_db: _mm256_mul_ps(lo, dup),
            du_da,
            du_db,
            f,
            inside,
            j,
        }
    }

    /// [`lerp_at`]`(pos, n)` per lane: (left neighbour, weight of the right one, all
    /// ones where the position is inside `[0, n − 1]`). Truncation is floor where
    /// 0 < pos < n − 1, the only case it is used.
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn lerp(pos: __m256, n: usize) -> (__m256i, __m256, __m256) {
        let (zero, one) = (_mm256_setzero_ps(), _mm256_set1_ps(1.0));
        let hi = _mm256_set1_ps((n - 1) as i32 as f32);
        let last = _mm256_set1_epi32((n - 2) as i32);
        let le0 = _mm256_cmp_ps::<_CMP_LE_OQ>(pos, zero);
        let gehi = _mm256_cmp_ps::<_CMP_GE_OQ>(pos, hi);
        let outside = _mm256_or_ps(le0, gehi);
        let jm = _mm256_min_epi32(_mm256_cvttps_epi32(pick(outside, zero, pos)), last);
        let fm = _mm256_sub_ps(pos, _mm256_cvtepi32_ps(jm));
        let j = _mm256_castps_si256(pick(
            le0,
            zero,
            pick(gehi, _mm256_castsi256_ps(last), _mm256_castsi256_ps(jm)),
        ));
        let f = pick(le0, zero, pick(gehi, one, fm));
        let inside = _mm256_xor_ps(outside, _mm256_castsi256_ps(_mm256_set1_epi32(-1)));
        (j, f, inside)
    }

    /// The extract's window: None where a bound is not finite or the CPU lacks AVX2.
    pub fn extract_usable(a: f32, b: f32, steps: usize) -> Option<(f32, f32)> {
        let (pa, pb) = to_steps(a, b, steps);
        (pa.is_finite() && pb.is_finite() && is_x86_feature_detected!("avx2")).then_some((pa, pb))
    }

    /// `extract_forward` for D = 1, 2, 3 from the window in step units, eight
    /// sub-trajectory samples at a time.
    #[target_feature(enable = "avx2")]
    pub unsafe fn extract<const D: usize>(
        tau: &[f32],
        (pa, pb): (f32, f32),
        dims: Dims,
        out: &mut [f32],
    ) {
        let (steps, sub) = (dims.steps, dims.sub);
        assert!(tau.len() == steps * D && out.len() == sub * D && steps >= 2);
        // As the scalar kernel: one division per call.
        let stride = (pb - pa) / ((sub - 1) as i32 as f32);
        let (pa_v, stride_v, one) = (
            _mm256_set1_ps(pa),
            _mm256_set1_ps(stride),
            _mm256_set1_ps(1.0),
        );
        for c in (0..sub).step_by(8) {
            let jv = _mm256_add_epi32(
                _mm256_set1_epi32(c as i32),
                _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
            );
            let s = _mm256_add_ps(pa_v, _mm256_mul_ps(stride_v, _mm256_cvtepi32_ps(jv)));
            let (i, f, _) = lerp(s, steps);
            let omf = _mm256_sub_ps(one, f);
            let count = (sub - c).min(8);
            for d in 0..D {
                let (x0, x1) = neighbours::<D>(tau, i, d);
                let v = store(_mm256_add_ps(_mm256_mul_ps(x0, omf), _mm256_mul_ps(x1, f)));
                for (k, &v) in v.iter().enumerate().take(count) {
                    out[(c + k) * D + d] = v;
                }
            }
        }
    }

    /// x_hat at rows j and j + 1, dimension d, per lane.
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn neighbours<const D: usize>(x_hat: &[f32], j: __m256i, d: usize) -> (__m256, __m256) {
        debug_assert!(x_hat.len() >= 2 * D);
        let row = _mm256_mullo_epi32(j, _mm256_set1_epi32(D as i32));
        let i0 = _mm256_add_epi32(row, _mm256_set1_epi32(d as i32));
        let i1 = _mm256_add_epi32(i0, _mm256_set1_epi32(D as i32));
        // j is in [0, n − 2] (lerp), so both rows are inside the n rows of D values.
        // Scalar loads, not `vgatherdps`: with the gather the kernels' test failed under
        // every qemu CPU model (natively it passed; docs/performance.md, change 18).
        // One bounds check for all sixteen loads: every i0 ≥ 0 and i1 < len.
        let below = _mm256_cmpgt_epi32(_mm256_setzero_si256(), i0);
        let above = _mm256_cmpgt_epi32(i1, _mm256_set1_epi32(x_hat.len() as i32 - 1));
        assert!(
            _mm256_movemask_epi8(_mm256_or_si256(below, above)) == 0,
            "lanes: an interpolation row outside x_hat"
        );
        let mut at = [0i32; 8];
        _mm256_storeu_si256(at.as_mut_ptr() as *mut __m256i, i0);
        let p = x_hat.as_ptr();
        // SAFETY: checked above, at[k] and at[k] + D are in 0..x_hat.len().
        let g0: [f32; 8] = std::array::from_fn(|k| unsafe { *p.add(at[k] as usize) });
        let g1: [f32; 8] = std::array::from_fn(|k| unsafe { *p.add(at[k] as usize + D) });
        (_mm256_loadu_ps(g0.as_ptr()), _mm256_loadu_ps(g1.as_ptr()))
    }

    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn store(v: __m256) -> [f32; 8] {
        let mut out = [0f32; 8];
        _mm256_storeu_ps(out.as_mut_ptr(), v);
        out
    }

    #[target_feature(enable = "avx2")]
    pub unsafe fn insert_scaled<const D: usize>(
        win: &Window,
        (x_hat, _, _, _, dims, scale): (&[f32], f32, f32, Edges, Dims, f32),
        canvas: &mut [f32],
    ) {
        assert!(x_hat.len() == dims.sub * D && canvas.len() == dims.steps * D);
        let one = _mm256_set1_ps(1.0);
        let scale = _mm256_set1_ps(scale);
        for c in (0..win.n).step_by(8) {
            let l = lanes(&win.frame, win.t0 + c, dims.sub);
            let g = one_minus(l.f, one);
            let mut add = [[0f32; 8]; D];
            for (d, add) in add.iter_mut().enumerate() {
                let (x0, x1) = neighbours::<D>(x_hat, l.j, d);
                let v = _mm256_add_ps(_mm256_mul_ps(x0, g), _mm256_mul_ps(x1, l.f));
                *add = store(_mm256_mul_ps(scale, _mm256_mul_ps(l.w, v)));
            }
            let w = store(l.w);
            for i in 0..(win.n - c).min(8) {
                if w[i] != 0.0 {
                    let t = win.t0 + c + i;
                    for (d, add) in add.iter().enumerate() {
                        canvas[t * D + d] += add[i];
                    }
                }
            }
        }
    }

    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn one_minus(f: __m256, one: __m256) -> __m256 {
        _mm256_sub_ps(one, f)
    }

    #[target_feature(enable = "avx2")]
    pub unsafe fn insert_backward_scaled<const D: usize>(
        win: &Window,
        (x_hat, _, _, _, dims, (g_canvas, s1, s2)): BackwardArgs<f32>,
        g_x_hat: &mut [f32],
    ) -> (f32, f32) {
        assert!(x_hat.len() == dims.sub * D && g_canvas.len() == dims.steps * D);
        let (zero, one) = (_mm256_setzero_ps(), _mm256_set1_ps(1.0));
        let (s1, s2) = (_mm256_set1_ps(s1), _mm256_set1_ps(s2));
        let scale = _mm256_set1_ps((dims.steps - 1) as i32 as f32);
        let mut acc = Held::<f32, D>::new(g_x_hat);
        let (mut ga, mut gb) = (0f32, 0f32);
        for c in (0..win.n).step_by(8) {
            let l = lanes(&win.frame, win.t0 + c, dims.sub);
            let count = (win.n - c).min(8);
            let omf = one_minus(l.f, one);
            let (mut lo, mut hi) = ([[0f32; 8]; D], [[0f32; 8]; D]);
            let (mut g_w, mut g_u) = (zero, zero);
            for d in 0..D {
                let mut g = [0f32; 8];
                for (i, g) in g.iter_mut().enumerate().take(count) {
                    *g = g_canvas[(win.t0 + c + i) * D + d];
                }
                let g = _mm256_mul_ps(_mm256_mul_ps(_mm256_loadu_ps(g.as_ptr()), s1), s2);
                let (x0, x1) = neighbours::<D>(x_hat, l.j, d);
                let gw = _mm256_mul_ps(g, l.w);
                lo[d] = store(_mm256_mul_ps(gw, omf));
                hi[d] = store(_mm256_mul_ps(gw, l.f));
                let v = _mm256_add_ps(_mm256_mul_ps(x0, omf), _mm256_mul_ps(x1, l.f));
                g_w = _mm256_add_ps(g_w, _mm256_mul_ps(g, v));
                g_u = _mm256_add_ps(g_u, _mm256_mul_ps(gw, _mm256_sub_ps(x1, x0)));
            }
            let g_u = pick(l.inside, g_u, zero);
            let da = _mm256_add_ps(_mm256_mul_ps(g_w, l.dw_da), _mm256_mul_ps(g_u, l.du_da));
            let db = _mm256_add_ps(_mm256_mul_ps(g_w, l.dw_db), _mm256_mul_ps(g_u, l.du_db));
            let (da, db) = (
                store(_mm256_mul_ps(da, scale)),
                store(_mm256_mul_ps(db, scale)),
            );
            // A step whose weight and weight derivatives are all 0 adds nothing (as in
            // the scalar kernel, which skips it).
            let zero_w = _mm256_and_ps(
                _mm256_cmp_ps::<_CMP_EQ_OQ>(l.w, zero),
                _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_EQ_OQ>(l.dw_da, zero),
                    _mm256_cmp_ps::<_CMP_EQ_OQ>(l.dw_db, zero),
                ),
            );
            let skip = _mm256_movemask_ps(zero_w);
            let mut j = [0i32; 8];
            _mm256_storeu_si256(j.as_mut_ptr() as *mut __m256i, l.j);
            for i in (0..count).filter(|i| skip & (1 << i) == 0) {
                let j = j[i] as usize;
                acc.select(j);
                for d in 0..D {
                    acc.add(j, d, lo[d][i], hi[d][i]);
                }
                ga += da[i];
                gb += db[i];
            }
        }
        acc.flush();
        (ga, gb)
    }
}

/// Runs the eight-step kernels (insert, its backward, extract) and the scalar ones
/// on `per_shape` random windows of each of 15 shapes and compares them to the
/// bit: wide, narrow, floored to the minimum width, clipped at 1, at step 0,
/// every edge mode, D = 1, 2, 3, several T and L, accumulating into non-zero
/// buffers. Returns the number of windows compared (0 where the CPU has no
/// AVX2: both paths are then the scalar kernel), or the first difference.
///
/// `skid bench --check-kernels` runs it, so a CPU (or an emulator: the
/// platform matrix runs it under qemu) can be checked without the test suite;
/// with `vgatherdps` in the kernels, qemu 7.2 failed it (change 18).
pub fn check_against_scalar(per_shape: usize) -> Result<usize, String> {
    #[cfg(target_arch = "x86_64")]
    if !is_x86_feature_detected!("avx2") {
        return Ok(0);
    }
    #[cfg(not(target_arch = "x86_64"))]
    return Ok(0);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(18);
    let mut windows = 0;
    for &(steps, sub) in &[(10, 2), (57, 9), (200, 50), (200, 3), (31, 40)] {
        for dim in 1..=3 {
            let dims = Dims { steps, sub, dim };
            for case in 0..per_shape {
                compare_one(&mut rng, dims, case)?;
                windows += 1;
            }
        }
    }
    Ok(windows)
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Case `case` of the windows of [`check_against_scalar`] in shape `dims`.
fn compare_one(rng: &mut rand_pcg::Pcg64, dims: Dims, case: usize) -> Result<(), String> {
    let Dims { steps, sub, dim } = dims;
    let a: f32 = if case.is_multiple_of(7) {
        0.0
    } else {
        rng.gen_range(0.0..1.0)
    };
    let z: f32 = match case % 5 {
        0 => rng.gen_range(0.0..1e-4),
        1 => rng.gen_range(0.0..0.05),
        _ => rng.gen_range(0.0..1.2),
    };
    let b = (a + z).min(1.0);
    let edges = Edges {
        open_start: case % 4 == 1,
        open_end: b == 1.0 || case % 9 == 2,
    };
    let mut uniform =
        |n: usize, r: f32| -> Vec<f32> { (0..n).map(|_| rng.gen_range(-r..r)).collect() };
    let x_hat = uniform(sub * dim, 2.0);
    let g = uniform(steps * dim, 1.0);
    let init = uniform(steps * dim, 1.0);
    let scale = rng.gen_range(0.1..2.0);
    let what = format!("T {steps}, L {sub}, D {dim}, ({a}, {b}), {edges:?}");
    let differ = |part: &str| Err(format!("{part} differs from the scalar kernel: {what}"));

    let (mut fast, mut slow) = (init.clone(), init);
    let args = (&x_hat[..], a, b, edges, dims, scale);
    match dim {
        1 => insert_scaled::<1>(args, &mut fast),
        2 => insert_scaled::<2>(args, &mut fast),
        _ => insert_scaled::<3>(args, &mut fast),
    }
    insert_scaled_d::<f32, 0>(args, &mut slow);
    if bits(&fast) != bits(&slow) {
        return differ("insert");
    }

    let (s1, s2) = (rng.gen_range(-3.0..3.0), rng.gen_range(0.0..1.0));
    let g_init: Vec<f32> = (0..sub * dim).map(|_| rng.gen_range(-1.0..1.0)).collect();
    let (mut gf, mut gs) = (g_init.clone(), g_init);
    let args = (&x_hat[..], a, b, edges, dims, (&g[..], s1, s2));
    let rf = match dim {
        1 => insert_backward_scaled::<1>(args, &mut gf),
        2 => insert_backward_scaled::<2>(args, &mut gf),
        _ => insert_backward_scaled::<3>(args, &mut gf),
    };
    let rs = match dim {
        1 => backward_with(args, Held::<f32, 1>::new(&mut gs)),
        2 => backward_with(args, Held::<f32, 2>::new(&mut gs)),
        _ => backward_with(args, Held::<f32, 3>::new(&mut gs)),
    };
    if bits(&gf) != bits(&gs) {
        return differ("insert backward g_x_hat");
    }
    if (rf.0.to_bits(), rf.1.to_bits()) != (rs.0.to_bits(), rs.1.to_bits()) {
        return differ("insert backward (dL/da, dL/db)");
    }

    let (mut ef, mut es) = (vec![f32::NAN; sub * dim], vec![f32::NAN; sub * dim]);
    match dim {
        1 => extract::<1>(&g, a, b, dims, &mut ef),
        2 => extract::<2>(&g, a, b, dims, &mut ef),
        _ => extract::<3>(&g, a, b, dims, &mut ef),
    }
    extract_forward_d::<f32, 0>(&g, a, b, dims, &mut es);
    if bits(&ef) != bits(&es) {
        return differ("extract");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    /// The eight-step kernels against the scalar ones, to the bit, on 3,000 windows
    /// ([`super::check_against_scalar`]).
    #[test]
    fn eight_step_kernels_equal_the_scalar_kernels_bit_for_bit() {
        match super::check_against_scalar(200) {
            Ok(0) => eprintln!(
                "no AVX2 on this CPU: both paths are the scalar kernel, nothing to compare"
            ),
            Ok(n) => assert_eq!(n, 5 * 3 * 200),
            Err(e) => panic!("{e}"),
        }
    }
}
