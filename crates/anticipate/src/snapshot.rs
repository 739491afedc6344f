//! Snapshots (feature `serde`): what is written of each learner, and how it is read back.
//!
//! A snapshot holds the parameters as given and the running state (lead, mass, mean and
//! samples of each memory), nothing derived: on load, ln γ, the scale of each part and the
//! decay memo are rebuilt by the constructors that build a new learner, and every value of
//! the state is checked against what updates can produce (`restore` of each learner). So
//! a loaded learner is one that `new`/`build` and updates could have made, or an error that
//! names the field.
//!
//! The structs are generic over the storage `V` so that one definition serves both ways:
//! `V = &Storage` to write from a learner without copying it, `V = Storage` to read.
//!
//! `version` comes first in each struct: serde reports missing fields in declaration order,
//! so a snapshot of the format before versions (which has every other field of an
//! `Anticipator`'s) is refused with "missing field `version`". Fields outside the format are
//! ignored (serde's default), so its derived values do not fail first with a less telling
//! "unknown field".

use crate::serde_scale::Scale;
use crate::{Anticipator, Error, ExtremumMemory, Float, Forgetting, Params, SoftmaxMean, Spectrum};
use core::fmt;
use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The version this crate writes. Version 2 added each memory's concentration (for the
/// effective sample size) and an Anticipator's optional `l_columns`; version 1, which has
/// neither, is still read (its effective sample sizes are then unknown). The format before
/// versions (anticipate 0.1) serialized the derived values and trusted them; it is refused.
pub(crate) const VERSION: u32 = 2;

/// The oldest version read.
const OLDEST_READ: u32 = 1;

/// Why a snapshot was refused. It reaches the user as the message of the format's error
/// (`serde::de::Error::custom`), so it is only ever displayed.
#[derive(Debug)]
pub(crate) enum SnapshotError {
    Version(u32),
    /// A parameter out of range, at the field that holds it.
    Parameter(SnapshotField, Error),
    /// A value no learner could hold.
    Value {
        field: SnapshotField,
        component: Option<usize>,
        value: f64,
        expected: &'static str,
    },
    /// A length or count that differs from that of another part.
    Mismatch {
        field: SnapshotField,
        found: u64,
        reference: SnapshotField,
        expected: u64,
    },
}

impl fmt::Display for SnapshotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            SnapshotError::Version(found) => write!(
                f,
                "snapshot format version {found}: anticipate {} reads versions {OLDEST_READ} to {VERSION}",
                env!("CARGO_PKG_VERSION")
            ),
            SnapshotError::Parameter(field, error) => write!(f, "snapshot field {field}: {error}"),
            SnapshotError::Value {
                field,
                component,
                value,
                expected,
            } => {
                write!(f, "snapshot field {field}")?;
                if let Some(j) = component {
                    write!(f, "[{j}]")?;
                }
                write!(f, " = {value}: expected {expected}")
            }
            SnapshotError::Mismatch {
                field,
                found,
                reference,
                expected,
            } => {
                let what = if field.name == "samples" {
                    "samples"
                } else {
                    "components"
                };
                write!(
                    f,
                    "snapshot field {field} has {found} {what}, {reference} {expected}: every \
                     part of a learner has one dimension and learns every sample"
                )
            }
        }
    }
}

/// Where a value sits in a snapshot: `desired.mass`, `means[3].lead`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SnapshotField {
    /// The part of the learner (`desired`, `avoided_max`, `means`, `state`).
    part: &'static str,
    /// Which entry of the part, when it is a list (the means of a `Spectrum`).
    index: Option<usize>,
    /// The field of the part (`lead`, `mass`, `mean`, `samples`, `leads`, …).
    name: &'static str,
}

impl SnapshotField {
    /// The part `part`, before its field is known.
    pub(crate) const fn part(part: &'static str, index: Option<usize>) -> SnapshotField {
        SnapshotField {
            part,
            index,
            name: "",
        }
    }

    /// Field `name` of this part.
    pub(crate) const fn field(self, name: &'static str) -> SnapshotField {
        SnapshotField { name, ..self }
    }
}

impl fmt::Display for SnapshotField {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.part)?;
        if let Some(i) = self.index {
            write!(f, "[{i}]")?;
        }
        if !self.name.is_empty() {
            write!(f, ".{}", self.name)?;
        }
        Ok(())
    }
}

pub(crate) fn check_version(found: u32) -> Result<(), SnapshotError> {
    if (OLDEST_READ..=VERSION).contains(&found) {
        Ok(())
    } else {
        Err(SnapshotError::Version(found))
    }
}

/// A parameter, checked as when a learner is built; errors name the field that holds it.
pub(crate) fn parameter<T>(
    field: SnapshotField,
    checked: Result<T, Error>,
) -> Result<T, SnapshotError> {
    checked.map_err(|e| SnapshotError::Parameter(field, e))
}

