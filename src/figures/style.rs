//! The shared look of every figure, and the primitives plotters lacks: quantile
//! bands (Figs. 5, 7 C–D), violins and box plots (Fig. 6 b), heatmaps with a colour
//! bar (Fig. 4 B), segment backgrounds (Figs. 3 A, 7 A–B), panel letters, legends
//! and the caption line that names the profile a figure was drawn from.
//!
//! Text uses DejaVu Sans embedded in the binary (`assets/fonts/`, Bitstream Vera
//! licence), so a PNG is the same on any machine and no system font is needed.

use std::ops::Range;
use std::sync::Once;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// DejaVu Sans 2.37 (see `assets/fonts/LICENSE`).
static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
/// The family every text style names; [`init_font`] registers the embedded font under it.
pub const FAMILY: &str = "sans-serif";

/// Text sizes in pixels, for figures about 1,600 px wide.
pub mod size {
    pub const TICK: f64 = 19.0;
    pub const LABEL: f64 = 21.0;
    pub const TITLE: f64 = 22.0;
    pub const ROW: f64 = 25.0;
    pub const LETTER: f64 = 36.0;
    pub const CAPTION: f64 = 18.0;
    pub const NOTE: f64 = 22.0;
}

/// Height of the caption strip at the bottom of every figure (two lines fit).
pub const FOOT: u32 = 56;

/// Registers the embedded font once per process; every figure calls this first.
pub fn init_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are compiled in, so a failure is a broken build, not a user error.
        if plotters::style::register_font(FAMILY, FontStyle::Normal, FONT_BYTES).is_err() {
            panic!("the embedded DejaVuSans.ttf is not a valid font");
        }
    });
}

/// A text style of the embedded font.
pub fn font(px: f64) -> TextStyle<'static> {
    TextStyle::from((FAMILY, px).into_font()).color(&TEXT)
}

/// A drawing error of either backend, as text (the two backends' error types differ).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct DrawError(pub String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        DrawError(e.to_string())
    }
}

pub type Plot = Result<(), DrawError>;
pub type Area<DB> = DrawingArea<DB, Shift>;
pub type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

pub const TEXT: RGBColor = RGBColor(30, 30, 30);
pub const MUTED: RGBColor = RGBColor(110, 110, 110);
pub const GRID: RGBColor = RGBColor(225, 225, 225);
/// Train and test curves (Figs. 5, 6 a, 7 C–D).
pub const TRAIN: RGBColor = RGBColor(43, 108, 176);
pub const TEST: RGBColor = RGBColor(211, 84, 0);

/// One colour per skill index, the same in every panel and figure (tab10 and two
/// darker hues: the paper's largest library has 12 skills). Indices wrap past 12.
const SKILLS: [RGBColor; 12] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(57, 59, 121),
    RGBColor(140, 109, 49),
];

pub fn skill_color(k: usize) -> RGBColor {
    SKILLS[k % SKILLS.len()]
}

/// Trajectory dimensions are dark, so they read over the pale skill backgrounds.
const DIMS: [RGBColor; 3] = [
    RGBColor(0, 0, 0),
    RGBColor(20, 60, 150),
    RGBColor(150, 20, 70),
];

pub fn dim_color(d: usize) -> RGBColor {
    DIMS[d % DIMS.len()]
}

/// Opacity of a segment's skill colour behind the trajectory.
pub const BACKGROUND_ALPHA: f64 = 0.3;

/// Viridis, sampled at nine points and interpolated linearly; `t` in [0, 1].
pub fn colormap(t: f64) -> RGBColor {
    const V: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 45, 123),
        (59, 82, 139),
        (44, 114, 142),
        (33, 145, 140),
        (40, 174, 128),
        (94, 201, 98),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (V.len() - 1) as f64;
    let i = (x.floor() as usize).min(V.len() - 2);
    let f = x - i as f64;
    let lerp = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    let (a, b) = (V[i], V[i + 1]);
    RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

