//! Time-series figures (plotters): panels of line series with axes, labels and legends, saved
//! as SVG or PNG (text in PNG from an embedded TrueType font, no system font library).
use crate::error::CliError;
use crate::output;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{BackendColor, BackendCoord, BackendTextStyle, DrawingErrorKind};
use std::path::Path;
use std::sync::Once;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    /// A solid line, 2 px.
    Solid,
    /// A wide, light solid line under the others (a reference).
    Wide,
    /// Dashes.
    Dashed,
}

/// One line.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Line style.
    pub stroke: Stroke,
    /// Colour index into the palette (`None`: by position).
    pub color: Option<usize>,
}

impl Series {
    /// A solid series coloured by position.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Series {
        Series {
            label: label.into(),
            x,
            y,
            stroke: Stroke::Solid,
            color: None,
        }
    }

    /// The same series with another stroke.
    pub fn stroke(mut self, stroke: Stroke) -> Series {
        self.stroke = stroke;
        self
    }

    /// The same series with a fixed colour.
    pub fn color(mut self, color: usize) -> Series {
        self.color = Some(color);
        self
    }
}

/// One set of axes.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// Caption above the axes.
    pub title: String,
    /// Abscissa label.
    pub x_label: String,
    /// Ordinate label.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
}

/// A figure: a title and a grid of panels.
#[derive(Clone, Debug)]
pub struct Figure {
    /// Title on top.
    pub title: String,
    /// The panels, row by row.
    pub panels: Vec<Panel>,
    /// Panels per row (0: automatic).
    pub columns: usize,
    /// Width in pixels.
    pub width: u32,
    /// Height of one row of panels in pixels.
    pub row_height: u32,
}

impl Figure {
    /// A figure with default sizes.
    pub fn new(title: impl Into<String>, panels: Vec<Panel>) -> Figure {
        Figure {
            title: title.into(),
            panels,
            columns: 0,
            width: 1200,
            row_height: 380,
        }
    }

    fn grid(&self) -> (usize, usize) {
        let n = self.panels.len().max(1);
        let cols = if self.columns > 0 {
            self.columns
        } else if n <= 3 {
            1
        } else {
            2
        };
        let cols = cols.min(n);
        (n.div_ceil(cols), cols)
    }

    fn size(&self) -> (u32, u32) {
        let (rows, _) = self.grid();
        let title = if self.title.is_empty() { 0 } else { 50 };
        (
            self.width.clamp(200, 6_000),
            (rows as u32 * self.row_height.min(6_000) + title).clamp(200, 6_000),
        )
    }
}

/// Tableau-like colours.
const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

fn color(k: usize) -> RGBColor {
    let (r, g, b) = PALETTE[k % PALETTE.len()];
    RGBColor(r, g, b)
}

const FONT: &str = "sans-serif";

fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let font = epaint_default_fonts::UBUNTU_LIGHT;
        for family in ["sans-serif", "serif", "monospace"] {
            let _ = plotters::style::register_font(family, FontStyle::Normal, font);
        }
    });
}

