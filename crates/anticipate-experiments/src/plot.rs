//! Line charts as PNG and SVG, with an embedded font (no system fonts needed).

use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    /// A continuous line.
    Solid,
    /// Dashes.
    Dashed,
    /// Small dots along the path.
    Dotted,
    /// One marker per point, unconnected.
    Points,
    /// A larger, opaque marker per point (events on a line: confirmations).
    Markers,
}

/// One named series of a chart.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend entry; an empty name has none (one of several series drawn alike).
    pub name: String,
    /// The points, in drawing order.
    pub points: Vec<(f64, f64)>,
    /// How it is drawn.
    pub stroke: Stroke,
    /// Its colour.
    pub color: RGBColor,
}

/// A reference line across the whole chart, with a label at its end.
#[derive(Clone, Debug)]
pub struct Mark {
    /// Where: a y value for a horizontal mark, an x value for a vertical one.
    pub at: f64,
    /// The label.
    pub label: String,
    /// Horizontal (y = at) or vertical (x = at).
    pub horizontal: bool,
}

/// A chart: title, axis labels, ranges, series and reference marks.
#[derive(Clone, Debug)]
pub struct Chart {
    /// Title, above the chart.
    pub title: String,
    /// Label of the x axis.
    pub x_label: String,
    /// Label of the y axis.
    pub y_label: String,
    /// x range.
    pub x_range: (f64, f64),
    /// y range.
    pub y_range: (f64, f64),
    /// The series, drawn in order, listed in the legend.
    pub series: Vec<Series>,
    /// Reference lines (box positions).
    pub marks: Vec<Mark>,
}

/// Grey. The colours are matplotlib's "tab10" palette, readable in print.
pub const GREY: RGBColor = RGBColor(120, 120, 120);
/// Blue.
pub const BLUE: RGBColor = RGBColor(31, 119, 180);
/// Red.
pub const RED: RGBColor = RGBColor(214, 39, 40);
/// Green.
pub const GREEN: RGBColor = RGBColor(44, 160, 44);
/// Orange.
pub const ORANGE: RGBColor = RGBColor(255, 127, 14);

/// `color` blended halfway to white: the same method, drawn as less important.
pub fn faded(color: RGBColor) -> RGBColor {
    let mix = |c: u8| ((u16::from(c) + 255) / 2) as u8;
    RGBColor(mix(color.0), mix(color.1), mix(color.2))
}

/// Enough points for a smooth line at this width; more only make the SVG heavy.
pub const MAX_POINTS: usize = 6000;

/// Of a series of `len` points, every `stride(len)`-th is drawn (from the first): at most
/// [`MAX_POINTS`]. A long run keeps only those points, so its figures are the same as if
/// it had kept them all.
pub fn stride(len: usize) -> usize {
    len.div_ceil(MAX_POINTS).max(1)
}

