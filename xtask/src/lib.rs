//! The modex command line's library: the dissertation's experiments as functions that return
//! typed results (`reproduce`), the mission runner (`run`), controller tuning (`tune`), the 3-D viewer (`view`), sweeps, benches and the writers
//! and figures they share. `main.rs` is only the argument parsing.
//!
//! An experiment runs without touching the disk; its writer turns the typed result into the
//! output folder:
//!
//! ```no_run
//! use xtask::reproduce::{Budget, Config, kinematics, write};
//!
//! let config = Config::new(Budget::Quick)?;
//! let result = kinematics::run(&config)?;
//! assert!(result.max_abs_poe_minus_closed_form < 1e-12);
//! write(&result, std::path::Path::new("target/kinematics-example"), config.budget)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod bench;
pub mod bench_mujoco;
pub mod chromium;
pub mod eval;
pub mod figures;
pub mod output;
pub mod report;
pub mod reproduce;
pub mod robots;
pub mod run;
pub mod sweep;
pub mod tune;
pub mod view;
