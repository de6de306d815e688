//! What guidance asks the autopilot to fly: [`Commands`] and the flight phase.

/// Flight phase named by the guidance (recorded in time series).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FlightMode {
    /// Straight path following at constant altitude.
    #[default]
    Cruise,
    /// Orbit following.
    Orbit,
    /// Glide-slope approach.
    Approach,
    /// Flare (throttle cut).
    Flare,
}

impl FlightMode {
    /// Lower-case name.
    pub fn name(&self) -> &'static str {
        match self {
            FlightMode::Cruise => "cruise",
            FlightMode::Orbit => "orbit",
            FlightMode::Approach => "approach",
            FlightMode::Flare => "flare",
        }
    }
}

/// What guidance asks the autopilot to fly.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Commands {
    /// Course χ_c (runway frame), rad.
    pub course: f64,
    /// Course-rate feed-forward χ̇_c, rad/s.
    pub course_rate: f64,
    /// Altitude h_c, m.
    pub altitude: f64,
    /// Climb-rate feed-forward ḣ_c, m/s (the rate of change of h_c).
    pub climb_rate: f64,
    /// Airspeed V_c, m/s.
    pub airspeed: f64,
    /// Throttle cut (flare): δt = 0 and the airspeed loop is idle.
    pub throttle_cut: bool,
    /// Roll limit |φ_c| ≤ roll_limit, rad.
    pub roll_limit: f64,
    /// Lower pitch-command limit, rad.
    pub pitch_min: f64,
    /// Upper pitch-command limit, rad.
    pub pitch_max: f64,
    /// Flight phase.
    pub mode: FlightMode,
    /// A straight path to hold by its cross-track error (the lateral law then regulates
    /// the error itself; without it, the law tracks `course`).
    pub path: Option<PathTrack>,
}

/// A straight path as the lateral law sees it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PathTrack {
    /// Course of the path χ_q (runway frame), rad.
    pub course: f64,
    /// Cross-track error e_y (positive right of the path), m.
    pub cross_track: f64,
}

impl Commands {
    /// Straight and level on course `course` at `altitude` and `airspeed`, with the default
    /// limits (±30° roll, −15…+20° pitch).
    pub fn hold(course: f64, altitude: f64, airspeed: f64) -> Commands {
        Commands {
            course,
            course_rate: 0.0,
            altitude,
            climb_rate: 0.0,
            airspeed,
            throttle_cut: false,
            roll_limit: 30f64.to_radians(),
            pitch_min: -15f64.to_radians(),
            pitch_max: 20f64.to_radians(),
            mode: FlightMode::Cruise,
            path: None,
        }
    }
}