pub(crate) fn register_font() {
    static DONE: OnceLock<()> = OnceLock::new();
    DONE.get_or_init(|| {
        // The bytes are a valid TrueType font shipped by the `dejavu` crate.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

/// A figure that draws itself on any plotters backend, so that one function saves every
/// figure as PNG and SVG.
pub(crate) trait Figure {
    /// Its size in pixels.
    const SIZE: (u32, u32);

    /// Draws it; the error is the plotting library's message.
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static;
}

/// Writes `<dir>/<stem>.png` and `<dir>/<stem>.svg`, each under its name only once whole
/// (drawn at a temporary beside it, [`crate::table::Staged::create`]), both named together.
pub(crate) fn save_figure<T: Figure>(figure: &T, dir: &Path, stem: &str) -> Result<()> {
    let mut staged = crate::table::Staged::default();
    stage_figure(figure, dir, stem, &mut staged)?;
    staged.commit()
}

/// [`save_figure`], leaving the naming to `staged`.
pub(crate) fn stage_figure<T: Figure>(
    figure: &T,
    dir: &Path,
    stem: &str,
    staged: &mut crate::table::Staged,
) -> Result<()> {
    register_font();
    for (svg, ext) in [(false, "png"), (true, "svg")] {
        let (path, _, file) =
            staged.create(&dir.join(format!("{stem}.{ext}")), &format!(".{ext}"))?;
        // Drawn in memory, then written through the file `create` made (O_EXCL), never
        // reopened by its name: a link swapped in under the name had been written through
        // (a cold test), and the encoders dropped the error of their last write.
        let written = if svg {
            let mut text = String::new();
            let drawn = draw(figure, SVGBackend::with_string(&mut text, T::SIZE));
            drawn.and_then(|()| {
                write_through(file, svg, |w| std::io::Write::write_all(w, text.as_bytes()))
            })
        } else {
            let (width, height) = T::SIZE;
            let mut pixels = vec![0u8; width as usize * height as usize * 3];
            let drawn = draw(figure, BitMapBackend::with_buffer(&mut pixels, T::SIZE));
            drawn.and_then(|()| {
                write_through(file, svg, |w| {
                    let png = image::ImageOutputFormat::Png;
                    image::write_buffer_with_format(
                        w,
                        &pixels,
                        width,
                        height,
                        image::ColorType::Rgb8,
                        png,
                    )
                    .map_err(std::io::Error::other)
                })
            })
        };
        if let Err(message) = written {
            return Err(Error::Plot { path, message });
        }
    }
    Ok(())
}

/// Renders `figure` on `backend` and presents it (into its buffer or string).
fn draw<T: Figure, DB: DrawingBackend>(figure: &T, backend: DB) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let root = backend.into_drawing_area();
    figure
        .render(&root)
        .and_then(|()| root.present().map_err(|e| e.to_string()))
}

/// Writes a staged temporary through `file`, the descriptor its creation opened, buffered,
/// checks it ends whole ([`whole`]) and puts it on the disk, all through that descriptor:
/// every error said, and no name looked up again.
fn write_through(
    file: std::fs::File,
    svg: bool,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<(), String> {
    use std::io::Write as _;
    let mut w = std::io::BufWriter::new(file);
    write(&mut w)
        .and_then(|()| w.flush())
        .map_err(|e| e.to_string())?;
    let mut file = w.into_inner().map_err(|e| e.to_string())?;
    whole(&mut file, svg)?;
    file.sync_all().map_err(|e| e.to_string())
}

/// Whether a figure's file ends as a whole one does: a PNG with its `IEND` chunk, an SVG
/// with `</svg>`. The writers drop the error of their last write (a cold test: a disk
/// full at the PNG's last 16 bytes left a file without `IEND`, and the run said nothing).
fn whole(f: &mut std::fs::File, svg: bool) -> Result<(), String> {
    use std::io::{Read, Seek, SeekFrom};
    let mut tail = [0u8; 12];
    let ends = f.seek(SeekFrom::End(-12)).is_ok() && f.read_exact(&mut tail).is_ok();
    // The IEND chunk: length 0, "IEND", and its CRC (the PNG specification, §11.2.5).
    const IEND: [u8; 12] = [0, 0, 0, 0, b'I', b'E', b'N', b'D', 0xAE, 0x42, 0x60, 0x82];
    let whole = ends
        && if svg {
            String::from_utf8_lossy(&tail)
                .trim_end()
                .ends_with("</svg>")
        } else {
            tail == IEND
        };
    if whole {
        Ok(())
    } else {
        Err("the file was not written whole (a full disk?)".into())
    }
}

/// A tick label: integers without a decimal point (ab_glyph draws '.' at mid-height), at
/// most three decimals, and a power of ten beyond a million (long labels ran over the axis
/// title). A value within rounding of an integer (−0.9999…) reads as that integer: "−1",
/// not "−1.", and never "−0".
fn tick(v: f64) -> String {
    if v.abs() >= 1e6 && v.is_finite() {
        return format!("{v:.1e}");
    }
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

impl Chart {
    /// Writes `<dir>/<stem>.png` and `<dir>/<stem>.svg`.
    pub fn save(&self, dir: &Path, stem: &str) -> Result<()> {
        save_figure(self, dir, stem)
    }

    /// [`Chart::save`], named with the rest of `staged`.
    pub(crate) fn stage(
        &self,
        dir: &Path,
        stem: &str,
        staged: &mut crate::table::Staged,
    ) -> Result<()> {
        stage_figure(self, dir, stem, staged)
    }

    /// Draws the chart; the error is the plotting library's message.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (x0, x1) = self.x_range;
        let (y0, y1) = self.y_range;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 24))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 18))
            .light_line_style(RGBColor(235, 235, 235))
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .draw()
            .map_err(|e| e.to_string())?;
        for mark in &self.marks {
            let style = ShapeStyle::from(&BLACK.mix(0.35)).stroke_width(1);
            let line = if mark.horizontal {
                vec![(x0, mark.at), (x1, mark.at)]
            } else {
                vec![(mark.at, y0), (mark.at, y1)]
            };
            chart
                .draw_series(DashedLineSeries::new(line, 6, 6, style))
                .map_err(|e| e.to_string())?;
            // Text hangs below its anchor: lift it so it sits above the line.
            let pos = if mark.horizontal {
                (x0 + 0.005 * (x1 - x0), mark.at + 0.045 * (y1 - y0))
            } else {
                (mark.at, y1)
            };
            chart
                .draw_series(std::iter::once(Text::new(
                    mark.label.clone(),
                    pos,
                    ("sans-serif", 14).into_font().color(&BLACK.mix(0.7)),
                )))
                .map_err(|e| e.to_string())?;
        }
        // A 2-px line is three 1-px lines one pixel apart: plotters' bitmap backend draws
        // steep segments of lines wider than 1 px outside the chart (plotters issue #549).
        let (w, h) = chart.plotting_area().dim_in_pixel();
        let (px, py) = (
            (x1 - x0) / f64::from(w.max(1)),
            (y1 - y0) / f64::from(h.max(1)),
        );
        let shifts = [(0.0, 0.0), (px, 0.0), (0.0, py)];
        for s in &self.series {
            let step = stride(s.points.len());
            let pts: Vec<(f64, f64)> = s.points.iter().step_by(step).cloned().collect();
            let color = s.color;
            let style = ShapeStyle::from(&color).stroke_width(1);
            let shifted = |(dx, dy): (f64, f64)| {
                pts.iter()
                    .map(move |&(x, y)| (x + dx, y + dy))
                    .collect::<Vec<_>>()
            };
            // A line of one point draws nothing (a cold test: `compare --budget 100` gave
            // empty plots): it is marked.
            if s.points.len() == 1
                && matches!(s.stroke, Stroke::Solid | Stroke::Dashed | Stroke::Dotted)
            {
                chart
                    .draw_series(std::iter::once(Circle::new(
                        s.points[0],
                        4,
                        ShapeStyle::from(&color).filled(),
                    )))
                    .map_err(|e| e.to_string())?;
            }
            let anno = match s.stroke {
                Stroke::Solid => {
                    for &d in &shifts[1..] {
                        chart
                            .draw_series(LineSeries::new(shifted(d), style))
                            .map_err(|e| e.to_string())?;
                    }
                    chart.draw_series(LineSeries::new(pts, style))
                }
                Stroke::Dashed => {
                    for &d in &shifts[1..] {
                        chart
                            .draw_series(DashedLineSeries::new(shifted(d), 10, 6, style))
                            .map_err(|e| e.to_string())?;
                    }
                    chart.draw_series(DashedLineSeries::new(pts, 10, 6, style))
                }
                Stroke::Dotted => chart.draw_series(DottedLineSeries::new(pts, 0, 4, move |c| {
                    Circle::new(c, 1, ShapeStyle::from(&color.mix(0.7)).filled())
                })),
                Stroke::Points => chart.draw_series(
                    pts.into_iter()
                        .map(|p| Circle::new(p, 2, ShapeStyle::from(&color.mix(0.5)).filled())),
                ),
                Stroke::Markers => chart.draw_series(
                    pts.into_iter()
                        .map(|p| Circle::new(p, 4, ShapeStyle::from(&color).filled())),
                ),
            }
            .map_err(|e| e.to_string())?;
            if s.name.is_empty() {
                continue;
            }
            // Legend samples are short horizontal strokes, which the bug does not touch.
            let legend_style = ShapeStyle::from(&color).stroke_width(2);
            let stroke = s.stroke;
            anno.label(&s.name).legend(move |(x, y)| match stroke {
                Stroke::Points => {
                    PathElement::new(vec![(x + 8, y), (x + 10, y)], legend_style.stroke_width(5))
                }
                Stroke::Markers => {
                    PathElement::new(vec![(x + 7, y), (x + 11, y)], legend_style.stroke_width(8))
                }
                Stroke::Dotted | Stroke::Dashed => {
                    PathElement::new(vec![(x, y), (x + 8, y)], legend_style)
                }
                Stroke::Solid => PathElement::new(vec![(x, y), (x + 20, y)], legend_style),
            });
        }
        let corner = self.legend_corner((x0, x1), (y0, y1), (w, h));
        chart
            .configure_series_labels()
            .position(corner)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .label_font(("sans-serif", 15))
            .draw()
            .map_err(|e| e.to_string())?;
        Ok(())
    }
}