/// A value read from a snapshot, refused unless `ok`.
pub(crate) fn value<F: Float>(
    field: SnapshotField,
    value: F,
    ok: bool,
    expected: &'static str,
) -> Result<(), SnapshotError> {
    component(field, None, value, ok, expected)
}

/// Component `j` of a vector read from a snapshot, refused unless `ok`.
pub(crate) fn component<F: Float>(
    field: SnapshotField,
    j: Option<usize>,
    value: F,
    ok: bool,
    expected: &'static str,
) -> Result<(), SnapshotError> {
    if ok {
        Ok(())
    } else {
        Err(SnapshotError::Value {
            field,
            component: j,
            value: value.to_f64(),
            expected,
        })
    }
}

/// Every component of a vector read from a snapshot is finite.
pub(crate) fn finite<F: Float>(field: SnapshotField, values: &[F]) -> Result<(), SnapshotError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(j) => component(field, Some(j), values[j], false, "a finite number"),
        None => Ok(()),
    }
}

/// Every component of a normaliser that has seen no sample is 0, as constructors leave it.
pub(crate) fn zeros<F: Float>(field: SnapshotField, values: &[F]) -> Result<(), SnapshotError> {
    match values.iter().position(|v| *v != F::ZERO) {
        Some(j) => component(field, Some(j), values[j], false, "0 before any sample"),
        None => Ok(()),
    }
}

/// The mass of a normaliser of `scale` that has seen a sample: > 0, or ≥ 0 at an infinite
/// scale, the only one whose every weight can underflow (see `normalizer.rs`).
pub(crate) fn mass<F: Float>(
    field: SnapshotField,
    j: Option<usize>,
    mass: F,
    scale: F,
) -> Result<(), SnapshotError> {
    if scale.is_finite() {
        component(
            field,
            j,
            mass,
            mass > F::ZERO && mass.is_finite(),
            "a finite number > 0",
        )
    } else {
        component(
            field,
            j,
            mass,
            mass >= F::ZERO && mass.is_finite(),
            "a finite number ≥ 0",
        )
    }
}

/// A recorded concentration `Σ a_i²` of a learner that has seen `samples`: in (0, 1] (0
/// before any sample); an absent one is unknown (NaN).
pub(crate) fn concentration<F: Float>(
    field: SnapshotField,
    j: Option<usize>,
    recorded: Option<F>,
    samples: u64,
) -> Result<F, SnapshotError> {
    match recorded {
        None => Ok(F::NAN),
        Some(c) if samples == 0 => {
            component(field, j, c, c == F::ZERO, "0 before any sample")?;
            Ok(c)
        }
        Some(c) => {
            component(
                field,
                j,
                c,
                c > F::ZERO && c <= F::ONE,
                "a number in (0, 1]",
            )?;
            Ok(c)
        }
    }
}

/// Two lengths or counts of a snapshot that must agree.
pub(crate) fn same(
    (field, found): (SnapshotField, u64),
    (reference, expected): (SnapshotField, u64),
) -> Result<(), SnapshotError> {
    if found == expected {
        Ok(())
    } else {
        Err(SnapshotError::Mismatch {
            field,
            found,
            reference,
            expected,
        })
    }
}

/// An absent optional field (serde's `default` would ask `Default` of the generic types).
fn none<T>() -> Option<T> {
    None
}

/// The running state of a [`SoftmaxMean`].
///
/// `concentration` (for [`SoftmaxMean::effective_samples`]) came after version 1 was
/// first written: a snapshot without it is read, and its effective sample size is unknown.
#[derive(Serialize, Deserialize)]
pub(crate) struct MeanState<F, V> {
    pub(crate) lead: F,
    pub(crate) mass: F,
    pub(crate) mean: V,
    pub(crate) samples: u64,
    #[serde(default = "none", skip_serializing_if = "Option::is_none")]
    pub(crate) concentration: Option<F>,
}

/// The running state of an [`ExtremumMemory`]; `concentrations` as for [`MeanState`].
#[derive(Serialize, Deserialize)]
pub(crate) struct ExtremumState<V> {
    pub(crate) leads: V,
    pub(crate) masses: V,
    pub(crate) values: V,
    pub(crate) samples: u64,
    #[serde(default = "none", skip_serializing_if = "Option::is_none")]
    pub(crate) concentrations: Option<V>,
}

