//! The wind: a power-law mean profile (paper eq. 13) plus von Kármán turbulence
//! (sum of sinusoids, frozen field).

pub mod mean;
pub mod schedule;
pub mod turbulence;
