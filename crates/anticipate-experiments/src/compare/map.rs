//! The arena's map: the walk, the true rewards and punishments, and where `many` and the
//! paper's per-component extremes put them, for one seed.

use super::readout::Found;
use super::style::color;
use super::task::Target;
use super::Method;
use crate::error::Result;
use anticipate::Kind;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Draws a legend's sample at a pixel of an area.
type Sample<'a, DB> = &'a dyn Fn(&DrawingArea<DB, Shift>, (i32, i32)) -> Result<(), String>;

/// What the map shows.
pub(crate) struct ArenaMap {
    pub title: String,
    /// The walk's true positions.
    pub path: Vec<[f64; 2]>,
    pub targets: Vec<Target>,
    pub tolerance: f64,
    pub size: f64,
    /// (label, method, read-out).
    pub readouts: Vec<(String, Method, Vec<Found>)>,
}

impl ArenaMap {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let body = root.titled(&self.title, ("sans-serif", 20)).map_err(e)?;
        let (left, right) = body.split_horizontally(780);
        let s = self.size;
        let mut chart = ChartBuilder::on(&left)
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..s, 0.0..s)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("x (position units)")
            .y_desc("y (position units)")
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .light_line_style(RGBColor(240, 240, 240))
            // Integers: ab_glyph draws '.' at mid-height.
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .draw()
            .map_err(e)?;
        let path: Vec<(f64, f64)> = self.path.iter().map(|p| (p[0], p[1])).collect();
        chart
            .draw_series(LineSeries::new(
                path,
                RGBColor(200, 200, 200).stroke_width(1),
            ))
            .map_err(e)?;
        let (reward_c, punish_c) = (RGBColor(44, 160, 44), RGBColor(214, 39, 40));
        for t in &self.targets {
            let c = if t.height > 0.0 { reward_c } else { punish_c };
            let ring: Vec<(f64, f64)> = (0..=64)
                .map(|i| {
                    let a = i as f64 / 64.0 * std::f64::consts::TAU;
                    (
                        t.at[0] + self.tolerance * a.cos(),
                        t.at[1] + self.tolerance * a.sin(),
                    )
                })
                .collect();
            chart
                .draw_series(std::iter::once(Polygon::new(ring.clone(), c.mix(0.25))))
                .map_err(e)?;
            chart
                .draw_series(std::iter::once(PathElement::new(ring, c.stroke_width(2))))
                .map_err(e)?;
        }
        for (_, method, found) in &self.readouts {
            let c = color(*method);
            for f in found {
                let p = (f.at[0], f.at[1]);
                let style = c.stroke_width(3);
                match (method, f.kind) {
                    (Method::Many, Kind::Reward) => chart
                        .draw_series(std::iter::once(Cross::new(p, 9, style)))
                        .map(|_| ()),
                    (Method::Many, Kind::Punishment) => chart
                        .draw_series(std::iter::once(Circle::new(p, 9, style)))
                        .map(|_| ()),
                    (_, Kind::Reward) => chart
                        .draw_series(std::iter::once(TriangleMarker::new(p, 10, c.filled())))
                        .map(|_| ()),
                    (_, Kind::Punishment) => chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(p.0 - 7.0, p.1 - 7.0), (p.0 + 7.0, p.1 + 7.0)],
                            style,
                        )))
                        .map(|_| ()),
                }
                .map_err(e)?;
            }
        }
        // The legend, beside the map so that it covers nothing.
        let font = ("sans-serif", 16).into_font();
        let mut y = 80;
        let mut line = |label: &str, draw: Sample<DB>| -> Result<(), String> {
            draw(&right, (20, y))?;
            right
                .draw(&Text::new(label.to_string(), (42, y - 9), font.clone()))
                .map_err(e)?;
            y += 34;
            Ok(())
        };
        let ring = |c: RGBColor| {
            move |a: &DrawingArea<DB, Shift>, p: (i32, i32)| {
                a.draw(&Circle::new(p, 10, c.mix(0.25).filled()))
                    .and_then(|_| a.draw(&Circle::new(p, 10, c.stroke_width(2))))
                    .map_err(|x| x.to_string())
            }
        };
        let tol = self.tolerance;
        line(&format!("true reward (±{tol})"), &ring(reward_c))?;
        line(&format!("true punishment (±{tol})"), &ring(punish_c))?;
        line("the walk", &|a, p| {
            a.draw(&PathElement::new(
                vec![(p.0 - 10, p.1), (p.0 + 10, p.1)],
                RGBColor(200, 200, 200).stroke_width(2),
            ))
            .map_err(|x| x.to_string())
        })?;
        for (label, method, _) in &self.readouts {
            let c = color(*method);
            if *method == Method::Many {
                line(&format!("{label}: reward"), &|a, p| {
                    a.draw(&Cross::new(p, 9, c.stroke_width(3)))
                        .map_err(|x| x.to_string())
                })?;
                line(&format!("{label}: punishment"), &|a, p| {
                    a.draw(&Circle::new(p, 9, c.stroke_width(3)))
                        .map_err(|x| x.to_string())
                })?;
            } else {
                line(&format!("{label}: desired extremes"), &|a, p| {
                    a.draw(&TriangleMarker::new(p, 10, c.filled()))
                        .map_err(|x| x.to_string())
                })?;
                line(&format!("{label}: avoided extremes"), &|a, p| {
                    a.draw(&Rectangle::new(
                        [(p.0 - 7, p.1 - 7), (p.0 + 7, p.1 + 7)],
                        c.stroke_width(3),
                    ))
                    .map_err(|x| x.to_string())
                })?;
            }
        }
        Ok(())
    }
}

impl crate::plot::Figure for ArenaMap {
    const SIZE: (u32, u32) = (1160, 800);

    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        self.draw(root)
    }
}
