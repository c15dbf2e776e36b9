//! Fused dense layers with hand-written backward passes (docs/performance.md, change 4).
//!
//! The networks of Fig. 2b are small (inner sizes 1 to 64) but run on
//! M = B·K = 1280 rows, so with one dfdx op per matmul, bias, skip sum and
//! activation the step was dominated by per-op allocation and elementwise
//! passes, not arithmetic. Each network here is one tape entry: the forward
//! pass calls gemm on contiguous buffers and adds bias, skip and activation in
//! place; the backward pass walks the layers in reverse. Values follow the
//! unfused dfdx graph operation by operation (same matmuls, same addition
//! order), so only the summation order of the gradients' reductions differs.
//! The products gemm would run in its FMA microkernel with at most 64 inner and
//! output columns run in [`super::narrow`] (change 17), which gives gemm's bits.

use std::rc::Rc;

use dfdx::prelude::*;
use dfdx::tensor::Tape as _;

use super::fastmath::{avx2, elu_in_place, tanh_in_place};
use super::layers::{values, Tape, C2, T2};
use super::narrow;

/// A row-major operand of [`gemm`], possibly read transposed.
#[derive(Clone, Copy)]
struct View<'a> {
    p: &'a [f32],
    /// Stride between rows and between columns of the operand as read.
    rs: isize,
    cs: isize,
}

/// `data` as the row-major matrix it is, `cols` columns.
fn plain(data: &[f32], cols: usize) -> View<'_> {
    View {
        p: data,
        rs: cols as isize,
        cs: 1,
    }
}

/// The transpose of the row-major matrix `data` of `cols` columns.
fn trans(data: &[f32], cols: usize) -> View<'_> {
    View {
        p: data,
        rs: 1,
        cs: cols as isize,
    }
}

/// `dst (m × n) = a (m × k) · b (k × n)`, or `dst +=` when `acc`; single-threaded,
/// so results do not depend on the thread count.
fn gemm(dst: &mut [f32], acc: bool, a: View, b: View, (m, k, n): (usize, usize, usize)) {
    assert!(dst.len() == m * n, "gemm: destination size");
    assert!(
        a.p.len() >= m * k && b.p.len() >= k * n,
        "gemm: operand size"
    );
    if m == 0 || n == 0 {
        return;
    }
    // SAFETY: the asserts bound every index the strides reach: operands are dense
    // m × k and k × n matrices (or their transposes) and dst is a dense m × n one.
    unsafe { gemm_raw(dst.as_mut_ptr(), acc, a, b, (m, k, n)) }
}

/// The one call into gemm: `dst (m × n, row-major) = a · b`, or `+=` when `acc`,
/// single-threaded.
///
/// # Safety
/// `dst` must be valid for m × n writes (and reads when `acc`), and the strides of
/// `a` and `b` must stay inside their slices for an m × k and a k × n operand.
unsafe fn gemm_raw(dst: *mut f32, acc: bool, a: View, b: View, (m, k, n): (usize, usize, usize)) {
    // Products of row-major rows with at most 64 inner and output columns (the
    // forward products and input gradients of every layer here) run in
    // `narrow`, which skips gemm's packing and tiles and sums in the order gemm
    // does: the same bits (docs/performance.md, change 17). The weight gradients
    // (`a` transposed, inner size M) stay with gemm.
    if a.cs == 1 && a.rs == k as isize && m >= 2 && narrow::takes(k, n) && narrow::fma_here() {
        let strides = (b.rs as usize, b.cs as usize);
        // SAFETY: the caller's guarantee on dst and on the operands' strides.
        unsafe {
            match k {
                2 => narrow::gevv2(dst, acc, a.p, b.p, strides, (m, n)),
                _ => narrow::product(dst, acc, a.p, b.p, strides, (m, k, n)),
            }
        }
        return;
    }
    // SAFETY: the caller's guarantees.
    unsafe { gemm_only(dst, acc, a, b, (m, k, n)) }
}

