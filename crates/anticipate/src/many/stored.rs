//! Snapshots of [`ManyRewards`]. The learner keeps a companion mean (fed the same keys at
//! the same times as another) as its mean vector alone; a snapshot writes it whole, with the
//! state of the mean it follows, so that the format is the one of the versions that kept
//! every mean whole. Reading checks the fields ([`ManyIn::check`]) and that each companion
//! was fed as the mean it follows, then keeps only its mean vector.

use super::{Anticipation, Detection, Kind, ManyParams, ManyRewards, SNAPSHOT_VERSION};
use crate::background::Background;
use crate::snapshot::{companion, MeanSnapshot};
use crate::{Error, Float, Forgetting, SoftmaxMean};
use serde::de::Error as _;
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// An entry as written.
#[derive(Serialize)]
#[serde(bound(serialize = "F: Float + Serialize, V: AsRef<[F]> + AsMut<[F]> + Serialize"))]
struct EntryOut<'a, F: Float, V: AsRef<[F]> + AsMut<[F]>> {
    used: bool,
    kind: Kind,
    place: &'a SoftmaxMean<F, V>,
    level: MeanSnapshot<F, &'a [F; 2]>,
    spread: MeanSnapshot<F, &'a V>,
    weight: F,
    visits: u64,
    last_seen: F,
}

impl<'a, F: Float, V: AsRef<[F]> + AsMut<[F]>> EntryOut<'a, F, V> {
    fn of(e: &'a Anticipation<F, V>) -> Self {
        EntryOut {
            used: e.used,
            kind: e.kind,
            place: &e.place,
            level: companion(&e.place, &e.level),
            spread: companion(&e.place, &e.spread),
            weight: e.weight,
            visits: e.visits,
            last_seen: e.last_seen,
        }
    }
}

/// The entries as a tuple of N, each written as it is visited (no copy of the array).
fn entries_out<F, V, S, const N: usize>(
    entries: &&[Anticipation<F, V>; N],
    s: S,
) -> Result<S::Ok, S::Error>
where
    F: Float + Serialize,
    V: AsRef<[F]> + AsMut<[F]> + Serialize,
    S: Serializer,
{
    let mut tuple = s.serialize_tuple(N)?;
    for e in entries.iter() {
        tuple.serialize_element(&EntryOut::of(e))?;
    }
    tuple.end()
}

/// The learner as written.
#[derive(Serialize)]
#[serde(bound(serialize = "F: Float + Serialize, V: AsRef<[F]> + AsMut<[F]> + Serialize"))]
struct ManyOut<'a, F: Float, V: AsRef<[F]> + AsMut<[F]>, const N: usize> {
    version: u32,
    params: ManyParams,
    smooth_s: &'a SoftmaxMean<F, V>,
    smooth_r: MeanSnapshot<F, &'a [F; 1]>,
    typical: F,
    typical_estimate: &'a Option<Background>,
    climbing: bool,
    place: &'a SoftmaxMean<F, V>,
    level: MeanSnapshot<F, &'a [F; 1]>,
    start_level: F,
    extreme: F,
    extreme_time: F,
    clock: F,
    #[serde(serialize_with = "entries_out")]
    entries: &'a [Anticipation<F, V>; N],
    pending: Option<Detection<F>>,
    scratch: &'a V,
    pending_spread: &'a V,
    global: &'a SoftmaxMean<F, V>,
    global_sq: MeanSnapshot<F, &'a V>,
    origin: &'a V,
    bump: &'a SoftmaxMean<F, V>,
    bump_sq: MeanSnapshot<F, &'a V>,
    bump_origin: &'a V,
    squares: &'a V,
}

