//! What a planner kind says of itself: its name, the configuration keys it takes and
//! what it needs of an episode (OMPL's planner `ParamSet` names and `PlannerSpecs`),
//! so that a runner can check a configuration, list the kinds and choose scenes for
//! them without a special case per planner. Each planner's module declares its own
//! [`Description`]; [`DESCRIPTIONS`] lists the built-in ones. [`Kind`] is what a
//! kind is (its description, configuration type, validation and how it is built from
//! a [`Problem`]), for the built-in kinds and for any from outside the crate, which a
//! flight holds as a [`CustomChoice`].

use std::fmt;
use std::sync::Arc;

use geometry::Pose;
use sensor::{SensorConfig, World};

use crate::flight::Vehicle;
use crate::interface::Planner;

/// Everything a planner is built from for one episode: the vehicle, the sensor it
/// reads, the start and goal poses, and the world (which only the map-knowing
/// references may look at: [`Needs::knows_map`]).
#[derive(Clone, Copy)]
pub struct Problem<'w> {
    /// The true world.
    pub world: &'w World,
    /// The vehicle.
    pub vehicle: Vehicle,
    /// The sensor it reads (with its own fan, if it has one).
    pub sensor: SensorConfig,
    /// Start pose.
    pub start: Pose,
    /// Goal pose.
    pub goal: Pose,
}

/// A planner kind: its description, its configuration type (the keys an experiment
/// file gives it), how that is checked and how a planner is built from it. The
/// built-in kinds implement it ([`crate::OnlineKind`], [`crate::BugKind`], ...), and so
/// does a kind from outside the crate, which a runner flies like a built-in one
/// ([`crate::PlannerChoice::Custom`]); `runner::registry::Registry::with` makes any
/// kind a `kind` of experiment files, its configuration read from the planner's own
/// keys.
pub trait Kind: Send + Sync + 'static {
    /// Its configuration, as an experiment file writes it.
    type Config: fmt::Debug + Send + Sync + 'static;
    /// Its name, keys and needs.
    const DESCRIPTION: Description;
    /// Checks a configuration against the sensor it will read.
    ///
    /// # Errors
    /// Why it is refused, in words (reported with the kind's name and the file's line).
    fn validate(config: &Self::Config, sensor: &SensorConfig) -> Result<(), String> {
        let _ = (config, sensor);
        Ok(())
    }
    /// The planner for one episode (the configuration has been validated).
    fn build<'w>(config: &Self::Config, problem: &Problem<'w>) -> Box<dyn Planner + 'w>;
    /// The flight configuration's planner: a kind from outside the crate is a
    /// [`crate::PlannerChoice::Custom`] (the default); a built-in kind its own variant,
    /// whose errors name the field they concern.
    fn choice(config: Self::Config) -> crate::PlannerChoice
    where
        Self: Sized,
    {
        crate::PlannerChoice::Custom(CustomChoice::new::<Self>(config))
    }
}

/// [`Kind`] for a built-in kind whose configuration becomes its own
/// [`crate::PlannerChoice`] variant: checked and built through that variant.
macro_rules! builtin_kind {
    ($(#[$doc:meta])* $kind:ident, $config:ty, $description:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub struct $kind;

        impl $crate::describe::Kind for $kind {
            type Config = $config;
            const DESCRIPTION: $crate::describe::Description = $description;

            fn validate(config: &$config, sensor: &::sensor::SensorConfig) -> Result<(), String> {
                Self::choice(*config).validate(sensor).map_err(|e| e.to_string())
            }

            fn build<'w>(
                config: &$config,
                problem: &$crate::describe::Problem<'w>,
            ) -> Box<dyn $crate::Planner + 'w> {
                Self::choice(*config).build(problem)
            }

            fn choice(config: $config) -> $crate::PlannerChoice {
                config.into()
            }
        }
    };
}
pub(crate) use builtin_kind;

/// A configured planner of a [`Kind`], type-erased so that it can sit in a
/// [`crate::PlannerChoice`]. Two are equal when they are the same configuration (one
/// `Arc`).
#[derive(Clone)]
pub struct CustomChoice(Arc<dyn Erased>);

impl CustomChoice {
    /// A planner of kind `K` with `config`.
    pub fn new<K: Kind>(config: K::Config) -> CustomChoice {
        CustomChoice(Arc::new(Configured::<K> { config }))
    }

    /// Its kind's description.
    pub fn description(&self) -> &'static Description {
        self.0.description()
    }

    /// Checks it against `sensor`.
    ///
    /// # Errors
    /// [`crate::ConfigError::Params`] with the kind's reason.
    pub fn validate(&self, sensor: &SensorConfig) -> Result<(), crate::ConfigError> {
        self.0.validate(sensor).map_err(|message| crate::ConfigError::Params { kind: self.description().name, message })
    }

    /// The planner for one episode.
    pub fn build<'w>(&self, problem: &Problem<'w>) -> Box<dyn Planner + 'w> {
        self.0.build(problem)
    }
}

impl PartialEq for CustomChoice {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl fmt::Debug for CustomChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}(", self.description().name)?;
        self.0.fmt_config(f)?;
        write!(f, ")")
    }
}

trait Erased: Send + Sync {
    fn description(&self) -> &'static Description;
    fn validate(&self, sensor: &SensorConfig) -> Result<(), String>;
    fn build<'w>(&self, problem: &Problem<'w>) -> Box<dyn Planner + 'w>;
    fn fmt_config(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result;
}

struct Configured<K: Kind> {
    config: K::Config,
}