/// At most about `2 × buckets` points: the first, last, minimum and maximum of each bucket, so
/// that peaks survive.
fn decimate(x: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(&a, &b)| (a, b))
        .collect();
    if pts.len() <= 2 * buckets.max(1) {
        return pts;
    }
    let per = pts.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    for chunk in pts.chunks(per) {
        let (mut lo, mut hi) = (0, 0);
        for (k, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = k;
            }
            if p.1 > chunk[hi].1 {
                hi = k;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    if let (Some(&last), Some(&end)) = (out.last(), pts.last()) {
        if last != end {
            out.push(end);
        }
    }
    out
}

fn range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    if hi - lo <= 1e-12 * (lo.abs().max(hi.abs())).max(1e-300) {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - d, hi + d);
    }
    let d = (hi - lo) * pad;
    (lo - d, hi + d)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> Result<(), String> {
    let points: Vec<Vec<(f64, f64)>> = panel
        .series
        .iter()
        .map(|s| decimate(&s.x, &s.y, 4000))
        .collect();
    let (x0, x1) = range(points.iter().flatten().map(|p| p.0), 0.0);
    let (y0, y1) = range(points.iter().flatten().map(|p| p.1), 0.06);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FONT, 18))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_labels(10)
        .y_labels(7)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 16))
        .max_light_lines(1)
        .light_line_style(RGBColor(242, 242, 242))
        .bold_line_style(RGBColor(215, 215, 215))
        .y_label_formatter(&|v| tick(*v, y1 - y0))
        .x_label_formatter(&|v| tick(*v, x1 - x0))
        .draw()
        .map_err(|e| e.to_string())?;
    let mut labelled = false;
    let all_points: Vec<(f64, f64)> = points.iter().flatten().copied().collect();
    for (k, (s, pts)) in panel.series.iter().zip(points).enumerate() {
        let c = color(s.color.unwrap_or(k));
        let legend_style = match s.stroke {
            Stroke::Wide => c.mix(0.35).stroke_width(6),
            _ => c.stroke_width(2),
        };
        let anno = match s.stroke {
            Stroke::Solid => chart.draw_series(LineSeries::new(pts, c.stroke_width(2))),
            Stroke::Wide => chart.draw_series(LineSeries::new(pts, c.mix(0.35).stroke_width(6))),
            Stroke::Dashed => {
                chart.draw_series(DashedLineSeries::new(pts, 8, 5, c.stroke_width(2)))
            }
        }
        .map_err(|e| e.to_string())?;
        if !s.label.is_empty() {
            labelled = true;
            anno.label(s.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], legend_style));
        }
    }
    if labelled {
        let (w, h) = chart.plotting_area().dim_in_pixel();
        let labels: Vec<&str> = panel.series.iter().map(|s| s.label.as_str()).collect();
        let corner = emptiest_corner(&all_points, (x0, x1), (y0, y1), legend_box(&labels, (w, h)));
        chart
            .configure_series_labels()
            .position(corner)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font((FONT, 15))
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The legend's size as fractions of the plotting area (15 px text, a 22 px line sample).
fn legend_box(labels: &[&str], (w, h): (u32, u32)) -> (f64, f64) {
    let chars = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0);
    let width = 40.0 + 7.5 * chars as f64;
    let height = 12.0 + 20.0 * labels.len() as f64;
    (width / w.max(1) as f64, height / h.max(1) as f64)
}

/// The corner of the plotting area where a legend of `size` (fractions of the area) covers the
/// fewest points of the curves (ties: upper right, upper left, lower right, lower left).
fn emptiest_corner(
    points: &[(f64, f64)],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    (bw, bh): (f64, f64),
) -> SeriesLabelPosition {
    let corners = [
        (true, true, SeriesLabelPosition::UpperRight),
        (false, true, SeriesLabelPosition::UpperLeft),
        (true, false, SeriesLabelPosition::LowerRight),
        (false, false, SeriesLabelPosition::LowerLeft),
    ];
    let (sx, sy) = ((x1 - x0).max(1e-300), (y1 - y0).max(1e-300));
    let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
    for (right, upper, position) in corners {
        let covered = points
            .iter()
            .filter(|&&(x, y)| {
                let (u, v) = ((x - x0) / sx, (y - y0) / sy);
                let in_x = if right { u >= 1.0 - bw } else { u <= bw };
                let in_y = if upper { v >= 1.0 - bh } else { v <= bh };
                in_x && in_y
            })
            .count();
        if covered < best.0 {
            best = (covered, position);
        }
    }
    best.1
}