/// A range padded by `frac` of its width on both sides (a zero width becomes ±1).
pub fn padded(lo: f64, hi: f64, frac: f64) -> Range<f64> {
    if !(lo.is_finite() && hi.is_finite()) {
        return 0.0..1.0;
    }
    let w = hi - lo;
    if w <= f64::EPSILON * hi.abs().max(1.0) {
        return lo - 1.0..hi + 1.0;
    }
    lo - frac * w..hi + frac * w
}

/// The finite minimum and maximum of `values` (None if there is none).
pub fn extent(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Axis texts and margins of one chart.
pub struct Axes<'s> {
    pub x: Range<f64>,
    pub y: Range<f64>,
    pub x_desc: &'s str,
    pub y_desc: &'s str,
    pub title: Option<&'s str>,
    /// Numeric x tick labels (off for categories, which draw their own).
    pub x_ticks: bool,
}

/// A chart in the house style: light grid, ticks and axis labels in the embedded font.
pub fn chart<'a, DB: DrawingBackend>(
    area: &'a Area<DB>,
    axes: &Axes,
) -> Result<Chart<'a, DB>, DrawError> {
    let mut b = ChartBuilder::on(area);
    b.margin(8)
        .margin_right(28)
        .x_label_area_size(if axes.x_desc.is_empty() { 30 } else { 56 })
        .y_label_area_size(if axes.y_desc.is_empty() { 76 } else { 106 });
    if let Some(t) = axes.title {
        b.caption(t, font(size::TITLE));
    }
    let mut c = b.build_cartesian_2d(axes.x.clone(), axes.y.clone())?;
    // About one x tick per 80 px (110 px for 4-digit labels), so narrow panels
    // do not run their labels together.
    let x_ticks = if axes.x_ticks {
        let (per, least) = if axes.x.end.abs() >= 1000.0 {
            (110, 2)
        } else {
            (80, 3)
        };
        (c.plotting_area().dim_in_pixel().0 as usize / per).clamp(least, 6)
    } else {
        0
    };
    c.configure_mesh()
        .x_desc(axes.x_desc)
        .y_desc(axes.y_desc)
        .label_style(font(size::TICK))
        .axis_desc_style(font(size::LABEL))
        .bold_line_style(GRID)
        .light_line_style(TRANSPARENT)
        .x_labels(x_ticks)
        .y_labels(5)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()?;
    Ok(c)
}

/// Tick text: no trailing zeros, no "-0".
pub fn tick(v: f64) -> String {
    let a = v.abs();
    let s = if a >= 1000.0 || a == a.round() {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    };
    // A true minus sign, as in print.
    if s == "-0" {
        "0".into()
    } else {
        s.replace('-', "\u{2212}")
    }
}

/// Text at a pixel position of `area`, with an anchor.
pub fn text<DB: DrawingBackend>(
    area: &Area<DB>,
    s: &str,
    at: (i32, i32),
    style: TextStyle,
    anchor: (HPos, VPos),
) -> Plot {
    area.draw(&Text::new(
        s.to_string(),
        at,
        style.pos(Pos::new(anchor.0, anchor.1)),
    ))?;
    Ok(())
}

/// The paper's bold panel letter (A, B, …) in the top-left corner of `area`; the
/// embedded font has one weight, so bold is two strokes one pixel apart.
/// The heading strip of a figure split at `split` pixels into panels A and B,
/// each with its letter and a title at height `y`.
pub fn panel_headings<DB: DrawingBackend>(
    heads: &Area<DB>,
    split: u32,
    y: i32,
    titles: [&str; 2],
) -> Plot {
    let (ha, hb) = heads.split_horizontally(split);
    for ((area, letter), title) in [(&ha, "A"), (&hb, "B")].into_iter().zip(titles) {
        panel_letter(area, letter)?;
        text(
            area,
            title,
            (52, y),
            font(size::ROW),
            (HPos::Left, VPos::Center),
        )?;
    }
    Ok(())
}

pub fn panel_letter<DB: DrawingBackend>(area: &Area<DB>, letter: &str) -> Plot {
    for dx in [0, 1] {
        text(
            area,
            letter,
            (6 + dx, 8),
            font(size::LETTER),
            (HPos::Left, VPos::Top),
        )?;
    }
    Ok(())
}

