//! Values as error messages show them: numbers as written (`1`, `0.5`, `NaN`), lists joined
//! by commas, a bump in words; never Rust's debug form.

use crate::arena::Bump;

pub(crate) trait Shown {
    fn shown(&self) -> String;
}

impl Shown for f64 {
    fn shown(&self) -> String {
        format!("{self}")
    }
}

impl Shown for usize {
    fn shown(&self) -> String {
        format!("{self}")
    }
}

impl Shown for u64 {
    fn shown(&self) -> String {
        format!("{self}")
    }
}

impl Shown for (f64, f64) {
    fn shown(&self) -> String {
        format!("{},{}", self.0, self.1)
    }
}

impl Shown for [f64; 2] {
    fn shown(&self) -> String {
        format!("({}, {})", self[0], self[1])
    }
}

impl Shown for Vec<f64> {
    fn shown(&self) -> String {
        join(self.iter().map(|v| format!("{v}")))
    }
}

impl Shown for Vec<[f64; 2]> {
    fn shown(&self) -> String {
        join(self.iter().map(|p| p.shown()))
    }
}

impl Shown for Bump {
    fn shown(&self) -> String {
        format!(
            "a bump at {} of height {} and width {}",
            self.center.shown(),
            self.height,
            self.width
        )
    }
}

fn join(items: impl Iterator<Item = String>) -> String {
    items.collect::<Vec<_>>().join(",")
}
