//! The paper's controller as the Co-Simulation model `IntegralSMC` (FMI 2.0 and 3.0):
//! P, PI, PI with anti-windup, integral sliding-mode control (5)–(6) with and
//! without the realizable reference (19), and the sliding-mode observer
//! (25)–(29). Pure Rust; the C ABI lives in the `cdylib` crate beside it.
//!
//! In-process use (benchmarks, native closed loops):
//!
//! ```
//! use fmi_layer::{Model, NoLog};
//! use fmu_controller::{Controller, Feedback, Switching};
//!
//! let mut c = Controller::new(); // the table's start values
//! c.set_switching(Switching::Sat);
//! c.set_feedback(Feedback::Observer);
//! c.initialize(&mut NoLog).unwrap();
//! let h = 1e-5;
//! for k in 0..100 {
//!     let y = 0.0; // from the plant
//!     c.set_inputs(0.2, y, 0.0, 15.05e6, 15.05e6);
//!     let u = c.output_u(); // u_k, held over [t_k, t_k + h)
//!     assert!(u.abs() <= 0.02);
//!     c.do_step(k as f64 * h, h, &mut NoLog).unwrap();
//! }
//! ```

pub mod gains;
pub mod implicit;
pub mod laws;
pub mod model;
pub mod observer;
pub mod sensor;
pub mod yfilter;

pub use fmi_layer::memo::Tracked;
pub use gains::{Design, Gains};
pub use implicit::{Discretization, Hydraulics};
pub use laws::{AntiWindup, Law, Switching};
pub use model::{Controller, Feedback, INFO, Inputs, Params, State};
pub use observer::{ObserverParams, ObserverState};
