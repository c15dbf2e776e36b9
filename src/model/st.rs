//! The 1-D spatial transformers of Fig. 2b (after Jaderberg et al. 2015).
//!
//! *Extract* samples `L` points evenly on the window `[a, b]` of a `T`-step
//! trajectory by linear interpolation. *Insert* places an `L`-point
//! sub-trajectory back on `[a, b)` of a `T`-step canvas. `a` and `b` are
//! fractions of the trajectory (`a = c_{n-1}`, `b = min(c_{n-1} + z_d, 1)`);
//! both transformers are differentiable in the signal and in `a`, `b`.
//!
//! Kernels are generic over the float type so the gradient checks run in f64;
//! the model uses them in f32 through [`insert`], a dfdx op with a hand-written
//! backward. Layouts are row-major: a trajectory is `[t * dim + d]`.
//!
//! Insert window (docs/model.md, "soft-edged insert window"): the weight of
//! step `t` is `lo(t) * up(t)` with `lo = clamp(t - A + 1/2, 0, 1)` and
//! `up = clamp(B - t + 1/2, 0, 1)` in step units `A = a (T-1)`, `B = b (T-1)`.
//! Abutting windows therefore sum to exactly 1 and their edges carry gradient.
//! The first iteration's lower edge and a window clipped at 1 are pushed out
//! of the canvas (`lo = 1`, resp. `up = 1`) so steps 0 and T−1 are covered.

use dfdx::prelude::*;
use num_traits::Float;

use super::layers::values;

mod lanes;
pub use lanes::check_against_scalar;

/// Smallest window width in steps; keeps `u = (t - A) / (B - A)` finite.
const MIN_WIDTH: f64 = 1e-3;

/// Sizes shared by both transformers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dims {
    /// T: steps of the full trajectory.
    pub steps: usize,
    /// L: steps of a sub-trajectory.
    pub sub: usize,
    /// D: dimensions.
    pub dim: usize,
}

/// Linear-interpolation lookup: index of the left neighbour and weight of the
/// right one, for a position clamped to `[0, n - 1]`. `inside` is false where
/// the clamp is active (zero derivative with respect to the position).
fn lerp_at<F: Float>(pos: F, n: usize) -> (usize, F, bool) {
    let hi = small::<F>(n - 1);
    if pos <= F::zero() {
        return (0, F::zero(), false);
    }
    if pos >= hi {
        return (n.saturating_sub(2), F::one(), false);
    }
    // pos > 0 here, so truncation is floor (and avoids a libm call); the signed
    // conversion is one instruction where the unsigned one is a branchy sequence.
    let j = (pos.to_isize().unwrap() as usize).min(n - 2);
    (j, pos - small::<F>(j), true)
}

/// A step count or index as a float, exact as the usize conversion is (the sizes here are
/// far below 2^24), but through i32: one instruction where usize needs a branchy sequence.
fn small<F: Float>(n: usize) -> F {
    F::from(n as i32).unwrap()
}

/// Extract: `out[j, d] = tau(A + j (B - A) / (L - 1))`, positions in steps.
pub fn extract_forward<F: Float>(tau: &[F], a: F, b: F, dims: Dims, out: &mut [F]) {
    match dims.dim {
        1 => extract_forward_d::<F, 1>(tau, a, b, dims, out),
        2 => extract_forward_d::<F, 2>(tau, a, b, dims, out),
        3 => extract_forward_d::<F, 3>(tau, a, b, dims, out),
        _ => extract_forward_d::<F, 0>(tau, a, b, dims, out),
    }
}

/// [`extract_forward`] in f32 through the eight-sample kernel of [`lanes`] for
/// D = 1, 2, 3 (bit-identical, docs/performance.md, change 18), the scalar one otherwise.
pub fn extract_f32(tau: &[f32], a: f32, b: f32, dims: Dims, out: &mut [f32]) {
    match dims.dim {
        1 => lanes::extract::<1>(tau, a, b, dims, out),
        2 => lanes::extract::<2>(tau, a, b, dims, out),
        3 => lanes::extract::<3>(tau, a, b, dims, out),
        _ => extract_forward_d::<f32, 0>(tau, a, b, dims, out),
    }
}

/// [`extract_forward`] for `D` dimensions (0: any, read from `dims`), so the
/// dimension loop unrolls (docs/performance.md, change 9).
fn extract_forward_d<F: Float, const D: usize>(tau: &[F], a: F, b: F, dims: Dims, out: &mut [F]) {
    let Dims { steps, sub, .. } = dims;
    let dim = dim_of::<D>(dims.dim);
    let (pa, pb) = to_steps(a, b, steps);
    // One division per call, not per sample (docs/performance.md, change 9).
    let stride = (pb - pa) / small::<F>(sub - 1);
    for j in 0..sub {
        let s = pa + stride * small::<F>(j);
        let (i, f, _) = lerp_at(s, steps);
        for d in 0..dim {
            out[j * dim + d] = tau[i * dim + d] * (F::one() - f) + tau[(i + 1) * dim + d] * f;
        }
    }
}