/// [`gemm_raw`] always through gemm.
///
/// # Safety
/// As for [`gemm_raw`].
unsafe fn gemm_only(dst: *mut f32, acc: bool, a: View, b: View, (m, k, n): (usize, usize, usize)) {
    gemm::gemm(
        m,
        n,
        k,
        dst,
        1,
        n as isize,
        acc,
        a.p.as_ptr(),
        a.cs,
        a.rs,
        b.p.as_ptr(),
        b.cs,
        b.rs,
        if acc { 1.0 } else { 0.0 },
        1.0,
        false,
        false,
        false,
        gemm::Parallelism::None,
    )
}

/// `a (m × k) · b (k × n)` into a new buffer. gemm does not read its destination
/// when it does not accumulate, so the buffer is not zero-filled first (a memset
/// per product, docs/performance.md, change 11); the values are those of
/// [`gemm`] into a zeroed buffer, bit for bit.
fn gemm_new(a: View, b: View, (m, k, n): (usize, usize, usize)) -> Vec<f32> {
    if k == 0 || m == 0 || n == 0 {
        return vec![0f32; m * n];
    }
    assert!(
        a.p.len() >= m * k && b.p.len() >= k * n,
        "gemm: operand size"
    );
    let mut dst = Vec::<f32>::with_capacity(m * n);
    // SAFETY: the asserts bound every index the operand strides reach; dst has
    // capacity for the dense m × n result, which gemm writes in full without reading
    // it (`read_dst` false, k > 0), through the raw pointer, before `set_len`.
    unsafe {
        gemm_raw(dst.as_mut_ptr(), false, a, b, (m, k, n));
        dst.set_len(m * n);
    }
    dst
}

/// One dense layer `y = act(x W + b [+ z W_skip])`.
#[derive(Clone, Copy)]
pub struct Dense<'a> {
    pub w: &'a C2,
    pub b: &'a C2,
    /// Weight of the skip input `z` (decoder skip connections, the conditioning layer).
    pub skip: Option<&'a C2>,
    pub elu: bool,
}

impl<'a> Dense<'a> {
    /// The layer `lin` of the parameter list `w`.
    pub(super) fn new(w: &'a [C2], lin: super::Lin, elu: bool) -> Self {
        Self {
            w: &w[lin.w],
            b: &w[lin.b],
            skip: lin.skip.map(|i| &w[i]),
            elu,
        }
    }

    fn sizes(&self) -> (usize, usize) {
        *self.w.shape()
    }
}

/// `g *= elu'(.)` given the ELU output `y`: 1 for y > 0, y + 1 otherwise.
fn elu_backward(g: &mut [f32], y: &[f32]) {
    avx2(|| {
        g.iter_mut()
            .zip(y)
            .for_each(|(g, &y)| *g *= if y > 0.0 { 1.0 } else { y + 1.0 })
    });
}

/// Adds the row vector `b` to every row of `dst`.
fn add_rows(dst: &mut [f32], b: &[f32]) {
    avx2(|| {
        dst.chunks_exact_mut(b.len())
            .for_each(|row| row.iter_mut().zip(b).for_each(|(d, &v)| *d += v))
    });
}

/// Adds the column sums of `g` (rows of `b.len()`) to `b`, row after row.
fn add_col_sums(b: &mut [f32], g: &[f32]) {
    avx2(|| {
        g.chunks_exact(b.len())
            .for_each(|row| b.iter_mut().zip(row).for_each(|(d, &v)| *d += v))
    });
}

/// Takes the gradient of `t` out of `grads` (zeros if none reached it); `t` is an
/// intermediate whose gradient nothing reads after its own backward op.
fn take_grad(grads: &mut Gradients<f32, Cpu>, t: &C2) -> Result<Vec<f32>, dfdx::tensor::CpuError> {
    Ok(std::mem::take(&mut **grads.get_or_alloc_mut(t)?))
}

