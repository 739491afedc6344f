//! Values as error messages show them: numbers as written (`1`, `0.5`, `NaN`), lists joined
//! by commas, a bump in words; never Rust's debug form.

pub(crate) trait Shown {
    fn shown(&self) -> String;
}

/// A number as written, short: 1e308 rather than its 309 digits (a cold test), 2.5 as 2.5.
pub(crate) fn num(v: f64) -> String {
    let a = v.abs();
    if a.is_finite() && (a >= 1e16 || (a < 1e-5 && a > 0.0)) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

impl Shown for f64 {
    fn shown(&self) -> String {
        num(*self)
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
        format!("{},{}", num(self.0), num(self.1))
    }
}

impl Shown for [f64; 2] {
    fn shown(&self) -> String {
        format!("({}, {})", num(self[0]), num(self[1]))
    }
}

impl Shown for Vec<f64> {
    fn shown(&self) -> String {
        join(self.iter().map(|&v| num(v)))
    }
}

impl Shown for Vec<[f64; 2]> {
    fn shown(&self) -> String {
        join(self.iter().map(|p| p.shown()))
    }
}

fn join(items: impl Iterator<Item = String>) -> String {
    items.collect::<Vec<_>>().join(",")
}
