//! State and its evolution: the world (struct-of-arrays), neighbour lists, integrators,
//! initial placement and the seeded generator.

pub mod bits;
pub mod checkpoint;
pub mod contact_events;
pub mod fixed;
pub mod init;
pub mod integrate;
pub mod neighbors;
mod pair_filter;
mod pair_kernel;
pub mod rng;
pub mod simd;
pub mod strip;
pub mod trig;
pub mod world;

pub use world::World;
