//! Zonotopes of any dimension and the set operations reachguard needs, all sound
//! under floating-point rounding.
//!
//! A zonotope `Z = (c, G) = { c + Σᵢ βᵢ gᵢ : βᵢ ∈ [-1, 1] }` (Girard 2005,
//! *Reachability of uncertain linear systems using zonotopes*; Althoff's thesis,
//! *Reachability analysis and its application to the safety assessment of
//! autonomous cars*, TU München 2010; the CORA toolbox) is stored with `f64`
//! center and generators, taken as exact. [`Zonotope<D>`] is generic over the
//! dimension: 2-D and 3-D error systems, 3-D link sets, 12-D joint states.
//!
//! **Soundness.** Every operation returns a set that contains the exact real
//! result. Numbers are computed as outward-rounded intervals (exact sums and
//! power-of-two scalings are not widened); the midpoints become the new data and
//! the radii an axis-aligned box of extra generators, only where nonzero, merged
//! into an existing axis-aligned generator when there is one. Tests that decide
//! something (support bounds, margins, separations, containment) evaluate with
//! outward rounding, so a decision is never wrong because of rounding: when in
//! doubt they answer "undecided" / "may intersect". Operations whose result
//! overflows `f64` return [`ZonotopeError::Overflow`] instead of a wrong set.
//!
//! Files (private modules, re-exported here):
//! * `zonotope` — the type, constructors (center + generators, box, point),
//!   accessors, translation, negation, Minkowski sum, interval hull, support
//!   function (sound upper and lower bounds), serde;
//! * `linear_map` — `M·Z` and `M·Z + b` for `M ∈ R^{E×D}`;
//! * `interval_map` — `[M]·Z` for an interval matrix (Althoff's midpoint-radius
//!   enclosure);
//! * `reduce` — Girard's order reduction;
//! * `enclose` — convex-hull enclosure of two zonotopes (CORA `enclose`);
//! * `halfspace` — zonotope vs `{x : nᵀx >= d}`, the light-curtain test
//!   (Pereira & Althoff 2015, eq. 7): margin as a sound lower bound;
//! * `contains` — exact point containment in 2-D and 3-D (three-valued), facet
//!   normals from generator cross products, degenerate cases included;
//! * `intersect` — exact zonotope–zonotope intersection in 2-D and 3-D
//!   (`c₂ - c₁ ∈ Z(0, [G₁ G₂])`) and a signed-distance lower bound in 3-D;
//! * `sound` — the rounding helpers.

mod contains;
mod enclose;
mod halfspace;
mod intersect;
mod interval_map;
mod linear_map;
mod reduce;
mod sound;
#[allow(clippy::module_inception)]
mod zonotope;

pub use contains::Containment;
pub use halfspace::HalfSpace;
pub use intersect::Overlap;
pub use zonotope::{Zonotope, ZonotopeError};
