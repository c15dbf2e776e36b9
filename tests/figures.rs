//! The figures end to end through the real `skid` binary: the smoke spec (1-D)
//! and a planar (2-D) variant of it are trained into a temporary results folder
//! and collected, then `skid figure all` draws every figure they have data for.
//! Each PNG must exist, have its figure's size and not be blank. The stored
//! results under `results/` are drawn the same way when they exist.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use skid::figures::Figure;

const SKID: &str = env!("CARGO_BIN_EXE_skid");

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn skid(args: &[&str]) -> Output {
    Command::new(SKID)
        .args(args)
        .current_dir(root())
        .output()
        .expect("skid starts")
}

fn ok(args: &[&str]) -> String {
    let out = skid(args);
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "skid {args:?} failed:\n{text}");
    text
}

/// The smoke spec with 2-D goals (the corners of the square), so Fig. 8 and the
/// multi-dimension panels have real planar runs to draw.
fn planar_spec(dir: &Path) -> PathBuf {
    let smoke = fs::read_to_string(root().join("experiments/smoke.yaml")).unwrap();
    let planar = smoke
        .replace("dataset: synthetic-1d", "dataset: synthetic-3d")
        .replace(
            "data:\n  source:\n",
            "data:\n  source:\n    goals: [[1.0, 1.0], [1.0, -1.0], [-1.0, -1.0], [-1.0, 1.0]]\n",
        );
    assert_ne!(
        planar, smoke,
        "experiments/smoke.yaml changed shape; update planar_spec"
    );
    let path = dir.join("planar-smoke.yaml");
    fs::write(&path, planar).unwrap();
    path
}

/// mocap6 (the CMU recordings, `skid figure mocap6`) at a few iterations on
/// few cuts: SKID, and the velocity-minima peer (ar-hmm left out: it takes
/// minutes), both scored on the whole sequences.
fn mocap6_specs(dir: &Path) -> [PathBuf; 2] {
    let data = "data:\n  source:\n    train_trajectories: 100\n    \
                cuts: {count: 50, test_count: 20, length: [5, 10], unit: time}\n";
    let skid = dir.join("mocap6-smoke.yaml");
    fs::write(
        &skid,
        format!("dataset: mocap6\nseeds: 1\neval_every: 10\ntrain: {{iterations: 20}}\n{data}"),
    )
    .unwrap();
    let peers = dir.join("peers-mocap6-smoke.yaml");
    fs::write(
        &peers,
        format!("dataset: mocap6\nseeds: 1\nmethod: velocity-minima\n{data}"),
    )
    .unwrap();
    [skid, peers]
}

/// Trains and collects the specs once; the tests share the results folder.
fn results() -> &'static (tempfile::TempDir, PathBuf) {
    static R: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    R.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let results = dir.path().join("results");
        let r = results.to_str().unwrap();
        let planar = planar_spec(dir.path());
        let [mocap6, peers] = mocap6_specs(dir.path());
        for spec in [root().join("experiments/smoke.yaml"), planar, mocap6, peers] {
            let s = spec.to_str().unwrap();
            ok(&["run", s, "--results", r, "--jobs", "2"]);
            ok(&["collect", s, "--results", r]);
        }
        (dir, results)
    })
}

/// The slots the fixture fills: 1-D smoke for the 1-D data set and the S-sweep,
/// the planar smoke for the 2-D teaching data set, the mocap6 smokes for mocap6.
const FILLED: [&str; 10] = [
    "--spec",
    "synthetic-1d=smoke",
    "--spec",
    "s-sweep=smoke",
    "--spec",
    "teaching-2d-standin=planar-smoke",
    "--spec",
    "mocap6=mocap6-smoke",
    "--spec",
    "peers-mocap6=peers-mocap6-smoke",
];

/// Width, height and the grey levels of an 8-bit RGB PNG.
fn decode(path: &Path) -> (u32, u32, Vec<f64>) {
    let decoder = png::Decoder::new(
        fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())),
    );
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(
        (info.color_type, info.bit_depth),
        (png::ColorType::Rgb, png::BitDepth::Eight),
        "{}",
        path.display()
    );
    let grey = buf[..info.buffer_size()]
        .chunks(3)
        .map(|p| (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0)
        .collect();
    (info.width, info.height, grey)
}

/// Checks one drawn figure: the PNG has the figure's size and real content, the SVG exists.
fn check_drawn(out: &Path, figure: Figure) {
    let png = out.join(format!("{figure}.png"));
    let (w, h, grey) = decode(&png);
    assert_eq!((w, h), figure.size(), "{figure}: PNG size");
    let n = grey.len() as f64;
    let mean = grey.iter().sum::<f64>() / n;
    let variance = grey.iter().map(|g| (g - mean).powi(2)).sum::<f64>() / n;
    let inked = grey.iter().filter(|&&g| g < 200.0).count() as f64 / n;
    // A blank page has variance 0 and no ink; the drawn figures of the smoke
    // fixture have grey variances of 600–2,600 and 2.5–12 % of their pixels inked.
    assert!(
        variance > 200.0 && inked > 0.01,
        "{figure} looks blank: grey variance {variance:.0}, {:.1} % inked",
        100.0 * inked
    );
    let svg = fs::read_to_string(out.join(format!("{figure}.svg"))).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.len() > 10_000,
        "{figure}: SVG"
    );
}

