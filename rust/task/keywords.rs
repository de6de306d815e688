//! The landing task's keyword arguments (the env's `ZagiLanding-v0(**keywords)`), declared
//! once: their names ([`KEYWORDS`]), how each is read from a plain value
//! ([`TaskOptions::set`]), how a configuration writes each back
//! ([`TaskConfig::keyword_values`]) and the env's defaults ([`keyword_defaults`]).
//!
//! Plain values are TOML's data model (strings, numbers, booleans, arrays, tables): the
//! bindings turn Python values into them and back, so one new keyword is one line in
//! each of the three `match`es below, one field of [`TaskOptions`] and [`TaskConfig`], and
//! its line in the stub and the env's docstring (a test checks that those name the same
//! keywords).

use toml::Value;

use crate::dynamics::actuators::ActuatorConfig;
use crate::dynamics::params::Airframe;
use crate::dynamics::sensors::SensorFaults;
use crate::dynamics::wind::GustModel;
use crate::error::{Error, Result};
use crate::task::config::{TaskConfig, TaskOptions};
use crate::task::plant::{Plant, SIDESLIP_LIMIT};
use crate::task::randomize::Randomization;
use crate::task::reward_weights::RewardWeights;

/// The keywords a plant preset sets (and each overrides).
pub const PLANT_ITEMS: [&str; 6] = [
    "actuators",
    "rotational_gusts",
    "deflection_drag",
    "sensors",
    "action_delay",
    "sideslip_limit",
];

/// The task's keywords, in the order the env documents them.
pub const KEYWORDS: [&str; 22] = [
    "turbulence",
    "gust_model",
    "wind_speed",
    "wind_direction",
    "glide_slope",
    "approach_speed",
    "dispersion",
    "start_distance",
    "control_rate",
    "substeps",
    "airframe",
    "plant",
    "actuators",
    "rotational_gusts",
    "deflection_drag",
    "sensors",
    "action_delay",
    "sideslip_limit",
    "randomize",
    "action_penalty",
    "reward_weights",
    "sensor_faults",
];

/// What kind of value `value` is, for error messages.
fn kind(value: &Value) -> String {
    match value {
        Value::String(s) => format!("the string {s:?}"),
        Value::Table(_) => "a table".into(),
        other => other.to_string(),
    }
}

fn wrong(name: &str, expected: &str, value: &Value) -> Error {
    Error::invalid(name, format!("must be {expected}, got {}", kind(value)))
}

fn text<'a>(name: &str, value: &'a Value) -> Result<&'a str> {
    value.as_str().ok_or_else(|| wrong(name, "a string", value))
}

fn number(name: &str, value: &Value) -> Result<f64> {
    match value {
        Value::Float(x) => Ok(*x),
        Value::Integer(i) => Ok(*i as f64),
        other => Err(wrong(name, "a number", other)),
    }
}

fn whole(name: &str, value: &Value) -> Result<usize> {
    match value {
        Value::Integer(i) if *i >= 0 => Ok(*i as usize),
        other => Err(wrong(name, "a non-negative integer", other)),
    }
}

fn flag(name: &str, value: &Value) -> Result<bool> {
    value.as_bool().ok_or_else(|| wrong(name, "True or False", value))
}

fn pair(name: &str, value: &Value) -> Result<(f64, f64)> {
    match value.as_array().map(Vec::as_slice) {
        Some([lo, hi]) => Ok((number(name, lo)?, number(name, hi)?)),
        _ => Err(wrong(name, "a (min, max) pair of numbers", value)),
    }
}

/// A table of numbers by field over `base`, each set with `set` (which names an unknown
/// field); a bad entry is an error naming `name.<field>`.
fn fields<T>(name: &str, value: &Value, mut base: T, set: fn(&mut T, &str, f64) -> Result<()>) -> Result<T> {
    let table = value
        .as_table()
        .ok_or_else(|| wrong(name, "a dict of numbers by field", value))?;
    for (key, item) in table {
        set(&mut base, key, number(&format!("{name}.{key}"), item)?)?;
    }
    Ok(base)
}

/// False (`None`), True (`defaults`) or a table of numbers over `defaults`.
fn flag_or_fields<T>(
    name: &str,
    value: &Value,
    defaults: fn() -> T,
    set: fn(&mut T, &str, f64) -> Result<()>,
) -> Result<Option<T>> {
    match value {
        Value::Boolean(on) => Ok(on.then(defaults)),
        Value::Table(_) => fields(name, value, defaults(), set).map(Some),
        other => Err(wrong(name, "True, False or a dict of numbers by field", other)),
    }
}