impl Chart {
    /// The corner (or the middle of a side) where the legend covers the fewest of the
    /// series' points: the upper right unless another covers fewer (a cold test: the
    /// legend hid the mountain car's lines where they meet, top right). The box is
    /// estimated from the labels' lengths at the legend's 15-px font; `(w, h)` is the
    /// plotting area in pixels.
    fn legend_corner(
        &self,
        (x0, x1): (f64, f64),
        (y0, y1): (f64, f64),
        (w, h): (u32, u32),
    ) -> SeriesLabelPosition {
        let named: Vec<&Series> = self.series.iter().filter(|s| !s.name.is_empty()).collect();
        let longest = named
            .iter()
            .map(|s| s.name.chars().count())
            .max()
            .unwrap_or(0);
        let box_w = (longest as f64 * 8.0 + 60.0) / f64::from(w.max(1));
        let box_h = (named.len() as f64 * 20.0 + 20.0) / f64::from(h.max(1));
        // `upper`: Some(true) top, Some(false) bottom, None the middle.
        let inside = |right: bool, upper: Option<bool>, (x, y): (f64, f64)| {
            let fx = (x - x0) / (x1 - x0);
            let fy = (y - y0) / (y1 - y0);
            let in_x = if right {
                fx >= 1.0 - box_w
            } else {
                fx <= box_w
            };
            let in_y = match upper {
                Some(true) => fy >= 1.0 - box_h,
                Some(false) => fy <= box_h,
                None => (fy - 0.5).abs() <= 0.5 * box_h,
            };
            in_x && in_y && (0.0..=1.0).contains(&fx) && (0.0..=1.0).contains(&fy)
        };
        let covered = |right: bool, upper: Option<bool>| -> usize {
            let points = self
                .series
                .iter()
                .flat_map(|s| s.points.iter())
                .filter(|&&p| inside(right, upper, p))
                .count();
            // A mark's label (at the left of a horizontal mark, the top of a vertical one)
            // must stay readable: it counts as many points as there are.
            let labels = self
                .marks
                .iter()
                .map(|m| if m.horizontal { (x0, m.at) } else { (m.at, y1) })
                .filter(|&p| inside(right, upper, p))
                .count();
            points
                + labels
                    * self
                        .series
                        .iter()
                        .map(|s| s.points.len())
                        .sum::<usize>()
                        .max(1)
        };
        let corners = [
            (SeriesLabelPosition::UpperRight, covered(true, Some(true))),
            (SeriesLabelPosition::UpperLeft, covered(false, Some(true))),
            (SeriesLabelPosition::LowerRight, covered(true, Some(false))),
            (SeriesLabelPosition::LowerLeft, covered(false, Some(false))),
            (SeriesLabelPosition::MiddleRight, covered(true, None)),
            (SeriesLabelPosition::MiddleLeft, covered(false, None)),
        ];
        // The first of the fewest: the upper right on a tie.
        let fewest = corners.iter().map(|c| c.1).min().unwrap_or(0);
        corners
            .into_iter()
            .find(|c| c.1 == fewest)
            .map_or(SeriesLabelPosition::UpperRight, |c| c.0)
    }
}

