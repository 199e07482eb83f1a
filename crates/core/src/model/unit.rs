//! The units of a model's channels, and those its report gives them in.

/// What a channel measures, which fixes its units.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// A rotation-vector component, rad (reported in degrees).
    Angle,
    /// Root height or sway, file length units.
    Length,
    /// Forward speed, file length units per second.
    Speed,
    /// Heading rate, rad/s (reported in degrees per second).
    AngularSpeed,
}

impl Unit {
    /// Factor from the channel's units to the report's.
    pub fn to_report(self) -> f64 {
        match self {
            Unit::Angle | Unit::AngularSpeed => 180.0 / std::f64::consts::PI,
            Unit::Length | Unit::Speed => 1.0,
        }
    }

    /// The report's unit name.
    pub fn report_name(self) -> &'static str {
        match self {
            Unit::Angle => "deg",
            Unit::Length => "length",
            Unit::Speed => "length/s",
            Unit::AngularSpeed => "deg/s",
        }
    }
}
