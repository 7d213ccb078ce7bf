//! Kinematic analysis: manipulability and ellipsoids (dissertation eqs. 24–30), and
//! Monte-Carlo reachable workspace (Figs. 18–20).

pub mod manipulability;
pub mod singularity;
pub mod workspace;