/// Backward of [`extract_forward`]: accumulates into `g_tau` and returns (dL/da, dL/db).
pub fn extract_backward<F: Float>(
    tau: &[F],
    a: F,
    b: F,
    dims: Dims,
    g_out: &[F],
    g_tau: &mut [F],
) -> (F, F) {
    let Dims { steps, sub, dim } = dims;
    let (pa, pb) = to_steps(a, b, steps);
    let scale = F::from(steps - 1).unwrap();
    let (mut ga, mut gb) = (F::zero(), F::zero());
    let stride = (pb - pa) / small::<F>(sub - 1);
    for j in 0..sub {
        // The forward pass's sample position; ds/dA = 1 − r, ds/dB = r.
        let r = small::<F>(j) / small::<F>(sub - 1);
        let s = pa + stride * small::<F>(j);
        let (i, f, inside) = lerp_at(s, steps);
        let mut g_pos = F::zero();
        for d in 0..dim {
            let g = g_out[j * dim + d];
            g_tau[i * dim + d] = g_tau[i * dim + d] + g * (F::one() - f);
            g_tau[(i + 1) * dim + d] = g_tau[(i + 1) * dim + d] + g * f;
            g_pos = g_pos + g * (tau[(i + 1) * dim + d] - tau[i * dim + d]);
        }
        if inside {
            ga = ga + g_pos * (F::one() - r) * scale;
            gb = gb + g_pos * r * scale;
        }
    }
    (ga, gb)
}

fn to_steps<F: Float>(a: F, b: F, steps: usize) -> (F, F) {
    let scale = small::<F>(steps - 1);
    (a * scale, b * scale)
}

/// How a window's edges behave (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edges {
    /// First iteration: no lower ramp, the window starts before step 0.
    pub open_start: bool,
    /// Window clipped at 1: no upper ramp, the window ends after step T−1.
    pub open_end: bool,
}

/// Per-step window quantities of the insert transformer.
struct Win<F> {
    w: F,
    dw_da: F,
    dw_db: F,
    u: F,
    du_da: F,
    du_db: F,
}

/// The per-call constants of [`Frame::at`], computed once instead of at every step.
/// The divisions by the width are folded into two reciprocals here, so a step
/// costs multiplications only (docs/performance.md, change 9).
struct Frame<F> {
    pa: F,
    pb: F,
    edges: Edges,
    /// (L − 1) / W: sub-trajectory index per canvas step.
    u_rate: F,
    /// −(L − 1) / W², the factor of du/dA and du/dB; see [`Frame::at`].
    du_rate: F,
    /// The width was raised to [`MIN_WIDTH`].
    floored: bool,
}

impl<F: Float> Frame<F> {
    fn new(pa: F, pb: F, edges: Edges, sub: usize) -> Self {
        let min = F::from(MIN_WIDTH).unwrap();
        let width = (pb - pa).max(min);
        let l1 = small::<F>(sub - 1);
        Self {
            pa,
            pb,
            edges,
            u_rate: l1 / width,
            du_rate: -l1 / (width * width),
            floored: pb - pa < min,
        }
    }

    /// The window at step `t`.
    fn at(&self, t: usize) -> Win<F> {
        let (one, zero, half) = (F::one(), F::zero(), F::from(0.5).unwrap());
        let Self { pa, pb, .. } = *self;
        let tf = small::<F>(t);
        let ramp = |x: F| -> (F, F) {
            if x <= zero {
                (zero, zero)
            } else if x >= one {
                (one, zero)
            } else {
                (x, one)
            }
        };
        let (lo, dlo) = if self.edges.open_start {
            (one, zero)
        } else {
            ramp(tf - pa + half)
        };
        let (up, dup) = if self.edges.open_end {
            (one, zero)
        } else {
            ramp(pb - tf + half)
        };
        let u = (tf - pa) * self.u_rate;
        // du/dA = -(L-1)(B - t)/W^2, du/dB = -(L-1)(t - A)/W^2; with the width
        // floored, W no longer depends on B: du/dA = -(L-1)/W, du/dB = 0.
        let (du_da, du_db) = if self.floored {
            (-self.u_rate, zero)
        } else {
            (self.du_rate * (pb - tf), self.du_rate * (tf - pa))
        };
        Win {
            w: lo * up,
            dw_da: -dlo * up,
            dw_db: lo * dup,
            u,
            du_da,
            du_db,
        }
    }
}

/// The steps whose window weight or its derivatives can be non-zero: a superset of
/// `A − 1/2 < t < B + 1/2` (the ramps of [`Frame::at`]) with a step of slack either side,
/// so skipping the rest changes no value. Non-finite bounds give every step.
fn span<F: Float>(pa: F, pb: F, edges: Edges, steps: usize) -> std::ops::Range<usize> {
    if !(pa.is_finite() && pb.is_finite()) {
        return 0..steps;
    }
    let half = F::from(0.5).unwrap();
    let clamp = |x: F| {
        x.max(F::zero())
            .min(F::from(steps).unwrap())
            .to_isize()
            .unwrap() as usize
    };
    let start = match edges.open_start {
        true => 0,
        false => clamp(pa - half).saturating_sub(1),
    };
    let end = match edges.open_end {
        true => steps,
        false => (clamp(pb + half) + 2).min(steps),
    };
    start..end.max(start)
}

/// Insert: `out[t, d] += w(t) * x_hat(u(t))` for the window `[a, b)`; returns nothing,
/// accumulating into `canvas` (T × D) so iterations sum.
pub fn insert_forward<F: Float>(
    x_hat: &[F],
    a: F,
    b: F,
    edges: Edges,
    dims: Dims,
    canvas: &mut [F],
) {
    insert_scaled(x_hat, a, b, edges, dims, F::one(), canvas);
}

/// [`insert_forward`] with each contribution multiplied by `scale` (the t_eps mask)
/// before it is added: `out[t, d] += scale * (w(t) * x_hat(u(t)))`.
fn insert_scaled<F: Float>(
    x_hat: &[F],
    a: F,
    b: F,
    edges: Edges,
    dims: Dims,
    scale: F,
    canvas: &mut [F],
) {
    let args = (x_hat, a, b, edges, dims, scale);
    match dims.dim {
        1 => insert_scaled_d::<F, 1>(args, canvas),
        2 => insert_scaled_d::<F, 2>(args, canvas),
        3 => insert_scaled_d::<F, 3>(args, canvas),
        _ => insert_scaled_d::<F, 0>(args, canvas),
    }
}