/// A shipped airframe's name or a table of every airframe field.
fn airframe(value: &Value) -> Result<Airframe> {
    match value {
        Value::String(name) => Airframe::named(name),
        Value::Table(table) => Airframe::from_toml_str(&toml::to_string(table).expect("a table serializes")),
        other => Err(wrong("airframe", "a shipped airframe's name or a zagi.Airframe", other)),
    }
}

impl TaskOptions {
    /// Sets keyword `name` from a plain value; an unknown name, or a value of the wrong
    /// kind, is an error naming the keyword (ranges are checked by [`TaskOptions::build`]).
    pub fn set(&mut self, name: &str, value: &Value) -> Result<()> {
        match name {
            "turbulence" => self.turbulence = Some(text(name, value)?.parse()?),
            "gust_model" => {
                let model = text(name, value)?.parse::<GustModel>();
                self.gust_model = Some(model.map_err(|e| Error::invalid(name, e.to_string()))?);
            }
            "wind_speed" => self.wind_speed = Some(pair(name, value)?),
            "wind_direction" => self.wind_direction = Some(pair(name, value)?),
            "glide_slope" => self.glide_slope = Some(number(name, value)?),
            "approach_speed" => self.approach_speed = Some(number(name, value)?),
            "dispersion" => self.dispersion = Some(number(name, value)?),
            "start_distance" => self.start_distance = Some(number(name, value)?),
            "control_rate" => self.control_rate = Some(number(name, value)?),
            "substeps" => self.substeps = Some(whole(name, value)?),
            "airframe" => self.airframe = Some(airframe(value)?),
            "plant" => self.plant = Some(text(name, value)?.parse::<Plant>()?),
            "actuators" => {
                let set = ActuatorConfig::set;
                self.actuators = Some(flag_or_fields(name, value, ActuatorConfig::pyfly, set)?);
            }
            "rotational_gusts" => self.rotational_gusts = Some(flag(name, value)?),
            "deflection_drag" => self.deflection_drag = Some(text(name, value)?.parse()?),
            "sensors" => self.sensors = Some(text(name, value)?.parse()?),
            "action_delay" => self.action_delay = Some(whole(name, value)?),
            "sideslip_limit" => {
                self.sideslip_limit = Some(match value {
                    Value::Boolean(on) => on.then_some(SIDESLIP_LIMIT),
                    other => Some(number(name, other).map_err(|_| wrong(name, "True, False or radians", other))?),
                })
            }
            "randomize" => {
                let set = Randomization::set;
                self.randomize = flag_or_fields(name, value, Randomization::default, set)?;
            }
            "action_penalty" => self.action_penalty = Some(number(name, value)?),
            "reward_weights" => {
                let set = RewardWeights::set;
                self.reward_weights = Some(fields(name, value, RewardWeights::default(), set)?);
            }
            "sensor_faults" => {
                let set = SensorFaults::set;
                self.sensor_faults = Some(fields(name, value, SensorFaults::default(), set)?);
            }
            _ => {
                return Err(Error::invalid(
                    name,
                    format!("unknown keyword; expected one of {}", KEYWORDS.join(", ")),
                ))
            }
        }
        Ok(())
    }
}

/// Numbers by name as a table.
fn table(pairs: &[(&str, f64)]) -> Value {
    Value::Table(pairs.iter().map(|(k, v)| (k.to_string(), Value::Float(*v))).collect())
}

fn array(pair: (f64, f64)) -> Value {
    Value::Array(vec![Value::Float(pair.0), Value::Float(pair.1)])
}

impl TaskConfig {
    /// Every keyword's value but `plant`'s, in [`KEYWORDS`] order, as the plain value that
    /// sets it again (`None` for randomization off; the airframe as a table of its fields).
    /// A configuration holds the preset's items, not the preset's name.
    pub fn keyword_values(&self) -> Vec<(&'static str, Option<Value>)> {
        let p = &self.plant;
        KEYWORDS
            .iter()
            .filter(|&&name| name != "plant")
            .map(|&name| {
                let value = match name {
                    "turbulence" => Value::String(self.turbulence.name().into()),
                    "gust_model" => Value::String(self.gust_model.name().into()),
                    "wind_speed" => array(self.wind_speed),
                    "wind_direction" => array(self.wind_direction),
                    "glide_slope" => Value::Float(self.glide_slope),
                    "approach_speed" => Value::Float(self.approach_speed),
                    "dispersion" => Value::Float(self.dispersion),
                    "start_distance" => Value::Float(self.start_distance),
                    "control_rate" => Value::Float(self.control_rate),
                    "substeps" => Value::Integer(self.substeps as i64),
                    "airframe" => Value::try_from(&self.airframe).expect("an airframe is a table"),
                    "actuators" => p.actuators.map_or(Value::Boolean(false), |a| table(&a.values())),
                    "rotational_gusts" => Value::Boolean(p.rotational_gusts),
                    "deflection_drag" => Value::String(self.airframe.deflection_drag.name().into()),
                    "sensors" => Value::String(p.sensors.name().into()),
                    "action_delay" => Value::Integer(p.action_delay as i64),
                    "sideslip_limit" => p.sideslip_limit.map_or(Value::Boolean(false), Value::Float),
                    "randomize" => return (name, self.randomize.as_ref().map(|r| table(&r.values()))),
                    "action_penalty" => Value::Float(self.reward_weights.action_change),
                    "reward_weights" => table(&self.reward_weights.values()),
                    "sensor_faults" => table(&self.sensor_faults.values()),
                    other => unreachable!("keyword {other} has no value"),
                };
                (name, Some(value))
            })
            .collect()
    }
}

