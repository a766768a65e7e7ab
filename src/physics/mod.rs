//! Physical elements. Each computes forces only; none knows about time
//! stepping, FMI or files.

pub mod cable;
pub mod loading;
pub mod sphere;
