//! How each method is drawn, the same in every figure of the comparison.

use super::Method;
use crate::plot::{Stroke, BLUE, GREEN, GREY, ORANGE, RED};

/// A method's colour, the same in every figure (matplotlib's tab10 order).
pub(crate) fn color(m: Method) -> plotters::style::RGBColor {
    match m {
        Method::Anticipate => BLUE,
        Method::TdReward => RED,
        Method::TdValue => GREEN,
        Method::QLearning => ORANGE,
        Method::Tiles => GREY,
        Method::Doya => plotters::style::RGBColor(148, 103, 189),
        Method::Many => plotters::style::RGBColor(0, 0, 0),
        // tab10's cyan.
        Method::ScaleFree => plotters::style::RGBColor(23, 190, 207),
    }
}

/// Ours solid, the baselines dashed.
pub(crate) fn stroke(m: Method) -> Stroke {
    if matches!(m, Method::Anticipate | Method::Many | Method::ScaleFree) {
        Stroke::Solid
    } else {
        Stroke::Dashed
    }
}