/// Adds `src` to the gradient of `t`.
fn add_grad(
    grads: &mut Gradients<f32, Cpu>,
    t: &C2,
    src: &[f32],
) -> Result<(), dfdx::tensor::CpuError> {
    let g = grads.get_or_alloc_mut(t)?;
    avx2(|| g.iter_mut().zip(src).for_each(|(d, s)| *d += s));
    Ok(())
}

/// A chain of dense layers as one op. `x` (M, in) is the input, `z` (M, S) the
/// skip input of the layers that have a skip weight; with `x_grad` false the
/// input is data (the detached library input) and gets no gradient.
pub fn mlp(x: T2, z: Option<T2>, layers: &[Dense], x_grad: bool) -> T2 {
    let xv = Rc::new(values(&x));
    mlp_on(x, xv, z, layers, x_grad)
}

/// [`mlp`] with `x`'s values at hand (`xv`, shared with the op that made them,
/// so they are not copied out of the tensor again: docs/performance.md, change
/// 20). The values are the same, so is every bit.
pub fn mlp_on(x: T2, xv: Rc<Vec<f32>>, z: Option<T2>, layers: &[Dense], x_grad: bool) -> T2 {
    let m = x.shape().0;
    assert_eq!(xv.len(), x.shape().num_elements(), "mlp: input values");
    let (x, mut tape) = x.split_tape();
    let z = z.map(|z| {
        let (z, tz) = z.split_tape();
        tape = std::mem::take(&mut tape).merge(tz);
        z
    });
    let zv = z.as_ref().map(|z| (values(z), z.shape().1));
    // Each weight is read out of its tensor once, for both passes.
    let mut saved = Saved::new(layers, &x, z.as_ref());
    // acts.outs[l] is the output of layer l; layer 0 reads acts.input.
    let mut acts = Acts {
        input: xv,
        outs: Vec::with_capacity(layers.len()),
    };
    for (layer, sl) in layers.iter().zip(&saved.layers) {
        let (k, n) = sl.sizes;
        let src = acts.input_of(acts.outs.len());
        let mut y = gemm_new(plain(src, k), plain(&sl.w, n), (m, k, n));
        add_rows(&mut y, &values(layer.b));
        if let (Some((ws, _)), Some((zv, s))) = (&sl.skip, &zv) {
            gemm(&mut y, true, plain(zv, *s), plain(ws, n), (m, *s, n));
        }
        if sl.elu {
            elu_in_place(&mut y);
        }
        acts.outs.push(y);
    }
    let out_cols = layers.last().map_or(x.shape().1, |l| l.sizes().1);
    // The backward pass reads the output only through an ELU's derivative: without
    // one on the last layer the output moves into the tensor instead of being copied.
    let out_values = match (saved.layers.last(), acts.outs.last_mut()) {
        (Some(l), Some(y)) if !l.elu => std::mem::take(y),
        (_, Some(y)) => y.clone(),
        (_, None) => acts.input.to_vec(),
    };
    let out = x.device().tensor_from_vec(out_values, (m, out_cols));
    saved.out = Some(out.clone());
    tape.add_backward_op(move |grads| saved.backward(grads, acts, zv, x_grad));
    out.put_tape(tape)
}

/// The activations of an [`mlp`] pass: its input and each layer's output.
struct Acts {
    input: Rc<Vec<f32>>,
    outs: Vec<Vec<f32>>,
}

impl Acts {
    /// The input of layer `l`.
    fn input_of(&self, l: usize) -> &[f32] {
        match l {
            0 => &self.input,
            _ => &self.outs[l - 1],
        }
    }
}

/// A tape-free handle whose id keys a gradient (dfdx keeps its ghost type private;
/// a clone shares the data, so it costs no copy).
type Ghost = C2;

/// What the backward pass of [`mlp`] needs besides the activations.
struct Saved {
    /// Per layer: weight values and ghosts of W, b and W_skip.
    layers: Vec<SavedLayer>,
    x: Ghost,
    z: Option<Ghost>,
    /// The output, set once it exists.
    out: Option<Ghost>,
}

