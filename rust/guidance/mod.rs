//! Guidance: what the autopilot should fly, from where the aircraft is.
//!
//! - [`path`]: straight-line and orbit following by vector fields (Beard & McLain ch. 10).
//! - [`landing`]: glide slope to the aim point, exponential flare with throttle cut, and the
//!   crosswind strategy (see that module for why the Zagi cannot decrab).
//! - [`sink_flare`]: the flare on a sink-rate demand from the observed height, as the TECS
//!   reference policy flies it.
//! - [`touchdown`]: ground-contact detection at the interpolated instant and the touchdown
//!   verdict of `docs/landing.md` (a pure function the RL environment reuses).
//!
//! Everything works in the runway frame of [`Runway`](crate::control::flight::Runway) (x along, y right, h up), on the
//! measured [`crate::control::Flight`], and returns [`crate::control::commands::Commands`].

pub mod landing;
pub mod path;
pub mod sink_flare;
pub mod touchdown;
