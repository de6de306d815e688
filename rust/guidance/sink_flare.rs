//! The flare as ArduPlane's TECS flies it: on a sink-rate demand from the observed height
//! (the rangefinder's, here the measured height above the ground plane), not on a height
//! profile over the ground (`docs/landing.md`; ArduPlane's `TECS_LAND_SINK`).
//!
//! The demand is the exponential flare of [`crate::guidance::landing`] written as a
//! function of the height itself: with the flare's τ, h0 = τ ḣ_TD and entry ground speed
//! V_e,
//!
//! ```text
//! ḣ_c(h) = −(V_x / V_e) (max(h, 0) + h0) / τ,
//! ```
//!
//! equal to the glide path's sink at flare entry and to the touchdown sink ḣ_TD at h = 0.
//! Scaled by V_x/V_e like the path, it keeps the flare's ground length in a head- or
//! tailwind. A gust that lifts the wing raises the demanded sink at once; a path over the
//! ground would instead ask for the height back at the path's own rate.
//!
//! **Floating.** A wing with energy to spare floats over the ground at the gentle sink of
//! the flare's end. In light turbulence the X8 has energy to spare: at idle on the
//! realistic plant it steepens its 3° path by only 1.8°, and the lift's response to the
//! vertical gusts pushes it on (Phillips' gust propulsion; ½ρS C_Lα σ_w² / (m g), a rough
//! estimate, is about 2° of path near the ground), so it reaches the flare at the gust
//! additive's speed or faster. ArduPlane answers with `TECS_LAND_SRC`, a sink demand that grows with the
//! distance flown past the land point. Here the demand is at least the sink that reaches the
//! ground at the end of the touchdown zone x_z at the current ground speed, but never more
//! than the sink a touchdown may have ḣ_z:
//!
//! ```text
//! ḣ_c = max(min(ḣ_flare, −h V_x / (x_z − x)), −ḣ_z),
//! ```
//!
//! gentler than the flare's law until the wing is late.

use crate::control::commands::{Commands, FlightMode};
use crate::control::Flight;
use crate::guidance::landing::Flare;

/// Where the wing is to be on the ground: the touchdown zone's end x_z (m past the aim
/// point) and the largest sink ḣ_z a touchdown may have (m/s, positive).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TouchdownZone {
    /// x_z, m.
    pub end: f64,
    /// ḣ_z, m/s.
    pub sink: f64,
}

/// The sink-rate demand ḣ_c (negative: descending) at the measured flight, m/s (module
/// docs).
#[inline]
pub fn sink_demand(flare: &Flare, f: &Flight, zone: &TouchdownZone) -> f64 {
    let (h, vx) = (f.h.max(0.0), f.vx.max(0.0));
    let flare_law = -(vx / flare.v_entry) * (h + flare.h0) / flare.tau;
    let before_zone_end = -h * vx / (zone.end - f.x).max(f64::MIN_POSITIVE);
    flare_law.min(before_zone_end).max(-zone.sink.max(flare.h0 / flare.tau))
}

/// `commands` with the flare flown on the sink-rate demand: in [`FlightMode::Flare`] the
/// climb rate is [`sink_demand`] and the altitude the measured height (no height error);
/// any other phase is left as it is.
pub fn on_sink_rate(commands: Commands, flare: Option<&Flare>, f: &Flight, zone: &TouchdownZone) -> Commands {
    match flare {
        Some(fl) if commands.mode == FlightMode::Flare => Commands {
            altitude: f.h,
            climb_rate: sink_demand(fl, f, zone),
            ..commands
        },
        _ => commands,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::landing::{LandingConfig, LandingGuidance};
    use approx::assert_relative_eq;

    /// The demand meets the glide path's sink at flare entry and the touchdown sink on the
    /// ground, and grows with the height: a wing lifted by a gust is asked to sink faster.
    #[test]
    fn the_sink_demand_runs_from_the_glide_path_to_the_touchdown_sink() {
        let config = LandingConfig::default();
        let mut g = LandingGuidance::new(config).unwrap();
        let v = config.approach_speed * config.glide_slope.cos();
        let entry = Flight {
            x: -40.0,
            h: config.flare_height,
            vx: v,
            ..Flight::default()
        };
        let at_entry = g.update(&entry);
        assert_eq!(at_entry.mode, FlightMode::Flare);
        let fl = *g.flare().unwrap();
        let zone = TouchdownZone { end: 15.0, sink: 1.0 };
        let c = on_sink_rate(at_entry, Some(&fl), &entry, &zone);
        assert_relative_eq!(c.climb_rate, -v * config.glide_slope.tan(), epsilon = 1e-9);
        assert_eq!(c.altitude, entry.h);
        let ground = Flight { h: 0.0, ..entry };
        assert_relative_eq!(
            sink_demand(&fl, &ground, &zone),
            -config.touchdown_sink,
            epsilon = 1e-12
        );
        let lifted = Flight { h: 1.5, ..entry };
        let low = Flight { h: 0.5, ..entry };
        assert!(sink_demand(&fl, &lifted, &zone) < sink_demand(&fl, &low, &zone));
        // Floating late over the zone: the sink that reaches the ground at its end, but never
        // more than a touchdown may have.
        let late = Flight {
            x: 10.0,
            h: 0.3,
            ..entry
        };
        assert_relative_eq!(sink_demand(&fl, &late, &zone), -0.3 * v / 5.0, epsilon = 1e-12);
        let later = Flight { x: 14.0, ..late };
        assert_relative_eq!(sink_demand(&fl, &later, &zone), -zone.sink, epsilon = 1e-12);
        // Before the flare the commands pass unchanged.
        let mut g = LandingGuidance::new(config).unwrap();
        let high = Flight { h: 10.0, ..entry };
        let approach = g.update(&high);
        assert_eq!(on_sink_rate(approach, Some(&fl), &high, &zone), approach);
    }
}