fn drawn_in(stdout: &str) -> Vec<Figure> {
    Figure::ALL
        .into_iter()
        .filter(|f| {
            stdout
                .lines()
                .any(|l| l.starts_with(&format!("{f}: wrote ")))
        })
        .collect()
}

#[test]
fn every_figure_with_data_is_drawn_at_its_size_and_is_not_blank() {
    let (dir, results) = results();
    let out = dir.path().join("figures");
    let mut args = vec![
        "figure",
        "all",
        "--results",
        results.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(&FILLED);
    let stdout = ok(&args);
    assert_eq!(drawn_in(&stdout), Figure::ALL, "{stdout}");
    for figure in Figure::ALL {
        check_drawn(&out, figure);
    }
    assert!(
        stdout.contains(
            "3-D synthetic not yet run: make it with `skid run experiments/synthetic-3d.yaml"
        ),
        "{stdout}"
    );
    assert!(stdout.contains("continuous not yet run"), "{stdout}");
    assert!(stdout.contains("ar-hmm on mocap6 not yet run"), "{stdout}");
    let leftovers: Vec<_> = fs::read_dir(&out)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

#[test]
fn the_same_results_draw_the_same_png_bytes() {
    let (dir, results) = results();
    let r = results.to_str().unwrap();
    let bytes = |name: &str| {
        let out = dir.path().join(name);
        let mut args = vec![
            "figure",
            "fig3",
            "--results",
            r,
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(&FILLED);
        ok(&args);
        fs::read(out.join("fig3.png")).unwrap()
    };
    assert!(
        bytes("first") == bytes("second"),
        "fig3.png differs between two draws of the same results"
    );
}

#[test]
fn one_dimensional_data_skip_fig8_with_the_reason() {
    let (dir, results) = results();
    let out = dir.path().join("fig8-1d");
    let stdout = ok(&[
        "figure",
        "all",
        "--results",
        results.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--spec",
        "teaching-2d-standin=smoke",
    ]);
    assert!(
        stdout.contains("fig8: skipped: needs planar (2-D) trajectories"),
        "{stdout}"
    );
    assert!(!out.join("fig8.png").exists());
    let single = skid(&[
        "figure",
        "fig8",
        "--results",
        results.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--spec",
        "teaching-2d-standin=smoke",
    ]);
    assert!(
        !single.status.success(),
        "asking for one undrawable figure is an error"
    );
}

#[test]
fn without_results_every_figure_is_skipped_with_the_command_that_makes_them() {
    let dir = tempfile::tempdir().unwrap();
    let (results, out) = (dir.path().join("results"), dir.path().join("figures"));
    let (r, o) = (results.to_str().unwrap(), out.to_str().unwrap());
    let stdout = ok(&["figure", "all", "--results", r, "--out", o]);
    for figure in Figure::ALL {
        let line = stdout
            .lines()
            .find(|l| l.starts_with(&format!("{figure}: skipped: ")))
            .unwrap_or_else(|| panic!("no skip line for {figure}:\n{stdout}"));
        assert!(
            line.contains("skid run experiments/") && line.contains("skid collect experiments/"),
            "{line}"
        );
    }
    assert!(stdout.contains("0 of 7 figures drawn"), "{stdout}");
    assert!(!out.join("fig5.png").exists());
    let single = skid(&["figure", "fig5", "--results", r, "--out", o]);
    let err = String::from_utf8_lossy(&single.stderr);
    assert!(
        !single.status.success() && err.contains("skid run experiments/synthetic-1d.yaml"),
        "{err}"
    );
}

#[test]
fn bad_names_are_refused_with_the_choices() {
    let unknown = skid(&["figure", "fig9"]);
    let err = String::from_utf8_lossy(&unknown.stderr);
    assert!(
        !unknown.status.success() && err.contains("fig3") && err.contains("all"),
        "{err}"
    );
    let slot = skid(&["figure", "fig5", "--spec", "synthetic-2d=smoke"]);
    let err = String::from_utf8_lossy(&slot.stderr);
    assert!(
        !slot.status.success()
            && err.contains("unknown slot `synthetic-2d`")
            && err.contains("synthetic-1d"),
        "{err}"
    );
}

/// The results stored in the repository (when there are any) draw too.
#[test]
fn stored_results_draw_every_figure_they_have_data_for() {
    let stored = root().join("results");
    if !stored.join("SHA256SUMS").is_file() {
        eprintln!("no stored results in {}: nothing to draw", stored.display());
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figures");
    let stdout = ok(&[
        "figure",
        "all",
        "--results",
        stored.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let drawn = drawn_in(&stdout);
    assert!(
        !drawn.is_empty(),
        "the stored results draw no figure:\n{stdout}"
    );
    for figure in drawn {
        check_drawn(&out, figure);
    }
}
