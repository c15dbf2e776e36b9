//! Dynamically shaped layers on dfdx tensors: affine maps and ELU.
//!
//! Sizes are run-time values (the S-sweep uses one binary for S = 2..16).

use dfdx::prelude::*;
use dfdx::tensor::Tape as _;

pub type Tape = OwnedTape<f32, Cpu>;
pub type T2 = Tensor<(usize, usize), f32, Cpu, Tape>;
pub type C2 = Tensor<(usize, usize), f32, Cpu>;

/// The values of a tensor built by an op (contiguous, not a broadcast or permuted
/// view), in one memcpy: dfdx's `as_vec` walks an index iterator element by element,
/// which showed up at 6 % of a step. A broadcast view has fewer stored values than
/// its shape and makes `copy_into` panic rather than return wrong data. The buffer
/// is not zero-filled first: that memset was 4 % of a 1-D step (docs/performance.md,
/// change 19).
pub fn values<S: Shape, T>(t: &Tensor<S, f32, Cpu, T>) -> Vec<f32> {
    let n = t.shape().num_elements();
    let mut v = Vec::with_capacity(n);
    // SAFETY: the slice is the vector's capacity of n f32s (any bit pattern is an
    // f32). `copy_into` is `copy_from_slice`, which writes all n values and reads
    // none, or panics (lengths differ) before writing, and then the length stays 0.
    unsafe {
        t.copy_into(std::slice::from_raw_parts_mut(v.as_mut_ptr(), n));
        v.set_len(n);
    }
    v
}

/// `x W + b` for x (M, in), W (in, out), b (1, out).
pub fn affine(x: T2, w: &C2, b: &C2) -> T2 {
    let m = x.shape().0;
    let out = w.shape().1;
    let xw = x.matmul(w.clone());
    xw + b
        .clone()
        .reshape_like(&(out,))
        .broadcast_like::<(usize, usize), Axis<0>>(&(m, out))
}

/// ELU, `x` for x > 0 and `exp(x) − 1` otherwise; dfdx 0.13 has none, so this is
/// one op with its backward `1` resp. `y + 1`.
pub fn elu(x: T2) -> T2 {
    let shape = *x.shape();
    let (x, mut tape) = x.split_tape();
    let y: Vec<f32> = x
        .as_vec()
        .iter()
        .map(|&v| super::fastmath::elu(v))
        .collect();
    let out = x.device().tensor_from_vec(y.clone(), shape);
    let (gx, go) = (x.ghost(), out.ghost());
    tape.add_backward_op(move |grads| {
        let g_out = grads.get_or_alloc_mut(&go)?.to_vec();
        let g_in = grads.get_or_alloc_mut(&gx)?;
        for ((gi, go), yv) in g_in.iter_mut().zip(g_out).zip(y) {
            *gi += go * if yv > 0.0 { 1.0 } else { yv + 1.0 };
        }
        Ok(())
    });
    out.put_tape(tape)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elu_values_and_gradient() {
        let dev = Cpu::default();
        let x = dev.tensor_from_vec(vec![-1.0f32, 0.5, -0.2, 2.0], (2, 2));
        let y = elu(x.retaped::<Tape>());
        let yv = y.as_vec();
        assert!((yv[0] - ((-1f32).exp() - 1.0)).abs() < 1e-6 && yv[1] == 0.5);
        let grads = y.sum().backward();
        let g = grads.get(&x).as_vec();
        assert!(
            (g[0] - (-1f32).exp()).abs() < 1e-6
                && g[1] == 1.0
                && (g[2] - (-0.2f32).exp()).abs() < 1e-6
        );
    }

    #[test]
    fn affine_adds_the_bias_to_every_row() {
        let dev = Cpu::default();
        let x = dev.tensor_from_vec(vec![1.0f32, 2.0, 3.0, 4.0], (2, 2));
        let w = dev.tensor_from_vec(vec![1.0f32, 0.0, 0.0, 1.0], (2, 2));
        let b = dev.tensor_from_vec(vec![10.0f32, 20.0], (1, 2));
        let y = affine(x.retaped::<Tape>(), &w, &b);
        assert_eq!(y.as_vec(), vec![11.0, 22.0, 13.0, 24.0]);
    }
}