impl<K: Kind> Erased for Configured<K> {
    fn description(&self) -> &'static Description {
        &K::DESCRIPTION
    }
    fn validate(&self, sensor: &SensorConfig) -> Result<(), String> {
        K::validate(&self.config, sensor)
    }
    fn build<'w>(&self, problem: &Problem<'w>) -> Box<dyn Planner + 'w> {
        K::build(&self.config, problem)
    }
    fn fmt_config(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(&self.config, f)
    }
}

/// One configuration key of a planner kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Key {
    /// As written in an experiment file.
    pub name: &'static str,
    /// Its unit (empty: none).
    pub unit: &'static str,
    /// What it sets, in a few words.
    pub what: &'static str,
}

/// What a planner kind needs of an episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Needs {
    /// It reads the sensor (what its [`Planner::senses`] answers; the flight loop asks
    /// the planner, this says it to a runner before one is built).
    pub senses: bool,
    /// It is given the true map (a reference, not a sensing planner).
    pub knows_map: bool,
    /// It can read range rates (with the configuration that uses them).
    pub range_rates: bool,
    /// It can fly among moving obstacles (a planner on a static map cannot).
    pub moving: bool,
}

/// A planner kind: its name in experiment files, a line on what it is, its keys
/// (besides `name` and `kind`, which every kind takes) and its needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Description {
    /// The `kind` of experiment files.
    pub name: &'static str,
    /// What it is, in one line.
    pub summary: &'static str,
    /// The keys it takes besides `name` and `kind`.
    pub keys: &'static [Key],
    /// What it needs.
    pub needs: Needs,
}

impl Description {
    /// The key called `name`, if this kind takes it (`name` and `kind` included).
    pub fn key(&self, name: &str) -> Option<&Key> {
        COMMON_KEYS.iter().chain(self.keys).find(|k| k.name == name)
    }

    /// Every key's name, `name` and `kind` first.
    pub fn key_names(&self) -> impl Iterator<Item = &'static str> + '_ {
        COMMON_KEYS.iter().chain(self.keys).map(|k| k.name)
    }
}

/// The keys every kind takes.
pub const COMMON_KEYS: &[Key] = &[
    Key { name: "name", unit: "", what: "label in the CSV and legends (default: the kind)" },
    Key { name: "kind", unit: "", what: "which planner" },
];

/// `D_safe`: hits this close are detections.
pub const SAFE_DISTANCE: Key = Key { name: "safe_distance", unit: "m", what: "hits this close are acted on" };
/// The planner's own ray count.
pub const RAYS: Key = Key { name: "rays", unit: "", what: "its sensor's rays, in place of sensor.rays" };
/// The planner's own fan width.
pub const FIELD_OF_VIEW: Key =
    Key { name: "field_of_view", unit: "rad", what: "its fan's width, in place of sensor.field_of_view" };
/// Whether its sensor reports range rates.
pub const RANGE_RATE: Key =
    Key { name: "range_rate", unit: "", what: "its sensor reports range rates, in place of sensor.range_rate" };
/// Inflation of what it avoids.
pub const CLEARANCE: Key = Key { name: "clearance", unit: "m", what: "inflation of what it avoids" };
/// A grid's cell size.
pub const RESOLUTION: Key = Key { name: "resolution", unit: "m", what: "occupancy grid cell size" };
/// A search's effort.
pub const NODE_LIMIT: Key = Key { name: "node_limit", unit: "", what: "poses one hybrid A* search may expand" };
/// The `known_grid` reference's node limit: 0 stands for the lattice's size.
pub const LATTICE_NODE_LIMIT: Key = Key {
    name: "node_limit",
    unit: "",
    what: "poses one hybrid A* search may expand (0: the raster's cells times the headings)",
};

/// Every built-in kind, in the order `runner kinds` lists them.
pub const DESCRIPTIONS: &[&Description] = &[
    &<crate::OnlineKind as Kind>::DESCRIPTION,
    &<crate::FixedKind as Kind>::DESCRIPTION,
    &<crate::KnownKind as Kind>::DESCRIPTION,
    &<crate::BugKind as Kind>::DESCRIPTION,
    &<crate::GridKind as Kind>::DESCRIPTION,
    &<crate::KnownGridKind as Kind>::DESCRIPTION,
    &<crate::DirectKind as Kind>::DESCRIPTION,
    &<crate::VoKind as Kind>::DESCRIPTION,
    &<crate::SafeKind as Kind>::DESCRIPTION,
];

/// The built-in kind called `name`.
pub fn description(name: &str) -> Option<&'static Description> {
    DESCRIPTIONS.iter().copied().find(|d| d.name == name)
}

/// The kinds that take the key `key`, by name.
pub fn kinds_taking(key: &str) -> impl Iterator<Item = &'static str> + '_ {
    DESCRIPTIONS.iter().filter(move |d| d.keys.iter().any(|k| k.name == key)).map(|d| d.name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_keys_are_unique() {
        for (i, d) in DESCRIPTIONS.iter().enumerate() {
            assert!(DESCRIPTIONS[..i].iter().all(|e| e.name != d.name), "{} twice", d.name);
            let names: Vec<&str> = d.key_names().collect();
            for (j, n) in names.iter().enumerate() {
                assert!(!names[..j].contains(n), "{}: key {n} twice", d.name);
            }
            assert_eq!(description(d.name), Some(*d));
        }
        assert_eq!(kinds_taking("standoff").collect::<Vec<_>>(), ["bug"]);
        assert!(description("online").unwrap().key("horizon").is_none());
    }
}
