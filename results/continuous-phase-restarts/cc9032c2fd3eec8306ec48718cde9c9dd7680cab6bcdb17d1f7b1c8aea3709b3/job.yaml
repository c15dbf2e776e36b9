id: cc9032c2fd3eec8306ec48718cde9c9dd7680cab6bcdb17d1f7b1c8aea3709b3
spec: continuous-phase-restarts
seed_index: 2
sweep: []
config:
  data:
    name: synthetic-1d
    seed: 0
    steps: 200
    source:
      kind: synthetic
      goals:
      - - -1.0
      - - 0.0
      - - 1.0
      goal_noise: 0.05
      duration_range:
      - 0.7
      - 1.3
      augmentation_std: 0.05
      skills_per_trajectory:
      - 1
      - 2
      - 3
      train_per_count: 10000
      test_per_count: 1000
  model:
    hidden: 64
    linear: 16
    n_max: 3
    skills: 6
    sub_steps: 50
    vae_hidden:
    - 30
    - 15
    t_eps: 0.85
  train:
    iterations: 30000
    batch: 64
    k_samples: 20
    lr: 0.001
    weight_decay: 0.05
    c_d:
      start: 0.0
      end: 1.0
      iterations: 30000
    c_s:
      start: 0.0
      end: 1.0
      iterations: 30000
    gamma_d: 5.0
    gamma_s: 5.0
    temperature:
      start: 1.0
      end: 0.2
      iterations: 30000
    mu_d: 0.0
    sigma_d: 1.0
    vae_sigma: 0.02
    p_sigma: 0.1
    grad_clip: 0.0
    eval_every: 500
    seed: 4018506859110470
    ema: 0.998
    restarts:
      candidates: 5
      iterations: 1000
      at_phases: true
    phases:
    - start: 0
      skills:
      - 0
      - 2
    - start: 3000
      skills:
      - 0
      - 2
      - 3
      - 5
    - start: 6000
      skills:
      - 0
      - 1
      - 2
      - 3
      - 4
      - 5
provenance:
  crate_version: "0.1.0"
  git_commit: 7c33639a55576ee4a501e89983d0cff284693865
  rustc: rustc 1.95.0 (59807616e 2026-04-14)
  target: x86_64-unknown-linux-gnu
  cpu_model: AMD EPYC
  cpu_flags:
  - fpu
  - de
  - pse
  - tsc
  - msr
  - pae
  - mce
  - cx8
  - apic
  - sep
  - mtrr
  - pge
  - mca
  - cmov
  - pat
  - pse36
  - clflush
  - mmx
  - fxsr
  - sse
  - sse2
  - ht
  - syscall
  - nx
  - mmxext
  - fxsr_opt
  - pdpe1gb
  - rdtscp
  - lm
  - constant_tsc
  - rep_good
  - nopl
  - xtopology
  - nonstop_tsc
  - cpuid
  - extd_apicid
  - tsc_known_freq
  - pni
  - pclmulqdq
  - ssse3
  - fma
  - cx16
  - pcid
  - sse4_1
  - sse4_2
  - x2apic
  - movbe
  - popcnt
  - tsc_deadline_timer
  - aes
  - xsave
  - avx
  - f16c
  - rdrand
  - hypervisor
  - lahf_lm
  - cmp_legacy
  - cr8_legacy
  - abm
  - sse4a
  - misalignsse
  - 3dnowprefetch
  - osvw
  - topoext
  - ssbd
  - ibrs
  - ibpb
  - stibp
  - vmmcall
  - fsgsbase
  - tsc_adjust
  - bmi1
  - avx2
  - smep
  - bmi2
  - erms
  - invpcid
  - rdseed
  - adx
  - smap
  - clflushopt
  - clwb
  - sha_ni
  - xsaveopt
  - xsavec
  - xgetbv1
  - xsaves
  - clzero
  - xsaveerptr
  - wbnoinvd
  - arat
  - umip
  - pku
  - ospke
  - vaes
  - vpclmulqdq
  - rdpid
  - fsrm
  platform:
    arch: x86_64
    os: linux
    simd: avx2+fma
    caches:
      L1d: 32K
      L2: 512K
      L3: 32768K
    rustc: rustc 1.95.0 (59807616e 2026-04-14)
    crates:
      dfdx: "0.13.0"
      gemm: "0.15.5"
      gemm-common: "0.15.5"
      gemm-f32: "0.15.5"
      gemm-f64: "0.15.5"
      libm: "0.2.16"
      polars: "0.55.2"
      rand: 0.10.5+0.8.8
      rand_distr: 0.4.3+0.6.0
      rand_pcg: 0.10.3+0.3.1
  numeric:
    target: x86_64-unknown-linux-gnu
    gemm_kernel: fma
    gemm_kc: 512
    libm: glibc 2.36
    libm_variant: fma
    rustc: rustc 1.95.0 (59807616e 2026-04-14)
    crates:
      dfdx: "0.13.0"
      gemm: "0.15.5"
      gemm-common: "0.15.5"
      gemm-f32: "0.15.5"
      gemm-f64: "0.15.5"
      libm: "0.2.16"
      polars: "0.55.2"
      rand: 0.10.5+0.8.8
      rand_distr: 0.4.3+0.6.0
      rand_pcg: 0.10.3+0.3.1
  fingerprint: d19933b636c2e1ed
wall_time_s: 799.075674004
resumed: false