/// A tick label: short, no `-0`, round-off next to zero shown as 0.
fn tick(v: f64, span: f64) -> String {
    let v = if v.abs() < 1e-9 * span.abs() {
        0.0
    } else {
        v + 0.0
    };
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".into()
        } else {
            s.to_string()
        }
    }
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &Figure) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let body = if fig.title.is_empty() {
        root.clone()
    } else {
        root.titled(&fig.title, (FONT, 24))
            .map_err(|e| e.to_string())?
    };
    let (rows, cols) = fig.grid();
    let areas = body.split_evenly((rows, cols));
    for (panel, area) in fig.panels.iter().zip(areas.iter()) {
        draw_panel(area, panel)?;
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// The figure as SVG text.
pub fn to_svg(fig: &Figure) -> Result<String, String> {
    register_fonts();
    let mut text = String::new();
    {
        let backend = SVGBackend::with_string(&mut text, fig.size());
        draw(backend.into_drawing_area(), fig)?;
    }
    Ok(text)
}

/// A bitmap backend that places glyphs by their bearings.
///
/// plotters 0.3.7 draws each glyph of an `ab_glyph` font at the pen position without the
/// glyph's left side bearing, so letters drift apart or together ("tim e (s)"). This wrapper
/// draws text itself, with each glyph's outline at its true position; everything else goes to
/// the wrapped backend unchanged.
struct Glyphs<B> {
    inner: B,
    font: ab_glyph::FontRef<'static>,
}

impl<B: DrawingBackend> Glyphs<B> {
    fn new(inner: B) -> Result<Glyphs<B>, String> {
        let font = ab_glyph::FontRef::try_from_slice(epaint_default_fonts::UBUNTU_LIGHT)
            .map_err(|e| format!("the embedded font: {e}"))?;
        Ok(Glyphs { inner, font })
    }
}

/// Calls `pixel(x, y, coverage)` for the glyphs of `text` at `size` px, the pen starting at
/// (0, 0) and the baseline at `size / 2` (plotters' layout box); each glyph's outline where
/// its bearing puts it.
fn glyphs(
    font: &ab_glyph::FontRef<'_>,
    text: &str,
    size: f32,
    mut pixel: impl FnMut(i32, i32, f32),
) {
    use ab_glyph::{Font, ScaleFont};
    let scaled = font.as_scaled(size);
    let mut pen = 0.0f32;
    let mut prev = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = prev {
            pen += scaled.kern(p, id);
        }
        prev = Some(id);
        let glyph = id.with_scale_and_position(size, ab_glyph::point(pen, size / 2.0));
        if let Some(outline) = font.outline_glyph(glyph) {
            let b = outline.px_bounds();
            outline.draw(|x, y, c| pixel(b.min.x as i32 + x as i32, b.min.y as i32 + y as i32, c));
        }
        pen += scaled.h_advance(id);
    }
}

impl<B: DrawingBackend> DrawingBackend for Glyphs<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }
    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.present()
    }
    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }
    fn draw_line<S: plotters_backend::BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }
    fn draw_rect<S: plotters_backend::BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: plotters_backend::BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_path(path, style)
    }
    fn draw_circle<S: plotters_backend::BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: plotters_backend::BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }
    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    /// As plotters' default (the same layout box, anchors and rotation), with the glyphs
    /// placed by [`glyphs`].
    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let ((min_x, min_y), (max_x, max_y)) = style
            .layout_box(text)
            .map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
        let (width, height) = (max_x - min_x, max_y - min_y);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Right => -width,
            HPos::Center => -width / 2,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        let transform = style.transform();
        let (w, h) = self.inner.get_size();
        let mut pixels = Vec::new();
        glyphs(&self.font, text, style.size() as f32, |x, y, c| {
            pixels.push((x, y, c))
        });
        for (x, y, c) in pixels {
            let (x, y) = transform.transform(x + dx - min_x, y + dy - min_y);
            let (x, y) = (pos.0 + x, pos.1 + y);
            if x >= 0 && x < w as i32 && y >= 0 && y < h as i32 {
                self.inner.draw_pixel((x, y), color.mix(c as f64))?;
            }
        }
        Ok(())
    }
}