/// The shape of a [`Map`]'s markers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// A filled circle with a dark outline.
    Dot,
    /// A filled square with a dark outline.
    Square,
    /// A thick ×.
    Cross,
}

/// A disc of a [`Map`], in data units (a bump: its centre and width).
#[derive(Clone, Debug)]
pub struct Disc {
    /// Centre.
    pub center: (f64, f64),
    /// Radius, in data units.
    pub radius: f64,
    /// Its colour (a light fill, a dashed outline).
    pub color: RGBColor,
}

/// One named set of markers of a [`Map`].
#[derive(Clone, Debug)]
pub struct Markers {
    /// Legend entry.
    pub name: String,
    /// Where.
    pub points: Vec<(f64, f64)>,
    /// The marker.
    pub shape: Shape,
    /// Its colour.
    pub color: RGBColor,
}

/// A named set of discs, for the legend.
#[derive(Clone, Debug)]
pub struct Discs {
    /// Legend entry.
    pub name: String,
    /// The discs.
    pub discs: Vec<Disc>,
}

/// A map of a square arena with an equal aspect ratio: a path, discs, markers; the
/// legend beside it, off the data.
#[derive(Clone, Debug)]
pub struct Map {
    /// Title, above the map.
    pub title: String,
    /// Label of the x axis.
    pub x_label: String,
    /// Label of the y axis.
    pub y_label: String,
    /// The arena is [0, size]².
    pub size: f64,
    /// The path, drawn light; its legend entry.
    pub path: (String, Vec<(f64, f64)>),
    /// Discs, drawn under the markers.
    pub discs: Vec<Discs>,
    /// Markers, drawn in order.
    pub markers: Vec<Markers>,
}

