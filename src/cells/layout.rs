//! How one cell's enclosures are packed in memory and on disk.
//!
//! Symmetry saves most of the space (paper Sec. VI stores `H` and the
//! remainder per cell; we store `H`, `H⁻¹`, `g` and the Christoffel symbols):
//! `H` and `H⁻¹` keep their upper triangles (`i ≤ j`), `Γ_ijk` only `j ≤ k`
//! (it is symmetric in `j, k`). Per cell that is
//! `n(n+1) + n + n·n(n+1)/2` intervals — 174 for six joints instead of 294.
//!
//! Each interval is stored as two `f32`, rounded outward (`lo` down, `hi` up),
//! which halves the memory and loses about `6e-8` relative — negligible next to
//! the width of a cell's enclosure — and never loses containment.

use crate::interval::Interval;

/// Offsets of the parts of a packed cell, in intervals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Layout {
    /// Joints.
    pub n: usize,
    /// `n(n+1)/2`: entries of a symmetric matrix's upper triangle.
    pub tri: usize,
    /// Start of `H` (upper triangle).
    pub h: usize,
    /// Start of `H⁻¹` (upper triangle).
    pub hinv: usize,
    /// Start of `g`.
    pub g: usize,
    /// Start of `Γ` (`i`-major, then `j ≤ k`).
    pub gamma: usize,
    /// Intervals per cell.
    pub entries: usize,
}

impl Layout {
    /// The layout for `n` joints.
    pub fn new(n: usize) -> Layout {
        let tri = n * (n + 1) / 2;
        Layout {
            n,
            tri,
            h: 0,
            hinv: tri,
            g: 2 * tri,
            gamma: 2 * tri + n,
            entries: 2 * tri + n + n * tri,
        }
    }

    /// `f32` values per cell.
    pub fn stride(&self) -> usize {
        2 * self.entries
    }

    /// Index of `(i, j)` in an upper triangle (either order).
    #[inline]
    pub fn sym(&self, i: usize, j: usize) -> usize {
        let (a, b) = if i <= j { (i, j) } else { (j, i) };
        a * (2 * self.n - a + 1) / 2 + (b - a)
    }

    /// Index of `Γ_ijk` (either order of `j, k`) relative to the cell start.
    #[inline]
    pub fn gamma_at(&self, i: usize, j: usize, k: usize) -> usize {
        self.gamma + i * self.tri + self.sym(j, k)
    }
}

/// The largest `f32` not above `x`.
#[inline]
pub(crate) fn f32_down(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) > x { f.next_down() } else { f }
}

/// The smallest `f32` not below `x`.
#[inline]
pub(crate) fn f32_up(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) < x { f.next_up() } else { f }
}

/// Stores `v` outward-rounded into `slot[0..2]`.
#[inline]
pub(crate) fn store(slot: &mut [f32], v: Interval) {
    slot[0] = f32_down(v.lo());
    slot[1] = f32_up(v.hi());
}

/// Reads the interval at entry `e` of a packed cell (validated data).
#[inline(always)]
pub(crate) fn load(cell: &[f32], e: usize) -> Interval {
    Interval::raw(cell[2 * e] as f64, cell[2 * e + 1] as f64)
}