/// An [`Anticipator`]: its [`Params`] and the state of its six parts.
#[derive(Serialize, Deserialize)]
pub(crate) struct AnticipatorSnapshot<F, V> {
    pub(crate) version: u32,
    pub(crate) params: Params,
    /// One l per column, when the learner was built with them
    /// ([`Params::build_per_column`]); absent, `params.l` serves every column.
    #[serde(default = "none", skip_serializing_if = "Option::is_none")]
    pub(crate) l_columns: Option<V>,
    pub(crate) desired: MeanState<F, V>,
    pub(crate) avoided: MeanState<F, V>,
    pub(crate) desired_max: ExtremumState<V>,
    pub(crate) desired_min: ExtremumState<V>,
    pub(crate) avoided_max: ExtremumState<V>,
    pub(crate) avoided_min: ExtremumState<V>,
}

/// A [`SoftmaxMean`]: its scale, its rule as given, its state.
#[derive(Serialize, Deserialize)]
pub(crate) struct MeanSnapshot<F, V> {
    version: u32,
    #[serde(with = "crate::serde_scale")]
    scale: f64,
    forgetting: Forgetting,
    state: MeanState<F, V>,
}

/// An [`ExtremumMemory`]: its scale l and its state.
#[derive(Serialize, Deserialize)]
pub(crate) struct ExtremumSnapshot<V> {
    version: u32,
    #[serde(with = "crate::serde_scale")]
    scale: f64,
    state: ExtremumState<V>,
}

/// A [`Spectrum`]: its one rule, each k, and the state of each mean.
#[derive(Serialize, Deserialize)]
// The derive cannot see the bounds through `with`.
#[serde(bound(serialize = "F: Serialize, V: Serialize"))]
#[serde(bound(deserialize = "F: Deserialize<'de>, V: Deserialize<'de>"))]
pub(crate) struct SpectrumSnapshot<F, V, const N: usize> {
    pub(crate) version: u32,
    pub(crate) forgetting: Forgetting,
    #[serde(with = "crate::serde_array")]
    pub(crate) ks: [Scale; N],
    #[serde(with = "crate::serde_array")]
    pub(crate) means: [MeanState<F, V>; N],
}

impl<F: Float + Serialize, V: AsRef<[F]> + AsMut<[F]> + Serialize> Serialize for Anticipator<F, V> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.snapshot().serialize(serializer)
    }
}

impl<'de, F, V> Deserialize<'de> for Anticipator<F, V>
where
    F: Float + Deserialize<'de>,
    V: AsRef<[F]> + AsMut<[F]> + Clone + Deserialize<'de>,
{
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        Anticipator::restore(AnticipatorSnapshot::deserialize(deserializer)?)
            .map_err(D::Error::custom)
    }
}

/// The snapshot of a mean fed exactly as `principal` (the same keys, durations and rule)
/// that averaged other vectors, now at `mean`: how a learner that keeps such a companion as
/// its mean vector alone writes it, in the form of a whole [`SoftmaxMean`].
pub(crate) fn companion<'a, F, V, W>(
    principal: &SoftmaxMean<F, V>,
    mean: &'a W,
) -> MeanSnapshot<F, &'a W>
where
    F: Float,
    V: AsRef<[F]> + AsMut<[F]>,
{
    let s = principal.state();
    MeanSnapshot {
        version: VERSION,
        scale: principal.scale().to_f64(),
        forgetting: principal.forgetting(),
        state: MeanState {
            lead: s.lead,
            mass: s.mass,
            mean,
            samples: s.samples,
            concentration: s.concentration,
        },
    }
}

impl<F: Float + Serialize, V: AsRef<[F]> + AsMut<[F]> + Serialize> Serialize for SoftmaxMean<F, V> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        MeanSnapshot {
            version: VERSION,
            scale: self.scale().to_f64(),
            forgetting: self.forgetting(),
            state: self.state(),
        }
        .serialize(serializer)
    }
}

impl<'de, F, V> Deserialize<'de> for SoftmaxMean<F, V>
where
    F: Float + Deserialize<'de>,
    V: AsRef<[F]> + AsMut<[F]> + Deserialize<'de>,
{
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let restore = |s: MeanSnapshot<F, V>| {
            check_version(s.version)?;
            let scale = parameter(
                SnapshotField::part("scale", None),
                crate::check::scale("k", s.scale),
            )?;
            let rule = parameter(
                SnapshotField::part("forgetting", None),
                s.forgetting.validate(),
            )?;
            SoftmaxMean::restore(scale, rule, s.state, SnapshotField::part("state", None))
        };
        restore(MeanSnapshot::deserialize(deserializer)?).map_err(D::Error::custom)
    }
}

impl<F: Float + Serialize, V: AsRef<[F]> + AsMut<[F]> + Serialize> Serialize
    for ExtremumMemory<F, V>
{
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        ExtremumSnapshot {
            version: VERSION,
            scale: self.scale().to_f64(),
            state: self.state(),
        }
        .serialize(serializer)
    }
}

