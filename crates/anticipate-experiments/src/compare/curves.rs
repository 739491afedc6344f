//! Error against samples: each method's mean over the seeds as a line, and the range over
//! the seeds as a band around it.

use crate::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

/// One method's curve.
pub(crate) struct Curve {
    pub name: String,
    pub color: RGBColor,
    pub dashed: bool,
    /// (samples, mean, lowest, highest) over the seeds.
    pub points: Vec<(f64, f64, f64, f64)>,
}

/// The figure.
pub(crate) struct CurveChart {
    pub title: String,
    pub x_max: f64,
    pub y_max: f64,
    pub tolerance: f64,
    pub curves: Vec<Curve>,
}

impl CurveChart {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let body = root.titled(&self.title, ("sans-serif", 21)).map_err(e)?;
        let (left, right) = body.split_horizontally(880);
        let mut chart = ChartBuilder::on(&left)
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d(0.0..self.x_max, 0.0..self.y_max)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("samples")
            .y_desc("worst distance from a bump to its read-out")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(e)?;
        for c in &self.curves {
            let mut band: Vec<(f64, f64)> = c.points.iter().map(|p| (p.0, p.3)).collect();
            band.extend(c.points.iter().rev().map(|p| (p.0, p.2)));
            chart
                .draw_series(std::iter::once(Polygon::new(band, c.color.mix(0.08))))
                .map_err(e)?;
        }
        let grey = BLACK.mix(0.45);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(0.0, self.tolerance), (self.x_max, self.tolerance)],
                6,
                6,
                grey.stroke_width(1),
            ))
            .map_err(e)?;
        for c in &self.curves {
            let pts: Vec<(f64, f64)> = c.points.iter().map(|p| (p.0, p.1)).collect();
            let style = c.color.stroke_width(2);
            // A curve of one point draws no line (a cold test: `--budget 100` gave empty
            // plots): it is marked.
            if let [only] = pts[..] {
                chart
                    .draw_series(std::iter::once(Circle::new(only, 4, c.color.filled())))
                    .map_err(e)?;
            }
            if c.dashed {
                chart
                    .draw_series(DashedLineSeries::new(pts, 10, 6, style))
                    .map_err(e)?;
            } else {
                chart.draw_series(LineSeries::new(pts, style)).map_err(e)?;
            }
        }
        // The legend, beside the chart.
        let font = ("sans-serif", 14).into_font();
        let mut y = 60;
        for c in &self.curves {
            let style = c.color.stroke_width(2);
            let line = vec![(8, y), (38, y)];
            if c.dashed {
                right.draw(&PathElement::new(vec![(8, y), (18, y)], style))
            } else {
                right.draw(&PathElement::new(line, style))
            }
            .map_err(e)?;
            if c.dashed {
                right
                    .draw(&PathElement::new(vec![(26, y), (38, y)], style))
                    .map_err(e)?;
            }
            right
                .draw(&Text::new(c.name.clone(), (46, y - 8), font.clone()))
                .map_err(e)?;
            y += 26;
        }
        y += 10;
        right
            .draw(&Rectangle::new(
                [(8, y - 7), (38, y + 7)],
                BLACK.mix(0.12).filled(),
            ))
            .map_err(e)?;
        right
            .draw(&Text::new(
                "band: range over the seeds".to_string(),
                (46, y - 8),
                font.clone(),
            ))
            .map_err(e)?;
        y += 26;
        right
            .draw(&PathElement::new(
                vec![(8, y), (38, y)],
                grey.stroke_width(1),
            ))
            .map_err(e)?;
        right
            .draw(&Text::new(
                format!("tolerance {}", self.tolerance),
                (46, y - 8),
                font,
            ))
            .map_err(e)?;
        Ok(())
    }
}

impl crate::plot::Figure for CurveChart {
    const SIZE: (u32, u32) = (1250, 620);

    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        self.draw(root)
    }
}