/// A heading: the data set's name, then a muted note (e.g. its profile).
pub fn heading<DB: DrawingBackend>(area: &Area<DB>, title: &str, note: &str, left: i32) -> Plot {
    let (_, h) = area.dim_in_pixel();
    let y = h as i32 / 2;
    for dx in [0, 1] {
        text(
            area,
            title,
            (left + dx, y),
            font(size::ROW),
            (HPos::Left, VPos::Center),
        )?;
    }
    let w = area.estimate_text_size(title, &font(size::ROW))?.0 as i32;
    let style = font(size::CAPTION).color(&MUTED);
    // A note too wide for the panel loses its leading " · " parts (the spec
    // name comes first, and the caption line repeats it).
    let room = area.dim_in_pixel().0 as i32 - (left + w + 18) - 8;
    let parts: Vec<&str> = note.split(" · ").collect();
    let mut shown = note.to_string();
    for k in 0..parts.len() {
        shown = parts[k..].join(" · ");
        if area.estimate_text_size(&shown, &style)?.0 as i32 <= room {
            break;
        }
    }
    text(
        area,
        &shown,
        (left + w + 18, y),
        style,
        (HPos::Left, VPos::Center),
    )
}

/// The small grey caption line at the bottom of every figure; parts joined by
/// " · ", wrapped onto a second line when they do not fit.
pub fn caption_line<DB: DrawingBackend>(area: &Area<DB>, line: &str) -> Plot {
    let (w, h) = area.dim_in_pixel();
    let style = font(size::CAPTION).color(&MUTED);
    let fits = |s: &str| {
        area.estimate_text_size(s, &style)
            .map(|(tw, _)| tw + 24 <= w)
    };
    let parts: Vec<&str> = line.split(" · ").collect();
    let mut lines = vec![String::new()];
    for p in parts {
        let last = lines.last_mut().expect("one line");
        let joined = if last.is_empty() {
            p.to_string()
        } else {
            format!("{last} · {p}")
        };
        if last.is_empty() || fits(&joined)? {
            *last = joined;
        } else {
            lines.push(p.to_string());
        }
    }
    let step = size::CAPTION as i32 + 6;
    let y0 = h as i32 / 2 - step * (lines.len() as i32 - 1) / 2;
    for (i, l) in lines.iter().enumerate() {
        text(
            area,
            l,
            (12, y0 + step * i as i32),
            style.clone(),
            (HPos::Left, VPos::Center),
        )?;
    }
    Ok(())
}

/// A framed placeholder for a panel whose results do not exist yet.
pub fn not_yet_run<DB: DrawingBackend>(area: &Area<DB>, what: &str, hint: &str) -> Plot {
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    area.draw(&Rectangle::new(
        [(8, 8), (w - 8, h - 8)],
        ShapeStyle::from(&GRID).stroke_width(2),
    ))?;
    text(
        area,
        what,
        (w / 2, h / 2 - 16),
        font(size::NOTE).color(&MUTED),
        (HPos::Center, VPos::Center),
    )?;
    text(
        area,
        hint,
        (w / 2, h / 2 + 16),
        font(size::CAPTION).color(&MUTED),
        (HPos::Center, VPos::Center),
    )
}

/// How a legend entry is drawn.
pub enum Mark {
    Line(RGBColor),
    Dashed(RGBColor),
    /// A filled square, for skills and bands.
    Swatch(RGBColor, f64),
}

/// A one-line legend: entries side by side from `left`, centred vertically.
pub fn legend<DB: DrawingBackend>(area: &Area<DB>, left: i32, entries: &[(Mark, String)]) -> Plot {
    let (_, h) = area.dim_in_pixel();
    let y = h as i32 / 2;
    let mut x = left;
    for (mark, label) in entries {
        match mark {
            Mark::Line(c) => area.draw(&PathElement::new(
                vec![(x, y), (x + 34, y)],
                c.stroke_width(3),
            ))?,
            Mark::Dashed(c) => {
                for s in [0, 14, 28] {
                    area.draw(&PathElement::new(
                        vec![(x + s, y), (x + s + 7, y)],
                        c.stroke_width(3),
                    ))?;
                }
            }
            Mark::Swatch(c, a) => area.draw(&Rectangle::new(
                [(x + 8, y - 9), (x + 26, y + 9)],
                c.mix(*a).filled(),
            ))?,
        }
        text(
            area,
            label,
            (x + 42, y),
            font(size::LABEL),
            (HPos::Left, VPos::Center),
        )?;
        x += 42 + area.estimate_text_size(label, &font(size::LABEL))?.0 as i32 + 30;
    }
    Ok(())
}