impl<F, V, const N: usize> Serialize for ManyRewards<F, V, N>
where
    F: Float + Serialize,
    V: AsRef<[F]> + AsMut<[F]> + Serialize,
{
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        ManyOut {
            version: self.version,
            params: self.params,
            smooth_s: &self.smooth_s,
            smooth_r: companion(&self.smooth_s, core::array::from_ref(&self.smooth_r)),
            typical: self.typical,
            typical_estimate: &self.typical_estimate,
            climbing: self.climbing,
            place: &self.place,
            level: companion(&self.place, core::array::from_ref(&self.level)),
            start_level: self.start_level,
            extreme: self.extreme,
            extreme_time: self.extreme_time,
            clock: self.clock,
            entries: &self.entries,
            pending: self.pending,
            scratch: &self.scratch,
            pending_spread: &self.pending_spread,
            global: &self.global,
            global_sq: companion(&self.global, &self.global_sq),
            origin: &self.origin,
            bump: &self.bump,
            bump_sq: companion(&self.bump, &self.bump_sq),
            bump_origin: &self.bump_origin,
            squares: &self.squares,
        }
        .serialize(s)
    }
}

/// An entry as read: every mean whole.
#[derive(Deserialize)]
#[serde(bound(
    deserialize = "F: Float + Deserialize<'de>, V: AsRef<[F]> + AsMut<[F]> + Deserialize<'de>"
))]
struct EntryIn<F, V> {
    used: bool,
    kind: Kind,
    place: SoftmaxMean<F, V>,
    level: SoftmaxMean<F, [F; 2]>,
    spread: SoftmaxMean<F, V>,
    weight: F,
    visits: u64,
    last_seen: F,
}

/// The learner as read: every mean whole, as versions 1 and 2 write it.
#[derive(Deserialize)]
#[serde(bound(
    deserialize = "F: Float + Deserialize<'de>, V: AsRef<[F]> + AsMut<[F]> + Deserialize<'de>"
))]
struct ManyIn<F, V, const N: usize> {
    version: u32,
    params: ManyParams,
    smooth_s: SoftmaxMean<F, V>,
    smooth_r: SoftmaxMean<F, [F; 1]>,
    typical: F,
    /// Absent in version 1.
    #[serde(default)]
    typical_estimate: Option<Background>,
    climbing: bool,
    place: SoftmaxMean<F, V>,
    level: SoftmaxMean<F, [F; 1]>,
    start_level: F,
    extreme: F,
    extreme_time: F,
    clock: F,
    #[serde(with = "crate::serde_array")]
    entries: [EntryIn<F, V>; N],
    pending: Option<Detection<F>>,
    scratch: V,
    pending_spread: V,
    global: SoftmaxMean<F, V>,
    global_sq: SoftmaxMean<F, V>,
    origin: V,
    bump: SoftmaxMean<F, V>,
    bump_sq: SoftmaxMean<F, V>,
    bump_origin: V,
    squares: V,
}

/// Why a snapshot of a [`ManyRewards`] was refused: the field, and what it should be.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Refused {
    field: &'static str,
    expected: &'static str,
}

impl core::fmt::Display for Refused {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let within = match self.field {
            "k" | "prominence" | "smoothing" | "merge_widths" | "forget_after" | "background" => {
                "params."
            }
            _ => "",
        };
        write!(
            f,
            "snapshot field {within}{}: expected {}",
            self.field, self.expected
        )
    }
}