struct SavedLayer {
    w: Vec<f32>,
    skip: Option<(Vec<f32>, Ghost)>,
    gw: Ghost,
    gb: Ghost,
    sizes: (usize, usize),
    elu: bool,
}

impl Saved {
    fn new(layers: &[Dense], x: &C2, z: Option<&C2>) -> Self {
        let layers = layers
            .iter()
            .map(|l| SavedLayer {
                w: values(l.w),
                skip: l
                    .skip
                    .filter(|_| z.is_some())
                    .map(|s| (values(s), s.clone())),
                gw: l.w.clone(),
                gb: l.b.clone(),
                sizes: l.sizes(),
                elu: l.elu,
            })
            .collect();
        Self {
            layers,
            x: x.clone(),
            z: z.cloned(),
            out: None,
        }
    }

    /// Reverse pass: per layer, through the activation, into W, b, W_skip, z and the layer input.
    fn backward(
        self,
        grads: &mut Gradients<f32, Cpu>,
        acts: Acts,
        zv: Option<(Vec<f32>, usize)>,
        x_grad: bool,
    ) -> Result<(), dfdx::tensor::CpuError> {
        let out = self
            .out
            .as_ref()
            .expect("mlp sets its output before the backward pass");
        let m = out.shape().0;
        let mut g = take_grad(grads, out)?;
        let mut gz = zv.as_ref().map(|(_, s)| vec![0f32; m * s]);
        for (l, layer) in self.layers.iter().enumerate().rev() {
            let (k, n) = layer.sizes;
            if layer.elu {
                elu_backward(&mut g, &acts.outs[l]);
            }
            let gw = grads.get_or_alloc_mut(&layer.gw)?;
            gemm(
                gw,
                true,
                trans(acts.input_of(l), k),
                plain(&g, n),
                (k, m, n),
            );
            add_col_sums(grads.get_or_alloc_mut(&layer.gb)?, &g);
            if let (Some((ws, gs)), Some((zv, s)), Some(gz)) = (&layer.skip, &zv, &mut gz) {
                gemm(
                    grads.get_or_alloc_mut(gs)?,
                    true,
                    trans(zv, *s),
                    plain(&g, n),
                    (*s, m, n),
                );
                gemm(gz, true, plain(&g, n), trans(ws, n), (m, n, *s));
            }
            if l > 0 || x_grad {
                g = gemm_new(plain(&g, n), trans(&layer.w, n), (m, n, k));
            }
        }
        if x_grad {
            add_grad(grads, &self.x, &g)?;
        }
        if let (Some(z), Some(gz)) = (&self.z, &gz) {
            add_grad(grads, z, gz)?;
        }
        Ok(())
    }
}

/// The weights of the inference RNN's recurrence (Sec. II-A, Fig. 2b).
pub struct RnnWeights<'a> {
    pub w_h: &'a C2,
    pub w_zd: &'a C2,
    pub w_c: &'a C2,
}