/// The colour key of skills 1..=`skills` (numbered from 1, as on every axis):
/// numbered squares, compact enough for 12 skills.
pub fn skill_key<DB: DrawingBackend>(area: &Area<DB>, left: i32, skills: usize) -> Plot {
    let (_, h) = area.dim_in_pixel();
    let y = h as i32 / 2;
    text(
        area,
        "skills",
        (left, y),
        font(size::LABEL),
        (HPos::Left, VPos::Center),
    )?;
    let mut x = left + area.estimate_text_size("skills", &font(size::LABEL))?.0 as i32 + 14;
    for k in 0..skills {
        let c = skill_color(k);
        area.draw(&Rectangle::new([(x, y - 15), (x + 32, y + 15)], c.filled()))?;
        let ink = if luminance(c) > 0.55 { BLACK } else { WHITE };
        text(
            area,
            &format!("{}", k + 1),
            (x + 16, y),
            font(size::TICK).color(&ink),
            (HPos::Center, VPos::Center),
        )?;
        x += 36;
    }
    Ok(())
}

/// Relative luminance in [0, 1], to pick black or white text on a colour.
fn luminance(c: RGBColor) -> f64 {
    (0.2126 * c.0 as f64 + 0.7152 * c.1 as f64 + 0.0722 * c.2 as f64) / 255.0
}

/// Quantiles of one curve over runs, per x: the median and the 50 % and 90 % bands.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Band {
    pub x: Vec<f64>,
    pub q05: Vec<f64>,
    pub q25: Vec<f64>,
    pub q50: Vec<f64>,
    pub q75: Vec<f64>,
    pub q95: Vec<f64>,
}

impl Band {
    pub fn extent(&self) -> Option<(f64, f64)> {
        extent(self.q05.iter().chain(&self.q95).copied())
    }
}

/// Draws a band: the 90 % range pale, the 50 % range darker, the median as a line.
pub fn draw_band<DB: DrawingBackend>(chart: &mut Chart<DB>, band: &Band, color: RGBColor) -> Plot {
    for (lo, hi, alpha) in [(&band.q05, &band.q95, 0.15), (&band.q25, &band.q75, 0.3)] {
        let mut pts: Vec<(f64, f64)> = band.x.iter().copied().zip(hi.iter().copied()).collect();
        pts.extend(band.x.iter().copied().zip(lo.iter().copied()).rev());
        chart.draw_series(std::iter::once(Polygon::new(
            pts,
            color.mix(alpha).filled(),
        )))?;
    }
    let median: Vec<(f64, f64)> = band
        .x
        .iter()
        .copied()
        .zip(band.q50.iter().copied())
        .collect();
    polyline(chart, &median, color.stroke_width(3))
}

/// Pale rectangles behind a trajectory, one per run of equal `skill` over steps
/// (Fig. 3 A: "the colour indicates which skill is used for that segment").
pub fn segment_background<DB: DrawingBackend>(
    chart: &mut Chart<DB>,
    skill_per_step: &[usize],
    y: Range<f64>,
) -> Plot {
    let mut start = 0;
    for t in 1..=skill_per_step.len() {
        if t == skill_per_step.len() || skill_per_step[t] != skill_per_step[start] {
            let (x0, x1) = (start as f64 - 0.5, t as f64 - 0.5);
            let c = skill_color(skill_per_step[start])
                .mix(BACKGROUND_ALPHA)
                .filled();
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x0.max(0.0), y.start), (x1, y.end)],
                c,
            )))?;
            start = t;
        }
    }
    Ok(())
}