const PATH_COLOR: RGBColor = RGBColor(200, 200, 200);
const OUTLINE: RGBColor = RGBColor(40, 40, 40);

/// Draws the markers of one set, in data coordinates, on `chart`.
fn draw_markers<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    m: &Markers,
    size: f64,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let fill = ShapeStyle::from(&m.color).filled();
    let edge = ShapeStyle::from(&OUTLINE).stroke_width(1);
    let thick = ShapeStyle::from(&m.color).stroke_width(3);
    for &p in &m.points {
        if !p.0.is_finite() || !p.1.is_finite() {
            continue;
        }
        // Off the map: drawn at the nearest point of its edge (as plotters would anyway),
        // and its coordinates are given in the legend (`off_map`).
        let p = (p.0.clamp(0.0, size), p.1.clamp(0.0, size));
        let at = EmptyElement::at(p);
        match m.shape {
            Shape::Dot => chart.draw_series(std::iter::once(
                at + Circle::new((0, 0), 6, fill) + Circle::new((0, 0), 6, edge),
            )),
            Shape::Square => chart.draw_series(std::iter::once(
                at + Rectangle::new([(-6, -6), (6, 6)], fill)
                    + Rectangle::new([(-6, -6), (6, 6)], edge),
            )),
            Shape::Cross => chart.draw_series(std::iter::once(
                at + PathElement::new(vec![(-7, -7), (7, 7)], thick)
                    + PathElement::new(vec![(-7, 7), (7, -7)], thick),
            )),
        }
        .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The legend's note on `points` outside [0, size]²: drawn at the edge, at these places.
fn off_map(points: &[(f64, f64)], size: f64) -> Option<String> {
    let inside = |v: f64| (0.0..=size).contains(&v);
    let short = |v: f64| {
        if v.abs() >= 1e4 {
            format!("{v:.2e}")
        } else {
            tick(v)
        }
    };
    let off: Vec<String> = points
        .iter()
        .filter(|p| !(inside(p.0) && inside(p.1)))
        .take(2)
        .map(|p| format!("({}, {})", short(p.0), short(p.1)))
        .collect();
    if off.is_empty() {
        return None;
    }
    let more = points
        .iter()
        .filter(|p| !(inside(p.0) && inside(p.1)))
        .count()
        - off.len();
    let tail = if more > 0 {
        format!(" and {more} more")
    } else {
        String::new()
    };
    Some(format!(
        "off the map, drawn at its edge: {}{tail}",
        off.join(", ")
    ))
}

impl Map {
    /// Writes `<dir>/<stem>.png` and `<dir>/<stem>.svg`.
    pub fn save(&self, dir: &Path, stem: &str) -> Result<()> {
        save_figure(self, dir, stem)
    }

    /// [`Map::save`], named with the rest of `staged`.
    pub(crate) fn stage(
        &self,
        dir: &Path,
        stem: &str,
        staged: &mut crate::table::Staged,
    ) -> Result<()> {
        stage_figure(self, dir, stem, staged)
    }

    /// Draws the map; returns the plotting area's size in pixels (square: equal aspect).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(u32, u32), String>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let root = root
            .titled(&self.title, ("sans-serif", 24))
            .map_err(|e| e.to_string())?;
        let (_, h) = root.dim_in_pixel();
        // Margins 15, y labels 70, x labels 50: the plotting area is square when the map's
        // area is 20 px wider than it is high.
        let (area, side) = root.split_horizontally(h + 20);
        let s = self.size;
        let mut chart = ChartBuilder::on(&area)
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..s, 0.0..s)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 18))
            .light_line_style(RGBColor(240, 240, 240))
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .draw()
            .map_err(|e| e.to_string())?;
        let path: Vec<(f64, f64)> = self
            .path
            .1
            .iter()
            .step_by(stride(self.path.1.len()))
            .cloned()
            .collect();
        chart
            .draw_series(LineSeries::new(
                path,
                ShapeStyle::from(&PATH_COLOR).stroke_width(1),
            ))
            .map_err(|e| e.to_string())?;
        for set in &self.discs {
            for d in &set.discs {
                let ring: Vec<(f64, f64)> = (0..=72)
                    .map(|i| {
                        let a = std::f64::consts::TAU * f64::from(i) / 72.0;
                        (
                            d.center.0 + d.radius * a.cos(),
                            d.center.1 + d.radius * a.sin(),
                        )
                    })
                    .collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        ring.clone(),
                        ShapeStyle::from(&d.color.mix(0.2)).filled(),
                    )))
                    .map_err(|e| e.to_string())?;
                chart
                    .draw_series(DashedLineSeries::new(
                        ring,
                        6,
                        4,
                        ShapeStyle::from(&d.color).stroke_width(1),
                    ))
                    .map_err(|e| e.to_string())?;
            }
        }
        for m in &self.markers {
            draw_markers(&mut chart, m, s)?;
        }
        let plotted = chart.plotting_area().dim_in_pixel();
        // The legend, beside the map.
        let font = ("sans-serif", 16).into_font().color(&BLACK);
        let mut y = 60;
        let row = |y: i32| (20, y);
        side.draw(&PathElement::new(
            vec![(10, y), (34, y)],
            ShapeStyle::from(&PATH_COLOR).stroke_width(3),
        ))
        .map_err(|e| e.to_string())?;
        side.draw(&Text::new(self.path.0.clone(), (44, y - 8), font.clone()))
            .map_err(|e| e.to_string())?;
        for set in &self.discs {
            y += 34;
            if let Some(d) = set.discs.first() {
                side.draw(&Circle::new(
                    (22, y),
                    11,
                    ShapeStyle::from(&d.color.mix(0.2)).filled(),
                ))
                .map_err(|e| e.to_string())?;
                side.draw(&Circle::new(
                    (22, y),
                    11,
                    ShapeStyle::from(&d.color).stroke_width(1),
                ))
                .map_err(|e| e.to_string())?;
            }
            side.draw(&Text::new(set.name.clone(), (44, y - 8), font.clone()))
                .map_err(|e| e.to_string())?;
        }
        for m in &self.markers {
            y += 34;
            let (x0, y0) = row(y);
            let fill = ShapeStyle::from(&m.color).filled();
            let edge = ShapeStyle::from(&OUTLINE).stroke_width(1);
            let thick = ShapeStyle::from(&m.color).stroke_width(3);
            let at = EmptyElement::at((x0 + 2, y0));
            let r = match m.shape {
                Shape::Dot => {
                    side.draw(&(at + Circle::new((0, 0), 6, fill) + Circle::new((0, 0), 6, edge)))
                }
                Shape::Square => side.draw(
                    &(at + Rectangle::new([(-6, -6), (6, 6)], fill)
                        + Rectangle::new([(-6, -6), (6, 6)], edge)),
                ),
                Shape::Cross => side.draw(
                    &(at + PathElement::new(vec![(-7, -7), (7, 7)], thick)
                        + PathElement::new(vec![(-7, 7), (7, -7)], thick)),
                ),
            };
            r.map_err(|e| e.to_string())?;
            side.draw(&Text::new(m.name.clone(), (44, y - 8), font.clone()))
                .map_err(|e| e.to_string())?;
            // A reader would take a marker at the edge for a point there (a cold test:
            // extremes at ±1.9e6 looked like corners).
            if let Some(note) = off_map(&m.points, self.size) {
                y += 20;
                let small = ("sans-serif", 13).into_font().color(&m.color);
                side.draw(&Text::new(note, (44, y - 8), small))
                    .map_err(|e| e.to_string())?;
            }
        }
        Ok(plotted)
    }
}

