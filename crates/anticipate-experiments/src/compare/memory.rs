//! Memory against D on a logarithmic axis labelled in bytes (1 kB, 1 MB), integer ticks for D.

use crate::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

/// A tick of the bytes axis: 100 B, 1 kB, 10 kB, 1 MB (the ticks are powers of 10).
fn tick(b: f64) -> String {
    let (v, unit) = match b {
        b if b >= 1e9 => (b / 1e9, "GB"),
        b if b >= 1e6 => (b / 1e6, "MB"),
        b if b >= 1e3 => (b / 1e3, "kB"),
        b => (b, "B"),
    };
    format!("{v:.0} {unit}")
}

/// One method's points: (D, bytes, whether it ran; if not, the bytes it would need).
pub(crate) struct Line {
    pub name: String,
    pub color: RGBColor,
    pub points: Vec<(usize, f64, bool)>,
}

/// The figure.
pub(crate) struct MemoryChart {
    pub title: String,
    pub lines: Vec<Line>,
    /// Bytes above which a setting is not run.
    pub cap: f64,
}

impl MemoryChart {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let body = root.titled(&self.title, ("sans-serif", 22)).map_err(e)?;
        let (left, right) = body.split_horizontally(820);
        let max_d = self
            .lines
            .iter()
            .flat_map(|l| l.points.iter().map(|p| p.0))
            .max()
            .unwrap_or(1)
            .max(2);
        let top = self
            .lines
            .iter()
            .flat_map(|l| l.points.iter().map(|p| p.1))
            .fold(self.cap, f64::max);
        let (y0, y1) = (100.0, 10f64.powf(top.log10().ceil() + 0.5));
        let mut chart = ChartBuilder::on(&left)
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(1..max_d, (y0..y1).log_scale())
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("sensation dimensions D")
            .y_desc("bytes of learned state")
            .x_labels(max_d)
            .x_label_formatter(&|d| d.to_string())
            .y_label_formatter(&|b| tick(*b))
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 18))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(e)?;
        let grey = BLACK.mix(0.45);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(1, self.cap), (max_d, self.cap)],
                6,
                6,
                grey.stroke_width(1),
            ))
            .map_err(e)?;
        for l in &self.lines {
            let pts: Vec<(usize, f64)> = l.points.iter().map(|p| (p.0, p.1)).collect();
            chart
                .draw_series(LineSeries::new(pts, l.color.stroke_width(2)))
                .map_err(e)?;
            for &(d, b, ran) in &l.points {
                let style = if ran {
                    l.color.filled()
                } else {
                    l.color.stroke_width(2)
                };
                chart
                    .draw_series(std::iter::once(Circle::new((d, b), 5, style)))
                    .map_err(e)?;
            }
        }
        // The legend, beside the chart.
        let font = ("sans-serif", 15).into_font();
        let mut y = 70;
        for l in &self.lines {
            right
                .draw(&PathElement::new(
                    vec![(10, y), (40, y)],
                    l.color.stroke_width(2),
                ))
                .map_err(e)?;
            right
                .draw(&Circle::new((25, y), 5, l.color.filled()))
                .map_err(e)?;
            right
                .draw(&Text::new(l.name.clone(), (50, y - 8), font.clone()))
                .map_err(e)?;
            y += 30;
        }
        y += 10;
        right
            .draw(&Circle::new((25, y), 5, BLACK.stroke_width(2)))
            .map_err(e)?;
        right
            .draw(&Text::new(
                "open: not run, the bytes it would need".to_string(),
                (50, y - 8),
                font.clone(),
            ))
            .map_err(e)?;
        y += 30;
        right
            .draw(&PathElement::new(
                vec![(10, y), (40, y)],
                grey.stroke_width(1),
            ))
            .map_err(e)?;
        right
            .draw(&Text::new(
                format!("cap: not run above {}", bytes(self.cap)),
                (50, y - 8),
                font,
            ))
            .map_err(e)?;
        Ok(())
    }
}

impl crate::plot::Figure for MemoryChart {
    const SIZE: (u32, u32) = (1200, 650);

    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        self.draw(root)
    }
}

/// Bytes in a readable unit.
pub fn bytes(b: f64) -> String {
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.1} MB", b / 1e6)
    } else if b >= 1e3 {
        format!("{:.1} kB", b / 1e3)
    } else {
        format!("{b:.0} B")
    }
}