/// A wide polyline without spikes: plotters' bitmap backend joins wide segments
/// with unlimited miters, so a sharp turn (a noisy, untrained skill) shoots a
/// spike across the plot. The line is split at turns sharper than 60 degrees
/// (measured in pixels), and each piece is drawn on its own.
pub fn polyline<DB: DrawingBackend>(
    chart: &mut Chart<DB>,
    pts: &[(f64, f64)],
    style: ShapeStyle,
) -> Plot {
    let px: Vec<(f64, f64)> = pts
        .iter()
        .map(|p| chart.backend_coord(p))
        .map(|(x, y)| (x as f64, y as f64))
        .collect();
    let mut start = 0;
    let mut dir: Option<(f64, f64)> = None;
    for i in 1..pts.len() {
        let d = (px[i].0 - px[i - 1].0, px[i].1 - px[i - 1].1);
        let n = (d.0 * d.0 + d.1 * d.1).sqrt();
        if n < 0.5 {
            continue;
        }
        let d = (d.0 / n, d.1 / n);
        if let Some(prev) = dir {
            if prev.0 * d.0 + prev.1 * d.1 < 0.5 {
                chart.draw_series(std::iter::once(PathElement::new(
                    pts[start..i].to_vec(),
                    style,
                )))?;
                start = i - 1;
            }
        }
        dir = Some(d);
    }
    chart.draw_series(std::iter::once(PathElement::new(
        pts[start..].to_vec(),
        style,
    )))?;
    Ok(())
}

/// A dashed line (reconstructions).
pub fn dashed<DB: DrawingBackend>(
    chart: &mut Chart<DB>,
    pts: Vec<(f64, f64)>,
    color: RGBColor,
) -> Plot {
    chart.draw_series(DashedLineSeries::new(pts, 9, 6, color.stroke_width(2)))?;
    Ok(())
}

/// A vertical colour bar for values in `lo..hi`, ticks on its right.
pub fn colour_bar<DB: DrawingBackend>(area: &Area<DB>, lo: f64, hi: f64, label: &str) -> Plot {
    let mut c = ChartBuilder::on(area)
        .margin_top(12)
        .margin_bottom(12)
        .margin_left(2)
        .right_y_label_area_size(82)
        .build_cartesian_2d(0f64..1f64, lo..hi)?;
    c.configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .disable_x_axis()
        .y_labels(5)
        .y_desc(label)
        .label_style(font(size::TICK))
        .axis_desc_style(font(size::LABEL))
        .y_label_formatter(&|v| tick(*v))
        .draw()?;
    let n = 64;
    let step = (hi - lo) / n as f64;
    c.draw_series((0..n).map(|i| {
        let y0 = lo + i as f64 * step;
        Rectangle::new(
            [(0.0, y0), (1.0, y0 + step)],
            colormap((i as f64 + 0.5) / n as f64).filled(),
        )
    }))?;
    Ok(())
}

/// An S×S matrix heatmap, row i = previous skill at the top, column j = next skill,
/// colours on `0..vmax`; the tick labels carry the skill colours, numbered from 1.
pub fn heatmap<DB: DrawingBackend>(
    area: &Area<DB>,
    m: &[Vec<f64>],
    vmax: f64,
    title: &str,
) -> Plot {
    let s = m.len();
    let sf = s as f64;
    let mut c = ChartBuilder::on(area)
        .margin(8)
        .caption(title, font(size::TITLE))
        .x_label_area_size(64)
        .y_label_area_size(76)
        .build_cartesian_2d(0f64..sf, 0f64..sf)?;
    c.configure_mesh()
        .disable_mesh()
        .x_labels(0)
        .y_labels(0)
        .x_desc("next skill j")
        .y_desc("previous skill i")
        .axis_desc_style(font(size::LABEL))
        .draw()?;
    // Row i is drawn at y in [S-1-i, S-i), so row 0 sits at the top.
    c.draw_series(
        (0..s)
            .flat_map(|i| (0..s).map(move |j| (i, j)))
            .map(|(i, j)| {
                let y = sf - 1.0 - i as f64;
                Rectangle::new(
                    [(j as f64, y), (j as f64 + 1.0, y + 1.0)],
                    colormap(m[i][j] / vmax).filled(),
                )
            }),
    )?;
    let cell = c.backend_coord(&(1.0, 0.0)).0 - c.backend_coord(&(0.0, 0.0)).0;
    let tick = font(if cell < 26 {
        size::TICK - 5.0
    } else {
        size::TICK
    });
    let root = area.strip_coord_spec();
    let base = area.get_base_pixel();
    let local = |p: (i32, i32)| (p.0 - base.0, p.1 - base.1);
    for k in 0..s {
        let label = format!("{}", k + 1);
        let color = skill_color(k);
        let (bx, by) = local(c.backend_coord(&(k as f64 + 0.5, 0.0)));
        text(
            &root,
            &label,
            (bx, by + 8),
            tick.clone().color(&color),
            (HPos::Center, VPos::Top),
        )?;
        let (lx, ly) = local(c.backend_coord(&(0.0, sf - 0.5 - k as f64)));
        text(
            &root,
            &label,
            (lx - 8, ly),
            tick.clone().color(&color),
            (HPos::Right, VPos::Center),
        )?;
    }
    if cell >= 46 {
        for (i, row) in m.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                let (x, y) = local(c.backend_coord(&(j as f64 + 0.5, sf - 0.5 - i as f64)));
                let ink = if v / vmax > 0.6 { BLACK } else { WHITE };
                text(
                    &root,
                    &format!("{v:.2}"),
                    (x, y),
                    font(size::TICK - 4.0).color(&ink),
                    (HPos::Center, VPos::Center),
                )?;
            }
        }
    }
    Ok(())
}