/// The figure as PNG bytes.
pub fn to_png(fig: &Figure) -> Result<Vec<u8>, String> {
    register_fonts();
    let (w, h) = fig.size();
    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    {
        let backend = Glyphs::new(BitMapBackend::with_buffer(&mut rgb, (w, h)))?;
        draw(backend.into_drawing_area(), fig)?;
    }
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, w, h);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(&rgb).map_err(|e| e.to_string())?;
        writer.finish().map_err(|e| e.to_string())?;
    }
    Ok(bytes)
}

/// The formats a figure can be saved in, by file extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.svg`
    Svg,
    /// `.png`
    Png,
}

/// The format of a figure path, from its extension.
pub fn format_of(path: &Path) -> Result<Format, CliError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .as_deref()
    {
        Some("svg") => Ok(Format::Svg),
        Some("png") => Ok(Format::Png),
        _ => Err(CliError::new(format!(
            "{}: unknown figure format (use a .svg or .png file name)",
            path.display()
        ))),
    }
}

/// Saves the figure as SVG or PNG (by the extension), atomically.
pub fn save(fig: &Figure, path: &Path) -> Result<(), CliError> {
    let name = path.display().to_string();
    let bytes = match format_of(path)? {
        Format::Svg => to_svg(fig).map(String::into_bytes),
        Format::Png => to_png(fig),
    }
    .map_err(|e| CliError::new(format!("{name}: cannot draw the figure: {e}")))?;
    output::write_file(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    fn ink_columns(text: &str, size: f32) -> BTreeSet<i32> {
        let font = ab_glyph::FontRef::try_from_slice(epaint_default_fonts::UBUNTU_LIGHT).unwrap();
        let mut columns = BTreeSet::new();
        glyphs(&font, text, size, |x, _, c| {
            if c > 0.5 {
                columns.insert(x);
            }
        });
        columns
    }

    #[test]
    fn a_glyph_starts_at_the_pen_plus_its_bearing() {
        // "tim e (s)": plotters drew each glyph at the pen without its left bearing. Here the
        // "e" after an "m" starts where the "e" alone starts, moved by the advance of the "m".
        use ab_glyph::{Font, ScaleFont};
        let size = 100.0;
        let font = ab_glyph::FontRef::try_from_slice(epaint_default_fonts::UBUNTU_LIGHT).unwrap();
        let scaled = font.as_scaled(size);
        let (m, e) = (scaled.glyph_id('m'), scaled.glyph_id('e'));
        let advance = scaled.h_advance(m) + scaled.kern(m, e);
        let e_alone = *ink_columns("e", size).first().unwrap();
        assert!(
            e_alone >= 2,
            "the e has a left bearing at 100 px: {e_alone}"
        );
        let m_alone = ink_columns("m", size);
        let me = ink_columns("me", size);
        let e_after_m = *me.difference(&m_alone).next().unwrap();
        let expected = (advance + e_alone as f32).round() as i32;
        assert!(
            (e_after_m - expected).abs() <= 1,
            "{e_after_m} vs {expected}"
        );
    }

    #[test]
    fn the_legend_goes_to_the_corner_with_the_fewest_points() {
        // A curve that fills the upper half and the lower right: the lower left is empty.
        let mut points: Vec<(f64, f64)> = (0..100).map(|k| (k as f64 / 99.0, 0.9)).collect();
        points.extend((50..100).map(|k| (k as f64 / 99.0, 0.1)));
        let corner = emptiest_corner(&points, (0.0, 1.0), (0.0, 1.0), (0.3, 0.3));
        assert_eq!(corner, SeriesLabelPosition::LowerLeft);
        // Nothing anywhere: the upper right, as before.
        let corner = emptiest_corner(&[], (0.0, 1.0), (0.0, 1.0), (0.3, 0.3));
        assert_eq!(corner, SeriesLabelPosition::UpperRight);
        let (w, h) = legend_box(&["abc", "abcdef"], (400, 300));
        assert!((w - (40.0 + 45.0) / 400.0).abs() < 1e-12 && (h - 52.0 / 300.0).abs() < 1e-12);
    }
}
