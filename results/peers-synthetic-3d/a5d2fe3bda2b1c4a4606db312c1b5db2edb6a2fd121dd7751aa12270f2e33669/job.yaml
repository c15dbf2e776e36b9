id: a5d2fe3bda2b1c4a4606db312c1b5db2edb6a2fd121dd7751aa12270f2e33669
spec: peers-synthetic-3d
seed_index: 1
sweep:
- path: method
  value: ar-hmm
config:
  method: ar-hmm
  data:
    name: synthetic-3d
    seed: 0
    steps: 200
    source:
      kind: synthetic
      goals:
      - - 1.0
        - 1.0
        - 1.0
      - - 1.0
        - -1.0
        - -1.0
      - - -1.0
        - 1.0
        - -1.0
      - - -1.0
        - -1.0
        - 1.0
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
    skills: 12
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
    weight_decay: 0.5
    c_d:
      start: 0.0
      end: 2.0
      iterations: 30000
    c_s:
      start: 0.0
      end: 1.0
      iterations: 30000
    gamma_d: 3.0
    gamma_s: 3.0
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
    seed: 8539238194111450
provenance:
  crate_version: "0.1.0"
  git_commit: 4742a9b3bb5538a98b2dac713bfb572f0199108a
  rustc: rustc 1.95.0 (59807616e 2026-04-14)
  target: x86_64-unknown-linux-gnu
  cpu_model: Intel(R) Xeon(R) Processor @ 2.60GHz
  cpu_flags:
  - fpu
  - vme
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
  - ss
  - ht
  - syscall
  - nx
  - pdpe1gb
  - rdtscp
  - lm
  - constant_tsc
  - rep_good
  - nopl
  - xtopology
  - nonstop_tsc
  - cpuid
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
  - abm
  - 3dnowprefetch
  - cpuid_fault
  - ssbd
  - ibrs
  - ibpb
  - stibp
  - ibrs_enhanced
  - fsgsbase
  - tsc_adjust
  - bmi1
  - avx2
  - smep
  - bmi2
  - erms
  - invpcid
  - avx512f
  - avx512dq
  - rdseed
  - adx
  - smap
  - avx512ifma
  - clflushopt
  - clwb
  - avx512cd
  - sha_ni
  - avx512bw
  - avx512vl
  - xsaveopt
  - xsavec
  - xgetbv1
  - xsaves
  - wbnoinvd
  - arat
  - avx512vbmi
  - umip
  - pku
  - ospke
  - avx512_vbmi2
  - gfni
  - vaes
  - vpclmulqdq
  - avx512_vnni
  - avx512_bitalg
  - avx512_vpopcntdq
  - rdpid
  - fsrm
  - md_clear
  - flush_l1d
  - arch_capabilities
  platform:
    arch: x86_64
    os: linux
    simd: avx512f
    caches:
      L1d: 48K
      L2: 1280K
      L3: 49152K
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
  fingerprint: 183f0e829498c08f
wall_time_s: 329.133579314
resumed: false