/// The dimension loop's bound: `D` when the caller fixed it (so the loop unrolls), else `dim`.
#[inline(always)]
fn dim_of<const D: usize>(dim: usize) -> usize {
    debug_assert!(D == 0 || D == dim);
    if D == 0 {
        dim
    } else {
        D
    }
}

/// [`insert_scaled`] for `D` dimensions (0: any, read from `dims`).
fn insert_scaled_d<F: Float, const D: usize>(
    (x_hat, a, b, edges, dims, scale): (&[F], F, F, Edges, Dims, F),
    canvas: &mut [F],
) {
    let Dims { steps, sub, .. } = dims;
    let dim = dim_of::<D>(dims.dim);
    let (pa, pb) = to_steps(a, b, steps);
    let frame = Frame::new(pa, pb, edges, sub);
    for t in span(pa, pb, edges, steps) {
        let win = frame.at(t);
        if win.w == F::zero() {
            continue;
        }
        let (j, f, _) = lerp_at(win.u, sub);
        for d in 0..dim {
            let v = x_hat[j * dim + d] * (F::one() - f) + x_hat[(j + 1) * dim + d] * f;
            canvas[t * dim + d] = canvas[t * dim + d] + scale * (win.w * v);
        }
    }
}

/// Backward of [`insert_forward`]: accumulates into `g_x_hat`, returns (dL/da, dL/db).
pub fn insert_backward<F: Float>(
    x_hat: &[F],
    a: F,
    b: F,
    edges: Edges,
    dims: Dims,
    g_canvas: &[F],
    g_x_hat: &mut [F],
) -> (F, F) {
    let one = F::one();
    insert_backward_scaled(x_hat, a, b, edges, dims, (g_canvas, one, one), g_x_hat)
}

/// [`insert_backward`] with the canvas gradient given as `(v, s1, s2)`: the
/// gradient at canvas entry i is `(v[i] · s1) · s2`, formed per step inside the
/// window's span instead of in a (T·D) temporary per row (docs/performance.md,
/// change 14). With `s1 = s2 = 1` it is [`insert_backward`] to the bit.
pub fn insert_backward_scaled<F: Float>(
    x_hat: &[F],
    a: F,
    b: F,
    edges: Edges,
    dims: Dims,
    g_canvas: (&[F], F, F),
    g_x_hat: &mut [F],
) -> (F, F) {
    let args = (x_hat, a, b, edges, dims, g_canvas);
    match dims.dim {
        1 => backward_with(args, Held::<F, 1>::new(g_x_hat)),
        2 => backward_with(args, Held::<F, 2>::new(g_x_hat)),
        3 => backward_with(args, Held::<F, 3>::new(g_x_hat)),
        dim => backward_with(args, Direct { dst: g_x_hat, dim }),
    }
}

type BackwardArgs<'a, F> = (&'a [F], F, F, Edges, Dims, (&'a [F], F, F));

/// The body of [`insert_backward`], with `g_x_hat` behind an accumulator.
fn backward_with<F: Float, A: Accumulator<F>>(
    (x_hat, a, b, edges, dims, (g_canvas, s1, s2)): BackwardArgs<F>,
    mut acc: A,
) -> (F, F) {
    let Dims { steps, sub, .. } = dims;
    let dim = if A::DIM == 0 { dims.dim } else { A::DIM };
    let (pa, pb) = to_steps(a, b, steps);
    let scale = small::<F>(steps - 1);
    let (mut ga, mut gb) = (F::zero(), F::zero());
    let frame = Frame::new(pa, pb, edges, sub);
    for t in span(pa, pb, edges, steps) {
        let win = frame.at(t);
        if win.w == F::zero() && win.dw_da == F::zero() && win.dw_db == F::zero() {
            continue;
        }
        let (j, f, inside) = lerp_at(win.u, sub);
        acc.select(j);
        let (mut g_w, mut g_u) = (F::zero(), F::zero());
        for d in 0..dim {
            let g = g_canvas[t * dim + d] * s1 * s2;
            let (x0, x1) = (x_hat[j * dim + d], x_hat[(j + 1) * dim + d]);
            acc.add(j, d, g * win.w * (F::one() - f), g * win.w * f);
            g_w = g_w + g * (x0 * (F::one() - f) + x1 * f);
            g_u = g_u + g * win.w * (x1 - x0);
        }
        if !inside {
            g_u = F::zero();
        }
        ga = ga + (g_w * win.dw_da + g_u * win.du_da) * scale;
        gb = gb + (g_w * win.dw_db + g_u * win.du_db) * scale;
    }
    acc.flush();
    (ga, gb)
}

/// Where [`backward_with`] adds the gradients of sub-trajectory samples `j`, `j + 1`.
trait Accumulator<F> {
    /// The dimension it is made for; 0 for any.
    const DIM: usize;
    /// The next additions go to rows `j` and `j + 1`.
    fn select(&mut self, j: usize);
    /// Adds `lo` to row j and `hi` to row j + 1 (the rows last selected), dimension `d`.
    fn add(&mut self, j: usize, d: usize, lo: F, hi: F);
    /// Writes back whatever is held.
    fn flush(&mut self);
}

/// Adds straight into memory (any dimension).
struct Direct<'a, F> {
    dst: &'a mut [F],
    dim: usize,
}

