//! Slabs, and welding across them (G5): how the volume is cut for threads, and why the cut leaves
//! no trace in the mesh.
//!
//! The volume's cell layers are cut into slabs of [`SLAB`] layers (a fixed height: the cut
//! depends only on the data). Vertices are numbered in one global order — sample layer by sample
//! layer, within a layer first the edges lying in it, then the edges going up to the next layer,
//! each group row by row, direction by direction, x ascending — and slab `k` *owns* the vertices
//! of its sample layers, a contiguous run of that order. A first pass counts each slab's vertices
//! and triangles (popcounts of crossing words and table lookups), so each slab knows where its
//! run starts and writes its vertices and triangles straight into the one output buffer: nothing
//! is copied, nothing reallocated.
//!
//! A slab's top cells also use the in-layer vertices of the next slab's first sample layer. The
//! slab does not compute them; it *numbers* them — walks that layer's crossings in the same order
//! the owner will, counting on from the end of its own run, which is exactly where the owner's
//! run starts. So both slabs refer to one vertex by one index: the weld across the cut is a
//! shared numbering, no lookup and no comparison of positions. The mesh is therefore the very
//! mesh of one slab over the whole volume, on any number of threads (and for any slab height).
//! Without `fast` the reference extractor walks that order in one pass and uses none of this.
#![cfg_attr(not(feature = "fast"), allow(dead_code))]

use alloc::vec::Vec;
use core::ops::Range;

use crate::exec::ExecError;
use crate::par::Par;

/// Cell layers per slab. Larger slabs cost fewer numbered-twice layers; smaller ones balance
/// threads better on small volumes.
pub const SLAB: usize = 16;

/// The slabs of a volume `d` samples deep (`d ≥ 2`).
#[derive(Clone, Copy, Debug)]
pub struct Slabs {
    depth: usize,
    pub count: usize,
}

impl Slabs {
    pub fn new(depth: usize) -> Self {
        Slabs {
            depth,
            count: depth.saturating_sub(1).div_ceil(SLAB).max(1),
        }
    }

    /// The cell layers of slab `k` (cell `z` spans sample layers `z` and `z + 1`).
    pub fn cells(&self, k: usize) -> Range<usize> {
        k * SLAB..((k + 1) * SLAB).min(self.depth - 1)
    }

    /// The sample layers slab `k` owns: its cells' lower layers, and the top layer for the last.
    pub fn layers(&self, k: usize) -> Range<usize> {
        let end = if k + 1 == self.count {
            self.depth
        } else {
            (k + 1) * SLAB
        };
        k * SLAB..end
    }
}

/// Runs `f(scratch, k, &mut items[k])` for every item, in parallel ([`Par::each`]: each thread
/// takes the next untaken item), each thread with its own scratch from `init`. Stops at the first
/// error.
pub fn par_each<T, S, I, F>(par: &Par<'_>, items: &mut [T], init: I, f: F) -> Result<(), ExecError>
where
    T: Send,
    I: Fn() -> Result<S, ExecError> + Sync,
    F: Fn(&mut S, usize, &mut T) -> Result<(), ExecError> + Sync,
{
    let count = items.len();
    par.each(
        items.iter_mut().enumerate(),
        count,
        init,
        |scratch, (k, item)| f(scratch, k, item),
    )
}

/// Splits `buf` into consecutive pieces of the given lengths.
pub fn split_by<'a, T>(
    mut buf: &'a mut [T],
    lens: &[usize],
) -> Result<Vec<&'a mut [T]>, ExecError> {
    let mut parts = Vec::new();
    parts
        .try_reserve_exact(lens.len())
        .map_err(|_| super::super::def::oom())?;
    for &n in lens {
        let whole = core::mem::take(&mut buf);
        let n = n.min(whole.len());
        let (head, rest) = whole.split_at_mut(n);
        parts.push(head);
        buf = rest;
    }
    Ok(parts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;

    #[test]
    fn slabs_cover_every_cell_and_layer_once() {
        for depth in [2, 3, 16, 17, 18, 33, 100] {
            let s = Slabs::new(depth);
            let (mut cells, mut layers) = (0, 0);
            for k in 0..s.count {
                assert_eq!(s.cells(k).start, cells, "depth {depth} slab {k}");
                assert_eq!(s.layers(k).start, layers);
                assert!(!s.cells(k).is_empty());
                cells = s.cells(k).end;
                layers = s.layers(k).end;
            }
            assert_eq!((cells, layers), (depth - 1, depth), "depth {depth}");
        }
    }

    #[test]
    fn items_are_visited_once_in_order_on_any_thread_count() {
        for threads in [1, 2, 3, 8] {
            let mut items = vec![0usize; 7];
            let par = Par::new(threads);
            par_each(
                &par,
                &mut items,
                || Ok(0),
                |seen, k, item| {
                    *seen += 1;
                    *item = k + 100 * usize::from(*seen > 0);
                    Ok(())
                },
            )
            .unwrap();
            assert_eq!(items, (100..107).collect::<Vec<_>>());
        }
    }

    #[test]
    fn split_by_lengths() {
        let mut buf = [1, 2, 3, 4, 5, 6];
        let parts = split_by(&mut buf, &[2, 0, 3, 1]).unwrap();
        assert_eq!(
            parts.iter().map(|p| p.len()).collect::<Vec<_>>(),
            [2, 0, 3, 1]
        );
        assert_eq!(parts[2], [3, 4, 5]);
    }
}