impl<'de, F, V> Deserialize<'de> for ExtremumMemory<F, V>
where
    F: Float + Deserialize<'de>,
    V: AsRef<[F]> + AsMut<[F]> + Clone + Deserialize<'de>,
{
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let restore = |s: ExtremumSnapshot<V>| {
            check_version(s.version)?;
            let scale = parameter(
                SnapshotField::part("scale", None),
                crate::check::extremum_scale(s.scale),
            )?;
            ExtremumMemory::restore(scale, None, s.state, SnapshotField::part("state", None))
        };
        restore(ExtremumSnapshot::deserialize(deserializer)?).map_err(D::Error::custom)
    }
}

impl<F: Float + Serialize, V: AsRef<[F]> + AsMut<[F]> + Serialize, const N: usize> Serialize
    for Spectrum<F, V, N>
{
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.snapshot().serialize(serializer)
    }
}

impl<'de, F, V, const N: usize> Deserialize<'de> for Spectrum<F, V, N>
where
    F: Float + Deserialize<'de>,
    V: AsRef<[F]> + AsMut<[F]> + Deserialize<'de>,
{
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        Spectrum::restore(SpectrumSnapshot::deserialize(deserializer)?).map_err(D::Error::custom)
    }
}

/// Values JSON cannot hold (NaN, ±∞), put into a snapshot in memory: the checks that a
/// binary format would meet.
#[cfg(test)]
mod tests {
    use super::*;
    extern crate std;
    use std::string::{String, ToString};
    use std::vec::Vec;

    type Snapshot = AnticipatorSnapshot<f64, Vec<f64>>;

    fn snapshot() -> Snapshot {
        let mut a = Params::new().build::<f64, _>(std::vec![0.0; 2]).unwrap();
        for t in 0..30 {
            let s = (t * 37 % 500) as f64;
            a.update(&[s, -s], if t % 7 == 0 { 1.0 } else { 0.0 })
                .unwrap();
        }
        serde_json::from_value(serde_json::to_value(&a).unwrap()).unwrap()
    }

    fn refused(edit: impl FnOnce(&mut Snapshot)) -> String {
        let mut s = snapshot();
        edit(&mut s);
        Anticipator::restore(s).unwrap_err().to_string()
    }

    #[test]
    fn the_unedited_snapshot_is_restored() {
        assert!(Anticipator::restore(snapshot()).is_ok());
    }

    #[test]
    fn refuses_a_nan_lead() {
        assert_eq!(
            refused(|s| s.desired.lead = f64::NAN),
            "snapshot field desired.lead = NaN: expected a finite number"
        );
    }

    #[test]
    fn refuses_an_infinite_lead() {
        assert_eq!(
            refused(|s| s.avoided.lead = f64::INFINITY),
            "snapshot field avoided.lead = inf: expected a finite number"
        );
    }

    #[test]
    fn refuses_an_infinite_mass() {
        assert_eq!(
            refused(|s| s.desired.mass = f64::INFINITY),
            "snapshot field desired.mass = inf: expected a finite number > 0"
        );
    }

    #[test]
    fn refuses_a_nan_mean_component() {
        assert_eq!(
            refused(|s| s.desired.mean[1] = f64::NAN),
            "snapshot field desired.mean[1] = NaN: expected a finite number"
        );
    }

    #[test]
    fn refuses_an_infinite_extremum_lead() {
        assert_eq!(
            refused(|s| s.desired_max.leads[0] = f64::NEG_INFINITY),
            "snapshot field desired_max.leads[0] = -inf: expected a finite number"
        );
    }

    #[test]
    fn refuses_a_nan_extremum_mass() {
        assert_eq!(
            refused(|s| s.avoided_max.masses[1] = f64::NAN),
            "snapshot field avoided_max.masses[1] = NaN: expected a finite number > 0"
        );
    }

    #[test]
    fn refuses_a_nan_extreme() {
        assert_eq!(
            refused(|s| s.avoided_min.values[1] = f64::NAN),
            "snapshot field avoided_min.values[1] = NaN: expected a finite number"
        );
    }

    #[test]
    fn refuses_a_nan_k() {
        assert_eq!(
            refused(|s| s.params.k = f64::NAN),
            "snapshot field params: invalid parameter k = NaN: expected a number > 0 (+∞ allowed)"
        );
    }

    #[test]
    fn refuses_a_nan_k_in_a_spectrum() {
        let s = Spectrum::new([1.0, 2.0], Forgetting::NONE, [0.0]).unwrap();
        let mut snap: SpectrumSnapshot<f64, [f64; 1], 2> =
            serde_json::from_value(serde_json::to_value(&s).unwrap()).unwrap();
        snap.ks[1] = Scale::Finite(f64::NAN);
        assert_eq!(
            Spectrum::restore(snap).unwrap_err().to_string(),
            "snapshot field ks[1]: invalid parameter k = NaN: expected a number (±∞ allowed), not NaN"
        );
    }
}