/// One RNN step as one op: `h = tanh(xp[rows] + h_prev W_h + z_d w_zd + c w_c)`, summed in
/// that order. `xp` (B, H) is the input projection of each trajectory, shared by
/// its K rows through `rows` (M,). `hv` holds `h_prev`'s values (returned by
/// the step before, so they are not copied out of its tensor again: change 20);
/// the step returns h and its values.
pub fn rnn_step(
    xp: &T2,
    rows: &[usize],
    (h_prev, hv): (T2, Rc<Vec<f32>>),
    zd: T2,
    c: T2,
    w: &RnnWeights,
) -> (T2, Rc<Vec<f32>>) {
    let (m, hd) = *h_prev.shape();
    let (xp, txp) = xp.retaped::<Tape>().split_tape();
    let (h_prev, th) = h_prev.split_tape();
    let (zd, tz) = zd.split_tape();
    let (c, tc) = c.split_tape();
    let mut tape = txp.merge(th).merge(tz).merge(tc);
    assert_eq!(hv.len(), m * hd, "rnn_step: h_prev values");
    let (xpv, zv, cv) = (values(&xp), values(&zd), values(&c));
    let (wh, wz, wc) = (values(w.w_h), values(w.w_zd), values(w.w_c));
    let mut pre = gemm_new(plain(&hv, hd), plain(&wh, hd), (m, hd, hd));
    for (r, row) in pre.chunks_exact_mut(hd).enumerate() {
        let x = &xpv[rows[r] * hd..(rows[r] + 1) * hd];
        for j in 0..hd {
            row[j] = ((x[j] + row[j]) + zv[r] * wz[j]) + cv[r] * wc[j];
        }
    }
    tanh_in_place(&mut pre);
    let pre = Rc::new(pre);
    let out = xp.device().tensor_from_vec(pre.to_vec(), (m, hd));
    let ghosts = [
        xp.clone(),
        h_prev.clone(),
        zd.clone(),
        c.clone(),
        out.clone(),
    ];
    let wg = [w.w_h.clone(), w.w_zd.clone(), w.w_c.clone()];
    let rows = rows.to_vec();
    let h_values = pre.clone();
    tape.add_backward_op(move |grads| {
        let [gxp, gh, gzd, gc, gout] = &ghosts;
        let mut g = take_grad(grads, gout)?;
        // tanh' = 1 − h², as dfdx computes it from the output.
        g.iter_mut()
            .zip(pre.iter())
            .for_each(|(g, &h)| *g *= 1.0 - h * h);
        let mut g_xp = vec![0f32; xpv.len()];
        for (r, row) in g.chunks_exact(hd).enumerate() {
            let dst = &mut g_xp[rows[r] * hd..(rows[r] + 1) * hd];
            dst.iter_mut().zip(row).for_each(|(d, &v)| *d += v);
        }
        add_grad(grads, gxp, &g_xp)?;
        gemm(
            grads.get_or_alloc_mut(&wg[0])?,
            true,
            trans(&hv, hd),
            plain(&g, hd),
            (hd, m, hd),
        );
        gemm(
            grads.get_or_alloc_mut(gh)?,
            true,
            plain(&g, hd),
            trans(&wh, hd),
            (m, hd, hd),
        );
        for (v, wv, gv, gw) in [(&zv, &wz, gzd, &wg[1]), (&cv, &wc, gc, &wg[2])] {
            gemm(
                grads.get_or_alloc_mut(gw)?,
                true,
                trans(v, 1),
                plain(&g, hd),
                (1, m, hd),
            );
            gemm(
                grads.get_or_alloc_mut(gv)?,
                true,
                plain(&g, hd),
                trans(wv, hd),
                (m, hd, 1),
            );
        }
        Ok(())
    });
    (out.put_tape(tape), h_values)
}