impl Figure for Chart {
    const SIZE: (u32, u32) = (1200, 600);

    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        self.draw(root)
    }
}

impl Figure for Map {
    const SIZE: (u32, u32) = (1200, 800);

    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        self.draw(root).map(|_| ())
    }
}

#[cfg(test)]
mod tests {
    /// A figure's file counts as written only with its end: a PNG's IEND chunk, an SVG's
    /// `</svg>` (a cold test's full disk cut the PNG's last 16 bytes).
    #[test]
    fn a_figure_is_whole_only_with_its_end() {
        let dir = tempfile::tempdir().unwrap();
        let file = |name: &str, bytes: &[u8]| {
            let p = dir.path().join(name);
            std::fs::write(&p, bytes).unwrap();
            p
        };
        let open = |p: std::path::PathBuf| std::fs::File::open(p).unwrap();
        let mut png = b"\x89PNG\r\n\x1a\n and the image".to_vec();
        png.extend([0, 0, 0, 0, b'I', b'E', b'N', b'D', 0xAE, 0x42, 0x60, 0x82]);
        assert!(super::whole(&mut open(file("a.png", &png)), false).is_ok());
        let cut = &png[..png.len() - 4];
        let e = super::whole(&mut open(file("b.png", cut)), false).unwrap_err();
        assert!(e.contains("not written whole"), "{e}");
        assert!(super::whole(&mut open(file("c.png", b"IEND")), false).is_err());
        assert!(super::whole(&mut open(file("a.svg", b"<svg>\n<text/>\n</svg>\n")), true).is_ok());
        assert!(super::whole(&mut open(file("b.svg", b"<svg>\n<text/>\n</sv")), true).is_err());
    }