impl<F: Float, V: AsRef<[F]> + AsMut<[F]>, const N: usize> ManyIn<F, V, N> {
    /// Whether this state is one that `build` and updates could have made: every part of
    /// one dimension, fed the same samples, with the scales and rules the parameters give,
    /// every value finite. Its parts' own states are checked when they are read.
    fn check(&self) -> Result<(), Refused> {
        let refuse = |field, expected| Err(Refused { field, expected });
        if self.version != 1 && self.version != SNAPSHOT_VERSION {
            return refuse("version", "1 or 2");
        }
        let p = self.params;
        if let Err(Error::InvalidParameter { name, expected, .. }) = p.validate() {
            return refuse(name, expected);
        }
        let d = self.smooth_s.dim();
        let means = [
            ("place", &self.place),
            ("global", &self.global),
            ("global_sq", &self.global_sq),
            ("bump", &self.bump),
            ("bump_sq", &self.bump_sq),
        ];
        for (field, m) in means {
            if m.dim() != d {
                return refuse(field, "the dimension of smooth_s");
            }
        }
        let buffers = [
            ("scratch", self.scratch.as_ref()),
            ("pending_spread", self.pending_spread.as_ref()),
            ("origin", self.origin.as_ref()),
            ("bump_origin", self.bump_origin.as_ref()),
            ("squares", self.squares.as_ref()),
        ];
        for (field, b) in buffers {
            if b.len() != d {
                return refuse(field, "the dimension of smooth_s");
            }
            if !b.iter().all(|v| v.is_finite()) {
                return refuse(field, "finite numbers");
            }
        }
        let n = self.smooth_s.samples();
        if self.smooth_r.samples() != n
            || self.global.samples() != n
            || self.global_sq.samples() != n
        {
            return refuse(
                "samples",
                "smooth_s, smooth_r, global and global_sq fed alike",
            );
        }
        // Version 1 (before the background quantile) is read and continued as it was.
        match (self.version, &self.typical_estimate) {
            (1, None) => {}
            (1, Some(_)) => return refuse("typical_estimate", "absent in version 1"),
            (_, None) => return refuse("typical_estimate", "present in version 2"),
            (_, Some(b)) => {
                if b.share() != self.params.background {
                    return refuse("typical_estimate", "the quantile of params.background");
                }
                if b.count() > self.smooth_r.samples() {
                    return refuse("typical_estimate", "at most as many samples as smooth_r");
                }
                if !b.is_consistent(
                    self.params.background,
                    self.params.smoothing,
                    self.params.prominence,
                ) {
                    return refuse(
                        "typical_estimate",
                        "P² markers that pushes could have made, for params.background, smoothing and prominence",
                    );
                }
                // The typical reward is the estimate's, as the last update left it.
                if b.count() > 0 && self.typical != F::from_f64(b.value()) {
                    return refuse("typical", "the value of typical_estimate");
                }
            }
        }
        let f = |x: f64| F::from_f64(x);
        let smoothing = |m: Forgetting| {
            matches!(m, Forgetting::Discount { .. }) && f(m.gamma()) == f(p.smoothing)
        };
        if self.smooth_s.scale() != F::ZERO
            || self.smooth_r.scale() != F::ZERO
            || !smoothing(self.smooth_s.forgetting())
            || !smoothing(self.smooth_r.forgetting())
        {
            return refuse("smooth_s", "scale 0 and the smoothing of params");
        }
        let k = f(p.k) * if self.climbing { F::ONE } else { -F::ONE };
        if self.place.scale() != k || self.level.scale() != k {
            return refuse("place", "scale ±k, by the direction of the candidate");
        }
        if self.bump.scale() != f(2.0) || self.bump_sq.scale() != f(2.0) {
            return refuse("bump", "scale 2");
        }
        if self.global.scale() != F::ZERO || self.global_sq.scale() != F::ZERO {
            return refuse("global", "scale 0");
        }
        for v in [
            self.typical,
            self.start_level,
            self.extreme,
            self.extreme_time,
            self.clock,
        ] {
            if !v.is_finite() {
                return refuse(
                    "clock",
                    "finite typical, start_level, extreme, extreme_time and clock",
                );
            }
        }
        // Times are sums of durations: from 0 to the clock, which is the latest.
        let within = |t: F| t >= F::ZERO && t <= self.clock;
        if !(self.clock >= F::ZERO) {
            return refuse("clock", "a time ≥ 0");
        }
        if !within(self.extreme_time) {
            return refuse("extreme_time", "a time from 0 to the clock");
        }
        if let Some(det) = &self.pending {
            if !(det.level.is_finite() && det.base.is_finite() && within(det.time)) {
                return refuse(
                    "pending",
                    "finite level and base, a time from 0 to the clock",
                );
            }
            if let Some(fall) = &det.fall {
                if !fall.recordable(det.kind, det.level, f(p.prominence)) {
                    return refuse(
                        "pending.fall",
                        "rungs reached first (finite distances ≥ 0, rewards at least 2^j prominences past the level), the others unset (−1, 0)",
                    );
                }
            }
        }
        for e in &self.entries {
            if e.place.dim() != d || e.spread.dim() != d {
                return refuse("entries", "the dimension of smooth_s");
            }
            if !e.used {
                continue;
            }
            let k = f(p.k) * F::from_f64(e.kind.sign());
            if e.place.scale() != k || e.level.scale() != k || e.spread.scale() != k {
                return refuse("entries", "scale ±k, by the kind of the entry");
            }
            // Each confirmation is a sample of its place; absorbed entries add visits only.
            if e.place.samples() == 0 || e.place.samples() > e.visits {
                return refuse("entries", "from 1 sample of its place to its visits");
            }
            if !within(e.last_seen) {
                return refuse("entries", "a last_seen from 0 to the clock");
            }
            if !(e.weight.is_finite() && e.weight >= F::ZERO && e.last_seen.is_finite()) {
                return refuse("entries", "a finite weight ≥ 0 and a finite last_seen");
            }
            // A width is a distance over at most all components: finite and ≥ 0.
            let width = e.level.mean()[1];
            if !(width.is_finite() && width >= F::ZERO) {
                return refuse("entries", "a width (level.state.mean[1]) finite and ≥ 0");
            }
        }
        Ok(())
    }
}

