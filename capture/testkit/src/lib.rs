//! Test tooling that the product does not ship: the one seeded generator every test, benchmark and
//! report uses ([`Rng`]), the counting allocator of the memory tests ([`alloc::CountingAlloc`]), and the ground-truth materials ([`materials`], feature `materials`) that the
//! accuracy report and the tests measure captures against.

pub mod alloc;
#[cfg(feature = "materials")]
pub mod materials;
mod rng;

pub use rng::Rng;
