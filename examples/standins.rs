//! Draws 6 raw (unaugmented) trajectories of each simulated stand-in, the HRI task
//! executions' cuts and the teaching demonstrations, into `figures/standins.png`, and
//! writes the example recordings file `experiments/data/teaching-2d-standin-example.csv`,
//! and for the README's "Your own recordings": 40 demonstrations to train on
//! (`…-recordings.csv`), 6 held-out ones (`…-heldout.csv`) and two long takes of 8
//! boxes each (`…-take.csv`) for `skid segment`.
//! Run: `cargo run --release --example standins`.

use plotters::prelude::*;
use skid::data::hri::HriConfig;
use skid::data::recordings::write_csv;
use skid::data::resample::Recording;
use skid::data::teaching::{example_range, example_recordings, example_take, TeachingConfig};

const PNG: &str = "figures/standins.png";
const CSV: &str = "experiments/data/teaching-2d-standin-example.csv";
const HELDOUT: &str = "experiments/data/teaching-2d-standin-heldout.csv";
const RECORDINGS: &str = "experiments/data/teaching-2d-standin-recordings.csv";
const TAKE: &str = "experiments/data/teaching-2d-standin-take.csv";

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let hri = HriConfig::paper();
    let runs = skid::data::hri::example_cuts(&hri, 6);
    let teach = example_recordings(&TeachingConfig::paper(), 6);
    skid::figures::style::init_font();
    let (w, h) = (1500u32, 720u32);
    let mut rgb = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        let (left, right) = root.split_horizontally(750);
        panel(
            &left,
            "2-D HRI stand-in (simulated): 6 raw cuts",
            &runs,
            &hri.goals,
        )?;
        panel(
            &right,
            "2-D teaching stand-in (simulated): 6 raw demonstrations",
            &teach,
            &TeachingConfig::paper().goals,
        )?;
        root.present()?;
    }
    let mut png_bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut png_bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header()?.write_image_data(&rgb)?;
    }
    std::fs::write(PNG, png_bytes)?;
    std::fs::create_dir_all("experiments/data")?;
    std::fs::write(CSV, write_csv(&teach, &["x", "y"]))?;
    let paper = TeachingConfig::paper();
    std::fs::write(
        HELDOUT,
        write_csv(&example_range(&paper, 6..12), &["x", "y"]),
    )?;
    std::fs::write(
        RECORDINGS,
        write_csv(&example_range(&paper, 12..52), &["x", "y"]),
    )?;
    let takes: Vec<Recording> = (0..2).map(|i| example_take(&paper, 8, i)).collect();
    std::fs::write(TAKE, write_csv(&takes, &["x", "y"]))?;
    println!("wrote {PNG}, {CSV}, {RECORDINGS}, {HELDOUT} and {TAKE}");
    Ok(())
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    recs: &[Recording],
    goals: &[Vec<f64>],
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(40)
        .build_cartesian_2d(-1.6f64..1.6, -1.6f64..1.6)?;
    chart.configure_mesh().x_desc("x").y_desc("y").draw()?;
    for (i, r) in recs.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        let pts = r.values.chunks_exact(2).map(|p| (p[0], p[1]));
        chart.draw_series(LineSeries::new(pts, color.stroke_width(1)))?;
        let start = (r.values[0], r.values[1]);
        chart.draw_series(std::iter::once(Circle::new(start, 5, color.filled())))?;
    }
    for (k, g) in goals.iter().enumerate() {
        chart.draw_series(std::iter::once(Cross::new(
            (g[0], g[1]),
            9,
            BLACK.stroke_width(3),
        )))?;
        chart.draw_series(std::iter::once(Text::new(
            format!("goal {k}"),
            (g[0] + 0.06, g[1] + 0.08),
            ("sans-serif", 16),
        )))?;
    }
    Ok(())
}