/// The env's keyword defaults, in [`KEYWORDS`] order: the default task's values, with
/// `None` where the default is derived or the preset's: `substeps` (from the control
/// rate), `airframe` (the Zagi), `glide_slope` and `approach_speed` (from the airframe),
/// the plant items (the preset's) and `randomize` (off); `plant` is the realistic preset.
pub fn keyword_defaults() -> Vec<(&'static str, Option<Value>)> {
    let mut values = TaskConfig::default().keyword_values();
    values.insert(
        KEYWORDS.iter().position(|&k| k == "plant").expect("plant is a keyword"),
        ("plant", Some(Value::String(Plant::Realistic.name().into()))),
    );
    const DERIVED: [&str; 4] = ["substeps", "airframe", "glide_slope", "approach_speed"];
    values
        .into_iter()
        .map(|(name, value)| {
            if DERIVED.contains(&name) || PLANT_ITEMS.contains(&name) {
                (name, None)
            } else {
                (name, value)
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::field_of;

    /// The configuration that `pairs` of keywords set.
    fn built(pairs: Vec<(&str, Option<Value>)>) -> TaskConfig {
        let mut options = TaskOptions::default();
        for (name, value) in pairs {
            if let Some(value) = value {
                options.set(name, &value).unwrap();
            }
        }
        options.build().unwrap()
    }

    /// Every keyword a configuration writes sets the same configuration again.
    #[test]
    fn keyword_values_round_trip() {
        let config = built(vec![
            ("randomize", Some(Value::Boolean(true))),
            ("sideslip_limit", Some(Value::Float(0.3))),
            ("substeps", Some(Value::Integer(4))),
        ]);
        assert_eq!(built(config.keyword_values()), config);
        let faulty = built(vec![
            ("sensors", Some(Value::String("ekf".into()))),
            (
                "sensor_faults",
                Some(table(&[("gnss_outage", 5.0), ("range_spike_rate", 0.1)])),
            ),
        ]);
        assert_eq!(faulty.sensor_faults.gnss_outage, 5.0);
        assert_eq!(built(faulty.keyword_values()), faulty);
        let x8 = built(vec![("airframe", Some(Value::String("x8".into())))]);
        assert_eq!(built(x8.keyword_values()), x8);
        let names: Vec<&str> = config.keyword_values().iter().map(|(n, _)| *n).collect();
        let all_but_plant: Vec<&str> = KEYWORDS.into_iter().filter(|&k| k != "plant").collect();
        assert_eq!(names, all_but_plant);
    }

    #[test]
    fn bad_keywords_are_named() {
        let mut o = TaskOptions::default();
        let cases = [
            ("glideslope", Value::Float(0.1), "glideslope"),
            ("turbulence", Value::Float(1.0), "turbulence"),
            ("wind_speed", Value::Array(vec![Value::Float(1.0)]), "wind_speed"),
            ("substeps", Value::Integer(-1), "substeps"),
            ("actuators", Value::String("fast".into()), "actuators"),
            ("reward_weights", table(&[("heigth", 1.0)]), "reward_weights.heigth"),
            ("airframe", Value::String("cessna".into()), "airframe"),
            ("sensor_faults", table(&[("pitot", 1.0)]), "sensor_faults.pitot"),
            ("sensor_faults", Value::Float(1.0), "sensor_faults"),
        ];
        for (name, value, field) in cases {
            assert_eq!(field_of(o.set(name, &value).unwrap_err()), field, "{name}");
        }
    }

    #[test]
    fn defaults_name_every_keyword_and_leave_the_derived_ones_open() {
        let defaults = keyword_defaults();
        assert_eq!(defaults.iter().map(|(n, _)| *n).collect::<Vec<_>>(), KEYWORDS);
        let get = |k: &str| defaults.iter().find(|(n, _)| *n == k).unwrap().1.clone();
        assert_eq!(get("approach_speed"), None);
        assert_eq!(get("plant"), Some(Value::String("realistic".into())));
        assert_eq!(get("turbulence"), Some(Value::String("light".into())));
    }
}
