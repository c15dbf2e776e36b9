//! Micro-benchmark for docs/performance.md, change 17: instructions per gemm call
//! for each product shape of a 1-D training iteration. Run under callgrind with
//! `--toggle-collect='narrow_gemm::run*'`.
//!
//! `cargo run --release --example narrow_gemm -- SHAPE_INDEX [kernel]` (gemm, or
//! `model::narrow::product` with `kernel`)

use std::hint::black_box;

#[allow(dead_code)]
#[path = "../src/model/narrow.rs"]
mod narrow;

/// (label, m, k, n, a transposed, b transposed, accumulate)
const SHAPES: &[(&str, usize, usize, usize, bool, bool, bool)] = &[
    ("f out1", 1280, 64, 16, false, false, false),
    ("f out2", 1280, 16, 2, false, false, false),
    ("f enc0", 1280, 50, 30, false, false, false),
    ("f enc1", 1280, 30, 15, false, false, false),
    ("f enc2", 1280, 15, 6, false, false, false),
    ("f encskip", 1280, 6, 6, false, false, true),
    ("f dec0", 1280, 6, 15, false, false, false),
    ("f dec1", 1280, 15, 30, false, false, false),
    ("f dec1skip", 1280, 6, 30, false, false, true),
    ("f dec2", 1280, 30, 50, false, false, false),
    ("f dec2skip", 1280, 6, 50, false, false, true),
    ("f rnn", 1280, 64, 64, false, false, false),
    ("w out1", 64, 1280, 16, true, false, true),
    ("w out2", 16, 1280, 2, true, false, true),
    ("w enc0", 50, 1280, 30, true, false, true),
    ("w enc1", 30, 1280, 15, true, false, true),
    ("w enc2", 15, 1280, 6, true, false, true),
    ("w encskip", 6, 1280, 6, true, false, true),
    ("w dec0", 6, 1280, 15, true, false, true),
    ("w dec1", 15, 1280, 30, true, false, true),
    ("w dec1skip", 6, 1280, 30, true, false, true),
    ("w dec2", 30, 1280, 50, true, false, true),
    ("w dec2skip", 6, 1280, 50, true, false, true),
    ("w rnn", 64, 1280, 64, true, false, true),
    ("i out2", 1280, 2, 16, false, true, false),
    ("i out1", 1280, 16, 64, false, true, false),
    ("i enc2", 1280, 6, 15, false, true, false),
    ("i enc1", 1280, 15, 30, false, true, false),
    ("i encskip", 1280, 6, 6, false, true, true),
    ("i dec2", 1280, 50, 30, false, true, false),
    ("i dec2skip", 1280, 50, 6, false, true, true),
    ("i dec1", 1280, 30, 15, false, true, false),
    ("i dec1skip", 1280, 30, 6, false, true, true),
    ("i dec0", 1280, 15, 6, false, true, false),
    ("i rnn", 1280, 64, 64, false, true, true),
];

#[allow(clippy::too_many_arguments)]
fn call(
    kern: bool,
    dst: &mut [f32],
    a: &[f32],
    b: &[f32],
    m: usize,
    k: usize,
    n: usize,
    at: bool,
    bt: bool,
    acc: bool,
) {
    // a as read is m × k: stored k × m when transposed; b as read k × n: stored n × k.
    let (ars, acs) = if at { (1, m as isize) } else { (k as isize, 1) };
    let (brs, bcs) = if bt { (1, k as isize) } else { (n as isize, 1) };
    if kern {
        // SAFETY: dst is m × n.
        unsafe {
            narrow::product(
                dst.as_mut_ptr(),
                acc,
                a,
                b,
                (brs as usize, bcs as usize),
                (m, k, n),
            )
        };
        return;
    }
    // SAFETY: dense operands of the sizes allocated in main.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst.as_mut_ptr(),
            1,
            n as isize,
            acc,
            a.as_ptr(),
            acs,
            ars,
            b.as_ptr(),
            bcs,
            brs,
            if acc { 1.0 } else { 0.0 },
            1.0,
            false,
            false,
            false,
            gemm::Parallelism::None,
        )
    }
}

#[inline(never)]
fn run(
    kern: bool,
    reps: usize,
    dst: &mut [f32],
    a: &[f32],
    b: &[f32],
    s: (&str, usize, usize, usize, bool, bool, bool),
) {
    for _ in 0..reps {
        call(
            kern,
            dst,
            black_box(a),
            black_box(b),
            s.1,
            s.2,
            s.3,
            s.4,
            s.5,
            s.6,
        );
    }
}

fn main() {
    let i: usize = std::env::args()
        .nth(1)
        .expect("shape index")
        .parse()
        .unwrap();
    let s = SHAPES[i];
    let kern = std::env::args().nth(2).is_some_and(|v| v == "kernel");
    let (m, k, n) = (s.1, s.2, s.3);
    let a: Vec<f32> = (0..m * k).map(|v| (v % 7) as f32 * 0.1).collect();
    let b: Vec<f32> = (0..k * n).map(|v| (v % 5) as f32 * 0.1).collect();
    let mut dst = vec![0f32; m * n];
    run(kern, 1, &mut dst, &a, &b, s);
    run(kern, 100, &mut dst, &a, &b, s);
    println!("{} {}", s.0, black_box(dst[0]));
}