impl<F: Float> Accumulator<F> for Direct<'_, F> {
    const DIM: usize = 0;
    fn select(&mut self, _j: usize) {}

    fn add(&mut self, j: usize, d: usize, lo: F, hi: F) {
        let dim = self.dim;
        self.dst[j * dim + d] = self.dst[j * dim + d] + lo;
        self.dst[(j + 1) * dim + d] = self.dst[(j + 1) * dim + d] + hi;
    }

    fn flush(&mut self) {}
}

/// Holds rows `j` and `j + 1` (of `D` values each) in locals while consecutive
/// canvas steps hit the same pair, so the accumulation is not a chain of stores
/// and reloads. Every entry receives the same additions in the same order as in
/// memory, so the sums are bit-identical (docs/performance.md, change 9).
struct Held<'a, F, const D: usize> {
    dst: &'a mut [F],
    /// The row pair held; `usize::MAX` for none.
    j: usize,
    lo: [F; D],
    hi: [F; D],
}

impl<'a, F: Float, const D: usize> Held<'a, F, D> {
    fn new(dst: &'a mut [F]) -> Self {
        Self {
            dst,
            j: usize::MAX,
            lo: [F::zero(); D],
            hi: [F::zero(); D],
        }
    }

    fn row(&self, j: usize) -> [F; D] {
        std::array::from_fn(|d| self.dst[j * D + d])
    }

    fn store(&mut self, j: usize, v: [F; D]) {
        self.dst[j * D..(j + 1) * D].copy_from_slice(&v);
    }
}

impl<F: Float, const D: usize> Accumulator<F> for Held<'_, F, D> {
    const DIM: usize = D;
    #[inline(always)]
    fn select(&mut self, j: usize) {
        // One test (j − self.j ∈ {0, 1}), not a short-circuit `||` that would branch on
        // which of the two it is.
        if (self.j != usize::MAX) & (j.wrapping_sub(self.j) < 2) {
            // Staying on the pair (k = 0) or moving on by one (k = 1) alternate
            // irregularly, about every other step of a wide window, and a branch on
            // which it is was a third of the step's mispredicted branches (callgrind
            // --branch-sim, docs/performance.md, change 12). So the new pair is picked
            // by index from [lo, hi, row j + 1], which has no branch: the old row j is
            // stored on every step (a plain store, not reloaded while held); moving on,
            // the new row j is the old row j + 1, still in hand, and row j + 1 comes
            // from memory, which nothing held shadows. Same additions, same order.
            let k = j - self.j;
            self.store(self.j, self.lo);
            let pair = [self.lo, self.hi, self.row(j + 1)];
            self.lo = pair[k];
            self.hi = pair[k + 1];
        } else {
            self.flush();
            self.lo = self.row(j);
            self.hi = self.row(j + 1);
        }
        self.j = j;
    }

    #[inline(always)]
    fn add(&mut self, _j: usize, d: usize, lo: F, hi: F) {
        self.lo[d] = self.lo[d] + lo;
        self.hi[d] = self.hi[d] + hi;
    }

    fn flush(&mut self) {
        if self.j != usize::MAX {
            self.store(self.j, self.lo);
            self.store(self.j + 1, self.hi);
            self.j = usize::MAX;
        }
    }
}

type T2<T> = Tensor<(usize, usize), f32, Cpu, T>;

/// The insert transformer as a dfdx op over a batch of rows: the unfused
/// reference that the tests hold [`canvas_log_lik`] against.
///
/// `x_hat`: (M, L·D) decoded sub-trajectories; `a`, `b`: (M, 1) window
/// bounds; `scale`: a constant per-row factor (the t_eps mask); returns the
/// (M, T·D) canvas contribution. Gradients flow to `x_hat`, `a` and `b`.
#[cfg(test)]
pub fn insert<T: Tape<f32, Cpu>>(
    x_hat: T2<T>,
    a: T2<T>,
    b: T2<T>,
    edges: &[Edges],
    scale: &[f32],
    dims: Dims,
) -> T2<T> {
    let m = x_hat.shape().0;
    let (x_hat, tx) = x_hat.split_tape();
    let (a, ta) = a.split_tape();
    let (b, tb) = b.split_tape();
    let mut tape = tx.merge(ta).merge(tb);
    let (xv, av, bv) = (x_hat.as_vec(), a.as_vec(), b.as_vec());
    let (row_in, row_out) = (dims.sub * dims.dim, dims.steps * dims.dim);
    let mut out = vec![0f32; m * row_out];
    for r in 0..m {
        if scale[r] != 0.0 {
            let canvas = &mut out[r * row_out..(r + 1) * row_out];
            insert_forward(
                &xv[r * row_in..(r + 1) * row_in],
                av[r],
                bv[r],
                edges[r],
                dims,
                canvas,
            );
            canvas.iter_mut().for_each(|v| *v *= scale[r]);
        }
    }
    let dev = x_hat.device().clone();
    let out = dev.tensor_from_vec(out, (m, row_out));
    let (gx, ga, gb, go) = (x_hat.ghost(), a.ghost(), b.ghost(), out.ghost());
    let (edges, scale) = (edges.to_vec(), scale.to_vec());
    tape.add_backward_op(move |grads| {
        let g_out = grads.get_or_alloc_mut(&go)?.to_vec();
        let mut g_x = vec![0f32; m * row_in];
        let (mut g_a, mut g_b) = (vec![0f32; m], vec![0f32; m]);
        for r in 0..m {
            if scale[r] == 0.0 {
                continue;
            }
            let g_row: Vec<f32> = g_out[r * row_out..(r + 1) * row_out]
                .iter()
                .map(|g| g * scale[r])
                .collect();
            let x_row = &xv[r * row_in..(r + 1) * row_in];
            let (da, db) = insert_backward(
                x_row,
                av[r],
                bv[r],
                edges[r],
                dims,
                &g_row,
                &mut g_x[r * row_in..(r + 1) * row_in],
            );
            g_a[r] = da;
            g_b[r] = db;
        }
        accumulate(grads.get_or_alloc_mut(&gx)?, &g_x);
        accumulate(grads.get_or_alloc_mut(&ga)?, &g_a);
        accumulate(grads.get_or_alloc_mut(&gb)?, &g_b);
        Ok(())
    });
    out.put_tape(tape)
}

