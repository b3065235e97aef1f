//! User events of a simulation: a function g(t, θ, θ̇), the crossings that count, and what
//! to do at one.

use crate::integrate::{Direction, State};
use std::fmt;

/// Event function g(t, θ, θ̇): s, rad (or m), rad/s (or m/s) → any unit; an event is a
/// sign change.
pub type EventFunction = Box<dyn Fn(f64, f64, f64) -> f64 + Send + Sync>;

/// State map at an event: (t, \[θ⁻, θ̇⁻\]) → \[θ⁺, θ̇⁺\] (an impact law, for example).
pub type StateMap = Box<dyn Fn(f64, State) -> State + Send + Sync>;

/// What a simulation does when a [`UserEvent`] fires.
pub enum Handler {
    /// End the run at the event (the trajectory ends there, successfully).
    Stop,
    /// Record the event and carry on with the same state.
    Continue,
    /// Restart from the mapped state. The change of kinetic plus potential energy across
    /// the map is booked as energy lost at the event ([`EventHit::energy_lost`]).
    Map(StateMap),
}

impl fmt::Debug for Handler {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Handler::Stop => write!(f, "Stop"),
            Handler::Continue => write!(f, "Continue"),
            Handler::Map(_) => write!(f, "Map(..)"),
        }
    }
}

/// An event of a simulation: g(t, θ, θ̇) crossing zero in `direction`, and its [`Handler`].
///
/// # Example: stop when the crank has turned through π
/// ```
/// use linkdyn::integrate::Direction;
/// use linkdyn::simulate::{Handler, UserEvent};
/// let half_turn = UserEvent::new("half turn", Direction::Rising, |_t, theta, _omega| {
///     theta - std::f64::consts::PI
/// }, Handler::Stop);
/// assert_eq!(half_turn.name(), "half turn");
/// ```
pub struct UserEvent {
    name: String,
    function: EventFunction,
    direction: Direction,
    handler: Handler,
}

impl UserEvent {
    /// An event named `name` (for reports) with function `g` (t in s, θ, θ̇), counted on
    /// crossings in `direction`, handled by `handler`.
    pub fn new(
        name: &str,
        direction: Direction,
        g: impl Fn(f64, f64, f64) -> f64 + Send + Sync + 'static,
        handler: Handler,
    ) -> Self {
        Self {
            name: name.to_string(),
            function: Box::new(g),
            direction,
            handler,
        }
    }

    /// The event's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The crossings that count.
    pub fn direction(&self) -> Direction {
        self.direction
    }

    /// What happens when it fires.
    pub fn handler(&self) -> &Handler {
        &self.handler
    }

    /// g(t, θ, θ̇).
    pub fn value(&self, t: f64, theta: f64, omega: f64) -> f64 {
        (self.function)(t, theta, omega)
    }
}

impl fmt::Debug for UserEvent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("UserEvent")
            .field("name", &self.name)
            .field("direction", &self.direction)
            .field("handler", &self.handler)
            .finish_non_exhaustive()
    }
}

/// What a handler did, as recorded in an [`EventHit`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum HitAction {
    /// The run ended here.
    Stopped,
    /// The run went on with the same state.
    Continued,
    /// The run restarted from a mapped state.
    Mapped,
    /// The run switched to this phase with a mapped state ([`run_phases`](super::run_phases)).
    Switched(usize),
}

/// An event that fired during a simulation.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct EventHit {
    /// Index of the event in the order the events were added.
    pub index: usize,
    /// Its name.
    pub name: String,
    /// Time, s (located to the integrator's event tolerance, 1e-12 s by default).
    pub t: f64,
    /// State \[θ, θ̇\] at the event, before any map.
    pub before: State,
    /// State the run continued from (the mapped state for [`Handler::Map`]).
    pub after: State,
    /// What the handler did.
    pub action: HitAction,
    /// Kinetic plus potential energy before the map minus after it, J (0 unless mapped;
    /// negative if the map created energy).
    pub energy_lost: f64,
}