/// The VAE reconstruction term `−½ Σ_j (x̂ − τ̄)² / σ²` per row (Eq. 3, the
/// library's likelihood) as one op, in place of the four dfdx ops of
/// [`crate::objective::gaussian_log_lik`] (sub, square, scale, sum) with their
/// (M, L·D) intermediates and zeroed gradients (docs/performance.md, change 10).
/// Forward and backward repeat those ops' arithmetic step by step, so values and
/// gradients are the same to the bit (test `fused_vae_term_equals_the_dfdx_ops`).
/// `target` holds τ̄'s values, shared with the encoder (change 20). The forward
/// loop now takes [`super::small::vae_term`] (this, the mask product and the
/// accumulation in one op); this stays as the reference its test compares with.
pub fn vae_log_lik(
    x_hat: T2,
    target: Rc<Vec<f32>>,
    sigma: f64,
) -> Tensor<(usize,), f32, Cpu, Tape> {
    let (m, cols) = *x_hat.shape();
    assert_eq!(target.len(), m * cols, "vae_log_lik: target values");
    let (x_hat, tape) = x_hat.split_tape();
    let (xv, tv) = (values(&x_hat), target);
    let c = (-0.5 / (sigma * sigma)) as f32;
    let ll: Vec<f32> = xv
        .chunks_exact(cols)
        .zip(tv.chunks_exact(cols))
        .map(|(x, t)| {
            x.iter().zip(t).fold(0.0f32, |acc, (&x, &t)| {
                let d = x - t;
                acc + (d * d) * c
            })
        })
        .collect();
    let out = x_hat.device().tensor_from_vec(ll, (m,));
    let (gx, go) = (x_hat.clone(), out.clone());
    let mut tape = tape;
    tape.add_backward_op(move |grads| {
        let g_row = grads.get_or_alloc_mut(&go)?.to_vec();
        let g_x = grads.get_or_alloc_mut(&gx)?;
        for (r, g) in g_row.iter().enumerate() {
            let span = r * cols..(r + 1) * cols;
            for ((gi, &x), &t) in g_x[span.clone()]
                .iter_mut()
                .zip(&xv[span.clone()])
                .zip(&tv[span])
            {
                // Each `0.0 +` is the zeroed gradient of an intermediate dfdx would have allocated.
                let g_scaled = 0.0 + *g;
                let g_sq = 0.0 + c * g_scaled;
                let d = x - t;
                *gi += 0.0 + (d + d) * g_sq;
            }
        }
        Ok(())
    });
    out.put_tape(tape)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::layers::{affine, elu};
    use rand::{Rng, SeedableRng};

    fn random(dev: &Cpu, shape: (usize, usize), seed: u64) -> C2 {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let v = (0..shape.0 * shape.1)
            .map(|_| rng.gen_range(-1.0f32..1.0))
            .collect();
        dev.tensor_from_vec(v, shape)
    }

    /// Values equal to the bit (same operations in the same order), gradients to
    /// a tight relative tolerance (only the reductions' order differs).
    fn assert_same(p: &[f32], q: &[f32], what: &str) {
        assert_eq!(p.len(), q.len(), "{what}: length");
        for (i, (u, v)) in p.iter().zip(q).enumerate() {
            assert!(
                (u - v).abs() <= 1e-5 * (1.0 + v.abs()),
                "{what}[{i}]: fused {u} vs reference {v}"
            );
        }
    }

    /// A loss that weights every output differently, so each gradient entry is tested.
    fn weighted(y: T2, seed: u64) -> Tensor<(), f32, Cpu, Tape> {
        let wts = random(&y.device().clone(), *y.shape(), seed);
        (y * wts).sum()
    }

    /// The fused output `y` against the reference graph `r`: the same values to the
    /// bit, the same gradients into `inputs` up to the reductions' order.
    fn compare(y: T2, r: T2, inputs: &[&C2]) {
        assert_eq!(y.as_vec(), r.as_vec(), "forward values");
        compare_gradients(y, r, inputs);
    }

    fn compare_gradients(y: T2, r: T2, inputs: &[&C2]) {
        let (g, g_ref) = (weighted(y, 99).backward(), weighted(r, 99).backward());
        for (i, t) in inputs.iter().enumerate() {
            let what = format!("gradient of input {i}");
            assert_same(&g.get(*t).as_vec(), &g_ref.get(*t).as_vec(), &what);
        }
    }

    /// Random weights of the given shapes.
    fn weights(dev: &Cpu, shapes: &[(usize, usize)], seed: u64) -> Vec<C2> {
        let with_seed = |(i, &shape)| random(dev, shape, seed + i as u64);
        shapes.iter().enumerate().map(with_seed).collect()
    }

    /// Layer `i` of a chain whose parameters sit in `w` as (W, b[, W_skip]) runs.
    fn dense(w: &[C2], at: usize, skip: bool, elu: bool) -> Dense<'_> {
        let skip = skip.then(|| &w[at + 2]);
        Dense {
            w: &w[at],
            b: &w[at + 1],
            skip,
            elu,
        }
    }

    /// Change 17 keeps every bit: `gemm_raw`, which runs the narrow products in
    /// `narrow`, equals gemm alone to the bit for m = 1, 2, 67 and the step's 1280
    /// rows, k, n = 1..=64 (a seventh of them at 1280 rows), `b` plain and
    /// transposed, with and without accumulation.
    #[test]
    fn narrow_products_equal_gemm_to_the_bit() {
        if !narrow::fma_here() {
            eprintln!("no AVX + FMA: the narrow kernels are not used here");
            return;
        }
        let mut rng = rand_pcg::Pcg64::seed_from_u64(17);
        let mut rand =
            |len: usize| -> Vec<f32> { (0..len).map(|_| rng.gen_range(-1.5f32..1.5)).collect() };
        let run = |routed: bool, (m, k, n), bt: bool, acc, a: &[f32], b: &[f32], d: &[f32]| {
            let mut dst = d.to_vec();
            let a = View {
                p: a,
                rs: k as isize,
                cs: 1,
            };
            let b = match bt {
                false => View {
                    p: b,
                    rs: n as isize,
                    cs: 1,
                },
                true => View {
                    p: b,
                    rs: 1,
                    cs: k as isize,
                },
            };
            // SAFETY: dst is m × n; a is a dense m × k and b a dense k × n operand.
            unsafe {
                match routed {
                    true => gemm_raw(dst.as_mut_ptr(), acc, a, b, (m, k, n)),
                    false => gemm_only(dst.as_mut_ptr(), acc, a, b, (m, k, n)),
                }
            }
            dst
        };
        let mut checked = 0;
        for m in [1, 2, 67, 1280] {
            for k in 1..=64 {
                for n in 1..=64 {
                    if m == 1280 && (k * n) % 7 != 0 {
                        continue;
                    }
                    let (a, b, d) = (rand(m * k), rand(k * n), rand(m * n));
                    for (bt, acc) in [(false, false), (false, true), (true, false), (true, true)] {
                        let want = run(false, (m, k, n), bt, acc, &a, &b, &d);
                        let got = run(true, (m, k, n), bt, acc, &a, &b, &d);
                        let same = want
                            .iter()
                            .zip(&got)
                            .all(|(x, y)| x.to_bits() == y.to_bits());
                        assert!(
                            same,
                            "({m}, {k}, {n}) b transposed {bt} accumulate {acc}: differs from gemm"
                        );
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 40_000, "{checked} products checked");
    }

    #[test]
    fn fused_decoder_matches_dfdx_layers() {
        let dev = Cpu::default();
        let (m, s, h1, h2, out) = (9, 4, 5, 7, 6);
        let zs = random(&dev, (m, s), 1);
        let shapes = [
            (s, h1),
            (1, h1),
            (h1, h2),
            (1, h2),
            (s, h2),
            (h2, out),
            (1, out),
            (s, out),
        ];
        let w = weights(&dev, &shapes, 10);
        let layers = [
            dense(&w, 0, false, true),
            dense(&w, 2, true, true),
            dense(&w, 5, true, false),
        ];
        let y = mlp(zs.retaped(), Some(zs.retaped()), &layers, true);
        // The unfused graph the model used before.
        let d1 = elu(affine(zs.retaped(), &w[0], &w[1]));
        let d2 = elu(affine(d1, &w[2], &w[3]) + zs.retaped::<Tape>().matmul(w[4].clone()));
        let r = affine(d2, &w[5], &w[6]) + zs.retaped::<Tape>().matmul(w[7].clone());
        compare(y, r, &w.iter().chain([&zs]).collect::<Vec<_>>());
    }

    #[test]
    fn fused_encoder_with_conditioning_matches_dfdx_layers() {
        let dev = Cpu::default();
        let (m, ld, s) = (7, 8, 3);
        let x = random(&dev, (m, ld), 2);
        let zs = random(&dev, (m, s), 3);
        let w = weights(&dev, &[(ld, 5), (1, 5), (5, s), (1, s), (s, s)], 20);
        let layers = [dense(&w, 0, false, true), dense(&w, 2, true, false)];
        let y = mlp(x.retaped(), Some(zs.retaped()), &layers, false);
        let reference = |cond: bool| {
            let logits = affine(elu(affine(x.retaped(), &w[0], &w[1])), &w[2], &w[3]);
            match cond {
                true => logits + zs.retaped::<Tape>().matmul(w[4].clone()),
                false => logits,
            }
        };
        compare(
            y,
            reference(true),
            &w.iter().chain([&zs]).collect::<Vec<_>>(),
        );
        // Without a previous skill (first iteration) the skip weight is left out.
        let y0 = mlp(x.retaped(), None, &layers, false);
        compare(y0, reference(false), &w[..4].iter().collect::<Vec<_>>());
    }

    #[test]
    fn fused_vae_term_equals_the_dfdx_ops() {
        let dev = Cpu::default();
        let (m, cols) = (6, 11);
        let x = random(&dev, (m, cols), 30);
        let t = random(&dev, (m, cols), 31);
        let up = random(&dev, (m, 1), 32).reshape_like(&(m,));
        // An earlier gradient in x̂ (the canvas term's), so accumulation is tested too.
        let prior = random(&dev, (m, cols), 33);
        let run = |fused: bool| {
            let xt = x.retaped::<Tape>();
            let ll = match fused {
                true => vae_log_lik(xt.retaped(), Rc::new(t.as_vec()), 0.37),
                false => crate::objective::gaussian_log_lik(xt.retaped(), &t, 0.37),
            };
            let vals = ll.as_vec();
            let loss = (ll * up.clone()).sum() + (xt * prior.clone()).sum();
            (vals, loss.backward().get(&x).as_vec())
        };
        let (fused, reference) = (run(true), run(false));
        assert_eq!(fused.0, reference.0, "values");
        assert_eq!(fused.1, reference.1, "gradient of x_hat");
    }

    #[test]
    fn fused_rnn_step_matches_dfdx_ops() {
        let dev = Cpu::default();
        let (b, k, hd) = (3, 2, 5);
        let m = b * k;
        let xp = random(&dev, (b, hd), 4);
        let (h, zd, c) = (
            random(&dev, (m, hd), 5),
            random(&dev, (m, 1), 6),
            random(&dev, (m, 1), 7),
        );
        let (wh, wz, wc) = (
            random(&dev, (hd, hd), 8),
            random(&dev, (1, hd), 9),
            random(&dev, (1, hd), 10),
        );
        let rows: Vec<usize> = (0..m).map(|r| r / k).collect();
        let w = RnnWeights {
            w_h: &wh,
            w_zd: &wz,
            w_c: &wc,
        };
        let xp_t = xp.retaped::<Tape>();
        let hv = Rc::new(h.as_vec());
        let (y, yv) = rnn_step(
            &xp_t,
            &rows,
            (h.retaped(), hv),
            zd.retaped(),
            c.retaped(),
            &w,
        );
        assert_eq!(*yv, y.as_vec(), "the returned values are h's");
        let xg = xp
            .retaped::<Tape>()
            .gather(dev.tensor_from_vec(rows.clone(), (m,)));
        let pre = xg
            + h.retaped::<Tape>().matmul(wh.clone())
            + zd.retaped::<Tape>().matmul(wz.clone())
            + c.retaped::<Tape>().matmul(wc.clone());
        // dfdx's tanh is libm's; the fused step's (fastmath) is within a few ulp of it.
        let r = pre.tanh();
        assert_same(&y.as_vec(), &r.as_vec(), "forward values");
        compare_gradients(y, r, &[&xp, &h, &zd, &c, &wh, &wz, &wc]);
    }
}