/// [`insert_scaled`] in f32 through the window-at-once kernels of [`lanes`] for D = 1, 2, 3
/// (bit-identical, docs/performance.md, change 18), the scalar kernel otherwise.
fn insert_f32(args: (&[f32], f32, f32, Edges, Dims, f32), canvas: &mut [f32]) {
    match args.4.dim {
        1 => lanes::insert_scaled::<1>(args, canvas),
        2 => lanes::insert_scaled::<2>(args, canvas),
        3 => lanes::insert_scaled::<3>(args, canvas),
        _ => insert_scaled_d::<f32, 0>(args, canvas),
    }
}

/// [`insert_backward_scaled`] in f32, as [`insert_f32`] chooses its kernel.
fn insert_backward_f32(args: BackwardArgs<f32>, g_x_hat: &mut [f32]) -> (f32, f32) {
    match args.4.dim {
        1 => lanes::insert_backward_scaled::<1>(args, g_x_hat),
        2 => lanes::insert_backward_scaled::<2>(args, g_x_hat),
        3 => lanes::insert_backward_scaled::<3>(args, g_x_hat),
        dim => backward_with(args, Direct { dst: g_x_hat, dim }),
    }
}

/// One segment of every row: decoded sub-trajectories and window bounds, taped.
pub struct Placed<T> {
    pub x_hat: T2<T>,
    /// x̂'s values where another op already has them (None: copied out of `x_hat`).
    pub x_vals: Option<std::rc::Rc<Vec<f32>>>,
    pub a: T2<T>,
    pub b: T2<T>,
    pub edges: Vec<Edges>,
    /// Per-row factor, the t_eps mask (0 for inactive rows).
    pub scale: Vec<f32>,
}

/// The canvas tilde-tau = Σ_n insert(x̂_n, a_n, b_n) and its Gaussian log-likelihood
/// without constants, `−½ Σ ((tau − tilde-tau)/sigma)²` per row, fused into one op so
/// no (M, T·D) intermediate is taped. `target` holds B trajectories; row r is
/// compared with trajectory `rows[r]`. Returns the (M,) log-likelihood and the canvas values.
pub fn canvas_log_lik<T: Tape<f32, Cpu>>(
    segments: Vec<Placed<T>>,
    target: &[f32],
    rows: &[usize],
    sigma: f64,
    dims: Dims,
) -> (Tensor<(usize,), f32, Cpu, T>, Vec<f32>) {
    let m = rows.len();
    let (row_in, row_out) = (dims.sub * dims.dim, dims.steps * dims.dim);
    let mut tape = T::default();
    let mut saved = Vec::with_capacity(segments.len());
    for seg in segments {
        let (x, tx) = seg.x_hat.split_tape();
        let (a, ta) = seg.a.split_tape();
        let (b, tb) = seg.b.split_tape();
        tape = tape.merge(tx).merge(ta).merge(tb);
        saved.push((
            seg.x_vals.unwrap_or_else(|| std::rc::Rc::new(values(&x))),
            values(&a),
            values(&b),
            x.ghost(),
            a.ghost(),
            b.ghost(),
            seg.edges,
            seg.scale,
        ));
    }
    let mut canvas = vec![0f32; m * row_out];
    for (xv, av, bv, _, _, _, edges, scale) in &saved {
        for r in (0..m).filter(|&r| scale[r] != 0.0) {
            insert_f32(
                (
                    &xv[r * row_in..(r + 1) * row_in],
                    av[r],
                    bv[r],
                    edges[r],
                    dims,
                    scale[r],
                ),
                &mut canvas[r * row_out..(r + 1) * row_out],
            );
        }
    }
    let inv_var = (1.0 / (sigma * sigma)) as f32;
    // resid = (tau − tilde-tau) / sigma², kept for the backward pass.
    // Filled by `extend`, not zero-filled first (docs/performance.md, change 11).
    let mut resid = Vec::with_capacity(m * row_out);
    let mut ll = vec![0f32; m];
    for r in 0..m {
        let t = &target[rows[r] * row_out..(rows[r] + 1) * row_out];
        let mut sq = 0f32;
        resid.extend(
            t.iter()
                .zip(&canvas[r * row_out..(r + 1) * row_out])
                .map(|(&t, &c)| {
                    let d = t - c;
                    sq += d * d;
                    d * inv_var
                }),
        );
        ll[r] = -0.5 * sq * inv_var;
    }
    let dev = Cpu::default();
    let out = dev.tensor_from_vec(ll, (m,));
    let go = out.ghost();
    tape.add_backward_op(move |grads| {
        let g_ll = grads.get_or_alloc_mut(&go)?.to_vec();
        for (xv, av, bv, gx, ga, gb, edges, scale) in &saved {
            let mut g_a = vec![0f32; m];
            let mut g_b = vec![0f32; m];
            // Straight into x̂'s gradient: this op runs before every other consumer
            // of x̂ (it is created last), so the buffer holds zeros, as the zeroed
            // copy that was added to it did; the sums are the same to the bit.
            let g_x = grads.get_or_alloc_mut(gx)?;
            for r in (0..m).filter(|&r| scale[r] != 0.0) {
                // d ll / d canvas = resid, times the row's upstream gradient and scale.
                let g_row = (&resid[r * row_out..(r + 1) * row_out], g_ll[r], scale[r]);
                (g_a[r], g_b[r]) = insert_backward_f32(
                    (
                        &xv[r * row_in..(r + 1) * row_in],
                        av[r],
                        bv[r],
                        edges[r],
                        dims,
                        g_row,
                    ),
                    &mut g_x[r * row_in..(r + 1) * row_in],
                );
            }
            accumulate(grads.get_or_alloc_mut(ga)?, &g_a);
            accumulate(grads.get_or_alloc_mut(gb)?, &g_b);
        }
        Ok(())
    });
    (out.put_tape(tape), canvas)
}