/// Five-number summary and mean of a sample (Fig. 6 b's box plot).
#[derive(Clone, Debug, PartialEq)]
pub struct BoxStats {
    pub q1: f64,
    pub median: f64,
    pub q3: f64,
    /// The most extreme data within 1.5 IQR of the box.
    pub whisker_lo: f64,
    pub whisker_hi: f64,
    pub outliers: Vec<f64>,
    pub mean: f64,
}

/// Linear-interpolation quantile of sorted data (as `tables::bands`).
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    let pos = q * (sorted.len() - 1) as f64;
    let (i, f) = (pos.floor() as usize, pos - pos.floor());
    if i + 1 < sorted.len() {
        sorted[i] + f * (sorted[i + 1] - sorted[i])
    } else {
        sorted[i]
    }
}

impl BoxStats {
    /// None for an empty sample.
    pub fn of(values: &[f64]) -> Option<Self> {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let (q1, median, q3) = (quantile(&v, 0.25), quantile(&v, 0.5), quantile(&v, 0.75));
        let (lo, hi) = (q1 - 1.5 * (q3 - q1), q3 + 1.5 * (q3 - q1));
        let inside = v.iter().copied().filter(|x| (lo..=hi).contains(x));
        let (whisker_lo, whisker_hi) = extent(inside).unwrap_or((q1, q3));
        let outliers = v
            .iter()
            .copied()
            .filter(|x| !(lo..=hi).contains(x))
            .collect();
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        Some(Self {
            q1,
            median,
            q3,
            whisker_lo,
            whisker_hi,
            outliers,
            mean,
        })
    }
}

/// A box plot at `x`: box = interquartile range, whiskers, crosses for outliers,
/// and the mean as a black horizontal line (Fig. 6 b's caption).
pub fn box_plot<DB: DrawingBackend>(
    chart: &mut Chart<DB>,
    x: f64,
    half: f64,
    b: &BoxStats,
    color: RGBColor,
) -> Plot {
    let line = color.stroke_width(2);
    chart.draw_series(std::iter::once(Rectangle::new(
        [(x - half, b.q1), (x + half, b.q3)],
        line,
    )))?;
    for (from, to) in [(b.q1, b.whisker_lo), (b.q3, b.whisker_hi)] {
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x, from), (x, to)],
            line,
        )))?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x - half / 2.0, to), (x + half / 2.0, to)],
            line,
        )))?;
    }
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(x - half, b.median), (x + half, b.median)],
        color.stroke_width(3),
    )))?;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(x - half * 1.4, b.mean), (x + half * 1.4, b.mean)],
        BLACK.stroke_width(3),
    )))?;
    chart.draw_series(b.outliers.iter().map(|&o| Cross::new((x, o), 7, line)))?;
    Ok(())
}