    /// A cold test: ticks read "-0." and "1." on a foraging chart, and "600000000" ran over
    /// the axis title.
    #[test]
    fn ticks_read_as_numbers() {
        for (v, text) in [
            (1.0, "1"),
            (-0.9999999, "-1"),
            (-0.0001, "0"),
            (0.25, "0.25"),
            (-0.05, "-0.05"),
            (250.0, "250"),
            (20000.0, "20000"),
            (6e8, "6.0e8"),
            (-2.5e7, "-2.5e7"),
        ] {
            assert_eq!(super::tick(v), text, "{v}");
        }
    }

    use super::*;

    /// The map's plotting area is square, so a circle of the arena is drawn round.
    #[test]
    fn the_map_has_an_equal_aspect_ratio() {
        register_font();
        let map = Map {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            size: 500.0,
            path: ("path".into(), vec![(0.0, 0.0), (500.0, 500.0)]),
            discs: Vec::new(),
            markers: Vec::new(),
        };
        let mut buffer = vec![0u8; 1200 * 800 * 3];
        let root = BitMapBackend::with_buffer(&mut buffer, (1200, 800)).into_drawing_area();
        let (w, h) = map.draw(&root).unwrap();
        assert!(w.abs_diff(h) <= 1, "{w} × {h}");
    }

    /// A cold test: the legend, always at the upper right, hid the lines where they met.
    #[test]
    fn the_legend_goes_where_it_covers_the_least() {
        let line = |points: Vec<(f64, f64)>| Series {
            name: "a line".into(),
            points,
            stroke: Stroke::Solid,
            color: BLUE,
        };
        let chart = |points: Vec<(f64, f64)>, marks: Vec<Mark>| Chart {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            x_range: (0.0, 100.0),
            y_range: (0.0, 100.0),
            series: vec![line(points)],
            marks,
        };
        let corner = |c: &Chart| c.legend_corner((0.0, 100.0), (0.0, 100.0), (1000, 500));
        // Nothing covered anywhere: the upper right.
        let empty = chart(vec![(50.0, 50.0)], Vec::new());
        assert!(matches!(corner(&empty), SeriesLabelPosition::UpperRight));
        // A line along the top: below it, on the right first.
        let top: Vec<(f64, f64)> = (0..=100).map(|x| (f64::from(x), 99.0)).collect();
        let topped = chart(top.clone(), Vec::new());
        assert!(matches!(corner(&topped), SeriesLabelPosition::LowerRight));
        // And a mark's label where that would be, at the left of a line near the bottom:
        // the right still, its label being at the left.
        let mut low = chart(
            top,
            vec![Mark {
                at: 2.0,
                label: "box".into(),
                horizontal: true,
            }],
        );
        assert!(matches!(corner(&low), SeriesLabelPosition::LowerRight));
        low.series[0]
            .points
            .extend((0..=100).map(|y| (99.0, f64::from(y))));
        assert!(matches!(corner(&low), SeriesLabelPosition::MiddleLeft));
    }
}