fn accumulate(dst: &mut [f32], src: &[f32]) {
    dst.iter_mut().zip(src).for_each(|(d, s)| *d += s);
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    const DIMS: Dims = Dims {
        steps: 23,
        sub: 7,
        dim: 2,
    };

    fn random(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        (0..n).map(|_| rng.gen_range(-1.0..1.0)).collect()
    }

    /// Central differences of a scalar function.
    fn fd(f: &dyn Fn(f64) -> f64, x: f64) -> f64 {
        let h = 1e-6;
        (f(x + h) - f(x - h)) / (2.0 * h)
    }

    fn assert_close(analytic: f64, numeric: f64, what: &str) {
        let tol = 1e-5 * (1.0 + numeric.abs());
        assert!(
            (analytic - numeric).abs() < tol,
            "{what}: analytic {analytic} vs numeric {numeric}"
        );
    }

    // Window bounds chosen away from the kinks of clamp and floor, where the
    // derivative is undefined and finite differences straddle two pieces.
    const WINDOWS: [(f64, f64); 3] = [(0.1313, 0.6171), (0.3131, 0.9411), (0.0123, 0.4473)];

    #[test]
    fn extract_gradients_match_finite_differences() {
        let tau = random(DIMS.steps * DIMS.dim, 1);
        let g_out = random(DIMS.sub * DIMS.dim, 2);
        let loss = |tau: &[f64], a: f64, b: f64| {
            let mut out = vec![0.0; DIMS.sub * DIMS.dim];
            extract_forward(tau, a, b, DIMS, &mut out);
            out.iter().zip(&g_out).map(|(o, g)| o * g).sum::<f64>()
        };
        for &(a, b) in &WINDOWS {
            let mut g_tau = vec![0.0; tau.len()];
            let (ga, gb) = extract_backward(&tau, a, b, DIMS, &g_out, &mut g_tau);
            assert_close(ga, fd(&|x| loss(&tau, x, b), a), "extract d/da");
            assert_close(gb, fd(&|x| loss(&tau, a, x), b), "extract d/db");
            for i in 0..tau.len() {
                let f = |x: f64| {
                    let mut t = tau.clone();
                    t[i] = x;
                    loss(&t, a, b)
                };
                assert_close(g_tau[i], fd(&f, tau[i]), "extract d/dtau");
            }
        }
    }

    /// The specialised kernels (dimension fixed at compile time, gradient rows held in
    /// locals) against the general ones (extract and insert) (any dimension, straight into memory): equal
    /// to the bit in f32, for 1 to 3 dimensions and every edge mode.
    #[test]
    fn specialised_insert_kernels_equal_the_general_ones_bit_for_bit() {
        let f32s = |n: usize, seed: u64| -> Vec<f32> {
            random(n, seed).into_iter().map(|v| v as f32).collect()
        };
        for dim in 1..=3 {
            let dims = Dims {
                steps: 57,
                sub: 9,
                dim,
            };
            let (x_hat, g_out) = (f32s(9 * dim, 5), f32s(57 * dim, 6));
            let modes = [(false, false), (true, false), (false, true), (true, true)];
            for (open_start, open_end) in modes {
                let edges = Edges {
                    open_start,
                    open_end,
                };
                for &(a, b) in &[(0.1f32, 0.45f32), (0.3, 0.31), (0.0, 1.0), (0.6, 0.6)] {
                    let (mut fast, mut general) = (vec![0.5f32; 57 * dim], vec![0.5f32; 57 * dim]);
                    insert_scaled(&x_hat, a, b, edges, dims, 0.7, &mut fast);
                    insert_scaled_d::<f32, 0>((&x_hat, a, b, edges, dims, 0.7), &mut general);
                    assert_eq!(fast, general, "insert, dim {dim}, window ({a}, {b})");
                    let (mut gf, mut gg) = (vec![0.25f32; 9 * dim], vec![0.25f32; 9 * dim]);
                    let rf = insert_backward(&x_hat, a, b, edges, dims, &g_out, &mut gf);
                    let args = (&x_hat[..], a, b, edges, dims, (&g_out[..], 1.0, 1.0));
                    let rg = backward_with(args, Direct { dst: &mut gg, dim });
                    assert_eq!((rf, gf), (rg, gg), "insert backward, dim {dim}, ({a}, {b})");
                    let (mut ef, mut eg) = (vec![0f32; 9 * dim], vec![0f32; 9 * dim]);
                    extract_forward(&g_out, a, b, dims, &mut ef);
                    extract_forward_d::<f32, 0>(&g_out, a, b, dims, &mut eg);
                    assert_eq!(ef, eg, "extract, dim {dim}, window ({a}, {b})");
                }
            }
        }
    }

    #[test]
    fn insert_gradients_match_finite_differences() {
        let x_hat = random(DIMS.sub * DIMS.dim, 3);
        let g_out = random(DIMS.steps * DIMS.dim, 4);
        for open_start in [false, true] {
            for open_end in [false, true] {
                let edges = Edges {
                    open_start,
                    open_end,
                };
                let loss = |x: &[f64], a: f64, b: f64| {
                    let mut c = vec![0.0; DIMS.steps * DIMS.dim];
                    insert_forward(x, a, b, edges, DIMS, &mut c);
                    c.iter().zip(&g_out).map(|(o, g)| o * g).sum::<f64>()
                };
                for &(a, b) in &WINDOWS {
                    let mut g_x = vec![0.0; x_hat.len()];
                    let (ga, gb) = insert_backward(&x_hat, a, b, edges, DIMS, &g_out, &mut g_x);
                    assert_close(ga, fd(&|v| loss(&x_hat, v, b), a), "insert d/da");
                    assert_close(gb, fd(&|v| loss(&x_hat, a, v), b), "insert d/db");
                    for i in 0..x_hat.len() {
                        let f = |v: f64| {
                            let mut x = x_hat.clone();
                            x[i] = v;
                            loss(&x, a, b)
                        };
                        assert_close(g_x[i], fd(&f, x_hat[i]), "insert d/dx_hat");
                    }
                }
            }
        }
    }

    #[test]
    fn abutting_windows_partition_the_canvas() {
        let dims = Dims {
            steps: 200,
            sub: 50,
            dim: 1,
        };
        let ones = vec![1.0f64; 50];
        let mut canvas = vec![0.0; 200];
        let cuts = [0.0, 0.3137, 0.702, 1.0];
        for n in 0..3 {
            let edges = Edges {
                open_start: n == 0,
                open_end: n == 2,
            };
            insert_forward(&ones, cuts[n], cuts[n + 1], edges, dims, &mut canvas);
        }
        for (t, v) in canvas.iter().enumerate() {
            assert!((v - 1.0).abs() < 1e-12, "step {t} covered {v} times");
        }
    }

    #[test]
    fn extract_then_insert_reproduces_a_linear_ramp() {
        let dims = Dims {
            steps: 200,
            sub: 50,
            dim: 1,
        };
        let tau: Vec<f64> = (0..200).map(|t| t as f64 / 199.0).collect();
        let mut sub = vec![0.0; 50];
        extract_forward(&tau, 0.25, 0.75, dims, &mut sub);
        assert!((sub[0] - 0.25).abs() < 1e-12 && (sub[49] - 0.75).abs() < 1e-12);
        let mut canvas = vec![0.0; 200];
        insert_forward(
            &sub,
            0.25,
            0.75,
            Edges {
                open_start: true,
                open_end: true,
            },
            dims,
            &mut canvas,
        );
        for t in 60..140 {
            assert!((canvas[t] - tau[t]).abs() < 1e-9, "step {t}");
        }
    }

    #[test]
    fn dfdx_insert_op_matches_the_kernel_gradients() {
        let dev = Cpu::default();
        let dims = DIMS;
        let xs: Vec<f32> = random(2 * 14, 5).iter().map(|&v| v as f32).collect();
        let x = dev.tensor_from_vec(xs.clone(), (2, 14));
        let a = dev.tensor_from_vec(vec![0.1313f32, 0.3131], (2, 1));
        let b = dev.tensor_from_vec(vec![0.6171f32, 0.9411], (2, 1));
        let edges = [
            Edges {
                open_start: true,
                open_end: false,
            },
            Edges {
                open_start: false,
                open_end: false,
            },
        ];
        let out = insert(
            x.retaped(),
            a.retaped(),
            b.retaped(),
            &edges,
            &[1.0, 0.5],
            dims,
        );
        let grads = out.sum().backward();
        let ga = grads.get(&a).as_vec();
        let mut g_x = vec![0f32; 14];
        let ones = vec![0.5f32; 46];
        let (da, _) = insert_backward(&xs[14..], 0.3131, 0.9411, edges[1], dims, &ones, &mut g_x);
        assert!((ga[1] - da).abs() < 1e-4, "{} vs {}", ga[1], da);
        assert_eq!(grads.get(&x).as_vec()[14..], g_x[..]);
    }

    /// The canvas backward, which forms `resid · g_ll · scale` per step inside the
    /// span and adds into x̂'s gradient directly (change 14), against the per-row
    /// (T·D) temporaries and zeroed per-segment copies it replaced: equal to the bit.
    #[test]
    fn canvas_backward_equals_the_per_row_temporaries_bit_for_bit() {
        type Tp = OwnedTape<f32, Cpu>;
        let dev = Cpu::default();
        let dims = DIMS;
        let (m, row_in, row_out) = (3, 14, 46);
        let f = |v: Vec<f64>| v.iter().map(|&x| x as f32).collect::<Vec<f32>>();
        let xs = [f(random(m * row_in, 11)), f(random(m * row_in, 12))];
        let x: Vec<_> = xs
            .iter()
            .map(|v| dev.tensor_from_vec(v.clone(), (m, row_in)))
            .collect();
        let bounds = [
            vec![0.0f32; m],
            vec![0.4137, 0.5519, 0.2],
            vec![1.0, 0.8311, 0.6],
        ];
        let ab: Vec<_> = bounds
            .iter()
            .map(|v| dev.tensor_from_vec(v.clone(), (m, 1)))
            .collect();
        let edges = [
            vec![
                Edges {
                    open_start: true,
                    open_end: false
                };
                m
            ],
            vec![
                Edges {
                    open_start: false,
                    open_end: true,
                },
                Edges {
                    open_start: false,
                    open_end: false,
                },
                Edges {
                    open_start: false,
                    open_end: false,
                },
            ],
        ];
        let scales = [vec![1.0f32; m], vec![1.0, 0.0, 0.5]];
        let segs = (0..2)
            .map(|n| Placed {
                x_hat: x[n].retaped::<Tp>(),
                x_vals: None,
                a: ab[n].retaped::<Tp>(),
                b: ab[n + 1].retaped::<Tp>(),
                edges: edges[n].clone(),
                scale: scales[n].clone(),
            })
            .collect();
        let (target, rows) = (f(random(2 * row_out, 13)), [1, 0, 1]);
        let (ll, canvas) = canvas_log_lik(segs, &target, &rows, 0.3, dims);
        let up = vec![0.7f32, -1.3, 2.1];
        let grads = (ll * dev.tensor_from_vec(up.clone(), (m,)))
            .sum()
            .backward();
        // The old backward: per row a (T·D) gradient, per segment a zeroed g_x.
        let inv_var = (1.0 / (0.3f64 * 0.3)) as f32;
        let mut want_ab = vec![vec![0f32; m]; 3];
        for n in 0..2 {
            let mut g_x = vec![0f32; m * row_in];
            for r in (0..m).filter(|&r| scales[n][r] != 0.0) {
                let t = &target[rows[r] * row_out..(rows[r] + 1) * row_out];
                let g_row: Vec<f32> = t
                    .iter()
                    .zip(&canvas[r * row_out..(r + 1) * row_out])
                    .map(|(&t, &c)| (t - c) * inv_var * up[r] * scales[n][r])
                    .collect();
                let (da, db) = insert_backward(
                    &xs[n][r * row_in..(r + 1) * row_in],
                    bounds[n][r],
                    bounds[n + 1][r],
                    edges[n][r],
                    dims,
                    &g_row,
                    &mut g_x[r * row_in..(r + 1) * row_in],
                );
                want_ab[n][r] += da;
                want_ab[n + 1][r] += db;
            }
            assert_eq!(grads.get(&x[n]).as_vec(), g_x, "x_hat of segment {n}");
        }
        for (i, want) in want_ab.iter().enumerate() {
            assert_eq!(&grads.get(&ab[i]).as_vec(), want, "window bound {i}");
        }
    }

    #[test]
    fn fused_canvas_matches_insert_plus_gaussian() {
        type Tp = OwnedTape<f32, Cpu>;
        let dev = Cpu::default();
        let dims = DIMS;
        let f = |v: Vec<f64>| v.iter().map(|&x| x as f32).collect::<Vec<f32>>();
        let x1 = dev.tensor_from_vec(f(random(28, 7)), (2, 14));
        let x2 = dev.tensor_from_vec(f(random(28, 8)), (2, 14));
        let a1 = dev.tensor_from_vec(vec![0.0f32, 0.0], (2, 1));
        let b1 = dev.tensor_from_vec(vec![0.4137f32, 0.5519], (2, 1));
        let b2 = dev.tensor_from_vec(vec![1.0f32, 0.8311], (2, 1));
        let target = f(random(92, 9));
        let e1 = vec![
            Edges {
                open_start: true,
                open_end: false
            };
            2
        ];
        let e2 = vec![
            Edges {
                open_start: false,
                open_end: true,
            },
            Edges {
                open_start: false,
                open_end: false,
            },
        ];
        let segs = vec![
            Placed {
                x_hat: x1.retaped::<Tp>(),
                x_vals: None,
                a: a1.retaped::<Tp>(),
                b: b1.retaped::<Tp>(),
                edges: e1.clone(),
                scale: vec![1.0, 1.0],
            },
            Placed {
                x_hat: x2.retaped::<Tp>(),
                x_vals: None,
                a: b1.retaped::<Tp>(),
                b: b2.retaped::<Tp>(),
                edges: e2.clone(),
                scale: vec![1.0, 0.0],
            },
        ];
        let (ll, canvas) = canvas_log_lik(segs, &target, &[1, 0], 0.3, dims);
        let g_fused = ll.sum().backward();
        // The same through the separate insert op and dfdx arithmetic.
        let c = insert(
            x1.retaped::<Tp>(),
            a1.retaped::<Tp>(),
            b1.retaped::<Tp>(),
            &e1,
            &[1.0, 1.0],
            dims,
        ) + insert(
            x2.retaped::<Tp>(),
            b1.retaped::<Tp>(),
            b2.retaped::<Tp>(),
            &e2,
            &[1.0, 0.0],
            dims,
        );
        let mut swapped = target[46..].to_vec();
        swapped.extend_from_slice(&target[..46]);
        let tgt = dev.tensor_from_vec(swapped, (2, 46));
        assert!(c
            .as_vec()
            .iter()
            .zip(&canvas)
            .all(|(p, q)| (p - q).abs() < 1e-6));
        let ll2 = ((c - tgt).square() * (-0.5 / 0.09)).sum::<(usize,), Axis<1>>();
        let g_sep = ll2.sum().backward();
        for t in [&x1, &x2, &b1, &b2] {
            let (p, q) = (g_fused.get(t).as_vec(), g_sep.get(t).as_vec());
            assert!(
                p.iter()
                    .zip(&q)
                    .all(|(u, v)| (u - v).abs() < 1e-3 * (1.0 + v.abs())),
                "{p:?} vs {q:?}"
            );
        }
    }
}