/// Gaussian kernel density of `values` at `at`, bandwidth by Silverman's rule with
/// a floor of `min_bw` (integer data such as missed skills need one).
pub fn density(values: &[f64], at: &[f64], min_bw: f64) -> Vec<f64> {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
    let bw = (1.06 * sd * n.powf(-0.2)).max(min_bw);
    at.iter()
        .map(|&y| {
            values
                .iter()
                .map(|v| (-0.5 * ((y - v) / bw).powi(2)).exp())
                .sum::<f64>()
                / (n * bw * (2.0 * std::f64::consts::PI).sqrt())
        })
        .collect()
}

/// A violin at `x`: the density of `values` mirrored, widest at `half`, over `y`.
pub fn violin<DB: DrawingBackend>(
    chart: &mut Chart<DB>,
    x: f64,
    half: f64,
    values: &[f64],
    y: Range<f64>,
    min_bw: f64,
    color: RGBColor,
) -> Plot {
    if values.is_empty() {
        return Ok(());
    }
    // Cut the tails one unit beyond the data (as seaborn's `cut`), inside `y`.
    let (lo, hi) = extent(values.iter().copied()).unwrap_or((y.start, y.end));
    let (lo, hi) = ((lo - 1.0).max(y.start), (hi + 1.0).min(y.end));
    let grid: Vec<f64> = (0..=120)
        .map(|i| lo + (hi - lo) * i as f64 / 120.0)
        .collect();
    let d = density(values, &grid, min_bw);
    let top = d.iter().copied().fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    let mut pts: Vec<(f64, f64)> = grid
        .iter()
        .zip(&d)
        .map(|(&g, &v)| (x + half * v / top, g))
        .collect();
    pts.extend(
        grid.iter()
            .zip(&d)
            .rev()
            .map(|(&g, &v)| (x - half * v / top, g)),
    );
    chart.draw_series(std::iter::once(Polygon::new(pts, color.mix(0.25).filled())))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_stats_follow_the_linear_quantiles_and_flag_outliers() {
        let b = BoxStats::of(&[1.0, 2.0, 2.0, 3.0, 3.0, 3.0, 4.0, 20.0]).unwrap();
        assert_eq!((b.q1, b.median, b.q3), (2.0, 3.0, 3.25));
        assert_eq!(b.outliers, [20.0]);
        assert_eq!((b.whisker_lo, b.whisker_hi), (1.0, 4.0));
        assert!((b.mean - 4.75).abs() < 1e-12);
        assert!(BoxStats::of(&[]).is_none());
    }

    #[test]
    fn density_integrates_to_one_and_peaks_at_the_data() {
        let grid: Vec<f64> = (0..=2000).map(|i| -10.0 + i as f64 * 0.01).collect();
        let d = density(&[0.0, 0.0, 1.0], &grid, 0.3);
        let mass: f64 = d.iter().sum::<f64>() * 0.01;
        assert!((mass - 1.0).abs() < 1e-3, "{mass}");
        let peak = grid[d
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap()
            .0];
        assert!(peak.abs() < 0.3, "{peak}");
    }

    #[test]
    fn colormap_runs_from_dark_purple_to_yellow_and_clamps() {
        assert_eq!(colormap(0.0), RGBColor(68, 1, 84));
        assert_eq!(colormap(1.0), RGBColor(253, 231, 37));
        assert_eq!(colormap(-3.0), colormap(0.0));
        assert_eq!(colormap(f64::NAN), colormap(0.0));
    }

    #[test]
    fn skill_colours_are_distinct_and_stable() {
        let c: Vec<RGBColor> = (0..12).map(skill_color).collect();
        for i in 0..12 {
            for j in 0..i {
                assert_ne!(c[i], c[j], "skills {i} and {j}");
            }
        }
        assert_eq!(skill_color(3), skill_color(15));
    }

    #[test]
    fn ticks_drop_trailing_zeros() {
        assert_eq!(tick(0.5), "0.5");
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(-2500.0), "\u{2212}2500");
        assert_eq!(tick(12.34), "12.3");
        assert_eq!(tick(0.25), "0.25");
    }
}