impl<F: Float, V: AsRef<[F]> + AsMut<[F]>, const N: usize> ManyIn<F, V, N> {
    /// The learner, once [`ManyIn::check`] passed: each companion must have been fed as the
    /// mean it follows (then its rates were that mean's), and only its mean vector is kept.
    fn into_learner(self) -> Result<ManyRewards<F, V, N>, Refused> {
        let alike = |ok: bool, field| {
            if ok {
                Ok(())
            } else {
                Err(Refused {
                    field,
                    expected: "a mean fed as the one it follows (smooth_s, place, global, bump, an entry's place)",
                })
            }
        };
        alike(self.smooth_s.fed_like(&self.smooth_r), "smooth_r")?;
        alike(self.place.fed_like(&self.level), "level")?;
        alike(self.global.fed_like(&self.global_sq), "global_sq")?;
        alike(self.bump.fed_like(&self.bump_sq), "bump_sq")?;
        for e in &self.entries {
            alike(
                e.place.fed_like(&e.level) && e.place.fed_like(&e.spread),
                "entries",
            )?;
        }
        Ok(ManyRewards {
            version: self.version,
            params: self.params,
            smooth_s: self.smooth_s,
            smooth_r: self.smooth_r.into_mean()[0],
            typical: self.typical,
            typical_estimate: self.typical_estimate,
            climbing: self.climbing,
            place: self.place,
            level: self.level.into_mean()[0],
            start_level: self.start_level,
            extreme: self.extreme,
            extreme_time: self.extreme_time,
            clock: self.clock,
            entries: self.entries.map(|e| Anticipation {
                used: e.used,
                kind: e.kind,
                place: e.place,
                level: e.level.into_mean(),
                spread: e.spread.into_mean(),
                weight: e.weight,
                visits: e.visits,
                last_seen: e.last_seen,
            }),
            pending: self.pending,
            scratch: self.scratch,
            pending_spread: self.pending_spread,
            global: self.global,
            global_sq: self.global_sq.into_mean(),
            origin: self.origin,
            bump: self.bump,
            bump_sq: self.bump_sq.into_mean(),
            bump_origin: self.bump_origin,
            squares: self.squares,
        })
    }
}

/// Reading a snapshot: the fields as written, then their checks (`ManyIn::check`), so that a state edited
/// or corrupted on disk is refused with the field named instead of misbehaving.
impl<'de, F, V, const N: usize> Deserialize<'de> for ManyRewards<F, V, N>
where
    F: Float + Deserialize<'de>,
    V: AsRef<[F]> + AsMut<[F]> + Deserialize<'de>,
{
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let m = ManyIn::deserialize(d)?;
        m.check().map_err(D::Error::custom)?;
        m.into_learner().map_err(D::Error::custom)
    }
}
